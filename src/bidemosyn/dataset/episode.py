"""One synthesized demonstration (an :class:`Episode`) or one refusal (a :class:`Rejection`).

An episode is what the pipeline hands to :class:`~bidemosyn.dataset.writer.DatasetWriter`:
the capture it came from, the FPS-sampled object point cloud, the adapted keyposes (world
frame, every arm state with joints) and the dense joint trajectory that joins them.
:func:`episode_arrays` turns it into the per-keypose arrays every format stores.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..demo import ARMS, Keypose
from .features import BIMANUAL_ACTION_DIM, STATE_DIM, keypose_actions, keypose_states
from ..geometry import T_to_pose7

POINT_DIM = 6  # xyz (world, metres) + rgb in [0, 1]


@dataclass(frozen=True)
class Episode:
    """An accepted demonstration synthesized from one capture.

    Attributes:
        capture: the capture dir name (the key of its ``episodes.jsonl`` line).
        task: task name, e.g. ``"pouring"``.
        point_cloud: (P, 6) float32, xyz in the world frame (m) and rgb in [0, 1], already
            FPS-sampled (see :func:`~bidemosyn.dataset.fps.fps_sample`).
        keyposes: K adapted keyposes, world frame; each :class:`~bidemosyn.demo.ArmState`
            carries its (J,) joints.
        dense_joints: (T, 2*J) joint trajectory, left arm's J joints then the right's,
            sampled every ``dense_dt`` seconds.
        dense_gripper: (T, 2) gripper commands (left, right), 0 open, 1 closed.
        dense_dt: time step of the dense trajectory (s).
        objects: ``{name: {"pose": pose7 list, "T_demo_capture": 4x4 list}}``.
        meta: free JSON-able metadata (``"cell"``, ``"grid"``, ``"instances"``, ``"seed_demo"``...).
        timing_ms: per-stage wall time of the pipeline for this capture (ms).
        start: the robot's state when the scene was captured (TCP poses, open grippers,
            joints), the state the episode starts from; None means the first keypose.
    """

    capture: str
    task: str
    point_cloud: np.ndarray
    keyposes: list[Keypose]
    dense_joints: np.ndarray
    dense_gripper: np.ndarray
    dense_dt: float
    objects: dict[str, dict[str, Any]] = field(default_factory=dict)
    meta: dict[str, Any] = field(default_factory=dict)
    timing_ms: dict[str, float] = field(default_factory=dict)
    start: Keypose | None = None


class Rejection(NamedTuple):
    """A capture that produced no episode: the ``stage`` that refused it and why.

    ``reason`` is a short stable code (``"ik_unreachable"``), ``detail`` free text.
    """

    capture: str
    stage: str
    reason: str
    detail: str = ""
    objects: dict[str, dict[str, Any]] = {}
    timing_ms: dict[str, float] = {}
    meta: dict[str, Any] = {}


class EpisodeArrays(NamedTuple):
    """The arrays of one episode as every format stores them (K keyposes, J joints per arm).

    point_cloud (P, 6), state (K, 26), action (K, 14), tcp_pose (K, 2, 7) world pose7 per
    arm, gripper (K, 2) commands, joints (K, 2, J), dense_joints (T, 2, J), dense_gripper
    (T, 2); all float32.
    """

    point_cloud: np.ndarray
    state: np.ndarray
    action: np.ndarray
    tcp_pose: np.ndarray
    gripper: np.ndarray
    joints: np.ndarray
    dense_joints: np.ndarray
    dense_gripper: np.ndarray


class EpisodeProblem(ValueError):
    """An episode that cannot be stored; ``field`` names the culprit."""

    def __init__(self, field: str, message: str):
        self.field = field
        super().__init__(f"{field}: {message}")


def episode_arrays(ep: Episode) -> EpisodeArrays:
    """Check ``ep`` and build its arrays; raises :class:`EpisodeProblem` naming the field."""
    if not isinstance(ep.capture, str) or not ep.capture or "/" in ep.capture or ep.capture.startswith("."):
        raise EpisodeProblem("capture", f"expected a capture dir name, got {ep.capture!r}")
    pc = _finite(ep.point_cloud, "point_cloud")
    if pc.ndim != 2 or pc.shape[1] != POINT_DIM or pc.shape[0] == 0:
        raise EpisodeProblem("point_cloud", f"expected shape (P, {POINT_DIM}) with P > 0, got {pc.shape}")
    if not isinstance(ep.keyposes, (list, tuple)) or len(ep.keyposes) == 0:
        raise EpisodeProblem("keyposes", "expected a non-empty list of Keypose")
    joints, grip, tcp = [], [], []
    for k, kp in enumerate(ep.keyposes):
        if not isinstance(kp, Keypose):
            raise EpisodeProblem(f"keyposes[{k}]", f"expected a Keypose, got {type(kp).__name__}")
        row_j, row_g, row_p = [], [], []
        for arm in ARMS:
            st = kp.arm(arm)
            if st.joints is None:
                raise EpisodeProblem(f"keyposes[{k}].{arm.value}.joints", "missing (every arm state needs joints)")
            row_j.append(_finite(st.joints, f"keyposes[{k}].{arm.value}.joints").ravel())
            row_p.append(T_to_pose7(_finite(st.T_world_tcp, f"keyposes[{k}].{arm.value}.T_world_tcp")))
            row_g.append(float(st.gripper))
        if row_j[0].shape != row_j[1].shape or (joints and row_j[0].shape != joints[0][0].shape):
            raise EpisodeProblem(f"keyposes[{k}]", "every arm state must have the same number of joints")
        joints.append(row_j), grip.append(row_g), tcp.append(row_p)
    J = joints[0][0].shape[0]
    dj = _finite(ep.dense_joints, "dense_joints")
    if dj.ndim != 2 or dj.shape[1] != 2 * J or dj.shape[0] == 0:
        raise EpisodeProblem("dense_joints", f"expected shape (T, {2 * J}) with T > 0, got {dj.shape}")
    dg = _finite(ep.dense_gripper, "dense_gripper")
    if dg.shape != (dj.shape[0], 2):
        raise EpisodeProblem("dense_gripper", f"expected shape ({dj.shape[0]}, 2), got {dg.shape}")
    if not (isinstance(ep.dense_dt, (int, float)) and np.isfinite(ep.dense_dt) and ep.dense_dt > 0):
        raise EpisodeProblem("dense_dt", f"expected a positive number of seconds, got {ep.dense_dt!r}")
    if ep.start is not None and not isinstance(ep.start, Keypose):
        raise EpisodeProblem("start", f"expected a Keypose or None, got {type(ep.start).__name__}")
    state = keypose_states(ep.keyposes, ep.start)
    action = keypose_actions(ep.keyposes, ep.start)
    assert state.shape[1] == STATE_DIM and action.shape[1] == BIMANUAL_ACTION_DIM
    f32 = np.float32
    return EpisodeArrays(
        point_cloud=pc.astype(f32),
        state=state.astype(f32),
        action=action.astype(f32),
        tcp_pose=np.asarray(tcp, f32),
        gripper=np.asarray(grip, f32),
        joints=np.asarray(joints, f32),
        dense_joints=dj.astype(f32).reshape(-1, 2, J),
        dense_gripper=dg.astype(f32),
    )


def _finite(value: Any, name: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise EpisodeProblem(name, "expected an array of numbers") from None
    if not np.all(np.isfinite(arr)):
        raise EpisodeProblem(name, "contains NaN or infinite values")
    return arr
