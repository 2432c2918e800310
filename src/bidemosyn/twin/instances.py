"""Category-level object instances: size, shape and colour differ within every category.

Each instance is a frozen dataclass with its geometry in metres. The object frame is the
centre of the instance's axis-aligned bounding box in its resting pose (x along a lying
object's axis, z up), so ``size`` = ``[l, w, h]`` are the box extents along x, y, z.
Colours repeat across categories and instances, so colour alone never identifies an object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError, UnknownNameError

RGBA = tuple[float, float, float, float]
COLOURS: dict[str, RGBA] = {
    "red": (0.80, 0.15, 0.12, 1), "blue": (0.15, 0.30, 0.80, 1), "green": (0.15, 0.60, 0.25, 1),
    "yellow": (0.90, 0.80, 0.15, 1), "orange": (0.95, 0.50, 0.10, 1), "purple": (0.50, 0.25, 0.65, 1),
    "teal": (0.10, 0.60, 0.60, 1), "white": (0.92, 0.92, 0.90, 1), "black": (0.12, 0.12, 0.14, 1),
}


def check_positive(name: str, **positive: float) -> None:
    for key, value in positive.items():
        if not value > 0:
            raise ConfigError(f"instance {name!r}: {key} must be a positive length in metres, got {value}", key)


@dataclass(frozen=True)
class Marker:
    """A marker body lying along +x; the narrower writing tip is at the +x end.
    ``sides`` 0 = round, else polygonal cross-section."""

    name: str
    sides: int
    body_r: float
    body_len: float
    tip_r: float
    tip_len: float
    colour: str
    category: str = "marker"

    def __post_init__(self) -> None:
        check_positive(self.name, body_r=self.body_r, body_len=self.body_len, tip_r=self.tip_r, tip_len=self.tip_len)
        if self.tip_r >= self.body_r:
            raise ConfigError(f"instance {self.name!r}: tip_r must be smaller than body_r", "tip_r")

    @property
    def size(self) -> tuple[float, float, float]:
        return (self.body_len + self.tip_len, 2 * self.body_r, 2 * self.body_r)


@dataclass(frozen=True)
class MarkerCap:
    """A pen cap lying along x with its socket (open end) facing -x; bore = inscribed radius."""

    name: str
    sides: int
    bore_r: float
    wall: float
    length: float
    colour: str
    category: str = "marker_cap"

    def __post_init__(self) -> None:
        check_positive(self.name, bore_r=self.bore_r, wall=self.wall, length=self.length)
        if self.sides % 4:
            raise ConfigError(f"instance {self.name!r}: cap sides must be a multiple of 4 (4, 8, 12)", "sides")

    @property
    def size(self) -> tuple[float, float, float]:
        r = self.bore_r + self.wall
        return (self.length, 2 * r, 2 * r)


@dataclass(frozen=True)
class Bottle:
    """An open (uncapped) bottle standing upright: a polygonal shell with a bottom plate."""

    name: str
    sides: int
    inner_r: float
    wall: float
    height: float
    colour: str
    category: str = "bottle"

    def __post_init__(self) -> None:
        check_positive(self.name, inner_r=self.inner_r, wall=self.wall, height=self.height)
        if 2 * (self.inner_r + self.wall) > 0.075:
            raise ConfigError(f"instance {self.name!r}: wider than the 80 mm gripper can hold", "size")

    @property
    def size(self) -> tuple[float, float, float]:
        r = self.inner_r + self.wall
        return (2 * r, 2 * r, self.height)


@dataclass(frozen=True)
class Mug:
    """A mug standing upright with its handle towards +x. The cup axis sits at
    ``axis_x`` in the object frame (the handle shifts the bounding box)."""

    name: str
    sides: int
    inner_r: float
    wall: float
    height: float
    handle_reach: float
    colour: str
    category: str = "mug"

    def __post_init__(self) -> None:
        check_positive(self.name, inner_r=self.inner_r, wall=self.wall, height=self.height, handle_reach=self.handle_reach)

    @property
    def outer_r(self) -> float:
        return self.inner_r + self.wall

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.outer_r + self.handle_reach, 2 * self.outer_r, self.height)

    @property
    def axis_x(self) -> float:
        return -self.handle_reach / 2


@dataclass(frozen=True)
class CappedBottle:
    """A closed bottle standing upright; the cap sits on the neck on a thread of ``turns``
    counter-clockwise turns (viewed from above) and ``pitch`` metres of rise per turn."""

    name: str
    sides: int
    radius: float
    height: float
    neck_r: float
    neck_h: float
    cap_r: float
    cap_h: float
    colour: str
    cap_colour: str
    turns: float = 1.0
    pitch: float = 0.004
    category: str = "capped_bottle"

    def __post_init__(self) -> None:
        check_positive(self.name, radius=self.radius, height=self.height, neck_r=self.neck_r, neck_h=self.neck_h,
               cap_r=self.cap_r, cap_h=self.cap_h, turns=self.turns, pitch=self.pitch)
        if 2 * self.radius > 0.075:
            raise ConfigError(f"instance {self.name!r}: wider than the 80 mm gripper can hold", "size")

    @property
    def total_h(self) -> float:
        return self.height + self.neck_h + self.cap_h

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.radius, 2 * self.radius, self.total_h)

    @property
    def cap_seat_z(self) -> float:
        """z of the seated cap's centre in the object frame."""
        return -self.total_h / 2 + self.height + self.neck_h + self.cap_h / 2


Instance = Marker | MarkerCap | Bottle | Mug | CappedBottle

_ALL: tuple[Instance, ...] = (
    Marker("marker_round", 0, 0.0085, 0.115, 0.0055, 0.020, "red"),
    Marker("marker_octo", 8, 0.0095, 0.125, 0.0060, 0.022, "blue"),
    Marker("marker_square", 4, 0.0080, 0.105, 0.0050, 0.018, "green"),
    Marker("marker_thick", 0, 0.0105, 0.130, 0.0065, 0.022, "teal"),
    MarkerCap("cap_round", 12, 0.0085, 0.0025, 0.050, "blue"),
    MarkerCap("cap_octo", 8, 0.0090, 0.0030, 0.055, "green"),
    MarkerCap("cap_square", 4, 0.0080, 0.0030, 0.046, "red"),
    MarkerCap("cap_long", 12, 0.0095, 0.0025, 0.062, "orange"),
    Bottle("bottle_round", 12, 0.030, 0.003, 0.160, "teal"),
    Bottle("bottle_square", 4, 0.027, 0.003, 0.150, "orange"),
    Bottle("bottle_octo", 8, 0.032, 0.003, 0.175, "blue"),
    Mug("mug_round", 16, 0.040, 0.004, 0.090, 0.030, "white"),
    Mug("mug_octo", 8, 0.043, 0.004, 0.085, 0.032, "teal"),
    Mug("mug_square", 4, 0.038, 0.004, 0.095, 0.030, "red"),
    CappedBottle("cbottle_round", 0, 0.031, 0.150, 0.012, 0.015, 0.0150, 0.020, "blue", "white"),
    CappedBottle("cbottle_square", 4, 0.024, 0.140, 0.011, 0.014, 0.0140, 0.018, "green", "red"),
    CappedBottle("cbottle_octo", 8, 0.030, 0.165, 0.013, 0.016, 0.0160, 0.022, "orange", "yellow"),
    CappedBottle("cbottle_tall", 0, 0.028, 0.180, 0.011, 0.015, 0.0145, 0.020, "white", "blue"),
)
INSTANCES: dict[str, Instance] = {i.name: i for i in _ALL}


def get_instance(name: str) -> Instance:
    """The instance called ``name``; unknown names list the valid ones."""
    if name not in INSTANCES:
        raise UnknownNameError("object instance", name, INSTANCES)
    return INSTANCES[name]


def by_category(category: str) -> list[Instance]:
    """All instances of one category."""
    found = [i for i in _ALL if i.category == category]
    if not found:
        raise UnknownNameError("object category", category, sorted({i.category for i in _ALL}))
    return found


def rgba(colour: str) -> list[float]:
    return list(COLOURS[colour])


def bottle_fill(bottle: Bottle, radius: float, fraction: float, max_count: int) -> np.ndarray:
    """Particle centres (N, 3) in the bottle's object frame: a layered lattice filling the
    lower ``fraction`` of the interior, at most ``max_count`` particles."""
    gap = 2 * radius + 0.001
    limit = bottle.inner_r - radius - 0.001
    n = int(np.floor(2 * limit / gap)) + 1
    offsets = (np.arange(n) - (n - 1) / 2) * gap
    ring = [(x, y) for x in offsets for y in offsets if bottle.sides == 4 or np.hypot(x, y) <= limit]
    z_bottom = -bottle.height / 2 + bottle.wall + radius + 0.0005
    z_top = -bottle.height / 2 + fraction * bottle.height
    pts = []
    z = z_bottom
    while z <= z_top and len(pts) < max_count:
        pts += [(x, y, z) for x, y in ring]
        z += gap
    return np.asarray(pts[:max_count], float)
