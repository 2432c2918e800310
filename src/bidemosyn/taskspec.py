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

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .readers import as_number, check_keys, read_yaml_document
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


TOP_KEYS = ("format", "task", "segmenter", "objects", "deconstruction", "blocks")
OBJECT_KEYS = ("category", "symmetry", "rests")
BLOCK_KEYS = ("index", "label", "anchor")


def load_task_spec(path: str | Path) -> TaskSpec:
    """Load and validate a ``task.yaml``: every key known (a typo is an error listing the
    valid keys), every value of its type."""
    path = Path(path)
    data = read_yaml_document(path, TASK_FORMAT)
    check_keys(data, TOP_KEYS, path, "")
    task = data.get("task")
    if not isinstance(task, str) or not task:
        raise InputError(f"expected the task name as a string, got {task!r}", path, "task")
    segmenter = data.get("segmenter", "classic")
    if not isinstance(segmenter, str) or not segmenter:
        raise InputError(f"expected a segmenter name as a string, got {segmenter!r}", path, "segmenter")
    raw_objects = _mapping(data.get("objects"), path, "objects", "object names to {category, symmetry, rests}")
    objects = {}
    for name, raw in raw_objects.items():
        f = f"objects.{name}"
        raw = _mapping(raw, path, f, "category, symmetry and rests")
        check_keys(raw, OBJECT_KEYS, path, f)
        if "category" not in raw:
            raise InputError("missing required key", path, f"{f}.category")
        for key, value in raw.items():
            if not isinstance(value, str) or not value:
                raise InputError(f"expected a string, got {value!r}", path, f"{f}.{key}")
        objects[str(name)] = _build(ObjectSpec, raw, path, f)
    raw_blocks = data.get("blocks") or []
    if not isinstance(raw_blocks, list):
        raise InputError("expected a list of {index, label, anchor} overrides", path, "blocks")
    blocks = []
    for i, raw in enumerate(raw_blocks):
        f = f"blocks[{i}]"
        raw = _mapping(raw, path, f, "index, label and anchor")
        check_keys(raw, BLOCK_KEYS, path, f)
        if "index" not in raw:
            raise InputError("missing required key", path, f"{f}.index")
        raw = {**raw, "index": as_number(raw["index"], path, f"{f}.index", integer=True, low=0)}
        for key in ("label", "anchor"):
            if key in raw and (not isinstance(raw[key], str) or not raw[key]):
                raise InputError(f"expected a string, got {raw[key]!r}", path, f"{f}.{key}")
        blocks.append(_build(BlockOverride, raw, path, f))
    deco = _mapping(data.get("deconstruction"), path, "deconstruction", "parameter names to numbers")
    return TaskSpec(
        task=task,
        segmenter=segmenter,
        objects=objects,
        deconstruction={str(k): as_number(v, path, f"deconstruction.{k}") for k, v in deco.items()},
        blocks=tuple(blocks),
        path=path,
    )


def check_against_demo(spec: TaskSpec, task: str, names: Iterable[str]) -> None:
    """A task spec must be the demo's: the same ``task``, and an entry only for an object the
    demo has (``names``); otherwise an error naming the field and listing the demo's objects."""
    names = list(names)
    if spec.task != task:
        raise InputError(f"task {spec.task!r} is not the demo's task {task!r}", spec.path, "task")
    for name in spec.objects:
        if name not in names:
            raise InputError(f"the demo has no object {name!r}; its objects: {', '.join(names)}", spec.path,
                             f"objects.{name}")


def find_task_spec(demo_dir: str | Path) -> TaskSpec | None:
    """The demo dir's ``task.yaml`` if it has one."""
    p = Path(demo_dir) / "task.yaml"
    return load_task_spec(p) if p.is_file() else None


def _mapping(raw: Any, path: Path, field_name: str, what: str) -> dict:
    """``raw`` as a mapping (None: empty), else an error naming the field."""
    if raw is None:
        return {}
    if not isinstance(raw, dict):
        raise InputError(f"expected a mapping of {what}, got a {type(raw).__name__}", path, field_name)
    return raw


def _build(cls: type, raw: dict, path: Path, field_name: str) -> Any:
    try:
        return cls(**raw)
    except ConfigError as exc:
        raise InputError(str(exc), path, f"{field_name}.{exc.setting}" if exc.setting else field_name) from None
