"""Replay a synthesized episode in the scene of its capture (for ``twin replay``).

The capture dir's ``meta.json`` and ``gt.json`` (twin captures only) rebuild the exact scene;
the episode's keyposes are executed and the task's checker judges the result.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..demo import Keypose
from ..errors import InputError
from .executor import ExecutionResult, execute
from .groundtruth import scene_args_from_capture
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
