"""The robot mask on a robot whose bodies carry no ``left_``/``right_`` prefix and whose
fingers' positions are not in ``robot_state.json``: gym-aloha's ViperX pair."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bidemosyn.peer.aloha.peer_import import have_peer

if not have_peer():
    pytest.skip("the aloha extra (gym-aloha, dm-control) is not installed", allow_module_level=True)


@pytest.fixture(scope="module")
def aloha_demo(tmp_path_factory):
    from bidemosyn.peer.aloha.demo_writer import write_demo
    from bidemosyn.peer.aloha.tasks import get_peer_task

    return write_demo(get_peer_task("insertion"), tmp_path_factory.mktemp("aloha") / "demo", seed=0)


def test_every_body_under_an_arm_root_is_robot_whatever_its_name():
    from bidemosyn.perception.robot_mask import RobotMasker
    from bidemosyn.workcell import load_workcell

    wc = load_workcell("aloha")
    masker = RobotMasker(wc.model_path, {a: c.joints for a, c in wc.arms.items()},
                         {a: c.gripper_joints for a, c in wc.arms.items()})
    m = masker.model
    names = [m.geom(g).name for g in range(m.ngeom)]
    robot = [n for n, r in zip(names, masker.robot_geom[:-1]) if r]
    assert robot and all(n.startswith("vx300s_") for n in robot)
    assert "table" not in robot and len(robot) == m.ngeom - 1
    assert len(masker._fingers) == 4  # two limited finger slides per arm


def test_objects_under_the_arms_keep_their_heights(aloha_demo):
    """With the arms and their fingers masked, the socket and the peg are their own
    clusters: positions within 3 mm and heights within 3 mm of the truth."""
    from bidemosyn.capture import load_capture
    from bidemosyn.demo import load_demo
    from bidemosyn.perception import perceive
    from bidemosyn.perception.specs import specs_from_demo
    from bidemosyn.workcell import load_workcell

    obs = aloha_demo.path / "observation"
    demo = load_demo(aloha_demo.path)
    specs, seg = specs_from_demo(demo)
    est = perceive(load_capture(obs), specs, seg or "classic", workcell=load_workcell(demo.workcell))
    gt = json.loads((obs / "gt.json").read_text())["objects"]
    for name, e in est.items():
        true_xyz, true_size = np.array(gt[name]["pose"][:3]), np.array(gt[name]["size"])
        assert np.linalg.norm(e.T_world_obj[:2, 3] - true_xyz[:2]) < 0.003, name
        assert abs(e.size[2] - true_size[2]) < 0.003, (name, e.size, true_size)
