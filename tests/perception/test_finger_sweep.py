"""The robot mask in its fingers' sweep: ``robot_state.json`` holds no finger positions, so
the fingers are rendered over their ranges, and a pixel there that shows something clearly
behind the farthest render is no finger: what lies past the sweep (a bottle's cap beside a
waiting gripper) stays the object's."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bidemosyn.perception.robot_mask import RobotDepth, robot_masker


def _masker_with(monkeypatch, rd: RobotDepth):
    from bidemosyn.workcell import load_workcell

    masker = robot_masker(load_workcell("primary"))
    monkeypatch.setattr(masker, "render_range", lambda camera, joints, stride=1: rd)
    return masker


def test_a_pixel_behind_the_swept_fingers_is_not_the_robot(monkeypatch):
    nan = np.nan
    # columns: rigid link, rigid link with the capture behind it, finger sweep seen at a
    # finger, sweep seen past every render, sweep shown by one render only and seen past it,
    # no robot
    near = np.array([[1.0, 1.0, 1.0, 1.0, 1.0, nan]], np.float32)
    far = np.array([[1.0, 1.0, 1.05, 1.05, 1.0, nan]], np.float32)
    sweep = np.array([[False, False, True, True, True, False]])
    depth = np.array([[1.0, 1.2, 1.04, 1.2, 1.2, 1.2]], np.float32)
    masker = _masker_with(monkeypatch, RobotDepth(near, far, sweep))
    robot = masker.mask(None, {}, depth, dilate=0)
    assert robot.tolist() == [[True, True, True, False, False, False]]
    in_front = masker.mask(None, {}, np.full_like(depth, 0.9), dilate=0)  # an object between the camera and the robot
    assert not in_front.any()


@pytest.fixture(scope="module")
def baxter_capped_bottle_under_the_gripper(tmp_path_factory):
    """The capture of Baxter's unscrew scene whose octagonal bottle, in the row nearest the
    torso, stands under the waiting right gripper: the cap shows beside its closed fingers,
    where the open ones would be."""
    from bidemosyn.workcell import load_workcell
    from tests.factories import twin_scene_capture

    out = tmp_path_factory.mktemp("baxter") / "cap"
    spec = twin_scene_capture("unscrew", "baxter", 8, out)
    assert spec.instances["bottle"] == "cbottle_octo"
    return load_workcell("baxter"), out


def test_a_cap_beside_the_waiting_fingers_keeps_the_bottle_its_height(baxter_capped_bottle_under_the_gripper):
    from bidemosyn.capture import load_capture
    from bidemosyn.perception import perceive
    from bidemosyn.perception.spec import ObjectSpec

    wc, path = baxter_capped_bottle_under_the_gripper
    spec = ObjectSpec("bottle", "bottle", "capped_bottle", arm="left", symmetry="axial", rests="upright")
    est = perceive(load_capture(path), [spec], "classic", workcell=wc)["bottle"]
    true = json.loads((path / "gt.json").read_text())["objects"]["bottle"]
    # without the sweep's rule the cap is masked as a finger: the bottle is its shoulder, 145 mm
    assert abs(est.size[2] - true["size"][2]) < 0.003, (est.size, true["size"])


def test_render_keeps_the_near_end_and_marks_the_sweep(baxter_capped_bottle_under_the_gripper):
    from bidemosyn.capture import load_capture

    wc, path = baxter_capped_bottle_under_the_gripper
    cap, masker = load_capture(path), robot_masker(wc)
    rd = masker.render_range(cap.camera, cap.robot_joints, 2)
    assert masker.render(cap.camera, cap.robot_joints, 2) is rd.near
    seen = np.isfinite(rd.near)
    assert rd.sweep.any() and not rd.sweep[seen].all()
    assert np.all(rd.far[seen] >= rd.near[seen])
    assert np.array_equal(rd.near[seen & ~rd.sweep], rd.far[seen & ~rd.sweep])  # a rigid link renders alike


def test_the_sweep_is_rendered_at_steps_no_longer_than_sweep_step():
    """A finger moved ``travel`` from one end of its range to the other is rendered at
    ``ceil(travel / sweep_step) + 1`` positions: the primary's 40 mm slides at 3 with the
    default 20 mm, at 5 with 10 mm."""
    from bidemosyn.perception.robot_mask import RobotMasker
    from bidemosyn.robot.loading import load_spec
    from bidemosyn.workcell import load_workcell

    wc = load_workcell("primary")
    joints = {a: c.joints for a, c in wc.arms.items()}
    fingers = {a: c.gripper_joints for a, c in wc.arms.items()}
    assert robot_masker(wc).sweep_positions == 3
    assert RobotMasker(load_spec(wc), joints, fingers, sweep_step=0.01).sweep_positions == 5
    assert RobotMasker(load_spec(wc), joints, {}).sweep_positions == 1
