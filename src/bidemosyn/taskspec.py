"""The task spec: category-level knowledge a user states about a task (``task.yaml``).

Format ``bidemosyn.task/1``, usually stored in the demo dir next to ``demo.json``::

    format: bidemosyn.task/1
    task: pouring
    segmenter: classic              # perception backend (see `bidemosyn perceive --help`)
    objects:
      bottle: {category: bottle, symmetry: axial, rests: upright}
      mug:    {category: mug, symmetry: none, rests: upright}
    deconstruction: {delta: 0.02}   # optional overrides of DeconstructionParams
    blocks:                          # optional overrides of deconstructed blocks
      - {index: 3, label: invariant, anchor: world}

It holds no instance ground truth: only what a user knows about the categories.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .readers import read_yaml_document
from .errors import ConfigError, InputError

TASK_FORMAT = "bidemosyn.task/1"
SYMMETRIES = ("none", "axial")
RESTS = ("upright", "lying", "any")
LABELS = ("variable", "invariant")


@dataclass(frozen=True)
class ObjectSpec:
    """What the user knows of one object's category."""

    category: str
    symmetry: str = "none"
    rests: str = "any"

    def __post_init__(self) -> None:
        if self.symmetry not in SYMMETRIES:
            raise ConfigError(f"symmetry must be one of {list(SYMMETRIES)}, got {self.symmetry!r}", "symmetry")
        if self.rests not in RESTS:
            raise ConfigError(f"rests must be one of {list(RESTS)}, got {self.rests!r}", "rests")


@dataclass(frozen=True)
class BlockOverride:
    """Force the label and/or anchor of deconstructed block ``index``."""

    index: int
    label: str | None = None
    anchor: str | None = None

    def __post_init__(self) -> None:
        if self.label is not None and self.label not in LABELS:
            raise ConfigError(f"label must be one of {list(LABELS)}, got {self.label!r}", "label")
        if self.label is None and self.anchor is None:
            raise ConfigError("a block override needs a label, an anchor or both; got neither", "label")


@dataclass(frozen=True)
class TaskSpec:
    task: str
    segmenter: str = "classic"
    objects: dict[str, ObjectSpec] = field(default_factory=dict)
    deconstruction: dict[str, float] = field(default_factory=dict)
    blocks: tuple[BlockOverride, ...] = ()
    path: Path | None = None


def load_task_spec(path: str | Path) -> TaskSpec:
    """Load and validate a ``task.yaml``."""
    path = Path(path)
    data = read_yaml_document(path, TASK_FORMAT)
    if not isinstance(data.get("task"), str):
        raise InputError("expected the task name as a string", path, "task")
    objects = {}
    for name, raw in (data.get("objects") or {}).items():
        objects[name] = _build(ObjectSpec, raw, path, f"objects.{name}")
    blocks = tuple(_build(BlockOverride, raw, path, f"blocks[{i}]") for i, raw in enumerate(data.get("blocks") or []))
    deco = data.get("deconstruction") or {}
    if not isinstance(deco, dict):
        raise InputError("expected a mapping of parameter names to numbers", path, "deconstruction")
    return TaskSpec(
        task=data["task"],
        segmenter=str(data.get("segmenter", "classic")),
        objects=objects,
        deconstruction={str(k): float(v) for k, v in deco.items()},
        blocks=blocks,
        path=path,
    )


def find_task_spec(demo_dir: str | Path) -> TaskSpec | None:
    """The demo dir's ``task.yaml`` if it has one."""
    p = Path(demo_dir) / "task.yaml"
    return load_task_spec(p) if p.is_file() else None


def _build(cls: type, raw: Any, path: Path, field_name: str) -> Any:
    if not isinstance(raw, dict):
        raise InputError("expected a mapping", path, field_name)
    try:
        return cls(**raw)
    except TypeError as exc:
        raise InputError(f"unexpected or missing key ({exc})", path, field_name) from None
    except ValueError as exc:
        raise InputError(str(exc), path, field_name) from None
