"""Eq. 11 / Eq. 12 alignment on a hand-made pouring demo."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.align import AlignParams, ObjectPose, T_demo_capture, align_keyposes, instance_offset
from bidemosyn.deconstruct import deconstruct
from bidemosyn.geometry import make_T, rot_z, T_inv
from tests.factories import DemoBuilder, approach_grasp_lift


@pytest.fixture
def pouring():
    b = DemoBuilder([("bottle", "left"), ("mug", "right")], task="pouring")
    approach_grasp_lift(b, "left", (0.1, 0.05, -0.2))  # 0..4
    approach_grasp_lift(b, "right", (-0.1, -0.05, -0.2))  # 4..8
    b.both((0.15, 0, 0.1), (-0.1, 0, 0.05))  # 8..9
    demo = b.build()
    objs = {
        "bottle": ObjectPose(make_T(p=demo.keyposes[2].left.position - [0, 0, 0.06]), np.array([0.06, 0.06, 0.2])),
        "mug": ObjectPose(make_T(p=demo.keyposes[6].right.position), np.array([0.08, 0.08, 0.1])),
    }
    return demo, deconstruct(demo), objs


def test_identity_scene_gives_the_demo(pouring):
    demo, deco, objs = pouring
    out = align_keyposes(demo.keyposes, deco, objs, objs)
    for a, b in zip(out, demo.keyposes):
        assert np.allclose(a.left.T_world_tcp, b.left.T_world_tcp) and np.allclose(a.right.T_world_tcp, b.right.T_world_tcp)


def test_moved_objects_move_variable_blocks_only(pouring):
    demo, deco, objs = pouring
    T_move = make_T(rot_z(0.4), [0.05, -0.08, 0.0])
    moved = dict(objs, bottle=ObjectPose(T_move @ objs["bottle"].T_world_obj, objs["bottle"].size))
    out = align_keyposes(demo.keyposes, deco, objs, moved)
    T_dc = T_demo_capture(objs["bottle"], moved["bottle"])
    assert np.allclose(T_dc, T_move)
    for k in range(0, 5):  # the left start state, approach, grasp and lift follow the bottle
        assert np.allclose(out[k].left.T_world_tcp, T_move @ demo.keyposes[k].left.T_world_tcp)
    for k in range(5, 9):  # the left arm stays where it lifted the bottle
        assert np.allclose(out[k].left.T_world_tcp, out[4].left.T_world_tcp)
    for k in range(5, 9):  # the mug did not move
        assert np.allclose(out[k].right.T_world_tcp, demo.keyposes[k].right.T_world_tcp)
    # carrying to the pour pose is world-anchored: the demo pose
    assert np.allclose(out[9].left.T_world_tcp, demo.keyposes[9].left.T_world_tcp)
    assert out[3].left.gripper == 1 and out[2].left.gripper == 0


def test_instance_offset_scales_with_position_in_box():
    demo = ObjectPose(np.eye(4), np.array([0.06, 0.06, 0.20]))
    taller = ObjectPose(make_T(p=[0, 0, 0.02]), np.array([0.06, 0.06, 0.24]))
    top_grasp = make_T(p=[0, 0, 0.10 + 0.02])  # at the top of the demo box, aligned by Eq. 11
    shifted = instance_offset(top_grasp, demo, taller, lam=1.0)
    assert np.isclose(shifted[2, 3], 0.10 + 0.02 + 0.02)  # centre rise + half the height gain
    mid = instance_offset(make_T(p=[0, 0, 0.02]), demo, taller, lam=1.0)
    assert np.isclose(mid[2, 3], 0.02)
    with pytest.raises(ValueError, match="lambda"):
        AlignParams(lam=-1)


def test_carry_compensation_keeps_object_on_demo_path(pouring):
    demo, deco, objs = pouring
    bigger = dict(objs, bottle=ObjectPose(objs["bottle"].T_world_obj, np.array([0.06, 0.06, 0.28])))
    out = align_keyposes(demo.keyposes, deco, objs, bigger)
    grasp_demo, grasp_cap = demo.keyposes[3].left.T_world_tcp, out[3].left.T_world_tcp
    obj_in_hand_demo = T_inv(grasp_demo) @ objs["bottle"].T_world_obj
    obj_in_hand_cap = T_inv(grasp_cap) @ bigger["bottle"].T_world_obj
    carried_demo = demo.keyposes[9].left.T_world_tcp @ obj_in_hand_demo
    carried_cap = out[9].left.T_world_tcp @ obj_in_hand_cap
    assert np.allclose(carried_demo, carried_cap)
    assert not np.allclose(out[9].left.T_world_tcp, demo.keyposes[9].left.T_world_tcp)


def test_acting_on_an_object_the_other_arm_carries_follows_its_size():
    """Unscrew with a lifted bottle: the right arm grips the cap of the bottle the left arm
    carries, so a taller bottle moves the cap grasp with the bottle and by its extra half height."""
    b = DemoBuilder([("bottle", "left")], task="unscrew")
    approach_grasp_lift(b, "left", (0.15, 0.0, -0.25), lift=0.1)  # 0..4, grasp at mid-height
    b.move("right", dp=(-0.55, 0.0, 0.0))  # 4..5 above the cap
    b.grip("right", 1)  # 5..6 takes the cap of the carried bottle
    b.move("right", rot=(0, 0, np.pi / 2))  # 6..7 twist
    demo = b.build()
    deco = deconstruct(demo)
    assert deco.arm_label(5, "right").rule == "handover" and deco.arm_label(5, "right").obj == "bottle"
    T_b = make_T(p=demo.keyposes[3].left.position)
    objs = {"bottle": ObjectPose(T_b, np.array([0.06, 0.06, 0.20]))}
    taller = {"bottle": ObjectPose(make_T(p=T_b[:3, 3] + [0, 0, 0.02]), np.array([0.06, 0.06, 0.24]))}
    demo_top = demo.keyposes[6].right.position
    assert demo_top[2] > T_b[2, 3] + 0.1  # the cap grasp lies above the bottle's box
    out = align_keyposes(demo.keyposes, deco, objs, taller)
    assert np.allclose(out[3].left.position, demo.keyposes[3].left.position + [0, 0, 0.02])
    assert np.allclose(out[4].left.position, demo.keyposes[4].left.position + [0, 0, 0.02])  # the lift follows
    for k in (6, 7):  # centre 2 cm higher, and the cap 2 cm further above the centre
        assert np.allclose(out[k].right.position, demo.keyposes[k].right.position + [0, 0, 0.04])


def _cup_to_bottle(bottle_x: float):
    """The left arm lifts a cup and carries it next to a bottle that stays on the table."""
    b = DemoBuilder([("cup", "left"), ("bottle", "right")], task="pressing")
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.2))  # grasp at (-0.25, 0, 0.15), lift to 0.25
    b.move("left", dp=(0.15, 0.0, 0.0))               # on the way
    b.move("left", dp=(0.15, 0.0, -0.05))             # cup centre at (0.05, 0, 0.17)
    demo = b.build()
    objs = {
        "cup": ObjectPose(make_T(p=[-0.25, 0.0, 0.12]), np.array([0.05, 0.05, 0.08])),
        "bottle": ObjectPose(make_T(p=[bottle_x, 0.0, 0.10]), np.array([0.06, 0.06, 0.20])),
    }
    return demo, deconstruct(demo), objs


def test_a_carry_to_a_placed_object_follows_that_object():
    """Pressing: the cup is carried under a bottle that stays on the table; moving the bottle
    moves the whole carry run with it, not the lift (which follows the cup)."""
    from bidemosyn.align.carry_targets import carry_targets

    demo, deco, objs = _cup_to_bottle(0.12)
    assert carry_targets(demo.keyposes, deco, objs) == {(5, "left"): "bottle", (6, "left"): "bottle"}
    T_move = make_T(rot_z(0.3), [0.04, -0.1, 0.0])
    moved = dict(objs, bottle=ObjectPose(T_move @ objs["bottle"].T_world_obj, objs["bottle"].size))
    out = align_keyposes(demo.keyposes, deco, objs, moved)
    assert np.allclose(out[4].left.T_world_tcp, demo.keyposes[4].left.T_world_tcp)  # the lift: the cup did not move
    for k in (5, 6):
        assert np.allclose(out[k].left.T_world_tcp, T_move @ demo.keyposes[k].left.T_world_tcp)
    # a carry that ends far from the bottle goes to its demo pose (a fixed point)
    demo, deco, objs = _cup_to_bottle(0.40)
    assert carry_targets(demo.keyposes, deco, objs) == {}
    moved = dict(objs, bottle=ObjectPose(T_move @ objs["bottle"].T_world_obj, objs["bottle"].size))
    out = align_keyposes(demo.keyposes, deco, objs, moved)
    assert np.allclose(out[6].left.T_world_tcp, demo.keyposes[6].left.T_world_tcp)


def test_an_arm_that_waits_keeps_its_rest_pose(pouring):
    """The right arm stands still while the left one grasps the bottle: its start is a rest
    pose, not a pre-grasp pose of the mug, so a moved mug leaves it in place (inserting:
    the right arm's home turned about a far marker became unreachable)."""
    demo, deco, objs = pouring
    T_move = make_T(rot_z(-0.5), [0.05, 0.1, 0.0])
    moved = dict(objs, mug=ObjectPose(T_move @ objs["mug"].T_world_obj, objs["mug"].size))
    out = align_keyposes(demo.keyposes, deco, objs, moved)
    for k in range(0, 5):
        assert np.allclose(out[k].right.T_world_tcp, demo.keyposes[k].right.T_world_tcp)
    assert np.allclose(out[5].right.T_world_tcp, T_move @ demo.keyposes[5].right.T_world_tcp)
    bottle_moved = dict(objs, bottle=ObjectPose(T_move @ objs["bottle"].T_world_obj, objs["bottle"].size))
    out = align_keyposes(demo.keyposes, deco, objs, bottle_moved)  # the left arm starts at a pre-grasp pose
    assert np.allclose(out[0].left.T_world_tcp, T_move @ demo.keyposes[0].left.T_world_tcp)


def test_a_turned_grasp_of_a_round_object_turns_the_tcp_round_it_on_the_carry():
    """The cup is grasped turned about its axis (a symmetry turn). By default its turned
    frame follows the demo path, so the carry's TCP path is the demo's; with its unturned
    frame as ``carry_objects`` the cup itself follows the demo path and the TCP goes round
    it by the turn (held under the spout from another side)."""
    demo, deco, objs = _cup_to_bottle(0.12)
    turn = make_T(rot_z(0.8))
    turned = dict(objs, cup=ObjectPose(objs["cup"].T_world_obj @ turn, objs["cup"].size))
    same = align_keyposes(demo.keyposes, deco, objs, turned)
    round_carry = align_keyposes(demo.keyposes, deco, objs, turned, carry_objects=objs)
    T_cup = objs["cup"].T_world_obj
    for out in (same, round_carry):  # the grasp is turned about the cup's axis in both
        assert np.allclose(out[2].left.T_world_tcp, T_cup @ turn @ T_inv(T_cup) @ demo.keyposes[2].left.T_world_tcp)
    for k in (5, 6):
        assert np.allclose(same[k].left.T_world_tcp, demo.keyposes[k].left.T_world_tcp)
        # the cup where the demo carried it (unturned), the TCP turned about the cup's axis
        T_cup_demo = demo.keyposes[k].left.T_world_tcp @ T_inv(demo.keyposes[2].left.T_world_tcp) @ T_cup
        assert np.allclose(round_carry[k].left.T_world_tcp, T_cup_demo @ turn @ T_inv(T_cup_demo) @ demo.keyposes[k].left.T_world_tcp)


def test_a_turn_kept_in_the_hand_turns_the_carry_about_the_object_axis(pouring):
    """``carry_objects``: by default the turned frame follows the demo path (the demo's
    gripper pose in the air); given the unturned frames, the gripper stays turned about the
    object's axis there, with the object's own frame on the demo path."""
    demo, deco, objs = pouring
    turn = make_T(rot_z(np.pi / 2))
    turned = dict(objs, bottle=ObjectPose(objs["bottle"].T_world_obj @ turn, objs["bottle"].size))
    plain = align_keyposes(demo.keyposes, deco, objs, turned)
    assert np.allclose(plain[9].left.T_world_tcp, demo.keyposes[9].left.T_world_tcp)
    same = align_keyposes(demo.keyposes, deco, objs, turned, carry_objects=turned)
    assert all(np.allclose(a.left.T_world_tcp, b.left.T_world_tcp) for a, b in zip(plain, same))
    in_hand = align_keyposes(demo.keyposes, deco, objs, turned, carry_objects=objs)
    assert np.allclose(in_hand[3].left.T_world_tcp, plain[3].left.T_world_tcp)  # the same turned grasp
    T_obj_tcp = T_inv(objs["bottle"].T_world_obj) @ in_hand[3].left.T_world_tcp
    T_path = demo.keyposes[9].left.T_world_tcp @ T_inv(demo.keyposes[3].left.T_world_tcp) @ objs["bottle"].T_world_obj
    assert np.allclose(in_hand[9].left.T_world_tcp, T_path @ T_obj_tcp)  # perceived frame on the demo path
    assert not np.allclose(in_hand[9].left.T_world_tcp, demo.keyposes[9].left.T_world_tcp)
