"""A twin scene: the workcell's MJCF plus the task's objects as free bodies, compiled.

``build_scene`` loads the robot with ``MjSpec.from_file``, adds one body per task object
(at its placement, resting on the table), lets the task add what else it needs (liquid
particles), compiles, puts the arms at home and settles. :class:`Scene` then steps the
physics (with the threads of capped bottles) and reads object poses.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from ..geometry import make_T, rot_z
from ..workcell import Workcell, load_workcell
from .instances import Instance, get_instance
from .objects import ObjectHandle, add_object
from .thread import Thread, find_thread, update_thread

if TYPE_CHECKING:
    from .tasks.base import Task

THREAD_CHECK = 2
DROP_CLEARANCE = 0.002  # objects start this far above the table and settle onto it


class ObjectPlacement(NamedTuple):
    """Where an object starts: table position ``x, y`` (m, world) and ``yaw`` (rad) about z."""

    x: float
    y: float
    yaw: float = 0.0


@dataclass
class ArmIndex:
    """Compiled indices of one arm: joint qpos/dof addresses, actuators, gripper, TCP site."""

    qadr: np.ndarray
    dadr: np.ndarray
    actuators: np.ndarray
    gripper: int
    finger_dadr: np.ndarray
    tcp_site: int
    lower: np.ndarray
    upper: np.ndarray
    geoms: frozenset[int] = frozenset()
    finger_geoms: frozenset[int] = frozenset()
    hand_geoms: frozenset[int] = frozenset()


@dataclass
class Scene:
    """A compiled twin scene. ``objects`` maps task object names to handles, ``particles``
    holds liquid body ids, ``threads`` the threads of capped bottles."""

    task: str
    workcell: Workcell
    model: Any
    data: Any
    objects: dict[str, ObjectHandle]
    placement: dict[str, ObjectPlacement]
    arms: dict[str, ArmIndex]
    particles: np.ndarray = field(default_factory=lambda: np.zeros(0, int))
    threads: dict[str, Thread] = field(default_factory=dict)
    table_geom: int = -1
    robot: Any = None

    @property
    def instances(self) -> dict[str, str]:
        return {name: h.instance.name for name, h in self.objects.items()}

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps (threads are updated every step)."""
        import mujoco

        if not self.threads:
            mujoco.mj_step(self.model, self.data, nstep=n)
            return
        while n > 0:  # threads are checked every THREAD_CHECK steps (<= 4 ms of overshoot)
            k = min(n, THREAD_CHECK)
            mujoco.mj_step(self.model, self.data, nstep=k)
            n -= k
            for th in self.threads.values():
                update_thread(self.data, th)

    def body_pose(self, body: str) -> np.ndarray:
        """World pose (4, 4) of a body by name."""
        b = self.model.body(body).id
        return make_T(self.data.xmat[b].reshape(3, 3), self.data.xpos[b])

    def object_pose(self, name: str) -> np.ndarray:
        """``T_world_obj`` (4, 4) of a task object."""
        return self.body_pose(self.objects[name].body)

    def joints(self, arm: str) -> np.ndarray:
        return self.data.qpos[self.arms[arm].qadr].copy()

    def tcp_pose(self, arm: str) -> np.ndarray:
        s = self.arms[arm].tcp_site
        return make_T(self.data.site_xmat[s].reshape(3, 3), self.data.site_xpos[s])

    def settle(self, max_time: float = 0.6, tol: float = 2e-3, min_time: float = 0.1) -> float:
        """Step at least ``min_time`` (s, objects drop onto the table), then until every free
        body is at rest (speeds below ``tol``) or ``max_time``."""
        m, d = self.model, self.data
        chunk = max(1, int(round(0.02 / m.opt.timestep)))
        free_dofs = np.concatenate([np.arange(m.jnt_dofadr[j], m.jnt_dofadr[j] + 6)
                                    for j in range(m.njnt) if m.jnt_type[j] == 0] or [np.zeros(0, int)])
        t0 = d.time
        while d.time - t0 < max_time:
            self.step(chunk)
            if d.time - t0 >= min_time and (free_dofs.size == 0 or np.max(np.abs(d.qvel[free_dofs])) < tol):
                break
        return d.time - t0


def resting_pose(workcell: Workcell, instance: Instance, place: ObjectPlacement) -> np.ndarray:
    """``T_world_obj`` (4, 4) of an instance resting on the table top at ``place``."""
    z = workcell.table_height + instance.size[2] / 2 + DROP_CLEARANCE
    return make_T(rot_z(place.yaw), [place.x, place.y, z])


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
    import mujoco

    from .tasks import get_task

    task = get_task(task) if isinstance(task, str) else task
    wc = load_workcell(platform)
    spec = mujoco.MjSpec.from_file(str(wc.model_path))
    chosen = dict(task.default_instances())
    chosen.update(instances or {})
    places = dict(task.default_placement())
    places.update(placement or {})
    handles = {}
    for obj in task.objects:
        inst = get_instance(chosen[obj.name])
        if inst.category != obj.category:
            from ..errors import InputError

            raise InputError(f"instance {inst.name!r} is a {inst.category}, object {obj.name!r} needs a {obj.category}")
        handles[obj.name] = add_object(spec, obj.name, inst, resting_pose(wc, inst, places[obj.name]))
    particle_names = task.add_extras(spec, wc, handles, places)
    model = spec.compile()
    data = mujoco.MjData(model)
    scene = Scene(task.name, wc, model, data, handles, places, _arm_indices(model, wc))
    scene.particles = np.array([model.body(n).id for n in particle_names], int)
    scene.threads = {n: find_thread(model, h) for n, h in handles.items() if h.parts.get("cap")}
    scene.table_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table")
    go_home(scene)
    if settle:
        scene.settle()
    return scene


def go_home(scene: Scene) -> None:
    """Arms at their home joints (position and target), grippers open."""
    import mujoco

    d = scene.data
    for name, cfg in scene.workcell.arms.items():
        idx = scene.arms[name]
        d.qpos[idx.qadr] = cfg.home
        d.ctrl[idx.actuators] = cfg.home
        d.ctrl[idx.gripper] = 0.0
    mujoco.mj_forward(scene.model, d)


def _descends(model: Any, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


def _arm_indices(model: Any, wc: Workcell) -> dict[str, ArmIndex]:
    import mujoco

    out = {}
    for name, cfg in wc.arms.items():
        jids = [model.joint(j).id for j in cfg.joints]
        acts = []
        for j in jids:
            hits = [a for a in range(model.nu)
                    if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and model.actuator_trnid[a, 0] == j]
            if not hits:
                raise ValueError(f"{wc.path}: joint {model.joint(j).name!r} has no position actuator")
            acts.append(hits[0])
        fingers = [model.joint(j).id for j in cfg.gripper_joints]
        tcp_body = int(model.site_bodyid[model.site(cfg.tcp_site).id])
        hand = {b for b in range(model.nbody) if _descends(model, b, tcp_body)}
        finger_bodies = {int(model.jnt_bodyid[j]) for j in fingers}
        prefix = f"{name}_"
        geoms = frozenset(g for g in range(model.ngeom) if (model.geom(g).name or "").startswith(prefix)
                          or model.body(model.geom_bodyid[g]).name.startswith(prefix))
        out[name] = ArmIndex(
            qadr=model.jnt_qposadr[jids].astype(int),
            dadr=model.jnt_dofadr[jids].astype(int),
            actuators=np.array(acts, int),
            gripper=model.actuator(cfg.gripper_actuator).id,
            finger_dadr=model.jnt_dofadr[fingers].astype(int),
            tcp_site=model.site(cfg.tcp_site).id,
            lower=model.jnt_range[jids, 0].copy(),
            upper=model.jnt_range[jids, 1].copy(),
            geoms=geoms,
            finger_geoms=frozenset(g for g in geoms if int(model.geom_bodyid[g]) in finger_bodies),
            hand_geoms=frozenset(g for g in geoms if int(model.geom_bodyid[g]) in hand),
        )
    return out
