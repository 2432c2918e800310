"""A twin scene: the workcell's MJCF plus the task's objects as free bodies, compiled.

``build_scene`` loads the robot through :func:`bidemosyn.robot.loading.load_spec` (an MJCF as
is; a URDF or a mounted pair completed with table, camera and actuators), adds one body per
task object (at its placement, resting on the table; the demo placements are given from the
workspace centre on the table top), lets the task add what else it needs (liquid
particles), compiles, gives the arms of a robot the twin did not design firm position
servos (:mod:`.servo`), puts the arms at home and settles (:mod:`.scene_model`). The objects
are the task's instances fitted to the workcell's grippers
(:func:`~.tasks.object_fit.fitted_instances`): the catalogue's own where they fit, scaled
into the grippers' range where not.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import mujoco
import numpy as np

from ..errors import InputError
from ..robot.loading import load_spec
from ..workcell import load_workcell
from .objects import Instance, add_object
from .servo import set_arm_servos, uses_generated_servos
from .scene_model import ObjectPlacement, Scene, arm_indices, go_home, place_table, resting_pose
from .tasks import Task, get_task
from .tasks.object_fit import fitted_instances
from .thread import find_thread

if TYPE_CHECKING:
    from .distractors import Distractor


def build_scene(
    task: "Task | str",
    instances: Mapping[str, str] | None = None,
    placement: Mapping[str, ObjectPlacement] | None = None,
    *,
    platform: str = "primary",
    settle: bool = True,
    distractors: "Sequence[Distractor]" = (),
) -> Scene:
    """Compose, compile and settle a scene of ``task``.

    Args:
        task: a :class:`Task` or its name.
        instances: object name -> instance name (default: the task's default instances).
        placement: object name -> :class:`ObjectPlacement` (default: the demo placement).
        platform: workcell name or path.
        distractors: objects no prompt names (:mod:`.distractors`), added as free bodies at
            their placements, resting on the table; ``Scene.distractors`` holds them.
    """
    task = get_task(task) if isinstance(task, str) else task
    wc = load_workcell(platform)
    spec = load_spec(wc)
    use_twin_solver(spec)
    place_table(spec, wc)
    hold_arms_up(spec, wc)
    offset = (wc.workspace.center[0], wc.workspace.center[1])
    chosen = dict(task.default_instances())
    chosen.update(instances or {})
    places = {n: ObjectPlacement(p.x + offset[0], p.y + offset[1], p.yaw + task.placement_yaw(wc, n))
              for n, p in task.default_placement().items()}
    places.update(placement or {})
    fitted = fitted_instances(task, wc, {o.name: chosen[o.name] for o in task.objects})
    handles = {}
    for obj in task.objects:
        inst = fitted[obj.name]
        if inst.category != obj.category:
            raise InputError(f"instance {inst.name!r} is a {inst.category}, object {obj.name!r} needs a {obj.category}")
        handles[obj.name] = add_object(spec, obj.name, inst, resting_pose(wc, inst, places[obj.name]))
    clutter = {d.name: add_object(spec, d.name, d.instance, resting_pose(wc, d.instance, d.placement))
               for d in distractors}
    if spec.compiler.inertiagrouprange[0] > 0:  # the robot file takes inertia from other geom groups only
        for name, h in (handles | clutter).items():
            give_own_inertia(spec, name, h.instance)
    particle_names = task.add_extras(spec, wc, handles, places)
    model = spec.compile()
    data = mujoco.MjData(model)
    scene = Scene(task.name, wc, model, data, handles, places, arm_indices(model, wc), distractors=clutter)
    if uses_generated_servos(wc):
        set_arm_servos(model, wc, scene.arms)
    scene.particles = np.array([model.body(n).id for n in particle_names], int)
    scene.threads = {n: find_thread(model, h) for n, h in handles.items() if h.parts.get("cap")}
    scene.table_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table")
    task.attach(scene)
    go_home(scene)
    start_fingers_open(scene)
    if settle:
        scene.settle()
    return scene


def start_fingers_open(scene: Scene) -> None:
    """Fingers that the model starts outside their range (ALOHA's, at 0 in a 21-57 mm slide)
    start at the end the open command drives them to, the one farther from 0 (the rule of the
    generated gripper actuator, :mod:`bidemosyn.robot.loading`): from the closed end they
    would still be opening when a capture is taken, between the two ends at which the robot
    mask renders them (:mod:`bidemosyn.perception.robot_mask`)."""
    m, d = scene.model, scene.data
    for idx in scene.arms.values():
        for dof in idx.finger_dadr:
            j = int(m.dof_jntid[dof])
            lo, hi = (float(v) for v in m.jnt_range[j])
            q0 = float(m.qpos0[m.jnt_qposadr[j]])
            if m.jnt_limited[j] and not lo <= q0 <= hi:
                d.qpos[m.jnt_qposadr[j]] = hi if abs(hi) >= abs(lo) else lo
    mujoco.mj_forward(m, d)


def use_twin_solver(spec: mujoco.MjSpec) -> None:
    """The twin's contact and integration options on any robot file (those of the twin's own
    MJCF, :mod:`.mjcf`): elliptic friction cones with ``impratio`` 10 and ``implicitfast``.
    Under MuJoCo's defaults (pyramidal cones, impratio 1) a pinched marker creeps through
    the fingers while carried (Baxter's 18 mm in 5 s, ALOHA's 8 mm by the insertion)."""
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 10.0
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST


def hold_arms_up(spec: mujoco.MjSpec, workcell: Any) -> None:
    """Gravity-compensate every body below an arm's base where the robot file compensates
    none of them (ALOHA's leaves gravity to its actuators, which then sag by millimetres):
    the twin's quasi-static position control expects arms that hold themselves up, as the
    twin's own and every URDF arm (:mod:`bidemosyn.robot.loading`) do."""
    for cfg in workcell.arms.values():
        base = spec.body(cfg.base_body)
        bodies = [base, *base.find_all(mujoco.mjtObj.mjOBJ_BODY)]
        if all(b.gravcomp == 0 for b in bodies):
            for b in bodies:
                b.gravcomp = 1.0


def give_own_inertia(spec: mujoco.MjSpec, name: str, instance: Instance) -> None:
    """Give the bodies of object ``name`` in ``spec`` the explicit mass and inertia that its
    geoms have on their own: a robot file's ``inertiagrouprange`` (ALOHA's counts groups 4-5
    only) would otherwise leave the twin's objects, drawn in group 0, without mass."""
    alone = mujoco.MjSpec()
    add_object(alone, name, instance, np.eye(4))
    m = alone.compile()
    for b in range(1, m.nbody):
        body = spec.body(m.body(b).name)
        body.explicitinertial = True
        body.mass = float(m.body_mass[b])
        body.ipos = m.body_ipos[b].tolist()
        body.iquat = m.body_iquat[b].tolist()
        body.inertia = m.body_inertia[b].tolist()


__all__ = ["ObjectPlacement", "Scene", "build_scene", "go_home", "place_table", "resting_pose"]
