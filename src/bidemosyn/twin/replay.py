"""Replay synthesized episodes in the scenes of their captures (``twin replay``).

A twin capture's ``meta.json`` (instances and placement; ``gt.json`` as a fallback) rebuilds
the exact scene; the episode's keyposes are executed and the task's checker judges the result.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ..demo import ArmState, Keypose
from ..errors import InputError
from ..geometry import pose7_to_T
from .executor import ExecutionResult, execute
from .groundtruth import scene_args_from_capture, scene_args_from_meta
from .scene import build_scene
from .tasks import get_task
from .tasks.base import Task


def replay_episode(task: Task | str, capture_dir: str | Path, keyposes: Sequence[Keypose]) -> ExecutionResult:
    """Execute ``keyposes`` in the twin scene of ``capture_dir``; ``success`` is set on the result."""
    task = get_task(task) if isinstance(task, str) else task
    name, instances, placement, platform = scene_args_from_capture(capture_dir)
    if name != task.name:
        raise InputError(f"capture is of task {name!r}, not {task.name!r}", Path(capture_dir) / "meta.json", "task")
    scene = build_scene(task, instances, placement, platform=platform)
    res = execute(scene, keyposes)
    return res._replace(success=res.ok and task.check_success(scene))


def episode_keyposes(tcp_pose: np.ndarray, gripper: np.ndarray) -> list[Keypose]:
    """Keyposes from a stored episode: ``tcp_pose`` (K, 2, 7) world pose7 of (left, right),
    ``gripper`` (K, 2) commands (rounded to 0/1)."""
    tcp_pose, gripper = np.asarray(tcp_pose, float), np.asarray(gripper, float)
    if tcp_pose.ndim != 3 or tcp_pose.shape[1:] != (2, 7) or gripper.shape != tcp_pose.shape[:2]:
        raise InputError(f"expected tcp_pose (K, 2, 7) and gripper (K, 2), got {tcp_pose.shape} and {gripper.shape}")
    return [Keypose(float(k), ArmState(pose7_to_T(p[0]), int(round(g[0]))), ArmState(pose7_to_T(p[1]), int(round(g[1]))))
            for k, (p, g) in enumerate(zip(tcp_pose, gripper))]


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
    """Execute every stored (accepted) episode of a dataset in the twin scene of its capture.

    The scene comes from ``captures/<capture>/`` when ``captures`` is given, else from the
    episode's stored capture meta (task, instances, placement)."""
    from ..dataset.reader import open_dataset

    report = ReplayReport()
    with open_dataset(dataset) as ds:
        n = len(ds)
        for i in range(n):
            ep = ds.episode(i)
            if captures is not None:
                name, instances, placement, platform = scene_args_from_capture(Path(captures) / ep.capture)
            else:
                name, instances, placement, platform = scene_args_from_meta(ep.meta or {}, Path(dataset))
            task = get_task(name)
            scene = build_scene(task, instances, placement, platform=platform)
            res = execute(scene, episode_keyposes(ep.tcp_pose, ep.gripper))
            report.add(name, ep.capture, res._replace(success=res.ok and task.check_success(scene)))
            if progress is not None:
                progress(i + 1, n)
    return report
