"""A twin scene: the workcell's MJCF plus the task's objects as free bodies, compiled.

``build_scene`` loads the robot through :func:`bidemosyn.robot.loading.load_spec` (an MJCF as
is; a URDF or a mounted pair completed with table, camera and actuators), adds one body per
task object (at its placement, resting on the table; the demo placements are given from the
workspace centre on the table top), lets the task add what else it needs (liquid
particles), compiles, puts the arms at home and settles (:mod:`.scene_model`). The objects
are the task's instances fitted to the workcell's grippers
(:func:`~.tasks.object_fit.fitted_instances`): the catalogue's own where they fit, scaled
into the grippers' range where not.
"""

from __future__ import annotations

from collections.abc import Mapping

import mujoco
import numpy as np

from ..errors import InputError
from ..robot.loading import load_spec
from ..workcell import load_workcell
from .objects import add_object
from .scene_model import ObjectPlacement, Scene, arm_indices, go_home, place_table, resting_pose
from .tasks import Task, get_task
from .tasks.object_fit import fitted_instances
from .thread import find_thread


def build_scene(
    task: "Task | str",
    instances: Mapping[str, str] | None = None,
    placement: Mapping[str, ObjectPlacement] | None = None,
    *,
    platform: str = "primary",
    settle: bool = True,
) -> Scene:
    """Compose, compile and settle a scene of ``task``.

    Args:
        task: a :class:`Task` or its name.
        instances: object name -> instance name (default: the task's default instances).
        placement: object name -> :class:`ObjectPlacement` (default: the demo placement).
        platform: workcell name or path.
    """
    task = get_task(task) if isinstance(task, str) else task
    wc = load_workcell(platform)
    spec = load_spec(wc)
    place_table(spec, wc)
    offset = (wc.workspace.center[0], wc.workspace.center[1])
    chosen = dict(task.default_instances())
    chosen.update(instances or {})
    places = {n: ObjectPlacement(p.x + offset[0], p.y + offset[1], p.yaw) for n, p in task.default_placement().items()}
    places.update(placement or {})
    fitted = fitted_instances(task, wc, {o.name: chosen[o.name] for o in task.objects})
    handles = {}
    for obj in task.objects:
        inst = fitted[obj.name]
        if inst.category != obj.category:
            raise InputError(f"instance {inst.name!r} is a {inst.category}, object {obj.name!r} needs a {obj.category}")
        handles[obj.name] = add_object(spec, obj.name, inst, resting_pose(wc, inst, places[obj.name]))
    particle_names = task.add_extras(spec, wc, handles, places)
    model = spec.compile()
    data = mujoco.MjData(model)
    scene = Scene(task.name, wc, model, data, handles, places, arm_indices(model, wc))
    scene.particles = np.array([model.body(n).id for n in particle_names], int)
    scene.threads = {n: find_thread(model, h) for n, h in handles.items() if h.parts.get("cap")}
    scene.table_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table")
    task.attach(scene)
    go_home(scene)
    if settle:
        scene.settle()
    return scene


__all__ = ["ObjectPlacement", "Scene", "build_scene", "go_home", "place_table", "resting_pose"]
