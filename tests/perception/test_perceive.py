import numpy as np

from bidemosyn.capture import Capture
from bidemosyn.perception import ObjectSpec, perceive, scene_cloud
from bidemosyn.perception.perceive import denoised

from tests.perception.perception_scenes import plugpen, pouring
import pytest
from bidemosyn.errors import InputError


def _with_depth(cap, depth):
    return Capture(cap.rgb, depth.astype(np.float32), cap.camera, cap.meta, cap.robot_joints)


def test_noise_is_measured_and_filtered(render, pouring_specs):
    cap = render(pouring())
    rng = np.random.default_rng(0)
    noisy = _with_depth(cap, cap.depth + rng.normal(0, 1, cap.depth.shape) * 0.002 * cap.depth**2)
    k = scene_cloud(noisy).noise_k
    assert 0.0015 < k < 0.0025 and scene_cloud(cap).noise_k < 0.0002
    assert scene_cloud(denoised(noisy, 3)).noise_k < 0.7 * k
    est = perceive(noisy, pouring_specs)
    for s in pouring_specs:
        assert np.linalg.norm(est[s.name].T_world_obj[:3, 3] - cap.meta["gt"][s.name]["T_world_obj"][:3, 3]) < 0.004


def test_hidden_end_is_completed_with_the_demo_length(render, plugpen_specs):
    demo = render(plugpen())
    ref = perceive(demo, plugpen_specs)
    cap = render(plugpen(marker=((-0.15, 0.05), 1.2)))
    m = cap.meta["gt"]["marker"]["mask"]
    v, u = np.nonzero(m)
    T = cap.meta["gt"]["marker"]["T_world_obj"]
    # hide the quarter of the marker's pixels nearest its -x end (its body end)
    from bidemosyn.perception.cloud import pixels_to_world

    t = (pixels_to_world(cap.depth, cap.camera, v, u) - T[:3, 3]) @ T[:3, 0]
    cut = t < np.quantile(t, 0.25)
    depth = cap.depth.copy()
    depth[v[cut], u[cut]] = np.nan
    est = perceive(_with_depth(cap, depth), plugpen_specs, reference=ref)["marker"]
    assert np.linalg.norm(est.T_world_obj[:3, 3] - T[:3, 3]) < 0.003
    assert est.T_world_obj[:3, 0] @ T[:3, 0] > 0.99
    blind = perceive(_with_depth(cap, depth), plugpen_specs)["marker"]  # no reference: the centre moves
    assert np.linalg.norm(blind.T_world_obj[:3, 3] - T[:3, 3]) > 0.01


def test_rests_any_decides_from_the_points(render):
    cap = render(plugpen() + pouring())
    specs = [ObjectSpec("marker", "marker", "marker", rests="any"), ObjectSpec("bottle", "bottle", "bottle",
                                                                            symmetry="axial", rests="any")]
    est = perceive(cap, specs)
    for s in specs:
        T, T_true = est[s.name].T_world_obj, cap.meta["gt"][s.name]["T_world_obj"]
        assert np.linalg.norm(T[:3, 3] - T_true[:3, 3]) < 0.003
        assert abs(T[:3, 2] @ [0, 0, 1]) > 0.999


def test_perceive_rejects_duplicate_names(render):
    cap = render(pouring())
    s = ObjectSpec("x", "bottle", "bottle")
    with pytest.raises(InputError, match="unique"):
        perceive(cap, [s, s])


def test_a_capture_sign_cue_follows_a_reference_that_had_none(render, plugpen_specs):
    from bidemosyn.geometry import make_T, rot_z

    cap = render(plugpen())
    own = perceive(cap, plugpen_specs)["marker"]
    T = cap.meta["gt"]["marker"]["T_world_obj"]
    assert own.axis_confident and own.T_world_obj[:3, 0] @ T[:3, 0] > 0.99  # the tip's cue
    turned = own._replace(T_world_obj=own.T_world_obj @ make_T(rot_z(np.pi)))  # the demo's frame, half a turn
    blind = turned._replace(axis_confident=False)  # the demo saw no cue: its sign is a convention
    est = perceive(cap, plugpen_specs, reference={"marker": blind})["marker"]
    assert not est.axis_confident and est.T_world_obj[:3, 0] @ T[:3, 0] < -0.99
    assert np.allclose(est.T_world_obj[:3, 2], own.T_world_obj[:3, 2]) and np.linalg.det(est.T_world_obj[:3, :3]) > 0
    seen = perceive(cap, plugpen_specs, reference={"marker": turned})["marker"]  # the demo's sign from the same cue
    assert seen.axis_confident and seen.T_world_obj[:3, 0] @ T[:3, 0] > 0.99


def test_denoised_ignores_invalid_pixels_and_keeps_a_valid_majority():
    """The median of a window is taken over its valid depths only: a hole's border keeps its
    surface's depth (invalid pixels read as 0 would make it one of the window's lowest
    depths, nearer the camera), and a pixel whose window is mostly invalid is dropped."""
    from bidemosyn.capture import Camera

    rng = np.random.default_rng(0)
    depth = (1.4 + rng.normal(0.0, 0.006, (60, 80))).astype(np.float32)
    depth[20:40, 30:50] = np.nan  # a hole
    depth[5, 5] = np.nan  # one invalid pixel
    cam = Camera(80, 60, np.array([[100.0, 0, 40], [0, 100.0, 30], [0, 0, 1]]), np.eye(4))
    cap = Capture(np.zeros((60, 80, 3), np.uint8), depth, cam, {}, None)
    f = denoised(cap, 3).depth
    assert np.isnan(f[20:40, 30:50]).all() and np.isnan(f[5, 5])  # invalid stays invalid
    win = np.lib.stride_tricks.sliding_window_view(np.pad(depth, 1, constant_values=np.nan), (3, 3))
    valid = np.isfinite(depth)
    n = np.isfinite(win).sum(axis=(2, 3))
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            ref = np.nanmedian(win.reshape(60, 80, 9), axis=2)
    keep = valid & (n >= 5)
    assert np.array_equal(np.isfinite(f), keep)  # the image corners (4 valid of 9) are dropped too
    assert np.allclose(f[keep], ref[keep], atol=1e-7)
    rim = keep & (n < 9)  # along the hole: unbiased, as far from the camera as elsewhere
    assert abs(float(np.mean(f[rim] - 1.4))) < 0.0015


def test_mask_pixels_of_a_taller_neighbour_between_grid_samples_are_not_the_objects():
    """A mask drawn on the stride grid covers whole cells; along its edge those hold pixels of
    the surface beside it. A taller neighbour's (a can's rim in front of a mug) stand above
    every grid sample of the mask and are dropped; the object's own pixels are kept."""
    from types import SimpleNamespace

    from bidemosyn.perception.perceive import _above_samples

    scene = SimpleNamespace(stride=2, min_height=lambda d: np.full(np.shape(d), 0.004, np.float32))
    v, u = np.divmod(np.arange(36), 6)  # a 6x6 pixel mask
    h = np.full(36, 0.090)
    h[(v == 5) & (u % 2 == 1)] = 0.115  # the neighbour's rim on the last row, between grid columns
    depth = np.ones((6, 6), np.float32)
    keep = np.ones(36, bool)
    above = _above_samples(h, keep, v, u, scene, depth)
    assert above.sum() == 3 and np.all(h[above] == 0.115)
    h2 = h.copy()
    h2[(v == 5) & (u % 2 == 1)] = 0.093  # within the noise of the grid's top: the object's own
    assert not _above_samples(h2, keep, v, u, scene, depth).any()
    assert not _above_samples(h, keep, v, u, SimpleNamespace(stride=1, min_height=scene.min_height), depth).any()


def test_the_demo_estimate_gives_its_box_and_its_seen_extents():
    """With a reference, each spec carries the demo's fitted box and the extents of the
    demo's visible points, heights above the capture's table plane."""
    from bidemosyn.perception.cloud import Plane
    from bidemosyn.perception.perceive import _as_seen
    from bidemosyn.perception.spec import ObjectEstimate

    rng = np.random.default_rng(0)
    pts = np.c_[rng.uniform(-0.03, 0.03, 500), rng.uniform(-0.01, 0.0, 500), rng.uniform(0.72, 0.90, 500)]
    ref = ObjectEstimate(np.eye(4), np.array([0.06, 0.06, 0.18]), pts, np.zeros((500, 3), np.uint8),
                         np.zeros((4, 4), bool))
    spec = _as_seen(ObjectSpec("bottle", "bottle", "bottle"), ref, Plane(np.array([0.0, 0.0, 1.0]), 0.72))
    assert spec.size == pytest.approx((0.06, 0.06, 0.18))
    l, w, h = spec.seen_size
    assert l == pytest.approx(0.06, abs=0.003) and w == pytest.approx(0.01, abs=0.002) and h == pytest.approx(0.18, abs=0.003)
