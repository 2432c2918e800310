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
    """The widths ``arm``'s gripper on ``workcell`` holds, from its measured closed and open
    gaps and how far the validator lets a perceived object into its open fingers
    (:func:`open_finger_allowance`)."""
    g = workcell_gripper(workcell, arm)
    return grasp_range(g.closed, g.opening, config, open_finger_allowance(workcell, arm))


_ALLOWANCES: dict[tuple[str, str], float] = {}


def open_finger_allowance(workcell: Any, arm: str) -> float:
    """Metres, each side: how deep an object's perceived shape may reach into ``arm``'s open
    finger pads on the last approach and still validate (cached per workcell file). The
    validator allows contacts inside the gap between the fingers' boxes
    (:func:`~bidemosyn.robot.regions.gripper_gap`), ``validation.contact_depth`` into each
    finger: all of it where the boxes' inner faces are the pads' (the twin's grippers, the
    Panda's, the UR5's, Baxter's; the boxes' gap rounded to 0.1 mm as the pads' is), less by
    how far a box reaches past its pad (none where that is more than the contact depth:
    ALOHA's mesh fingers, whose boxes reach 9.8 mm past the pads). 0 for a gripper without
    two finger joints."""
    key = (str(workcell.path), arm)
    if key not in _ALLOWANCES:
        from ...demo import Arm
        from ...robot.model import RobotModel
        from ...robot.regions import finger_boxes

        robot = RobotModel.from_workcell(workcell)
        tol = float(workcell.validation.contact_depth)
        if len(robot.arms[Arm(arm)].gripper_qpos_adr) < 2:
            _ALLOWANCES[key] = 0.0
        else:
            boxes = round(finger_boxes(robot, Arm(arm)).opening, 4)
            pads = workcell_gripper(workcell, arm).opening
            _ALLOWANCES[key] = float(min(tol, max(0.0, tol + (boxes - pads) / 2)))
    return _ALLOWANCES[key]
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


__all__ = ["arm_grasp_range", "fitted_instances", "open_finger_allowance"]
