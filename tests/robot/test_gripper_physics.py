"""The grippers hold a 0.5 kg bottle while the wrist tilts it by 90 degrees."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bidemosyn.demo import Arm
from bidemosyn.geometry import T_inv, make_T, rot_x, rot_y
from bidemosyn.robot import CollisionWorld, IKSolver, Obstacle, RobotModel, TrajectoryValidator
from bidemosyn.workcell import load_workcell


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
