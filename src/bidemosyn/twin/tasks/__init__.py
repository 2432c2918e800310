"""The twin's tasks by name (docs/tasks.md): ``get_task("pouring")``; :data:`TASKS` is the
registry, one :class:`~.base.Task` subclass per module."""

from __future__ import annotations

from ...errors import UnknownNameError
from .base import Anchor, Script, Task, TaskObject
from .inserting import Inserting
from .plugpen import PlugPen
from .pouring import Pouring
from .pressing import Pressing
from .reorient import Reorient
from .reorient_unscrew import ReorientUnscrew
from .unscrew import Unscrew
from .unscrew_pouring import UnscrewPouring

TASKS: dict[str, type[Task]] = {
    t.name: t for t in (PlugPen, Pouring, Unscrew, Inserting, Pressing, Reorient, ReorientUnscrew, UnscrewPouring)
}
"""Task name (the CLI's ``--task``) -> its class."""


def task_names() -> list[str]:
    return sorted(TASKS)


def get_task(name: str) -> Task:
    """The task called ``name``; unknown names raise :class:`UnknownNameError` listing the valid ones."""
    if name not in TASKS:
        raise UnknownNameError("task", name, TASKS)
    return TASKS[name]()


__all__ = ["TASKS", "Anchor", "Script", "Task", "TaskObject", "get_task", "task_names"]
