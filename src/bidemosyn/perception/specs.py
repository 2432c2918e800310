"""Object specs from a demo dir: ``demo.json`` objects plus, when present, ``task.yaml``
(read by :mod:`bidemosyn.taskspec`), which gives each object's ``category``, ``symmetry``
and ``rests``, and the ``segmenter``. Without it, the category is the longest known
category named in the prompt (else its last word) and the category's defaults fill in
the rest.
"""

from __future__ import annotations

from typing import Any, NamedTuple

from ..demo import Demonstration
from ..errors import InputError
from ..taskspec import check_against_demo, find_task_spec
from .categories import ALIASES, CATEGORIES, GENERIC, category_prior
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


class DemoSpecs(NamedTuple):
    """The demo's object ``specs`` and the task's ``segmenter`` name (None if unspecified)."""

    specs: list[ObjectSpec]
    segmenter: str | None


def specs_from_demo(demo: Demonstration) -> DemoSpecs:
    """The demo's object specs and the task's segmenter name (None if unspecified)."""
    task = find_task_spec(demo.path) if demo.path is not None else None
    return DemoSpecs(specs_for(demo, task), task_segmenter(task))


def task_segmenter(task: Any) -> str | None:
    """The segmenter a :class:`~bidemosyn.taskspec.TaskSpec` names (None without one); a
    name that is not registered is an error naming ``task.yaml``'s field ``segmenter`` and
    listing the valid names."""
    from .segment import segmenter_names

    if task is None:
        return None
    if task.segmenter not in segmenter_names():
        raise InputError(f"unknown segmenter {task.segmenter!r}; valid names: {', '.join(segmenter_names())}",
                         task.path, "segmenter")
    return task.segmenter


def specs_for(demo: Demonstration, task: Any = None) -> list[ObjectSpec]:
    """Perception specs of the demo's objects; ``task`` is a
    :class:`~bidemosyn.taskspec.TaskSpec` (or None): its category, symmetry and rests win
    over the prompt-derived defaults."""
    if task is not None:
        check_against_demo(task, demo.task, [o.name for o in demo.objects])
    specs = []
    for i, obj in enumerate(demo.objects):
        entry = task.objects.get(obj.name) if task is not None else None
        category = entry.category if entry is not None else category_from_prompt(obj.prompt)
        if entry is None and category_prior(category) is GENERIC:
            known = sorted(CATEGORIES)
            raise InputError(
                f"object {obj.name!r}: prompt {obj.prompt!r} names no known category ({', '.join(known)}); name "
                f"one in the prompt, or give objects.{obj.name}.category in the demo's task.yaml (a category "
                "outside this list then gets the generic shape prior)",
                demo.path / "demo.json" if demo.path is not None else None, f"objects[{i}].prompt")
        prior = category_prior(category)
        symmetry = entry.symmetry if entry is not None else prior.symmetry
        rests = entry.rests if entry is not None and entry.rests != "any" else prior.rests
        try:
            specs.append(ObjectSpec(name=obj.name, prompt=obj.prompt, category=category, arm=obj.arm.value,
                                    symmetry=symmetry, rests=rests))
        except ValueError as exc:
            raise InputError(str(exc), getattr(task, "path", None), f"objects.{obj.name}") from None
    return specs
