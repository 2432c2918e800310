"""From a capture to per-object estimates: segment, lift to 3-D, estimate pose and box; and,
with :func:`perceive_scene`, the other objects on the table as obstacles (:mod:`.obstacles`)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np

from ..capture import Capture
from ..errors import InputError
from .cloud import Plane, SceneCloud, auto_stride, pixels_to_world, scene_cloud
from .config import DEFAULT_CONFIG, PerceptionConfig
from .flying_pixels import flying_pixels
from .obstacles import DEFAULT_OBSTACLES, ObstacleConfig, TableObstacle, table_obstacles
from .occlusion import occluded_outline
from .categories import category_prior
from .pose import MIN_POINTS, estimate_pose, reference_closed_top, table_frame, top_band_depth, upright_round
from .robot_mask import robot_masker
from .segment import Segmenter, make_segmenter
from .seen_size import seen_size
from .silhouette import CLOSE_PX, object_outline
from .silhouette_held import agreed_top, held_by_silhouette
from .segment.classic import ClassicConfig
from .shallow import (expected_height, is_shallow, relief_limit, silhouette_pixels, silhouette_pose, surface_points,
                      table_colour)
from .spec import ObjectEstimate, ObjectSpec
from .support import support_of

DEFAULT_WORKSPACE = ((0.0, 0.0), (0.675, 0.615))  # the primary workcell's, if none is given
MIN_HEIGHT = DEFAULT_CONFIG.min_height
DENOISE_K = DEFAULT_CONFIG.denoise_k  # depth noise (sigma at 1 m, metres) above which depth is median-filtered


def denoised(capture: Capture, ksize: int = 5) -> Capture:
    """A copy of ``capture`` with its depth median-filtered over ``ksize`` x ``ksize``
    windows (3 or 5): each valid pixel takes the median of the valid depths in its window, and
    stays valid only where they are the window's majority. Invalid pixels (holes, flying
    pixels taken out) take no part: were they read as a depth of 0 (an image filter's
    fill), a window holding a few of them would return one of its lowest valid depths, a
    point nearer the camera than the surface (along a hole's or a removed edge's border, a
    lying marker's top rose by 10 mm under 6 mm of depth noise). Invalid pixels stay invalid."""
    import cv2

    if ksize not in (3, 5):
        raise ValueError(f"ksize must be 3 or 5, got {ksize}")
    d = np.asarray(capture.depth, np.float32)
    valid = np.isfinite(d) & (d > 0)
    f = cv2.medianBlur(np.where(valid, d, np.float32(0.0)), ksize)  # exact where the whole window is valid
    r, H, W = ksize // 2, d.shape[0], d.shape[1]
    border = valid & (cv2.erode(valid.astype(np.uint8), np.ones((ksize, ksize), np.uint8),
                                borderType=cv2.BORDER_CONSTANT, borderValue=0) == 0)
    v, u = np.nonzero(border)  # valid pixels with an invalid one (or the image's edge) in their window
    pad = np.pad(np.where(valid, d, np.float32(np.inf)), r, constant_values=np.inf)
    win = np.stack([pad[v + i, u + j] for i in range(ksize) for j in range(ksize)])
    win.sort(axis=0)  # invalid (+inf) last
    n = np.count_nonzero(np.isfinite(win), axis=0)
    last = ksize * ksize - 1
    cols = np.arange(len(v))
    lo, hi = win[np.clip((n - 1) // 2, 0, last), cols], win[np.clip(n // 2, 0, last), cols]
    with np.errstate(invalid="ignore"):
        f[v, u] = np.where(2 * n > ksize * ksize, np.where(n % 2 == 1, lo, (lo + hi) / 2), np.nan)
    f = np.where(valid, f, np.nan).astype(np.float32)
    return Capture(capture.rgb, f, capture.camera, capture.meta, capture.robot_joints, capture.path)


def _workspace(workcell: Any) -> tuple[tuple[float, float], tuple[float, float]]:
    if workcell is None:
        return DEFAULT_WORKSPACE
    ws = workcell.workspace
    return tuple(ws.center), tuple(ws.size)


def build_segmenter(name: str, workcell: Any = None, seed: int = 0, **options: Any) -> Segmenter:
    """A segmenter by name; ``classic`` gets the workcell's workspace split and, when the
    workcell's robot model loads, a robot masker."""
    if name == "classic":
        if "config" not in options:
            keys = set(ClassicConfig.__dataclass_fields__)
            cfg = {k: options.pop(k) for k in list(options) if k in keys}
            cfg.setdefault("workspace_center_x", _workspace(workcell)[0][0])
            cfg.setdefault("seed", seed)
            options["config"] = ClassicConfig(**cfg)
        if workcell is not None and "robot" not in options:
            options["robot"] = robot_masker(workcell)
    return make_segmenter(name, **options)


class ObjectPoints(NamedTuple):
    """A mask lifted to 3-D: ``points`` (N, 3) world, ``colors`` (N, 3) uint8, the refined
    ``mask`` (H, W) (valid depth above the table) and ``occluded`` (N,) bool, points on
    the outline next to an occluder (see :mod:`.occlusion`)."""

    points: np.ndarray
    colors: np.ndarray
    mask: np.ndarray
    occluded: np.ndarray


def _above_samples(h: np.ndarray, keep: np.ndarray, v: np.ndarray, u: np.ndarray, scene: SceneCloud,
                   depth: np.ndarray) -> np.ndarray:
    """(N,) bool: the mask pixels (rows ``v``, columns ``u``, heights ``h`` (N,) m) that stand
    higher than every kept pixel of the segmentation grid in the mask (``keep``) by more than
    the table noise there: a mask drawn on the grid and widened to whole grid cells covers, along
    its edge, pixels of the surface next to it; those of a taller neighbour (a can in front of a
    mug: its rim) would make the object that tall."""
    s = scene.stride
    on_grid = keep & (v % s == 0) & (u % s == 0)
    if s <= 1 or not on_grid.any():
        return np.zeros(len(h), bool)
    top = float(h[on_grid].max()) + float(scene.min_height(depth[v[on_grid], u[on_grid]]).max())
    with np.errstate(invalid="ignore"):
        return h > top


def object_points(capture: Capture, scene: SceneCloud, mask: np.ndarray, *, max_points: int = 3000,
                  min_height: float | None = None, support: float = 0.0) -> ObjectPoints:
    """The points of a mask; at most ``max_points``, evenly spread over it (the occluded
    outline points are always kept). ``min_height``: the table-noise floor (m), default the
    scene's config; ``support``: the height (m) above the table of the surface the object
    stands on, whose points (below it plus the noise floor) are not the object's; the
    occlusion ring is ``occlusion_ring_cells`` grid strides wide."""
    cfg = scene.config
    rows, cols = np.flatnonzero(mask.any(axis=1)), np.flatnonzero(mask.any(axis=0))
    if len(rows) == 0:
        return ObjectPoints(np.zeros((0, 3)), np.zeros((0, 3), np.uint8), np.zeros(mask.shape, bool), np.zeros(0, bool))
    v, u = np.nonzero(mask[rows[0]: rows[-1] + 1, cols[0]: cols[-1] + 1])
    v, u = v + rows[0], u + cols[0]
    p = pixels_to_world(capture.depth, capture.camera, v, u, cfg.depth_range)
    h = scene.plane.height(p)
    with np.errstate(invalid="ignore"):
        keep = np.all(np.isfinite(p), axis=1) & (
            h > support + scene.min_height(capture.depth[v, u], floor=min_height))
    pad = cfg.flying_band_px + 1  # the object's pixels on no surface (mixed at its depth edges) are not its points
    r0, c0 = max(0, int(rows[0]) - pad), max(0, int(cols[0]) - pad)
    region = capture.depth[r0: int(rows[-1]) + 1 + pad, c0: int(cols[-1]) + 1 + pad]
    keep &= ~flying_pixels(region, 1, scene.focal, scene.noise_k, cfg)[v - r0, u - c0]
    keep &= ~_above_samples(h, keep, v, u, scene, capture.depth)
    v, u, p = v[keep], u[keep], p[keep]
    refined = np.zeros(mask.shape, bool)
    refined[v, u] = True
    box = (int(rows[0]), int(rows[-1]) + 1, int(cols[0]), int(cols[-1]) + 1)  # holds the refined mask too
    occ = occluded_outline(capture.depth, refined, box=box, ring=cfg.occlusion_ring_cells * scene.stride,
                           margin=cfg.occlusion_margin, own=mask & ~refined & np.isfinite(capture.depth),
                           min_hole=2 * cfg.flying_band_px + 1)[v, u]
    if len(p) > max_points:
        sel = np.zeros(len(p), bool)
        sel[np.linspace(0, len(p) - 1, max_points).astype(int)] = True
        sel |= occ
        v, u, p, occ = v[sel], u[sel], p[sel], occ[sel]
    return ObjectPoints(p, capture.rgb[v, u], refined, occ)


class PerceivedScene(NamedTuple):
    """What :func:`perceive_scene` finds: ``objects`` (name -> :class:`ObjectEstimate`, in
    the order of the specs) and ``obstacles``, the objects on the table no prompt names."""

    objects: dict[str, ObjectEstimate]
    obstacles: list[TableObstacle]


def perceive(capture: Capture, specs: Sequence[ObjectSpec], segmenter: str | Segmenter = "classic",
             reference: Mapping[str, ObjectEstimate] | None = None, **options: Any) -> dict[str, ObjectEstimate]:
    """Perceive every object of ``specs`` in ``capture``: :func:`perceive_scene` without the
    obstacles (same arguments)."""
    return perceive_scene(capture, specs, segmenter, reference, obstacles=None, **options).objects


def perceive_scene(capture: Capture, specs: Sequence[ObjectSpec], segmenter: str | Segmenter = "classic",
                   reference: Mapping[str, ObjectEstimate] | None = None, *, workcell: Any = None,
                   stride: int | None = None, seed: int = 0, max_points: int = 3000, denoise: bool = True,
                   config: PerceptionConfig | None = None, obstacles: ObstacleConfig | None = DEFAULT_OBSTACLES,
                   **segmenter_options: Any) -> PerceivedScene:
    """Perceive every object of ``specs`` in ``capture``, and the other objects on the table.

    Args:
        capture: the RGB-D frame.
        specs: the objects (names unique).
        segmenter: a segmenter name (see :func:`~.segment.segmenter_names`) or instance.
        reference: the demo's own estimates by name: axis signs and the yaw of symmetric
            objects follow them. None when perceiving the demo itself.
        workcell: a :class:`~bidemosyn.workcell.Workcell` (workspace, robot model) or None.
        stride: pixel step of the segmentation grid; None: derived from the camera (the
            step whose spacing on the workspace is ``config.grid_spacing``).
        seed: seed of every random choice (plane RANSAC, cluster splits).
        max_points: points per object used by the pose fit.
        denoise: median-filter the depth (3x3) when the table shows noise above
            ``config.denoise_k`` (sigma at 1 m); the estimates' masks and colours are unchanged.
        config: camera- and table-independent settings (:class:`~.config.PerceptionConfig`).
        obstacles: how the objects no prompt names are found (:class:`~.obstacles.ObstacleConfig`);
            None: not looked for.

    Returns:
        :class:`PerceivedScene`: name -> :class:`ObjectEstimate` in the order of ``specs``,
        and the obstacles.

    Raises:
        InputError: an object is not found or its mask has too few valid 3-D points (the
            message names the object).
    """
    names = [s.name for s in specs]
    if len(set(names)) != len(names):
        raise InputError(f"object names must be unique, got {names}")
    cfg = config or DEFAULT_CONFIG
    centre, size = _workspace(workcell)
    if stride is None:
        stride = auto_stride(capture, workspace_center=centre, workspace_size=size, config=cfg)
    scene = scene_cloud(capture, workspace_center=centre, workspace_size=size, stride=stride, seed=seed, config=cfg)
    if reference is not None:  # what the demo saw of each object ranks look-alike candidates
        specs = [_as_seen(s, reference[s.name], scene.plane) if s.name in reference else s for s in specs]
    raw = None  # the depth before the median filter, flying pixels out: the obstacles' tops
    if denoise and scene.noise_k > cfg.denoise_k:  # flying pixels out first: a median would smooth them into a skirt
        fly = flying_pixels(capture.depth, 1, scene.focal, scene.noise_k, cfg)
        unfiltered = replace(capture, depth=np.where(fly, np.float32(np.nan), capture.depth))
        capture = denoised(unfiltered, 3)
        scene = scene_cloud(capture, workspace_center=centre, workspace_size=size, stride=stride, seed=seed,
                            config=cfg)
        if obstacles is not None:
            raw = scene_cloud(unfiltered, workspace_center=centre, workspace_size=size, stride=stride, seed=seed,
                              config=cfg)
    seg = build_segmenter(segmenter, workcell, seed=seed, **segmenter_options) if isinstance(segmenter, str) \
        else segmenter
    masks = seg.segment(capture, specs, scene)
    cam_pos = np.asarray(capture.camera.T_world_camera)[:3, 3]
    out: dict[str, ObjectEstimate] = {}
    for spec in specs:
        if spec.name not in masks:
            raise InputError(f"object '{spec.name}': the {seg.name} segmenter returned no mask", capture.path)
        ref = None if reference is None else reference.get(spec.name)
        shallow = _shallow_estimate(capture, scene, spec, masks[spec.name], ref)
        if shallow is not None:
            out[spec.name] = shallow
            continue
        pts, cols, mask, occ = object_points(capture, scene, masks[spec.name], max_points=max_points)
        if len(pts) < MIN_POINTS:
            raise InputError(f"object '{spec.name}': its mask has {len(pts)} valid 3-D points above the table "
                             f"(need {MIN_POINTS}); the mask is empty or misses the object", capture.path)
        kw = dict(occluded=occ, ref_size=None if ref is None else ref.size, noise_k=scene.noise_k,
                  sign_sigmas=cfg.sign_sigmas, clean_k=cfg.denoise_k)
        if ref is not None and upright_round(spec):  # a capture measures its top as its demo's was
            kw["ref_closed"] = reference_closed_top(ref.T_world_obj, ref.size, ref.points, ref.depth_sigma)
        if scene.noise_k > cfg.denoise_k and upright_round(spec):  # noisy depth: the colour outline's rays too
            kw["outline"] = _outline(capture, scene, masks, spec.name, pts, cam_pos,
                                     cup=(spec.shape or category_prior(spec.category).shape) == "mug")
            kw["occlusion_margin"] = cfg.occlusion_margin
            pts, cols, occ = _off_the_top_band(kw["outline"], capture, scene, pts, cols, occ, cam_pos, cfg)
            kw["occluded"] = occ
        T_ref = None if ref is None else ref.T_world_obj
        res = estimate_pose(pts, spec, scene.plane, cam_pos, T_ref, **kw)
        # what it stands on: the table, or the top of what lies beneath it (then the pose is
        # estimated again on that surface: its bottom, height and resting z start there)
        T_wt = table_frame(scene.plane)
        q = (pts - T_wt[:3, 3]) @ T_wt[:3, :3]
        centre = ((res.T_world_obj[:3, 3] - T_wt[:3, 3]) @ T_wt[:3, :3])[:2]
        depth = float(np.median(np.linalg.norm(pts - cam_pos, axis=1)))
        support = support_of(scene, mask, q, centre, T_wt, float(scene.min_height(depth)), depth)
        if support.height > 0:  # without the support's own points (its top around the object's foot)
            on_pts = object_points(capture, scene, masks[spec.name], max_points=max_points, support=support.height)
            if len(on_pts.points) >= MIN_POINTS:
                pts, cols, mask, occ = on_pts
                pts, cols, occ = _off_the_top_band(kw.get("outline"), capture, scene, pts, cols, occ, cam_pos, cfg)
                kw["occluded"] = occ
                on = Plane(scene.plane.normal, scene.plane.offset + support.height)
                res = estimate_pose(pts, spec, on, cam_pos, T_ref, **kw)
        T, confident = _sign_as_reference(res.T_world_obj, res.axis_confident, ref)
        # a cue means nothing against a reference whose own sign rests on no cue (the demo saw
        # none), and a hidden end then hides no evidence either
        comparable = ref is None or ref.axis_confident
        support = res.axis_support if comparable else 0.0
        sigma = float(scene.noise_k * depth * depth) if scene.noise_k > cfg.denoise_k else 0.0
        out[spec.name] = ObjectEstimate(T, res.size, pts, cols, mask, confident, sigma, support,
                                        res.axis_hidden and comparable and not confident)
    if obstacles is None:
        return PerceivedScene(out, [])
    robot = getattr(seg, "robot", None) or (robot_masker(workcell) if workcell is not None else None)
    boxes = [(e.T_world_obj, e.size) for e in out.values()]
    return PerceivedScene(out, table_obstacles(capture, scene, masks.values(), robot, obstacles, boxes, raw))


def _as_seen(spec: ObjectSpec, ref: ObjectEstimate, plane: Plane) -> ObjectSpec:
    """``spec`` with the demo's estimate ``ref`` of it: its box size and the extents of its
    visible points (heights above ``plane``, the table the camera sees now: the same table
    in the world frame)."""
    pts = np.asarray(ref.points, float).reshape(-1, 3)
    seen = seen_size(pts[:, :2], plane.height(pts)) if len(pts) >= 3 else None
    return replace(spec, size=tuple(float(v) for v in ref.size),
                   seen_size=None if seen is None else tuple(float(v) for v in seen))


def _shallow_estimate(capture: Capture, scene: SceneCloud, spec: ObjectSpec, mask: np.ndarray,
                      ref: ObjectEstimate | None) -> ObjectEstimate | None:
    """The estimate of a shallow lying round object (:mod:`.shallow`) from its mask's pixels
    of another colour than the table's, or None where the object is not one (upright, not
    round, or tall enough for the depth at its pixels). The object lies on the table plane."""
    prior = category_prior(spec.category)
    shape = spec.shape or prior.shape
    if spec.rests != "lying" or shape not in ("cylinder", "mug", "spout"):
        return None
    v, u = np.nonzero(mask)
    z = capture.depth[v, u]
    z = z[np.isfinite(z) & (z > 0)]
    if len(z) == 0 or not is_shallow(spec, relief_limit(scene, float(np.median(z)))):
        return None
    table = table_colour(capture, scene)
    if table is None:
        return None
    v, u = silhouette_pixels(capture, mask, table)
    if len(v) < MIN_POINTS:
        raise InputError(f"object '{spec.name}': its mask has {len(v)} pixels of another colour than the table "
                         f"(need {MIN_POINTS}); the mask is empty or misses the object", capture.path)
    T_wt = table_frame(scene.plane)
    R_ref_t = None if ref is None else T_wt[:3, :3].T @ np.asarray(ref.T_world_obj, float)[:3, :3]
    radius = None if ref is None else float(ref.size[1]) / 2  # a prism's width from above depends on its roll
    cfg = scene.config
    pose = silhouette_pose(capture, scene.plane, T_wt, v, u, radius, expected_height(spec) / 2, R_ref_t,
                           cfg.sign_sigmas)
    T = np.eye(4)
    T[:3, :3] = T_wt[:3, :3] @ pose.R_table_obj
    T[:3, 3] = T_wt[:3, :3] @ pose.centre + T_wt[:3, 3]
    if spec.origin == "contact":
        T[:3, 3] -= T_wt[:3, 2] * pose.centre[2]  # the contact line's middle
    pts, idx = surface_points(capture, T_wt, pose)
    if len(pts) < MIN_POINTS:  # the footprint itself, on the axis plane
        fp = pose.footprint
        pts = np.column_stack([fp.xy, np.full(len(fp.xy), fp.height)]) @ T_wt[:3, :3].T + T_wt[:3, 3]
        idx = np.arange(len(pts))
    refined = np.zeros(mask.shape, bool)
    refined[v, u] = True
    T, confident = _sign_as_reference(T, pose.axis_confident, ref)
    support = 0.0 if ref is not None and not ref.axis_confident else pose.axis_support
    cam_pos = np.asarray(capture.camera.T_world_camera, float)[:3, 3]
    depth = float(np.median(np.linalg.norm(pts - cam_pos, axis=1)))
    sigma = float(scene.noise_k * depth * depth) if scene.noise_k > cfg.denoise_k else 0.0
    return ObjectEstimate(T, pose.size, pts, capture.rgb[v[idx], u[idx]], refined, confident, sigma, support)


def _outline(capture: Capture, scene: SceneCloud, masks: Mapping[str, np.ndarray], name: str, pts: np.ndarray,
             cam_pos: np.ndarray, cup: bool = False):
    """The rays through the colour outline of object ``name`` (:func:`~.silhouette.object_outline`):
    its silhouette may reach below its mask by the table's noise floor at its depth (the foot
    the mask misses) and the flying band; the other objects' masks cut it. A ``cup``'s
    silhouette has its gaps closed (:data:`~.silhouette.CLOSE_PX`: a shaded rim corner) and
    comes with the rays (a cup is one colour: its top is the one its silhouette and depth
    agree on, :func:`_off_the_top_band`); another object's is left out (a bottle's cap may
    be another colour than its body)."""
    others = np.zeros(masks[name].shape, bool)
    for other, m in masks.items():
        if other != name:
            others |= m
    rng = float(np.median(np.linalg.norm(pts - cam_pos, axis=1)))
    reach = float(scene.min_height(rng)) + (2 * scene.config.flying_band_px + 1) * rng / max(scene.focal, 1e-9)
    rays = object_outline(capture.rgb, capture.depth, capture.camera.K, capture.camera.T_world_camera,
                          masks[name], others, rng, scene.focal, reach, CLOSE_PX if cup else 0)
    return rays if rays is None or cup else rays._replace(silhouette=None)


def _off_the_top_band(outline, capture: Capture, scene: SceneCloud, pts: np.ndarray, cols: np.ndarray,
                      occ: np.ndarray, cam_pos: np.ndarray,
                      cfg: PerceptionConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A cup's points (N, 3) (world, m), colours and occlusion flags (N,) without those its
    colour silhouette (kept with a cup's ``outline``) does not hold above the bottom of its
    top band: :func:`~.pose.top_band_depth` (under the depth noise at the cup) below the
    top that silhouette and depth agree on (:func:`~.silhouette_held.agreed_top`). There a
    stereo matcher's fill (table pixels at the rim's depth) would lift the cup's top and
    shape its rim's fit; lower down they are kept (a shaded face the silhouette missed).
    Unchanged without a silhouette (no outline, not a cup) or an agreed top."""
    sil = None if outline is None else outline.silhouette
    if sil is None or not sil.any():
        return pts, cols, occ
    h = scene.plane.height(pts)
    held = held_by_silhouette(sil, capture.camera, pts)
    top = agreed_top(held, h, cfg.silhouette_min_share, MIN_POINTS)
    if top is None:
        return pts, cols, occ
    depth = float(np.median(np.linalg.norm(pts - cam_pos, axis=1)))
    band = top_band_depth(float(scene.noise_k * depth * depth))
    keep = held | (h < top - band)
    return pts[keep], cols[keep], occ[keep]


def _sign_as_reference(T_world_obj: np.ndarray, confident: bool, ref: ObjectEstimate | None) -> tuple[np.ndarray, bool]:
    """An x-axis sign read from the capture's own shape cue means nothing for an object
    whose reference (the demo's estimate) took its sign from no cue (the demo saw none: a
    pen cap seen into its bore in one capture, not in the demo): the sign then follows the
    reference, as where the capture shows no cue either. The frame is turned half a turn
    about its z axis where that is the table's normal (x and y flip), and the estimate is
    not confident. Anything else is returned as it is."""
    if ref is None or ref.axis_confident or not confident:
        return T_world_obj, confident
    T = np.asarray(T_world_obj, float)
    if float(T[:3, 0] @ np.asarray(ref.T_world_obj, float)[:3, 0]) >= 0 or abs(T[2, 2]) < 0.9:
        return T_world_obj, False
    T = T.copy()
    T[:3, :2] *= -1.0
    return T, False
