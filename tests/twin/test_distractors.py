"""Distractors: sampled on the workspace around the task objects (a stated gap, seeded, one
in a task object's colour), built as physical bodies, recorded in meta.json and gt.json,
rebuilt from a capture, and any touch of one is a collision in the twin."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.twin.distractors import (
    DistractorConfig, distractors_from_meta, distractors_meta, footprint, footprint_gap, sample_distractors,
)
from bidemosyn.twin.objects import get_instance
from bidemosyn.twin.objects.clutter import CLUTTER
from bidemosyn.twin.sampler import sample_scenes
from bidemosyn.twin.scene import ObjectPlacement, build_scene
from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.tasks.object_fit import fitted_instances
from bidemosyn.twin.work_zone import held_footprints, work_zone
from bidemosyn.workcell import load_workcell


def _task_objects(task, wc, spec):
    built = fitted_instances(task, wc, spec.instances)
    return {n: (built[n], spec.placement[n]) for n in spec.instances}


def test_footprint_gap_is_the_distance_between_turned_boxes():
    a = footprint((0.1, 0.1), ObjectPlacement(0.0, 0.0, 0.0))
    assert footprint_gap(a, footprint((0.1, 0.1), ObjectPlacement(0.15, 0.0, 0.0))) == pytest.approx(0.05)
    assert footprint_gap(a, footprint((0.1, 0.1), ObjectPlacement(0.05, 0.05, 0.3))) == 0.0  # overlap
    turned = footprint((0.1, 0.1), ObjectPlacement(0.2, 0.0, np.pi / 4))  # a corner points at a
    assert footprint_gap(a, turned) == pytest.approx(0.2 - 0.05 - 0.05 * np.sqrt(2))
    cross = footprint((0.3, 0.02), ObjectPlacement(0.0, 0.0, np.pi / 2))  # no corner inside the other
    assert footprint_gap(footprint((0.3, 0.02), ObjectPlacement(0.0, 0.0, 0.0)), cross) == 0.0


@pytest.mark.parametrize("task_name", ["pouring", "unscrew", "plugpen"])
def test_distractors_keep_the_gap_stay_on_the_workspace_and_one_shares_a_task_colour(task_name):
    task, wc = get_task(task_name), load_workcell("primary")
    cfg = DistractorConfig()
    (cx, cy), (sx, sy) = wc.workspace.center, wc.workspace.size
    for spec in sample_scenes(task, wc, "id", count=8, seed=4, distractors=3):
        objs = _task_objects(task, wc, spec)
        ds = spec.distractors
        assert [d.name for d in ds] == ["distractor_0", "distractor_1", "distractor_2"]
        assert len({d.instance.category for d in ds}) == 3  # three different kinds
        fps = [footprint(d.instance.size, d.placement) for d in ds]
        for i, fp in enumerate(fps):
            assert np.all(np.abs(fp[:, 0] - cx) <= sx / 2 + 1e-9) and np.all(np.abs(fp[:, 1] - cy) <= sy / 2 + 1e-9)
            for inst, place in objs.values():
                assert footprint_gap(fp, footprint(inst.size, place)) >= cfg.min_gap
            for other in fps[i + 1:]:
                assert footprint_gap(fp, other) >= cfg.min_gap
        assert {d.instance.colour for d in ds} & {inst.colour for inst, _ in objs.values()}
        for zone in work_zone(task, wc):
            assert all(footprint_gap(fp, zone) >= cfg.min_gap for fp in fps)


def test_the_work_zone_lies_under_the_objects_the_demo_holds_in_the_world():
    """Pouring holds the mug and the bottle over the pour point (the workspace's middle)
    in every scene; plugpen's world-placed meeting holds the pen and the cap."""
    wc = load_workcell("primary")
    task = get_task("pouring")
    scene = build_scene(task)
    zone = held_footprints(task, scene)
    assert len(zone) == len(work_zone(task, wc)) and all(np.allclose(a, b) for a, b in zip(zone, work_zone(task, wc)))
    mug = scene.instance("mug")
    assert len(zone) >= 2
    (cx, cy) = wc.workspace.center
    for fp in zone:
        assert fp.shape[1] == 2 and len(fp) >= 4
        middle = fp.mean(axis=0)
        assert abs(middle[0] - cx) < 0.15 and abs(middle[1] - cy) < 0.15
    widest = max(float(np.ptp(fp[:, 0])) for fp in zone)
    assert widest >= min(mug.size[:2]) - 1e-3  # a whole object's box, not a point
    # a footprint where the objects start is no part of it: they start in their grid cells
    for name in ("bottle", "mug"):
        T = scene.object_pose(name)
        start = footprint(scene.instance(name).size, ObjectPlacement(T[0, 3], T[1, 3], 0.0))
        assert not all(footprint_gap(start, fp) == 0.0 for fp in zone)
    assert len(held_footprints(get_task("plugpen"), build_scene("plugpen"))) >= 2


def test_a_distractor_is_drawn_off_a_keep_out_footprint():
    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=1, seed=0)[0]
    objs = _task_objects(task, wc, spec)
    free = sample_distractors(wc, 3, objs, 0, 0)
    blocked = [footprint(d.instance.size, d.placement) for d in free[:1]]
    moved = sample_distractors(wc, 3, objs, 0, 0, keep_out=blocked)
    assert footprint_gap(footprint(moved[0].instance.size, moved[0].placement), blocked[0]) >= DistractorConfig().min_gap
    assert moved[0].instance == free[0].instance  # the same kinds, drawn elsewhere


def test_distractors_are_seeded_and_leave_the_task_objects_as_they_were():
    task, wc = get_task("pouring"), load_workcell("primary")
    clean = sample_scenes(task, wc, "id", count=5, seed=2)
    a = sample_scenes(task, wc, "id", count=5, seed=2, distractors=2)
    b = sample_scenes(task, wc, "id", count=5, seed=2, distractors=2)
    assert [s.distractors for s in a] == [s.distractors for s in b]
    assert [s.distractors for s in a] != [s.distractors for s in sample_scenes(task, wc, "id", count=5, seed=3,
                                                                              distractors=2)]
    for c, d in zip(clean, a):
        assert (c.instances, c.placement, c.cells) == (d.instances, d.placement, d.cells)
        assert "distractors" not in c.meta(task, "primary", 2)
        assert c.meta(task, "primary", 2).items() <= d.meta(task, "primary", 2).items()


def test_a_full_workspace_is_an_error_naming_the_distractor():
    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=1, seed=0)[0]
    with pytest.raises(InputError, match="no room for distractor"):
        sample_distractors(wc, 60, _task_objects(task, wc, spec), 0, 0)
    with pytest.raises(InputError, match="0 or more"):
        sample_distractors(wc, -1, _task_objects(task, wc, spec), 0, 0)


def test_every_clutter_kind_names_instances_of_categories_no_task_uses():
    task_categories = {o.category for name in ("pouring", "unscrew", "plugpen") for o in get_task(name).objects}
    for kind, pool in CLUTTER.items():
        assert pool and all(get_instance(i.name) is i for i in pool)
        assert all(i.category not in task_categories for i in pool), kind


def test_meta_round_trip_keeps_instance_colour_and_placement():
    task, wc = get_task("plugpen"), load_workcell("primary")
    ds = sample_scenes(task, wc, "id", count=1, seed=1, distractors=4)[0].distractors
    back = distractors_from_meta(json.loads(json.dumps(distractors_meta(ds))))
    assert back == ds
    with pytest.raises(InputError, match="distractor 'distractor_0'"):
        distractors_from_meta({"distractor_0": {"instance": "can_soda", "placement": [0, 0]}})
    with pytest.raises(InputError, match="colour"):
        distractors_from_meta({"distractor_0": {"instance": "can_soda", "colour": "gold", "placement": [0, 0, 0]}})


def test_a_scene_with_distractors_settles_them_on_the_table_and_records_them(tmp_path):
    from bidemosyn.twin.groundtruth import ground_truth, scene_args_from_capture, write_capture_dir

    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=1, seed=5, distractors=5)[0]
    scene = build_scene(task, spec.instances, spec.placement, distractors=spec.distractors)
    gt = ground_truth(scene)
    assert set(gt["distractors"]) == {d.name for d in spec.distractors}
    for d in spec.distractors:
        pose = np.asarray(gt["distractors"][d.name]["pose"])
        assert np.hypot(pose[0] - d.placement.x, pose[1] - d.placement.y) < 0.01  # it rests where it was put
        assert pose[2] == pytest.approx(wc.table_height + d.instance.size[2] / 2, abs=0.006)
        assert gt["distractors"][d.name]["colour"] == d.instance.colour
    clean = build_scene(task, spec.instances, spec.placement)
    for n in spec.instances:  # the task objects settle as without the clutter
        assert np.allclose(scene.object_pose(n), clean.object_pose(n), atol=1e-3)
    assert "distractors" not in ground_truth(clean)
    d = write_capture_dir(scene, tmp_path / "cap", spec.meta(task, "primary", 5))
    assert scene_args_from_capture(d).distractors == spec.distractors


def test_touching_a_distractor_is_a_collision():
    from bidemosyn.twin.contacts import ContactClassifier
    from bidemosyn.twin.distractors import Distractor

    task = get_task("pouring")
    scene = build_scene(task)
    bottle = scene.objects["bottle"]
    p = scene.object_pose("bottle")[:3, 3]
    r = bottle.instance.size[0] / 2
    can = get_instance("can_soda")
    touching = Distractor("distractor_0", can, ObjectPlacement(float(p[0] + r + can.radius - 0.001), float(p[1])))
    scene = build_scene(task, distractors=(touching,), settle=False)
    scene.step(5)
    hit = ContactClassifier(scene).first_collision()
    assert hit is not None and hit.kind == "object-distractor", hit
    apart = Distractor("distractor_0", can, ObjectPlacement(float(p[0] + r + can.radius + 0.03), float(p[1])))
    scene = build_scene(task, distractors=(apart,))
    assert ContactClassifier(scene).first_collision() is None
    # the distractor moved into the left hand: the arm's contact is a collision
    import mujoco

    m, d = scene.model, scene.data
    adr = int(m.jnt_qposadr[m.body("distractor_0").jntadr[0]])
    d.qpos[adr: adr + 3] = scene.tcp_pose("left")[:3, 3]
    mujoco.mj_forward(m, d)
    hit = ContactClassifier(scene).first_collision()
    assert hit is not None and hit.kind == "arm-distractor", hit


def test_the_distractors_option_is_shared_by_every_command_that_renders_captures(tmp_path):
    from typer.testing import CliRunner

    from bidemosyn.cli import app

    runner = CliRunner()
    out = tmp_path / "caps"
    res = runner.invoke(app, ["twin", "capture", "--task", "plugpen", "--out", str(out), "--count", "1",
                              "--distractors", "2", "--json"])
    assert res.exit_code == 0, res.output
    assert json.loads(res.stdout)["distractors"] == 2
    (d,) = out.iterdir()
    meta, gt = (json.loads((d / f).read_text()) for f in ("meta.json", "gt.json"))
    assert set(meta["distractors"]) == set(gt["distractors"]) == {"distractor_0", "distractor_1"}
    bad = runner.invoke(app, ["twin", "capture", "--task", "plugpen", "--out", str(tmp_path / "b"), "--count", "1",
                              "--distractors", "-1"])
    assert bad.exit_code == 2 and "--distractors" in bad.output
    for command in (["twin", "oracle"], ["twin", "eval"], ["quickstart"]):
        text = runner.invoke(app, [*command, "--help"], terminal_width=200).output
        assert "--distractors" in text, command
        assert ("--sensor" in text) == (command != ["twin", "oracle"]), command  # the oracle renders no capture


def test_the_validator_keeps_every_keypose_clear_of_the_clutter(twin_pouring):
    """An episode that validates in its capture is rejected once a clutter box stands where
    its left gripper goes, naming the box; the same box far away changes nothing."""
    from bidemosyn.align import ObjectPose
    from bidemosyn.capture import load_capture
    from bidemosyn.demo import ARMS, Arm
    from bidemosyn.geometry import make_T
    from bidemosyn.perception.collision_shape import collision_boxes
    from bidemosyn.perception.perceive import perceive_scene
    from bidemosyn.synthesize.config import SynthesisConfig
    from bidemosyn.synthesize.pipeline import Synthesizer
    from bidemosyn.synthesize.seed import load_seed

    demo, caps = twin_pouring
    wc = load_workcell("primary")
    seed = load_seed(demo, workcell=wc)
    synth = Synthesizer([seed], wc, SynthesisConfig())
    cap = sorted(caps.iterdir())[0]
    ep = synth.run(cap)
    assert hasattr(ep, "keyposes"), ep
    seen = perceive_scene(load_capture(cap), seed.object_specs, "classic", seed.estimates, workcell=wc)
    assert seen.obstacles == []  # a clean table
    poses = {n: ObjectPose(e.T_world_obj, e.size) for n, e in seen.objects.items()}
    shapes = collision_boxes(seed.object_specs, poses, {n: e.points for n, e in seen.objects.items()}).shapes
    q0 = {a.value: ep.start.arm(a).joints for a in ARMS}
    far = {"clutter_0_0": (make_T(p=[0.0, 0.0, -5.0]), np.array([0.05, 0.05, 0.05]))}
    assert synth.checker.check(ep.keyposes, seed.deco, shapes, q0, ep.keyposes, obstacles=far).ok
    T_tcp = ep.keyposes[1].arm(Arm.LEFT).T_world_tcp
    near = {"clutter_0_0": (make_T(p=T_tcp[:3, 3]), np.array([0.04, 0.04, 0.04]))}
    res = synth.checker.check(ep.keyposes, seed.deco, shapes, q0, ep.keyposes, obstacles=near)
    assert not res.ok and "clutter_0_0" in res.detail, res


def test_a_capture_without_placement_rebuilds_its_distractors_from_gt(tmp_path):
    from bidemosyn.twin.groundtruth import scene_args_from_capture, write_capture_dir

    task, wc = get_task("pouring"), load_workcell("primary")
    spec = sample_scenes(task, wc, "id", count=1, seed=5, distractors=2)[0]
    scene = build_scene(task, spec.instances, spec.placement, distractors=spec.distractors)
    d = write_capture_dir(scene, tmp_path / "cap", {"task": "pouring"})
    args = scene_args_from_capture(d)
    assert [(a.name, a.instance) for a in args.distractors] == [(b.name, b.instance) for b in spec.distractors]
    for a, b in zip(args.distractors, spec.distractors):
        assert np.hypot(a.placement.x - b.placement.x, a.placement.y - b.placement.y) < 0.01
