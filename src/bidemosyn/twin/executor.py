"""The quasi-static executor: plays a dual-arm keypose sequence on a twin scene.

Per keypose it solves IK for both arms (nearest to the keypose's own joints when it carries
them, as a validated dataset does, else to the current joint targets, with the robot's own
solver in :mod:`bidemosyn.robot`), interpolates joint targets with a smooth (cubic) time
scaling (along the given joint via points, e.g. a planned detour, where there are any), sends them through the position actuators, holds briefly, then
applies a changed binary gripper command and waits until the fingers stop. That is all a
real position-controlled arm can do: objects are never welded, attached or moved by hand,
so a grasp holds by contact and friction alone. Failures are reported, not raised.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from enum import Enum
from collections.abc import Callable, Sequence
from typing import Any, NamedTuple

import numpy as np

from ..demo import Arm, Keypose
from ..robot.collision import CollisionWorld
from ..robot.ik import BRANCH_SEEDS, SAME_BRANCH, IKConfig, IKSolver, other_solutions
from ..robot.model import RobotModel
from ..robot.path import check_resolution, first_invalid, interpolate
from .clearance import ObjectClearance
from .contacts import CollisionLimits, ContactClassifier
from .scene_model import Scene
from ..errors import ConfigError


class Failure(str, Enum):
    """Why an execution stopped early."""

    IK = "ik_failure"
    JOINT_LIMIT = "joint_limit"
    COLLISION = "collision"
    BLOCKED = "blocked"
    UNSTABLE = "unstable_simulation"


class ExecutionResult(NamedTuple):
    """Outcome of :func:`execute`. ``keypose`` is the index being approached at a failure."""

    ok: bool
    failure: Failure | None
    detail: str
    keypose: int | None
    sim_time: float
    wall_time: float
    success: bool | None = None  # set by callers that also ran the task's checker

    @property
    def reason(self) -> str | None:
        return None if self.failure is None else self.failure.value


@dataclass(frozen=True)
class ExecutorConfig:
    """Timing of the quasi-static controller (seconds, rad/s)."""

    max_joint_speed: float = 1.0
    min_segment: float = 0.5
    hold: float = 0.12
    gripper_min: float = 0.15
    gripper_timeout: float = 0.8
    chunk: float = 0.02
    max_tracking_error: float = 0.08
    limits: CollisionLimits = CollisionLimits()
    branch_jump: float = float(np.pi / 2)
    """rad: an arm with its gripper open whose nearest IK solution turns a joint farther than
    this (a quarter turn) from the current targets jumps onto another IK branch, as does one
    whose straight joint move meets the robot itself or the table
    (:class:`~bidemosyn.robot.collision.CollisionWorld`); :func:`choose_branches` replaces it
    by the solution whose move is free and shortest, where there is one. An arm with its
    gripper closed (holding its object, e.g. twisting a cap) is judged against twice this."""
    branch_alternatives: int = 6
    """IK solutions tried per arm besides the nearest one, the one from home and the one
    continued from the current targets: each another branch that is free of the robot itself
    and the table where it ends (Baxter lifting a marker in front of its torso: the nearest
    solution's forearm meets the head)."""

    def __post_init__(self) -> None:
        for name in ("max_joint_speed", "min_segment", "gripper_timeout", "chunk", "branch_jump"):
            if getattr(self, name) <= 0:
                raise ConfigError(f"ExecutorConfig.{name} must be positive, got {getattr(self, name)}", name)


class ArmIK(NamedTuple):
    """IK of one arm (:func:`solve_ik`): joint angles ``q`` (6,), or None and ``reason`` why."""

    q: np.ndarray | None
    reason: str = ""

    @property
    def ok(self) -> bool:
        return self.q is not None


_SOLVERS: dict[str, Any] = {}
_BRANCH_SOLVERS: dict[str, Any] = {}
_WORLDS: dict[str, Any] = {}


def ik_solver(scene: Scene) -> Any:
    """The IK solver (``bidemosyn.robot``) of the scene's workcell, cached per workcell file."""
    key = str(scene.workcell.path)
    if key not in _SOLVERS:
        _SOLVERS[key] = IKSolver(RobotModel.from_workcell(scene.workcell))
    return _SOLVERS[key]


def collision_world(scene: Scene) -> Any:
    """Robot-only collision world (self, the other arm, the table and every fixed body) of
    the scene's workcell, cached per workcell file."""
    key = str(scene.workcell.path)
    if key not in _WORLDS:
        _WORLDS[key] = CollisionWorld(ik_solver(scene).robot)
    return _WORLDS[key]


def _branch_solver(scene: Scene) -> Any:
    key = str(scene.workcell.path)
    if key not in _BRANCH_SOLVERS:
        _BRANCH_SOLVERS[key] = IKSolver(ik_solver(scene).robot, IKConfig(n_seeds=BRANCH_SEEDS))
    return _BRANCH_SOLVERS[key]


def solve_ik(scene: Scene, arm: str, T_world_tcp: np.ndarray, q_ref: np.ndarray) -> ArmIK:
    """Joint angles (6,) reaching ``T_world_tcp`` nearest to ``q_ref``, or None and why.

    No collision filter (:func:`choose_branches` chooses among branches); collisions during
    the motion are left to the physics, which reports them."""
    res = ik_solver(scene).solve(arm, T_world_tcp, q_ref)
    if not res.success:
        return ArmIK(None, str(getattr(res, "reason", "") or "no solution"))
    return ArmIK(np.asarray(res.q, float))


def choose_branches(scene: Scene, start: dict[str, np.ndarray], goal: dict[str, np.ndarray],
                    targets: dict[str, np.ndarray], grip: dict[str, int], config: ExecutorConfig) -> dict[str, np.ndarray]:
    """The goal joints {arm: (n,)} of one straight joint move from ``start``, arm by arm.

    ``goal`` holds each arm's IK solution nearest its reference. It stays where the stacked
    straight move from ``start`` keeps the robot clear of itself and the table (checked every
    :func:`~bidemosyn.robot.path.check_resolution` rad, with the grippers at ``grip``) and no
    joint jumps (``config.branch_jump``). Else the arm's other solutions of its
    ``targets`` pose (T_world_tcp (4, 4)) are tried: continued from ``start``, from home and
    up to ``config.branch_alternatives`` more that are free where they end (with the other
    arms at their goals); the one inside the limits whose move is free
    and touches the scene's task objects as they stand now
    (:class:`~.clearance.ObjectClearance`) no more than the nearest's move (clear where that
    is clear; an approach to an object ends at it either way), and shortest (largest joint travel, rad), replaces it. Where none is free, the nearest
    stays and the physics judges the move."""
    world, robot = collision_world(scene), ik_solver(scene).robot
    arms = list(goal)
    for a in arms:
        world.set_gripper(Arm(a), float(grip[a]))
    res = check_resolution(robot)
    goal = dict(goal)

    def free(g: dict[str, np.ndarray]) -> bool:
        x0 = np.concatenate([start[b] for b in arms])
        x1 = np.concatenate([g[b] for b in arms])
        cuts = np.cumsum([0] + [len(start[b]) for b in arms])
        return first_invalid(interpolate(x0, x1, res), lambda x: world.is_free(
            {Arm(b): x[cuts[j]:cuts[j + 1]] for j, b in enumerate(arms)})) < 0

    def travel(q: np.ndarray, a: str) -> float:
        return float(np.max(np.abs(q - start[a]))) if len(q) else 0.0

    def jumps(a: str) -> bool:
        return travel(goal[a], a) > config.branch_jump * (2.0 if grip[a] else 1.0)

    if free(goal) and not any(jumps(a) for a in arms):
        return goal
    solver = _branch_solver(scene)
    objects = None  # the task objects' hulls, built when a candidate needs them
    movers = [a for a in arms if travel(goal[a], a) > SAME_BRANCH and (jumps(a) or not free(goal))]
    for a in sorted(movers, key=lambda b: -travel(goal[b], b)):  # the arm that moves most first
        idx = scene.arms[a]
        nearest = goal[a]
        cands = []
        for ref in (start[a], robot.home(Arm(a))):
            r = ik_solver(scene).solve(Arm(a), targets[a], ref)
            if r.success:
                cands.append(np.asarray(r.q, float))
        cands += list(other_solutions(solver, Arm(a), targets[a], start[a], [nearest, *cands], config.branch_alternatives,
                                      _ends_free(world, a, goal)))  # a goal that collides can have no free move
        best = None
        for q in sorted(cands, key=lambda c: travel(c, a)):
            if not _within_limits(idx, q):
                continue
            if travel(q, a) >= travel(goal[a], a) and free(goal):
                continue
            if not free({**goal, a: q}):
                continue
            if objects is None:
                objects = ObjectClearance(scene, robot, exclude="")
            if _clear_of_objects(objects, a, start[a], q, grip[a], res) or not _clear_of_objects(
                    objects, a, start[a], nearest, grip[a], res):
                best = q
                break
        if best is not None:
            goal[a] = best
        if free(goal) and not any(jumps(b) for b in arms):
            break
    return goal


def chain_jumps(scene: Scene, arm: str, q0: np.ndarray, targets: Sequence[np.ndarray], jump: float,
                is_free: Callable[[np.ndarray], bool] | None = None) -> tuple[int, float]:
    """How a straight-joint chain from ``q0`` (n,) through ``targets`` (T_world_tcp (4, 4) each,
    IK nearest the previous joints) fares: (the moves that change branch, turning two or more
    joints farther than ``jump`` rad (a wrist flip turns the forearm, the wrist and the tool
    roll together; a task's twist turns the last joint alone), or that have no IK solution,
    counted, and with ``is_free`` (joints (n,) -> bool) the moves whose straight joint line
    (checked every :func:`~bidemosyn.robot.path.check_resolution` rad) leaves it; total joint
    travel, rad, max-norm)."""
    n, total, q = 0, 0.0, np.asarray(q0, float)
    for T in targets:
        ik = solve_ik(scene, arm, T, q)
        if not ik.ok:
            n += 1
            continue
        step = float(np.max(np.abs(ik.q - q)))
        n += int(np.count_nonzero(np.abs(ik.q - q) > jump)) >= 2 or (
            is_free is not None and first_invalid(interpolate(q, ik.q, check_resolution(ik_solver(scene).robot)), is_free) >= 0)
        total += step
        q = ik.q
    return n, total


def branch_ahead(scene: Scene, start: dict[str, np.ndarray], goal: dict[str, np.ndarray], keyposes: Sequence[Keypose],
                 grip: dict[str, int], config: ExecutorConfig) -> dict[str, np.ndarray]:
    """The goal joints {arm: (n,)} of the first keypose of ``keyposes``, chosen for what follows.

    A 6-joint arm can hold a pose on two wrist branches, and a later keypose may be reachable
    on one only (a wrist joint at its limit): the nearest solution there flips the wrist
    through a half turn on a straight joint move with an object in the hand. Where the chain
    of nearest solutions from ``goal`` through the later keyposes (:func:`chain_jumps`) changes
    branch on some move (joints turning farther than ``config.branch_jump``), the arm's other solutions of the
    first keypose (up to ``config.branch_alternatives``) are tried; one whose straight move
    from ``start`` keeps the robot clear of itself, the table and the task objects
    (:class:`~.clearance.ObjectClearance`) and whose chain has fewer
    such moves, counting those whose straight line meets the robot itself or the table (with
    the grippers as they are at the start), replaces it (the fewest, then the least joint
    travel). Else ``goal`` stays."""
    world, robot = collision_world(scene), ik_solver(scene).robot
    res = check_resolution(robot)
    goal = dict(goal)
    for a in goal:
        ahead = [kp.arm(a).T_world_tcp for kp in keyposes[1:]]
        if chain_jumps(scene, a, goal[a], ahead, config.branch_jump)[0] == 0:
            continue
        for b in goal:
            world.set_gripper(Arm(b), float(grip[b]))

        def arm_free(q: np.ndarray, a: str = a) -> bool:
            return world.is_free({Arm(a): q})

        best = (*chain_jumps(scene, a, goal[a], ahead, config.branch_jump, arm_free), goal[a])
        idx, objects = scene.arms[a], None
        for q in other_solutions(_branch_solver(scene), Arm(a), keyposes[0].arm(a).T_world_tcp, start[a], [goal[a]],
                                 config.branch_alternatives, _ends_free(world, a, goal)):
            if not _within_limits(idx, q):
                continue
            if first_invalid(interpolate(start[a], q, res), arm_free) >= 0:
                continue
            if objects is None:
                objects = ObjectClearance(scene, robot, exclude="")
            if not _clear_of_objects(objects, a, start[a], q, grip[a], res):
                continue
            n, total = chain_jumps(scene, a, q, ahead, config.branch_jump, arm_free)
            if (n, total) < best[:2]:
                best = (n, total, q)
        goal[a] = best[2]
    return goal


def _ends_free(world: CollisionWorld, arm: str, goal: dict[str, np.ndarray]) -> Callable[[np.ndarray], bool]:
    """Whether ``arm`` at joints q, the other arms at their ``goal``, is clear of the robot
    itself and the table."""
    return lambda q: world.is_free({Arm(b): (q if b == arm else goal[b]) for b in goal})


def _within_limits(idx: Any, q: np.ndarray) -> bool:
    """``q`` (n,) inside the arm's joint limits (``idx.lower``, ``idx.upper``), to 1e-6."""
    return not (np.any(q < idx.lower - 1e-6) or np.any(q > idx.upper + 1e-6))


def _clear_of_objects(objects: ObjectClearance, arm: str, q0: np.ndarray, q1: np.ndarray, grip: int, res: float) -> bool:
    """The straight joint move ``q0`` -> ``q1`` keeps ``arm`` clear of the task objects,
    checked every ``res`` rad of the largest joint's travel."""
    return objects.segment_clear(arm, q0, q1, grip, max(1, int(np.ceil(np.abs(q1 - q0).max() / res))))


def execute(
    scene: Scene,
    keyposes: Sequence[Keypose],
    config: ExecutorConfig | None = None,
    on_chunk: Callable[[Scene], None] | None = None,
    on_keypose: Callable[[int, Scene], None] | None = None,
    via: Sequence[np.ndarray | None] | None = None,
) -> ExecutionResult:
    """Play ``keyposes`` (world-frame TCP poses and binary grippers) on ``scene``.

    ``on_chunk(scene)`` is called every ``config.chunk`` seconds of simulation (e.g. to log a
    stream) and ``on_keypose(k, scene)`` when keypose ``k`` has been reached and held.
    ``via[k]`` (M, sum of the arms' joints), stacked in ``scene.arms`` order, are joint
    targets passed through on the way to keypose ``k`` (one smooth move along the polyline)."""
    cfg = config or ExecutorConfig()
    m, d = scene.model, scene.data
    t_wall, t0 = time.perf_counter(), d.time
    chunk = max(1, int(round(cfg.chunk / m.opt.timestep)))
    contacts = ContactClassifier(scene, cfg.limits)
    arms = list(scene.arms)
    q_cmd = {a: d.ctrl[scene.arms[a].actuators].copy() for a in arms}
    grip = {a: int(round(d.ctrl[scene.arms[a].gripper])) for a in arms}

    def result(failure: Failure | None, detail: str, k: int | None) -> ExecutionResult:
        return ExecutionResult(failure is None, failure, detail, k, d.time - t0, time.perf_counter() - t_wall)

    def run(steps: int) -> ExecutionResult | None:
        while steps > 0:
            n = min(steps, chunk)
            scene.step(n)
            steps -= n
            if on_chunk is not None:
                on_chunk(scene)
        if not np.all(np.isfinite(d.qacc)) or d.warning[1].number or d.warning[2].number:
            return result(Failure.UNSTABLE, "simulation diverged", k)
        hit = contacts.first_collision(frozenset(a for a in arms if grip[a] == 0))
        if hit is not None:
            return result(Failure.COLLISION, f"{hit.kind}: {hit.geom1} / {hit.geom2} ({hit.force:.1f} N)", k)
        return None

    for k, kp in enumerate(keyposes):
        goal = {}
        for a in arms:
            idx = scene.arms[a]
            ref = kp.arm(a).joints if kp.arm(a).joints is not None else q_cmd[a]  # the validated IK branch
            ik = solve_ik(scene, a, kp.arm(a).T_world_tcp, np.asarray(ref, float))
            if not ik.ok:
                return result(Failure.IK, f"{a} arm: {ik.reason}", k)
            q = ik.q
            bad = np.flatnonzero((q < idx.lower - 1e-6) | (q > idx.upper + 1e-6))
            if bad.size:
                return result(Failure.JOINT_LIMIT, f"{a} arm joint {bad[0] + 1} at {q[bad[0]]:.3f} rad", k)
            goal[a] = q
        own_joints = any(kp.arm(a).joints is not None for a in arms)
        has_via = via is not None and k < len(via) and via[k] is not None and len(via[k])
        if not own_joints and not has_via:  # a validated dataset keeps its own branches
            goal = choose_branches(scene, q_cmd, goal, {a: kp.arm(a).T_world_tcp for a in arms}, grip, cfg)
            if k == 0:
                goal = branch_ahead(scene, q_cmd, goal, keyposes, grip, cfg)
        path = _polyline(q_cmd, goal, arms, via[k] if via is not None and k < len(via) else None)
        steps = np.max(np.abs(np.diff(path, axis=0)), axis=1) if len(path) > 1 else np.zeros(1)
        arc = np.concatenate([[0.0], np.cumsum(steps)])
        n = max(1, int(np.ceil(max(cfg.min_segment, arc[-1] / cfg.max_joint_speed) / (chunk * m.opt.timestep))))
        cuts = np.cumsum([0] + [len(q_cmd[a]) for a in arms])
        for i in range(1, n + 1):
            s = i / n
            s = s * s * (3 - 2 * s)
            x = np.array([np.interp(s * arc[-1], arc, path[:, j]) for j in range(path.shape[1])]) if arc[-1] > 0 else path[-1]
            for j, a in enumerate(arms):
                q_cmd[a] = x[cuts[j] : cuts[j + 1]]
                d.ctrl[scene.arms[a].actuators] = q_cmd[a]
            if (fail := run(chunk)) is not None:
                return fail
        if (fail := run(max(1, int(cfg.hold / m.opt.timestep)))) is not None:
            return fail
        for a in arms:  # a position controller knows when it cannot reach its target
            err = np.abs(d.qpos[scene.arms[a].qadr] - goal[a])
            if err.max() > cfg.max_tracking_error:
                j = int(err.argmax())
                return result(Failure.BLOCKED, f"{a} arm joint {j + 1} is {err[j]:.3f} rad off its target", k)
        changed = [a for a in arms if kp.arm(a).gripper != grip[a]]
        if changed:
            for a in changed:
                grip[a] = kp.arm(a).gripper
                d.ctrl[scene.arms[a].gripper] = float(grip[a])
            if (fail := _wait_fingers(scene, changed, cfg, chunk, run)) is not None:
                return fail
            if (fail := run(max(1, int(cfg.hold / m.opt.timestep)))) is not None:
                return fail
        if on_keypose is not None:
            on_keypose(k, scene)
    return result(None, "", None)


def _polyline(start: dict, goal: dict, arms: list[str], via: np.ndarray | None) -> np.ndarray:
    """(P, sum of joints) stacked joint path: the current targets, the via points, the goal."""
    pts = [np.concatenate([start[a] for a in arms])]
    if via is not None and len(via):
        pts += list(np.asarray(via, float))
    pts.append(np.concatenate([goal[a] for a in arms]))
    return np.stack(pts)


def _wait_fingers(scene: Scene, arms: list[str], cfg: ExecutorConfig, chunk: int, run: Any) -> ExecutionResult | None:
    """Step until the fingers of ``arms`` stop moving (after ``gripper_min``, at most ``gripper_timeout``)."""
    d = scene.data
    dofs = np.concatenate([scene.arms[a].finger_dadr for a in arms])
    t_start, still = d.time, 0
    while d.time - t_start < cfg.gripper_timeout:
        if (fail := run(chunk)) is not None:
            return fail
        still = still + 1 if np.max(np.abs(d.qvel[dofs])) < 2e-3 else 0
        if d.time - t_start >= cfg.gripper_min and still >= 3:
            break
    return None
