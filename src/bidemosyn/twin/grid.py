"""The paper's grid protocol (appendix B): cells over the 615 x 675 mm workspace.

Single-object tasks spread ``rows x cols`` cells over the whole workspace; two-object tasks
split it into a left half (x < centre, the left arm's object) and a right half, each with
``rows x cols`` cells, and cell ``c`` places the left object in left cell ``c`` and the right
object in right cell ``c``. Rows run along world y, columns along world x.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..workcell import Rect
from ..errors import ConfigError


@dataclass(frozen=True)
class Grid:
    """``rows`` (along y) x ``cols`` (along x) cells per region; ``split`` halves the workspace."""

    rows: int
    cols: int
    split: bool = False

    def __post_init__(self) -> None:
        if self.rows < 1 or self.cols < 1:
            raise ConfigError(f"grid rows and cols: a grid needs at least 1 row and 1 column, got {self.rows} x {self.cols}", "rows")

    @property
    def cells(self) -> int:
        return self.rows * self.cols

    def region(self, workspace: Rect, side: str) -> Rect:
        """The rectangle of ``side`` (``all``, ``left`` or ``right``) of the workspace."""
        cx, cy = workspace.center
        sx, sy = workspace.size
        if side == "all" or not self.split:
            return workspace
        if side not in ("left", "right"):
            raise ConfigError(f"side must be 'all', 'left' or 'right', got {side!r}", "side")
        sign = -1 if side == "left" else 1
        return Rect((cx + sign * sx / 4, cy), (sx / 2, sy))

    def centres(self, workspace: Rect, side: str = "all") -> np.ndarray:
        """Cell centres (cells, 2) in world x/y, row-major (y outer, x inner)."""
        r = self.region(workspace, side)
        (cx, cy), (sx, sy) = r.center, r.size
        xs = cx - sx / 2 + (np.arange(self.cols) + 0.5) * sx / self.cols
        ys = cy - sy / 2 + (np.arange(self.rows) + 0.5) * sy / self.rows
        return np.array([(x, y) for y in ys for x in xs])

    def cell_size(self, workspace: Rect) -> tuple[float, float]:
        r = self.region(workspace, "left" if self.split else "all")
        return (r.size[0] / self.cols, r.size[1] / self.rows)
