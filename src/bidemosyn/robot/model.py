"""The dual-arm robot as the validation stage sees it: joints, limits, TCP frames, FK."""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path

import mujoco
import numpy as np

from ..demo import ARMS, Arm
from ..errors import InputError
from ..geometry import box_corners
from ..workcell import Workcell, load_workcell
from .loading import compile_spec, load_spec

_UNLIMITED = 2 * np.pi


@dataclass(frozen=True, eq=False)
class ArmModel:
    """Addresses and limits of one arm inside the compiled model.

    Attributes:
        arm: which arm.
        joints: joint names (n,).
        joint_ids: (n,) joint ids.
        hinge: (n,) bool, True for hinge joints, False for slide joints.
        qpos_adr, dof_adr: (n,) int addresses in qpos / qvel.
        lower, upper: (n,) joint limits (rad or m).
        home: (n,) home configuration.
        tcp_site: site id of the TCP.
        base_body: body id of the arm base.
        bodies: ids of the base body and every body below it (links, gripper, fingers).
        gripper_qpos_adr: (k,) qpos addresses of the finger joints (may be empty).
        gripper_open, gripper_closed: (k,) finger joint positions of the open / closed gripper.
        T_world_base: (4, 4) base pose.
        reach: upper bound (m) of the TCP distance from the base origin.
    """

    arm: Arm
    joints: tuple[str, ...]
    joint_ids: np.ndarray
    hinge: np.ndarray
    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    home: np.ndarray
    tcp_site: int
    base_body: int
    bodies: frozenset[int]
    gripper_qpos_adr: np.ndarray
    gripper_open: np.ndarray
    gripper_closed: np.ndarray
    T_world_base: np.ndarray
    reach: float

    @property
    def n(self) -> int:
        return len(self.joints)

    def within_limits(self, q: np.ndarray, tol: float = 1e-9) -> bool:
        q = np.asarray(q, float)
        return bool(np.all(q >= self.lower - tol) and np.all(q <= self.upper + tol))

    def random_q(self, rng: np.random.Generator) -> np.ndarray:
        return rng.uniform(self.lower, self.upper)


class RobotModel:
    """A compiled dual-arm model with FK on a private MjData.

    Build it with :meth:`from_workcell`; ``spec`` keeps the uncompiled scene so that a
    :class:`~bidemosyn.robot.collision.CollisionWorld` can add obstacles to a copy.
    """

    def __init__(self, workcell: Workcell, spec: mujoco.MjSpec):
        self.workcell = workcell
        self.spec = spec
        self.model = compile_spec(spec.copy(), workcell.path)
        self.data = mujoco.MjData(self.model)
        self.qpos0 = self.model.qpos0.copy()
        self.arms: dict[Arm, ArmModel] = {a: self._arm(a) for a in ARMS}
        for a in ARMS:
            self.qpos0[self.arms[a].qpos_adr] = self.arms[a].home
        self.arms = {a: self._with_reach(self.arms[a]) for a in ARMS}

    @classmethod
    def from_workcell(cls, workcell: Workcell | str | Path) -> "RobotModel":
        """Load the robot of a workcell (a :class:`Workcell`, a built-in name or a path)."""
        wc = workcell if isinstance(workcell, Workcell) else load_workcell(workcell)
        return cls(wc, load_spec(wc))

    # -- kinematics ---------------------------------------------------------------------
    def set_q(self, arm: Arm, q: np.ndarray, data: mujoco.MjData | None = None) -> None:
        (data or self.data).qpos[self.arms[arm].qpos_adr] = q

    def fk(self, arm: Arm, q: np.ndarray) -> np.ndarray:
        """T_world_tcp (4, 4) of ``arm`` at joint configuration ``q`` (n,)."""
        a = self.arms[Arm(arm)]
        d = self.data
        d.qpos[:] = self.qpos0
        d.qpos[a.qpos_adr] = q
        mujoco.mj_kinematics(self.model, d)
        T = np.eye(4)
        T[:3, :3] = d.site_xmat[a.tcp_site].reshape(3, 3)
        T[:3, 3] = d.site_xpos[a.tcp_site]
        return T

    def tcp_positions(self, arm: Arm, qs: np.ndarray) -> np.ndarray:
        """(M, 3) world TCP positions of ``arm`` at the configurations ``qs`` (M, n): the
        translations of :meth:`fk`, one kinematics pass each and nothing else."""
        a = self.arms[Arm(arm)]
        m, d = self.model, self.data
        d.qpos[:] = self.qpos0
        out = np.empty((len(qs), 3))
        adr = a.qpos_adr
        lo = int(adr[0]) if len(adr) else 0
        qview = d.qpos[lo : lo + len(adr)] if np.array_equal(adr, np.arange(lo, lo + len(adr))) else None
        xpos = d.site_xpos[a.tcp_site]  # a view: the data's buffer, refreshed by each pass
        for i, q in enumerate(np.asarray(qs, float)):
            if qview is not None:
                qview[:] = q
            else:
                d.qpos[adr] = q
            mujoco.mj_kinematics(m, d)
            out[i] = xpos
        return out

    def qpos(self, q: dict[Arm, np.ndarray] | None = None) -> np.ndarray:
        """A full qpos vector: home everywhere except the arms given in ``q``."""
        out = self.qpos0.copy()
        for arm, qa in (q or {}).items():
            out[self.arms[Arm(arm)].qpos_adr] = qa
        return out

    def home(self, arm: Arm) -> np.ndarray:
        return self.arms[Arm(arm)].home.copy()

    # -- construction -------------------------------------------------------------------
    def _arm(self, arm: Arm) -> ArmModel:
        cfg = self.workcell.arms[arm.value]
        m, field = self.model, f"arms.{arm.value}"
        jids = [self._id(mujoco.mjtObj.mjOBJ_JOINT, j, f"{field}.joints") for j in cfg.joints]
        for j, jid in zip(cfg.joints, jids):
            if int(m.jnt_type[jid]) not in (int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)):
                raise InputError(f"joint '{j}' must be a hinge or slide joint", self.workcell.path, f"{field}.joints")
        limited = m.jnt_limited[jids].astype(bool)
        lower = np.where(limited, m.jnt_range[jids, 0], -_UNLIMITED)
        upper = np.where(limited, m.jnt_range[jids, 1], _UNLIMITED)
        home = np.asarray(cfg.home, float)
        if np.any(home < lower - 1e-6) or np.any(home > upper + 1e-6):
            raise InputError(f"home {home.tolist()} is outside the joint limits", self.workcell.path, f"{field}.home")
        tcp = self._id(mujoco.mjtObj.mjOBJ_SITE, cfg.tcp_site, f"{field}.tcp_site")
        chain = ancestors(m, int(m.site_bodyid[tcp]))
        for j, jid in zip(cfg.joints, jids):
            if m.jnt_bodyid[jid] not in chain:
                raise InputError(f"joint '{j}' does not move the TCP '{cfg.tcp_site}'", self.workcell.path, f"{field}.joints")
        base = self._id(mujoco.mjtObj.mjOBJ_BODY, cfg.base_body, f"{field}.base_body")
        gj = [self._id(mujoco.mjtObj.mjOBJ_JOINT, j, f"{field}.gripper_joints") for j in cfg.gripper_joints]
        g_open, g_closed = self._finger_ends(gj, tcp)
        T = np.eye(4)
        d = mujoco.MjData(m)
        mujoco.mj_kinematics(m, d)
        T[:3, :3] = d.xmat[base].reshape(3, 3)
        T[:3, 3] = d.xpos[base]
        return ArmModel(
            arm=arm,
            joints=tuple(cfg.joints),
            joint_ids=np.asarray(jids, int),
            hinge=m.jnt_type[jids] == int(mujoco.mjtJoint.mjJNT_HINGE),
            qpos_adr=m.jnt_qposadr[jids].astype(int),
            dof_adr=m.jnt_dofadr[jids].astype(int),
            lower=lower,
            upper=upper,
            home=home,
            tcp_site=tcp,
            base_body=base,
            bodies=frozenset(subtree(m, base)),
            gripper_qpos_adr=m.jnt_qposadr[gj].astype(int) if gj else np.zeros(0, int),
            gripper_open=g_open,
            gripper_closed=g_closed,
            T_world_base=T,
            reach=0.0,
        )

    def _finger_ends(self, jids: list[int], tcp: int) -> tuple[np.ndarray, np.ndarray]:
        """Finger joint positions (open, closed), each finger joint on its own: the end of
        its range at which the finger's collision geoms lie farther from the TCP is open.
        One joint at a time, because the two fingers' ranges need not share a sign or a
        direction (ALOHA's ViperX fingers: 0.021..0.057 and -0.057..-0.021 m)."""
        m = self.model
        if not jids:
            return np.zeros(0), np.zeros(0)
        lo, hi = m.jnt_range[jids, 0].copy(), m.jnt_range[jids, 1].copy()
        g_open, g_closed = lo.copy(), hi.copy()
        d = mujoco.MjData(m)
        for i, j in enumerate(jids):
            dist = []
            for v in (lo[i], hi[i]):
                d.qpos[:] = m.qpos0
                d.qpos[m.jnt_qposadr[j]] = v
                mujoco.mj_kinematics(m, d)
                dist.append(float(np.linalg.norm(finger_centre(m, d, int(m.jnt_bodyid[j])) - d.site_xpos[tcp])))
            if dist[1] > dist[0]:
                g_open[i], g_closed[i] = hi[i], lo[i]
        return g_open, g_closed

    def _with_reach(self, a: ArmModel) -> ArmModel:
        """A strict reach bound by the triangle inequality: base origin to the first joint
        anchor, anchor to anchor, last anchor to the TCP (plus the stroke of slide joints)."""
        m, d = self.model, mujoco.MjData(self.model)
        d.qpos[:] = self.qpos0
        mujoco.mj_kinematics(m, d)
        pts = [a.T_world_base[:3, 3]] + [d.xanchor[j] for j in a.joint_ids] + [d.site_xpos[a.tcp_site]]
        reach = sum(float(np.linalg.norm(p1 - p0)) for p0, p1 in zip(pts[:-1], pts[1:]))
        reach += float(np.sum(np.where(a.hinge, 0.0, np.maximum(np.abs(a.lower), np.abs(a.upper)))))
        return replace(a, reach=reach + 1e-6)

    def _id(self, kind: mujoco.mjtObj, name: str, field: str) -> int:
        i = mujoco.mj_name2id(self.model, kind, name)
        if i < 0:
            valid = [mujoco.mj_id2name(self.model, kind, k) or "" for k in range(_count(self.model, kind))]
            shown = ", ".join(v for v in valid if v)[:400]
            raise InputError(f"no {kind.name[6:].lower()} named '{name}' in the model; valid: {shown}", self.workcell.path, field)
        return i


def collision_geoms(m: mujoco.MjModel, bodies) -> list[int]:
    """Ids of the geoms of ``bodies`` that take part in collisions (contype or conaffinity set)."""
    body_set = {int(b) for b in bodies}
    return [g for g in range(m.ngeom) if int(m.geom_bodyid[g]) in body_set
            and (m.geom_contype[g] != 0 or m.geom_conaffinity[g] != 0)]


def geom_corners(m: mujoco.MjModel, d: mujoco.MjData, g: int) -> np.ndarray:
    """(8, 3) world corners of geom ``g``'s bounding box (``geom_aabb``, geom frame) after kinematics."""
    return box_corners(m.geom_aabb[g, :3], m.geom_aabb[g, 3:], d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g])


def finger_centre(m: mujoco.MjModel, d: mujoco.MjData, body: int) -> np.ndarray:
    """(3,) world centre of the collision geoms' boxes of ``body`` and its subtree (a finger),
    or the body's origin when it has none."""
    geoms = collision_geoms(m, subtree(m, body))
    if not geoms:
        return d.xpos[body].copy()
    pts = np.concatenate([geom_corners(m, d, g) for g in geoms])
    return (pts.min(axis=0) + pts.max(axis=0)) / 2


def subtree(m: mujoco.MjModel, root: int) -> list[int]:
    """Ids of ``root`` and all its descendant bodies."""
    out = [root]
    for b in range(root + 1, m.nbody):
        if m.body_parentid[b] in out:
            out.append(b)
    return out


def ancestors(m: mujoco.MjModel, body: int) -> set[int]:
    """Ids of ``body`` and every body above it, up to the world."""
    out = {body}
    while body > 0:
        body = int(m.body_parentid[body])
        out.add(body)
    return out


def _count(m: mujoco.MjModel, kind: mujoco.mjtObj) -> int:
    return {
        mujoco.mjtObj.mjOBJ_JOINT: m.njnt,
        mujoco.mjtObj.mjOBJ_BODY: m.nbody,
        mujoco.mjtObj.mjOBJ_SITE: m.nsite,
    }.get(kind, 0)
