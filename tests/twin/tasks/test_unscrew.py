"""unscrew's checker: the cap released, turned off its thread and lifted."""

from __future__ import annotations
import mujoco
import numpy as np
import pytest
from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.thread import engaged


@pytest.mark.parametrize("released, turns, lift, expected", [
    (True, 1.0, 0.03, True),     # unscrewed and lifted off
    (True, 1.0, 0.0, False),     # loose but still on the neck
    (False, 0.5, 0.002, False),  # half a turn: still threaded
    (True, 0.5, 0.03, False),    # released without the required turns
])
def test_unscrew_checker(make_scene, released, turns, lift, expected):
    task, scene = get_task("unscrew"), make_scene("unscrew")
    assert not task.check_success(scene)
    th = scene.threads["bottle"]
    scene.data.qpos[th.qadr_turn] = 2 * np.pi * turns
    scene.data.qpos[th.qadr_rise] = lift
    if released:
        scene.data.eq_active[th.eq_ids] = 0
    mujoco.mj_forward(scene.model, scene.data)
    assert engaged(scene.data, th) is not released
    assert task.check_success(scene) is expected


# --- the script fitted to the workcell's arms --------------------------------------------

from bidemosyn.twin.tasks import unscrew as U  # noqa: E402
from bidemosyn.twin.tasks.poses import palm_points, tip_offset  # noqa: E402


def test_primary_keeps_the_reference_grasp_hold_point_and_waiting_pose(make_scene):
    scene = make_scene("unscrew")
    T_b, b = scene.object_pose("bottle"), scene.instance("bottle")
    assert U.grasp_pitch(scene, T_b, b) == (U.PITCH_DEG, U.GRASP_Z)
    assert np.array_equal(U.waiting_pose(scene, "right"), scene.tcp_pose("right"))  # already off the workspace
    script = get_task("unscrew").script(scene)
    hold = script.keyposes[U.FIRST_HOLD_KEYPOSE + 1].right.T_world_tcp  # above the cap at the hold point
    assert np.allclose(hold[:2, 3], U.at(scene, U.HOLD_XY), atol=1e-3)  # the settled bottle leans a little


def test_palm_points_leave_out_the_fingers(make_scene):
    scene = make_scene("unscrew")
    pts = palm_points(scene, "left")
    assert len(pts) > 100
    # the primary's fingers reach 56 mm behind the TCP; its hand (link6 boxes) starts there
    assert pts[:, 2].max() == pytest.approx(-0.056, abs=1e-6)


def test_the_palm_gap_shrinks_as_the_grasp_steepens(make_scene):
    scene = make_scene("unscrew")
    T_b, b = scene.object_pose("bottle"), scene.instance("bottle")
    p = [T_b[0, 3], T_b[1, 3], U.GRASP_Z]
    gaps = [U.palm_gap(scene, U.left_grasp(p, 0.0, pitch), T_b, b) for pitch in (0, 20, 40, 50, 70)]
    assert all(a > c for a, c in zip(gaps, gaps[1:]))
    assert gaps[3] >= U.PALM_CLEARANCE > gaps[4]  # 50 deg clears on the primary, 70 deg would not


def test_handoff_check_finds_a_cap_pushed_into_the_left_hand(make_scene):
    scene = make_scene("unscrew")
    script = get_task("unscrew").script(scene)
    check = U._HandOff.of(scene)
    assert check.feasible(script, U.FIRST_HOLD_KEYPOSE)
    assert not check.feasible(U.with_cap_at(script, -0.12), U.FIRST_HOLD_KEYPOSE)


def test_panda_grasps_flatter_and_deeper(builtin_scene):
    scene = builtin_scene("unscrew", "panda-pair")
    T_b, b = scene.object_pose("bottle"), scene.instance("bottle")
    pitch, z = U.grasp_pitch(scene, T_b, b)
    assert pitch < U.PITCH_DEG and z >= U.GRASP_Z
    tip = tip_offset(scene, "left")
    assert tip < 0  # its finger tips reach less far past the TCP
    top = [T_b[0, 3], T_b[1, 3], z]
    assert U.palm_gap(scene, U.left_grasp(top, tip, U.PITCH_DEG), T_b, b) < U.PALM_CLEARANCE
    assert U.palm_gap(scene, U.left_grasp(top, tip, pitch), T_b, b) >= U.PALM_CLEARANCE


def test_ur5_right_arm_waits_on_the_workspace_edge(builtin_scene):
    scene = builtin_scene("unscrew", "ur5-pair")
    T = U.waiting_pose(scene, "right")
    ws = scene.workcell.workspace
    assert T[0, 3] == pytest.approx(ws.center[0] + ws.size[0] / 2)
    assert np.allclose(T[:3, :3], scene.tcp_pose("right")[:3, :3]) and T[2, 3] == scene.tcp_pose("right")[2, 3]


def test_placements_follow_the_grasp_over_the_grid(make_scene):
    scene, task = make_scene("unscrew"), get_task("unscrew")
    script = task.script(scene)
    check = U._HandOff.of(scene)
    paths = check.placements(scene, task, script, U.FIRST_HOLD_KEYPOSE, "bottle")
    assert len(paths) == task.grid.cells  # the primary reaches every cell
    assert all(len(p) == U.FIRST_HOLD_KEYPOSE for p in paths)
    # the left TCP at the grasp follows the cell centre; the right arm waits where it is
    centres = task.grid.centres(scene.workcell.workspace, "all")
    robot = check.solver.robot
    grasp = [robot.fk(U.Arm.LEFT, p[3][U.Arm.LEFT])[:2, 3] for p in paths]
    T_b = scene.object_pose("bottle")
    d0 = script.keyposes[3].left.T_world_tcp[:2, 3] - T_b[:2, 3]
    assert np.allclose(np.linalg.norm(np.array(grasp) - centres, axis=1), np.linalg.norm(d0), atol=2e-3)
    arrivals = check.arrivals(paths)
    assert 1 <= len(arrivals) <= len(paths)
    for i, a in enumerate(arrivals):
        for b in arrivals[i + 1:]:
            assert any(np.max(np.abs(a[s] - b[s])) >= U.SAME_BRANCH_RAD for s in a)
    assert all(check.feasible(script, U.FIRST_HOLD_KEYPOSE, a, scene) for a in arrivals)  # the primary's hold fits all


def test_aloha_right_arm_waits_beyond_the_workspace_edge(builtin_scene):
    scene, task = builtin_scene("unscrew", "aloha"), get_task("unscrew")
    check = U._HandOff.of(scene)
    script = task.script(scene)
    ws = scene.workcell.workspace
    edge = ws.center[0] + ws.size[0] / 2
    home = scene.tcp_pose("right")
    assert home[0, 3] < edge  # ALOHA's right arm is at home inside the workspace
    # the edge point itself is out of its reach clear of itself; a step beyond it is not
    assert np.array_equal(U.waiting_pose(scene, "right"), U.waiting_pose(scene, "right", [], script))
    wait = script.keyposes[0].right.T_world_tcp
    assert wait[0, 3] > edge and np.allclose(wait[:3, :3], home[:3, :3])
    paths = check.placements(scene, task, script, U.FIRST_HOLD_KEYPOSE, "bottle")
    q_wait = check.solver.solve(U.Arm.RIGHT, wait, check.home[U.Arm.RIGHT]).q
    assert check.clear_of(paths, script, U.Arm.RIGHT, np.asarray(q_wait)) == len(paths) > 0


def test_prism_width_runs_from_across_the_faces_to_across_the_corners():
    from bidemosyn.twin.shapes import prism_width

    assert prism_width(0, 0.02, 0.7) == pytest.approx(0.04)
    assert prism_width(4, 0.024, 0.0) == pytest.approx(0.048)
    assert prism_width(4, 0.024, np.pi / 4) == pytest.approx(0.048 * np.sqrt(2))
    assert prism_width(4, 0.024, np.deg2rad(30)) == pytest.approx(0.024 * (np.cos(np.pi / 6) + np.sin(np.pi / 6)) * 2)
    assert prism_width(8, 0.03, np.pi / 8) == pytest.approx(0.06 / np.cos(np.pi / 8))
    assert prism_width(8, 0.03, np.pi / 2) == pytest.approx(0.06)


@pytest.mark.parametrize("platform, turned", [("primary", False), ("baxter", True)])
def test_a_square_bottle_stands_face_on_to_a_pinch_it_would_not_fit_across(builtin_scene, platform, turned):
    """The 48 mm square bottle pinched 30 deg off its faces spans 65.6 mm: the primary holds
    up to 75 mm and keeps the bottle as placed; Baxter's left gripper holds 52.7 mm, so the
    bottle stands turned until its faces meet the pinch."""
    from bidemosyn.twin.objects.capped_bottle import CappedBottle
    from bidemosyn.twin.shapes import prism_width
    from bidemosyn.twin.tasks.object_fit import arm_grasp_range

    task = get_task("unscrew")
    scene = builtin_scene("unscrew", platform)
    wc = scene.workcell
    turn = task.placement_yaw(wc, "bottle")
    assert (turn != 0.0) is turned
    most = arm_grasp_range(wc, "left").most
    closing = np.deg2rad(U.APPROACH_DEG + 90)
    for name in ("cbottle_square", "cbottle_octo", "cbottle_round"):
        b = U.fitted_instances(task, wc, {"bottle": name})["bottle"]
        assert isinstance(b, CappedBottle)
        assert prism_width(b.sides, b.radius, closing - turn) <= most + 1e-9
    square = U.fitted_instances(task, wc, {"bottle": "cbottle_square"})["bottle"]
    assert (prism_width(4, square.radius, closing) > most) is turned
    T = scene.object_pose("bottle")  # the demo's bottle stands turned too
    assert np.arctan2(T[1, 0], T[0, 0]) == pytest.approx(turn, abs=0.02)


# --- the carry and hold turned with the grasp (unscrew_carry) ----------------------------

from bidemosyn.twin.tasks import unscrew_carry as C  # noqa: E402


def test_a_turn_about_the_bottle_axis_keeps_the_axis_and_turns_the_hand(make_scene):
    from bidemosyn.geometry import make_T, rot_z, transform_points

    scene = make_scene("unscrew")
    script = get_task("unscrew").script(scene)
    held = [k for k, an in enumerate(script.anchors) if an[0] == C.held_anchor("bottle")]
    assert held[0] == U.FIRST_HOLD_KEYPOSE and held[-1] == len(script.keyposes) - 1
    axis = np.array([0.03, -0.05])
    turned = C.turned_about(script.keyposes, held, axis, np.deg2rad(-60))
    for k in range(len(script.keyposes)):
        a, b = script.keyposes[k].left.T_world_tcp, turned[k].left.T_world_tcp
        assert np.array_equal(script.keyposes[k].right.T_world_tcp, turned[k].right.T_world_tcp)
        if k not in held:
            assert np.array_equal(a, b)
            continue
        assert C.grasp_turn(turned, script, k) == pytest.approx(np.deg2rad(-60))
        p = np.array([[axis[0], axis[1], 0.2]])  # a point on the axis, carried by the hand, stays
        assert np.allclose(transform_points(b @ np.linalg.inv(a), p), p)
        assert np.allclose(b, make_T(p=[*axis, 0]) @ make_T(rot_z(np.deg2rad(-60))) @ make_T(p=[-axis[0], -axis[1], 0]) @ a)


def test_the_base_rim_rides_with_the_hand_from_the_grasp(make_scene):
    """At the demo's grasp the rim of the bottle's base is on the table; 3 cm higher (the
    lift), 3 cm above it."""
    scene = make_scene("unscrew")
    script = get_task("unscrew").script(scene)
    grasp = next(k for k, kp in enumerate(script.keyposes) if kp.left.gripper)
    goals = C.executor_goals(scene, script.keyposes, grasp + 2)
    assert goals is not None
    rim = C.base_rim_in_hand(scene, script.keyposes[grasp].left.T_world_tcp, "bottle")
    q_grasp, q_lift = goals[grasp]["left"], goals[grasp + 1]["left"]
    assert C.lowest_on_move(scene, "left", q_grasp, q_grasp, rim) == pytest.approx(0.0, abs=2e-3)
    assert C.lowest_on_move(scene, "left", q_lift, q_lift, rim) == pytest.approx(0.03, abs=2e-3)
    assert C.lowest_on_move(scene, "left", q_grasp, q_lift, rim) == pytest.approx(0.0, abs=2e-3)


def test_the_demo_keeps_its_carry_in_its_own_scene(make_scene):
    scene = make_scene("unscrew")
    task = get_task("unscrew")
    script = task.script(scene)
    assert C.grasp_turn(script.keyposes, script, U.FIRST_HOLD_KEYPOSE - 1) == pytest.approx(0.0, abs=1e-12)
    out = C.turned_carry(scene, list(script.keyposes), script, "bottle", U._HandOff.of(scene).feasible)
    assert all(np.array_equal(a.left.T_world_tcp, b.left.T_world_tcp) for a, b in zip(out, script.keyposes))


@pytest.mark.parametrize("platform", ["primary", "baxter"])
def test_the_approach_comes_down_beside_the_bottle_within_half_the_fingers_margin(builtin_scene, platform):
    """The reference's fingers have 9 mm to either side of the bottle and keep the 3 cm
    approach lift; Baxter's 2.5 mm, across which that lift's joint move strays 1.9 mm: its
    approach comes in lower."""
    scene, task = builtin_scene("unscrew", platform), get_task("unscrew")
    T_b, b = scene.object_pose("bottle"), scene.instance("bottle")
    pitch, z = U.grasp_pitch(scene, T_b, b)
    gl = U.left_grasp([T_b[0, 3], T_b[1, 3], scene.workcell.table_height + z], tip_offset(scene, "left"), pitch)

    def build(h):
        return task._script(scene, T_b, b, gl, U.at(scene, U.HOLD_XY), scene.tcp_pose("right"), approach_lift=h)

    margin = U.side_margin(scene, b)
    lift = U.approach_lift(scene, build, T_b, b)
    assert U.approach_drift(scene, build(lift), U.APPROACH_KEYPOSE, T_b) <= margin / 2
    if platform == "primary":
        assert margin == pytest.approx(0.009, abs=1e-4) and lift == U.APPROACH_LIFT
    else:
        assert margin == pytest.approx(0.0025, abs=1e-4) and 0 < lift < U.APPROACH_LIFT
        assert U.approach_drift(scene, build(U.APPROACH_LIFT), U.APPROACH_KEYPOSE, T_b) > margin / 2
