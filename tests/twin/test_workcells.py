"""The twin's workcell files: loadable, composable, named for masking, geometry as specified."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bidemosyn.demo import ARMS, Arm
from bidemosyn.robot import RobotModel
from bidemosyn.workcell import load_workcell
from bidemosyn.twin.workcells import ASSETS
from tests.factories import project
from bidemosyn.twin.workcells import HUMANOID
from bidemosyn.twin.workcells import humanoid_workcell_yaml
from bidemosyn.twin.workcells import humanoid_xml
from bidemosyn.robot import CollisionWorld
from bidemosyn.geometry import T_inv
from bidemosyn.geometry import make_T
from bidemosyn.geometry import rot_x
from bidemosyn.geometry import rot_y
from bidemosyn.robot import IKSolver
from bidemosyn.robot import Obstacle
from bidemosyn.robot import TrajectoryValidator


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

def _at_home(name: str):
    """(workcell, model, data) of a shipped workcell, its arms at the ``home`` keyframe."""
    wc = load_workcell(name)
    m = mujoco.MjModel.from_xml_path(str(wc.model_path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    return wc, m, d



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


@pytest.mark.parametrize("name", ["primary", "humanoid"])
def test_camera_sees_the_whole_workspace_and_the_home_grippers(name: str) -> None:
    wc, m, d = _at_home(name)
    mujoco.mj_forward(m, d)
    W, H = wc.camera.width, wc.camera.height
    (cx, cy), (sx, sy) = wc.workspace.center, wc.workspace.size
    points = [np.array([cx + ax * sx / 2, cy + ay * sy / 2, 0.0]) for ax in (-1, 1) for ay in (-1, 1)]
    points += [d.site_xpos[m.site(arm.tcp_site).id] for arm in wc.arms.values()]
    for p in points:
        u, v = project(m, d, wc.camera.name, p, W, H)
        assert 0 <= u <= W and 0 <= v <= H, f"{p} projects to ({u:.0f}, {v:.0f}), outside {W}x{H}"


HUMANOID_WC = load_workcell("humanoid")


def test_shipped_humanoid_files_are_the_generator_output():
    assert (ASSETS / "humanoid" / "robot.xml").read_text() == humanoid_xml()
    assert (ASSETS / "humanoid" / "workcell.yaml").read_text() == humanoid_workcell_yaml()
    assert list(HUMANOID_WC.arms["left"].home) == pytest.approx(list(HUMANOID.home))
    assert list(HUMANOID_WC.arms["right"].home) == pytest.approx([-q for q in HUMANOID.home])


@pytest.mark.parametrize("platform", ["primary", "humanoid"])
def test_position_actuators_track_a_ramped_target(platform: str) -> None:
    wc, m, d = _at_home(platform)
    world = CollisionWorld(RobotModel.from_workcell(wc))
    step = np.array([0.3, 0.2, -0.3, 0.3, 0.3, 0.5])
    for side in ("left", "right"):
        arm = wc.arms[side]
        adr = [m.jnt_qposadr[m.joint(j).id] for j in arm.joints]
        acts = [m.actuator(f"{side}_a{i + 1}").id for i in range(len(arm.joints))]
        home = np.asarray(arm.home)
        # a motion the arm can make without touching itself (mirrored arms need the mirrored step)
        target = next(home + s * step for s in (1, -1) if world.is_free({Arm(side): home + s * step}))
        lag = 0.0
        for k in range(1000):
            d.ctrl[acts] = home + min(1.0, k / 500) * (target - home)
            mujoco.mj_step(m, d)
            lag = max(lag, float(np.max(np.abs(d.qpos[adr] - d.ctrl[acts]))))
        assert lag < 0.02, f"{side}: lag {lag:.4f} rad while following a 0.6 rad/s ramp"
        assert np.max(np.abs(d.qpos[adr] - target)) < 1e-3, "settles on the target"
        assert np.max(np.abs(d.qvel)) < 1e-3, "and stays still (gravity compensated, no oscillation)"


def _scene_with_bottle(mass: float = 0.5, radius: float = 0.03, platform: str = "primary"):
    wc = load_workcell(platform)
    spec = mujoco.MjSpec.from_file(str(wc.model_path))
    m0 = spec.compile()
    d0 = mujoco.MjData(m0)
    mujoco.mj_resetDataKeyframe(m0, d0, 0)
    mujoco.mj_kinematics(m0, d0)
    sid = m0.site("left_tcp").id
    p_tcp = d0.site_xpos[sid].copy()
    z_tcp = d0.site_xmat[sid].reshape(3, 3)[:, 2]
    # bottle axis along the approach axis, its centre 55 mm past the TCP (clear of the rail)
    body = spec.worldbody.add_body(name="bottle", pos=p_tcp + 0.055 * z_tcp, gravcomp=1)
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[radius, 0.09, 0], mass=mass, name="bottle_geom")
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    return m, d


def _tilt_path(platform: str, m, d, radius: float) -> np.ndarray:
    """(M, 6) left-arm joint path from now to the tool turned 90 deg about a horizontal
    world axis around the TCP (a pouring tilt): IK and a validated (if needed, planned)
    path from the robot package, with the bottle attached to the gripper."""
    robot = RobotModel.from_workcell(platform)
    a = robot.arms[Arm.LEFT]
    q0 = d.qpos[a.qpos_adr].copy()
    T = robot.fk(Arm.LEFT, q0)
    T_world_bottle = np.eye(4)
    T_world_bottle[:3, 3] = d.xpos[m.body("bottle").id]
    bottle = Obstacle.box("bottle", T_world_bottle, [radius, radius, 0.09])
    world = CollisionWorld(robot, [bottle])
    world.set_gripper(Arm.LEFT, 1.0)
    world.attach(Arm.LEFT, "bottle", T_inv(T) @ T_world_bottle)
    ik = IKSolver(robot)
    for R in (rot_y(-np.pi / 2), rot_y(np.pi / 2), rot_x(np.pi / 2), rot_x(-np.pi / 2)):
        res = ik.solve(Arm.LEFT, make_T(R @ T[:3, :3], T[:3, 3]), q_ref=q0, is_free=lambda q: world.is_free({Arm.LEFT: q}))
        if res.success:
            v = TrajectoryValidator(world)
            out = v.validate(np.stack([v.space.join({Arm.LEFT: q0}), v.space.join({Arm.LEFT: res.q})]))
            if out.success:
                return out.path[:, v.space.slices[Arm.LEFT]]
    raise AssertionError("no collision-free tilted configuration")


def _bottle_in_tcp(m, d) -> np.ndarray:
    sid, bid = m.site("left_tcp").id, m.body("bottle").id
    return d.site_xmat[sid].reshape(3, 3).T @ (d.xpos[bid] - d.site_xpos[sid])


@pytest.mark.parametrize(("platform", "radius"), [("primary", 0.02), ("primary", 0.035), ("humanoid", 0.03)])
def test_closed_gripper_holds_tilted_bottle(platform: str, radius: float) -> None:
    m, d = _scene_with_bottle(radius=radius, platform=platform)
    grip = m.actuator("left_gripper").id
    mujoco.mj_step(m, d, 250)
    d.ctrl[grip] = 1.0
    mujoco.mj_step(m, d, 250)
    m.body_gravcomp[m.body("bottle").id] = 0.0  # now gravity pulls on the bottle
    mujoco.mj_step(m, d, 250)
    before = _bottle_in_tcp(m, d)
    opening = load_workcell(platform).arms["left"].gripper_max_opening
    width = opening - 2 * d.qpos[m.jnt_qposadr[m.joint("left_finger_a_joint").id]]
    assert width == pytest.approx(2 * radius, abs=0.002), "fingers should stop on the bottle"
    path = _tilt_path(platform, m, d, radius)
    acts = [m.actuator(f"left_a{i + 1}").id for i in range(path.shape[1])]
    for qa, qb in zip(path[:-1], path[1:]):  # follow each segment at <= 1 rad/s
        n = max(1, int(np.max(np.abs(qb - qa)) / 0.002))
        for i in range(n):
            d.ctrl[acts] = qa + (qb - qa) * (i + 1) / n
            mujoco.mj_step(m, d)
    mujoco.mj_step(m, d, 250)
    z_tcp = d.site_xmat[m.site("left_tcp").id].reshape(3, 3)[:, 2]
    assert abs(z_tcp[2]) < 0.1, "the tool axis should now be horizontal"
    drift = np.linalg.norm(_bottle_in_tcp(m, d) - before)
    assert drift < 0.003, f"bottle slipped {drift * 1000:.1f} mm in the grasp"


def test_open_gripper_drops_bottle() -> None:
    m, d = _scene_with_bottle()
    m.body_gravcomp[m.body("bottle").id] = 0.0
    z0 = d.qpos[-7 + 2]
    mujoco.mj_step(m, d, 250)
    assert d.qpos[-7 + 2] < z0 - 0.1, "an open gripper must not hold anything"
