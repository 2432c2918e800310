"""pouring's checker counts the particles inside the mug, in a square mug's corners too; the
bottle pinch and pour follow the left hand and arm of the workcell."""

import mujoco
import numpy as np
import pytest

from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.tasks.pouring import particles_in_mug
from bidemosyn.twin.tasks.unscrew_pouring import DROP_R


def _drops_at(scene, p_world):
    m, d = scene.model, scene.data
    for b, p in zip(scene.particles, p_world):
        a = m.jnt_qposadr[m.body_jntadr[b]]
        d.qpos[a:a + 3] = np.asarray(p) - m.body_pos[b]
    mujoco.mj_forward(m, d)


def test_pouring_checker_counts_particles_inside_the_mug(make_scene):
    task, scene = get_task("pouring"), make_scene("pouring")
    assert not task.check_success(scene)  # all in the bottle
    mug = scene.objects["mug"].instance
    T = scene.object_pose("mug")
    centre = T[:3, 3] + T[:3, :3] @ [mug.axis_x, 0, 0]
    n = len(scene.particles)
    inside = [centre + [0, 0, -mug.height / 2 + 0.02 + 0.001 * k] for k in range(n)]
    outside = [centre + [0.3, 0.1, 0.01 * k] for k in range(n)]
    half = (n + 1) // 2
    _drops_at(scene, inside[:half] + outside[half:])
    assert task.check_success(scene)
    _drops_at(scene, inside[:half - 1] + outside[half - 1:])
    assert not task.check_success(scene)
    _drops_at(scene, [centre + [mug.inner_r + 0.01, 0, 0]] * n)  # just outside the wall
    assert not task.check_success(scene)


def test_drops_in_a_square_mugs_corners_stay_and_count(make_scene):
    scene = make_scene("unscrew+pouring", {"mug": "mug_square"})
    m, d = scene.model, scene.data
    mug = scene.objects["mug"].instance
    T = scene.object_pose("mug")
    c = mug.inner_r - DROP_R - 0.0005               # a drop touching both walls of a corner
    z = -mug.height / 2 + mug.wall + DROP_R + 0.002
    corners = [[mug.axis_x + sx * c, sy * c, z] for sx in (-1, 1) for sy in (-1, 1)]
    drops = scene.particles[:4]
    for b, p in zip(drops, corners):
        a = m.jnt_qposadr[m.body_jntadr[b]]
        d.qpos[a:a + 3] = T[:3, :3] @ p + T[:3, 3] - m.body_pos[b]
        d.qvel[m.jnt_dofadr[m.body_jntadr[b]]:][:3] = 0.0
    mujoco.mj_forward(m, d)
    before = particles_in_mug(scene)
    assert before == 4, f"drops in the bore's corners should count, got {before}"
    scene.step(int(0.5 / m.opt.timestep))
    z_mug = (np.linalg.inv(scene.object_pose("mug")) @ np.c_[d.xpos[drops], np.ones(4)].T)[2]
    assert (z_mug > -mug.height / 2 + mug.wall).all(), f"drops fell through the mug's bottom: z = {z_mug}"
    assert particles_in_mug(scene) == 4


def test_first_keypose_rises_only_where_its_move_from_home_would_hit_the_bottle(make_scene, builtin_scene):
    """The primary's script is the reference's (no lift); on the UR5 pair the low home turns
    the hand over the bottle near the base, so the left arm's first keypose rises, and then
    the move from home clears the bottle's box in every cell of its side."""
    from bidemosyn.twin.tasks.pouring import first_move_lift

    task = get_task("pouring")
    scene = make_scene("pouring")
    script = task.script(scene)
    assert [first_move_lift(scene, task, script, a) for a in ("left", "right")] == [0.0, 0.0]
    ur5 = builtin_scene("pouring", "ur5-pair")
    raw = task._fitted(ur5, (0.0, 0.0))
    lift = first_move_lift(ur5, task, raw, "left")
    assert lift > 0
    lifted = task.script(ur5)
    dz = lifted.keyposes[0].left.T_world_tcp[2, 3] - raw.keyposes[0].left.T_world_tcp[2, 3]
    assert abs(dz - lift) < 1e-9
    assert first_move_lift(ur5, task, lifted, "left") == 0.0


def test_the_bottle_tilts_clear_of_the_hovering_mug_with_a_wide_hand(monkeypatch, builtin_scene):
    """The Panda's hand is 0.21 m along its closing axis: rolled with the bottle at 60 deg,
    the reference's pour pose puts it into the hovering mug; the script raises that pose
    until the left arm (its IK there) keeps clear of the mug's box."""
    from bidemosyn.geometry import T_inv
    from bidemosyn.twin.tasks import pouring

    task = get_task("pouring")
    scene = builtin_scene("pouring", "panda-pair")
    real = task._script(scene, pouring.MUG_HOVER).keyposes
    monkeypatch.setattr(pouring.ArmClearance, "lift", lambda self, T: 0.0)
    plain = task._script(scene, pouring.MUG_HOVER).keyposes
    T_hover = real[7].right.T_world_tcp @ T_inv(real[3].right.T_world_tcp) @ scene.object_pose("mug")
    clear = pouring.ArmClearance(scene, "left", "mug", T_hover, np.asarray(scene.instance("mug").size) / 2, gripper=1.0)
    assert clear.touches(plain[8].left.T_world_tcp)
    assert not clear.touches(real[8].left.T_world_tcp)
    assert real[8].left.T_world_tcp[2, 3] > plain[8].left.T_world_tcp[2, 3]


def test_pouring_scene_on_aloha_rests_on_its_mesh_table(builtin_scene):
    """gym-aloha's table is a mesh in a body 0.6 m from the origin and its compiler takes
    inertia from geom groups 4-5 only: the twin's objects still get mass and rest on the top."""
    scene = builtin_scene("pouring", "aloha")
    wc = scene.workcell
    for name in scene.objects:
        b = scene.model.body(scene.objects[name].body).id
        assert scene.model.body_mass[b] > 0
        T = scene.object_pose(name)
        assert wc.workspace.contains(T[:2, 3])
        assert abs(T[2, 3] - wc.table_height - scene.instance(name).size[2] / 2) < 0.01


def test_the_pinch_keeps_the_side_approach_where_the_arm_reaches_it(make_scene):
    """On the primary the bottle is pinched at the reference height along +y, as written."""
    from bidemosyn.twin.tasks.pouring import BOTTLE_GRASP_Z, grasp_height, pinch_toward

    task, scene = get_task("pouring"), make_scene("pouring")
    assert grasp_height(scene, scene.instance("bottle").height, 1.0) == BOTTLE_GRASP_Z
    assert pinch_toward(scene, task, BOTTLE_GRASP_Z) is None
    gl = task.script(scene).keyposes[3].left.T_world_tcp
    np.testing.assert_allclose(gl[:3, 2], [0.0, 1.0, 0.0], atol=1e-12)


def test_a_hand_that_reaches_below_its_tcp_pinches_higher_and_turns_where_the_torso_blocks(builtin_scene):
    """Baxter's hand box reaches 0.06 m below its TCP and its torso stands 0.35 m behind the
    workspace: the pinch rises until the hand keeps ``HAND_CLEAR`` off the table, and turns
    toward the arm's own side, where the arm reaches it without collision."""
    from bidemosyn.demo import Arm
    from bidemosyn.robot.collision import CollisionWorld
    from bidemosyn.twin.tasks.pouring import BOTTLE_GRASP_Z, HAND_CLEAR, _ik_solver, grasp_height, pinch_toward
    from bidemosyn.twin.tasks.poses import hand_low

    task, scene = get_task("pouring"), builtin_scene("pouring", "baxter")
    from bidemosyn.twin.objects import get_instance

    scale = scene.instance("bottle").height / get_instance(scene.instances["bottle"]).height
    z = grasp_height(scene, scene.instance("bottle").height, scale)
    assert z > BOTTLE_GRASP_Z * scale
    assert z < scene.instance("bottle").height
    gl = task.script(scene).keyposes[3].left.T_world_tcp
    assert gl[2, 3] == np.float64(scene.workcell.table_height + z)
    assert hand_low(scene, "left", gl) >= scene.workcell.table_height + HAND_CLEAR - 1e-9
    toward = pinch_toward(scene, task, z)
    assert toward is not None and abs(toward) < np.pi / 2
    np.testing.assert_allclose(gl[:3, 2], [np.cos(toward), np.sin(toward), 0.0], atol=1e-12)
    solver = _ik_solver(scene)
    world = CollisionWorld(solver.robot)
    world.set_gripper(Arm.LEFT, 0.0)
    res = solver.solve(Arm.LEFT, gl, scene.joints("left"), is_free=lambda q: world.is_free({Arm.LEFT: q}))
    assert res.success


def test_the_pour_is_a_roll_about_the_pinch_approach_toward_the_mug():
    from bidemosyn.geometry import rot_y
    from bidemosyn.twin.tasks.pouring import pour_tilt

    assert np.array_equal(pour_tilt(None, 105.0), rot_y(np.deg2rad(105.0)))
    for toward in (np.pi / 2, -np.pi / 2, np.pi / 4, 0.3):
        R = pour_tilt(toward, 105.0)
        axis = np.array([np.cos(toward), np.sin(toward), 0.0])
        np.testing.assert_allclose(R @ axis, axis, atol=1e-12)  # the approach axis stays put
        mouth = R @ [0.0, 0.0, 1.0]
        assert mouth[0] > 0 and mouth[2] == pytest.approx(np.cos(np.deg2rad(105.0)))
    np.testing.assert_allclose(pour_tilt(np.pi / 2, 60.0), rot_y(np.deg2rad(60.0)), atol=1e-12)


def test_the_bottle_turns_with_a_turned_pinch_in_the_demo_and_in_every_sampled_scene(builtin_scene):
    """A square bottle meets Baxter's 45-deg pinch face on: the demo's bottle and each sampled
    one stand turned by the pinch's turn; on the primary nothing turns."""
    from bidemosyn.twin.sampler import sample_scenes
    from bidemosyn.twin.tasks.pouring import grasp_height, pinch_toward
    from bidemosyn.workcell import load_workcell

    task = get_task("pouring")
    primary = load_workcell("primary")
    assert task.placement_yaw(primary, "bottle") == 0.0 and task.placement_yaw(primary, "mug") == 0.0
    assert all(s.placement["bottle"].yaw == 0.0 for s in sample_scenes(task, primary, count=3, seed=0))
    scene = builtin_scene("pouring", "baxter")
    wc = scene.workcell
    turn = task.placement_yaw(wc, "bottle")
    from bidemosyn.twin.objects import get_instance

    b = scene.instance("bottle")
    toward = pinch_toward(scene, task, grasp_height(scene, b.height, b.height / get_instance(scene.instances["bottle"]).height))
    assert turn == pytest.approx(toward - np.pi / 2) and turn != 0.0
    assert scene.placement["bottle"].yaw == pytest.approx(turn) and scene.placement["mug"].yaw == 0.0
    assert all(s.placement["bottle"].yaw == pytest.approx(turn) for s in sample_scenes(task, wc, count=3, seed=0))


def test_pitched_turns_only_a_horizontal_approach_down_about_its_tcp():
    from bidemosyn.geometry import make_T
    from bidemosyn.twin.tasks.poses import down, side
    from bidemosyn.twin.tasks.pouring import pitched

    T = side("left", np.array([0.1, 0.2, 0.3]), np.pi / 2)
    P = pitched(T, 30.0)
    np.testing.assert_allclose(P[:3, 3], T[:3, 3])
    np.testing.assert_allclose(P[:3, 2], [0.0, np.cos(np.deg2rad(30.0)), -np.sin(np.deg2rad(30.0))], atol=1e-12)
    np.testing.assert_allclose(P[:3, 0], T[:3, 0], atol=1e-12)  # the fingers still close across the approach, horizontally
    assert pitched(T, 0.0) is T
    top = down("left", np.array([0.0, 0.0, 0.2]))
    assert pitched(top, 30.0) is top
    assert pitched(make_T(p=[0.0, 0.0, 0.0]), 30.0)[2, 2] == 1.0  # z up: not horizontal either


def test_the_first_keypose_points_down_where_a_horizontal_one_is_blocked(make_scene, builtin_scene):
    """On the primary the first keypose keeps the reference's horizontal pinch (no cell
    blocks it). ALOHA's left wrist reaches the horizontal pinch high above the bottle in few
    cells and its home stands above the bottle: pointed down, the first keypose and the move
    on to the next are blocked in fewer cells than the horizontal one at its best lift."""
    from bidemosyn.twin.tasks.pouring import FirstMoveCheck, first_move_lift, first_move_pitch, pitched

    task = get_task("pouring")
    scene = make_scene("pouring")
    script = task.script(scene)
    assert first_move_pitch(scene, task, script, "left", 0.0) == (0.0, 0.0)
    aloha = builtin_scene("pouring", "aloha")
    raw = task._fitted(aloha, (0.0, 0.0))
    lift = first_move_lift(aloha, task, raw, "left")
    deg, dz = first_move_pitch(aloha, task, raw, "left", lift)
    assert deg > 0
    check = FirstMoveCheck(aloha, task, raw, "left")
    T0 = raw.keyposes[0].left.T_world_tcp
    assert check.blocked(pitched(T0, deg), dz, then_next=True) < check.blocked(T0, lift, then_next=True)
    first = task.script(aloha).keyposes[0].left.T_world_tcp
    assert first[2, 2] == pytest.approx(-np.sin(np.deg2rad(deg)), abs=1e-9)  # the approach points down
    assert first[2, 3] == pytest.approx(T0[2, 3] + dz, abs=1e-9)


def test_the_second_keypose_turns_half_way_down_with_a_pitched_first(make_scene, builtin_scene):
    """The hand turns from the pitched first keypose to the level approach in two equal
    steps: on ALOHA a level second keypose is out of the wrist's reach in the row nearest
    the camera (the executor's IK then flips the wrist onto the other branch, which the
    carry cannot leave without sweeping the fingers through the table); half way down it is
    reached, on the first keypose's branch, in more cells. On the primary both are level."""
    from bidemosyn.geometry import make_T
    from bidemosyn.twin.executor import ExecutorConfig
    from bidemosyn.twin.tasks.pouring import SECOND_PITCH_SHARE, _ik_solver

    task = get_task("pouring")
    primary = task.script(make_scene("pouring")).keyposes
    assert primary[1].left.T_world_tcp[2, 2] == pytest.approx(0.0, abs=1e-9)
    aloha = builtin_scene("pouring", "aloha")
    kps = task.script(aloha).keyposes
    T0, T1, T2 = (kps[i].left.T_world_tcp for i in range(3))
    pitch0, pitch1 = (np.degrees(np.arcsin(-T[2, 2])) for T in (T0, T1))
    assert pitch0 > 0 and pitch1 == pytest.approx(SECOND_PITCH_SHARE * pitch0, abs=1e-6)
    solver, home, T_obj = _ik_solver(aloha), aloha.joints("left"), aloha.object_pose("bottle")
    jump = ExecutorConfig().branch_jump

    def reached(T_second: np.ndarray) -> int:
        n = 0
        for c in task.grid.centres(aloha.workcell.workspace, "left"):
            d = np.array([c[0] - T_obj[0, 3], c[1] - T_obj[1, 3], 0.0])
            r0 = solver.solve("left", make_T(T0[:3, :3], T0[:3, 3] + d), home)
            r1 = solver.solve("left", make_T(T_second[:3, :3], T_second[:3, 3] + d), np.asarray(r0.q))
            n += bool(r0.success and r1.success and np.max(np.abs(np.asarray(r1.q) - np.asarray(r0.q))) < jump)
        return n

    assert reached(T1) > reached(make_T(T2[:3, :3], T1[:3, 3]))
