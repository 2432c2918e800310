"""Collision world: self, table, other arm, obstacles, attachments and allowed contacts."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.demo import ARMS, Arm
from bidemosyn.errors import UnknownNameError
from bidemosyn.geometry import T_inv, make_T, rot_x
from bidemosyn.robot import CollisionWorld, IKSolver, Obstacle, RobotModel
from bidemosyn.geometry import rot_z


def _down(p) -> np.ndarray:
    return make_T(rot_x(np.pi), p)


def _q(robot: RobotModel, arm: Arm, p) -> np.ndarray:
    res = IKSolver(robot).solve(arm, _down(p))
    assert res.success, res
    return res.q


def test_home_is_free_and_table_penetration_is_not(robot: RobotModel) -> None:
    world = CollisionWorld(robot)
    assert world.check({}).free
    q = _q(robot, Arm.LEFT, [-0.2, 0.0, -0.03])  # TCP 3 cm below the table top
    rep = world.check({Arm.LEFT: q})
    assert not rep.free and any("table" in pair for pair in rep.pairs)
    assert not world.is_free({Arm.LEFT: q})


def test_arms_are_checked_against_each_other(primary: RobotModel) -> None:
    world = CollisionWorld(primary)
    ql = _q(primary, Arm.LEFT, [0.0, 0.0, 0.15])
    qr = _q(primary, Arm.RIGHT, [0.0, 0.0, 0.17])  # both TCPs at the same spot
    assert world.is_free({Arm.LEFT: ql}) and world.is_free({Arm.RIGHT: qr})
    rep = world.check({Arm.LEFT: ql, Arm.RIGHT: qr})
    assert not rep.free
    assert any(a.startswith("left_") and b.startswith("right_") or a.startswith("right_") and b.startswith("left_") for a, b in rep.pairs)


@pytest.mark.parametrize("kind", ["box", "hull"])
def test_obstacle_blocks_the_gripper(primary: RobotModel, kind: str) -> None:
    p = np.array([-0.2, 0.0, 0.06])
    if kind == "box":
        ob = Obstacle.box("bottle", make_T(np.eye(3), p), [0.05, 0.05, 0.06])
    else:
        rng = np.random.default_rng(0)
        ob = Obstacle.hull("bottle", p + rng.uniform(-0.05, 0.05, (60, 3)) * [1, 1, 1.2])
    world = CollisionWorld(primary, [ob])
    above = _q(primary, Arm.LEFT, [-0.2, 0.0, 0.3])
    into = _q(primary, Arm.LEFT, [-0.2, 0.0, 0.12])  # 100 mm wide: the open fingers land on it
    assert world.is_free({Arm.LEFT: above})
    rep = world.check({Arm.LEFT: into})
    assert not rep.free and any("bottle" in pair for pair in rep.pairs)
    # the same contact is fine when the rules allow the gripper to touch this object
    allowed = CollisionWorld(primary, [ob], allow=[("left_gripper", "bottle")])
    assert allowed.check({Arm.LEFT: into}).free


def test_attached_object_moves_with_the_gripper(primary: RobotModel) -> None:
    p_obj = np.array([-0.2, 0.0, 0.06])
    box = Obstacle.box("block", make_T(np.eye(3), p_obj), [0.025, 0.025, 0.06])
    wall = Obstacle.box("wall", make_T(np.eye(3), [-0.2, 0.15, 0.1]), [0.1, 0.01, 0.1])
    world = CollisionWorld(primary, [box, wall])
    grasp = _q(primary, Arm.LEFT, p_obj)
    world.set_gripper(Arm.LEFT, 1.0)
    assert not world.is_free({Arm.LEFT: grasp}), "closed fingers inside a resting object collide"
    T_tcp_obj = T_inv(primary.fk(Arm.LEFT, grasp)) @ box.T_world_obj
    world.attach(Arm.LEFT, "block", T_tcp_obj)
    assert world.is_free({Arm.LEFT: grasp}), "the gripper may touch what it carries; so may the table"
    lifted = _q(primary, Arm.LEFT, [-0.2, 0.0, 0.3])
    assert world.is_free({Arm.LEFT: lifted})
    # carried low next to the wall, the block (not the gripper) hits it
    near = _q(primary, Arm.LEFT, [-0.2, 0.125, 0.2])
    rep = world.check({Arm.LEFT: near})
    assert ("block", "wall") in rep.pairs or ("wall", "block") in rep.pairs
    world.detach(Arm.LEFT, box.T_world_obj)  # put back where it was picked
    assert world.is_free({Arm.LEFT: near}), "without the block the gripper passes"


def test_a_carried_object_may_touch_the_table_but_not_pass_through_it(primary: RobotModel) -> None:
    depth = primary.workcell.validation.place_depth
    p_obj = np.array([-0.2, 0.0, 0.06])  # resting on the table top (z = 0)
    box = Obstacle.box("block", make_T(np.eye(3), p_obj), [0.025, 0.025, 0.06])
    world = CollisionWorld(primary, [box])
    grasp = _q(primary, Arm.LEFT, p_obj)
    world.set_gripper(Arm.LEFT, 1.0)
    world.attach(Arm.LEFT, "block", T_inv(primary.fk(Arm.LEFT, grasp)) @ box.T_world_obj)
    assert world.is_free({Arm.LEFT: grasp}), "set down on the table: a grasp, a place"
    assert world.is_free({Arm.LEFT: _q(primary, Arm.LEFT, p_obj - [0, 0, 0.5 * depth])})
    through = _q(primary, Arm.LEFT, p_obj - [0, 0, 4 * depth])  # the gripper still above the table
    rep = world.check({Arm.LEFT: through})
    assert not rep.free and any("block" in pair for pair in rep.pairs), rep
    assert rep.depth == pytest.approx(4 * depth, abs=0.002)
    assert not world.is_free({Arm.LEFT: through})


def test_insertion_pairs_can_be_allowed(primary: RobotModel) -> None:
    pen = Obstacle.box("pen", make_T(np.eye(3), [-0.2, 0.0, 0.06]), [0.006, 0.006, 0.06])
    cap = Obstacle.box("cap", make_T(np.eye(3), [-0.2, 0.0, 0.125]), [0.01, 0.01, 0.02])
    T_tcp_cap = T_inv(primary.fk(Arm.LEFT, _q(primary, Arm.LEFT, [-0.2, 0.0, 0.125]))) @ cap.T_world_obj
    strict = CollisionWorld(primary, [pen, cap])
    loose = CollisionWorld(primary, [pen, cap], allow=[("cap", "pen")])
    q = _q(primary, Arm.LEFT, [-0.2, 0.0, 0.115])  # cap pushed 1 cm over the pen
    for w in (strict, loose):
        w.attach(Arm.LEFT, "cap", T_tcp_cap)
    assert not strict.is_free({Arm.LEFT: q})
    assert loose.is_free({Arm.LEFT: q})


def test_unknown_names_list_the_valid_ones(primary: RobotModel) -> None:
    with pytest.raises(UnknownNameError, match="left_gripper"):
        CollisionWorld(primary, allow=[("nosuch", "table")])
    with pytest.raises(ValueError, match="coplanar"):
        Obstacle.hull("flat", np.c_[np.random.default_rng(0).uniform(size=(10, 2)), np.zeros(10)])


def test_detach_leaves_the_object_where_it_was_carried(primary: RobotModel) -> None:
    box = Obstacle.box("block", make_T(np.eye(3), [-0.2, 0.0, 0.06]), [0.02, 0.02, 0.05])
    world = CollisionWorld(primary, [box])
    grasp = _q(primary, Arm.LEFT, [-0.2, 0.0, 0.06])
    world.attach(Arm.LEFT, "block", T_inv(primary.fk(Arm.LEFT, grasp)) @ box.T_world_obj)
    moved = _q(primary, Arm.LEFT, [-0.25, 0.1, 0.06])
    assert world.is_free({Arm.LEFT: moved})
    world.detach(Arm.LEFT)
    np.testing.assert_allclose(world.obstacles["block"].T_world_obj[:3, 3], [-0.25, 0.1, 0.06], atol=1e-4)
    # back at the old spot the arm is clear of it; at the new spot, closed fingers collide
    world.set_gripper(Arm.LEFT, 1.0)
    assert world.is_free({Arm.LEFT: grasp}) and not world.is_free({Arm.LEFT: moved})


def test_set_box_moves_and_resizes_without_recompiling():
    from bidemosyn.demo import Arm
    from bidemosyn.geometry import make_T
    from bidemosyn.robot import CollisionWorld, Obstacle, RobotModel

    robot = RobotModel.from_workcell("primary")
    world = CollisionWorld(robot, [Obstacle.box("thing", make_T(p=[0, 0, -0.5]), [0.01, 0.01, 0.01])])
    T_tcp = robot.fk(Arm.LEFT, robot.home(Arm.LEFT))
    q = {Arm.LEFT: robot.home(Arm.LEFT)}
    assert world.is_free(q)
    world.set_box("thing", make_T(p=T_tcp[:3, 3] - [0, 0, 0.2]), [0.02, 0.02, 0.02])
    assert world.is_free(q)  # small, 20 cm below the TCP
    world.set_box("thing", make_T(p=T_tcp[:3, 3] - [0, 0, 0.2]), [0.05, 0.05, 0.25])
    assert not world.is_free(q)  # grown up into the gripper
    world.set_box("thing", make_T(p=T_tcp[:3, 3] - [0, 0, 0.5]), [0.05, 0.05, 0.25])
    assert world.is_free(q)  # and moved away again


def test_touches_agrees_with_the_named_pairs(primary: RobotModel) -> None:
    wall = Obstacle.box("wall", make_T(np.eye(3), [-0.2, 0.0, 0.1]), [0.1, 0.01, 0.1])
    world = CollisionWorld(primary, [wall])
    rng = np.random.default_rng(0)
    seen = set()
    for _ in range(60):
        q = {a: primary.arms[a].random_q(rng) for a in ARMS}
        pairs = world.check(q).pairs
        for prefix in ("left_", "right_", "wall"):
            want = any(n.startswith(prefix) for pair in pairs for n in pair)
            assert world.touches(q, prefix) == want
            seen.add((prefix, want))
    assert ("left_", True) in seen and ("left_", False) in seen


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


def test_a_clearance_counts_for_a_gripper_near_an_obstacle(primary: RobotModel) -> None:
    """Within ``set_clearance`` of an obstacle is not free, also for the multi-geom gripper
    bodies whose compiled bounding volumes know no margin, and clearance 0 restores contact only."""
    box = Obstacle.box("block", make_T(np.eye(3), [-0.2, 0.0, 0.03]), [0.06, 0.06, 0.03])
    world = CollisionWorld(primary, [box])
    lo, hi = 0.06, 0.30  # TCP heights (m): touching the block's top, well clear of it
    assert not world.is_free({Arm.LEFT: _q(primary, Arm.LEFT, [-0.2, 0.0, lo])})
    for _ in range(14):  # the height at which the hand first touches the block, within 0.1 mm
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if world.is_free({Arm.LEFT: _q(primary, Arm.LEFT, [-0.2, 0.0, mid])}) else (mid, hi)
    near = {Arm.LEFT: _q(primary, Arm.LEFT, [-0.2, 0.0, hi + 0.003])}  # 3 mm above the block
    assert world.is_free(near)
    world.set_clearance(0.005)
    assert not world.is_free(near)
    assert world.is_free({Arm.LEFT: _q(primary, Arm.LEFT, [-0.2, 0.0, hi + 0.008])})
    world.set_clearance(0.0)
    assert world.is_free(near)


def test_a_grippers_bodies_are_those_that_carry_its_tcp_and_its_fingers() -> None:
    """The Panda's TCP link is a leaf beside its fingers under the hand: the gripper is the
    hand's subtree, so a closed grasp's fingers may touch the carried object."""
    from bidemosyn.errors import MissingExtraError

    try:
        robot = RobotModel.from_workcell("panda-pair")
    except MissingExtraError as exc:
        pytest.skip(str(exc))
    w = CollisionWorld(robot)
    m = w.model
    for a in (Arm.LEFT, Arm.RIGHT):
        names = {m.body(b).name for b in w._gripper_bodies[a]}
        side = a.value
        assert {f"{side}_panda_hand", f"{side}_panda_hand_tcp", f"{side}_panda_leftfinger", f"{side}_panda_rightfinger"} <= names
        assert f"{side}_panda_link7" not in names


def test_a_hand_in_the_table_is_bound_to_its_pose_but_a_link_on_an_obstacle_is_not(primary: RobotModel) -> None:
    world = CollisionWorld(primary)
    into = _q(primary, Arm.LEFT, [-0.2, 0.0, -0.03])  # fingers 3 cm into the table
    assert world.hand_bound({Arm.LEFT: into}, Arm.LEFT, 1e-3), "every IK branch of this TCP pose keeps the hand there"
    assert not world.hand_bound({Arm.LEFT: into}, Arm.LEFT, 0.5), "shallower than the margin: not proven"
    assert not world.hand_bound({Arm.RIGHT: primary.home(Arm.RIGHT)}, Arm.RIGHT, 1e-3), "free: nothing binds"
    # an obstacle round an arm link (the body of its second joint) collides with a link: another branch may clear it
    above = _q(primary, Arm.LEFT, [-0.2, 0.0, 0.3])
    m, d = world.model, world.data
    world.check({Arm.LEFT: above})
    link = int(m.jnt_bodyid[primary.arms[Arm.LEFT].joint_ids[2]])
    blocked = CollisionWorld(primary, [Obstacle.box("post", make_T(np.eye(3), d.xpos[link].copy()), [0.08, 0.08, 0.08])])
    assert not blocked.is_free({Arm.LEFT: above})
    assert not blocked.hand_bound({Arm.LEFT: above}, Arm.LEFT, 1e-3)
    assert world.hand_reach[Arm.LEFT] > 0.02


def test_an_arm_clearance_keeps_a_link_from_the_other_arm_but_not_from_the_table(primary: RobotModel) -> None:
    """With ``arm_clearance`` the right hand 3 mm beside the left arm's forearm is not free, 15
    mm is; two hands 3 mm apart are no clearance pair (a bimanual task brings them close), and so
    do the left hand 3 mm above the table and 3 mm above an obstacle (the margin counts
    between the arms only); a clearance set for a detour still counts for obstacles."""
    box = Obstacle.box("block", make_T(np.eye(3), [-0.2, 0.0, 0.03]), [0.06, 0.06, 0.03])
    plain = CollisionWorld(primary, [box])
    kept = CollisionWorld(primary, [box], arm_clearance=0.005)
    ql = _q(primary, Arm.LEFT, [0.0, 0.0, 0.15])

    def first_free(world: CollisionWorld, pose, hi: float = 0.25) -> float:
        """The smallest offset (m, below ``hi``) of ``pose(offset)`` at which ``world`` is
        free, within 0.1 mm."""
        lo = 0.0
        assert not world.is_free(pose(lo)) and world.is_free(pose(hi))
        for _ in range(14):
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if world.is_free(pose(mid)) else (mid, hi)
        return hi

    def beside(dy: float) -> dict[Arm, np.ndarray]:  # the right TCP dy beside the left one
        return {Arm.LEFT: ql, Arm.RIGHT: _q(primary, Arm.RIGHT, [0.0, 0.02 + dy, 0.15])}

    touch = first_free(plain, beside)
    hand = ("link6", "finger")  # the primary arm's bodies below its last joint
    near = kept.check(beside(touch + 0.003)).pairs  # hand beside hand: the wrists' links may count, never the hands
    assert not any(any(h in a for h in hand) and any(h in b for h in hand) for a, b in near), near
    plain.is_free({Arm.LEFT: ql})
    p_link = plain.data.xpos[plain.model.body("left_link4").id].copy()  # the left forearm's origin, world frame

    def at_link(dy: float) -> dict[Arm, np.ndarray]:  # the right TCP dy beside the left forearm
        return {Arm.LEFT: ql, Arm.RIGHT: _q(primary, Arm.RIGHT, p_link + [0.0, dy, 0.0])}

    touch = first_free(plain, at_link, 0.1)
    rep = plain.check(at_link(touch - 0.001))
    assert any("left_link" in a or "left_link" in b for a, b in rep.pairs), rep.pairs
    assert kept.is_free(at_link(touch + 0.015)) and not kept.is_free(at_link(touch + 0.003))  # an oblique approach
    assert plain.is_free(at_link(touch + 0.003))

    def above_box(dz: float) -> dict[Arm, np.ndarray]:
        return {Arm.LEFT: _q(primary, Arm.LEFT, [-0.2, 0.0, 0.06 + dz])}

    def above_table(dz: float) -> dict[Arm, np.ndarray]:
        return {Arm.LEFT: _q(primary, Arm.LEFT, [-0.45, 0.25, -0.03 + dz])}

    for pose in (above_box, above_table):
        h = first_free(plain, pose)
        assert kept.is_free(pose(h + 0.003))
    kept.set_clearance(0.005)
    assert not kept.is_free(above_box(first_free(plain, above_box) + 0.003))
