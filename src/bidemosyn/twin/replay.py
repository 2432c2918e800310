"""Replay synthesized episodes in the scenes of their captures (``twin replay``).

A twin capture's ``meta.json`` (instances, placement and distractors; ``gt.json`` as a
fallback) rebuilds the exact scene, its distractors as physical bodies; the episode's keyposes are executed and the task's checker judges the result.
A stored episode is replayed as it was validated: each keypose's IK is solved nearest to the
episode's own joints there (the validated IK branch), and the moves between keyposes follow
the episode's dense joint trajectory (planned detours included), all under the twin's physics
and contact checks.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..dataset.reader import open_dataset
from ..demo import ArmState, Keypose
from ..errors import InputError
from ..geometry import pose7_to_T
from .executor import ExecutionResult, execute
from .groundtruth import SceneArgs, scene_args_from_capture, scene_args_from_meta
from .scene import build_scene
from .tasks import get_task
from .tasks.base import Task


def replay_episode(task: Task | str, capture_dir: str | Path, keyposes: Sequence[Keypose],
                   via: Sequence[np.ndarray | None] | None = None) -> ExecutionResult:
    """Execute ``keyposes`` (with ``via`` joint points per keypose, see
    :func:`episode_via`) in the twin scene of ``capture_dir``; ``success`` is set on the result."""
    task = get_task(task) if isinstance(task, str) else task
    args = scene_args_from_capture(capture_dir)
    if args.task != task.name:
        raise InputError(f"capture is of task {args.task!r}, not {task.name!r}", Path(capture_dir) / "meta.json", "task")
    return _execute_judged(task, args, keyposes, via)


def _execute_judged(task: Task, args: SceneArgs, keyposes: Sequence[Keypose],
                    via: Sequence[np.ndarray | None] | None) -> ExecutionResult:
    """Build the scene of ``args`` (its distractors included), execute ``keyposes`` along
    ``via`` and set ``success`` from the task's checker."""
    scene = build_scene(task, args.instances, args.placement, platform=args.platform, distractors=args.distractors)
    res = execute(scene, keyposes, via=via)
    return res._replace(success=res.ok and task.check_success(scene))


def episode_keyposes(tcp_pose: np.ndarray, gripper: np.ndarray, joints: np.ndarray | None = None) -> list[Keypose]:
    """Keyposes from a stored episode: ``tcp_pose`` (K, 2, 7) world pose7 of (left, right),
    ``gripper`` (K, 2) commands (rounded to 0/1) and, when given, the validated ``joints``
    (K, 2, J), which the executor's IK then stays nearest to."""
    tcp_pose, gripper = np.asarray(tcp_pose, float), np.asarray(gripper, float)
    if tcp_pose.ndim != 3 or tcp_pose.shape[1:] != (2, 7) or gripper.shape != tcp_pose.shape[:2]:
        raise InputError(f"expected tcp_pose (K, 2, 7) and gripper (K, 2), got {tcp_pose.shape} and {gripper.shape}")
    if joints is not None:
        joints = np.asarray(joints, float)
        if joints.ndim != 3 or joints.shape[:2] != tcp_pose.shape[:2]:
            raise InputError(f"expected joints (K, 2, J) with K = {len(tcp_pose)}, got {joints.shape}")
    q = (lambda k, i: None) if joints is None else (lambda k, i: joints[k, i])
    return [Keypose(float(k), ArmState(pose7_to_T(p[0]), int(round(g[0])), q(k, 0)),
                    ArmState(pose7_to_T(p[1]), int(round(g[1])), q(k, 1)))
            for k, (p, g) in enumerate(zip(tcp_pose, gripper))]


def episode_via(joints: np.ndarray, dense_joints: np.ndarray | None) -> list[np.ndarray | None] | None:
    """Per keypose, the dense trajectory's joints (M, 2 J) (left then right) strictly between
    the previous keypose and it: the validated path, planned detours included. ``joints``
    (K, 2, J) per keypose, ``dense_joints`` (T, 2, J) or None (then None: straight moves).
    The dense trajectory runs from keypose 0 and passes through every keypose's joints."""
    if dense_joints is None or len(dense_joints) == 0:
        return None
    K, dense = len(joints), np.asarray(dense_joints, float).reshape(len(dense_joints), -1)
    kj = np.asarray(joints, float).reshape(K, -1)
    via: list[np.ndarray | None] = [None]
    i = int(np.argmin(np.abs(dense - kj[0]).max(axis=1)))
    for k in range(1, K):
        rest = np.abs(dense[i:] - kj[k]).max(axis=1)
        j = i + int(np.argmax(rest < 1e-3)) if np.any(rest < 1e-3) else None
        if j is None:  # the dense trajectory does not reach this keypose: move straight from here on
            return via + [None] * (K - k)
        via.append(dense[i + 1 : j] if j > i + 1 else None)
        i = j
    return via


def episode_plan(ep: Any) -> tuple[list[Keypose], list[np.ndarray | None] | None]:
    """(keyposes with their joints, via points) of a stored episode (``dataset.reader``'s
    episode: ``tcp_pose``, ``gripper``, ``joints``, ``dense_joints``), for :func:`execute`."""
    return episode_keyposes(ep.tcp_pose, ep.gripper, ep.joints), episode_via(ep.joints, ep.dense_joints)


@dataclass
class ReplayReport:
    """Outcome of replaying a dataset: per task counts and the failures with their reasons."""

    episodes: int = 0
    succeeded: int = 0
    by_task: dict[str, dict[str, float]] = field(default_factory=dict)
    failures: list[dict[str, str]] = field(default_factory=list)

    def add(self, task: str, capture: str, res: ExecutionResult) -> None:
        self.episodes += 1
        t = self.by_task.setdefault(task, {"episodes": 0, "succeeded": 0, "rate": 0.0})
        t["episodes"] += 1
        if res.success:
            self.succeeded += 1
            t["succeeded"] += 1
        else:
            reason = res.reason or "task not achieved"
            self.failures.append({"capture": capture, "reason": reason + (f": {res.detail}" if res.detail else "")})
        t["rate"] = t["succeeded"] / t["episodes"]

    def to_json(self) -> dict[str, Any]:
        rate = self.succeeded / self.episodes if self.episodes else 0.0
        return {"episodes": self.episodes, "succeeded": self.succeeded, "rate": rate, "by_task": self.by_task,
                "failures": self.failures}


def replay_dataset(dataset: str | Path, captures: str | Path | None = None,
                   progress: Callable[[int, int], None] | None = None) -> ReplayReport:
    """Execute every stored (accepted) episode of a dataset in the twin scene of its capture,
    along its validated joints (see the module doc).

    The scene comes from ``captures/<capture>/`` when ``captures`` is given, else from the
    episode's stored capture meta (task, instances, placement)."""
    report = ReplayReport()
    with open_dataset(dataset) as ds:
        n = len(ds)
        for i in range(n):
            ep = ds.episode(i)
            if captures is not None:
                args = scene_args_from_capture(Path(captures) / ep.capture)
            else:
                args = scene_args_from_meta(ep.meta or {}, Path(dataset))
            report.add(args.task, ep.capture, _execute_judged(get_task(args.task), args, *episode_plan(ep)))
            if progress is not None:
                progress(i + 1, n)
    return report
