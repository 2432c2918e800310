"""The twin's workcell files: loadable, composable, named for masking, geometry as specified."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bidemosyn.demo import ARMS, Arm
from bidemosyn.robot import RobotModel
from bidemosyn.workcell import load_workcell


@pytest.mark.parametrize("name", ["primary", "humanoid"])
def test_workcell_loads_and_home_keyframe_matches(name: str) -> None:
    wc = load_workcell(name)
    m = mujoco.MjModel.from_xml_path(str(wc.model_path))
    assert m.vis.global_.offwidth == wc.camera.width == 960
    assert m.vis.global_.offheight == wc.camera.height == 540
    assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, wc.camera.name) >= 0
    key = m.key("home")
    for side, arm in wc.arms.items():
        for j, q in zip(arm.joints, arm.home):
            assert key.qpos[m.jnt_qposadr[m.joint(j).id]] == pytest.approx(q)
        assert m.actuator(arm.gripper_actuator).ctrlrange.tolist() == [0.0, 1.0]


@pytest.mark.parametrize("name", ["primary", "humanoid"])
def test_robot_names_carry_prefixes_and_table_top_is_z0(name: str) -> None:
    wc = load_workcell(name)
    m = mujoco.MjModel.from_xml_path(str(wc.model_path))
    prefixes = tuple(wc.extra["robot_prefixes"])
    robot = RobotModel.from_workcell(wc)
    for a in ARMS:
        for b in robot.arms[a].bodies:
            assert m.body(b).name.startswith(f"{a.value}_")
    for g in range(m.ngeom):
        body = m.body(m.geom_bodyid[g]).name
        if body != "world":
            assert m.geom(g).name.startswith(prefixes), m.geom(g).name
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    table = m.geom("table").id
    assert d.geom_xpos[table][2] + m.geom_size[table][2] == pytest.approx(0.0)


@pytest.mark.parametrize("name", ["primary", "humanoid"])
def test_home_grippers_point_down_above_the_table(name: str) -> None:
    robot = RobotModel.from_workcell(name)
    for a in ARMS:
        T = robot.fk(a, robot.home(a))
        assert T[2, 3] > 0.2, "home TCP should be well above the table"
        assert T[:3, 2] @ [0, 0, -1] > 0.99, "home approach axis should point down"
    assert robot.fk(Arm.LEFT, robot.home(Arm.LEFT))[0, 3] < 0 < robot.fk(Arm.RIGHT, robot.home(Arm.RIGHT))[0, 3]


def test_primary_geometry_matches_the_aubo_i5() -> None:
    robot = RobotModel.from_workcell("primary")
    a = robot.arms[Arm.LEFT]
    m, d = robot.model, mujoco.MjData(robot.model)
    d.qpos[:] = robot.qpos0
    d.qpos[a.qpos_adr] = 0.0  # straight up
    mujoco.mj_kinematics(m, d)
    shoulder = d.xpos[m.body("left_link2").id]
    flange = d.site_xpos[m.site("left_flange").id]
    tcp = d.site_xpos[a.tcp_site]
    assert shoulder[2] == pytest.approx(0.0985)
    assert flange[2] - shoulder[2] == pytest.approx(0.408 + 0.376 + 0.1025)
    assert np.linalg.norm(tcp - flange) == pytest.approx(0.16)
    np.testing.assert_allclose(a.T_world_base[:3, 3], [-0.55, 0, 0])
    assert a.gripper_closed - a.gripper_open == pytest.approx([0.04, 0.04])


def test_scene_is_composable_with_added_bodies() -> None:
    wc = load_workcell("primary")
    spec = mujoco.MjSpec.from_file(str(wc.model_path))
    body = spec.worldbody.add_body(name="mug", pos=[0.1, 0, 0.05])
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[0.04, 0.05, 0])
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    assert d.qpos[-7:-4].tolist() == pytest.approx([0.1, 0, 0.05])


def _project(m: mujoco.MjModel, d: mujoco.MjData, cam: str, p: np.ndarray, w: int, h: int) -> np.ndarray:
    """Pixel (u, v) of world point ``p`` in MuJoCo camera ``cam`` (looks along -z, y up)."""
    c = m.camera(cam).id
    R, t = d.cam_xmat[c].reshape(3, 3), d.cam_xpos[c]
    x, y, z = R.T @ (p - t)
    f = (h / 2) / np.tan(np.radians(m.cam_fovy[c]) / 2)
    assert z < 0, "the point must be in front of the camera"
    return np.array([w / 2 + f * x / -z, h / 2 - f * y / -z])


@pytest.mark.parametrize("name", ["primary", "humanoid"])
def test_camera_sees_the_whole_workspace_and_the_home_grippers(name: str) -> None:
    wc = load_workcell(name)
    m = mujoco.MjModel.from_xml_path(str(wc.model_path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    mujoco.mj_forward(m, d)
    W, H = wc.camera.width, wc.camera.height
    (cx, cy), (sx, sy) = wc.workspace.center, wc.workspace.size
    points = [np.array([cx + ax * sx / 2, cy + ay * sy / 2, 0.0]) for ax in (-1, 1) for ay in (-1, 1)]
    points += [d.site_xpos[m.site(arm.tcp_site).id] for arm in wc.arms.values()]
    for p in points:
        u, v = _project(m, d, wc.camera.name, p, W, H)
        assert 0 <= u <= W and 0 <= v <= H, f"{p} projects to ({u:.0f}, {v:.0f}), outside {W}x{H}"
