"""Scene objects for the collision world: primitive shapes (boxes, cylinders, mugs), or
convex hulls of perceived points."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import T_inv, transform_points
from ..errors import ConfigError

# primitive object shapes, all inside the box of half extents ``half_size`` (object frame):
#   box: that box; cylinder: upright, axis z, radius max(hx, hy); cylinder_x: lying, axis x,
#   radius max(hy, hz); mug: an upright cup of radius hy at the box's -x end plus a handle
#   block out to +x (half as wide as the cup's radius, the full height); mug_box: the same
#   with a square cup (a prism cup's corners stick out of the round one)
SHAPES = ("box", "cylinder", "cylinder_x", "mug", "mug_box")


@dataclass(frozen=True, eq=False)
class Obstacle:
    """A rigid scene object the arms must avoid (unless a contact rule allows it).

    Attributes:
        name: unique name, used in allowed-contact rules and in collision reports.
        T_world_obj: (4, 4) object pose in the world.
        half_size: (3,) box half extents in the object frame, or None for a hull.
        points: (N, 3) hull vertices in the object frame (N >= 4, not coplanar), or None.
        shape: the primitive filling (a part of) that box, one of :data:`SHAPES`.
    """

    name: str
    T_world_obj: np.ndarray
    half_size: np.ndarray | None = None
    points: np.ndarray | None = field(default=None, repr=False)
    shape: str = "box"

    def __post_init__(self) -> None:
        if not self.name or not self.name.replace("_", "").replace("-", "").isalnum():
            raise ConfigError(f"obstacle name {self.name!r} must be non-empty letters, digits, '_' or '-'", "name")
        if np.asarray(self.T_world_obj).shape != (4, 4):
            raise ConfigError(f"obstacle '{self.name}': T_world_obj must be (4, 4)", "T_world_obj")
        if (self.half_size is None) == (self.points is None):
            raise ConfigError(f"obstacle '{self.name}': give exactly one of half_size (box) or points (hull)", "half_size")
        if self.half_size is not None and (np.shape(self.half_size) != (3,) or np.any(np.asarray(self.half_size) <= 0)):
            raise ConfigError(f"obstacle '{self.name}': half_size must be 3 positive numbers (m)", "half_size")
        if self.shape not in SHAPES:
            raise ConfigError(f"obstacle '{self.name}': shape must be one of {SHAPES}, got {self.shape!r}", "shape")
        if self.points is not None:
            pts = np.asarray(self.points, float)
            if pts.ndim != 2 or pts.shape[1] != 3 or len(pts) < 4:
                raise ConfigError(f"obstacle '{self.name}': points must be (N >= 4, 3)", "points")
            if np.linalg.matrix_rank(pts - pts.mean(0), tol=1e-6) < 3:
                raise ConfigError(f"obstacle '{self.name}': points are coplanar; a hull needs volume", "points")

    @classmethod
    def box(cls, name: str, T_world_obj: np.ndarray, half_size, shape: str = "box") -> "Obstacle":
        """A primitive ``shape`` inside the box of half extents ``half_size`` (3,) (m)."""
        return cls(name, np.asarray(T_world_obj, float), half_size=np.asarray(half_size, float), shape=shape)

    @classmethod
    def hull(cls, name: str, points_world: np.ndarray, T_world_obj: np.ndarray | None = None) -> "Obstacle":
        """Convex hull of world points (N, 3); the object frame defaults to the centroid."""
        pts = np.asarray(points_world, float)
        if T_world_obj is None:
            T_world_obj = np.eye(4)
            T_world_obj[:3, 3] = pts.mean(axis=0) if len(pts) else 0.0
        return cls(name, np.asarray(T_world_obj, float), points=transform_points(T_inv(T_world_obj), pts))
