"""Work done on a window of the image gives what the whole image gives: the occluded
outline with a caller's box, the scene cloud's grid depth."""

import numpy as np

from bidemosyn.perception import scene_cloud
from bidemosyn.perception.occlusion import occluded_outline

from tests.perception.perception_scenes import pouring


def _occluded_scene(shape=(60, 80), seed=0):
    rng = np.random.default_rng(seed)
    depth = (1.2 + rng.normal(0, 0.01, shape)).astype(np.float32)
    mask = np.zeros(shape, bool)
    mask[3:40, 2:60] = True  # touches the image's top and left edges' windows
    depth[mask] = 1.1
    depth[:, 50:] = np.where(mask[:, 50:], np.nan, 0.9)
    depth[30:, :10] = np.nan
    mask[:, 50:] = False
    mask[rng.random(shape) < 0.05] = False
    return depth, mask


def test_occluded_outline_with_a_box_matches_the_mask_s_own():
    depth, mask = _occluded_scene()
    ref = occluded_outline(depth, mask)
    assert ref.any()
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    tight = (rows[0], rows[-1] + 1, cols[0], cols[-1] + 1)
    loose = (max(rows[0] - 7, 0), rows[-1] + 12, max(cols[0] - 3, 0), cols[-1] + 5)
    assert np.array_equal(occluded_outline(depth, mask, box=tight), ref)
    assert np.array_equal(occluded_outline(depth, mask, box=loose), ref)
    assert not occluded_outline(depth, np.zeros_like(mask), box=tight).any()


def test_scene_cloud_keeps_the_grid_depth(render):
    cap = render(pouring())
    scene = scene_cloud(cap, stride=2)
    grid = cap.depth[::2, ::2]
    assert scene.depth.flags.c_contiguous and scene.depth.dtype == np.float32
    assert np.array_equal(scene.depth, grid, equal_nan=True)
    assert scene.grid_depth(cap) is scene.depth
    assert np.array_equal(scene._replace(depth=None).grid_depth(cap), grid, equal_nan=True)


def test_occluded_outline_marks_only_the_hidden_side():
    depth = np.full((60, 80), 1.2, np.float32)
    mask = np.zeros((60, 80), bool)
    mask[20:40, 20:60] = True
    depth[mask] = 1.1
    depth[:, 50:] = np.where(mask[:, 50:], np.nan, 0.9)  # an occluder in front over u >= 50
    mask[:, 50:] = False
    occ = occluded_outline(depth, mask)
    assert occ[25:35, 49].all()  # the cut side
    assert not occ[25:35, 20].any() and not occ[20, 25:40].any()  # own edges against the table
