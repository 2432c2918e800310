"""Distractors: objects of other categories (:mod:`.objects.clutter`) on the table around
the task objects, which no prompt names.

:func:`sample_distractors` draws ``count`` of them for one scene: kinds in a seeded order
(carton, can, cup, paper ball, tool; a sixth starts the kinds again), an instance of each
kind, a yaw and a position on the workcell's workspace (the rectangle the task objects
are sampled on, so never fixed coordinates), each footprint (its box turned by its yaw)
at least :attr:`DistractorConfig.min_gap` from every task object's footprint, from
every other distractor's and from the task's work zone (:mod:`.work_zone`: the table under
the objects that the demo holds in place in the world). One of them takes the colour of a task object, so colour alone
never tells the task objects from the clutter. The choice depends only on the scene's
seed, its index and the task objects' instances and placement.

The scene (:func:`~.scene.build_scene`) adds them as free bodies named ``distractor_<i>``;
``meta.json`` records them (:func:`distractors_meta`) so that a scene rebuilt from its
capture (``twin replay``) holds them, and ``gt.json`` their settled poses.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any, NamedTuple

import numpy as np

from ..errors import ConfigError, InputError
from ..workcell import Workcell
from .objects import COLOURS, Instance, get_instance
from .objects.clutter import CLUTTER
from .scene_model import ObjectPlacement

PREFIX = "distractor_"
STREAM = 7717  # the distractors' own seed stream: the scene sampler's draws stay as they are


@dataclass(frozen=True)
class DistractorConfig:
    """How distractors are placed.

    Attributes:
        min_gap: metres, the least distance between a distractor's footprint (its box on
            the table, turned by its yaw) and any task object's or other distractor's.
        tries: positions drawn per distractor before the scene is declared too full.
    """

    min_gap: float = 0.03
    tries: int = 400

    def __post_init__(self) -> None:
        if not self.min_gap >= 0:
            raise ConfigError(f"DistractorConfig.min_gap must be >= 0 metres, got {self.min_gap}", "min_gap")
        if self.tries < 1:
            raise ConfigError(f"DistractorConfig.tries must be >= 1, got {self.tries}", "tries")


DEFAULT_DISTRACTORS = DistractorConfig()


class Distractor(NamedTuple):
    """One distractor: its body ``name``, the ``instance`` as built (colour included) and
    its ``placement`` on the table (world x, y in m, yaw in rad)."""

    name: str
    instance: Instance
    placement: ObjectPlacement


def footprint(size: Sequence[float], place: ObjectPlacement) -> np.ndarray:
    """The four corners (4, 2) (world x/y, m) of a box of extents ``size`` (l, w, ...)
    turned by ``place.yaw`` about its centre at ``place.x, place.y``."""
    hx, hy = float(size[0]) / 2, float(size[1]) / 2
    c, s = np.cos(place.yaw), np.sin(place.yaw)
    local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
    return local @ np.array([[c, s], [-s, c]]) + np.array([place.x, place.y])


def _overlap(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether two convex polygons (4, 2) intersect (separating axis test)."""
    for poly in (a, b):
        edges = np.roll(poly, -1, axis=0) - poly
        for n in np.stack([-edges[:, 1], edges[:, 0]], axis=1):
            pa, pb = a @ n, b @ n
            if pa.max() < pb.min() or pb.max() < pa.min():
                return False
    return True


def _point_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (N,) of points ``p`` (N, 2) to the segment ``a``-``b``."""
    d = b - a
    t = np.clip((p - a) @ d / max(float(d @ d), 1e-18), 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * d), axis=1)


def footprint_gap(a: np.ndarray, b: np.ndarray) -> float:
    """Metres between two convex footprints (4, 2); 0 when they overlap."""
    if _overlap(a, b):
        return 0.0
    best = np.inf
    for p, q in ((a, b), (b, a)):
        for i in range(len(q)):
            best = min(best, float(_point_segment(p, q[i], q[(i + 1) % len(q)]).min()))
    return best


def sample_distractors(workcell: Workcell, count: int, task_objects: Mapping[str, tuple[Instance, ObjectPlacement]],
                       seed: int, index: int, config: DistractorConfig = DEFAULT_DISTRACTORS,
                       keep_out: Sequence[np.ndarray] = ()) -> tuple[Distractor, ...]:
    """``count`` distractors for scene ``index`` of a run seeded ``seed`` (see the module
    doc); ``task_objects`` maps each task object to its instance (as built) and placement;
    ``keep_out``: convex footprints (K, 2) (world x, y, m) that no distractor comes within
    ``config.min_gap`` of (the task's work zone).

    Raises:
        InputError: ``count`` is negative, or the workspace has no room for another
            distractor after ``config.tries`` draws (the message names the distractor).
    """
    if count < 0:
        raise InputError(f"--distractors must be 0 or more, got {count}")
    if count == 0:
        return ()
    rng = np.random.default_rng([seed, index, STREAM])
    kinds = list(CLUTTER)
    order = [kinds[int(k)] for k in rng.permutation(len(kinds))]
    taken = [footprint(inst.size, place) for inst, place in task_objects.values()]
    taken += [np.asarray(z, float) for z in keep_out]
    colours = sorted({inst.colour for inst, _ in task_objects.values()})
    same_colour = int(rng.integers(count))  # the distractor painted like a task object
    shared = colours[int(rng.integers(len(colours)))] if colours else None
    (cx, cy), (sx, sy) = workcell.workspace.center, workcell.workspace.size
    out = []
    for i in range(count):
        pool = CLUTTER[order[i % len(order)]]
        inst = pool[int(rng.integers(len(pool)))]
        if i == same_colour and shared is not None:
            inst = replace(inst, colour=shared)
        for _ in range(config.tries):
            yaw = float(rng.uniform(-np.pi, np.pi))
            corners = footprint(inst.size, ObjectPlacement(0.0, 0.0, yaw))
            half = np.abs(corners).max(axis=0)  # the footprint's reach from its centre along x, y
            lo, hi = np.array([cx, cy]) - np.array([sx, sy]) / 2 + half, np.array([cx, cy]) + np.array([sx, sy]) / 2 - half
            if np.any(lo > hi):
                raise InputError(f"distractor {i} ({inst.name}) is larger than the workspace "
                                 f"({sx:.3f} x {sy:.3f} m)", workcell.path, "workspace.size")
            xy = rng.uniform(lo, hi)
            place = ObjectPlacement(float(xy[0]), float(xy[1]), yaw)
            fp = footprint(inst.size, place)
            if all(footprint_gap(fp, other) >= config.min_gap for other in taken):
                taken.append(fp)
                out.append(Distractor(f"{PREFIX}{i}", inst, place))
                break
        else:
            raise InputError(f"no room for distractor {i} ({inst.name}) at least {config.min_gap:.3f} m from the "
                             f"task objects, the other distractors and the task's work zone after {config.tries} "
                             "draws; use fewer distractors")
    return tuple(out)


def distractors_meta(distractors: Sequence[Distractor]) -> dict[str, dict[str, Any]]:
    """The ``meta.json`` record of the distractors: name -> instance, colour, placement."""
    return {d.name: {"instance": d.instance.name, "colour": d.instance.colour,
                     "placement": [d.placement.x, d.placement.y, d.placement.yaw]} for d in distractors}


def distractors_from_meta(doc: Any, where: Any = None) -> tuple[Distractor, ...]:
    """The distractors of a ``meta.json`` record (:func:`distractors_meta`); ``where`` names
    the file in errors."""
    if doc is None:
        return ()
    if not isinstance(doc, dict):
        raise InputError("expected a mapping of distractor name -> {instance, colour, placement}", where, "distractors")
    out = []
    for name, d in doc.items():
        try:
            inst = get_instance(str(d["instance"]))
            x, y, yaw = (float(v) for v in d["placement"])
            colour = str(d.get("colour") or inst.colour)
            if colour not in COLOURS:
                raise ValueError(f"colour {colour!r} is not one of {sorted(COLOURS)}")
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"distractor {name!r}: expected instance, colour and placement [x, y, yaw] ({exc})",
                             where, f"distractors.{name}") from None
        out.append(Distractor(str(name), replace(inst, colour=colour) if colour != inst.colour else inst,
                              ObjectPlacement(x, y, yaw)))
    return tuple(out)
