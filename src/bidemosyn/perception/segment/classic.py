"""The ``classic`` segmenter: geometry first, no weights.

1. Keep workspace points higher than ``min_height`` above the table plane, minus the
   robot's own pixels (rendered from the workcell model at the recorded joint state).
2. Cluster them by connectivity on a top-down grid (``cell`` metres, at least 3/4 of the
   pixel grid's spacing on the far workspace, so sparse grids of far or wide-angle cameras
   stay connected); clusters smaller than ``min_area`` (m^2, converted to grid points at
   the cluster's depth and the camera's focal length) are dropped.
3. Describe each cluster (footprint extents, height, colour) and match clusters to objects
   with the Hungarian algorithm on a cost made of the category's size prior, the colour
   word of the prompt (if any) and the arm's workspace half (left arm: x < centre).
4. An object left without a cluster splits a cluster in two (2-means on position and
   colour) when that lowers the total cost and the parts differ in colour: touching or
   stacked objects separate.

Where an object is shallow (:mod:`..shallow`: its expected height within
``PerceptionConfig.shallow_sigmas`` of the depth noise), the workspace points whose colour
is not the table's join the foreground of step 1 (depth holes taken where their rays meet
the table plane), and a cluster lower than that relief limit has an unobserved height: its
size cost takes the height nearest the object's expected one up to the limit.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ...capture import Capture
from ...errors import AmbiguousObjectError, ConfigError, InputError
from ..categories import category_prior, prompt_color, size_cost
from ..cloud import SceneCloud
from ..order_stats import median, percentile
from ..pose import above_foot
from ..top_down_components import top_down_components
from ..robot_mask import RobotMasker
from ..seen_size import seen_size
from ..shallow import (beside_taller, colour_foreground, expected_height, holes_on_plane, is_shallow, relief_limit,
                       table_colour, workspace_depth)
from ..spec import ObjectSpec
from .assign import min_cost_assignment
from .kmeans import kmeans2, rgb_to_lab


@dataclass(frozen=True)
class ClassicConfig:
    """Parameters of the classic segmenter.

    Attributes:
        min_height: points lower than this above the table plane are table (m); raised
            to 3.5 sigma of the measured depth noise.
        cell: top-down clustering grid (m), raised to 3/4 of the pixel grid's spacing at
            the 90th percentile depth of the foreground; clusters closer than ~2 cells merge.
        min_area: smallest cluster kept (m^2 facing the camera; a grid point covers
            ``(stride * depth / f)^2``).
        min_points: smallest cluster kept (grid points), whatever its area.
        max_cost: a cluster whose size cost exceeds this matches no object (the colour word
            ranks clusters but never excludes one: lighting, a top face under a lamp seen
            from straight above, moves a paint's colour far from its word's).
        zone_weight: cost per 5 cm an object lies inside the other arm's half (where the
            objects are the two arms' objects: an object alone may lie anywhere).
        color_weight: weight of the prompt's colour word.
        reference_weight: weight of the summed absolute log ratios between a cluster's
            size and the object's size in the demo (``ObjectSpec.size``, where given): it
            ranks clusters that fit the category alike (a can and a bottle, a screwdriver
            and a marker) and never gates one; the split decisions compare the costs
            without it.
        workspace_center_x: x of the line between the left and right halves (m).
        split_color_scale: metres per CIE Lab unit in the 2-means features of a split.
        split_min_color: a split is kept only if its parts' median colours differ (see
            :func:`colours_differ`, threshold in CIE chroma units): touching instances differ
            in colour, halves of one object rarely do.
        split_gain: a cluster that already matches an object is split only when that lowers
            the total match cost by more than this (summed log size ratios and colour terms):
            two objects in one cluster (one standing on the other) against a sliver of one of
            them, split off by the other's shadow, that passes for it.
        seed: seed of the 2-means splits.
        ambiguity_margin: an object whose best unchosen cluster (one no other object takes)
            costs less than this more than its chosen one, and lies apart from it, has two
            candidates that perception cannot tell apart: the capture is rejected
            (:class:`~bidemosyn.errors.AmbiguousObjectError`). Same units as ``split_gain``;
            0.03 is the reference cost of a 2 % error in each of the three sizes (0.5 x 3 x
            0.02), about what depth noise and a partial view leave in a cluster's extents:
            a difference below it is no evidence.
        min_height_share: an object whose chosen cluster is lower than this share of its
            demo height (``ObjectSpec.size``) shows at most that share of it: its top is
            hidden, or the cluster is another object. Where another cluster's height is
            nearer the demo's (one no other object takes, apart from the chosen one, or one
            larger than its own object's demo size by ``1 / min_height_share`` on a side:
            two objects in one cluster), the capture is ambiguous whatever the costs. 0.7:
            hiding more than the 20 % of an object's pixels that perception must tolerate,
            from the top down, seen obliquely.
    """

    min_height: float = 0.005
    cell: float = 0.004
    min_area: float = 2.5e-4
    min_points: int = 3
    max_cost: float = 1.0
    zone_weight: float = 1.0
    color_weight: float = 1.0
    reference_weight: float = 0.5
    workspace_center_x: float = 0.0
    split_color_scale: float = 0.001
    split_min_color: float = 15.0
    split_gain: float = 0.05
    seed: int = 0
    ambiguity_margin: float = 0.03
    min_height_share: float = 0.7

    def __post_init__(self) -> None:
        for name in ("min_height", "cell", "max_cost", "min_area"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"ClassicConfig.{name} must be > 0, got {getattr(self, name)}", name)
        for name in ("split_gain", "ambiguity_margin"):
            if getattr(self, name) < 0:
                raise ConfigError(f"ClassicConfig.{name} must be >= 0, got {getattr(self, name)}", name)
        if not 0 < self.min_height_share <= 1:
            raise ConfigError(f"ClassicConfig.min_height_share must be in (0, 1], got {self.min_height_share}",
                              "min_height_share")
        if self.min_points < 3:
            raise ConfigError(f"ClassicConfig.min_points must be >= 3, got {self.min_points}", "min_points")


def colours_differ(lab1: np.ndarray, lab2: np.ndarray, min_chroma: float = 15.0) -> bool:
    """Whether two CIE Lab colours (3,) are different paints rather than one paint under
    different shading: hues at least 25 degrees apart when both are saturated, else
    chromas at least ``min_chroma`` apart. Lightness is ignored (shading changes it)."""
    c1, c2 = float(np.hypot(lab1[1], lab1[2])), float(np.hypot(lab2[1], lab2[2]))
    if min(c1, c2) >= min_chroma:
        dh = abs(np.degrees(np.arctan2(lab1[2], lab1[1]) - np.arctan2(lab2[2], lab2[1])))
        return min(dh, 360 - dh) >= 25.0
    return abs(c1 - c2) >= min_chroma


LIGHTNESS_WEIGHT = 0.5  # lighting (a top face lit from above, a dark shadow) moves lightness most


def color_distance(lab1: np.ndarray, lab2: np.ndarray) -> float:
    """CIE Lab distance with the lightness difference weighted by :data:`LIGHTNESS_WEIGHT`:
    a face seen from straight above under a lamp is much lighter than its paint's colour
    word, while its hue and chroma move less."""
    return float(_color_distances(np.asarray(lab1, float)[None], lab2)[0])


def _color_distances(lab: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """:func:`color_distance` of colours (N, 3) to one colour (3,): (N,)."""
    d = np.asarray(lab, float) - np.asarray(ref, float)
    return np.sqrt((LIGHTNESS_WEIGHT * d[:, 0]) ** 2 + d[:, 1] ** 2 + d[:, 2] ** 2)


class Cluster(NamedTuple):
    """A group of grid points: ``index`` (M,) flat grid indices, and its description;
    ``relief`` (m): the height below which its height is not observed (the depth's relief
    limit where shallow objects are looked for, else 0)."""

    index: np.ndarray
    xy: np.ndarray
    size: np.ndarray
    lab: np.ndarray
    relief: float = 0.0

    def size_for(self, height: float) -> np.ndarray:
        """(3,) its size with, where its height is not observed (below ``relief``), the
        height ``height`` (m) clipped to what it may be (its observed height to ``relief``)."""
        if self.size[2] >= self.relief:
            return self.size
        return np.array([self.size[0], self.size[1], min(max(height, float(self.size[2])), self.relief)])


def _largest_region(index: np.ndarray, pts: np.ndarray, cell: float) -> np.ndarray:
    """The grid points ``index`` of the largest region they form top-down (cells of
    ``cell`` m, joined as the clustering joins them)."""
    if len(index) == 0:
        return index
    label, n = top_down_components(pts[index, :2], cell)
    if n <= 2:  # one region (labels run 1 .. n - 1)
        return index
    return index[label == int(np.argmax(np.bincount(label)[1:])) + 1]


def _split_above_foot(c: Cluster, pts: np.ndarray, lab: np.ndarray, height: np.ndarray, min_count: int,
                      cell: float) -> list[Cluster]:
    """Two bodies of one colour that only their low points join (a bottle and a mug 1-2 cm
    apart, bridged by a depth camera's noise and flying pixels near the table): the points
    above the cluster's foot (:func:`~..pose.above_foot`: its lowest ``FOOT_BODY``), joined
    top-down as the clustering joins them (cells of ``cell`` m), fall apart into two regions of at least
    ``min_count`` points each; every point of the cluster then goes to the region nearest to
    it seen from above. Else ``[c]``: one body (a mug's handle joins its cup high up)."""
    idx = c.index
    h = height[idx]
    high = np.flatnonzero(above_foot(h, 0.0, float(c.size[2])))  # it rests on the table: its height is its top
    if len(high) < 2 * min_count:
        return [c]
    label, n = top_down_components(pts[idx[high], :2], cell)
    counts = np.bincount(label, minlength=n)
    big = [k for k in np.argsort(counts)[::-1] if k > 0 and counts[k] >= min_count]
    if len(big) < 2:
        return [c]
    from scipy.spatial import cKDTree

    seeds = [high[label == k] for k in big[:2]]
    dist = [cKDTree(pts[idx[sd], :2]).query(pts[idx, :2])[0] for sd in seeds]
    nearer = np.asarray(dist[1] < dist[0])
    parts = [idx[~nearer], idx[nearer]]
    if min(len(p) for p in parts) < min_count:
        return [c]
    return [_describe(p, pts, height, lab, c.relief) for p in parts]


def _describe(index: np.ndarray, pts: np.ndarray, height: np.ndarray, lab: np.ndarray, relief: float = 0.0) -> Cluster:
    xy = pts[index, :2]
    return Cluster(index, xy.mean(axis=0), seen_size(xy, height[index]), median(lab[index], axis=0), relief)


def _apart(a: Cluster, b: Cluster) -> bool:
    """Whether two clusters' footprint centres lie farther apart than half the longer of
    the two (else they are one place: either gives the object there)."""
    return bool(np.linalg.norm(b.xy - a.xy) > max(float(a.size[0]), float(b.size[0])) / 2)


def _sorted_size(size) -> np.ndarray:
    """(3,) a size as a cluster gives it: the longer horizontal side, the shorter, the height."""
    s = np.asarray(size, float)
    return np.array([max(s[0], s[1]), min(s[0], s[1]), s[2]])


def _fmt_cm(c: Cluster) -> str:
    """A cluster's size (cm) and footprint centre (m), as the error messages name it."""
    return f"{c.size[0] * 100:.0f}x{c.size[1] * 100:.0f}x{c.size[2] * 100:.0f} cm at ({c.xy[0]:.2f}, {c.xy[1]:.2f})"


class ClassicSegmenter:
    """See the module docstring. ``robot``: a :class:`RobotMasker` (optional) used when the
    capture has ``robot_joints``."""

    name = "classic"

    def __init__(self, config: ClassicConfig | None = None, robot: RobotMasker | None = None, **kwargs):
        self.config = config or ClassicConfig(**kwargs)
        self.robot = robot

    def relief(self, capture: Capture, scene: SceneCloud, specs: Sequence[ObjectSpec]) -> float:
        """The relief limit (m, :func:`~..shallow.relief_limit`) at the workspace's median
        depth where one of ``specs`` is shallow there, else 0 (no colour foreground)."""
        limit = relief_limit(scene, workspace_depth(capture, scene))
        return limit if any(is_shallow(s, limit) for s in specs) else 0.0

    def foreground(self, capture: Capture, scene: SceneCloud, relief: float = 0.0) -> np.ndarray:
        """(h, w) bool grid of object candidates; ``relief`` (m) > 0: also the workspace points
        whose colour is not the table's (:func:`~..shallow.colour_foreground`), but for those
        beside a point higher than ``relief`` (:func:`~..shallow.beside_taller`)."""
        depth = scene.grid_depth(capture)
        with np.errstate(invalid="ignore"):
            thresh = scene.min_height(depth, floor=self.config.min_height)
            fg = scene.in_workspace & (scene.height > thresh)
        table = table_colour(capture, scene) if relief > 0 else None
        if table is not None:
            fg |= colour_foreground(capture, scene, table) & ~beside_taller(scene, relief)
        if self.robot is not None and capture.robot_joints:
            fg &= ~self.robot.mask(capture.camera, capture.robot_joints, depth, stride=scene.stride)
        return fg

    def clusters(self, capture: Capture, scene: SceneCloud, relief: float = 0.0) -> tuple[list[Cluster], np.ndarray]:
        """Clusters of the foreground and the grid's (M, 3) Lab colours (flat index);
        ``relief`` (m) > 0: shallow objects are looked for (colour foreground, clusters
        below the relief limit at their depth have no observed height)."""
        fg = self.foreground(capture, scene, relief).ravel()
        pts = scene.points.reshape(-1, 3)
        height = scene.height.ravel()
        s = scene.stride
        lab = np.zeros((len(fg), 3), np.float32)
        idx = np.flatnonzero(fg)
        if len(idx) == 0:
            return [], lab
        v, u = np.divmod(idx, scene.valid.shape[1])  # grid cell -> its pixel: only the foreground's colours
        lab[idx] = rgb_to_lab(capture.rgb[v * s, u * s])
        z = scene.grid_depth(capture).ravel()
        point_label, n = top_down_components(pts[idx, :2], self.cell_size(scene, z[idx]))
        order = np.argsort(point_label, kind="stable")
        bounds = np.searchsorted(point_label[order], np.arange(1, n + 1))
        out = []
        for k in range(1, n):
            members = idx[order[bounds[k - 1]: bounds[k]]]
            if len(members) >= self.min_count(scene, z[members]):
                lim = relief_limit(scene, float(median(z[members]))) if relief > 0 else 0.0
                out.append(_describe(members, pts, height, lab, lim))
        return out, lab

    def cell_size(self, scene: SceneCloud, depth: np.ndarray) -> float:
        """The clustering cell (m): ``config.cell``, or 3/4 of the grid's spacing at the
        90th percentile of ``depth`` (m) when that is larger (a sparse grid stays connected
        under the 3x3 dilation)."""
        if scene.focal <= 0 or len(depth) == 0:
            return self.config.cell
        return max(self.config.cell, 0.75 * float(scene.spacing(percentile(depth, 90))))

    def min_count(self, scene: SceneCloud, depth: np.ndarray) -> int:
        """The smallest cluster (grid points) at camera depths ``depth`` (m): ``min_area``
        over one grid point's area at their mean depth, at least ``min_points``."""
        if scene.focal <= 0 or len(depth) == 0:
            return self.config.min_points
        cell_area = float(scene.spacing(float(np.mean(depth)))) ** 2
        return max(self.config.min_points, int(np.ceil(self.config.min_area / max(cell_area, 1e-12))))

    def _costs(self, specs: Sequence[ObjectSpec], clusters: list[Cluster]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(S, C) match cost (size + colour), (S, C) zone cost and (S, C) size cost (the gate)."""
        cfg = self.config
        match = np.zeros((len(specs), len(clusters)))
        zone = np.zeros_like(match)
        size = np.zeros_like(match)
        halves = {s.arm for s in specs} >= {"left", "right"}  # the workspace halves hold the two arms' objects
        for i, spec in enumerate(specs):
            prior = category_prior(spec.category)
            col = prompt_color(spec.prompt)
            col_lab = None if col is None else rgb_to_lab(np.array([col], np.uint8))[0]
            h = expected_height(spec)
            for j, c in enumerate(clusters):
                match[i, j] = size[i, j] = size_cost(c.size_for(h), prior)
                if col_lab is not None:
                    match[i, j] += cfg.color_weight * min(color_distance(c.lab, col_lab) / 60.0, 2.0)
                if spec.arm is not None and halves:
                    dx = c.xy[0] - cfg.workspace_center_x
                    wrong = max(dx, 0.0) if spec.arm == "left" else max(-dx, 0.0)
                    zone[i, j] = cfg.zone_weight * wrong / 0.05
        return match, zone, size

    def _reference_costs(self, specs: Sequence[ObjectSpec], clusters: list[Cluster]) -> np.ndarray:
        """(S, C) ``reference_weight`` x summed |log| ratios of each cluster's size (l >= w, h)
        to the object's size in the demo (its horizontal sides sorted alike): the extents
        the demo's view measured of it (``ObjectSpec.seen_size``, like with like: both
        views' visible points), else its box (``ObjectSpec.size``); 0 without either."""
        out = np.zeros((len(specs), len(clusters)))
        for i, spec in enumerate(specs):
            demo = spec.seen_size if spec.seen_size is not None else spec.size
            if demo is None or not clusters:
                continue
            ref = np.maximum(np.array([max(demo[:2]), min(demo[:2]), demo[2]], float), 1e-4)
            sizes = np.maximum(np.array([c.size_for(float(demo[2])) for c in clusters], float), 1e-4)
            out[i] = self.config.reference_weight * np.abs(np.log(sizes / ref)).sum(axis=1)
        return out

    def _cost_matrices(self, specs, clusters, big: float) -> tuple[np.ndarray, np.ndarray]:
        """(S, C) match + zone cost (the score's) and (S, C) assignment cost: that plus the
        reference cost, ``big`` where the size gate fails."""
        match, zone, size = self._costs(specs, clusters)
        total = match + zone
        return total, np.where(size <= self.config.max_cost, total + self._reference_costs(specs, clusters), big)

    def _assign(self, specs, clusters):
        """``(pairs, score, cost)``: object index -> cluster index, their summed match and
        zone costs (``big`` per object left out), and the (S, C) assignment cost."""
        big = 1e6
        total, cost = self._cost_matrices(specs, clusters, big)
        rows, cols = min_cost_assignment(cost)
        pairs = {int(r): int(c) for r, c in zip(rows, cols) if cost[r, c] < big}
        score = sum(total[r, c] for r, c in pairs.items()) + big * (len(specs) - len(pairs))
        return pairs, score, cost

    def _split(self, c: Cluster, pts: np.ndarray, lab: np.ndarray, height: np.ndarray, min_count: int,
               cell: float = 0.0) -> list[Cluster]:
        feat = np.concatenate([pts[c.index], lab[c.index] * self.config.split_color_scale], axis=1)
        labels = kmeans2(feat, seed=self.config.seed)
        parts = [c.index[labels == k] for k in (0, 1)]
        if min(len(p) for p in parts) < min_count:
            return [c]
        out = [_describe(p, pts, height, lab, c.relief) for p in parts]
        if not colours_differ(out[0].lab, out[1].lab, self.config.split_min_color):
            # one colour: one object, unless only its low points join two bodies
            return _split_above_foot(c, pts, lab, height, min_count, cell) if cell > 0 else [c]
        # two paints: each point goes to the part of the nearer colour. The 2-means on
        # position cuts straight through a stack (a bottle's foot goes with the crate it
        # stands on); the colours follow the objects' own outlines.
        pl = lab[c.index]
        for _ in range(2):
            d = np.stack([_color_distances(pl, o.lab) for o in out], axis=1)
            labels = np.argmin(d, axis=1)
            parts = [c.index[labels == k] for k in (0, 1)]
            if cell > 0:  # a part is one body: its points of that colour elsewhere (shading, a label) are not
                parts = [_largest_region(p, pts, cell) for p in parts]
            if min(len(p) for p in parts) < min_count:
                return [c]
            out = [_describe(p, pts, height, lab, c.relief) for p in parts]
        return out

    def _split_at(self, c: Cluster, pts, lab, height, scene: SceneCloud, z: np.ndarray) -> list[Cluster]:
        """:meth:`_split` with the smallest cluster and the clustering cell at ``c``'s camera
        depths (``z``: the grid's depths, flat)."""
        zc = z[c.index]
        return self._split(c, pts, lab, height, self.min_count(scene, zc), self.cell_size(scene, zc))

    def _split_merged(self, specs, clusters, score, pairs, pts, lab, height, scene, z):
        """Every object has a cluster, but one of them may hold two objects (a mug standing on
        a book, whose visible rest then passes for the book), or an object may have taken
        another's cluster while its own, joined to a distractor, went unmatched: a cluster is
        split when that lowers the total cost by more than ``config.split_gain``. Every cost
        is at least 0, so a total already below ``split_gain`` cannot drop by more: no split
        is tried."""
        for _ in range(len(specs)):
            if score < self.config.split_gain:
                break
            best = None
            for j in range(len(clusters)):
                parts = self._split_at(clusters[j], pts, lab, height, scene, z)
                if len(parts) < 2:
                    continue
                trial = clusters[:j] + parts + clusters[j + 1:]
                p2, s2, _ = self._assign(specs, trial)
                if len(p2) >= len(pairs) and s2 < score - self.config.split_gain and (best is None or s2 < best[1]):
                    best = (trial, s2, p2)
            if best is None:
                break
            clusters, score, pairs = best
        return clusters, score, pairs

    def segment(self, capture: Capture, specs: Sequence[ObjectSpec], scene: SceneCloud) -> dict[str, np.ndarray]:
        relief = self.relief(capture, scene, specs)
        if relief > 0:  # a depth hole over a shallow object is no gap in its colour
            scene = holes_on_plane(capture, scene, relief)
        clusters, lab = self.clusters(capture, scene, relief)
        pts = scene.points.reshape(-1, 3)
        height = scene.height.ravel()
        z = scene.grid_depth(capture).ravel()
        pairs, score, _ = self._assign(specs, clusters)
        for _ in range(len(specs)):
            if len(pairs) == len(specs):
                break
            best = None
            for j in range(len(clusters)):
                parts = self._split_at(clusters[j], pts, lab, height, scene, z)
                if len(parts) < 2:
                    continue
                trial = clusters[:j] + parts + clusters[j + 1:]
                p2, s2, _ = self._assign(specs, trial)
                if s2 < score and (best is None or s2 < best[1]):
                    best = (trial, s2, p2)
            if best is None:
                break
            clusters, score, pairs = best
        clusters, score, pairs = self._split_merged(specs, clusters, score, pairs, pts, lab, height, scene, z)
        missing = [s for i, s in enumerate(specs) if i not in pairs]
        if missing:
            desc = ", ".join(f"{c.size[0] * 100:.0f}x{c.size[1] * 100:.0f}x{c.size[2] * 100:.0f} cm at "
                             f"({c.xy[0]:.2f}, {c.xy[1]:.2f})" for c in clusters) or "none"
            names = ", ".join(f"'{s.name}' ({s.category})" for s in missing)
            raise InputError(f"classic segmenter: no point cluster matches object {names}; clusters found: {desc}",
                             capture.path)
        self._check_unambiguous(specs, clusters, pairs, capture, (pts, height, lab))
        return self._masks(capture, scene, clusters, pairs, specs)

    def _check_unambiguous(self, specs, clusters, pairs, capture, grid=None) -> None:
        """Raise :class:`~bidemosyn.errors.AmbiguousObjectError` when an object's best
        unchosen cluster, apart from its chosen one (their footprints' centres farther apart
        than half the longer of the two), costs less than ``config.ambiguity_margin`` more,
        when its chosen cluster is too low for it and another is nearer its demo height
        (:meth:`_short_choice`), or when unchosen pieces together match it alike
        (:meth:`_pieces_choice`; ``grid``: the grid's flat ``(points, heights, Lab colours)``
        they are described from, None: not looked for)."""
        _, cost = self._cost_matrices(specs, clusters, np.inf)
        taken = set(pairs.values())
        for i, j in pairs.items():
            c = clusters[j]
            self._short_choice(specs, clusters, pairs, i, cost, capture)
            if grid is not None:
                self._pieces_choice(specs, clusters, pairs, i, cost, capture, *grid)
            for k, other in enumerate(clusters):
                if k in taken or not cost[i, k] < cost[i, j] + self.config.ambiguity_margin:
                    continue
                if not _apart(c, other):
                    continue  # the same place: either gives the object there
                raise AmbiguousObjectError(
                    f"object '{specs[i].name}': two candidates match it alike (costs {cost[i, j]:.3f} and "
                    f"{cost[i, k]:.3f}, within {self.config.ambiguity_margin:g}): "
                    f"{_fmt_cm(c)} and {_fmt_cm(other)}", capture.path)

    def _pieces_choice(self, specs, clusters, pairs, i: int, cost: np.ndarray, capture, pts: np.ndarray,
                       height: np.ndarray, lab: np.ndarray) -> None:
        """Raise :class:`~bidemosyn.errors.AmbiguousObjectError` when clusters no object
        takes, lying together apart from object ``i``'s chosen cluster, match it as one
        cluster within ``config.ambiguity_margin`` of that choice: an occluder that cuts
        an object's view (a hollow cup's rim into arcs) leaves pieces, each too small for
        it, and a smaller object elsewhere then passes for it. The pieces lie within half
        the object's longest demo side, widened by ``1 / min_height_share`` (the share of
        it a view may hide), of the piece they gather around, and their union spans at
        most that widened side."""
        spec = specs[i]
        if spec.size is None:
            return
        reach = max(float(spec.size[0]), float(spec.size[1])) / self.config.min_height_share
        chosen = clusters[pairs[i]]
        taken = set(pairs.values())
        free = [k for k in range(len(clusters)) if k not in taken]
        for k in free:
            group = [m for m in free if np.linalg.norm(clusters[m].xy - clusters[k].xy) <= reach / 2]
            if len(group) < 2:
                continue
            union = _describe(np.concatenate([clusters[m].index for m in group]), pts, height, lab,
                              max(clusters[m].relief for m in group))
            if union.size[0] > reach or not _apart(chosen, union):
                continue
            _, c_union = self._cost_matrices([spec], [union], np.inf)
            if c_union[0, 0] < cost[i, pairs[i]] + self.config.ambiguity_margin:
                raise AmbiguousObjectError(
                    f"object '{spec.name}': {len(group)} pieces no other object takes together match it "
                    f"({_fmt_cm(union)}, cost {c_union[0, 0]:.3f}) alike its chosen cluster ({_fmt_cm(chosen)}, "
                    f"cost {cost[i, pairs[i]]:.3f}, within {self.config.ambiguity_margin:g}): an object cut by an "
                    "occluder or another object", capture.path)

    def _short_choice(self, specs, clusters, pairs, i: int, cost: np.ndarray, capture) -> None:
        """Raise :class:`~bidemosyn.errors.AmbiguousObjectError` when object ``i``'s chosen
        cluster is lower than ``config.min_height_share`` of its demo height while another
        cluster's height is nearer that height: one that passes the object's size gate
        (``cost`` (S, C) finite), that no other object takes and that lies apart from the
        chosen one, or one that another object takes but that is larger than that object's
        demo size by ``1 / min_height_share`` on a side (two objects in one cluster, a bottle
        and a mug of one paint that no split separated). A partly hidden object and a smaller
        object in its place look alike to the costs; their heights tell them apart only where
        the top is seen; a cluster lower than its relief limit has no observed height (a
        marker half a disparity pixel high) and is not judged by it."""
        share = self.config.min_height_share
        spec, c = specs[i], clusters[pairs[i]]
        if spec.size is None or not c.size[2] < share * float(spec.size[2]) or c.size[2] < c.relief:
            return
        h_ref = float(spec.size[2])

        def off(cluster: Cluster) -> float:  # |log| ratio of a cluster's height to the demo's
            return abs(float(np.log(max(float(cluster.size[2]), 1e-4) / h_ref)))

        owner = {k: m for m, k in pairs.items()}
        for k, other in enumerate(clusters):
            if k == pairs[i] or not np.isfinite(cost[i, k]) or not off(other) < off(c):
                continue
            m = owner.get(k)
            if m is None:
                if not _apart(c, other):
                    continue
                why = "a cluster no other object takes"
            else:
                own = specs[m].size
                if own is None or not np.any(_sorted_size(other.size) * share > _sorted_size(own)):
                    continue
                why = f"the cluster of '{specs[m].name}', larger than its demo size"
            raise AmbiguousObjectError(
                f"object '{spec.name}': its chosen cluster ({_fmt_cm(c)}) is lower than {share:g} of its demo "
                f"height ({h_ref * 100:.0f} cm), and {why} ({_fmt_cm(other)}) is nearer that height: "
                "a hidden top or another object", capture.path)

    def _masks(self, capture, scene, clusters, pairs, specs) -> dict[str, np.ndarray]:
        import cv2

        s = scene.stride
        gh, gw = scene.valid.shape
        H, W = capture.camera.height, capture.camera.width
        grid = np.zeros(gh * gw, np.int32)
        for j, c in enumerate(clusters):
            grid[c.index] = j + 1
        grid = grid.reshape(gh, gw)
        out = {}
        for i, spec in enumerate(specs):
            # the cluster's grid box grown by the dilation's reach (1 cell): nothing changes outside it
            r, c = np.divmod(clusters[pairs[i]].index, gw)
            g0, g1 = max(int(r.min()) - 1, 0), min(int(r.max()) + 2, gh)
            h0, h1 = max(int(c.min()) - 1, 0), min(int(c.max()) + 2, gw)
            win = grid[g0:g1, h0:h1]
            mine = win == pairs[i] + 1
            grown = cv2.dilate(mine.view(np.uint8), np.ones((3, 3), np.uint8)).view(bool) & ((win == 0) | mine)
            rows, cols = np.flatnonzero(grown.any(axis=1)), np.flatnonzero(grown.any(axis=0))
            full = np.zeros((H, W), bool)
            crop = grown[rows[0]: rows[-1] + 1, cols[0]: cols[-1] + 1]
            up = np.repeat(np.repeat(crop, s, axis=0), s, axis=1)
            v0, u0 = (rows[0] + g0) * s, (cols[0] + h0) * s
            up = up[: H - v0, : W - u0]
            full[v0: v0 + up.shape[0], u0: u0 + up.shape[1]] = up
            out[spec.name] = full
        return out
