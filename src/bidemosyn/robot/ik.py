"""Inverse kinematics: Levenberg-Marquardt on the arm's joints, limits, seeds, reasons.

The solver works on a private MjData and touches only the arm's own joints: per
iteration one ``mj_kinematics`` and a geometric Jacobian built from the joint axes and
anchors (``xaxis``/``xanchor``), then an n x n linear solve. The damping follows
Sugihara's rule (lambda = error energy + a small bias), which converges from far seeds and
quadratically near the solution.

Singularity is judged by a scale-free measure (:meth:`IKSolver.singular_value`): the
smallest singular value of the (6, n) TCP Jacobian whose position rows are divided by the
arm's reach (:attr:`~bidemosyn.robot.model.ArmModel.reach`, from the model). Scaling the
whole robot by s scales the position rows and the reach alike, so the same pose of a
0.75 m arm and of a 1.4 m arm gets the same value, and one unitless threshold
(``validation.min_singular_value`` of the workcell) fits both.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import NamedTuple

import mujoco
import numpy as np

from ..demo import Arm
from .model import ArmModel, RobotModel
from ..errors import ConfigError

DAMPING = 0.1  # lambda = DAMPING * error energy + 1e-6 (Sugihara-style)
SINGULAR_MARGIN = 1e-3
"""Unitless, relative: the Cholesky test of :meth:`IKSolver._singular_below` proves the
smallest singular value at least ``(1 + SINGULAR_MARGIN)`` times the threshold, far beyond
the rounding of either computation, so it never decides otherwise than the SVD."""
REASONS = ("ok", "unreachable", "joint-limit", "singular", "collision")
SAME_BRANCH = 1e-2  # rad: IK solutions closer than this in every joint are the same one (joint space: scale-free)
BRANCH_SEEDS = 32  # IK seeds searched for another branch of a pose (the reference, home, fixed random ones)


class IKResult(NamedTuple):
    """Outcome of one IK query.

    Attributes:
        success: a valid solution was found.
        q: (n,) the solution, or the best attempt when ``success`` is False.
        reason: one of ``REASONS``: ``ok``, ``unreachable`` (no configuration reaches the
            pose), ``joint-limit`` (only configurations outside the limits reach it),
            ``singular`` (every solution is below the singularity threshold),
            ``collision`` (every solution collides).
        pos_error: metres, ``rot_error``: radians, of ``q``.
        iterations: LM iterations over all seeds.
        singular_value: for ``singular``, the largest :meth:`IKSolver.singular_value` among
            the rejected solutions (unitless, against ``threshold``); NaN otherwise.
        threshold: the singularity threshold the solver applied (unitless).
        detail: on failure, the measured value against its threshold (e.g. ``singular value
            0.0031 < min_singular_value 0.005``); empty on success.
    """

    success: bool
    q: np.ndarray
    reason: str
    pos_error: float
    rot_error: float
    iterations: int
    singular_value: float = float("nan")
    threshold: float = float("nan")
    detail: str = ""


@dataclass(frozen=True)
class IKConfig:
    """Tolerances and effort of the solver.

    Attributes:
        pos_tol: metres; rot_tol: radians. ``bidemosyn robot check`` accepts 1 mm / 0.5 deg;
            the solver converges tighter by default.
        rot_weight: metres per radian weighting the orientation error against position
            inside the descent. It shapes the path to a solution, never which poses count
            as solved (``pos_tol`` and ``rot_tol`` decide). None: the workcell's
            ``validation.ik_rot_weight`` (default 0.3).
        max_iters: LM iterations per seed.
        n_seeds: seeds tried in total (the reference, home, then fixed random ones).
        max_solutions: when the reference seed itself fails, collect up to this many valid
            solutions from the other seeds and return the one nearest the reference.
        min_singular_value: unitless; a solution whose :meth:`IKSolver.singular_value` is
            below this counts as singular. None: the workcell's
            ``validation.min_singular_value`` (default 0.005).
        max_step: largest joint change (rad) of one iteration.
        seed: random seed of the fixed random seeds.
    """

    pos_tol: float = 1e-4
    rot_tol: float = 1e-3
    rot_weight: float | None = None
    max_iters: int = 80
    n_seeds: int = 20
    max_solutions: int = 1
    min_singular_value: float | None = None
    max_step: float = 1.0
    seed: int = 0

    def __post_init__(self) -> None:
        if self.pos_tol <= 0 or self.rot_tol <= 0:
            raise ConfigError(f"IKConfig: pos_tol and rot_tol must be positive (metres, radians), got {self.pos_tol}, {self.rot_tol}",
                              "pos_tol")
        if self.min_singular_value is not None and not self.min_singular_value >= 0:
            raise ConfigError(f"IKConfig: min_singular_value must be 0 (no bound) or positive (unitless), got {self.min_singular_value}",
                              "min_singular_value")
        if self.max_iters < 1 or self.n_seeds < 1 or self.max_solutions < 1:
            raise ConfigError("IKConfig: max_iters, n_seeds and max_solutions must be at least 1, "
                              f"got {self.max_iters}, {self.n_seeds}, {self.max_solutions}", "n_seeds")


class IKSolver:
    """IK for both arms of a :class:`RobotModel`; reuse one solver for many queries."""

    def __init__(self, robot: RobotModel, config: IKConfig = IKConfig()):
        self.robot, self.config = robot, config
        self.min_singular_value = (config.min_singular_value if config.min_singular_value is not None
                                   else robot.workcell.validation.min_singular_value)
        self.rot_weight = config.rot_weight if config.rot_weight is not None else robot.workcell.validation.ik_rot_weight
        self.model = robot.model
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = robot.qpos0
        rng = np.random.default_rng(config.seed)
        self._seeds = {a: [arm.random_q(rng) for _ in range(config.n_seeds)] for a, arm in robot.arms.items()}
        self._jacp = np.zeros((3, self.model.nv))
        self._jacr = np.zeros((3, self.model.nv))
        self._lm_buffers: dict[Arm, tuple] = {}
        self._J: dict[Arm, tuple] = {}  # per arm: :meth:`_jacobian`'s (6, n) buffer and its columns
        self._base_xyz: dict[Arm, list[float]] = {}  # per arm: its base origin (world, m) as Python floats
        self._gram: dict[Arm, tuple] = {}  # per arm: :meth:`_singular_below`'s Gram matrix and its diagonal

    def solve(
        self,
        arm: Arm,
        T_world_tcp: np.ndarray,
        q_ref: np.ndarray | None = None,
        is_free: Callable[[np.ndarray], bool] | None = None,
    ) -> IKResult:
        """Joint configuration of ``arm`` putting its TCP at ``T_world_tcp`` (4, 4).

        ``q_ref`` (n,) is tried first and the returned solution is the valid one nearest
        to it (default: home). ``is_free(q)`` optionally rejects colliding solutions.
        """
        a = self.robot.arms[Arm(arm)]
        cfg = self.config
        T_world_tcp = np.asarray(T_world_tcp, float)
        if T_world_tcp.shape != (4, 4):
            raise ConfigError(f"T_world_tcp must be (4, 4), got {T_world_tcp.shape}", "T_world_tcp")
        if q_ref is not None and np.shape(q_ref) != (a.n,):
            raise ConfigError(f"q_ref (the reference joint angles, e.g. a keypose's joints) must have the {a.n} joints of the {a.arm.value} arm, "
                              f"got shape {np.shape(q_ref)}", "q_ref")
        # clipped to the limits (np.clip's values, without its wrapper)
        q_ref = a.home if q_ref is None else np.minimum(np.maximum(np.asarray(q_ref, float), a.lower), a.upper)
        p_t = np.ascontiguousarray(T_world_tcp[:3, 3], dtype=float)
        quat_t = np.zeros(4)
        mujoco.mju_mat2Quat(quat_t, np.ascontiguousarray(T_world_tcp[:3, :3], dtype=float).ravel())
        base = self._base_xyz.get(a.arm)
        if base is None:
            base = self._base_xyz[a.arm] = a.T_world_base[:3, 3].tolist()
        if (dist := math.dist(p_t.tolist(), base)) > a.reach:
            return IKResult(False, q_ref.copy(), "unreachable", np.inf, np.inf, 0, threshold=self.min_singular_value,
                            detail=f"target {dist:.3f} m from the base, beyond the arm's reach bound {a.reach:.3f} m")
        found: list[tuple[np.ndarray, float, float]] = []  # (q, position error, rotation error)
        failures: list[str] = []
        singular_best = -np.inf
        best = (np.inf, q_ref, np.inf, np.inf)
        iters = 0
        for i, s in enumerate(itertools.islice(self._seed_order(a, q_ref), cfg.n_seeds)):
            q, ep, er, k = self._lm(a, p_t, quat_t, s, clamp=True)
            iters += k
            cost = ep + self.rot_weight * er
            if cost < best[0]:
                best = (cost, q, ep, er)
            if ep > cfg.pos_tol or er > cfg.rot_tol:
                continue
            sv = self._singular_below(a)  # _lm left the kinematics at q
            if sv is not None and sv < self.min_singular_value:
                failures.append("singular")
                singular_best = max(singular_best, sv)
                continue
            if is_free is not None and not is_free(q):
                failures.append("collision")
                continue
            found.append((q, ep, er))
            if i == 0 or len(found) >= cfg.max_solutions:
                break  # the reference seed's own solution is the continuous one
        if found:
            q, ep, er = found[0] if len(found) == 1 else min(found, key=lambda f: float(np.sum((f[0] - q_ref) ** 2)))
            return IKResult(True, q, "ok", ep, er, iters, threshold=self.min_singular_value)
        if failures:
            reason = "singular" if failures.count("singular") >= failures.count("collision") else "collision"
            sv = singular_best if reason == "singular" else float("nan")
            detail = (f"singular value {sv:.4g} < min_singular_value {self.min_singular_value:g} (unitless)" if reason == "singular"
                      else f"every solution collides ({failures.count('collision')} found)")
            return IKResult(False, best[1], reason, best[2], best[3], iters, sv, self.min_singular_value, detail)
        # nothing converged inside the limits: does anything converge outside them?
        reason = "unreachable"
        detail = (f"no seed converged: best position error {best[2]:.4g} m (pos_tol {cfg.pos_tol:g} m), "
                  f"rotation error {best[3]:.4g} rad (rot_tol {cfg.rot_tol:g} rad)")
        for s in itertools.islice(self._seed_order(a, q_ref), min(3, cfg.n_seeds)):
            q_free, ep, er, k = self._lm(a, p_t, quat_t, s, clamp=False)
            iters += k
            if ep <= cfg.pos_tol and er <= cfg.rot_tol:
                reason, detail = "joint-limit", _beyond_limits(a, q_free)
                break
        return IKResult(False, best[1], reason, best[2], best[3], iters, threshold=self.min_singular_value, detail=detail)

    def _seed_order(self, a: ArmModel, q_ref: np.ndarray) -> Iterator[np.ndarray]:
        """The LM seeds in order: ``q_ref``, home (unless it is ``q_ref``), the fixed random ones."""
        yield q_ref
        if not np.array_equal(q_ref, a.home):
            yield a.home
        yield from self._seeds[a.arm]

    def singular_value(self, a: ArmModel, q: np.ndarray) -> float:
        """The singularity measure at ``q`` (n,): the smallest singular value of the (6, n)
        TCP Jacobian with its position rows divided by ``a.reach`` (unitless; 0 at a
        singularity, unchanged when the whole robot is scaled)."""
        self.data.qpos[a.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self._singular_here(a)

    def _singular_here(self, a: ArmModel) -> float:
        """:meth:`singular_value` at the configuration of the last ``mj_kinematics``."""
        J = self._jacobian(a)
        J[:3] /= a.reach
        return float(np.linalg.svd(J, compute_uv=False)[-1])

    def _singular_below(self, a: ArmModel) -> float | None:
        """:meth:`_singular_here` where it may be below ``min_singular_value``; None where
        it cannot be. The test needs no SVD: the smallest singular value s of the (6, n)
        scaled Jacobian J is at least t when G - t^2 I is positive definite, G the smaller
        Gram matrix (J J^T (6, 6) for n >= 6, else J^T J (n, n)), which a Cholesky
        factorisation shows. t is the threshold times ``1 + SINGULAR_MARGIN``; where the
        factorisation fails the SVD decides, as :meth:`_singular_here`."""
        t = self.min_singular_value
        if not t > 0:
            return None  # a singular value is never negative
        J = self._jacobian(a)
        J[:3] /= a.reach
        G = self._gram.get(a.arm)
        if G is None:
            m = min(6, a.n)
            G = self._gram[a.arm] = (np.empty((m, m)), np.arange(m) * (m + 1))
        G, diag = G
        if a.n >= 6:
            mujoco.mju_mulMatMatT(G, J, J)
        else:
            mujoco.mju_mulMatTMat(G, J, J)
        s2 = (t * (1.0 + SINGULAR_MARGIN)) ** 2
        G.flat[diag] -= s2
        if mujoco.mju_cholFactor(G, 1e-3 * s2) == len(G):
            return None  # every pivot of G - s2 I is positive: no singular value below t
        return float(np.linalg.svd(J, compute_uv=False)[-1])

    def manipulability(self, a: ArmModel, q: np.ndarray) -> float:
        """Yoshikawa's measure sqrt(det(J J^T)) of the (6, n) TCP Jacobian at ``q``
        (sqrt(det(J^T J)) for arms with fewer than 6 joints). Its unit depends on the arm's
        size (m^3 for 6 joints); the threshold uses :meth:`singular_value` instead."""
        self.data.qpos[a.qpos_adr] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self._manipulability_here(a)

    def _manipulability_here(self, a: ArmModel) -> float:
        """:meth:`manipulability` at the configuration of the last ``mj_kinematics``."""
        J = self._jacobian(a)
        M = J @ J.T if a.n >= 6 else J.T @ J
        return float(np.sqrt(max(np.linalg.det(M), 0.0)))

    # -- internals ------------------------------------------------------------------------
    def _jacobian(self, a: ArmModel) -> np.ndarray:
        """(6, n) TCP Jacobian (linear rows first, world frame); needs mj_kinematics. The
        array is the solver's own buffer, overwritten by the next call."""
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_jacSite(self.model, self.data, self._jacp, self._jacr, a.tcp_site)
        buf = self._J.get(a.arm)
        if buf is None:
            J, cols = np.empty((6, a.n)), _columns(a.dof_adr)
            buf = self._J[a.arm] = (J, J[:3], J[3:], self._jacp[:, cols], self._jacr[:, cols], cols)
        J, J_pos, J_rot, jp_cols, jr_cols, cols = buf
        if isinstance(cols, slice):  # views of the (3, nv) Jacobians' arm columns
            np.copyto(J_pos, jp_cols)
            np.copyto(J_rot, jr_cols)
        else:
            J[:3], J[3:] = self._jacp[:, cols], self._jacr[:, cols]
        return J

    def _make_lm_buffers(self, a: ArmModel) -> tuple:
        """The work arrays and ``data`` views of :meth:`_lm` for arm ``a``, made once per arm
        (every one is fully overwritten before it is read in each iteration)."""
        n, d = a.n, self.data
        H = np.empty((n, n))
        e = np.zeros(6)
        J = np.empty((6, n))
        cols, qcols = _columns(a.dof_adr), _columns(a.qpos_adr)
        qview = d.qpos[qcols] if isinstance(qcols, slice) else None
        # views of the arm's columns of the (3, nv) Jacobians (fancy indexing would copy: None)
        jp_cols = self._jacp[:, cols] if isinstance(cols, slice) else None
        jr_cols = self._jacr[:, cols] if isinstance(cols, slice) else None
        limits = list(zip(a.lower.tolist(), a.upper.tolist()))  # (lower, upper) per joint, Python floats
        return (J, J[:3], J[3:], jp_cols, jr_cols, H, H.reshape(-1), np.eye(n).reshape(-1), np.zeros(n), np.zeros(n), e,
                e[:3], e[3:], np.zeros(4), np.zeros(4), np.zeros(4), cols, qview, qcols, d.site_xpos[a.tcp_site],
                d.site_xmat[a.tcp_site], limits)

    def _lm(
        self, a: ArmModel, p_t: np.ndarray, quat_t: np.ndarray, seed: np.ndarray, clamp: bool
    ) -> tuple[np.ndarray, float, float, int]:
        """One LM descent from ``seed``: (q, position error, rotation error, iterations).

        Written for speed: every buffer and view is prepared once and the loop calls
        MuJoCo's small-matrix routines (cheaper than numpy for 6 x 6 work). The joint limits
        are tested only once the steps taken since the last test add up to the distance
        that ``q`` then had to its nearest limit (no joint can have crossed one before)."""
        cfg, m, d = self.config, self.model, self.data
        rw = self.rot_weight
        bufs = self._lm_buffers.get(a.arm)
        if bufs is None:
            bufs = self._lm_buffers[a.arm] = self._make_lm_buffers(a)
        (J, J_pos, J_rot, jp_cols, jr_cols, H, H_flat, eye, g, dq, e, ep, er, quat, qneg, qerr, cols, qview, qcols,
         xpos, xmat, limits) = bufs
        jp, jr = self._jacp, self._jacr
        site = a.tcp_site
        q = np.array(seed, float)
        ep2 = er2 = np.inf
        best, stall, k = np.inf, 0, 0
        pos2, rot2, rw2 = cfg.pos_tol**2, cfg.rot_tol**2, rw * rw
        max_step = cfg.max_step
        # how far q may still move (sum of step norms, rad) before a joint can reach a limit
        room = _room(q, limits) if clamp else np.inf
        if not room >= 0.0:  # a seed outside its limits: tested after the first step, as every step
            room = 0.0
        for k in range(1, cfg.max_iters + 1):
            if qview is not None:
                mujoco.mju_copy(qview, q)
            else:
                d.qpos[qcols] = q
            mujoco.mj_kinematics(m, d)
            mujoco.mju_mat2Quat(quat, xmat)
            mujoco.mju_negQuat(qneg, quat)
            mujoco.mju_mulQuat(qerr, quat_t, qneg)
            mujoco.mju_quat2Vel(er, qerr, 1.0)
            mujoco.mju_sub3(ep, p_t, xpos)
            ep2, er2 = mujoco.mju_dot3(ep, ep), mujoco.mju_dot3(er, er)
            if ep2 <= pos2 and er2 <= rot2:
                return q, ep2**0.5, er2**0.5, k
            energy = 0.5 * (ep2 + rw2 * er2)
            if energy < best * 0.999:
                best, stall = energy, 0
            else:
                stall += 1
                if stall > 8:
                    break
            mujoco.mju_scl3(er, er, rw)
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, jp, jr, site)
            if jp_cols is not None:
                np.copyto(J_pos, jp_cols)
                np.multiply(jr_cols, rw, out=J_rot)
            else:
                J_pos[:] = jp[:, cols]
                np.multiply(jr[:, cols], rw, out=J_rot)
            mujoco.mju_mulMatTMat(H, J, J)
            mujoco.mju_addToScl(H_flat, eye, DAMPING * energy + 1e-6)
            mujoco.mju_mulMatTVec(g, J, e)
            mujoco.mju_cholFactor(H, 0.0)
            mujoco.mju_cholSolve(dq, H, g)
            step = mujoco.mju_norm(dq)
            if step > max_step:
                mujoco.mju_scl(dq, dq, max_step / step)
                step = max_step
            mujoco.mju_addTo(q, dq)
            room -= step * (1.0 + 1e-9) + 1e-12  # |dq_i| <= ||dq||, and the rounding of the addition
            if not room > 0.0:
                room = _room(q, limits)
                if not room >= 0.0:  # a joint outside its limits (or a NaN joint, which stays)
                    _wrap_clamp(q, limits, a.hinge)
                    room = _room(q, limits)
        return q, ep2**0.5, er2**0.5, k


def _room(q: np.ndarray, limits: list[tuple[float, float]]) -> float:
    """Radians (metres for a slide joint): the signed distance of ``q`` (n,) to its nearest
    joint limit (``limits``: (lower, upper) per joint), negative when a joint lies outside
    its limits, NaN for a NaN joint. Python floats: cheaper than numpy for a few joints."""
    room = math.inf
    for v, (lo, hi) in zip(q.tolist(), limits):
        d = min(v - lo, hi - v)
        if not d >= room:
            room = d
    return room


def _beyond_limits(a: ArmModel, q: np.ndarray) -> str:
    """Which joints of the unconstrained solution ``q`` (n,) lie outside their limits (a
    hinge counted at its nearest turn), as measured value against the limits."""
    q = np.array(q, float)
    parts = []
    for i in range(a.n):
        v = q[i]
        if a.hinge[i]:
            for turn in (0.0, -2 * np.pi, 2 * np.pi):
                if a.lower[i] <= v + turn <= a.upper[i]:
                    v += turn
                    break
        if not a.lower[i] - 1e-9 <= v <= a.upper[i] + 1e-9:
            parts.append(f"joint '{a.joints[i]}' at {v:.3f}, limits [{a.lower[i]:.3f}, {a.upper[i]:.3f}]")
    return "; ".join(parts) or "the solution lies outside the joint limits"


def _wrap_clamp(q: np.ndarray, limits: list[tuple[float, float]], hinge: np.ndarray) -> None:
    """Bring ``q`` into its ``limits`` ((lower, upper) per joint) in place: a hinge angle past
    a limit first tries the same angle one turn the other way (identical FK), then is
    clamped. A NaN joint stays NaN."""
    for i, (v, (lo, hi)) in enumerate(zip(q.tolist(), limits)):
        if v > hi or v < lo:
            if hinge[i]:
                turned = v + (-2 * np.pi if v > hi else 2 * np.pi)
                if lo <= turned <= hi:
                    q[i] = turned
                    continue
            q[i] = min(max(v, lo), hi)


def _columns(adr: np.ndarray) -> slice | np.ndarray:
    """A slice when the addresses are contiguous (cheaper indexing), else the array."""
    if len(adr) and np.all(np.diff(adr) == 1):
        return slice(int(adr[0]), int(adr[-1]) + 1)
    return adr


def other_solutions(solver: "IKSolver", arm: Arm, T_world_tcp: np.ndarray, q_ref: np.ndarray,
                    known: list[np.ndarray], count: int, is_free: Callable[[np.ndarray], bool]) -> Iterator[np.ndarray]:
    """Up to ``count`` more IK solutions (n,) of ``T_world_tcp`` (4, 4), one per search of
    ``solver`` (its seed order from ``q_ref``): each passes ``is_free`` (joints -> bool) and
    lies :data:`SAME_BRANCH` or more from every solution in ``known``, to which it is then
    appended (so the next search finds yet another branch). Stops at a search that finds none."""
    def new_and_free(q: np.ndarray) -> bool:
        return all(np.abs(q - t).max() >= SAME_BRANCH for t in known) and is_free(q)

    for _ in range(count):
        res = solver.solve(arm, T_world_tcp, q_ref, is_free=new_and_free)
        if not res.success:
            return
        q = np.asarray(res.q, float)
        known.append(q)
        yield q
