"""The twin's tasks by name: ``get_task("plugpen" | "pouring" | "unscrew")``."""

from __future__ import annotations

from ...errors import UnknownNameError
from .base import Anchor, Script, Task, TaskObject


def _registry() -> dict[str, type[Task]]:
    from .plugpen import PlugPen

    out: dict[str, type[Task]] = {PlugPen.name: PlugPen}
    try:
        from .pouring import Pouring
        out[Pouring.name] = Pouring
    except ImportError:
        pass
    try:
        from .unscrew import Unscrew
        out[Unscrew.name] = Unscrew
    except ImportError:
        pass
    return out


def task_names() -> list[str]:
    return sorted(_registry())


def get_task(name: str) -> Task:
    """The task called ``name``; unknown names raise :class:`UnknownNameError` listing the valid ones."""
    reg = _registry()
    if name not in reg:
        raise UnknownNameError("task", name, reg)
    return reg[name]()


__all__ = ["Anchor", "Script", "Task", "TaskObject", "get_task", "task_names"]
