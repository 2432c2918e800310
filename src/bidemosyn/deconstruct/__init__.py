"""Deconstruction of a one-shot demo into blocks and AEPs (section IV-A).

``deconstruct(demo)`` splits the keyposes into blocks by Eq. 4-5, refines each block into
AEPs by Eq. 6, and labels every block variable or invariant with an anchor frame (see
``labels``). Neighbouring blocks share their boundary keypose, so every transition
i -> i+1 lies in exactly one block.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

from ..demo import Arm, Demonstration
from ..errors import ConfigError, InputError
from ..taskspec import TaskSpec, check_against_demo
from .aeps import AEP, CollisionFree, always_free, arm_aeps
from .labels import INVARIANT, VARIABLE, WORLD, ArmLabel, Transition, label_transitions
from .motion import Kind, state_distance, transition_kind
from .params import DeconstructionParams

__all__ = [
    "AEP", "ArmLabel", "Block", "CollisionFree", "Deconstruction", "DeconstructionParams", "Kind",
    "Transition", "always_free", "deconstruct", "state_distance", "transition_kind",
    "INVARIANT", "VARIABLE", "WORLD",
]


class Block(NamedTuple):
    """A block of keyposes ``first..last`` (inclusive, 0-based).

    ``arms`` maps each arm that moves in the block to its label; ``rule`` names the rule or
    override that decided the block's label and anchor.
    """

    index: int
    kind: Kind
    label: str
    anchor: str
    first: int
    last: int
    aeps: tuple[AEP, ...]
    rule: str

    def to_json(self) -> dict:
        return {
            "index": self.index,
            "kind": self.kind.value,
            "label": self.label,
            "anchor": self.anchor,
            "keyposes": [self.first, self.last],
            "aeps": [a.to_json() for a in self.aeps],
            "rule": self.rule,
        }


class Deconstruction(NamedTuple):
    blocks: tuple[Block, ...]
    transitions: tuple[Transition, ...]
    params: DeconstructionParams

    def to_json(self) -> dict:
        return {"blocks": [b.to_json() for b in self.blocks]}

    def arm_label(self, transition: int, arm: str) -> ArmLabel | None:
        """Label of ``arm`` on transition ``transition`` -> +1, None when the arm is still."""
        return self.transitions[transition].arms.get(arm)


def deconstruct(
    demo: Demonstration,
    params: DeconstructionParams | None = None,
    spec: TaskSpec | None = None,
    collision_free: CollisionFree = always_free,
) -> Deconstruction:
    """Blocks, AEPs and labels of a demo. ``spec`` may override parameters and labels."""
    if params is None:
        params = DeconstructionParams()
    if spec is not None:
        check_against_demo(spec, demo.task, [o.name for o in demo.objects])
    if spec is not None and spec.deconstruction:
        unknown = set(spec.deconstruction) - set(DeconstructionParams.names())
        if unknown:
            raise InputError(
                f"unknown parameter(s) {sorted(unknown)}; valid: {DeconstructionParams.names()}",
                spec.path, "deconstruction",
            )
        try:
            params = replace(params, **spec.deconstruction)
        except ConfigError as exc:
            raise InputError(str(exc), spec.path, f"deconstruction.{exc.setting}" if exc.setting else "deconstruction") from None
    kps = demo.keyposes
    transitions = _fill_pauses(label_transitions(kps, demo.objects, params))
    runs = _runs(transitions)
    blocks = []
    for idx, (first, last, kind, label, anchor, rule) in enumerate(runs):
        aeps: list[AEP] = []
        for arm in (Arm.LEFT, Arm.RIGHT):
            if any(arm.value in transitions[t].arms for t in range(first, last)):
                aeps.extend(arm_aeps(kps, arm, first, last, params, collision_free))
        aeps.sort(key=lambda a: (a.first, a.arm))
        blocks.append(Block(idx, kind, label, anchor, first, last, tuple(aeps), rule))
    if spec is not None and spec.blocks:
        blocks, transitions = _apply_overrides(blocks, transitions, spec, demo)
    return Deconstruction(tuple(blocks), tuple(transitions), params)


def _fill_pauses(transitions: list[Transition]) -> list[Transition]:
    """Give still transitions (no arm moves beyond ζ) the kind of a neighbour."""
    kinds = [t.kind for t in transitions]
    known = [k for k in kinds if k is not None]
    if not known:
        raise InputError("no arm moves more than the static tolerance: nothing to deconstruct", None, "keyposes")
    out, prev = [], None
    for i, t in enumerate(transitions):
        kind = t.kind or prev or next(k for k in kinds[i:] if k is not None)
        out.append(t._replace(kind=kind) if t.kind is None else t)
        prev = kind
    # a filled transition keeps the labels of the block it joins
    return out


def _key(t: Transition) -> tuple[str, str, dict[str, str]]:
    """Block-level (label, anchor) of one transition and the rule of each moving arm."""
    labs = [(arm, t.arms[arm]) for arm in ("left", "right") if arm in t.arms]
    if not labs:
        return ("", "", {})
    variable = [lab for _, lab in labs if lab.label == VARIABLE]
    label = VARIABLE if variable else INVARIANT
    objects = [lab.anchor for lab in (variable or [lab for _, lab in labs]) if lab.anchor != WORLD]
    return (label, objects[0] if objects else WORLD, {arm: lab.rule for arm, lab in labs})


def _rule_text(rules: dict[str, list[str]], anchors: dict[str, set[str]]) -> str:
    """``a+b`` for one arm; ``left: a+b; right: c`` for both, naming differing anchors."""
    parts = {arm: "+".join(dict.fromkeys(r)) for arm, r in rules.items() if r}
    if len(parts) == 1:
        return next(iter(parts.values()))
    mixed = len({a for s in anchors.values() for a in s}) > 1
    return "; ".join(
        f"{arm}: {text}" + (f" @{','.join(sorted(anchors[arm]))}" if mixed else "") for arm, text in parts.items()
    )


def _runs(transitions: list[Transition]) -> list[tuple[int, int, Kind, str, str, str]]:
    """Maximal runs of transitions with the same kind, label and anchor.

    A still transition joins the run before it (or the first run)."""
    runs: list[dict] = []
    pending_first: list[int] = []  # still transitions before any motion
    for t in transitions:
        label, anchor, rules = _key(t)
        if not rules:
            if runs:
                runs[-1]["last"] = t.index + 1
            else:
                pending_first.append(t.index)
            continue
        if runs and runs[-1]["kind"] == t.kind and runs[-1]["label"] == label and runs[-1]["anchor"] == anchor:
            run = runs[-1]
        else:
            first = pending_first[0] if not runs and pending_first else t.index
            run = {"first": first, "kind": t.kind, "label": label, "anchor": anchor, "rules": {}, "anchors": {}}
            runs.append(run)
        run["last"] = t.index + 1
        for arm, rule in rules.items():
            run["rules"].setdefault(arm, []).append(rule)
            run["anchors"].setdefault(arm, set()).add(t.arms[arm].anchor)
    return [
        (r["first"], r["last"], r["kind"], r["label"], r["anchor"], _rule_text(r["rules"], r["anchors"])) for r in runs
    ]


def _apply_overrides(
    blocks: list[Block], transitions: list[Transition], spec: TaskSpec, demo: Demonstration
) -> tuple[list[Block], list[Transition]]:
    names = {o.name for o in demo.objects}
    for i, ov in enumerate(spec.blocks):
        field = f"blocks[{i}]"
        if not 0 <= ov.index < len(blocks):
            raise InputError(f"block index {ov.index} out of range 0..{len(blocks) - 1}", spec.path, f"{field}.index")
        if ov.anchor is not None and ov.anchor != WORLD and ov.anchor not in names:
            raise InputError(
                f"anchor must be 'world' or an object name ({', '.join(sorted(names))}), got {ov.anchor!r}",
                spec.path, f"{field}.anchor",
            )
        b = blocks[ov.index]
        label = ov.label or b.label
        anchor = ov.anchor or b.anchor
        blocks[ov.index] = b._replace(label=label, anchor=anchor, rule=f"override:{spec.path.name if spec.path else 'task spec'}[{i}]")
        for t in range(b.first, b.last):
            arms = {a: lab._replace(label=label, anchor=anchor, rule="override") for a, lab in transitions[t].arms.items()}
            transitions[t] = transitions[t]._replace(arms=arms)
    return blocks, transitions
