"""What every twin task provides: objects and their instance splits, the grid protocol,
the scripted one-shot demo, the physical success checker and the oracle re-targeting."""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from ...demo import Arm, Keypose
from ..grid import Grid
from ..scene_model import ObjectPlacement, Scene
from ...errors import ConfigError

SPLITS = ("id", "ood")


@dataclass(frozen=True)
class TaskObject:
    """One task object. ``arm`` first grasps or acts on it; ``side`` is its half of the
    workspace (``all`` for single-object tasks); ``demo`` is its demo placement."""

    name: str
    category: str
    prompt: str
    arm: Arm
    symmetry: str
    rests: str
    default: str
    id: tuple[str, ...]
    ood: tuple[str, ...]
    side: str
    demo: ObjectPlacement

    def __post_init__(self) -> None:
        if self.default not in self.id:
            raise ConfigError(f"object {self.name!r}: default instance {self.default!r} must be in the id split", "default")
        if set(self.id) & set(self.ood):
            raise ConfigError(f"object {self.name!r}: id and ood instances must not overlap", "ood")
        if self.symmetry not in ("none", "axial") or self.rests not in ("upright", "lying"):
            raise ConfigError(f"object {self.name!r}: symmetry must be none|axial, rests upright|lying", "symmetry")

    def split(self, split: str) -> tuple[str, ...]:
        if split not in SPLITS:
            from ...errors import UnknownNameError

            raise UnknownNameError("split", split, SPLITS)
        return self.id if split == "id" else self.ood


class Anchor(NamedTuple):
    """How the oracle re-targets one arm at one keypose: ``kind`` is ``world`` (keep the
    demo pose), ``object`` (follow ``name`` by Eq. 11) or a task-specific kind."""

    kind: str
    name: str = ""


class Script(NamedTuple):
    """A scripted demo: keyposes (world frame) and, per keypose, the (left, right) anchors."""

    keyposes: list[Keypose]
    anchors: list[tuple[Anchor, Anchor]]


class Task(ABC):
    """A twin task. Subclasses set the class attributes and implement the abstract methods."""

    name: str
    objects: tuple[TaskObject, ...]
    grid: Grid
    orientations_deg: tuple[float, ...] = (0.0,)
    success_rule: str = ""
    scale_together: tuple[tuple[str, ...], ...] = ()
    """Groups of objects that the twin scales by one factor when it fits them to a workcell's
    grippers (:mod:`bidemosyn.twin.tasks.object_fit`): objects that meet each other."""

    def object(self, name: str) -> TaskObject:
        for o in self.objects:
            if o.name == name:
                return o
        from ...errors import UnknownNameError

        raise UnknownNameError(f"object of task {self.name}", name, [o.name for o in self.objects])

    def default_instances(self) -> dict[str, str]:
        return {o.name: o.default for o in self.objects}

    def default_placement(self) -> dict[str, ObjectPlacement]:
        return {o.name: o.demo for o in self.objects}

    def placement_yaw(self, workcell: Any, name: str) -> float:
        """Radians added to object ``name``'s yaw wherever the twin places it on ``workcell``
        (the demo placement and every sampled scene): 0 unless a task's grasp turns with the
        workcell and the object must turn with it (pouring's bottle pinch)."""
        return 0.0

    def grasps(self, instances: Mapping[str, Any]) -> list[tuple[str, str, float]]:
        """``(object, arm, width)`` of every grasp the script makes, ``width`` (m) across which
        that arm's fingers close: by default each object's first arm across the instance's
        ``grasp_width`` (objects with none are not held). Tasks that grasp a part (a cap
        twisted by the other hand) add it."""
        out = []
        for o in self.objects:
            width = instances[o.name].grasp_width
            if width is not None:
                out.append((o.name, o.arm.value, float(width)))
        return out

    @property
    def randomises_orientation(self) -> bool:
        return len(self.orientations_deg) > 1

    def add_extras(self, spec: Any, workcell: Any, handles: dict, places: dict) -> list[str]:
        """Add task bodies other than the objects (e.g. liquid); returns particle body names."""
        return []

    def attach(self, scene: Scene) -> None:
        """Install per-step object physics on the compiled ``scene`` (``scene.hooks``)."""

    def task_yaml(self) -> dict[str, Any]:
        """The ``task.yaml`` of a demo dir: category-level knowledge only."""
        return {
            "format": "bidemosyn.task/1",
            "task": self.name,
            "segmenter": "classic",
            "objects": {o.name: {"category": o.category, "symmetry": o.symmetry, "rests": o.rests}
                        for o in self.objects},
        }

    @abstractmethod
    def script(self, scene: Scene) -> Script:
        """The scripted one-shot demo for ``scene`` (the default instances at the demo placement)."""

    @abstractmethod
    def check_success(self, scene: Scene) -> bool:
        """Whether the task is done, from physical state only."""

    def retarget_anchor(self, anchor: Anchor, demo_gt: dict[str, np.ndarray], scene: Scene,
                        demo_instances: dict[str, str]) -> np.ndarray:
        """``T`` (4, 4) such that ``T @ T_world_tcp(demo)`` is the oracle's pose for ``anchor``.

        ``demo_gt`` maps object names to ``T_world_obj`` in the demo; ``scene`` is the new scene."""
        if anchor.kind == "world":
            return np.eye(4)
        if anchor.kind == "object":
            from ...geometry import T_inv

            return scene.object_pose(anchor.name) @ T_inv(demo_gt[anchor.name])
        raise ValueError(f"task {self.name}: unknown anchor kind {anchor.kind!r}")

    def retargeted(self, keyposes: list[Keypose], script: Script, scene: Scene) -> list[Keypose]:
        """The oracle's ``keyposes`` for ``scene`` (``script``'s, each moved by its anchor's
        :meth:`retarget_anchor`), as the task finally executes them: unchanged unless the
        task's later keyposes depend on how the earlier ones were re-targeted (unscrew's
        carry turned with its grasp)."""
        return keyposes
