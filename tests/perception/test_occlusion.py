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


def _outlined(hole_px: int):
    """An object on a table with a hole ``hole_px`` wide beside its right edge."""
    depth = np.full((60, 80), 1.2, np.float32)
    mask = np.zeros((60, 80), bool)
    mask[20:40, 20:50] = True
    depth[mask] = 1.1
    depth[15:45, 50: 50 + hole_px] = np.nan
    return depth, mask


def test_a_thin_hole_along_an_edge_is_no_occluder():
    depth, mask = _outlined(2)  # a sensor's edge holes: steep or flying pixels removed
    assert occluded_outline(depth, mask)[25:35, 49].all()  # any hole counts by default
    assert not occluded_outline(depth, mask, min_hole=5).any()
    wide, mask = _outlined(12)  # something in front, with no depth of its own
    assert occluded_outline(wide, mask, min_hole=5)[25:35, 49].all()


def test_the_object_s_own_rejected_pixels_are_no_occluder():
    depth, mask = _outlined(0)
    kept = mask.copy()
    kept[:, 46:50] = False  # its right edge's depths were rejected (noise, flying pixels)
    depth[20:40, 46:50] = 1.05  # nearer than its farthest depth by more than the margin
    assert occluded_outline(depth, kept)[25:35, 45].all()
    assert not occluded_outline(depth, kept, own=mask & ~kept).any()
