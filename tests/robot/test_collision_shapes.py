"""Shape-aware obstacles: cylinders and mugs written into a compiled world (no recompile)."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.demo import Arm
from bidemosyn.geometry import make_T, rot_x, rot_z
from bidemosyn.robot import CollisionWorld, IKSolver, Obstacle, RobotModel


def _q_at(robot: RobotModel, p) -> np.ndarray:
    res = IKSolver(robot).solve(Arm.LEFT, make_T(rot_x(np.pi), p))
    assert res.success, res
    return res.q


def test_a_fingertip_at_the_box_corner_touches_the_box_but_not_the_cylinder(primary: RobotModel) -> None:
    robot = primary
    # an upright round object (r = 4 cm) whose top is just above a fingertip slides diagonally
    # away from it: the cylinder comes free about (sqrt(2) - 1) r = 1.7 cm before the box does
    import mujoco

    world = CollisionWorld(robot, [Obstacle.box("can", make_T(p=[0, 0, -1.0]), [0.01] * 3)])
    q = {Arm.LEFT: robot.home(Arm.LEFT)}
    world.check(q)
    m, d = world.model, world.data
    pads = [g for g in range(m.ngeom) if m.geom_bodyid[g] in world._gripper_bodies[Arm.LEFT]]
    tip = min(pads, key=lambda g: d.geom_xpos[g][2])  # the lowest gripper geom
    p_tip = d.geom_xpos[tip].copy()
    z_top = p_tip[2] - float(np.linalg.norm(m.geom_size[tip])) * 0.5  # near the tip's bottom
    half = np.array([0.04, 0.04, 0.03])
    diag = np.array([1.0, 1.0, 0.0]) / np.sqrt(2)

    def first_free(shape: str) -> float:
        for s in np.arange(0.0, 0.3, 0.001):
            c = p_tip + s * diag
            world.set_object("can", make_T(p=[c[0], c[1], z_top - half[2]]), shape, half)
            if world.is_free(q):
                return float(s)
        raise AssertionError(f"{shape} never came free")

    d_box, d_cyl = first_free("box"), first_free("cylinder")
    assert mujoco.mjtGeom(m.geom_type[world._obj_geoms["can"][0]]) == mujoco.mjtGeom.mjGEOM_CYLINDER
    assert 0.008 < d_box - d_cyl < 0.025, (d_box, d_cyl)


@pytest.mark.parametrize("shape", ["box", "cylinder", "cylinder_x", "mug"])
def test_reshaped_world_agrees_with_a_freshly_compiled_one(primary: RobotModel, shape: str) -> None:
    """Distances from every gripper geom to the obstacle, in a world whose obstacle was
    rewritten by set_object and in one compiled with that shape, agree to 0.1 mm."""
    import mujoco

    robot = primary
    half = np.array([0.07, 0.04, 0.05])
    rng = np.random.default_rng(0)
    far = CollisionWorld(robot, [Obstacle.box("obj", make_T(p=[0, 0, -1.0]), [0.01] * 3)])
    near = 0
    for _ in range(20):
        T = make_T(rot_z(rng.uniform(-np.pi, np.pi)), [rng.uniform(-0.35, 0.0), rng.uniform(-0.2, 0.2), 0.1])
        p = T[:3, 3] + rng.uniform(-0.08, 0.08, 3)
        q = {Arm.LEFT: _q_at(robot, [p[0], p[1], max(p[2], 0.06)])}
        fresh = CollisionWorld(robot, [Obstacle.box("obj", T, half, shape)])
        far.set_object("obj", T, shape, half)
        dist = []
        for w in (far, fresh):
            w.check(q)
            grip = [g for g in range(w.model.ngeom) if w.model.geom_bodyid[g] in w._gripper_bodies[Arm.LEFT]
                    and w.model.geom_contype[g]]
            dist.append([min(mujoco.mj_geomDistance(w.model, w.data, int(o), g, 0.3, None) for o in w._obj_geoms["obj"])
                         for g in grip])
        np.testing.assert_allclose(dist[0], dist[1], atol=1e-4)
        near += min(dist[1]) < 0.02
    assert near >= 3  # the gripper comes close to (or into) the object in some of them


def test_carried_cylinder_keeps_its_shape(primary: RobotModel) -> None:
    robot = primary
    T_tcp = robot.fk(Arm.LEFT, robot.home(Arm.LEFT))
    world = CollisionWorld(robot, [Obstacle.box("can", make_T(p=[0, 0, -1.0]), [0.01] * 3)])
    world.set_object("can", T_tcp, "cylinder", [0.03, 0.03, 0.05])
    world.attach(Arm.LEFT, "can", np.eye(4))
    q = _q_at(robot, [-0.25, 0.1, 0.2])
    world.is_free({Arm.LEFT: q})
    world.detach(Arm.LEFT)
    o = world.obstacles["can"]
    assert o.shape == "cylinder"
    np.testing.assert_allclose(o.T_world_obj[:3, 3], [-0.25, 0.1, 0.2], atol=1e-3)


def test_unknown_shape_is_rejected(robot: RobotModel) -> None:
    world = CollisionWorld(robot, [Obstacle.box("can", make_T(p=[0, 0, -1.0]), [0.01] * 3)])
    with pytest.raises(ValueError, match="shape must be one of"):
        world.set_object("can", np.eye(4), "sphere", [0.03, 0.03, 0.05])
