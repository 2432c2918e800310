"""A compiled twin scene and what task scripts read of it: :class:`Scene` steps the physics
(with the threads of capped bottles) and reads object poses; :class:`ObjectPlacement`,
resting poses, the table's placement and the arms' home. :mod:`.scene` composes one."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import mujoco
import numpy as np

from ..errors import InputError
from ..geometry import make_T, rot_z
from ..robot.model import geom_corners
from ..workcell import Workcell
from .objects import Instance, ObjectHandle
from .thread import Thread, update_thread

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
    holds liquid body ids, ``threads`` the threads of capped bottles, ``distractors`` the
    handles of the objects no prompt names (:mod:`.distractors`)."""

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
    hooks: list = field(default_factory=list)  # per-step object physics, fn(scene) (e.g. a pump)
    distractors: dict[str, ObjectHandle] = field(default_factory=dict)

    @property
    def instances(self) -> dict[str, str]:
        """Object name -> instance name (the catalogue's name, also of a scaled instance)."""
        return {name: h.instance.name for name, h in self.objects.items()}

    def instance(self, name: str) -> Instance:
        """The instance of task object ``name`` as built: fitted to the workcell's grippers."""
        return self.objects[name].instance

    def step(self, n: int = 1) -> None:
        """Advance ``n`` physics steps (threads are updated every step)."""
        if not self.threads and not self.hooks:
            mujoco.mj_step(self.model, self.data, nstep=n)
            return
        while n > 0:  # threads are checked every THREAD_CHECK steps (<= 4 ms of overshoot)
            k = min(n, THREAD_CHECK)
            mujoco.mj_step(self.model, self.data, nstep=k)
            n -= k
            for th in self.threads.values():
                update_thread(self.data, th)
            for hook in self.hooks:
                hook(self)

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


def place_table(spec: Any, wc: Workcell) -> np.ndarray:
    """Move the model's table (geom ``table`` and ``table_leg``) so that its top centre is
    the workcell's ``table.center`` (world frame): the one table-placement transform. The
    twin's MJCF models the top, a box in the world body, at the origin; a table that
    :mod:`bidemosyn.robot.loading` added is already in place (no move), and so is one that a
    robot file models otherwise (ALOHA's tabletop mesh in a body of its own) where it lies
    where the workcell says: its top is measured from the compiled model. Returns the
    shift (3,) in the world frame; robot and camera stay where the model puts them."""
    top = np.array([*wc.table.center, wc.table_height])
    table = spec.geom("table")
    if table is None:
        return np.zeros(3)
    R_world_body = np.eye(3)
    if table.type == mujoco.mjtGeom.mjGEOM_BOX and any(g.name == "table" for g in spec.worldbody.geoms):
        pos = np.asarray(table.pos, float)
        shift = top - np.array([pos[0], pos[1], pos[2] + float(table.size[2])])
    else:
        shift, R_world_body = _measured_table_shift(spec, top)
    if not np.any(shift):
        return shift
    for name in ("table", "table_leg"):
        geom = spec.geom(name)
        if geom is not None:
            geom.pos = (np.asarray(geom.pos) + R_world_body.T @ shift).tolist()
    return shift


def _measured_table_shift(spec: Any, top: np.ndarray, tol: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """(shift (3,) world, R_world_body (3, 3)) that move the compiled ``table`` geom's
    bounding box top centre onto ``top``; a zero shift where it is within ``tol`` (m)."""
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    g = m.geom("table").id
    world = geom_corners(m, d, g)
    lo, hi = world.min(axis=0), world.max(axis=0)
    shift = top - np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2]])
    if np.all(np.abs(shift) <= tol):
        shift = np.zeros(3)
    return shift, d.xmat[int(m.geom_bodyid[g])].reshape(3, 3)


def go_home(scene: Scene) -> None:
    """Arms at their home joints (position and target), grippers commanded open; fingers
    that the model starts outside their range (ALOHA's, at 0 in a 21-57 mm slide) start at
    its nearest end, not inside each other."""
    m, d = scene.model, scene.data
    for name, cfg in scene.workcell.arms.items():
        idx = scene.arms[name]
        d.qpos[idx.qadr] = cfg.home
        d.ctrl[idx.actuators] = cfg.home
        d.ctrl[idx.gripper] = 0.0
        for dof in idx.finger_dadr:
            j = int(m.dof_jntid[dof])
            if m.jnt_limited[j]:
                adr = int(m.jnt_qposadr[j])
                d.qpos[adr] = np.clip(d.qpos[adr], *m.jnt_range[j])
    mujoco.mj_forward(m, d)


def _descends(model: Any, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


def arm_indices(model: Any, wc: Workcell) -> dict[str, ArmIndex]:
    out = {}
    for name, cfg in wc.arms.items():
        jids = [model.joint(j).id for j in cfg.joints]
        acts = []
        for j in jids:
            hits = [a for a in range(model.nu)
                    if model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT and model.actuator_trnid[a, 0] == j]
            if not hits:
                raise InputError(f"joint {model.joint(j).name!r} has no position actuator; expected one per arm joint",
                                 wc.path, f"arms.{name}.joints")
            acts.append(hits[0])
        fingers = [model.joint(j).id for j in cfg.gripper_joints]
        tcp_body = int(model.site_bodyid[model.site(cfg.tcp_site).id])
        finger_bodies = {int(model.jnt_bodyid[j]) for j in fingers}
        hand_root = tcp_body  # the TCP's body, or the nearest body above it that carries the fingers
        while hand_root > 0 and not all(_descends(model, b, hand_root) for b in finger_bodies):
            hand_root = int(model.body_parentid[hand_root])
        hand = {b for b in range(model.nbody) if _descends(model, b, hand_root)}
        prefix = f"{name}_"
        base = model.body(cfg.base_body).id
        # the arm's geoms: named with its prefix, or on a body below its base (a URDF's
        # finger links need not carry the prefix: Baxter's l_gripper_l_finger)
        geoms = frozenset(g for g in range(model.ngeom) if (model.geom(g).name or "").startswith(prefix)
                          or model.body(model.geom_bodyid[g]).name.startswith(prefix)
                          or _descends(model, int(model.geom_bodyid[g]), base))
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
