"""Hand-made demos with the step structure of the paper's tasks (appendix A)."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.deconstruct import deconstruct
from tests.factories import DemoBuilder, approach_grasp_lift
from bidemosyn.deconstruct import WORLD
from bidemosyn.demo import DemoObject
from bidemosyn.demo import Demonstration
from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.tasks import task_names


def summary(demo):
    deco = deconstruct(demo)
    return [(b.kind.value, b.label, b.anchor, b.first, b.last) for b in deco.blocks], deco


def assert_partition(deco, n_keyposes):
    """Blocks share boundaries and cover every transition exactly once."""
    blocks = deco.blocks
    assert blocks[0].first == 0 and blocks[-1].last == n_keyposes - 1
    for a, b in zip(blocks, blocks[1:]):
        assert a.last == b.first
    assert all(b.first < b.last for b in blocks)
    assert [b.index for b in blocks] == list(range(len(blocks)))


def test_pouring_two_objects():
    b = DemoBuilder([("bottle", "left"), ("mug", "right")])
    approach_grasp_lift(b, "left", (0.1, 0.05, -0.2))  # 0..4
    approach_grasp_lift(b, "right", (-0.1, -0.05, -0.2))  # 4..8
    b.both((0.15, 0.0, 0.1), (-0.1, 0.0, 0.05))  # 8..9 carry both to the pour pose
    b.move("left", rot=(0, np.pi / 2, 0))  # 9..10 tilt
    b.move("left", rot=(0, -np.pi / 2, 0))  # 10..11 untilt
    demo = b.build()
    s, deco = summary(demo)
    assert s == [
        ("single-left", "variable", "bottle", 0, 4),
        ("single-right", "variable", "mug", 4, 8),
        ("dual", "invariant", "world", 8, 9),
        ("single-left", "invariant", "world", 9, 11),
    ]
    assert_partition(deco, len(demo.keyposes))
    assert deco.blocks[0].rule == "first-grasp-approach+first-grasp+first-grasp-lift"
    assert [a.type for a in deco.blocks[0].aeps] == ["move", "move", "grasp", "move"]


def test_plugpen_insert_between_held_objects_is_world():
    b = DemoBuilder([("body", "left"), ("cap", "right")])
    approach_grasp_lift(b, "left", (0.05, 0.1, -0.25))
    approach_grasp_lift(b, "right", (-0.05, -0.1, -0.25))
    b.both((0.2, -0.05, 0.1), (-0.15, 0.05, 0.1))  # align tip to socket
    b.move("right", dp=(-0.04, 0, 0))  # insert
    demo = b.build()
    s, deco = summary(demo)
    assert s[:2] == [("single-left", "variable", "body", 0, 4), ("single-right", "variable", "cap", 4, 8)]
    assert s[2:] == [("dual", "invariant", "world", 8, 9), ("single-right", "invariant", "world", 9, 10)]
    assert deco.blocks[3].rule == "carry"


@pytest.mark.parametrize("with_cap_object", [False, True])
def test_unscrew_held_bottle_twists_anchored_to_object(with_cap_object):
    objects = [("bottle", "left")] + ([("cap", "right")] if with_cap_object else [])
    b = DemoBuilder(objects)
    approach_grasp_lift(b, "left", (0.15, 0.0, -0.2), lift=0.0)  # 0..3 hold the standing bottle
    b.move("right", dp=(-0.5, 0, 0))  # 3..4 above the cap
    b.move("right", dp=(0, 0, -0.08))  # 4..5 down to the cap
    b.grip("right", 1)  # 5..6
    for _ in range(2):
        b.move("right", rot=(0, 0, np.pi / 2))  # twist counter-clockwise
        b.grip("right", 0)
        b.move("right", rot=(0, 0, -np.pi / 2))  # turn back
        b.grip("right", 1)
    b.move("right", dp=(0, 0, 0.1))  # lift the cap off
    demo = b.build()
    s, deco = summary(demo)
    cap_anchor = "cap" if with_cap_object else "bottle"
    assert s[0] == ("single-left", "variable", "bottle", 0, 3)
    assert s[1] == ("single-right", "variable", cap_anchor, 3, 6)
    rest = s[2:]
    assert all(k == "single-right" and lab == "invariant" and anc == cap_anchor for k, lab, anc, _, _ in rest)
    assert rest[-1][4] == len(demo.keyposes) - 1
    assert_partition(deco, len(demo.keyposes))
    # the left arm holds the bottle still: it never moves after its grasp
    assert all("left" not in t.arms for t in deco.transitions[3:])


def test_reorient_handover_is_invariant_world():
    b = DemoBuilder([("spoon", "right")])
    approach_grasp_lift(b, "right", (-0.3, 0.05, -0.25))  # 0..4
    b.move("right", dp=(0.05, 0, 0.1), rot=(np.pi / 2, 0, 0))  # 4..5 reorient mid-air
    b.move("left", dp=(0.25, 0.05, 0.05))  # 5..6 approach the held spoon
    b.grip("left", 1)  # 6..7 handover grasp
    b.grip("right", 0)  # 7..8 right releases
    b.move("right", dp=(0.1, 0, 0.1))  # 8..9 right retreats
    b.move("left", rot=(0, np.pi, 0))  # 9..10 flip
    b.move("left", dp=(0, 0, -0.15))  # 10..11 place
    b.grip("left", 0)  # 11..12
    demo = b.build()
    s, deco = summary(demo)
    assert s[0] == ("single-right", "variable", "spoon", 0, 4)
    assert all(lab == "invariant" and anc == "world" for _, lab, anc, _, _ in s[1:])
    rules = "+".join(blk.rule for blk in deco.blocks)
    assert "handover" in rules and "release" in rules and "retreat" in rules
    assert_partition(deco, len(demo.keyposes))


def test_inserting_flip_and_turn_then_insert():
    b = DemoBuilder([("cup", "left"), ("marker", "right")])
    approach_grasp_lift(b, "left", (0.1, 0.1, -0.25))
    b.move("left", rot=(np.pi, 0, 0))  # flip the cup
    approach_grasp_lift(b, "right", (-0.1, -0.1, -0.28))
    b.move("right", rot=(0, np.pi / 2, 0))  # marker vertical
    b.both((0.1, 0, 0), (-0.1, 0, 0.1))
    b.move("right", dp=(0, 0, -0.05))  # insert
    b.grip("right", 0)
    demo = b.build()
    s, deco = summary(demo)
    assert s[0] == ("single-left", "variable", "cup", 0, 4)
    assert s[1] == ("single-left", "invariant", "world", 4, 5)
    assert s[2] == ("single-right", "variable", "marker", 5, 9)
    assert s[3][:3] == ("single-right", "invariant", "world")
    assert all(lab == "invariant" and anc == "world" for _, lab, anc, _, _ in s[3:])


def test_pressing_push_down_stays_anchored_to_bottle():
    b = DemoBuilder([("cup", "left"), ("shampoo", "right")])
    approach_grasp_lift(b, "left", (0.1, 0.1, -0.25))  # 0..4 grasp and lift the cup
    b.move("left", dp=(0.2, 0, 0), rot=(0, 0.6, 0))  # 4..5 tilt the cup toward the nozzle
    b.move("right", dp=(-0.3, 0.05, 0.0))  # 5..6 above the nozzle
    b.grip("right", 1)  # 6..7 close to form a pusher
    b.move("right", dp=(0, 0, -0.03))  # 7..8 press
    b.move("right", dp=(0, 0, 0.03))  # 8..9 release the press
    demo = b.build()
    s, deco = summary(demo)
    assert s[0] == ("single-left", "variable", "cup", 0, 4)
    assert s[1] == ("single-left", "invariant", "world", 4, 5)
    assert s[2] == ("single-right", "variable", "shampoo", 5, 7)
    assert s[3] == ("single-right", "invariant", "shampoo", 7, 9)


def test_gripper_only_and_rotation_only_transitions_are_covered():
    b = DemoBuilder([("box", "left")])
    b.grip("left", 1).grip("left", 0)  # gripper-only switches
    b.move("left", rot=(0, 0, 0.2))  # orientation-only change (11 degrees)
    b.pause()  # nothing moves
    demo = b.build()
    _, deco = summary(demo)
    assert_partition(deco, len(demo.keyposes))
    covered = sorted(t for blk in deco.blocks for t in range(blk.first, blk.last))
    assert covered == list(range(len(demo.keyposes) - 1))


@pytest.mark.parametrize("name", task_names())
def test_labels_match_the_oracle_anchors(name):
    task = get_task(name)
    script = task.script(build_scene(task))
    demo = Demonstration(task.name, "primary", [DemoObject(o.name, o.prompt, o.arm) for o in task.objects], script.keyposes)
    deco = deconstruct(demo)
    checked = 0
    for k in range(1, len(script.keyposes)):
        for arm, anchor in zip(("left", "right"), script.anchors[k]):
            lab = deco.arm_label(k - 1, arm)
            if lab is None or anchor.kind not in ("object", "world"):
                continue  # the arm rests, or a task-specific oracle anchor
            want = anchor.name if anchor.kind == "object" else WORLD
            assert lab.anchor == want, f"{name} keypose {k} {arm}: {lab} vs oracle {anchor}"
            checked += 1
    assert checked >= 2
    assert any(b.label == "variable" for b in deco.blocks) and any(b.label == "invariant" for b in deco.blocks)
