"""What every object category shares: the :class:`Instance` base, the :class:`ObjectHandle`
of a built object, colours, the gripper's width limit and the builders' contact settings.

Instances are frozen dataclasses with their geometry in metres. The object frame is the
centre of the instance's axis-aligned bounding box in its resting pose (x along a lying
object's axis, z up), so ``size`` = ``[l, w, h]`` are the box extents along x, y, z.
Colours repeat across categories and instances, so colour alone never identifies an object.

Collision bits: robot, table and solid objects use bit 0; liquid particles use bit 1 only,
so they touch the containers (which carry both bits) and each other, never the robot.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field, fields
from typing import Any, Callable, ClassVar

from ...errors import ConfigError

RGBA = tuple[float, float, float, float]
COLOURS: dict[str, RGBA] = {
    "red": (0.80, 0.15, 0.12, 1), "blue": (0.15, 0.30, 0.80, 1), "green": (0.15, 0.60, 0.25, 1),
    "yellow": (0.90, 0.80, 0.15, 1), "orange": (0.95, 0.50, 0.10, 1), "purple": (0.50, 0.25, 0.65, 1),
    "teal": (0.10, 0.60, 0.60, 1), "white": (0.92, 0.92, 0.90, 1), "black": (0.12, 0.12, 0.14, 1),
}
GRIPPER_MAX_WIDTH = 0.075  # m: the widest object the 80 mm open gripper can hold (5 mm to spare)

SOLID = {"contype": 1, "conaffinity": 1}
CONTAINER = {"contype": 3, "conaffinity": 3}
OBJECT_FRICTION = [1.2, 0.02, 0.002]


class Instance:
    """One instance of an object category: a frozen dataclass in each category's module
    with a ``name``, its ``category``, a ``colour`` (a key of :data:`COLOURS`) and ``size``.

    Every ``float`` field is a length in metres unless it is named in ``UNSCALED`` (a count
    of turns, a stiffness): :meth:`scaled` multiplies exactly those."""

    name: str
    category: str
    colour: str
    UNSCALED: ClassVar[frozenset[str]] = frozenset()

    @property
    def size(self) -> tuple[float, float, float]:
        """Extents (m) of the bounding box along object x, y, z."""
        raise NotImplementedError

    @property
    def grasp_width(self) -> float | None:
        """Metres across which a gripper closes on the instance: its narrower horizontal
        extent (across a lying object, round an upright one), unless its category grasps it
        by a part; None for an object that is only pushed or pressed."""
        return min(self.size[0], self.size[1])

    def scaled(self, factor: float) -> "Instance":
        """The same instance (same name) with all its lengths multiplied by ``factor``;
        ``self`` itself when ``factor`` is exactly 1.

        The copy keeps every proportion that the original's checks passed; it is not held to
        :data:`GRIPPER_MAX_WIDTH`, the reference gripper's limit, since a scale is chosen for
        another gripper (:mod:`.fit`)."""
        if factor == 1.0:
            return self
        if not factor > 0:
            raise ConfigError(f"instance {self.name!r}: scale must be positive, got {factor}", "scale")
        out = copy.copy(self)
        for f in fields(self):  # type: ignore[arg-type]
            value = getattr(self, f.name)
            if isinstance(value, float) and f.name not in self.UNSCALED:
                object.__setattr__(out, f.name, value * factor)
        return out


@dataclass(frozen=True)
class ObjectHandle:
    """A task object in a compiled scene: ``body`` is the MuJoCo body name; ``parts`` maps
    part names (e.g. ``cap``) to their body names and ``joints`` names element groups."""

    name: str
    instance: Instance
    body: str
    parts: dict[str, str] = field(default_factory=dict)
    joints: dict[str, str] = field(default_factory=dict)


Builder = Callable[[Any, Any, str, Any, dict], ObjectHandle]
"""``builder(spec, body, name, instance, kw)`` adds the geoms (and child bodies, joints,
constraints) of ``instance`` to the free ``body`` called ``name``; ``kw`` holds the geoms'
appearance and contact settings."""


def rgba(colour: str) -> list[float]:
    return list(COLOURS[colour])


def check_positive(name: str, **positive: float) -> None:
    for key, value in positive.items():
        if not value > 0:
            raise ConfigError(f"instance {name!r}: {key} must be a positive length in metres, got {value}", key)


def check_graspable(name: str, width: float) -> None:
    """Reject an instance ``width`` (m) across that the gripper cannot close around."""
    if width > GRIPPER_MAX_WIDTH:
        raise ConfigError(f"instance {name!r}: {width * 1000:.0f} mm across, wider than the gripper can hold "
                          f"(at most {GRIPPER_MAX_WIDTH * 1000:.0f} mm)", "size")
