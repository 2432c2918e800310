"""``twin replay``: episodes stored in a real dataset are executed in their capture's scene."""

import json

import numpy as np
from typer.testing import CliRunner

from bidemosyn.cli import app
from bidemosyn.dataset import Episode
from bidemosyn.dataset.writer import DatasetWriter
from bidemosyn.demo import ArmState, Keypose
from bidemosyn.twin.executor import solve_ik
from bidemosyn.twin.groundtruth import write_capture_dir
from bidemosyn.twin.oracle import demo_reference, retarget
from bidemosyn.twin.replay import replay_episode
from bidemosyn.twin.sampler import sample_scenes
from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.tasks import get_task
from bidemosyn.workcell import load_workcell


def _episode(task, spec, scene, keyposes, name):
    q = {a: scene.joints(a) for a in ("left", "right")}
    kps = []
    for k in keyposes:  # the dataset stores joints with every keypose
        arms = []
        for a in ("left", "right"):
            q[a] = solve_ik(scene, a, k.arm(a).T_world_tcp, q[a]).q
            arms.append(ArmState(k.arm(a).T_world_tcp, k.arm(a).gripper, q[a]))
        kps.append(Keypose(k.t, *arms))
    dense = np.array([np.concatenate([k.left.joints, k.right.joints]) for k in kps], np.float32)
    grip = np.array([[k.left.gripper, k.right.gripper] for k in kps], np.float32)
    return Episode(name, task.name, np.zeros((16, 6), np.float32), kps, dense, grip, 0.5,
                   meta=spec.meta(task, "primary", 0))


def test_replay_runs_a_good_and_a_bad_episode_and_reports_both(tmp_path):
    task, wc = get_task("plugpen"), load_workcell("primary")
    ref = demo_reference("plugpen")
    specs = sample_scenes(task, wc, count=2, seed=21)
    caps = tmp_path / "caps"
    writer = DatasetWriter(tmp_path / "ds", formats=("zarr",), meta={"task": "plugpen", "workcell": "primary"})
    for i, spec in enumerate(specs):
        scene = build_scene(task, spec.instances, spec.placement)
        write_capture_dir(scene, caps / f"c{i}", spec.meta(task, "primary", 0))
        # episode 0: re-targeted (should succeed); episode 1: the unchanged demo (should not)
        kps = retarget(task, ref, scene) if i == 0 else ref.script.keyposes
        writer.add(_episode(task, spec, scene, kps, f"c{i}"))
    writer.finalize({"seed": 0})
    direct = replay_episode("plugpen", caps / "c0", retarget(task, ref, build_scene(task, specs[0].instances,
                                                                                 specs[0].placement)))
    assert direct.success
    res = CliRunner().invoke(app, ["twin", "replay", str(tmp_path / "ds"), "--captures", str(caps), "--json"])
    assert res.exit_code == 0, res.output
    doc = json.loads(res.stdout)
    assert doc["episodes"] == 2 and doc["succeeded"] == 1 and doc["rate"] == 0.5
    assert doc["by_task"]["plugpen"]["episodes"] == 2
    assert [f["capture"] for f in doc["failures"]] == ["c1"]
    # the scene can also come from the capture meta stored with each episode
    res2 = CliRunner().invoke(app, ["twin", "replay", str(tmp_path / "ds"), "--json"])
    assert json.loads(res2.stdout)["succeeded"] == 1
