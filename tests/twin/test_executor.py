import numpy as np

from bidemosyn.demo import ArmState, Keypose
from bidemosyn.geometry import make_T
from bidemosyn.twin.executor import ExecutorConfig, Failure, choose_branches, execute, ik_solver, solve_ik
from bidemosyn.twin.tasks.poses import down


def _both(scene, left, right, lg=0, rg=0):
    return Keypose(0.0, ArmState(left, lg), ArmState(right, rg))


def _home_tcps(scene):
    return scene.tcp_pose("left"), scene.tcp_pose("right")


def test_unreachable_pose_is_an_ik_failure(make_scene):
    scene = make_scene("plugpen")
    left, right = _home_tcps(scene)
    res = execute(scene, [_both(scene, make_T(p=[2.0, 0, 0.3]), right)])
    assert not res.ok and res.failure is Failure.IK and res.keypose == 0
    assert "left" in res.detail


def test_driving_the_fingers_into_the_table_is_a_collision(make_scene):
    scene = make_scene("plugpen")
    _, right = _home_tcps(scene)
    res = execute(scene, [_both(scene, down("left", [-0.2, -0.2, 0.06]), right),
                          _both(scene, down("left", [-0.2, -0.2, 0.0]), right)])
    assert not res.ok and res.failure in (Failure.COLLISION, Failure.BLOCKED) and res.keypose == 1
    if res.failure is Failure.COLLISION:
        assert "table" in res.detail


def test_arms_meeting_is_an_arm_arm_collision(make_scene):
    scene = make_scene("plugpen")
    p = [0.0, -0.15, 0.25]
    res = execute(scene, [_both(scene, down("left", p), down("right", p))])
    assert not res.ok and res.failure is Failure.COLLISION and "arm-arm" in res.detail


def test_free_motion_tracks_the_keyposes_and_reports_success(make_scene):
    scene = make_scene("plugpen")
    targets = [down("left", [-0.25, 0.0, 0.25]), down("right", [0.25, 0.1, 0.2])]
    res = execute(scene, [_both(scene, *targets, 1, 0)])
    assert res.ok and res.failure is None and res.sim_time > 0.3
    for arm, T in zip(("left", "right"), targets):
        assert np.linalg.norm(scene.tcp_pose(arm)[:3, 3] - T[:3, 3]) < 0.003
    assert scene.data.ctrl[scene.arms["left"].gripper] == 1  # the binary command was applied


def test_objects_move_only_through_contact(make_scene):
    """Executing a motion that never touches the objects leaves them where they were."""
    scene = make_scene("plugpen")
    before = {n: scene.object_pose(n) for n in scene.objects}
    res = execute(scene, [_both(scene, down("left", [-0.2, -0.25, 0.3]), down("right", [0.2, -0.25, 0.3]), 1, 1)])
    assert res.ok
    for n, T in before.items():
        assert np.allclose(scene.object_pose(n)[:3, 3], T[:3, 3], atol=1e-3)


def _start(scene):
    return {a: scene.data.ctrl[scene.arms[a].actuators].copy() for a in scene.arms}


def test_a_short_free_move_keeps_its_ik_solution(make_scene):
    scene = make_scene("plugpen")
    start = _start(scene)
    targets = {"left": down("left", [-0.25, 0.0, 0.25]), "right": scene.tcp_pose("right")}
    goal = {a: solve_ik(scene, a, targets[a], start[a]).q for a in start}
    chosen = choose_branches(scene, start, goal, targets, {"left": 0, "right": 0}, ExecutorConfig())
    for a in start:
        assert np.array_equal(chosen[a], goal[a])


def test_a_branch_jump_is_replaced_by_a_short_free_solution_of_the_same_pose(make_scene):
    """A far IK solution of the keypose (a joint more than a quarter turn from the current
    targets) gives way to a solution of the same TCP pose reached by a short free move."""
    scene = make_scene("plugpen")
    cfg = ExecutorConfig()
    start = _start(scene)
    T = down("left", [-0.25, 0.0, 0.25])
    ik = ik_solver(scene)
    far = ik.solve("left", T, start["left"],
                   is_free=lambda q: np.abs(q - start["left"]).max() > 2 * cfg.branch_jump)
    assert far.success  # the arm reaches this pose on a far branch too
    targets = {"left": T, "right": scene.tcp_pose("right")}
    goal = {"left": np.asarray(far.q), "right": start["right"]}
    chosen = choose_branches(scene, start, goal, targets, {"left": 0, "right": 0}, cfg)
    assert np.abs(chosen["left"] - start["left"]).max() <= cfg.branch_jump
    assert np.allclose(ik.robot.fk("left", chosen["left"]), T, atol=1e-3)
    assert np.array_equal(chosen["right"], start["right"])


def test_a_colliding_goal_gives_way_to_a_free_solution_of_the_same_pose(builtin_scene):
    """Baxter lifting a marker grasped in front of its torso: the IK solution nearest the
    grasp puts the left forearm 35 mm into the head's collision geom. Among the other
    solutions of the same TCP pose, the search keeps those that are free where they end,
    so a free one replaces it."""
    from bidemosyn.demo import Arm
    from bidemosyn.twin.executor import collision_world

    scene = builtin_scene("plugpen", "baxter")
    world, robot = collision_world(scene), ik_solver(scene).robot
    start = _start(scene)
    start["left"] = np.array([-0.92, -1.13, -0.39, 2.44, 0.51, 0.34, -2.81])  # at the grasp
    into_head = np.array([-0.5, -1.59, -0.86, 2.35, -0.02, 0.8, -2.4])  # the lift's nearest solution
    report = world.check({Arm.LEFT: into_head, Arm.RIGHT: start["right"]})
    assert not report.free and any("head" in n for p in report.pairs for n in p)
    T = robot.fk("left", into_head)
    targets = {"left": T, "right": scene.tcp_pose("right")}
    goal = {"left": into_head, "right": start["right"]}
    chosen = choose_branches(scene, start, goal, targets, {"left": 1, "right": 0}, ExecutorConfig())
    assert world.is_free({Arm.LEFT: chosen["left"], Arm.RIGHT: chosen["right"]})
    assert np.allclose(robot.fk("left", chosen["left"]), T, atol=1e-3)
    assert np.array_equal(chosen["right"], start["right"])


def test_the_first_branch_is_chosen_for_the_keyposes_that_follow(builtin_scene):
    """ALOHA's ViperX holding a horizontal pinch: the pose beside the mug (``later``) has one
    IK solution within the wrist's limits, and the first pose's solution nearest home lies on
    the other wrist branch, so the nearest chain turns the wrist through a half turn with the
    bottle in the hand. The first keypose's other branch, reached by a free move from home,
    takes its place: the chain through the later pose then turns no joint past
    ``branch_jump``."""
    from bidemosyn.twin.executor import branch_ahead, chain_jumps

    scene = builtin_scene("pouring", "aloha")
    cfg, robot = ExecutorConfig(), ik_solver(scene).robot
    start = _start(scene)
    first = robot.fk("left", np.array([-0.13, 0.5, 0.21, -1.66, -1.67, 0.86]))
    later = robot.fk("left", np.array([-0.43, 0.77, -0.05, 1.28, 1.89, -2.34]))
    kps = [_both(scene, first, scene.tcp_pose("right")), _both(scene, later, scene.tcp_pose("right"), 1, 0)]
    goal = {a: solve_ik(scene, a, kps[0].arm(a).T_world_tcp, start[a]).q for a in start}
    assert chain_jumps(scene, "left", goal["left"], [later], cfg.branch_jump)[0] == 1  # the nearest flips the wrist
    chosen = branch_ahead(scene, start, goal, kps, {"left": 0, "right": 0}, cfg)
    assert chain_jumps(scene, "left", chosen["left"], [later], cfg.branch_jump)[0] == 0
    assert np.allclose(robot.fk("left", chosen["left"]), first, atol=1e-3)
    assert np.array_equal(chosen["right"], goal["right"])
