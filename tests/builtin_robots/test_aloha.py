"""The ``aloha`` built-in workcell: generated from the installed gym-aloha wheel."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

pytest.importorskip("gym_aloha", reason="the aloha extra is not installed")

from bidemosyn.robot.model import RobotModel  # noqa: E402
from bidemosyn.workcell import load_workcell, workcell_names  # noqa: E402


@pytest.fixture(scope="module")
def robot():
    return RobotModel.from_workcell("aloha")


def test_aloha_is_a_builtin_name_and_loads():
    assert "aloha" in workcell_names()
    wc = load_workcell("aloha")
    assert wc.camera.name == "top" and (wc.camera.width, wc.camera.height) == (640, 480)
    assert wc.table_height == 0.0 and wc.workspace.contains(np.array([[-0.2, 0.4], [0.2, 0.6]])).all()
    assert wc.model_path.parent == wc.path.parent  # robot.xml beside the workcell file in the cache


def test_the_model_is_robot_only_with_named_actuators(robot):
    m = robot.model
    assert not any(m.jnt_type[j] == mujoco.mjtJoint.mjJNT_FREE for j in range(m.njnt))
    names = {m.actuator(i).name for i in range(m.nu)}
    assert {"left_gripper", "right_gripper", "left_waist", "right_wrist_rotate"} <= names


def test_tcp_lies_between_the_finger_pads(robot):
    m, d = robot.model, robot.data
    for arm in robot.arms.values():
        assert np.all(arm.gripper_open > arm.gripper_closed)  # both fingers open toward 0.057
        d.qpos[:] = robot.qpos(); d.qpos[arm.gripper_qpos_adr] = arm.gripper_open
        mujoco.mj_kinematics(m, d)
        side = arm.arm.value
        pads = [d.xpos[m.body(f"vx300s_{side}/{f}_finger_link").id] for f in ("left", "right")]
        tcp = d.site_xpos[arm.tcp_site]
        R = d.site_xmat[arm.tcp_site].reshape(3, 3)
        lateral = (pads[0] + pads[1]) / 2 - tcp
        assert abs(lateral @ R[:, 0]) < 1e-6 and abs(lateral @ R[:, 1]) < 1e-6  # on the axis between the pads
        assert abs((pads[0] - pads[1]) @ R[:, 0]) > 0.05  # the fingers close along the TCP's x


def test_ik_reaches_a_pitched_grasp_over_the_sampler_range(robot):
    from bidemosyn.peer.aloha.scripted import grasp_frame
    from bidemosyn.robot.ik import IKConfig, IKSolver

    ik = IKSolver(robot, IKConfig(min_singular_value=0.0))
    for arm, x in (("left", -0.2), ("right", 0.2)):
        T = np.eye(4); T[:3, :3] = grasp_frame(arm, 0.3); T[:3, 3] = [x, 0.6, 0.035]
        assert ik.solve(arm, T).success
