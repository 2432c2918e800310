"""Scene sampler over the grid protocol: which instances go where, at which orientation.

Only what a camera can observe varies (DESIGN.md, "Capture dir"): the table position and,
for tasks that randomise orientation, the yaw about the vertical. Every scene turns an object
by the task's :meth:`~.tasks.base.Task.placement_yaw` on the workcell, as the demo does. Positions jitter by at
most ``jitter`` metres around the cell centre (the paper's positional tolerance). With
``distractors`` N, each scene also gets N objects of other categories around the task
objects (:mod:`.distractors`), drawn from their own seed stream: the task objects'
instances and placements are the same with and without them.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ..errors import InputError
from ..workcell import Workcell
from .distractors import DEFAULT_DISTRACTORS, Distractor, DistractorConfig, distractors_meta, sample_distractors
from .scene import ObjectPlacement
from .tasks.base import Task
from .tasks.object_fit import fitted_instances
from .work_zone import work_zone


class SceneSpec(NamedTuple):
    """One sampled scene: per object its grid cell, orientation index, instance and
    placement; the ``distractors`` around them (none by default)."""

    index: int
    cells: dict[str, int]
    orientations: dict[str, int]
    instances: dict[str, str]
    placement: dict[str, ObjectPlacement]
    split: str
    distractors: tuple[Distractor, ...] = ()

    @property
    def cell(self) -> int:
        """The cell of the first object (the cell of the success map)."""
        return next(iter(self.cells.values()))

    def meta(self, task: Task, platform: str, seed: int) -> dict[str, Any]:
        """The capture's ``meta.json`` document (``distractors`` only where there are some)."""
        doc = {
            "task": task.name, "platform": platform, "split": self.split, "seed": seed, "index": self.index,
            "cell": self.cells if len(self.cells) > 1 else self.cell, "grid": [task.grid.rows, task.grid.cols],
            "orientation": next(iter(self.orientations.values())),
            "orientations": self.orientations, "instances": self.instances,
            "placement": {n: [p.x, p.y, p.yaw] for n, p in self.placement.items()},
        }
        if self.distractors:
            doc["distractors"] = distractors_meta(self.distractors)
        return doc


def sample_scenes(
    task: Task,
    workcell: Workcell,
    split: str = "id",
    count: int | None = None,
    all_cells: bool = False,
    seed: int = 0,
    jitter: float = 0.005,
    distractors: int = 0,
    distractor_config: DistractorConfig = DEFAULT_DISTRACTORS,
) -> list[SceneSpec]:
    """Scenes of ``task``: every cell (x every orientation) with ``all_cells``, else ``count``
    scenes with cells, orientations and instances drawn uniformly from the ``split``; each
    with ``distractors`` objects of other categories (:func:`~.distractors.sample_distractors`),
    off the task's work zone (:func:`~.work_zone.work_zone`)."""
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
    zone = work_zone(task, workcell) if distractors else ()
    out = []
    for i, (cells, ors) in enumerate(jobs):
        inst = {n: str(pool[int(rng.integers(len(pool)))]) for n, pool in pools.items()}
        place = {}
        for o in task.objects:
            xy = centres[o.name][cells[o.name]] + rng.uniform(-jitter, jitter, 2)
            yaw = o.demo.yaw + turns[o.name] + np.deg2rad(task.orientations_deg[ors[o.name]])
            place[o.name] = ObjectPlacement(float(xy[0]), float(xy[1]), float(yaw))
        clutter: tuple[Distractor, ...] = ()
        if distractors:
            built = fitted_instances(task, workcell, inst)
            clutter = sample_distractors(workcell, distractors, {n: (built[n], place[n]) for n in inst}, seed, i,
                                         distractor_config, keep_out=zone)
        out.append(SceneSpec(i, cells, ors, inst, place, split, clutter))
    return out
