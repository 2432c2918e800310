"""Where two objects carried together meet (an insertion), and how Eq. 12 moves that point.

Carry compensation (:mod:`bidemosyn.align`) keeps a carried object on its demo path. Kept
at its *origin*, a different instance misses its partner: a marker 12 mm shorter and a cap
4 mm shorter, both centred where the demo's were, leave the tip 8 mm short of the demo's
insertion depth. What must follow the demo is the point where the two objects meet.

In the demo, at every keypose reached by an insertion (one arm moves alone while both
arms carry objects: :func:`insertion_arm`, the validator's rule too), this module
intersects the two objects' boxes; the centre of the largest intersection (at least
``MIN_FRACTION`` of the smaller box) is the contact point ``p``, in each object's frame.
Eq. 12's per-axis rule maps it onto the capture's instance
(``p' = p + λ·Δsize/2·clip(p / (size_demo/2), -1, 1)``, the same rule the grasps follow),
and carry compensation then keeps ``p'`` where ``p`` was: the object's frame is moved by
``p - p'``. Other carried objects keep their origin (offset 0). Overlaps reached otherwise
are no contact, except at a relative pose the demo *holds* (:func:`_held_pose`: both arms
carry, a motion brought them there and the next transition moves no arm): the boxes of a
bottle held tilted over a mug while it pours intersect at its mouth's lower side and the
mug's rim, and a pair that no insertion brings together meets at the centre of its largest
held intersection (before any closest points below): a bottle taller than the demo's is
drawn back along its tilted axis so that its mouth stays over the mug.

Objects whose boxes never intersect at such keyposes but come within ``NEAR`` of each other
meet at their *closest* points: at the keypose where the two boxes come nearest, the
centre of the smaller box's points nearest to the bigger box, and their nearest points on
the bigger box. unscrew+pouring's pour is such a motion (the left arm tilts the flask over
the mug the right arm holds; the boxes come within 1.4 mm at 105 deg): the closest points
are the flask's top face (its mouth) and the mug's rim, so the mouth of the held-out
`flask_tall` (23 mm taller) stays over the mug where the demo's was; kept at its origin,
a taller flask's mouth moves out along the tilted axis and pours past the mug.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ..deconstruct import WORLD, Deconstruction
from ..demo import ARMS, Keypose
from ..geometry import T_inv
from .offsets import eq12_point
from .types import ObjectPose


GRID = 16  # samples per box axis for the intersection (16³ points)
MIN_FRACTION = 0.02  # an intersection under 2 % of the smaller box is box slack (a graze), not an insertion
NEAR = 0.02  # m: boxes that never intersect meet at their closest points when they come this near
CLOSE_TIE = 0.002  # m: samples this much farther than the closest one count as equally close


def insertion_arm(deco: Deconstruction, k: int, both_held: bool) -> str | None:
    """The arm that moves alone on transition ``k`` while both arms hold an object (it
    brings its object to the other's: an insertion), else None."""
    moving = list(deco.transitions[k].arms)
    return moving[0] if both_held and len(moving) == 1 else None


def carried_demo_paths(keyposes: Sequence[Keypose], deco: Deconstruction,
                       demo_objects: Mapping[str, ObjectPose]) -> list[dict[str, np.ndarray]]:
    """Per keypose, ``{object: T_world_obj (4, 4)}`` of the objects carried in the demo: an
    object is carried from the keypose where a gripper closes on it (its arm's block is
    anchored to it) until that gripper opens, rigidly with the TCP."""
    held: dict[str, tuple[str, np.ndarray] | None] = {a.value: None for a in ARMS}
    out: list[dict[str, np.ndarray]] = [{}]
    for k in range(1, len(keyposes)):
        for arm in ARMS:
            a, g0, g1 = arm.value, keyposes[k - 1].arm(arm).gripper, keyposes[k].arm(arm).gripper
            lab = deco.arm_label(k - 1, a)
            if g0 == 0 and g1 == 1 and lab is not None and lab.anchor != WORLD and lab.anchor in demo_objects:
                T_tcp_obj = T_inv(keyposes[k].arm(arm).T_world_tcp) @ demo_objects[lab.anchor].T_world_obj
                held[a] = (lab.anchor, T_tcp_obj)
            elif g0 == 1 and g1 == 0:
                held[a] = None
        out.append({h[0]: keyposes[k].arm(arm).T_world_tcp @ h[1] for arm in ARMS if (h := held[arm.value]) is not None})
    return out


def _box_grid(size: np.ndarray) -> np.ndarray:
    """Cell centres (GRID³, 3) filling a box of ``size`` (3,) centred at the origin."""
    u = (np.arange(GRID) + 0.5) / GRID - 0.5
    g = np.stack(np.meshgrid(u, u, u, indexing="ij"), axis=-1).reshape(-1, 3)
    return g * np.asarray(size, float)


def _inside(p: np.ndarray, size: np.ndarray) -> np.ndarray:
    return np.all(np.abs(p) <= np.asarray(size, float) / 2, axis=1)


_CACHE: dict[bytes, dict[str, np.ndarray]] = {}
_CACHE_SIZE = 16


def _demo_key(keyposes: Sequence[Keypose], deco: Deconstruction, demo_objects: Mapping[str, ObjectPose]) -> bytes:
    """Everything the contact points depend on, as bytes: the demo's TCP poses and grippers,
    the block anchors and the demo objects' poses and sizes."""
    arrays = [np.asarray([k.arm(a).T_world_tcp for k in keyposes for a in ARMS], float).tobytes(),
              np.asarray([k.arm(a).gripper for k in keyposes for a in ARMS], float).tobytes()]
    for n in sorted(demo_objects):
        arrays += [n.encode(), np.asarray(demo_objects[n].T_world_obj, float).tobytes(), np.asarray(demo_objects[n].size, float).tobytes()]
    labels = [(a, lab.anchor) for t in deco.transitions for a, lab in sorted(t.arms.items())]
    return b"|".join(arrays) + repr(labels).encode()


def contact_points(keyposes: Sequence[Keypose], deco: Deconstruction,
                   demo_objects: Mapping[str, ObjectPose]) -> dict[str, np.ndarray]:
    """Per object carried together with another, the contact point (3,) in its demo frame:
    the centre of the largest intersection of the two boxes over the demo's keyposes.
    Cached: synthesis asks the same seed demo for every capture."""
    key = _demo_key(keyposes, deco, demo_objects)
    if key not in _CACHE:
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = _contact_points(keyposes, deco, demo_objects)
    return {n: p.copy() for n, p in _CACHE[key].items()}


def _contact_points(keyposes: Sequence[Keypose], deco: Deconstruction,
                    demo_objects: Mapping[str, ObjectPose]) -> dict[str, np.ndarray]:
    best: dict[frozenset[str], tuple[float, dict[str, np.ndarray]]] = {}
    nearest: dict[frozenset[str], tuple[float, dict[str, np.ndarray]]] = {}
    touched: set[frozenset[str]] = set()  # pairs whose boxes intersect at some such keypose
    paths = carried_demo_paths(keyposes, deco, demo_objects)
    held: dict[frozenset[str], tuple[float, dict[str, np.ndarray]]] = {}  # the largest overlap of a held pose
    for k in range(1, len(paths)):
        poses = paths[k]
        if _held_pose(deco, paths, k):
            _held_overlap(paths[k], demo_objects, held)
        if insertion_arm(deco, k - 1, len(paths[k - 1]) == 2 and len(poses) == 2) is None:
            continue
        names = sorted(poses)
        for i, a in enumerate(names):
            for b in names[i + 1 :]:
                pair = frozenset((a, b))
                sa, sb = np.asarray(demo_objects[a].size, float), np.asarray(demo_objects[b].size, float)
                small, big = (a, b) if np.prod(sa) <= np.prod(sb) else (b, a)
                pts = _box_grid(demo_objects[small].size)  # sample the smaller box: finer cells
                T_big_small = T_inv(poses[big]) @ poses[small]
                in_big = pts @ T_big_small[:3, :3].T + T_big_small[:3, 3]
                inside = _inside(in_big, demo_objects[big].size)
                if inside.any():
                    touched.add(pair)
                else:
                    gap, points = _closest(pts, in_big, demo_objects[big].size)
                    if gap <= min(NEAR, nearest.get(pair, (np.inf, {}))[0]):
                        nearest[pair] = (gap, {small: points[0], big: points[1]})
                frac = float(inside.mean())
                if frac < MIN_FRACTION or frac <= best.get(pair, (0.0, {}))[0]:
                    continue
                c_small = pts[inside].mean(axis=0)
                c_big = T_big_small[:3, :3] @ c_small + T_big_small[:3, 3]
                best[pair] = (frac, {small: c_small, big: c_big})
    out: dict[str, np.ndarray] = {}
    poured = [v for pair, v in held.items() if pair not in touched]
    apart = [v for pair, v in nearest.items() if pair not in touched and pair not in held]
    for _, pts in list(best.values()) + poured + apart:
        for name, p in pts.items():
            out.setdefault(name, p)
    return out


def _held_pose(deco: Deconstruction, paths: Sequence[Mapping[str, np.ndarray]], k: int) -> bool:
    """Keypose ``k`` is a relative pose the demo holds: both arms carry an object, a motion
    brought them there and the next transition moves no arm (a pause, as while a bottle
    pours into a mug)."""
    return (len(paths[k - 1]) == 2 and len(paths[k]) == 2 and k < len(deco.transitions)
            and bool(deco.transitions[k - 1].arms) and not deco.transitions[k].arms)


def _held_overlap(poses: Mapping[str, np.ndarray], demo_objects: Mapping[str, ObjectPose],
                  held: dict[frozenset[str], tuple[float, dict[str, np.ndarray]]]) -> None:
    """Record in ``held`` the centre of the two boxes' intersection at a held pose (each
    object's frame) when it is the pair's largest one (at least ``MIN_FRACTION``)."""
    a, b = sorted(poses)
    small, big = (a, b) if np.prod(demo_objects[a].size) <= np.prod(demo_objects[b].size) else (b, a)
    pts = _box_grid(demo_objects[small].size)
    T_big_small = T_inv(poses[big]) @ poses[small]
    inside = _inside(pts @ T_big_small[:3, :3].T + T_big_small[:3, 3], demo_objects[big].size)
    pair, frac = frozenset((a, b)), float(inside.mean())
    if frac < MIN_FRACTION or frac <= held.get(pair, (0.0, {}))[0]:
        return
    c_small = pts[inside].mean(axis=0)
    held[pair] = (frac, {small: c_small, big: T_big_small[:3, :3] @ c_small + T_big_small[:3, 3]})


def _closest(pts: np.ndarray, in_big: np.ndarray, big_size: np.ndarray) -> tuple[float, tuple[np.ndarray, np.ndarray]]:
    """Gap (m) between the smaller box's samples ``pts`` (N, 3, its frame) and the bigger box
    (``in_big``: the same samples in the bigger box's frame), and the closest pair: the
    centre of the samples within ``CLOSE_TIE`` of the gap (smaller box's frame; both top
    corners of a box tilted over another are equally near: their middle) and the centre of
    their nearest points on the bigger box (its frame)."""
    half = np.asarray(big_size, float) / 2
    on_big = np.clip(in_big, -half, half)
    d = np.linalg.norm(in_big - on_big, axis=1)
    near = d <= d.min() + CLOSE_TIE
    return float(d.min()), (pts[near].mean(axis=0), on_big[near].mean(axis=0))


def carry_offsets(keyposes: Sequence[Keypose], deco: Deconstruction, demo_objects: Mapping[str, ObjectPose],
                  capture_objects: Mapping[str, ObjectPose], lam: float) -> dict[str, np.ndarray]:
    """Per object, the shift ``p - p'`` (3,, object frame, metres) of its frame that keeps
    its contact point on the demo path; only objects carried into contact with another."""
    out = {}
    for name, p in contact_points(keyposes, deco, demo_objects).items():
        if name in capture_objects:
            out[name] = p - eq12_point(p, demo_objects[name].size, capture_objects[name].size, lam)
    return out


__all__ = ["carried_demo_paths", "carry_offsets", "contact_points", "insertion_arm"]
