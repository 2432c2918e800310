"""The collision world: both arms, grippers, the table and perceived scene objects.

A copy of the robot scene gets one free-floating body per obstacle; their poses are written
into qpos, so attaching a grasped object to a gripper needs no recompilation. Collision
bitmasks (:mod:`.collision_masks`) spare MuJoCo the contacts that are always allowed; every
other contact is filtered by the allowed-contact rules:

* pairs already touching at the home configuration (mounting overlaps) are allowed, and so
  are contacts among the bodies of one gripper (fingers closing on nothing);
* a gripper may touch the object it carries (and any object named in ``allow``);
* a carried object may touch partners named in ``allow`` (insertion), and the table no
  deeper than the workcell's ``validation.place_depth`` (a grasp, a placing keypose): a
  path that carries it through the table is not free.

With an ``arm_clearance`` the two arms count as colliding when a link of one comes closer
than it to any body of the other (a MuJoCo margin on one arm's geoms; the contacts that
margin adds elsewhere are ignored). The two hands (the bodies below each arm's last joint:
wrist flange, gripper, fingers) keep only the contact rule between them: a bimanual
task brings the hands close on purpose (fingers twisting a cap 7.5 mm from the hand that holds
the bottle), where each stands as precisely as its TCP.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import NamedTuple

import mujoco
import numpy as np

from ..demo import ARMS, Arm
from ..errors import UnknownNameError
from .carry import CarryView, carry_view, place_carried, tilt, up_cos
from .collision_masks import assign_masks, geom_table, set_object_masks
from .model import RobotModel, subtree
from .obstacles import Obstacle
from .primitives import add_obstacle_body, write_shape
from .regions import ContactRegions, Region

class CollisionReport(NamedTuple):
    """``free`` is True when no disallowed contact exists; ``pairs`` names the offending
    (body, body) pairs, deepest first; ``depth`` (m) is how far the deepest of them
    penetrates (0 when none does, or for a tilt-limit)."""

    free: bool
    pairs: tuple[tuple[str, str], ...]
    depth: float = 0.0


class CollisionWorld:
    """Collision checks of dual-arm configurations against self, each other and the scene.

    Args:
        robot: the robot model.
        obstacles: scene objects (primitive shapes or hulls).
        allow: extra allowed pairs of names; a name is an obstacle, a body of the model,
            ``table`` (every fixed scene body), ``<arm>_gripper`` (e.g. ``left_gripper``,
            the TCP body and below) or ``<arm>_arm`` (every body of that arm).
        margin: geoms closer than this (m) already count as colliding.
        arm_clearance: metres a link of one arm keeps from any body of the other, hand to
            hand excepted (0: only touching collides); pairs that ``allow`` names are still
            allowed.
    """

    def __init__(
        self,
        robot: RobotModel,
        obstacles: tuple[Obstacle, ...] | list[Obstacle] = (),
        allow: tuple[tuple[str, str], ...] | list[tuple[str, str]] = (),
        margin: float = 0.0,
        arm_clearance: float = 0.0,
    ):
        self.robot = robot
        names = [o.name for o in obstacles]
        if len(set(names)) != len(names):
            raise ValueError(f"obstacle names must be unique, got {names}")
        spec = robot.spec.copy()
        for o in obstacles:
            add_obstacle_body(spec, o.name, o.shape, o.half_size, o.points)
        self.model = m = spec.compile()
        self.data = mujoco.MjData(m)
        self.obstacles = {o.name: o for o in obstacles}
        self._obj_body = {o.name: m.body(f"obstacle_{o.name}").id for o in obstacles}
        self._obj_qadr = {o.name: int(m.jnt_qposadr[m.body_jntadr[b]]) for o, b in zip(obstacles, self._obj_body.values())}
        self._robot_bodies = {a: robot.arms[a].bodies for a in ARMS}
        self._gripper_bodies = {a: frozenset(subtree(m, _hand_root(m, robot.arms[a]))) for a in ARMS}
        robot_all = self._robot_bodies[Arm.LEFT] | self._robot_bodies[Arm.RIGHT]
        assign_masks(m, robot_all, self._gripper_bodies, self._obj_body.values(), margin)
        self._margin = float(margin)
        self._margins_in_effect(self._margin > 0)
        self._obj_geoms: dict[str, np.ndarray] = {}
        for name, b in self._obj_body.items():
            self._obj_geoms[name] = np.flatnonzero(m.geom_bodyid == b)
            o = self.obstacles[name]
            if o.half_size is not None:
                self._write_shape(name, o.shape, o.half_size)
        static = {int(b) for b in m.geom_bodyid} - robot_all - set(self._obj_body.values())
        self._table_bodies = frozenset(static)  # the table and anything else fixed in the scene
        self._allowed_static: set[frozenset[int]] = set()
        for a in ARMS:  # fingers of one gripper may touch each other (a closed, empty grasp)
            gb = sorted(self._gripper_bodies[a])
            self._allowed_static |= {frozenset((b1, b2)) for i, b1 in enumerate(gb) for b2 in gb[i + 1 :]}
        for a, b in allow:
            for ba in self._bodies_of(a):
                for bb in self._bodies_of(b):
                    self._allowed_static.add(frozenset((ba, bb)))
        self._hand_fixed = {a: frozenset(subtree(m, _last_joint_body(m, robot.arms[a]))) for a in ARMS}
        self._n_left = robot.arms[ARMS[0]].n
        self._stack_adr = np.concatenate([robot.arms[a].qpos_adr for a in ARMS])
        self.attached: dict[Arm, tuple[str, np.ndarray] | None] = {a: None for a in ARMS}
        self._tilt_limit: dict[Arm, float | None] = {a: None for a in ARMS}
        self._height_limit: dict[Arm, float | None] = {a: None for a in ARMS}
        self._gripper_q = {a: None for a in ARMS}
        self._regions_now = ContactRegions()
        self._place_depth = float(robot.workcell.validation.place_depth)
        self._table_geoms = np.isin(m.geom_bodyid, sorted(static))  # (ngeom,) the fixed scene's geoms
        self._touch_mat: np.ndarray | None = None  # carried object x table geom pairs, allowed up to place_depth
        self._touch_mats: dict[frozenset[str], np.ndarray] = {}
        self._allowed_now: set[frozenset[int]] = set()  # allow_for_now's pairs
        self._forbidden_now: set[frozenset[int]] = set()  # forbid_for_now's pairs
        self._allowed_mats: dict[frozenset, np.ndarray] = {}  # allowed body pairs -> their geom table
        self.data.qpos[: len(robot.qpos0)] = robot.qpos0
        self._place_obstacles()
        self._refresh_allowed()
        # robot contacts at home are mounting overlaps, never motion collisions
        self._pose({})
        self.hand_reach = {a: self._hand_reach(a) for a in ARMS}
        for i in range(self.data.ncon):
            b1, b2 = (int(m.geom_bodyid[g]) for g in self.data.contact[i].geom)
            if {b1, b2} <= robot_all | self._table_bodies:
                self._allowed_static.add(frozenset((b1, b2)))
        self._refresh_allowed()
        self._set_arm_clearance(float(arm_clearance))

    def _set_arm_clearance(self, clearance: float) -> None:
        """Give the first arm's geoms a margin of ``clearance`` (m) (a pair's margin is the larger
        of its two geoms'): it counts between a link of one arm and a body of the other; the
        other pairs keep their own margins (:meth:`_allowed_rows` ignores the contacts the
        clearance adds to them)."""
        m = self.model
        self.arm_clearance = clearance
        self._base_margin = m.geom_margin.copy()  # (ngeom,) m: the margins without the arm clearance
        self._arm_pairs: np.ndarray | None = None
        if clearance <= 0:
            return
        first, second = (np.isin(m.geom_bodyid, sorted(self._robot_bodies[a])) for a in ARMS)
        hands = [np.isin(m.geom_bodyid, sorted(self._hand_fixed[a])) for a in ARMS]  # below the last joint
        pairs = first[:, None] & second[None, :] & ~(hands[0][:, None] & hands[1][None, :])
        self._arm_pairs = pairs | pairs.T
        m.geom_margin[first] = np.maximum(m.geom_margin[first], clearance)
        self._margins_in_effect(True)

    # -- state -------------------------------------------------------------------------------
    def attach(self, arm: Arm, name: str, T_tcp_obj: np.ndarray) -> None:
        """Carry obstacle ``name`` with ``arm``'s gripper at ``T_tcp_obj`` (4, 4), the object
        pose in the TCP frame (the grasp)."""
        if name not in self.obstacles:
            raise UnknownNameError("obstacle", name, self.obstacles)
        T = np.asarray(T_tcp_obj, float)
        if T.shape != (4, 4):
            raise ValueError(f"T_tcp_obj must be (4, 4), got {T.shape}")
        self.attached[Arm(arm)] = (name, T)
        self._refresh_allowed()

    def detach(self, arm: Arm, T_world_obj: np.ndarray | None = None) -> None:
        """Release what ``arm`` carries; it rests at ``T_world_obj`` (4, 4) (default: where
        the last checked configuration put it)."""
        arm = Arm(arm)
        held = self.attached[arm]
        if held is not None:
            if T_world_obj is None:
                adr = self._obj_qadr[held[0]]
                T_world_obj = np.eye(4)
                mat = np.zeros(9)
                mujoco.mju_quat2Mat(mat, self.data.qpos[adr + 3 : adr + 7])
                T_world_obj[:3, :3], T_world_obj[:3, 3] = mat.reshape(3, 3), self.data.qpos[adr : adr + 3]
            o = self.obstacles[held[0]]
            self.obstacles[held[0]] = Obstacle(o.name, np.asarray(T_world_obj, float), o.half_size, o.points, o.shape)
        self.attached[arm] = None
        self._refresh_allowed()
        self._place_obstacles()

    def set_object(self, name: str, T_world_obj: np.ndarray, shape: str, half_size) -> None:
        """Move, reshape and resize primitive obstacle ``name``: ``shape`` one of
        :data:`~.obstacles.SHAPES` inside the box of half extents ``half_size`` (3,) (m,
        object frame), without recompiling the model: one world serves many scenes with the
        same objects."""
        o = self.obstacles.get(name)
        if o is None or o.half_size is None:
            valid = [n for n, ob in self.obstacles.items() if ob.half_size is not None]
            raise UnknownNameError("primitive obstacle", name, valid)
        ob = Obstacle.box(name, T_world_obj, half_size, shape)  # validates shape and size
        self._write_shape(name, ob.shape, ob.half_size)
        self.obstacles[name] = ob
        self._place_obstacles()

    def set_box(self, name: str, T_world_obj: np.ndarray, half_size) -> None:
        """:meth:`set_object` with a box of half extents ``half_size`` (3,) (m)."""
        self.set_object(name, T_world_obj, "box", half_size)

    def set_clearance(self, clearance: float) -> None:
        """Obstacles count as touched within ``clearance`` (m) of their shapes (0: only on
        contact), until the next call: a planned detour keeps that far from them."""
        for g in self._obj_geoms.values():
            self.model.geom_margin[g] = clearance
            self._base_margin[g] = clearance
        self._margins_in_effect(clearance > 0 or self._margin > 0 or self.arm_clearance > 0)

    def _margins_in_effect(self, on: bool) -> None:
        """MuJoCo's midphase prunes geom pairs with bounding volumes built at compile time,
        without margins set later on the model: a pair within its margin but not touching is
        then never tested. While a margin is in effect the midphase is off, so it counts."""
        flag = int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)
        opt = self.model.opt
        opt.disableflags = (opt.disableflags | flag) if on else (opt.disableflags & ~flag)

    def set_gripper(self, arm: Arm, closed: float) -> None:
        """Finger positions used by the checks: 0 open, 1 closed (linear in between)."""
        a = self.robot.arms[Arm(arm)]
        if len(a.gripper_qpos_adr):
            gq = a.gripper_open + float(closed) * (a.gripper_closed - a.gripper_open)
            self._gripper_q[Arm(arm)] = gq
            self.data.qpos[a.gripper_qpos_adr] = gq

    # -- queries -----------------------------------------------------------------------------
    def limit_tilt(self, arm: Arm, max_tilt: float | None) -> None:
        """While ``arm`` carries an object, configurations that tilt the object's z axis more
        than ``max_tilt`` (rad) from world up are not free (a carried container must not
        spill on a planned detour); ``None`` lifts the limit."""
        self._tilt_limit[Arm(arm)] = None if max_tilt is None else float(max_tilt)
        self._tilt_checks = self._limited_tilts()

    def limit_height(self, arm: Arm, min_z: float | None) -> None:
        """While ``arm`` carries an object, configurations that put the lowest corner of the
        object's box below world height ``min_z`` (m) are not free (a planned detour that
        must not lower a hovering object onto the table); ``None`` lifts the limit."""
        self._height_limit[Arm(arm)] = None if min_z is None else float(min_z)
        self._height_checks = self._limited_heights()

    def _limited_heights(self) -> list[tuple[Arm, np.ndarray, np.ndarray, np.ndarray, float]]:
        """(arm, views of its carried object's qpos position and quaternion, its box's half
        sizes (3,), the lowest height allowed) per carried object with a :meth:`limit_height`."""
        out = []
        for c in self._carry:
            lim, held = self._height_limit[c.arm], self.attached[c.arm]
            if lim is not None and held is not None:
                out.append((c.arm, c.qpos_pos, c.qpos_quat, np.asarray(self.obstacles[held[0]].half_size, float), lim))
        return out

    def carried_tilt(self, q: dict[Arm, np.ndarray]) -> dict[Arm, float]:
        """{arm: angle (rad) between its carried object's z axis and world up} at ``q``,
        for the arms that carry an object (kinematics only: no contacts are computed)."""
        if not self._carry:
            return {}
        self._write_q(q)
        self._place_carried()
        return {c.arm: tilt(c.qpos_quat) for c in self._carry}

    def is_free(self, q: dict[Arm, np.ndarray]) -> bool:
        """True when the arms at ``q`` ({arm: (n,)}, others at home) touch nothing forbidden
        and no carried object tilts beyond its :meth:`limit_tilt` or reaches below its
        :meth:`limit_height`."""
        self._pose(q)
        return self._limits_allowed() and self._contacts_allowed()

    def _tilted(self) -> Iterator[Arm]:
        """The arms whose carried object tilts beyond its :meth:`limit_tilt` at the last pose
        (a generator: :meth:`_limits_allowed` stops at the first)."""
        return (a for a, quat, cos_lim in self._tilt_checks if up_cos(quat) < cos_lim)

    def _over_tilt(self) -> list[Arm]:
        """The arms whose carried object tilts beyond its :meth:`limit_tilt` at the last pose."""
        return list(self._tilted())

    def _below_height(self) -> list[Arm]:
        """The arms whose carried object's box reaches below its :meth:`limit_height` at the last pose."""
        out = []
        for a, pos, quat, half, lim in self._height_checks:
            w, x, y, z = (float(v) for v in quat)
            reach = abs(2 * (x * z - w * y)) * half[0] + abs(2 * (y * z + w * x)) * half[1] \
                + abs(1 - 2 * (x * x + y * y)) * half[2]  # the box's extent below its centre
            if float(pos[2]) - reach < lim:
                out.append(a)
        return out

    def _over_limits(self) -> list[Arm]:
        """The arms whose carried object is beyond its tilt or height limit at the last pose."""
        return self._over_tilt() + self._below_height()

    def _limits_allowed(self) -> bool:
        if next(self._tilted(), None) is not None:
            return False
        return not self._height_checks or not self._below_height()

    def _limited_tilts(self) -> list[tuple[Arm, np.ndarray, float]]:
        """(arm, view of its carried object's qpos quaternion, cosine of the tilt limit) per
        carried object with a :meth:`limit_tilt` below half a turn: what
        :meth:`_limits_allowed` tests per check (a tilt beyond the limit has a smaller cosine)."""
        return [(c.arm, c.qpos_quat, math.cos(lim)) for c in self._carry
                if (lim := self._tilt_limit[c.arm]) is not None and lim < math.pi]

    def is_free_stacked(self, x: np.ndarray) -> bool:
        """:meth:`is_free` for a stacked ``[q_left, q_right]`` vector (the fast path of
        path validation and planning: one qpos write, kinematics, collision)."""
        self.data.qpos[self._stack_adr] = x
        if self._carry:  # the carry limits first: they need no contacts (without a carry there are none)
            self._place_carried()
            if not self._limits_allowed():
                return False
        self._contacts()
        return self._contacts_allowed()

    def _contacts_allowed(self) -> bool:
        n = self.data.ncon
        if n == 0:
            return True
        ok = self._allowed_rows(n)
        if ok.all():
            return True
        regions = self._regions_now
        return bool(regions) and all(regions.allows(self.model, self.data, int(i)) for i in np.flatnonzero(~ok))

    def _allowed_rows(self, n: int) -> np.ndarray:
        """(n,) bool: the last check's first ``n`` contacts that the allowed pairs' table
        allows, or that are a carried object's touch of the table no deeper than
        ``place_depth`` (contact regions not consulted)."""
        g = self.data.contact.geom[:n]
        ok = self._allowed_mat[g[:, 0], g[:, 1]]
        if self._arm_pairs is not None and not ok.all():  # a contact of the arm clearance's margin alone
            base = np.maximum(self._base_margin[g[:, 0]], self._base_margin[g[:, 1]])
            ok |= ~self._arm_pairs[g[:, 0], g[:, 1]] & (self.data.contact.dist[:n] >= base)
        if self._touch_mat is not None and not ok.all():
            ok |= self._touch_mat[g[:, 0], g[:, 1]] & (self.data.contact.dist[:n] >= -self._place_depth)
        return ok

    def check(self, q: dict[Arm, np.ndarray]) -> CollisionReport:
        """Like :meth:`is_free`, naming the colliding body pairs."""
        self._pose(q)
        bad = []
        for i in self._forbidden_contacts():
            c = self.data.contact[i]
            bad.append((c.dist, (self._label(c.geom[0]), self._label(c.geom[1]))))
        bad.sort()
        bad += [(0.0, (self.attached[a][0], "tilt-limit")) for a in self._over_tilt()]  # no contact to name
        bad += [(0.0, (self.attached[a][0], "height-limit")) for a in self._below_height()]
        pairs = tuple(dict.fromkeys(p for _, p in bad))
        return CollisionReport(not pairs, pairs, max(0.0, -float(bad[0][0])) if bad else 0.0)

    def touches(self, q: dict[Arm, np.ndarray], prefix: str) -> bool:
        """True when a pair that :meth:`check` would name at ``q`` has a name starting with
        ``prefix`` (e.g. ``left_``: a contact of the left arm), without naming them all."""
        self._pose(q)
        for i in self._forbidden_contacts():
            g = self.data.contact.geom[i]
            if self._label(int(g[0])).startswith(prefix) or self._label(int(g[1])).startswith(prefix):
                return True
        return any(self.attached[a][0].startswith(prefix) for a in self._over_limits())

    def _hand_reach(self, arm: Arm) -> float:
        """Metres from ``arm``'s TCP to the farthest point of its hand's geoms (bounding spheres)."""
        m, d = self.model, self.data
        tcp = d.site_xpos[self.robot.arms[arm].tcp_site]
        g = np.flatnonzero(np.isin(m.geom_bodyid, sorted(self._hand_fixed[arm])))
        if len(g) == 0:
            return 0.0
        return float(np.max(np.linalg.norm(d.geom_xpos[g] - tcp, axis=1) + m.geom_rbound[g]))

    def ik_margin(self, arm: Arm, pos_tol: float, rot_tol: float) -> float:
        """Metres: how far a point of ``arm``'s hand may move between two IK solutions of one
        TCP pose, each within ``pos_tol`` (m) and ``rot_tol`` (rad): ``pos_tol`` plus
        ``rot_tol`` x :attr:`hand_reach` (the margin of :meth:`hand_bound`)."""
        return float(pos_tol) + float(rot_tol) * self.hand_reach[Arm(arm)]

    def hand_bound(self, q: dict[Arm, np.ndarray], arm: Arm, margin: float) -> bool:
        """True when ``arm`` at ``q`` touches something forbidden and every such contact pairs
        a body fixed to its hand (the bodies below its last joint, and what it carries) with
        one its joints do not move (the table, an object, the other arm), each more than
        ``margin`` (m) deep: any other IK solution of the same TCP pose, to within
        ``margin`` of every hand point (IK position tolerance + rotation tolerance x
        :attr:`hand_reach`), keeps them (a finger in the table), so no search of
        another IK branch can free this pose."""
        arm = Arm(arm)
        self._pose(q)
        if any(a == arm for a in self._over_limits()):
            return False
        m, d = self.model, self.data
        hand = set(self._hand_fixed[arm])
        if self.attached[arm] is not None:
            hand.add(self._obj_body[self.attached[arm][0]])
        links = self._robot_bodies[arm] - hand  # what the arm's joints move relative to its hand
        found = False
        for i in self._forbidden_contacts():
            b1, b2 = (int(m.geom_bodyid[g]) for g in d.contact.geom[i])
            if b1 in links or b2 in links:
                return False  # a link: another branch may move it clear
            if b1 in hand or b2 in hand:
                if d.contact.dist[i] > -margin:
                    return False
                found = True
        return found

    # -- internals ---------------------------------------------------------------------------
    def _forbidden_contacts(self) -> list[int]:
        """Indices of the last check's contacts that no rule allows (neither the allowed
        pairs' table nor a contact region): what :meth:`check` names, in contact order.
        :meth:`_contacts_allowed` is the same test, stopping at the first."""
        m, d = self.model, self.data
        n = d.ncon
        if n == 0:
            return []
        return [int(i) for i in np.flatnonzero(~self._allowed_rows(n)) if not self._regions_now.allows(m, d, int(i))]

    def _collide(self) -> None:
        """Kinematics (carried objects placed with their grippers) and contacts at the qpos."""
        if self._carry:
            self._place_carried()
        self._contacts()

    def _place_carried(self) -> None:
        """Kinematics at the qpos, and each carried object's qpos set to follow its gripper."""
        mujoco.mj_kinematics(self.model, self.data)
        place_carried(self._carry)

    def _contacts(self) -> None:
        """Kinematics (with the carried objects where they were placed) and the contacts."""
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_collision(self.model, self.data)

    def _write_q(self, q: dict[Arm, np.ndarray]) -> None:
        """The arms' joints ``q`` (others at home) and the grippers' set openings into qpos."""
        d = self.data
        for a in ARMS:
            arm = self.robot.arms[a]
            d.qpos[arm.qpos_adr] = q[a] if a in q else arm.home
            gq = self._gripper_q[a]
            if gq is not None:
                d.qpos[arm.gripper_qpos_adr] = gq

    def _pose(self, q: dict[Arm, np.ndarray]) -> None:
        self._write_q(q)
        self._collide()

    def _carry_views(self) -> list[CarryView]:
        """The :class:`~.carry.CarryView` of each carried object, made once per attachment change."""
        return [carry_view(self.model, self.data, a, self.robot.arms[a].tcp_site, self._obj_qadr[held[0]], held[1])
                for a, held in self.attached.items() if held is not None]

    def _carried_table_pairs(self, carried: frozenset[str]) -> np.ndarray | None:
        """(ngeom, ngeom) bool, read-only: the geom pairs of a ``carried`` object and the
        table, whose contacts count up to ``place_depth``; None when nothing is carried."""
        if not carried:
            return None
        mat = self._touch_mats.get(carried)
        if mat is None:
            c = np.zeros(self.model.ngeom, bool)
            for name in carried:
                c[self._obj_geoms[name]] = True
            t = self._table_geoms
            mat = self._touch_mats[carried] = (c[:, None] & t[None, :]) | (t[:, None] & c[None, :])
            mat.flags.writeable = False
        return mat

    def _write_shape(self, name: str, shape: str, half_size) -> None:
        write_shape(self.model, self._obj_geoms[name], self._obj_body[name], shape, half_size)

    def _label(self, geom: int) -> str:
        """Body name of a geom; for static geoms (table, floor) the geom's own name."""
        m = self.model
        b = int(m.geom_bodyid[geom])
        if b == 0 or b in self._table_bodies:
            return m.geom(geom).name or m.body(b).name
        name = m.body(b).name
        return name[len("obstacle_") :] if b in self._obj_body.values() else name

    def _write_pose(self, name: str, T: np.ndarray) -> None:
        adr = self._obj_qadr[name]
        self.data.qpos[adr : adr + 3] = T[:3, 3]
        mujoco.mju_mat2Quat(self.data.qpos[adr + 3 : adr + 7], np.ascontiguousarray(T[:3, :3]).ravel())

    def _place_obstacles(self) -> None:
        carried = {h[0] for h in self.attached.values() if h is not None}
        for name, o in self.obstacles.items():
            if name not in carried:
                self._write_pose(name, o.T_world_obj)

    def _bodies_of(self, name: str) -> frozenset[int]:
        for a in ARMS:
            if name == f"{a.value}_gripper":
                return self._gripper_bodies[a]
            if name == f"{a.value}_arm":
                return self._robot_bodies[a]
        if name in self._obj_body:
            return frozenset({self._obj_body[name]})
        if name == "table":
            return self._table_bodies
        b = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_BODY, name)
        if b < 0:
            valid = list(self.obstacles) + [f"{a.value}_{k}" for a in ARMS for k in ("arm", "gripper")] + ["table", "<any body name>"]
            raise UnknownNameError("collision name", name, valid)
        return frozenset({b})

    def allow_for_now(self, pairs: tuple[tuple[str, str], ...] | list[tuple[str, str]] = (),
                      regions: tuple[tuple[str, str, Region], ...] | list[tuple[str, str, Region]] = ()) -> None:
        """Extra allowed contacts until the next call (e.g. for one insertion segment);
        names as in the constructor's ``allow``; ``regions``: (name, name, region) pairs
        allowed to touch only at contact points inside the region (world frame, e.g. the
        gap of the gripper about to close on an object). An empty call clears them."""
        self._regions_now = ContactRegions()
        for a, b, region in regions:
            self._regions_now.add(self._bodies_of(a), self._bodies_of(b), region)
        extra: set[frozenset[int]] = set()
        for a, b in pairs:
            for ba in self._bodies_of(a):
                for bb in self._bodies_of(b):
                    extra.add(frozenset((ba, bb)))
        if extra != self._allowed_now:
            self._allowed_now = extra
            self._refresh_allowed()

    def forbid_for_now(self, pairs: tuple[tuple[str, str], ...] | list[tuple[str, str]] = ()) -> None:
        """Contacts forbidden until the next call although a constructor rule allows them
        (e.g. two task objects on a planned detour); names as in ``allow``. An empty call
        clears them (a carried object's contacts with its gripper and the table stay allowed)."""
        out = {frozenset((ba, bb)) for a, b in pairs for ba in self._bodies_of(a) for bb in self._bodies_of(b)}
        if out != self._forbidden_now:
            self._forbidden_now = out
            self._refresh_allowed()

    def _refresh_allowed(self) -> None:
        """Masks, allowed pairs and their geom table, carry views and tilt checks after a
        change of the attachments or of the contact rules."""
        allowed = (self._allowed_static | self._allowed_now) - self._forbidden_now
        set_object_masks(self.model, self._obj_geoms, {a: h[0] if h else None for a, h in self.attached.items()})
        for a, held in self.attached.items():
            if held is not None:
                allowed |= {frozenset((self._obj_body[held[0]], b)) for b in self._gripper_bodies[a]}
        self._touch_mat = self._carried_table_pairs(frozenset(h[0] for h in self.attached.values() if h is not None))
        key = frozenset(allowed)
        mat = self._allowed_mats.get(key)
        if mat is None:  # a validation meets the same few contact rules again and again
            if len(self._allowed_mats) >= 64:
                self._allowed_mats.clear()
            mat = self._allowed_mats[key] = geom_table(self.model, allowed)
        self._allowed_mat = mat
        self._carry = self._carry_views()
        self._tilt_checks = self._limited_tilts()
        self._height_checks = self._limited_heights()


def _last_joint_body(m: mujoco.MjModel, arm) -> int:
    """The body of ``arm``'s last joint on the way from its base to its TCP: the bodies
    below it keep their pose relative to the TCP whatever the arm's joints."""
    joint_bodies = {int(m.jnt_bodyid[j]) for j in arm.joint_ids}
    b = int(m.site_bodyid[arm.tcp_site])
    while b != 0 and b not in joint_bodies:
        b = int(m.body_parentid[b])
    return b


def _hand_root(m: mujoco.MjModel, arm) -> int:
    """The body whose subtree is ``arm``'s gripper: the TCP's body, or the nearest body above
    it that also carries the fingers (the Panda's TCP link is a leaf beside its fingers, so
    its closed fingers would not count as the gripper holding an object)."""
    root = int(m.site_bodyid[arm.tcp_site])
    adr = set(arm.gripper_qpos_adr.tolist())
    fingers = {int(m.jnt_bodyid[j]) for j in range(m.njnt) if int(m.jnt_qposadr[j]) in adr}
    while root > 0 and not fingers <= set(subtree(m, root)):
        root = int(m.body_parentid[root])
    return root
