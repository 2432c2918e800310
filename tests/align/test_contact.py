"""Objects carried into contact (an insertion) follow the demo at their contact point."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.align import ObjectPose, align_keyposes
from bidemosyn.align import eq12_point
from bidemosyn.align.contact import carry_offsets, contact_points
from bidemosyn.deconstruct import deconstruct
from bidemosyn.geometry import T_inv, make_T
from tests.factories import DemoBuilder, approach_grasp_lift

MARKER, CAP = np.array([0.135, 0.017, 0.017]), np.array([0.050, 0.022, 0.022])
DEPTH = 0.014  # the demo's insertion depth of the tip into the cap


@pytest.fixture
def plugpen():
    """Left grasps a marker (tip at +x) 2 cm behind its centre, right a cap at its centre
    (open end at -x); both lift and carry, then the right arm alone slides the cap 14 mm
    over the tip."""
    b = DemoBuilder([("marker", "left"), ("cap", "right")], task="plugpen")
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.25))  # grasp at (-0.25, 0, 0.10)
    approach_grasp_lift(b, "right", (-0.1, 0.0, -0.25))  # grasp at (0.25, 0, 0.10)
    tip = -0.23 + MARKER[0] / 2 + 0.1  # the tip's x after the carry
    b.both((0.1, 0, 0), (tip + 0.03 + CAP[0] / 2 - 0.25, 0, 0))
    b.move("right", dp=(-(0.03 + DEPTH), 0, 0))
    demo = b.build()
    objs = {"marker": ObjectPose(make_T(p=[-0.23, 0.0, 0.10]), MARKER), "cap": ObjectPose(make_T(p=[0.25, 0.0, 0.10]), CAP)}
    return demo, deconstruct(demo), objs


def _depth(demo, out, objs, capture):
    """Insertion depth (m) of the capture's tip into its cap at the last keypose."""
    k_grip = {"marker": 3, "cap": 7}
    T = {}
    for name, arm in (("marker", "left"), ("cap", "right")):
        in_hand = T_inv(out[k_grip[name]].arm(arm).T_world_tcp) @ capture[name].T_world_obj
        T[name] = out[-1].arm(arm).T_world_tcp @ in_hand
    tip = T["marker"] @ [capture["marker"].size[0] / 2, 0, 0, 1]
    return float((T_inv(T["cap"]) @ tip)[0] + capture["cap"].size[0] / 2)


def test_contact_point_is_the_middle_of_the_inserted_part(plugpen):
    demo, deco, objs = plugpen
    assert all(deco.arm_label(k, a).anchor == "world" for k, a in ((8, "left"), (8, "right"), (9, "right")))
    pts = contact_points(demo.keyposes, deco, objs)
    assert set(pts) == {"marker", "cap"}
    assert np.allclose(pts["marker"], [MARKER[0] / 2 - DEPTH / 2, 0, 0], atol=2e-3)
    assert np.allclose(pts["cap"], [-CAP[0] / 2 + DEPTH / 2, 0, 0], atol=2e-3)
    assert np.isclose(_depth(demo, align_keyposes(demo.keyposes, deco, objs, objs), objs, objs), DEPTH)


@pytest.mark.parametrize("scale", [(0.123, 0.046), (0.147, 0.055)])
def test_other_instances_keep_the_demo_insertion_depth(plugpen, scale):
    demo, deco, objs = plugpen
    capture = {"marker": ObjectPose(objs["marker"].T_world_obj, np.array([scale[0], 0.016, 0.016])),
               "cap": ObjectPose(objs["cap"].T_world_obj, np.array([scale[1], 0.022, 0.022]))}
    out = align_keyposes(demo.keyposes, deco, objs, capture)
    # kept at their origins, the objects would change the depth by half their length changes (±8 mm)
    assert abs(_depth(demo, out, objs, capture) - DEPTH) < 0.002


def test_objects_that_never_touch_keep_their_origin(plugpen):
    demo, deco, objs = plugpen
    apart = {n: ObjectPose(make_T(p=o.T_world_obj[:3, 3] + [0, 0.3 * (i - 0.5), 0]), o.size) for i, (n, o) in enumerate(objs.items())}
    assert contact_points(demo.keyposes, deco, apart) == {}
    assert carry_offsets(demo.keyposes, deco, apart, apart, 1.0) == {}


def test_eq12_point_moves_faces_by_half_the_size_change():
    demo, cap = np.array([0.1, 0.02, 0.02]), np.array([0.12, 0.02, 0.02])
    assert np.allclose(eq12_point([0.05, 0, 0], demo, cap, 1.0), [0.06, 0, 0])
    assert np.allclose(eq12_point([0.2, 0, 0], demo, cap, 1.0), [0.21, 0, 0])  # outside: with the face
    assert np.allclose(eq12_point([0.025, 0, 0], demo, cap, 0.5), [0.0275, 0, 0])


def test_overlap_reached_by_both_arms_is_no_insertion():
    """Boxes that overlap only after a motion of both arms (a bottle tilted over a mug while
    both are carried into place) give no contact point: only an arm moving alone inserts."""
    b = DemoBuilder([("marker", "left"), ("cap", "right")], task="plugpen")
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.25))
    approach_grasp_lift(b, "right", (-0.1, 0.0, -0.25))
    tip = -0.23 + MARKER[0] / 2 + 0.1
    b.both((0.1, 0, 0), (tip + CAP[0] / 2 - DEPTH - 0.25, 0, 0))  # both arms: straight into the overlap
    demo = b.build()
    objs = {"marker": ObjectPose(make_T(p=[-0.23, 0.0, 0.10]), MARKER), "cap": ObjectPose(make_T(p=[0.25, 0.0, 0.10]), CAP)}
    assert contact_points(demo.keyposes, deconstruct(demo), objs) == {}


def _approach(gap):
    """The plugpen demo, but the right arm alone stops the cap's open end ``gap`` short of the tip."""
    b = DemoBuilder([("marker", "left"), ("cap", "right")], task="plugpen")
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.25))
    approach_grasp_lift(b, "right", (-0.1, 0.0, -0.25))
    tip = -0.23 + MARKER[0] / 2 + 0.1
    b.both((0.1, 0, 0), (tip + 0.03 + CAP[0] / 2 - 0.25, 0, 0))
    b.move("right", dp=(-(0.03 - gap), 0, 0))
    demo = b.build()
    objs = {"marker": ObjectPose(make_T(p=[-0.23, 0.0, 0.10]), MARKER), "cap": ObjectPose(make_T(p=[0.25, 0.0, 0.10]), CAP)}
    return demo, deconstruct(demo), objs


def test_objects_brought_near_without_touching_meet_at_their_closest_points():
    """A pour brings the flask's mouth over the mug without the boxes touching: the closest
    points (the tip's face and the cap's open end here) follow the demo, so a longer marker
    keeps the demo's 10 mm gap instead of coming 6 mm closer (kept at its origin)."""
    demo, deco, objs = _approach(0.010)
    pts = contact_points(demo.keyposes, deco, objs)
    assert np.allclose(pts["marker"], [MARKER[0] / 2, 0, 0], atol=1e-3)  # the middle of the tip's face
    assert np.allclose(pts["cap"], [-CAP[0] / 2, 0, 0], atol=2e-3)  # the open end (grid cells: half a cell in)
    capture = {"marker": ObjectPose(objs["marker"].T_world_obj, np.array([0.147, 0.017, 0.017])), "cap": objs["cap"]}
    out = align_keyposes(demo.keyposes, deco, objs, capture)
    assert abs(-_depth(demo, out, objs, capture) - 0.010) < 0.001


def test_objects_that_stay_farther_apart_than_near_keep_their_origin():
    demo, deco, objs = _approach(0.025)
    assert contact_points(demo.keyposes, deco, objs) == {}


def test_overlap_held_by_both_arms_is_the_contact():
    """Both arms carry the objects into an overlap and hold it (a pause, as a bottle held
    tilted over a mug pours), then one arm alone draws back within ``NEAR``: the held
    overlap's centre is the contact, not the closest points of the move that draws back."""
    b = DemoBuilder([("marker", "left"), ("cap", "right")], task="plugpen")
    approach_grasp_lift(b, "left", (0.1, 0.0, -0.25))
    approach_grasp_lift(b, "right", (-0.1, 0.0, -0.25))
    tip = -0.23 + MARKER[0] / 2 + 0.1
    b.both((0.1, 0, 0), (tip + CAP[0] / 2 - DEPTH - 0.25, 0, 0))  # both arms: straight into the overlap
    b.pause()
    b.move("right", dp=(DEPTH + 0.005, 0, 0))  # the right arm alone: 5 mm clear of the tip
    demo = b.build()
    objs = {"marker": ObjectPose(make_T(p=[-0.23, 0.0, 0.10]), MARKER), "cap": ObjectPose(make_T(p=[0.25, 0.0, 0.10]), CAP)}
    pts = contact_points(demo.keyposes, deconstruct(demo), objs)
    assert np.allclose(pts["marker"], [MARKER[0] / 2 - DEPTH / 2, 0, 0], atol=2e-3)
    assert np.allclose(pts["cap"], [-CAP[0] / 2 + DEPTH / 2, 0, 0], atol=2e-3)
