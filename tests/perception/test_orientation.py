"""Orientation evidence of near-symmetric lying objects: a sign the shape cannot decide
follows the demo, and one the shape argues against is ambiguous, never a silent flip."""

import numpy as np

from bidemosyn.geometry import make_T, rot_z
from bidemosyn.perception import ObjectSpec, estimate_pose
from bidemosyn.perception.cloud import Plane
from bidemosyn.perception.config import PerceptionConfig
from bidemosyn.perception.orientation import ambiguous_orientation
from bidemosyn.perception.spec import ObjectEstimate

from tests.perception.perception_scenes import plugpen

TABLE = Plane(np.array([0.0, 0.0, 1.0]), 0.0)
CAMERA = np.array([0.0, -0.35, 1.0])
SPEC = ObjectSpec("pen", "pen", "pen", rests="lying")


def _pen_points(end_drop: float, noise: float, seed: int = 0, n: int = 3000) -> np.ndarray:
    """The upper half of a lying round pen (N, 3) along world x, 12 cm long and 16 mm
    thick, its +x fifth ``end_drop`` (share of its thickness) lower: a faint end cue."""
    rng = np.random.default_rng(seed)
    t = rng.uniform(-0.06, 0.06, n)
    phi = rng.uniform(-np.pi / 2, np.pi / 2, n)
    r = np.where(t > 0.036, 0.008 * (1 - end_drop), 0.008)
    p = np.stack([t, r * np.sin(phi), r + r * np.cos(phi)], axis=1)
    return p + rng.normal(0.0, noise, p.shape)


def _estimate(points, ref_yaw: float, sign_sigmas: float = 3.0):
    return estimate_pose(points, SPEC, TABLE, CAMERA, make_T(rot_z(ref_yaw), [0.0, 0.0, 0.008]),
                         sign_sigmas=sign_sigmas)


def test_a_faint_cue_follows_the_demo_and_reports_its_support():
    pts = _pen_points(0.08, 0.0002)  # contrast about 0.08: below what decides a sign
    along = _estimate(pts, 0.0)
    assert not along.axis_confident and along.T_world_obj[0, 0] > 0.99 and along.axis_support >= 3.0
    against = _estimate(pts, np.pi)  # the demo's x points the other way: the sign follows it
    assert not against.axis_confident and against.T_world_obj[0, 0] < -0.99 and against.axis_support <= -3.0


def test_noise_makes_a_faint_cue_no_evidence():
    pts = _pen_points(0.08, 0.004, n=400)  # 4 mm of depth noise on a 16 mm pen
    res = _estimate(pts, np.pi)
    assert not res.axis_confident and abs(res.axis_support) < 3.0


def test_a_strong_cue_decides_against_the_demo():
    res = _estimate(_pen_points(0.5, 0.0002), np.pi)  # the tip half as thick: the shape decides
    assert res.axis_confident and res.T_world_obj[0, 0] > 0.99 and res.axis_support > 3.0


def _estimate_of(confident: bool, support: float) -> ObjectEstimate:
    return ObjectEstimate(np.eye(4), np.ones(3), np.zeros((0, 3)), np.zeros((0, 3), np.uint8),
                          np.zeros((2, 2), bool), confident, 0.0, support)


def test_ambiguous_orientation_names_the_object_and_its_evidence():
    cfg = PerceptionConfig(sign_sigmas=3.0)
    assert ambiguous_orientation({"pen": _estimate_of(False, -4.0)}, cfg) is not None
    msg = ambiguous_orientation({"cup": _estimate_of(True, 9.0), "pen": _estimate_of(False, -4.0)}, cfg)
    assert "'pen'" in msg and "4.0 standard errors" in msg
    assert ambiguous_orientation({"pen": _estimate_of(False, -2.0)}, cfg) is None  # within the noise
    assert ambiguous_orientation({"pen": _estimate_of(True, -4.0)}, cfg) is None  # read from the pen itself
    assert ambiguous_orientation({"pen": _estimate_of(False, 0.0)}, cfg) is None  # no cue at all


def _cap_points(yaw: float, seed: int = 0, n: int = 60, noise: float = 0.0025, veil: int = 15) -> np.ndarray:
    """A lying cap (50 x 22 mm) turned ``yaw`` about z, seen by a noisy stereo camera at
    1.4 m: ``n`` points of its upper half with ``noise`` (m) and, beside one long side, a
    row of ``veil`` flying pixels 8-12 mm high (between its top and the table beyond)."""
    rng = np.random.default_rng(seed)
    t = rng.uniform(-0.025, 0.025, n)
    phi = rng.uniform(-np.pi / 2, np.pi / 2, n)
    r = 0.011
    p = np.stack([t, r * np.sin(phi), r + r * np.cos(phi)], axis=1) + rng.normal(0.0, noise, (n, 3))
    v = np.stack([rng.uniform(-0.025, 0.025, veil), np.full(veil, 0.02) + rng.normal(0, 0.002, veil),
                  rng.uniform(0.008, 0.012, veil)], axis=1)
    p = np.concatenate([p, v])
    return p @ rot_z(yaw)[:3, :3].T


def test_a_few_noisy_points_and_a_veil_keep_a_lying_caps_axis():
    """On noisy depth a lying cap's axis is the direction about which its points fit a
    lying cylinder's cross-section: the principal axis of its points turns toward the
    veil of flying pixels beside it (tens of degrees), the cross-section's does not."""
    from bidemosyn.perception.fit import lying_axis

    pca_deg, fit_deg = [], []
    for seed in range(12):
        yaw = 0.4 * seed
        q = _cap_points(yaw, seed) @ rot_z(-yaw)[:3, :3].T  # in the cap's frame: the axis is x
        xy, h = q[:, :2], q[:, 2]
        pca = np.linalg.eigh(np.cov((xy - xy.mean(axis=0)).T))[1][:, 1]
        fit = lying_axis(xy, h, 0.011, 0.0025)
        pca_deg.append(np.degrees(np.arccos(min(abs(pca[0]), 1.0))))
        fit_deg.append(np.degrees(np.arccos(min(abs(fit[0]), 1.0))))
    assert np.mean(pca_deg) > 10.0 and np.mean(fit_deg) < 7.0, (pca_deg, fit_deg)
    assert max(fit_deg) < 13.0 < max(pca_deg)
    # estimate_pose takes it on noisy depth (noise above clean_k: 2.5 mm at the cap's 1.06 m)
    # with the demo's cap size, and the principal axis on clean depth
    spec, ref_size = ObjectSpec("cap", "cap", "cap", rests="lying"), np.array([0.05, 0.022, 0.022])
    off = {}
    for k in (0.0022, 0.0):
        err = []
        for seed in range(12):
            yaw = 0.4 * seed
            res = estimate_pose(_cap_points(yaw, seed), spec, TABLE, CAMERA, make_T(rot_z(yaw), [0.0, 0.0, 0.011]),
                                ref_size=ref_size, noise_k=k, clean_k=0.0006)
            err.append(np.degrees(np.arccos(min(abs(res.T_world_obj[:3, 0] @ rot_z(yaw)[:3, 0]), 1.0))))
        off[k] = np.mean(err)
    assert off[0.0022] < 7.0 < 10.0 < off[0.0], off


def test_holes_all_round_a_short_cap_cut_neither_end():
    """A stereo camera's holes over a dark cap border every part of it: its ends are no
    more occluded than its middle, so neither counts as cut and the sign follows the demo
    (the end the holes happen to border more would flip it)."""
    pts = _pen_points(0.0, 0.0002, n=400) * np.array([0.4, 1.0, 1.0])  # 48 mm long, the demo's 60
    middle = np.abs(pts[:, 0]) < 0.017
    ends = [np.flatnonzero(pts[:, 0] < -0.019)[:8], np.flatnonzero(pts[:, 0] > 0.019)[:3]]
    pts = np.concatenate([pts[middle], pts[ends[0]], pts[ends[1]], [[-0.024, 0.0, 0.008], [0.024, 0.0, 0.008]]])
    occ = np.ones(len(pts), bool)  # every point borders a hole: 9 of them at the -x end, 4 at the +x end
    for ref_yaw, sign in ((0.0, 1.0), (np.pi, -1.0)):
        res = estimate_pose(pts, SPEC, TABLE, CAMERA, make_T(rot_z(ref_yaw), [0.0, 0.0, 0.008]),
                            occluded=occ, ref_size=np.array([0.06, 0.016, 0.016]), sign_sigmas=3.0)
        assert res.T_world_obj[0, 0] * sign > 0.99, ref_yaw
    one_end = pts[:, 0] < -0.018  # an occluder at the -x end only: that end is cut, the pen runs on past it
    res = estimate_pose(pts, SPEC, TABLE, CAMERA, make_T(rot_z(np.pi), [0.0, 0.0, 0.008]),
                        occluded=one_end, ref_size=np.array([0.06, 0.016, 0.016]), sign_sigmas=3.0)
    assert abs(res.size[0] - 0.06) < 1e-6


def _cut_pen(hide: str, tip_drop: float = 0.5, noise: float = 0.0002) -> tuple[np.ndarray, np.ndarray]:
    """A pen whose +x fifth is its tip (``tip_drop`` thinner), with its last fifth at the
    ``hide`` end ("tip" or "back") cut off by an occluder: the points (N, 3) left and which
    of them border the occluder (N,) bool."""
    pts = _pen_points(tip_drop, noise)
    side = 1.0 if hide == "tip" else -1.0
    pts = pts[pts[:, 0] * side < 0.036]
    return pts, pts[:, 0] * side > 0.03


def _cut_estimate(hide: str, ref_yaw: float, tip_drop: float = 0.5):
    pts, occ = _cut_pen(hide, tip_drop)
    return estimate_pose(pts, SPEC, TABLE, CAMERA, make_T(rot_z(ref_yaw), [0.0, 0.0, 0.008]), occluded=occ,
                         ref_size=np.array([0.12, 0.016, 0.016]), sign_sigmas=3.0)


def _as_estimate(res) -> ObjectEstimate:
    return ObjectEstimate(res.T_world_obj, res.size, np.zeros((0, 3)), np.zeros((0, 3), np.uint8),
                          np.zeros((2, 2), bool), res.axis_confident, 0.0, res.axis_support, res.axis_hidden)


def test_a_visible_end_as_high_as_the_middle_puts_the_thin_end_behind_the_occluder():
    """With its tip hidden, a pen's visible end is as high as its middle: it is not the thin
    end, so the hidden one is, whichever way the demo points; the length is the demo's."""
    for ref_yaw in (0.0, np.pi):
        res = _cut_estimate("tip", ref_yaw)
        assert res.axis_confident and not res.axis_hidden and res.T_world_obj[0, 0] > 0.99, ref_yaw
        assert abs(res.size[0] - 0.12) < 1e-6 and ambiguous_orientation({"pen": _as_estimate(res)}) is None


def test_a_visible_tip_decides_the_sign_with_the_other_end_hidden():
    """With the back end hidden, the visible tip alone is a strong cue: the sign is read
    from the pen, against a demo pointing the other way, and nothing is ambiguous."""
    res = _cut_estimate("back", np.pi)
    assert res.axis_confident and not res.axis_hidden and res.T_world_obj[0, 0] > 0.99 and res.axis_support > 3.0
    assert abs(res.size[0] - 0.12) < 1e-6


def test_a_faintly_thinner_visible_end_with_the_other_hidden_is_ambiguous():
    """A visible end clearly lower than the middle but by less than a cue that decides (a
    faint tip, 8 % thinner) is neither the thin end for sure nor level with the middle: the
    sign follows the demo, either way, the estimate says an end was hidden, and the
    orientation check rejects the capture. The far side, the occluder's cut, is no end."""
    for ref_yaw, sign in ((0.0, 1.0), (np.pi, -1.0)):
        res = _cut_estimate("back", ref_yaw, tip_drop=0.08)
        assert not res.axis_confident and res.axis_hidden, ref_yaw
        assert res.T_world_obj[0, 0] * sign > 0.99
        assert "hidden" in ambiguous_orientation({"pen": _as_estimate(res)})


def _hide_end(cap, mask: np.ndarray, axis_world: np.ndarray, share: float, tip: bool):
    """``cap`` with the ``share`` of ``mask``'s pixels farthest along (``tip``) or against
    the object's x axis ``axis_world`` (3,) without depth: an occluder over that end."""
    from dataclasses import replace

    from bidemosyn.perception.cloud import pixels_to_world

    v, u = np.nonzero(mask)
    p = pixels_to_world(cap.depth, cap.camera, v, u, (0.05, 5.0))
    along = (p @ axis_world) * (1.0 if tip else -1.0)
    cut = np.isfinite(along) & (along >= np.nanquantile(along, 1.0 - share))
    depth = cap.depth.copy()
    depth[v[cut], u[cut]] = np.nan
    return replace(cap, depth=depth)


def test_a_hidden_marker_end_signs_it_from_the_end_in_view(render, plugpen_specs):
    """With the marker's tip behind an occluder, its visible back end is as high as its
    middle and the tip is taken to be the hidden end; with its back end hidden, the tip in
    view decides. Either way the sign is the demo's own and nothing is ambiguous, and a
    demo whose own sign rests on no cue sets the sign (`_sign_as_reference`)."""
    from bidemosyn.perception import perceive

    cap = render(plugpen())
    demo = perceive(cap, plugpen_specs)
    assert demo["marker"].axis_confident
    x = demo["marker"].T_world_obj[:3, 0]
    for tip in (True, False):
        est = perceive(_hide_end(cap, demo["marker"].mask, x, 0.25, tip=tip), plugpen_specs, reference=demo)
        assert est["marker"].axis_confident and not est["marker"].axis_hidden, tip
        assert est["marker"].T_world_obj[:3, 0] @ x > 0.99 and ambiguous_orientation(est) is None
    flipped = demo["marker"].T_world_obj.copy()
    flipped[:3, :2] *= -1.0
    by_convention = dict(demo, marker=demo["marker"]._replace(T_world_obj=flipped, axis_confident=False))
    again = perceive(_hide_end(cap, demo["marker"].mask, x, 0.25, tip=True), plugpen_specs, reference=by_convention)
    assert not again["marker"].axis_hidden and again["marker"].T_world_obj[:3, 0] @ x < -0.99
