"""RobotModel: loading, addresses, FK, and error messages that name the field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from bidemosyn.demo import ARMS, Arm
from bidemosyn.errors import InputError
from bidemosyn.robot import RobotModel
from bidemosyn.workcell import resolve_workcell


def test_fk_matches_the_site_and_arms_are_separate(robot: RobotModel) -> None:
    for a in ARMS:
        arm = robot.arms[a]
        assert arm.n == len(arm.joints) and len(arm.qpos_adr) == arm.n
        T = robot.fk(a, arm.home)
        assert np.allclose(T[:3, :3] @ T[:3, :3].T, np.eye(3), atol=1e-9)
        assert 0.3 < arm.reach < 2.0
    assert not robot.arms[Arm.LEFT].bodies & robot.arms[Arm.RIGHT].bodies
    q = robot.arms[Arm.LEFT].home + 0.2
    T_left = robot.fk(Arm.LEFT, q)
    robot.fk(Arm.RIGHT, robot.arms[Arm.RIGHT].home + 0.3)
    assert np.allclose(robot.fk(Arm.LEFT, q), T_left), "FK of one arm ignores the other"


def test_tcp_positions_are_the_fk_translations(robot: RobotModel) -> None:
    for a in ARMS:
        home = robot.arms[a].home
        qs = np.stack([home, home + 0.1, home - 0.2])
        want = np.stack([robot.fk(a, q)[:3, 3] for q in qs])
        assert np.array_equal(robot.tcp_positions(a, qs), want)


def _edited(tmp_path: Path, edit) -> Path:
    src = resolve_workcell("primary")
    data = yaml.safe_load(src.read_text())
    edit(data)
    data["model"] = str(src.parent / data["model"])
    p = tmp_path / "workcell.yaml"
    p.write_text(yaml.safe_dump(data))
    return p


def test_bad_joint_name_lists_valid_names(tmp_path: Path) -> None:
    p = _edited(tmp_path, lambda d: d["arms"]["left"]["joints"].__setitem__(0, "left_shoulder"))
    with pytest.raises(InputError, match=r"arms.left.joints.*left_j1"):
        RobotModel.from_workcell(p)


def test_home_outside_limits_is_an_input_error(tmp_path: Path) -> None:
    p = _edited(tmp_path, lambda d: d["arms"]["right"]["home"].__setitem__(2, 4.0))
    with pytest.raises(InputError, match=r"arms.right.home"):
        RobotModel.from_workcell(p)


def test_joint_that_does_not_move_the_tcp_is_rejected(tmp_path: Path) -> None:
    p = _edited(tmp_path, lambda d: d["arms"]["left"]["joints"].__setitem__(5, "right_j6"))
    with pytest.raises(InputError, match="does not move the TCP"):
        RobotModel.from_workcell(p)


def test_panda_pair_is_two_seven_joint_arms(panda_workcell: Path) -> None:
    robot = RobotModel.from_workcell(panda_workcell)
    assert [robot.arms[a].n for a in ARMS] == [7, 7]
    left, right = (robot.fk(a, robot.home(a))[:3, 3] for a in ARMS)
    assert left[0] < 0 < right[0], "the copies face each other across the table"
    assert robot.arms[Arm.LEFT].gripper_open.tolist() == [0.04, 0.04]


ALOHA_WORKCELL = """format: bidemosyn.workcell/1
name: aloha-test
model: {model}
arms:
  left:
    joints: [{p}left/waist, {p}left/shoulder, {p}left/elbow, {p}left/forearm_roll, {p}left/wrist_angle, {p}left/wrist_rotate]
    tcp_site: {p}left/camera_focus
    gripper_actuator: {p}left/left_finger
    gripper_joints: [{p}left/left_finger, {p}left/right_finger]
    base_body: {p}left
    home: [0, -0.96, 1.16, 0, -0.3, 0]
  right:
    joints: [{p}right/waist, {p}right/shoulder, {p}right/elbow, {p}right/forearm_roll, {p}right/wrist_angle, {p}right/wrist_rotate]
    tcp_site: {p}right/camera_focus
    gripper_actuator: {p}right/left_finger
    gripper_joints: [{p}right/left_finger, {p}right/right_finger]
    base_body: {p}right
    home: [0, -0.96, 1.16, 0, -0.3, 0]
camera: {{name: top}}
table: {{center: [0, 0.5, 0], size: [1.2, 0.8]}}
workspace: {{center: [0, 0.5], size: [0.5, 0.4]}}
"""


def test_open_fingers_are_found_per_finger_on_aloha(tmp_path):
    """ALOHA's ViperX fingers: both finger bodies start at one point, their geoms sit 52 mm to
    either side, and the two slide ranges have opposite signs (0.021..0.057, -0.057..-0.021).
    Each finger's open end is where its geoms lie farther from the TCP: (0.057, -0.057), a
    symmetric gap round the TCP (comparing whole range ends would give (0.057, -0.021))."""
    gym_aloha = pytest.importorskip("gym_aloha")
    from pathlib import Path

    from bidemosyn.robot.regions import finger_boxes, gripper_gap

    model = Path(gym_aloha.__file__).parent / "assets" / "bimanual_viperx_transfer_cube.xml"
    p = tmp_path / "workcell.yaml"
    p.write_text(ALOHA_WORKCELL.format(model=model, p="vx300s_"))
    robot = RobotModel.from_workcell(p)
    for a in Arm:
        arm = robot.arms[a]
        assert np.allclose(arm.gripper_open, [0.057, -0.057]) and np.allclose(arm.gripper_closed, [0.021, -0.021])
        f = finger_boxes(robot, a)
        centre = -gripper_gap(robot, a).T_box_world[:3, 3]
        assert abs(centre[f.axis]) < 1e-3  # the gap is centred on the TCP across the closing axis
        assert 0.04 < f.opening < 0.08
