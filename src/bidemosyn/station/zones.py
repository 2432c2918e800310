"""Each task object's zone on the workspace and its grid cells (the paper's grid protocol).

A zone is the whole workspace for a one-object task; with two or more objects first handled
by different arms the workspace is halved along world x and each object gets the half on
its arm's side (the twin's rule, :mod:`bidemosyn.twin.grid`). Every zone has ``rows x cols``
cells, rows along world y, row-major (y outer, x inner), as :class:`~bidemosyn.twin.grid.Grid`
numbers them, so a station cell is the cell ``twin capture`` writes in ``meta.json``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import NamedTuple

import numpy as np

from ..capture import Camera, pixel_rays, project as project_points
from ..workcell import Rect


class Zone(NamedTuple):
    """One object's zone: ``rect`` (world x/y, metres) split into ``rows x cols`` cells."""

    name: str
    side: str
    rect: Rect
    rows: int
    cols: int

    @property
    def cells(self) -> int:
        return self.rows * self.cols

    def cell_of(self, p_world: Sequence[float]) -> int | None:
        """The row-major cell holding the world point's x/y, or None outside the zone."""
        (cx, cy), (sx, sy) = self.rect.center, self.rect.size
        u = (float(p_world[0]) - (cx - sx / 2)) / sx
        v = (float(p_world[1]) - (cy - sy / 2)) / sy
        if not (0.0 <= u <= 1.0 and 0.0 <= v <= 1.0):
            return None
        col, row = min(int(u * self.cols), self.cols - 1), min(int(v * self.rows), self.rows - 1)
        return row * self.cols + col

    def centre(self, cell: int) -> np.ndarray:
        """World x/y (2,) of a cell's centre."""
        row, col = divmod(int(cell), self.cols)
        (cx, cy), (sx, sy) = self.rect.center, self.rect.size
        return np.array([cx - sx / 2 + (col + 0.5) * sx / self.cols, cy - sy / 2 + (row + 0.5) * sy / self.rows])

    def corners(self, cell: int) -> np.ndarray:
        """World x/y (4, 2) of a cell's corners, counter-clockwise seen from above."""
        (cx, cy), (sx, sy) = self.rect.center, self.rect.size
        row, col = divmod(int(cell), self.cols)
        x0, y0 = cx - sx / 2 + col * sx / self.cols, cy - sy / 2 + row * sy / self.rows
        x1, y1 = x0 + sx / self.cols, y0 + sy / self.rows
        return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])


def object_zones(workspace: Rect, arms: Mapping[str, str], base_x: Mapping[str, float], rows: int, cols: int,
                 sides: Mapping[str, str] | None = None) -> dict[str, Zone]:
    """The zone of every object (``arms``: object -> the arm that first handles it).

    ``sides`` (object -> ``all``, ``left`` or ``right``) gives the halves where a task states
    them (the twin's tasks); otherwise the workspace is halved when the objects' arms differ,
    and each object gets the half on its arm's side (``base_x``: arm -> world x of its base).
    """
    (cx, cy), (sx, sy) = workspace.center, workspace.size
    split = len(set(arms.values())) > 1
    out = {}
    for name, arm in arms.items():
        side = (sides or {}).get(name) or (_arm_side(arm, base_x, cx) if split else "all")
        if side == "all":
            rect = workspace
        else:
            sign = -1.0 if side == "left" else 1.0
            rect = Rect((cx + sign * sx / 4, cy), (sx / 2, sy))
        out[name] = Zone(name, side, rect, rows, cols)
    return out


def _arm_side(arm: str, base_x: Mapping[str, float], cx: float) -> str:
    """``left`` (x below the workspace centre) or ``right``: the half nearer the arm's base,
    the left arm's by name where the bases do not tell the halves apart."""
    x = base_x.get(arm)
    others = [v for a, v in base_x.items() if a != arm]
    if x is not None and others and abs(x - others[0]) > 1e-6:
        return "left" if x < others[0] else "right"
    return "left" if arm == "left" else "right"


def project(camera: Camera, p_world: np.ndarray) -> np.ndarray:
    """Pixels (N, 2) (u right, v down) of world points (N, 3) (:func:`bidemosyn.capture.project`);
    NaN behind the camera."""
    proj = project_points(camera, p_world)
    return np.where(proj.visible[:, None], proj.uv, np.nan)


def table_point(camera: Camera, uv: Sequence[float], z_table: float) -> np.ndarray | None:
    """The world point (3,) where the viewing ray through pixel ``uv`` meets the plane
    ``z = z_table`` (m); None where the ray does not reach it."""
    rays = pixel_rays(camera.K, camera.T_world_camera, [float(uv[1])], [float(uv[0])])
    o, d = rays.origin, rays.d_world[0]
    if abs(d[2]) < 1e-9:
        return None
    s = (z_table - o[2]) / d[2]
    return None if s <= 0 else o + s * d


def zone_overlay(zones: Mapping[str, Zone], camera: Camera, z_table: float) -> dict[str, dict]:
    """Per object, every cell's corners projected to pixels: ``{name: {"side", "rows", "cols",
    "cells": [[[u, v] x 4] per cell]}}`` (the page draws them over the feed)."""
    out = {}
    for name, z in zones.items():
        cells = []
        for c in range(z.cells):
            xy = z.corners(c)
            uv = project(camera, np.column_stack([xy, np.full(4, z_table)]))
            cells.append(np.round(uv, 1).tolist())
        out[name] = {"side": z.side, "rows": z.rows, "cols": z.cols, "cells": cells}
    return out
