"""Perception of the part-2 twin objects on twin captures. A pump bottle (the ``spout`` shape, pressing):
the body's axis and the spout's direction give the pose to about a millimetre and a degree,
for round, octagonal and square bodies (Eq. 8-9's PCA was off by up to 12 degrees)."""

from __future__ import annotations

import json

import numpy as np
import pytest

pytest.importorskip("mujoco")


@pytest.mark.parametrize("instance,xy", [("pump_round", (0.058, -0.255)), ("pump_square", (0.058, -0.255)),
                                         ("pump_square", (0.167, 0.05)), ("pump_square", (0.286, 0.154)),
                                         ("pump_octo", (0.25, -0.2))])
def test_pump_bottle_pose_matches_the_truth(tmp_path, instance, xy):
    from bidemosyn.capture import load_capture
    from bidemosyn.geometry import pose7_to_T
    from bidemosyn.perception import ObjectSpec, perceive
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.scene import ObjectPlacement, build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    task = get_task("pressing")
    scene = build_scene(task, {"cup": "tumbler_round", "bottle": instance},
                        {"cup": ObjectPlacement(-0.17, 0.03, 0.0), "bottle": ObjectPlacement(xy[0], xy[1], 0.0)})
    write_capture_dir(scene, tmp_path / "cap", {})
    specs = [ObjectSpec("cup", "cup", "cup", "left", "axial"), ObjectSpec("bottle", "shampoo bottle", "pump_bottle", "right")]
    est = perceive(load_capture(tmp_path / "cap"), specs, "classic", workcell=load_workcell("primary"))["bottle"]
    T_true = pose7_to_T(np.array(json.loads((tmp_path / "cap" / "gt.json").read_text())["objects"]["bottle"]["pose"]))
    # the object frame's convention differs (x to the spout): compare axis position and spout direction
    axis_est = est.T_world_obj[:2, 3] - est.T_world_obj[:2, 0] * (est.size[0] / 2 - est.size[1] / 2)
    from bidemosyn.twin.objects import get_instance

    b = get_instance(instance)
    axis_true = (T_true @ np.array([b.axis_x, 0, 0, 1.0]))[:2]
    assert np.linalg.norm(axis_est - axis_true) < 0.002
    spout_true = -T_true[:3, 0]  # the spout points along object -x
    assert np.degrees(np.arccos(np.clip(est.T_world_obj[:3, 0] @ spout_true, -1, 1))) < 2.0
    assert abs(est.size[2] - b.size[2]) < 0.004


def _perceive_twin(tmp_path, task_name, instances, placements, specs):
    from bidemosyn.capture import load_capture
    from bidemosyn.perception import perceive
    from bidemosyn.twin.groundtruth import write_capture_dir
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.workcell import load_workcell

    from bidemosyn.geometry import pose7_to_T

    scene = build_scene(get_task(task_name), instances, placements)
    write_capture_dir(scene, tmp_path / "cap", {})
    est = perceive(load_capture(tmp_path / "cap"), specs, "classic", workcell=load_workcell("primary"))
    gt = json.loads((tmp_path / "cap" / "gt.json").read_text())["objects"]
    return est, {n: pose7_to_T(np.array(g["pose"])) for n, g in gt.items()}


def test_lying_bottle_and_capped_flask_use_cylinder_models(tmp_path):
    """reorient+unscrew's lying bottle and unscrew+pouring's capped flask are cylinders
    (Eq. 8-9's PCA left a lying bottle's roll about its axis arbitrary, and an upright
    flask's frame had its x axis up)."""
    from bidemosyn.perception import ObjectSpec
    from bidemosyn.twin.scene import ObjectPlacement

    spec = ObjectSpec("bottle", "bottle", "lying_bottle", "left", "axial", "lying")
    est, gt = _perceive_twin(tmp_path / "a", "reorient+unscrew", {"bottle": "lbottle_round"},
                             {"bottle": ObjectPlacement(-0.15, 0.05, 0.4)}, [spec])
    T, T_true = est["bottle"].T_world_obj, gt["bottle"]
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.003
    assert T[:3, 0] @ T_true[:3, 0] > np.cos(np.radians(3))  # the axis, towards the cap
    assert T[2, 2] > 0.9999  # no roll about the axis
    spec = ObjectSpec("bottle", "bottle", "capped_flask", "left", "axial", "upright")
    mug = ObjectSpec("mug", "mug", "mug", "right")
    est, gt = _perceive_twin(tmp_path / "b", "unscrew+pouring", {"bottle": "flask_octo", "mug": "mug_round"},
                             {"bottle": ObjectPlacement(-0.2, 0.1, 0.0), "mug": ObjectPlacement(0.19, 0.03, 0.0)},
                             [spec, mug])
    T, T_true = est["bottle"].T_world_obj, gt["bottle"]
    assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.002 and T[2, 2] > 0.9999


def test_a_pump_bottle_collides_as_its_body_column():
    """The box of a pump bottle spans the empty space under its spout, where pressing holds
    the cup; it collides as the body's column, a cylinder."""
    from bidemosyn.geometry import make_T, rot_z
    from bidemosyn.perception.collision_shape import ROUND_MARGIN, collision_shape

    T = make_T(rot_z(0.5), [0.2, 0.1, 0.095])  # x towards the spout
    size = np.array([0.12, 0.064, 0.19])
    T_box, box, kind = collision_shape("spout", "upright", T, size)
    assert kind == "cylinder" and np.allclose(box, [0.064 + 2 * ROUND_MARGIN] * 2 + [0.19])
    assert np.allclose(T_box[:3, 3], T[:3, 3] - T[:3, 0] * 0.028) and np.allclose(T_box[:3, :3], T[:3, :3])


def test_collision_shapes_follow_the_shape_model():
    """Round upright objects are cylinders, mugs a cup and a handle; prisms (unequal footprint sides) and lying objects keep their box."""
    from bidemosyn.geometry import make_T
    from bidemosyn.perception.collision_shape import ROUND_MARGIN, collision_shape

    T = make_T(p=[0.2, 0.1, 0.05])
    assert collision_shape("cylinder", "upright", T, np.array([0.06, 0.06, 0.15]))[2] == "cylinder"
    assert collision_shape("cylinder", "upright", T, np.array([0.061, 0.058, 0.15]))[2] == "box"
    assert collision_shape("cylinder", "lying", T, np.array([0.12, 0.016, 0.016]))[2] == "box"
    assert collision_shape("cylinder", "any", T, np.array([0.12, 0.016, 0.016]))[2] == "box"
    T_mug, size, kind = collision_shape("mug", "upright", T, np.array([0.124, 0.094, 0.085]))
    assert kind == "mug" and np.isclose(size[1] / 2, 0.047 + ROUND_MARGIN)
    # the cup grows about its own axis
    axis = T[:3, 3] - T[:3, 0] * (0.124 - 0.094) / 2
    assert np.allclose(T_mug[:3, 3] - T[:3, 0] * (size[0] - size[1]) / 2, axis)
    assert collision_shape("box", "upright", T, np.array([0.1, 0.05, 0.05]))[2] == "box"
    # a frame at the contact point (on the table): the shape is centred half the height up
    T_c, _, _ = collision_shape("cylinder", "upright", make_T(p=[0.2, 0.1, 0.0]), np.array([0.06, 0.06, 0.15]),
                                "contact")
    assert np.allclose(T_c[:3, 3], [0.2, 0.1, 0.075])
