"""unscrew's carry and hold turned about the bottle's axis with its grasp.

A bottle grasped from another side is the same grasp turned about the bottle's axis. The
oracle grasps an axial bottle at the first turn about its axis that the arm reaches
(:func:`~bidemosyn.twin.oracle.retarget`), while the carry and the hold (anchor ``held``)
are the demo's world poses: the straight joint move into the carry then turns the hand back
through the grasp's turn, and on an arm of seven joints that move can swing the TCP far off
the straight line between its ends (Baxter, a grasp turned by -90 deg: from 85 mm down to
28 mm above the table, the bottle's base strikes it and the bottle leaves the hand).

:func:`turned_carry` keeps the demo's carry and hold where the executor's move into the
carry keeps the bottle's base ``CARRY_CLEARANCE`` above the table and the hand-off from the
carry on is feasible (:meth:`~.unscrew._HandOff.feasible`); else it turns them about the
bottle's axis at the hold by the grasp's turn, or by less in ``TURN_STEP_DEG`` steps towards
the demo's: of the turns at which both hold, the one at which the executor leaves the
fewest IK branches from the carry on (:func:`branch_switches`), the largest on a tie; the
demo's poses where none does.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ...demo import Arm, ArmState, Keypose
from ...geometry import T_inv, make_T, rot_z, transform_points
from ...robot.path import check_resolution, interpolate
from ..scene_model import Scene
from .base import Anchor, Script

HELD = "held"            # the anchor kind of the left arm's carry and hold keyposes
CARRY_CLEARANCE = 0.01   # m: the bottle's base above the table along the move into the carry
TURN_STEP_DEG = 30.0     # deg: the carry turns tried from the grasp's towards the demo's
RIM_POINTS = 16          # points on the rim of the bottle's base checked against the table

HandOffCheck = Callable[[Script, int, "dict[Arm, np.ndarray]", Scene], bool]


def held_anchor(name: str) -> Anchor:
    """The anchor of a keypose of the arm that holds ``name`` in the air: the demo's world
    pose, turned about the object's axis with its grasp (:func:`turned_carry`)."""
    return Anchor(HELD, name)


def grasp_turn(keyposes: Sequence[Keypose], script: Script, k: int, arm: str = "left") -> float:
    """Radians about world z from ``script``'s ``arm`` TCP at keypose ``k`` to ``keyposes``'
    (the re-targeted grasp), in (-pi, pi]."""
    R = keyposes[k].arm(arm).T_world_tcp[:3, :3] @ script.keyposes[k].arm(arm).T_world_tcp[:3, :3].T
    return float(np.arctan2(R[1, 0], R[0, 0]))


def turned_about(keyposes: Sequence[Keypose], held: Sequence[int], axis_xy: np.ndarray, turn: float,
                 arm: str = "left") -> list[Keypose]:
    """``keyposes`` with ``arm``'s TCP at the keyposes ``held`` turned by ``turn`` (rad) about
    the vertical line through ``axis_xy`` (2,) (world)."""
    c = np.array([axis_xy[0], axis_xy[1], 0.0])
    T = make_T(p=c) @ make_T(rot_z(turn)) @ make_T(p=-c)
    out = list(keyposes)
    for k in held:
        st = out[k].arm(arm)
        moved = ArmState(T @ st.T_world_tcp, st.gripper, st.joints)
        out[k] = Keypose(out[k].t, moved, out[k].right) if arm == "left" else Keypose(out[k].t, out[k].left, moved)
    return out


def executor_goals(scene: Scene, keyposes: Sequence[Keypose], count: int) -> list[dict[str, np.ndarray]] | None:
    """Both arms' joints {arm: (n,)} at keyposes 0 to ``count - 1`` as the twin executor
    chooses them from the scene's current targets (:func:`~bidemosyn.twin.executor.execute`:
    IK nearest the last, :func:`~bidemosyn.twin.executor.choose_branches`, and
    :func:`~bidemosyn.twin.executor.branch_ahead` at keypose 0); None where one is out of
    reach."""
    from ..executor import ExecutorConfig, branch_ahead, choose_branches, solve_ik

    cfg, d = ExecutorConfig(), scene.data
    q = {a: d.ctrl[scene.arms[a].actuators].copy() for a in scene.arms}
    grip = {a: int(round(d.ctrl[scene.arms[a].gripper])) for a in scene.arms}
    out = []
    for k, kp in enumerate(keyposes[:count]):
        goal = {}
        for a in q:
            ik = solve_ik(scene, a, kp.arm(a).T_world_tcp, q[a])
            if not ik.ok:
                return None
            goal[a] = ik.q
        targets = {a: kp.arm(a).T_world_tcp for a in q}
        goal = choose_branches(scene, q, goal, targets, grip, cfg)
        if k == 0:
            goal = branch_ahead(scene, q, goal, list(keyposes), grip, cfg)
        out.append(goal)
        q, grip = goal, {a: int(kp.arm(a).gripper) for a in q}
    return out


def base_rim_in_hand(scene: Scene, T_world_grasp: np.ndarray, name: str) -> np.ndarray:
    """(RIM_POINTS, 3) points on the rim of upright object ``name``'s base, where it stands
    on the table now, in the frame of a TCP at ``T_world_grasp`` (4, 4): where they ride once
    that TCP holds it."""
    T = scene.object_pose(name)
    r = float(scene.instance(name).size[0]) / 2
    th = 2 * np.pi * np.arange(RIM_POINTS) / RIM_POINTS
    rim = np.column_stack([T[0, 3] + r * np.cos(th), T[1, 3] + r * np.sin(th),
                           np.full(RIM_POINTS, scene.workcell.table_height)])
    return transform_points(T_inv(T_world_grasp), rim)


def lowest_on_move(scene: Scene, arm: str, q0: np.ndarray, q1: np.ndarray, points_tcp: np.ndarray) -> float:
    """Metres above the table of the lowest of ``points_tcp`` (P, 3, in ``arm``'s TCP frame)
    along the straight joint move ``q0`` -> ``q1`` (n,), checked every
    :func:`~bidemosyn.robot.path.check_resolution` rad."""
    from ..executor import ik_solver

    robot = ik_solver(scene).robot
    low = np.inf
    for q in interpolate(q0, q1, check_resolution(robot)):
        low = min(low, float(transform_points(robot.fk(Arm(arm), q), points_tcp)[:, 2].min()))
    return low - scene.workcell.table_height


def branch_switches(scene: Scene, keyposes: Sequence[Keypose], goals: Sequence[dict[str, np.ndarray]], first: int) -> int:
    """How many of the executor's ``goals`` (:func:`executor_goals`) at keyposes ``first`` on
    leave an arm's IK solution nearest its previous joints for another branch (farther than
    :data:`~bidemosyn.robot.ik.SAME_BRANCH` in some joint; one per arm and keypose): the
    nearest move met the robot itself or the table, or turned a joint by more than
    :attr:`~bidemosyn.twin.executor.ExecutorConfig.branch_jump` (the right hand turning back
    open round the cap), and the other branch's move may sweep the open fingers through
    the bottle."""
    from ...robot.ik import SAME_BRANCH
    from ..executor import solve_ik

    n = 0
    for k in range(max(first, 1), len(goals)):
        for a, q in goals[k].items():
            near = solve_ik(scene, a, keyposes[k].arm(a).T_world_tcp, goals[k - 1][a])
            n += bool(near.ok and float(np.max(np.abs(near.q - q))) > SAME_BRANCH)
    return n


def turned_carry(scene: Scene, keyposes: list[Keypose], script: Script, name: str, feasible: HandOffCheck,
                 arm: str = "left") -> list[Keypose]:
    """``keyposes`` (the oracle's, :func:`~bidemosyn.twin.oracle.retarget`) with ``arm``'s
    keyposes anchored :func:`held_anchor` of ``name`` turned about the bottle's axis at the
    hold (see the module doc): the demo's poses, the grasp's turn (at the keypose before
    the first held one) or a turn between them. ``feasible(script, first, arrival, scene)``
    checks the hand-off from keypose ``first`` on with the arms arriving at ``arrival``
    ({Arm: (n,)}, the joints at keypose ``first - 1``) (:meth:`~.unscrew._HandOff.feasible`)."""
    side = 0 if arm == "left" else 1
    held = [k for k, an in enumerate(script.anchors) if an[side] == held_anchor(name)]
    if not held:
        return keyposes
    first = held[0]
    grasp = next(k for k, kp in enumerate(keyposes) if kp.arm(arm).gripper)  # where the hand closed on it
    rim = base_rim_in_hand(scene, keyposes[grasp].arm(arm).T_world_tcp, name)
    # the bottle's axis at the hold: where the hand holds it there
    T_tcp_obj = T_inv(keyposes[grasp].arm(arm).T_world_tcp) @ scene.object_pose(name)
    axis_xy = (keyposes[first].arm(arm).T_world_tcp @ T_tcp_obj)[:2, 3]
    full = grasp_turn(keyposes, script, first - 1, arm)
    n = int(np.floor(abs(np.degrees(full)) / TURN_STEP_DEG + 1e-9))
    steps = [float(np.sign(full) * np.deg2rad(TURN_STEP_DEG) * j) for j in range(n, 0, -1)]
    turns = [0.0] + [t for t in [full] + steps if not np.isclose(t, 0.0, atol=1e-9)]
    turns = [t for i, t in enumerate(turns) if not any(np.isclose(t, u) for u in turns[:i])]
    passed = []  # (branch switches, order, keyposes) of the turned carries that pass
    for i, turn in enumerate(turns):
        cand = turned_about(keyposes, held, axis_xy, turn, arm) if turn else list(keyposes)
        goals = executor_goals(scene, cand, len(cand))
        if goals is None:
            continue
        if lowest_on_move(scene, arm, goals[first - 1][arm], goals[first][arm], rim) < CARRY_CLEARANCE:
            continue
        arrival = {Arm(a): q for a, q in goals[first - 1].items()}
        if not feasible(Script(cand, script.anchors), first, arrival, scene):
            continue
        if not turn:
            return cand
        passed.append((branch_switches(scene, cand, goals, first), i, cand))
    return min(passed, key=lambda p: p[:2])[2] if passed else keyposes
