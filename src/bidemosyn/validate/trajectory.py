"""Collision-aware validation of an adapted keypose sequence (section IV-C.1).

IK for every keypose of both arms (nearest to the previous solution, so the motion stays
continuous, or on the demo's branch where the demo has joints:
:func:`.branches.follow_demo`), then every keypose-to-keypose segment in a collision world
holding the arms, the grippers, the table, the perceived objects as oriented boxes and the
other objects on the table as obstacles nothing may touch (one world per worker,
its boxes moved and resized for every capture, so nothing is recompiled). Grasped objects ride
with their gripper between a close and the next open; a gripper may touch the objects its
arm acts on only while it grasps them (from the last approach to the retreat after the
release; while it is open there, only in its fingers' gap: :mod:`.grasp_window`), and the
task objects may touch each other (insertion, pouring).
"""

from __future__ import annotations

from collections.abc import Collection, Mapping, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from ..align.contact import insertion_arm
from ..deconstruct import WORLD, Deconstruction
from ..demo import ARMS, Arm, ArmState, Keypose
from ..geometry import T_inv, make_T
from ..robot.collision import CollisionWorld
from ..robot.ik import BRANCH_SEEDS, IKConfig, IKSolver, other_solutions
from ..robot.ik_cache import CachedIK
from ..robot.obstacles import Obstacle
from ..robot.path import check_resolution, first_invalid, interpolate
from ..robot.plan import PlannerConfig
from ..robot.regions import gripper_gap, gripper_size
from ..robot.validate import TrajectoryValidator
from .branches import BRANCH_ALTERNATIVES, SAME_BRANCH, approach_stays, branch_around, follow_demo, stands_still, tcp_straight, unturned
from .detour import before_plan, limit_carried_tilts, pours, returns_to_table
from .grasp_window import grasp_contacts

if TYPE_CHECKING:
    from ..perception.collision_shape import CollisionShape

JOINT_SPEED = 1.0  # rad/s: timing of the dense trajectory (joint space; it times the output, never rejects)
PLAN_CHECKS = 6000  # validity checks per blocked segment: a load-independent, repeatable budget
PLAN_TIMEOUT = 5.0  # s: only a guard; the check budget ends planning first
DENSE_DT = 0.05  # s


class Validated(NamedTuple):
    """``keyposes`` carry their IK joints; ``dense`` (T, 2n) joints and ``dense_gripper``
    (T, 2) commands at ``DENSE_DT``; ``planned`` counts segments re-planned by RRT-Connect.
    On failure ``stage`` and ``reason`` say why and ``detail`` adds context; ``keypose``
    (index, -1 for a motion between two) and ``arm`` (``left``, ``right`` or "") say where,
    and ``measured`` gives the measured value against the threshold that rejected it."""

    ok: bool
    keyposes: list[Keypose]
    dense: np.ndarray
    dense_gripper: np.ndarray
    planned: int
    stage: str
    reason: str
    detail: str
    keypose: int = -1
    arm: str = ""
    measured: str = ""


class KeyposeIK(NamedTuple):
    """IK of a keypose sequence for both arms (:meth:`TrajectoryChecker.solve_ik`): ``joints``
    per keypose {arm: (n,)}, or None when a keypose has no solution; then ``reason`` (the
    solver's) and ``detail`` (which arm at which keypose) say why, ``keypose`` and ``arm``
    say where and ``measured`` is the solver's measured value against its threshold."""

    joints: list[dict[str, np.ndarray]] | None
    reason: str = ""
    detail: str = ""
    keypose: int = -1
    arm: str = ""
    measured: str = ""

    @property
    def ok(self) -> bool:
        return self.joints is not None


def acted_objects(deco: Deconstruction) -> dict[str, set[str]]:
    """Per arm, the objects it may touch: those its motions are anchored to and, after a
    handover, those the other arm acted on."""
    out: dict[str, set[str]] = {"left": set(), "right": set()}
    handover = set()
    for t in deco.transitions:
        for arm, lab in t.arms.items():
            if lab.anchor != WORLD:
                out[arm].add(lab.anchor)
            if lab.rule == "handover":
                handover.add(arm)
    for arm in handover:
        out[arm] |= out["right" if arm == "left" else "left"]
    return out


class TrajectoryChecker:
    """Reusable checker for one robot (one per worker process).

    ``seed``: the run's seed, the planner's base seed (ignored when ``planner_config`` is
    given); each re-planned segment's path then depends only on it and the segment's ends,
    whichever worker validates the capture and whatever it validated before."""

    def __init__(self, robot, ik_config=None, planner_config=None, seed: int = 0):
        self.robot = robot
        ik_config = ik_config or IKConfig(n_seeds=8)
        self.ik = CachedIK(IKSolver(robot, ik_config))  # alignments share keyposes
        # the demo's branch: one descent from the demo's own joints (follow_demo)
        self.demo_ik = CachedIK(IKSolver(robot, replace(ik_config, n_seeds=1)))
        self.branch_ik = IKSolver(robot, IKConfig(n_seeds=BRANCH_SEEDS))  # collision-free branches
        self.planner = planner_config or PlannerConfig(timeout=PLAN_TIMEOUT, max_checks=PLAN_CHECKS, seed=seed,
                                                       resolution=check_resolution(robot))
        self.gaps = _gaps(robot)
        self._worlds: dict[tuple, tuple] = {}

    def _world(self, names: tuple[str, ...], allow: tuple[tuple[str, str], ...]):
        """The collision world and validator for these objects and contact rules (cached)."""
        key = (names, allow)
        if key not in self._worlds:
            far = [Obstacle.box(n, make_T(p=[0, 0, -10.0 - i]), [0.01] * 3) for i, n in enumerate(names)]
            world = CollisionWorld(self.robot, far, allow=list(allow),
                                   arm_clearance=self.robot.workcell.validation.arm_clearance)
            self._worlds[key] = (world, TrajectoryValidator(world, self.planner))
        return self._worlds[key]

    def solve_ik(self, keyposes: list[Keypose], q_start: Mapping[str, np.ndarray] | None = None,
                 demo: Sequence[Keypose] | None = None) -> KeyposeIK:
        """Joints per keypose {arm: (n,)}, each nearest to the previous solution, or why not.

        ``demo``: the demo's own keyposes, one per keypose of ``keyposes``; where they carry
        joints, each keypose keeps the demo's IK branch (:func:`~.branches.follow_demo`)."""
        prev = {a.value: (np.asarray(q_start[a.value]) if q_start else self.robot.home(a)) for a in ARMS}
        demo_joints = _demo_joints(self.robot, demo, len(keyposes))
        out = []
        for k, kp in enumerate(keyposes):
            qs = {}
            for a in ARMS:
                res = self.ik.solve(a, kp.arm(a).T_world_tcp, q_ref=prev[a.value])
                if demo_joints is not None and not (res.success and stands_still(keyposes, k, a)):
                    # (an arm at rest keeps its solution: another one is a motion the demo never made)
                    res = follow_demo(self.demo_ik, a, kp.arm(a).T_world_tcp, res, prev[a.value],
                                      demo_joints[k - 1][a.value] if k > 0 else None, demo_joints[k][a.value])
                res = unturned(self.robot, self.ik.solver.config, a, kp.arm(a).T_world_tcp, res, prev[a.value])
                if not res.success:
                    return KeyposeIK(None, res.reason,
                                     f"{a.value} arm at keypose {k}: {res.reason} (pos err {res.pos_error:.4f} m)",
                                     k, a.value, res.detail)
                qs[a.value] = res.q
            prev = qs
            out.append(qs)
        return KeyposeIK(out)

    def check(
        self,
        keyposes: list[Keypose],
        deco: Deconstruction,
        objects: Mapping[str, CollisionShape | tuple[np.ndarray, np.ndarray]],
        q_start: Mapping[str, np.ndarray] | None = None,
        demo: Sequence[Keypose] | None = None,
        obstacles: Mapping[str, tuple[np.ndarray, np.ndarray]] | None = None,
        keep_level: Collection[str] | None = None,
    ) -> Validated:
        """Validate ``keyposes``; ``objects`` maps name -> :class:`~bidemosyn.perception.collision_shape.CollisionShape`
        (``CollisionBoxes.shapes``), or a plain (T_world_obj (4, 4), box size (3,) metres) for a box.
        ``demo``: the demo keyposes they were adapted from (their joints keep the demo's IK
        branch, :meth:`solve_ik`). ``obstacles``: name -> (T_world_obj (4, 4), box size (3,)
        metres) of the other objects on the table, which nothing may touch and nothing grasps.
        ``keep_level``: the objects whose tilt every motion bounds while they are carried
        (:func:`~bidemosyn.validate.detour.limit_carried_tilts`: a container that rests
        upright spills; a lying marker may roll on the way); None: every carried object."""
        ik = self.solve_ik(keyposes, q_start, demo)
        if not ik.ok:
            return _fail(keyposes, "ik", ik.reason, ik.detail, ik.keypose, ik.arm, ik.measured)
        return self._check(keyposes, deco, objects, q_start, obstacles, ik.joints, earlier=True, keep_level=keep_level)

    def _check(self, keyposes, deco, objects, q_start, obstacles, joints, earlier: bool,
               keep_level: Collection[str] | None = None) -> Validated:
        """:meth:`check` with the keyposes' joints solved; with ``earlier``, a keypose whose
        colliding branch no other branch of its own frees may restart the check once from an
        earlier branch switch (:meth:`_earlier_branch`)."""
        names = tuple(sorted(objects))
        acted = {arm: sorted(o for o in objs if o in objects) for arm, objs in acted_objects(deco).items()}
        allow = [(a, b) for i, a in enumerate(names) for b in names[i + 1 :]]
        clutter = obstacles or {}
        world, validator = self._world(names + tuple(sorted(clutter)), tuple(allow))
        for a in ARMS:
            world.detach(a)
        for n, (T, size, *shape) in (dict(objects) | dict(clutter)).items():  # shape: a collision shape, default box
            world.set_object(n, T, shape[0] if shape else "box", np.maximum(np.asarray(size, float) / 2, 0.002))
        space = validator.space
        held: dict[str, str | None] = {"left": None, "right": None}
        pose = {n: v[0] for n, v in objects.items()}
        paths, grips, planned = [], [], 0
        for k in range(len(keyposes) - 1):
            for a in ARMS:
                world.set_gripper(a, min(keyposes[k].arm(a).gripper, keyposes[k + 1].arm(a).gripper))
            insert = _insertion_contacts(deco, k, held)
            grasp = grasp_contacts(keyposes, k, acted, self.gaps, held=held)
            world.allow_for_now(grasp.pairs + insert, grasp.regions)
            for a in ARMS:
                world.limit_tilt(a, None)
            x0 = space.join({a: joints[k][a.value] for a in ARMS})
            if k == 0 and not validator.valid(x0):  # another IK branch may be free
                x0 = _or(self._free_branch(keyposes, joints, 0, validator, q_start), x0)
            if k == 0 and validator.valid(x0) and (hit := self._first_move_collision(x0, validator, q_start)):
                # the robot moves straight from its start joints: another IK branch may free that move
                x0b = self._first_move_branch(keyposes, joints, validator, q_start)
                if x0b is None:
                    return _fail(keyposes, "collision", "first-move", f"start -> keypose 0: {'-'.join(hit)}",
                                 0, _arm_of([hit]), "the straight joint move from the start joints collides "
                                 "on every IK branch of keypose 0 that keeps the approach")
                x0 = x0b
            # after keypose 0's branch choice, which re-solves the later keyposes from it
            x1 = space.join({a: joints[k + 1][a.value] for a in ARMS})
            if not validator.valid(x1):
                x1 = _or(self._free_branch(keyposes, joints, k + 1, validator, joints[k]), x1)
            if earlier and not validator.valid(x1) and (moved := self._earlier_branch(keyposes, joints, k + 1, validator,
                                                                                      q_start)) is not None:
                return self._check(keyposes, deco, objects, q_start, obstacles, moved, earlier=False,
                                   keep_level=keep_level)
            # the grasp contacts of the motion itself: only where the TCP moves straight
            grasp = grasp_contacts(keyposes, k, acted, self.gaps, lambda a: tcp_straight(
                self.robot, a, joints[k][a.value], joints[k + 1][a.value]), held)
            world.allow_for_now(grasp.pairs + insert, grasp.regions)
            limit_carried_tilts(world, space, x0, x1, keep_level)
            seg = validator.segment(x0, x1, before_plan=lambda states: before_plan(validator, allow, states))
            world.forbid_for_now()
            for a in ARMS:
                world.limit_height(a, None)
            world.set_clearance(0.0)
            if seg.free and seg.planned and returns_to_table(validator, seg.path):
                seg = seg._replace(free=False, reason="detour-returns-to-table")
            if seg.free and seg.planned and pours(world, space, x0, x1, keep_level):
                seg = seg._replace(free=False, reason="detour-while-pouring")
            if not seg.free and seg.planned and (x1b := branch_around(self, keyposes, joints, k, validator)) is not None:
                seg = seg._replace(free=True, path=np.stack([x0, x1b]), planned=False, reason="ok")  # no plan: a branch goes straight
            if not seg.free:
                stage = "plan" if seg.planned else "collision"
                pairs = ", ".join("-".join(p) for p in seg.pairs[:2])
                return _fail(keyposes, stage, seg.reason, f"segment {k}->{k + 1}: {pairs}",
                             k + seg.end if seg.end >= 0 else -1, _arm_of(seg.pairs), self._measured(seg))
            planned += int(seg.planned)
            paths.append(seg.path if not paths else seg.path[1:])
            grips.append([[keyposes[k + 1].arm(a).gripper for a in ARMS]] * (len(seg.path) - (0 if k == 0 else 1)))
            self._update_attachments(world, keyposes, k + 1, deco, held, pose)
        waypoints = np.concatenate(paths)
        dense, dense_grip = _retime(waypoints, np.concatenate(grips))
        with_joints = [
            Keypose(kp.t, *(ArmState(kp.arm(a).T_world_tcp, kp.arm(a).gripper, joints[i][a.value]) for a in ARMS))
            for i, kp in enumerate(keyposes)
        ]
        return Validated(True, with_joints, dense, dense_grip, planned, "", "", "")

    def _first_move_collision(self, x0: np.ndarray, validator, q_start) -> tuple[str, str] | None:
        """The first colliding pair on the straight joint move from the start joints
        (``q_start``, default home) to the stacked keypose-0 configuration ``x0``, which the
        robot makes before the episode's path begins; None when the move is free."""
        path = interpolate(validator.space.join(self._start_joints(q_start)), x0, validator.planner.resolution)
        i = first_invalid(path, validator.valid)
        if i < 0:
            return None
        rep = validator.world.check(validator.space.split(path[i]))
        return rep.pairs[0] if rep.pairs else ("tilt-limit", "")

    def _start_joints(self, q_start: Mapping[str, np.ndarray] | None) -> dict[Arm, np.ndarray]:
        """{arm: (n,)} the joints the robot starts from: ``q_start``, default home."""
        return {a: (np.asarray(q_start[a.value], float) if q_start else self.robot.home(a)) for a in ARMS}

    def _first_move_branch(self, keyposes, joints, validator, q_start) -> np.ndarray | None:
        """The straight joint move from the start joints (``q_start``, default home) to keypose
        0, which a position-controlled robot makes before the episode's path begins, collides:
        for each arm that moves there, the IK solution of keypose 0 (``branch_ik``, nearest the
        start) whose straight move from the start is free, with the later keyposes re-solved
        from it (:meth:`resolve_from`). Updates ``joints`` in place and returns the stacked
        keypose-0 configuration; None when the move is free already or no branch frees it."""
        space = validator.space
        start = self._start_joints(q_start)
        xs = space.join(start)
        res_rad = validator.planner.resolution
        q = {a.value: np.asarray(joints[0][a.value]) for a in ARMS}

        def move_free(qs: dict[str, np.ndarray]) -> bool:
            x = space.join({b: qs[b.value] for b in ARMS})
            return validator.within_limits(x) and first_invalid(interpolate(xs, x, res_rad), validator.valid) < 0

        if move_free(q):
            return None
        for a in ARMS:
            if np.abs(q[a.value] - start[a]).max() < SAME_BRANCH:
                continue  # an arm at its start keeps it
            res = self.branch_ik.solve(a, keyposes[0].arm(a).T_world_tcp, q_ref=start[a],
                                       is_free=lambda qa, a=a: move_free({**q, a.value: qa}))
            if res.success:
                q[a.value] = res.q
                break
        else:
            return None
        before = list(joints)
        joints[0] = q
        self.resolve_from(keyposes, joints, 0)
        if not all(approach_stays(self.robot, keyposes, joints, 0, a) for a in ARMS):
            joints[:] = before
            return None
        return space.join({a: q[a.value] for a in ARMS})

    def _free_branch(self, keyposes, joints, k, validator, q_prev) -> np.ndarray | None:
        """Keypose ``k``'s IK solution nearest the previous one collides: the collision-free
        solution (another IK branch) for the colliding arm(s) that move there (an arm that
        stands still never switches branches, nor one that would then swing into a grasp:
        :func:`~.branches.approach_stays`), with the later keyposes re-solved from it
        (nearest to the previous, as :meth:`solve_ik`). Updates ``joints`` in place and
        returns the stacked configuration, or None when there is none."""
        space, world = validator.space, validator.world
        q = {a.value: np.asarray(joints[k][a.value]) for a in ARMS}

        def hits(a: Arm, qs: dict[str, np.ndarray]) -> bool:  # a contact involving arm a
            return world.touches({b: qs[b.value] for b in ARMS}, f"{a.value}_")

        # the moving arms first: an arm-arm contact may be cleared by the arm that moves there
        for a in sorted(ARMS, key=lambda a: stands_still(keyposes, k, a)):
            def is_free(qa, a=a):
                qs = {**q, a.value: qa}
                x = space.join({b: qs[b.value] for b in ARMS})
                return validator.within_limits(x) and not hits(a, qs)

            if is_free(q[a.value]):
                continue
            if stands_still(keyposes, k, a):
                return None  # an arm standing still keeps its configuration
            tol = self.branch_ik.config
            if world.hand_bound({b: q[b.value] for b in ARMS}, a, world.ik_margin(a, tol.pos_tol, tol.rot_tol)):
                return None  # its hand itself is in the way: every IK branch of this pose keeps it there
            ref = np.asarray(q_prev[a.value]) if q_prev is not None else self.robot.home(a)
            res = self.branch_ik.solve(a, keyposes[k].arm(a).T_world_tcp, q_ref=ref, is_free=is_free)
            if not res.success:
                return None
            q[a.value] = res.q
        if not validator.valid(space.join({a: q[a.value] for a in ARMS})):
            return None
        before = list(joints)
        joints[k] = q
        self.resolve_from(keyposes, joints, k)
        if not all(approach_stays(self.robot, keyposes, joints, k, a) for a in ARMS):
            joints[:] = before  # the branch swings back before the grasp: no approach
            return None
        return space.join({a: q[a.value] for a in ARMS})

    def _earlier_branch(self, keyposes, joints, k, validator, q_start) -> list[dict[str, np.ndarray]] | None:
        """Keypose ``k``'s configuration collides and no other IK branch of keypose ``k``
        alone frees it without leaving its approach (:meth:`_free_branch`): for a colliding
        arm that moves there, another branch (up to :data:`~.branches.BRANCH_ALTERNATIVES`,
        ``branch_ik``'s seed order) at an earlier keypose ``j`` of the same gripper state
        (the first of them first: keypose 0 is reached from the start joints), free there,
        with that arm's later keyposes re-solved from it nearest the one before
        (:meth:`solve_ik`), where every keypose from ``j`` to ``k`` is then free for that arm
        and the approach stays straight from each of them (:func:`~.branches.approach_stays`). Collisions are
        judged in the collision world of the segment into ``k``. Returns the new joints (a
        copy; the whole check restarts from them), or None."""
        space, world = validator.space, validator.world
        start = self._start_joints(q_start)

        def hits(a: Arm, qs: dict[str, np.ndarray]) -> bool:
            x = space.join({b: np.asarray(qs[b.value]) for b in ARMS})
            return not validator.within_limits(x) or world.touches({b: np.asarray(qs[b.value]) for b in ARMS}, f"{a.value}_")

        tol = self.ik.solver.config  # keypose k is re-solved by this IK, within its tolerances
        for a in ARMS:
            if stands_still(keyposes, k, a) or not hits(a, joints[k]):
                continue
            if world.hand_bound({b: np.asarray(joints[k][b.value]) for b in ARMS}, a,
                                world.ik_margin(a, tol.pos_tol, tol.rot_tol)):
                continue  # its hand itself is in the way at keypose k: no earlier branch moves it
            g = keyposes[k].arm(a).gripper
            j0 = k
            while j0 > 0 and keyposes[j0 - 1].arm(a).gripper == g:
                j0 -= 1
            for j in range(j0, k):
                prev = np.asarray(joints[j - 1][a.value]) if j > 0 else start[a]
                for qa in other_solutions(self.branch_ik, a, keyposes[j].arm(a).T_world_tcp, prev,
                                          [np.asarray(joints[j][a.value])], BRANCH_ALTERNATIVES,
                                          lambda qa, j=j, a=a: not hits(a, {**joints[j], a.value: qa})):
                    trial = [dict(js) for js in joints]
                    trial[j][a.value] = qa
                    for i in range(j + 1, len(keyposes)):
                        T = keyposes[i].arm(a).T_world_tcp
                        res = self.ik.solve(a, T, q_ref=trial[i - 1][a.value])
                        res = unturned(self.robot, self.ik.solver.config, a, T, res, trial[i - 1][a.value])
                        if not res.success:
                            break
                        trial[i][a.value] = res.q
                    else:
                        if (not any(hits(a, trial[i]) for i in range(j, k + 1))
                                and all(approach_stays(self.robot, keyposes, trial, i, a) for i in range(j, k + 1))):
                            return trial
        return None

    def _measured(self, seg) -> str:
        """A failed segment's measured value against its threshold."""
        if seg.planned and seg.reason == "no-path":
            return (f"no collision-free path within {self.planner.max_checks} validity checks "
                    f"(RRT-Connect, range {self.planner.range_:g} rad, resolution {self.planner.resolution:.4f} rad)")
        if seg.reason == "detour-returns-to-table":
            return (f"a carried object back within {1000 * self.robot.workcell.validation.plan_clearance:.0f} mm "
                    "of the table after the detour lifted it (validation.plan_clearance)")
        if not seg.pairs:
            return ""
        return (f"deepest disallowed contact {1000 * seg.depth:.1f} mm into {'-'.join(seg.pairs[0])} (allowed: 0 mm; "
                "an open gripper may touch the object it grasps only inside its fingers' gap)")

    def resolve_from(self, keyposes, joints, k: int) -> None:
        """Re-solve ``joints`` of the keyposes after ``k`` (in place), each nearest to the
        previous one as :meth:`solve_ik`, after keypose ``k`` changed branch."""
        for j in range(k + 1, len(keyposes)):
            for a in ARMS:
                res = self.ik.solve(a, keyposes[j].arm(a).T_world_tcp, q_ref=joints[j - 1][a.value])
                res = unturned(self.robot, self.ik.solver.config, a, keyposes[j].arm(a).T_world_tcp, res,
                               joints[j - 1][a.value])
                if res.success:
                    joints[j] = {**joints[j], a.value: res.q}

    @staticmethod
    def _update_attachments(world, keyposes, k, deco, held, pose) -> None:
        """Attach an object to a gripper that closed on it at keypose ``k``; detach on open.
        A handover: an object released by one gripper while the other is closed round it
        (it closed there while the first held it) goes on with the other gripper instead of
        staying in the air where it was released."""
        for a in ARMS:
            g0, g1 = keyposes[k - 1].arm(a).gripper, keyposes[k].arm(a).gripper
            T_tcp = keyposes[k].arm(a).T_world_tcp
            if g0 == 0 and g1 == 1:
                lab = deco.arm_label(k - 1, a.value)
                other = held[a.other.value]
                target = lab.anchor if lab is not None and lab.anchor != WORLD else None
                if target is not None and target in pose and target != other and _within_reach(world, target, T_tcp, a):
                    world.attach(a, target, T_inv(T_tcp) @ pose[target])
                    held[a.value] = target
            elif g0 == 1 and g1 == 0 and held[a.value] is not None:
                name = held[a.value]
                T_tcp_obj = world.attached[a][1] if world.attached[a] is not None else np.eye(4)
                pose[name] = T_tcp @ T_tcp_obj
                world.detach(a, pose[name])
                held[a.value] = None
                b = a.other
                T_tcp_b = keyposes[k].arm(b).T_world_tcp
                if (keyposes[k - 1].arm(b).gripper == 1 and keyposes[k].arm(b).gripper == 1
                        and held[b.value] is None and _within_reach(world, name, T_tcp_b, b)):
                    world.attach(b, name, T_inv(T_tcp_b) @ pose[name])
                    held[b.value] = name


def _gaps(robot):
    """{arm: the gap between its open fingers (TCP frame)}, or None when a gripper has no
    two fingers (then the grasp contacts are allowed on the whole object)."""
    if any(len(robot.arms[a].gripper_qpos_adr) < 2 for a in ARMS):
        return None
    return {a: gripper_gap(robot, a) for a in ARMS}


def _demo_joints(robot, demo: Sequence[Keypose] | None, count: int) -> list[dict[str, np.ndarray]] | None:
    """{arm: (n,)} per keypose of the demo when it has ``count`` keyposes that all carry
    both arms' joints (n of ``robot``'s arm each), else None (nothing to follow)."""
    if demo is None or len(demo) != count:
        return None
    if any(kp.arm(a).joints is None or np.shape(kp.arm(a).joints) != (robot.arms[a].n,) for kp in demo for a in ARMS):
        return None
    return [{a.value: np.asarray(kp.arm(a).joints, float) for a in ARMS} for kp in demo]


def _or(x: np.ndarray | None, default: np.ndarray) -> np.ndarray:
    return default if x is None else x


def _insertion_contacts(deco: Deconstruction, k: int, held: Mapping[str, str | None]) -> list[tuple[str, str]]:
    """While both arms hold objects, the arm that moves alone brings its object to the
    other's (an insertion): its gripper may then touch the other arm's object."""
    arm = insertion_arm(deco, k, None not in held.values())
    if arm is None:
        return []
    other = "right" if arm == "left" else "left"
    return [(f"{arm}_gripper", held[other])]


GRASP_REACH = 0.75
"""Unitless, a fraction of half the gripper's smaller size (open finger gap or finger length,
:func:`~bidemosyn.robot.regions.gripper_size`): a gripper closing farther than this from an
object's box grasps air (30 mm for an 80 mm gripper with 81 mm fingers)."""


def grasp_reach(robot, arm: Arm) -> float:
    """Metres: :data:`GRASP_REACH` times half the smaller of ``arm``'s open finger gap and
    finger length, the farthest its fingers reach from the TCP as they close."""
    size = gripper_size(robot, arm)
    return GRASP_REACH * min(size.opening, size.length) / 2


def _within_reach(world, name: str, T_world_tcp: np.ndarray, arm: Arm) -> bool:
    """True when ``arm``'s TCP lies inside the object's box grown by :func:`grasp_reach`:
    only then does a closing gripper hold it (a demo replayed unaligned closes on air)."""
    o = world.obstacles[name]
    p_obj = (T_inv(o.T_world_obj) @ np.append(T_world_tcp[:3, 3], 1.0))[:3]
    return bool(np.all(np.abs(p_obj) <= np.asarray(o.half_size) + grasp_reach(world.robot, arm)))


def _retime(waypoints: np.ndarray, grips: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Resample a joint path at ``DENSE_DT`` with every joint at most ``JOINT_SPEED``."""
    steps = np.max(np.abs(np.diff(waypoints, axis=0)), axis=1) / (JOINT_SPEED * DENSE_DT)
    counts = np.maximum(np.ceil(steps).astype(int), 1)
    dense, dgrip = [waypoints[:1]], [grips[:1]]
    for i, n in enumerate(counts):
        s = (np.arange(1, n + 1) / n)[:, None]
        dense.append(waypoints[i] + s * (waypoints[i + 1] - waypoints[i]))
        dgrip.append(np.repeat(grips[i + 1 : i + 2], n, axis=0))
    return np.concatenate(dense).astype(np.float32), np.concatenate(dgrip).astype(np.float32)


def _fail(keyposes, stage, reason, detail, keypose: int = -1, arm: str = "", measured: str = "") -> Validated:
    return Validated(False, keyposes, np.zeros((0, 0)), np.zeros((0, 2)), 0, stage, reason, detail, keypose, arm, measured)


def _arm_of(pairs) -> str:
    """The arm named first in colliding ``pairs`` (by the ``left_``/``right_`` prefix), or ""."""
    for p in pairs:
        for name in p:
            for a in ARMS:
                if name.startswith(f"{a.value}_"):
                    return a.value
    return ""


__all__ = ["DENSE_DT", "KeyposeIK", "TrajectoryChecker", "Validated", "acted_objects", "Arm"]
