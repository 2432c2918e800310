"""Scene sampler over the grid protocol: which instances go where, at which orientation.

Only what a camera can observe varies (DESIGN.md, "Capture dir"): the table position and,
for tasks that randomise orientation, the yaw about the vertical. Every scene turns an object
by the task's :meth:`~.tasks.base.Task.placement_yaw` on the workcell, as the demo does. Positions jitter by at
most ``jitter`` metres around the cell centre (the paper's positional tolerance).
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..errors import InputError
from ..workcell import Workcell
from .scene import ObjectPlacement
from .tasks.base import Task


class SceneSpec(NamedTuple):
    """One sampled scene: per object its grid cell, orientation index, instance and placement."""

    index: int
    cells: dict[str, int]
    orientations: dict[str, int]
    instances: dict[str, str]
    placement: dict[str, ObjectPlacement]
    split: str

    @property
    def cell(self) -> int:
        """The cell of the first object (the cell of the success map)."""
        return next(iter(self.cells.values()))

    def meta(self, task: Task, platform: str, seed: int) -> dict[str, Any]:
        return {
            "task": task.name, "platform": platform, "split": self.split, "seed": seed, "index": self.index,
            "cell": self.cells if len(self.cells) > 1 else self.cell, "grid": [task.grid.rows, task.grid.cols],
            "orientation": next(iter(self.orientations.values())),
            "orientations": self.orientations, "instances": self.instances,
            "placement": {n: [p.x, p.y, p.yaw] for n, p in self.placement.items()},
        }


def sample_scenes(
    task: Task,
    workcell: Workcell,
    split: str = "id",
    count: int | None = None,
    all_cells: bool = False,
    seed: int = 0,
    jitter: float = 0.005,
) -> list[SceneSpec]:
    """Scenes of ``task``: every cell (x every orientation) with ``all_cells``, else ``count``
    scenes with cells, orientations and instances drawn uniformly from the ``split``."""
    if all_cells == (count is not None):
        raise InputError("give exactly one of --count N or --cells all")
    if count is not None and count < 1:
        raise InputError(f"--count must be at least 1, got {count}")
    rng = np.random.default_rng(seed)
    grid, n_or = task.grid, len(task.orientations_deg)
    centres = {o.name: grid.centres(workcell.workspace, o.side) for o in task.objects}
    pools = {o.name: o.split(split) for o in task.objects}
    turns = {o.name: task.placement_yaw(workcell, o.name) for o in task.objects}  # as the demo's (twin.scene)
    jobs: list[tuple[dict[str, int], dict[str, int]]] = []
    if all_cells:
        for c in range(grid.cells):
            for k in range(n_or):
                jobs.append(({o.name: c for o in task.objects}, {o.name: k for o in task.objects}))
    else:
        for _ in range(count or 0):
            jobs.append(({o.name: int(rng.integers(grid.cells)) for o in task.objects},
                         {o.name: int(rng.integers(n_or)) for o in task.objects}))
    out = []
    for i, (cells, ors) in enumerate(jobs):
        inst = {n: str(pool[int(rng.integers(len(pool)))]) for n, pool in pools.items()}
        place = {}
        for o in task.objects:
            xy = centres[o.name][cells[o.name]] + rng.uniform(-jitter, jitter, 2)
            yaw = o.demo.yaw + turns[o.name] + np.deg2rad(task.orientations_deg[ors[o.name]])
            place[o.name] = ObjectPlacement(float(xy[0]), float(xy[1]), float(yaw))
        out.append(SceneSpec(i, cells, ors, inst, place, split))
    return out
