"""Object specs from a demo dir: ``demo.json`` objects plus, when present, ``task.yaml``.

``task.yaml`` (``format: bidemosyn.task/1``) gives each object's ``category``,
``symmetry`` and ``rests``, and the ``segmenter``. Without it, the category is the
longest known category named in the prompt (else its last word) and the category's
defaults fill in the rest. The lead's :mod:`bidemosyn.taskspec` may build the same
:class:`ObjectSpec` list.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..demo import Demonstration
from ..errors import InputError
from .categories import ALIASES, CATEGORIES, category_prior
from .spec import ObjectSpec


def category_from_prompt(prompt: str) -> str:
    """The category named in a prompt: "blue bottle" -> "bottle", "marker cap" -> "cap"."""
    text = " " + " ".join(prompt.lower().split()) + " "
    names = sorted(list(CATEGORIES) + list(ALIASES), key=len, reverse=True)
    for n in names:
        if f" {n} " in text or f" {n}s " in text:
            return ALIASES.get(n, n)
    words = text.split()
    return words[-1] if words else prompt


def _read_task(path: Path) -> dict[str, Any]:
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise InputError(f"not valid YAML ({exc})", path) from None
    if not isinstance(data, dict):
        raise InputError("expected a mapping with 'objects'", path)
    objs = data.get("objects", {})
    if not isinstance(objs, dict):
        raise InputError("expected a mapping of object name -> {category, symmetry, rests}", path, "objects")
    return data


def specs_from_demo(demo: Demonstration) -> tuple[list[ObjectSpec], str | None]:
    """The demo's object specs and the task's segmenter name (None if unspecified)."""
    task: dict[str, Any] = {}
    task_path = demo.path / "task.yaml" if demo.path is not None else None
    if task_path is not None and task_path.is_file():
        task = _read_task(task_path)
    objs = task.get("objects", {}) or {}
    specs = []
    for obj in demo.objects:
        entry = objs.get(obj.name, {}) or {}
        if not isinstance(entry, dict):
            raise InputError("expected a mapping {category, symmetry, rests}", task_path, f"objects.{obj.name}")
        category = str(entry.get("category") or category_from_prompt(obj.prompt))
        prior = category_prior(category)
        try:
            specs.append(ObjectSpec(name=obj.name, prompt=obj.prompt, category=category, arm=obj.arm.value,
                                    symmetry=str(entry.get("symmetry", prior.symmetry)),
                                    rests=str(entry.get("rests", prior.rests)),
                                    shape=entry.get("shape"), origin=str(entry.get("origin", "center"))))
        except ValueError as exc:
            raise InputError(str(exc), task_path, f"objects.{obj.name}") from None
    seg = task.get("segmenter")
    return specs, (str(seg) if seg is not None else None)
