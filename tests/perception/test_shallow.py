"""Shallow objects: the colour foreground and the silhouette pose (perception.shallow)."""

from __future__ import annotations

import numpy as np
import pytest

from bidemosyn.capture import Capture
from bidemosyn.perception import ObjectSpec
from bidemosyn.perception.cloud import scene_cloud
from bidemosyn.perception.pose import table_frame
from bidemosyn.perception.segment.classic import Cluster
from bidemosyn.perception.segment.kmeans import rgb_to_lab
from bidemosyn.perception.shallow import (colour_foreground, expected_height, is_shallow, silhouette_pose,
                                          surface_points, table_colour)
from bidemosyn.perception.synthetic import CONDITIONS, SceneRenderer

from .perception_scenes import plugpen

SETUPS = ("twin_960x540", "848x480_fov70_tilt8_dark")
_CAPTURES: dict = {}


def _capture(setup: str):
    if setup not in _CAPTURES:
        _CAPTURES[setup] = SceneRenderer(setup=CONDITIONS[setup]).render(list(plugpen()))
    return _CAPTURES[setup]


def test_expected_height_is_the_demos_else_the_categorys():
    marker = ObjectSpec("marker", "marker", "marker", rests="lying")
    assert expected_height(marker) == pytest.approx(np.sqrt(0.008 * 0.04))
    sized = ObjectSpec("marker", "marker", "marker", rests="lying", size=(0.135, 0.017, 0.017))
    assert expected_height(sized) == pytest.approx(0.017)
    assert is_shallow(sized, 0.02) and not is_shallow(sized, 0.015)
    assert not is_shallow(sized, 0.0)  # noise-free depth: nothing is shallow


@pytest.mark.parametrize("setup", SETUPS)
def test_the_table_colour_leaves_the_table_and_takes_the_objects(setup):
    cap = _capture(setup)
    scene = scene_cloud(cap, stride=2)
    table = table_colour(cap, scene)
    assert table is not None
    fg = colour_foreground(cap, scene, table)
    gt = cap.meta["gt"]
    grid = lambda m: m[:: scene.stride, :: scene.stride]  # noqa: E731
    objects = grid(gt["marker"]["mask"] | gt["cap"]["mask"])
    # the objects' outlines mix with the table: one grid cell around them is either
    import cv2

    near = cv2.dilate(objects.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    bare = scene.in_workspace & ~near
    assert np.mean(fg[bare]) < 0.002
    for name in ("marker", "cap"):
        assert np.mean(fg[grid(gt[name]["mask"]) & scene.in_workspace]) > 0.8, name


@pytest.mark.parametrize("setup", SETUPS)
def test_the_silhouette_gives_a_lying_markers_pose_and_radius(setup):
    cap = _capture(setup)
    scene = scene_cloud(cap, stride=2)
    gt = cap.meta["gt"]["marker"]
    v, u = np.nonzero(gt["mask"])
    T_wt = table_frame(scene.plane)
    pose = silhouette_pose(cap, scene.plane, T_wt, v, u, None, 0.01, sign_sigmas=3.0)
    T_true = gt["T_world_obj"]
    centre = T_wt[:3, :3] @ pose.centre + T_wt[:3, 3]
    x = T_wt[:3, :3] @ pose.R_table_obj[:, 0]
    assert np.linalg.norm(centre - T_true[:3, 3]) < 0.002
    pitch = pose.footprint.pitch  # a pixel on the table: 2 mm on the twin's camera, 3.8 mm on the 848x480 one
    assert pose.size[1] == pytest.approx(gt["size"][1], abs=pitch)  # the diameter, to a pixel
    assert pose.size[0] == pytest.approx(gt["size"][0], abs=1.5 * pitch)  # the length, both ends corrected
    assert abs(float(x @ T_true[:3, 0])) > 0.999  # along the axis
    if setup == "twin_960x540":  # 2 mm pixels: the tip, 2 mm thinner than the body, signs the axis
        assert pose.axis_confident and pose.axis_support > 3.0 and float(x @ T_true[:3, 0]) > 0
    else:  # 3.8 mm pixels: a pixel's difference is no evidence
        assert not pose.axis_confident
    pts, idx = surface_points(cap, T_wt, pose)
    assert len(pts) > 0.8 * len(v) and np.all(idx < len(v))
    h = (pts - T_wt[:3, 3]) @ T_wt[:3, 2]
    assert h.min() > -1e-6 and h.max() < pose.size[2] + 1e-6  # on the cylinder, above the table


def test_a_cluster_below_the_relief_limit_has_no_observed_height():
    c = Cluster(np.arange(3), np.zeros(2), np.array([0.13, 0.02, 0.005]), np.zeros(3), relief=0.03)
    assert c.size_for(0.017)[2] == pytest.approx(0.017)
    assert c.size_for(0.05)[2] == pytest.approx(0.03)  # at most the limit
    assert c.size_for(0.001)[2] == pytest.approx(0.005)  # at least what is seen
    tall = c._replace(relief=0.0)
    assert np.array_equal(tall.size_for(0.017), tall.size)


def test_the_silhouette_keeps_its_parts_and_drops_stray_pixels():
    from bidemosyn.perception.shallow import TableColour, silhouette_pixels

    rgb = np.full((60, 80, 3), (225, 205, 170), np.uint8)  # a beige table
    rgb[10:20, 10:40] = (200, 30, 30)  # a red body
    rgb[10:20, 42:60] = (200, 30, 30)  # its far part, beyond a thin occluder of the table's colour
    rgb[50, 70] = rgb[51, 71] = (40, 40, 40)  # two stray dark pixels
    cap = Capture(rgb, np.full((60, 80), 1.0, np.float32), _capture("twin_960x540").camera)
    table = TableColour(rgb_to_lab(np.array([[225, 205, 170]], np.uint8))[0, 1:].astype(float), 15.0)
    mask = np.zeros((60, 80), bool)
    mask[5:55, 5:75] = True
    v, u = silhouette_pixels(cap, mask, table)
    assert len(v) == 10 * 30 + 10 * 18
    assert u.max() == 59 and v.max() == 19
