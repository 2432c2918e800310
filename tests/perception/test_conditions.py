"""Perception holds for any camera and table: resolution and intrinsics, camera height,
table height and tilt, dark or light table, box and unknown-category objects
(``synthetic.CONDITIONS``). Heights are the top above the fitted plane, never collapsed."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.geometry import T_inv
from bidemosyn.perception import ObjectSpec, perceive
from bidemosyn.perception.synthetic import CONDITIONS, SceneRenderer
from bidemosyn.capture import Capture

from .perception_scenes import boxes

SPECS = [ObjectSpec("peg", "red peg", "box", arm="left"), ObjectSpec("socket", "blue socket", "box", arm="right"),
         ObjectSpec("gadget", "green gadget", "gadget")]
# the peg right below the camera centre, then two other spots (table-frame x, y)
LAYOUTS = [dict(), dict(peg_xy=(-0.12, -0.08), socket_xy=(0.0, 0.02), gadget_xy=(0.13, 0.1))]


@pytest.fixture(scope="module")
def results():
    cache = {}

    def run(name, noise_k=0.0):
        if (name, noise_k) not in cache:
            setup = CONDITIONS[name]
            r = SceneRenderer(setup=setup)
            T_tw = T_inv(setup.T_world_table())
            rows = []
            for layout in LAYOUTS:
                cap = r.render(list(boxes(**layout)))
                if noise_k > 0:  # stereo-like depth noise, sigma = k z^2
                    rng = np.random.default_rng(len(rows))
                    d = cap.depth + rng.normal(0.0, 1.0, cap.depth.shape).astype(np.float32) * noise_k * cap.depth ** 2
                    cap = Capture(cap.rgb, d.astype(np.float32), cap.camera, cap.meta)
                est = perceive(cap, SPECS)
                normal = setup.T_world_table()[:3, 2]
                for s in SPECS:
                    gt, e = cap.meta["gt"][s.name], est[s.name]
                    # the extent along the table normal (a generic object's axes are in PCA order)
                    up = int(np.argmax(np.abs(normal @ e.T_world_obj[:3, :3])))
                    rows.append(dict(
                        name=s.name,
                        pos=1000 * float(np.linalg.norm(e.T_world_obj[:3, 3] - gt["T_world_obj"][:3, 3])),
                        h=1000 * float(e.size[up] - gt["size"][2]), h_true=1000 * float(gt["size"][2]),
                        z=1000 * float((T_tw @ e.T_world_obj)[2, 3] - (T_tw @ gt["T_world_obj"])[2, 3])))
            cache[name, noise_k] = rows
        return cache[name, noise_k]

    return run


@pytest.mark.parametrize("condition", sorted(CONDITIONS))
def test_box_and_unknown_objects_hold_on_every_camera_and_table(results, condition):
    rows = results(condition)
    pos = [r["pos"] for r in rows]
    assert np.median(pos) <= 3.0, (condition, rows)
    for r in rows:
        assert abs(r["h"]) <= 3.0, (condition, r)  # the height: top above the plane
        assert r["h"] + r["h_true"] > 0.5 * r["h_true"], (condition, r)  # no collapse toward 0
        assert abs(r["z"]) <= 2.0, (condition, r)  # resting on the fitted plane


@pytest.mark.parametrize("condition", ["aloha_640x480_overhead", "1280x720_fov60_tilt10_dark"])
def test_heights_hold_under_depth_noise(results, condition):
    """sigma = 2 mm at 1 m: the top is the top face's median height, not its noisiest points."""
    rows = results(condition, 0.002)
    assert np.median([r["pos"] for r in rows]) <= 3.0, (condition, rows)
    for r in rows:
        assert abs(r["h"]) <= 3.0, (condition, r)
        assert abs(r["z"]) <= 2.0, (condition, r)
