"""A task's object instances fitted to the workcell's grippers: each grasp's width brought
into the range that the measured gripper of its arm holds (:mod:`bidemosyn.twin.objects.fit`).

The scale depends only on the task, the workcell and the instance names, so the scene of a
capture, rebuilt from its ``meta.json``, gets the same sizes; on the twin's own platforms
every catalogue instance fits and the instances are the catalogue's own objects.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..objects import Instance, get_instance
from ..objects.fit import FitConfig, Grasp, GraspRange, fit_instances, grasp_range
from .base import Task
from .poses import workcell_gripper


def arm_grasp_range(workcell: Any, arm: str, config: FitConfig | None = None) -> GraspRange:
    """The widths ``arm``'s gripper on ``workcell`` holds, from its measured closed and open gaps."""
    g = workcell_gripper(workcell, arm)
    return grasp_range(g.closed, g.opening, config)


def fitted_instances(task: Task, workcell: Any, names: Mapping[str, str],
                     config: FitConfig | None = None) -> dict[str, Instance]:
    """Object name -> instance of ``names`` (object -> instance name), scaled so that every
    grasp of ``task`` (:meth:`Task.grasps`) fits its arm's gripper; the groups of
    ``task.scale_together`` share one scale."""
    instances = {n: get_instance(v) for n, v in names.items()}
    ranges: dict[str, GraspRange] = {}
    grasps = []
    for name, arm, width in task.grasps(instances):
        if arm not in ranges:
            ranges[arm] = arm_grasp_range(workcell, arm, config)
        grasps.append(Grasp(name, width, ranges[arm]))
    return fit_instances(instances, grasps, task.scale_together)


__all__ = ["arm_grasp_range", "fitted_instances"]
