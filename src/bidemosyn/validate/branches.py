"""IK branches in synthesis validation: the demo's branch for every keypose, and another
branch for a keypose whose incoming motion is blocked.

A keypose solved nearest to the previous solution can leave the branch the demo was on:
where the demo's own joint path crosses a wrist singularity (a 6-joint arm whose wrist
angle changes sign between two keyposes), the nearest solution of the adapted keypose can
be the flipped wrist (forearm roll and wrist rotate half a turn away), which then meets a
hinge limit further on and turns the forearm a full turn while it carries an object.
:func:`follow_demo` keeps the branch whose motion is the demo's own.

The validator solves each keypose nearest to the previous one. That continuous branch can
leave a motion with no way around an obstacle: in unscrew+pouring, with the mug next to the
right arm's base, the right arm reaches the pre-grasp above the handle from the cap drop by
turning its shoulder (joint 1) by 5.5 rad, and its shoulder link sweeps through the mug. No
plan can help, since that link moves with joint 1 alone. Another IK branch of the same
pre-grasp turns the shoulder the other way and goes straight. :func:`branch_around` looks
for such a branch when the straight segment collides and the planner found no path.
"""

from __future__ import annotations

import numpy as np

from ..demo import ARMS, Arm, Keypose
from ..geometry import rotation_angle
from ..robot.ik import SAME_BRANCH, IKResult, other_solutions
from ..robot.path import RESOLUTION, first_invalid, interpolate
from ..robot.regions import gripper_size

BRANCH_ALTERNATIVES = 6  # other IK solutions tried per moving arm


def motion_deviation(q: np.ndarray, q_prev: np.ndarray, demo_motion: np.ndarray) -> float:
    """Radians (or metres for a slide joint): the largest difference, over the joints,
    between the motion ``q_prev`` -> ``q`` (n,) and the demo's motion ``demo_motion`` (n,)
    over the same segment (joint space as the arm moves, no wrapping: a full turn counts)."""
    return float(np.max(np.abs((np.asarray(q) - np.asarray(q_prev)) - demo_motion)))


def follow_demo(ik, arm: Arm, T_world_tcp: np.ndarray, nearest: IKResult, q_prev: np.ndarray,
                demo_prev: np.ndarray | None, demo_here: np.ndarray | None) -> IKResult:
    """The IK solution of a keypose that keeps the demo's branch.

    ``nearest`` is the solution nearest the previous keypose's ``q_prev`` (n,);
    ``demo_here`` and ``demo_prev`` (n,) the demo's own joints at this keypose and the
    previous one (None: the demo has none; then ``nearest``). The solution continued from
    the demo's joints (``ik.solve`` from there, one descent: the demo's branch at the adapted pose)
    replaces ``nearest`` when it is another solution (:data:`SAME_BRANCH`) whose motion from
    ``q_prev`` is closer to the demo's motion (:func:`motion_deviation`), or when
    ``nearest`` failed. The same solution, or one farther from the demo's motion, leaves
    ``nearest`` as it is."""
    if demo_here is None:
        return nearest
    demo_here = np.asarray(demo_here, float)
    demo_motion = demo_here - (demo_here if demo_prev is None else np.asarray(demo_prev, float))
    alt = ik.solve(arm, T_world_tcp, q_ref=demo_here)
    if not alt.success:
        return nearest
    if not nearest.success:
        return alt
    if np.abs(alt.q - nearest.q).max() < SAME_BRANCH:
        return nearest
    if motion_deviation(alt.q, q_prev, demo_motion) < motion_deviation(nearest.q, q_prev, demo_motion):
        return alt
    return nearest


def unturned(robot, config, arm: Arm, T_world_tcp: np.ndarray, res: IKResult, q_prev: np.ndarray) -> IKResult:
    """``res`` (a solution of ``T_world_tcp`` (4, 4) solved nearest ``q_prev`` (n,)), or the
    same solution without a hinge's full turn: where a hinge lies more than half a turn
    from ``q_prev`` (the solver, stepping past the limit, took the same angle one turn the
    other way), that hinge taken at its angle nearest ``q_prev``, clamped to its limits,
    replaces it when the pose there is still within the IK tolerances (``config``'s
    ``pos_tol`` m, ``rot_tol`` rad). A pose whose hinge angle lies just past a limit is
    then reached at the limit, as the arm would stop there, instead of by turning that
    joint a full turn (ALOHA's wrist, ±pi: a carried mug spun a whole turn in the hand)."""
    if not res.success:
        return res
    a = robot.arms[Arm(arm)]
    q, prev = np.asarray(res.q, float), np.asarray(q_prev, float)
    turned = a.hinge & (np.abs(q - prev) > np.pi)
    if not turned.any():
        return res
    near = q.copy()
    near[turned] -= 2 * np.pi * np.round((q[turned] - prev[turned]) / (2 * np.pi))
    near = np.minimum(np.maximum(near, a.lower), a.upper)
    T = robot.fk(Arm(arm), near)
    T_t = np.asarray(T_world_tcp, float)
    ep = float(np.linalg.norm(T[:3, 3] - T_t[:3, 3]))
    er = rotation_angle(T[:3, :3].T @ T_t[:3, :3])
    if ep <= config.pos_tol and er <= config.rot_tol:
        return res._replace(q=near, pos_error=ep, rot_error=er)
    return res


def branch_around(checker, keyposes: list[Keypose], joints: list[dict[str, np.ndarray]], k: int, validator) -> np.ndarray | None:
    """Segment ``k`` -> ``k + 1`` collides and no plan went around it: for an arm that moves
    there, up to :data:`BRANCH_ALTERNATIVES` other collision-free IK solutions of keypose
    ``k + 1`` (``checker.branch_ik``'s seed order), the first whose straight segment from
    keypose ``k`` is free. Updates ``joints[k + 1]`` in place, re-solves the later keyposes
    from it (``checker.resolve_from``) and returns the stacked goal (dim,), or None.

    An arm that stands still keeps its branch (a switch at rest is a large motion), and a
    branch that swings back before a grasp is not taken (:func:`approach_stays`)."""
    space = validator.space
    x0 = space.join({a: np.asarray(joints[k][a.value]) for a in ARMS})
    base = {a.value: np.asarray(joints[k + 1][a.value]) for a in ARMS}
    for a in ARMS:
        if stands_still(keyposes, k + 1, a):
            continue

        def stacked(q: np.ndarray, a: Arm = a) -> np.ndarray:
            return space.join({b: (q if b == a else base[b.value]) for b in ARMS})

        for q in other_solutions(checker.branch_ik, a, keyposes[k + 1].arm(a).T_world_tcp, joints[k][a.value],
                                 [base[a.value]], BRANCH_ALTERNATIVES, lambda q: validator.valid(stacked(q))):
            x1 = stacked(q)
            if first_invalid(interpolate(x0, x1, validator.planner.resolution), validator.valid) < 0:
                before = list(joints)
                joints[k + 1] = {**base, a.value: q}
                checker.resolve_from(keyposes, joints, k + 1)
                if approach_stays(checker.robot, keyposes, joints, k + 1, a):
                    return x1
                joints[:] = before
    return None


def stands_still(keyposes: list[Keypose], k: int, arm: Arm) -> bool:
    """True when ``arm``'s TCP at keypose ``k`` is where it was at ``k - 1`` (an arm at rest
    keeps its IK branch: a switch there is a large motion the demo never made). The test is
    :func:`numpy.allclose`'s (``atol`` 1e-6, ``rtol`` 1e-5) on the finite (4, 4) poses."""
    if k <= 0:
        return False
    a, b = keyposes[k].arm(arm).T_world_tcp, keyposes[k - 1].arm(arm).T_world_tcp
    return bool((np.abs(a - b) <= 1e-6 + 1e-5 * np.abs(b)).all())


GRASP_APPROACH = 2  # keyposes before a close that belong to its approach
APPROACH_TOLERANCE = 0.25
"""Unitless, a fraction of the gripper's open finger gap (:func:`~bidemosyn.robot.regions.gripper_size`):
a TCP farther than this from its keyposes' straight line is no approach (20 mm for an
80 mm gripper): an open finger that swerves by a quarter of the gap can reach an object
the gap was centred on."""


def approach_tolerance(robot, arm: Arm) -> float:
    """Metres: :data:`APPROACH_TOLERANCE` times ``arm``'s open finger gap."""
    return APPROACH_TOLERANCE * gripper_size(robot, arm).opening


def tcp_straight(robot, arm: Arm, q0: np.ndarray, q1: np.ndarray, resolution: float = RESOLUTION) -> bool:
    """True when ``arm``'s joint-space segment ``q0`` -> ``q1`` (n,) keeps its TCP within
    :func:`approach_tolerance` of the straight line between its ends (an approach or a
    retreat, not a swing onto another IK branch), checked every ``resolution`` rad of joint
    motion."""
    states = interpolate(np.asarray(q0, float), np.asarray(q1, float), resolution)
    if len(states) <= 2:
        return True
    p = robot.tcp_positions(arm, states)
    d = p[-1] - p[0]
    t = np.minimum(np.maximum((p - p[0]) @ d / max(float(d @ d), 1e-12), 0.0), 1.0)  # np.clip's values
    off = p - (p[0] + t[:, None] * d)
    dist = np.sqrt(np.add.reduce(off * off, axis=1))  # np.linalg.norm(off, axis=1)'s values
    return bool((dist <= approach_tolerance(robot, arm)).all())


def approach_stays(robot, keyposes: list[Keypose], joints: list[dict[str, np.ndarray]], k: int, arm: Arm) -> bool:
    """After keypose ``k`` changed IK branch: False when ``arm``'s gripper is open there and
    closes within :data:`GRASP_APPROACH` keyposes, and its TCP does not move straight
    (:func:`tcp_straight`) from ``k`` to the close or on the last approach (the segment into
    the keypose before the close): the joints swing onto another branch next to the object
    it is about to grasp, where an open finger can sweep through the object or into a part
    of it that its collision shape does not cover (a square bottle's corner outside its
    cylinder)."""
    g = [kp.arm(arm).gripper for kp in keyposes]
    close = next((j for j in range(k + 1, min(k + 1 + GRASP_APPROACH, len(g))) if g[j] == 1), None)
    if g[k] != 0 or close is None:
        return True
    return all(tcp_straight(robot, arm, joints[j][arm.value], joints[j + 1][arm.value])
               for j in range(max(close - 2, 0), close) if g[j] == 0)
