"""Objects standing on other objects: the support under an object's footprint is read from
the depth around it (the table, or the top of the object beneath), so the height and the
resting z of a stacked object are right, and an object beside a box stays on the table."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.geometry import T_inv
from bidemosyn.perception import ObjectSpec, perceive
from bidemosyn.perception.synthetic import CONDITIONS, SceneObject, SceneRenderer

from .perception_scenes import BLUE, GREEN, RED

BROWN = (0.55, 0.35, 0.2)
CRATE = (0.14, 0.11, 0.04)  # l, w, h (m)


def _errors(setup_name: str, objects: list[SceneObject], specs: list[ObjectSpec]) -> dict[str, dict[str, float]]:
    """Per object: position, height and resting-z (origin above the table) errors, mm."""
    setup = CONDITIONS[setup_name]
    cap = SceneRenderer(setup=setup).render(objects)
    est = perceive(cap, specs)
    T_tw = T_inv(setup.T_world_table())
    out = {}
    for s in specs:
        gt, e = cap.meta["gt"][s.name], est[s.name]
        out[s.name] = dict(
            pos=1000 * float(np.linalg.norm(e.T_world_obj[:3, 3] - gt["T_world_obj"][:3, 3])),
            h=1000 * float(e.size[2] - gt["size"][2]),
            z=1000 * float((T_tw @ e.T_world_obj)[2, 3] - (T_tw @ gt["T_world_obj"])[2, 3]))
    return out


@pytest.mark.parametrize("setup_name", ["twin_960x540", "aloha_640x480_overhead", "848x480_fov70_tilt8_dark"])
def test_bottle_standing_on_a_crate_gets_its_own_height_and_resting_z(setup_name):
    """The crate's top (4 cm) is the bottle's bottom: with the table as its bottom, its
    height comes out 4 cm too tall and its centre 2 cm too low."""
    objects = [SceneObject("crate", "box", (-0.12, 0.02), 0.3, BROWN, CRATE),
               SceneObject("bottle", "bottle", (-0.13, 0.03), 0.0, BLUE, base_z=CRATE[2]),
               SceneObject("mug", "mug", (0.15, -0.03), 0.6, GREEN)]
    specs = [ObjectSpec("crate", "brown crate", "box", arm="left"),
             ObjectSpec("bottle", "bottle", "bottle", arm="left", symmetry="axial"),
             ObjectSpec("mug", "mug", "mug", arm="right")]
    err = _errors(setup_name, objects, specs)
    for name, e in err.items():  # the crate and the mug stand on the table, the bottle on the crate
        assert abs(e["h"]) <= 3.0, (name, e)
        assert abs(e["z"]) <= 2.0, (name, e)
        assert e["pos"] <= 3.0, (name, e)


@pytest.mark.parametrize("setup_name", ["twin_960x540", "aloha_640x480_overhead"])
def test_box_standing_on_a_box(setup_name):
    """A 2 cm peg on a 4.5 cm socket, seen from the side and straight from above (where
    only the tops show)."""
    objects = [SceneObject("socket", "box", (0.12, 0.02), -0.3, BLUE, (0.09, 0.07, 0.045)),
               SceneObject("peg", "box", (0.125, 0.025), 0.5, RED, (0.05, 0.03, 0.02), base_z=0.045)]
    specs = [ObjectSpec("socket", "blue socket", "box"), ObjectSpec("peg", "red peg", "box")]
    err = _errors(setup_name, objects, specs)
    assert abs(err["peg"]["h"]) <= 3.0 and abs(err["peg"]["z"]) <= 2.0, err
    assert abs(err["socket"]["h"]) <= 3.0 and abs(err["socket"]["z"]) <= 2.0, err


def test_bottle_beside_a_crate_stays_on_the_table():
    """Right below the overhead camera only the bottle's top shows, so the crate's top is
    lower than anything seen of it; the crate lies on one side of the bottle only, so the
    table stays its support."""
    objects = [SceneObject("bottle", "bottle", (-0.01, 0.0), 0.0, BLUE),
               SceneObject("crate", "box", (-0.01 - 0.035 - 0.055, 0.0), 0.0, BROWN, CRATE)]  # touching
    specs = [ObjectSpec("bottle", "bottle", "bottle", symmetry="axial"), ObjectSpec("crate", "brown crate", "box")]
    err = _errors("aloha_640x480_overhead", objects, specs)
    for name, e in err.items():
        assert abs(e["h"]) <= 3.0 and abs(e["z"]) <= 2.0, (name, e)


def test_bottle_below_an_overhead_camera_is_centred():
    """Straight from above only the bottle's neck top and shoulder ring show: the shoulder is
    a horizontal face, not a wall, and its outer edge is the body's circle (a wall fit of
    the ring takes its inside, and the axis comes out 9-10 mm off)."""
    objects = [SceneObject("bottle", "bottle", (-0.01, 0.0), 0.0, BLUE), SceneObject("mug", "mug", (0.15, 0.05), 1.0, GREEN)]
    specs = [ObjectSpec("bottle", "bottle", "bottle", arm="left", symmetry="axial"),
             ObjectSpec("mug", "mug", "mug", arm="right")]
    err = _errors("aloha_640x480_overhead", objects, specs)
    assert err["bottle"]["pos"] <= 1.0, err
    assert abs(err["bottle"]["h"]) <= 1.0, err
