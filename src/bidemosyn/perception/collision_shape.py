"""The space a perceived object fills, for the validator's collision checks: its estimated
pose and box mapped onto a collision shape of :data:`bidemosyn.robot.obstacles.SHAPES`."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import mujoco
import numpy as np

from ..robot.primitives import shape_primitives
from .categories import category_prior
from .isolated import PATCH_NEIGHBOURS, isolated_points
from .pose import _footprint  # the estimator's own robust footprint rectangle
from .spec import ObjectSpec

ROUND_MARGIN = 0.002  # m added to a round object's (and a mug's cup) radius: fit error


class CollisionShape(NamedTuple):
    """What one object fills: ``T_world_shape`` (4, 4) the box's centre frame, ``size`` (3,)
    the box's sides (m), ``shape`` a collision shape of :data:`bidemosyn.robot.obstacles.SHAPES`
    laid in that box. A tuple: ``T, size, shape = s`` and ``f(*s)`` keep working."""

    T_world_shape: np.ndarray
    size: np.ndarray
    shape: str


def collision_shape(shape: str, rests: str, T_world_obj: np.ndarray, size: np.ndarray,
                    origin: str = "center") -> CollisionShape:
    """What the object fills, for collision checks: a :class:`CollisionShape` (``T_world_obj``
    (4, 4), box size (3,), collision shape of :data:`bidemosyn.robot.obstacles.SHAPES`).

    - an upright ``cylinder`` or ``spout`` seen round (the estimator reports a circle fit as
      equal footprint sides): a cylinder, its radius grown by ``ROUND_MARGIN``; a ``spout``
      object is its body's column (its box spans the empty space under the spout);
    - an upright ``mug``: a cup at the box's back and a handle block (see the robot's
      ``mug`` shape), the cup's radius half the box's width plus ``ROUND_MARGIN``. A prism
      cup's corners may stick out: a regular octagon's by 8 % of its half width less the
      margin (1.6 mm for the twin's octagonal mug), a square's by 41 %;
    - everything else, prisms and lying objects included (a lying marker may be square): its box.

    The shape is centred on the box: an ``origin="contact"`` frame (on the table) is raised
    by half the height."""
    T, size = np.array(T_world_obj, float), np.asarray(size, float)
    if origin == "contact":
        T[:3, 3] += T[:3, 2] * size[2] / 2
    if resolved_rests(rests, size) != "upright":
        return CollisionShape(T, size, "box")
    if shape == "spout" and size[0] > size[1]:
        T[:3, 3] -= T[:3, 0] * (size[0] - size[1]) / 2  # the body's axis
        size = np.array([size[1], size[1], size[2]])
    if shape in ("cylinder", "spout") and abs(size[0] - size[1]) < 1e-9:
        return CollisionShape(T, size + [2 * ROUND_MARGIN, 2 * ROUND_MARGIN, 0.0], "cylinder")
    if shape == "mug" and size[0] >= size[1]:
        grow = 2 * ROUND_MARGIN  # the cup's diameter; the same centre keeps the cup's axis
        return CollisionShape(T, size + [grow, grow, 0.0], "mug")
    return CollisionShape(T, size, "box")


def resolved_rests(rests: str, size: np.ndarray) -> str:
    """``rests`` ("upright", "lying" or "any") of an object whose box has sides ``size``
    (3,) (m): "any" is "lying" where the box is much longer than tall."""
    if rests == "any":
        return "lying" if float(size[0]) > 1.3 * float(size[2]) else "upright"
    return rests


COVER_TOL = 0.003  # m: a round fit whose own points stick out farther than this is no circle
OUTSIDE_TOL = 0.005  # m: a point this far outside its object's collision shape is not covered by it
OUTSIDE_SHARE = 0.02  # share of an object's points outside its shape that makes the shape untrustworthy
NOISE_SIGMAS = 3.0  # the tolerances grow by this many sigmas of the depth noise: one point in 700 scatters farther
def stray_points(points_world: np.ndarray, outside: np.ndarray, tol: float) -> np.ndarray:
    """(N,) bool: the points (N, 3) (world, m) farther than ``tol`` (m) outside their shape
    (``outside``, (N,) m) that belong to no patch of such points: fewer than
    ``PATCH_NEIGHBOURS`` others lie within ``tol`` of them. What really sticks out of a
    shape (a square corner, a handle) is a piece of surface, sampled densely; a depth
    sensor's flying pixels and noisy table points left in a mask lie alone
    (:func:`~.isolated.isolated_points`)."""
    out = np.asarray(outside) > tol
    stray = np.zeros(len(out), bool)
    stray[np.flatnonzero(out)] = isolated_points(np.asarray(points_world, float)[out], tol)
    return stray


RAY_STEP = 0.002  # m between the samples of a viewing ray tested against a shape (:func:`hidden_points`)


def hidden_points(T_world_shape: np.ndarray, size: np.ndarray, shape: str, points_world: np.ndarray,
                  outside: np.ndarray, tol: float, camera_position: np.ndarray | None) -> np.ndarray:
    """(N,) bool: the points (N, 3) (world, m) farther than ``tol`` (m) outside the shape
    (``outside``, (N,) m) whose viewing ray from ``camera_position`` (3,) passes through the
    shape, or within ``tol`` of it, on its way to them: the object stands in front of them on
    that ray. A depth sensor's flying pixels along the object's far edge (a rim seen from
    above) and the noisy table just behind it lie on such rays, their depths mixed between
    the object's and what is behind it; a surface really sticking out of the shape is seen
    on rays that stay clear of it. None when ``camera_position`` is None."""
    out = np.asarray(outside) > tol
    hidden = np.zeros(len(out), bool)
    if camera_position is None or not out.any():
        return hidden
    p = np.asarray(points_world, float)[out]
    toward = np.asarray(camera_position, float) - p
    toward /= np.maximum(np.linalg.norm(toward, axis=1, keepdims=True), 1e-9)
    reach = float(np.linalg.norm(size)) + tol  # beyond it, a ray sample is past the shape
    steps = np.arange(tol, reach + RAY_STEP, RAY_STEP)
    samples = p[:, None, :] + steps[None, :, None] * toward[:, None, :]  # (M, S, 3)
    near = outside_distances(T_world_shape, size, shape, samples.reshape(-1, 3)) <= tol
    hidden[np.flatnonzero(out)] = near.reshape(len(p), len(steps)).any(axis=1)
    return hidden


def _unseen(T_world_shape, size, shape, points_world, outside, tol, depth_sigma, camera_position) -> np.ndarray:
    """(N,) bool: with depth noise (``depth_sigma`` > 0), the points outside the shape by
    over ``tol`` that no seen surface explains: :func:`stray_points` or :func:`hidden_points`."""
    if not depth_sigma > 0:
        return np.zeros(len(outside), bool)
    return (stray_points(points_world, outside, tol)
            | hidden_points(T_world_shape, size, shape, points_world, outside, tol, camera_position))


def covering_shape(T_world_shape: np.ndarray, size: np.ndarray, shape: str, points_world: np.ndarray,
                   outside: np.ndarray | None = None, depth_sigma: float = 0.0,
                   camera_position: np.ndarray | None = None) -> CollisionShape:
    """The collision shape of :func:`collision_shape` checked against the object's own
    observed points (N, 3) (world, m). An upright ``cylinder`` or ``box`` that leaves more
    than ``OUTSIDE_SHARE`` of them out by ``COVER_TOL`` (a square cup whose box takes its
    yaw from the demo, as an axially symmetric object's yaw is unobservable: its corners
    stick out) is refitted to the points' footprint (minimum-area
    rectangle, robust extents): a cylinder on the footprint's centre (diameter its longer
    side plus ``ROUND_MARGIN`` each side) when the points stay within that circle (a round
    body whose circle fit was off), else the footprint's box (a square capped bottle that
    the estimator fits as a circle, as its round cap fills the top view: its visible
    corners stick out, 3-12 mm off centre in the twin), its sides grown by ``ROUND_MARGIN``
    each side. A ``mug`` whose cup leaves them out becomes a ``mug_box`` (a square cup:
    the twin's square mug, which the estimator fits as a prism, its box on the cup and
    handle). Every other shape is unchanged. ``outside``: the points'
    :func:`outside_distances` from this shape when the caller has them (not recomputed).
    ``depth_sigma`` (m): the depth noise at the object, which widens ``COVER_TOL`` by
    ``NOISE_SIGMAS`` sigmas (noisy points stick out of any true shape); with noise
    (``depth_sigma`` > 0), stray points (:func:`stray_points`) and points the shape hides
    from ``camera_position`` (:func:`hidden_points`) neither count nor shape the refit."""
    T, size = np.asarray(T_world_shape, float), np.asarray(size, float)
    if shape not in ("cylinder", "box", "mug") or len(points_world) < 20 or abs(T[2, 2]) < 0.99:
        return CollisionShape(T, size, shape)  # refitted only upright: its footprint is what the camera sees from above
    if outside is None:
        outside = outside_distances(T, size, shape, points_world)
    cover = COVER_TOL + NOISE_SIGMAS * depth_sigma
    stray = _unseen(T, size, shape, points_world, outside, cover, depth_sigma, camera_position)
    if float(np.mean((outside > cover) & ~stray)) <= OUTSIDE_SHARE:
        return CollisionShape(T, size, shape)
    if shape == "mug":  # a square cup: its corners stick out of the round one by 41 % of its half width
        return CollisionShape(T, size, "mug_box")
    p = (np.asarray(points_world, float)[~stray] - T[:3, 3]) @ T[:3, :3]  # shape frame
    c, lw, x = _footprint(p[:, :2])
    if float(np.percentile(np.linalg.norm(p[:, :2] - c, axis=1), 99)) <= lw[0] / 2 + cover:
        d = float(lw[0]) + 2 * ROUND_MARGIN
        return CollisionShape(T @ np.array([[1, 0, 0, c[0]], [0, 1, 0, c[1]], [0, 0, 1, 0], [0, 0, 0, 1.0]]),
                              np.array([d, d, size[2]]), shape)
    R = np.eye(4)
    R[:3, :3] = np.array([[x[0], -x[1], 0.0], [x[1], x[0], 0.0], [0.0, 0.0, 1.0]])
    R[:2, 3] = c
    return CollisionShape(T @ R, np.array([lw[0] + 2 * ROUND_MARGIN, lw[1] + 2 * ROUND_MARGIN, size[2]]), "box")


def outside_share(T_world_shape: np.ndarray, size: np.ndarray, shape: str, points_world: np.ndarray,
                  tol: float = OUTSIDE_TOL) -> float:
    """Share of the object's observed points (N, 3) (world, m) farther than ``tol`` outside
    its collision shape (``shape`` of :data:`bidemosyn.robot.obstacles.SHAPES` in the box of
    ``size`` at ``T_world_shape``). A pose whose shape leaves the object's own points out
    (a mug whose handle direction is wrong: the real handle lies beside the handle block)
    puts the validator's object elsewhere than the real one."""
    if len(points_world) == 0:
        return 0.0
    return float(np.mean(outside_distances(T_world_shape, size, shape, points_world) > tol))


def outside_distances(T_world_shape: np.ndarray, size: np.ndarray, shape: str, points_world: np.ndarray) -> np.ndarray:
    """Distance (N,) (m) of each observed point (N, 3) (world) outside the collision shape
    (0 inside): the nearest of its primitives, each distinct primitive measured once."""
    pts = np.asarray(points_world, float)
    T = np.asarray(T_world_shape, float)
    p = (pts - T[:3, 3]) @ T[:3, :3]
    out = np.full(len(p), np.inf)
    prims = shape_primitives(shape, np.maximum(np.asarray(size, float) / 2, 1e-4))
    for i, prim in enumerate(prims):
        if any(prim is q for q in prims[:i]):  # a one-geom shape repeats its geom
            continue
        out = np.minimum(out, _outside(p, prim))
    return out


def _outside(p: np.ndarray, prim) -> np.ndarray:
    """Distance (N,) of points ``p`` (object frame) outside one primitive (0 inside)."""
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(prim.quat, float))
    q = (p - prim.pos) @ R.reshape(3, 3)  # the primitive's own frame
    if prim.type == int(mujoco.mjtGeom.mjGEOM_BOX):
        d = np.abs(q) - prim.size
    else:  # a cylinder along its own z: radius size[0], half length size[1]
        d = np.stack([np.linalg.norm(q[:, :2], axis=1) - prim.size[0], np.abs(q[:, 2]) - prim.size[1]], axis=1)
    return np.linalg.norm(np.maximum(d, 0.0), axis=1)


@dataclass(frozen=True)
class CollisionBoxes:
    """What the perceived objects fill: ``shapes``: name -> :class:`CollisionShape`, and
    ``mismatch``: name -> why the object's shape cannot be trusted (:func:`shape_mismatch`)
    or None (only the objects checked against their points)."""

    shapes: dict[str, CollisionShape] = field(default_factory=dict)
    mismatch: dict[str, str | None] = field(default_factory=dict)


def shape_mismatch(name: str, box: CollisionShape, points: np.ndarray,
                   outside: np.ndarray | None = None, depth_sigma: float = 0.0,
                   camera_position: np.ndarray | None = None) -> str | None:
    """Why the validator cannot trust object ``name``, or None: a collision shape ``box``
    that leaves more than ``OUTSIDE_SHARE`` of the object's own observed ``points`` (N, 3)
    out by over ``OUTSIDE_TOL`` comes from a wrong pose (a mug right in front of the camera
    whose handle direction is 50-70 degrees off): validated against it, a grasp of the real
    object is not checked. ``outside``: the points' ``outside_distances`` from ``box`` when
    the caller has them; ``depth_sigma`` (m), the depth noise at the object, widens
    ``OUTSIDE_TOL`` by ``NOISE_SIGMAS`` sigmas; with noise (``depth_sigma`` > 0) stray
    points (:func:`stray_points`) and points the shape hides from ``camera_position``
    (:func:`hidden_points`) do not count."""
    tol = OUTSIDE_TOL + NOISE_SIGMAS * depth_sigma
    if len(points) == 0:
        return None
    if outside is None:
        outside = outside_distances(*box, points)
    counted = (outside > tol) & ~_unseen(*box, points, outside, tol, depth_sigma, camera_position)
    share = float(np.mean(counted))
    if share <= OUTSIDE_SHARE:
        return None
    return (f"object '{name}': {share:.0%} of its points lie more than {tol * 1000:.0f} mm outside "
            f"its collision shape ({box[2]}); expected at most {OUTSIDE_SHARE:.0%}")


def collision_boxes(object_specs: Sequence[ObjectSpec], poses: Mapping[str, Any],
                    points: Mapping[str, np.ndarray] | None = None,
                    depth_sigma: Mapping[str, float] | None = None,
                    camera_position: np.ndarray | None = None) -> CollisionBoxes:
    """What each object fills (:class:`CollisionBoxes`: name -> :class:`CollisionShape`), from
    its shape model and resting state (``perception.collision_shape``), checked against
    its observed ``points`` (N, 3) world when given (:func:`shape_mismatch`; not a ``spout``
    object, whose shape is its body's column). Only an upright object's shape is refitted to
    its points' footprint (:func:`covering_shape`): a lying object's box is z-up as well, but
    its footprint is its side, not a top view of its cross-section (the footprint circle of a
    lying marker would be as wide as it is long). ``depth_sigma``: name -> the depth noise
    (m) at the object (:attr:`~.spec.ObjectEstimate.depth_sigma`), 0 where absent;
    ``camera_position`` (3,) (world, m): where the points were seen from (see
    :func:`hidden_points`), None if unknown."""
    specs = {s.name: s for s in object_specs}
    out = CollisionBoxes()
    shapes = out.shapes
    for n, p in poses.items():
        s = specs.get(n)
        prior = category_prior(s.category) if s is not None else None
        shape = (s.shape or prior.shape) if s is not None else "generic"
        rests = s.rests if s is not None else "upright"
        shapes[n] = collision_shape(shape, rests, p.T_world_obj, p.size, s.origin if s is not None else "center")
        if points is not None and n in points and shape != "spout":
            first = shapes[n]
            outside = outside_distances(*first, points[n])  # both checks' distances, measured once
            sigma = (depth_sigma or {}).get(n, 0.0)
            if resolved_rests(rests, p.size) == "upright":
                shapes[n] = covering_shape(*first, points[n], outside, sigma, camera_position)
            same = (shapes[n].shape == first.shape and np.array_equal(shapes[n].T_world_shape, first.T_world_shape)
                    and np.array_equal(shapes[n].size, first.size))
            out.mismatch[n] = shape_mismatch(n, shapes[n], points[n], outside if same else None, sigma,
                                             camera_position)
    return out
