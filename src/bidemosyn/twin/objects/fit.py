"""Task objects fitted to a workcell's gripper: the range of widths a gripper can hold and the
one scale that brings a group of instances into the ranges of the grippers that grasp them.

An instance's :attr:`~.base.Instance.grasp_width` must exceed the gap between the closed
fingers (or they close without touching it) and stay below the open fingers' gap by the
open-side margin (or they land on it). That margin is what the last approach needs for the
demo to validate on its own observation: the validator checks the open fingers against the
object's perceived collision shape, which lies out of the real object on each side by the
perception error plus the margin the shape model adds to a round fit
(:data:`~bidemosyn.perception.collision_shape.ROUND_MARGIN`), and allows a finger into it
only at contact points inside the gap between the fingers
(:func:`~bidemosyn.robot.regions.gripper_gap`: ``validation.contact_depth`` into each finger
where that gap reaches the pads' inner faces, nothing where the fingers' boxes reach past
the pads, as ALOHA's rounded mesh fingers' do). So each side needs ``ROUND_MARGIN +
perception_error - allowance`` (:meth:`FitConfig.clearance`). The catalogue's instances fit the twin's 80 mm grippers;
a gripper that closes no narrower than 18 mm or opens only 50 mm gets the instances
scaled, all their lengths by one factor, into its range. The factor is exactly 1 where the instances already fit, so
those scenes are the catalogue's own. Instances that meet each other (a marker's tip in its
cap's bore) are scaled together by one factor, so that how they fit each other keeps its
proportions.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

from ...errors import ConfigError, InputError
from ...perception.collision_shape import ROUND_MARGIN
from .base import Instance


@dataclass(frozen=True)
class FitConfig:
    """Margins of the range a gripper holds, in metres (both fingers together unless said)."""

    squeeze: float = 0.002
    """m: how much wider than the closed fingers' gap an object must be for them to press on it."""
    perception_error: float = 0.0015
    """m, each side: how far the side of an object perceived in a capture may lie out of the
    real one (position error plus half the size error); stated, not derived. On the twin's
    captures the pouring bottle's median position error is 0.3 mm (docs/perception.md); the
    ALOHA demo's bottle was perceived 0.5 mm off centre and 0.8 mm too wide, 0.9 mm in all."""

    def __post_init__(self) -> None:
        for name in ("squeeze", "perception_error"):
            if not getattr(self, name) >= 0:
                raise ConfigError(f"FitConfig.{name} must be a length >= 0 in metres, got {getattr(self, name)}", name)

    def clearance(self, allowance: float = 0.0) -> float:
        """m, both fingers together: how much narrower than the open fingers' gap an object
        must be for them to pass round its perceived shape on the approach, where the
        validator lets a finger ``allowance`` (m) into that shape on each side: on each side
        the perception error and the margin of a round collision shape, less the allowance
        (5 mm on the twin's grippers, 7 mm on ALOHA's)."""
        return 2.0 * max(0.0, ROUND_MARGIN + self.perception_error - allowance)


class GraspRange(NamedTuple):
    """The widths (m) a gripper holds: at least ``least``, at most ``most``."""

    least: float
    most: float

    def holds(self, width: float) -> bool:
        return self.least <= width <= self.most


def grasp_range(closed: float, opening: float, config: FitConfig | None = None, allowance: float = 0.0) -> GraspRange:
    """The :class:`GraspRange` of a gripper whose fingers' inner faces are ``closed`` (m)
    apart when closed and ``opening`` (m) apart when open, and into whose open fingers the
    validator lets an object's perceived shape ``allowance`` (m) on each side
    (:meth:`FitConfig.clearance`), rounded to the micrometre (an 80 mm gripper holds exactly
    75 mm)."""
    cfg = config or FitConfig()
    return GraspRange(round(closed + cfg.squeeze, 6), round(opening - cfg.clearance(allowance), 6))


class Grasp(NamedTuple):
    """One grasp of a task: the object ``name``, the ``width`` (m) the fingers close across
    and the ``range`` of the gripper that makes it."""

    name: str
    width: float
    range: GraspRange


def fit_scale(grasps: Sequence[Grasp]) -> float:
    """The scale of a group of instances that brings every grasp's width into its range:
    exactly 1.0 when they all fit already, else the factor nearest 1 that fits them all.

    Raises:
        InputError: when no single factor fits every grasp (a group both too narrow for one
            gripper and too wide for another)."""
    if all(g.range.holds(g.width) for g in grasps):
        return 1.0
    low = max(g.range.least / g.width for g in grasps)
    high = min(g.range.most / g.width for g in grasps)
    if low > high:
        detail = ", ".join(f"{g.name} {g.width * 1000:.1f} mm in {g.range.least * 1000:.1f}-{g.range.most * 1000:.1f} mm"
                           for g in grasps)
        raise InputError(f"no one scale fits these objects to the grippers that grasp them: {detail}")
    return low if low > 1.0 else high


def fit_instances(instances: Mapping[str, Instance], grasps: Sequence[Grasp],
                  groups: Sequence[Sequence[str]] = ()) -> dict[str, Instance]:
    """``instances`` (object name -> instance) each scaled into the ranges of its ``grasps``.

    Objects named together in one of ``groups`` share one scale; every other object has its
    own. An object without grasps keeps its size unless its group scales."""
    grouped = {n for g in groups for n in g}
    unknown = sorted(grouped - set(instances))
    if unknown:
        raise InputError(f"scale groups name objects that are not in the scene: {', '.join(unknown)}")
    out = dict(instances)
    for group in [tuple(g) for g in groups] + [(n,) for n in instances if n not in grouped]:
        members = [g for g in grasps if g.name in group]
        if not members:
            continue
        s = fit_scale(members)
        for n in group:
            out[n] = instances[n].scaled(s)
    return out
