"""Category-level instances of the tasks of part 2: spoons, cups, pump bottles and lying
capped bottles. Same conventions as :mod:`bidemosyn.twin.instances` (object frame = centre
of the bounding box in the resting pose, x along a lying object's axis, z up, ``size`` =
``[l, w, h]``). Importing this module registers the instances with ``get_instance``.
"""

from __future__ import annotations

from dataclasses import dataclass

from .instances import INSTANCES, CappedBottle, get_instance
from .instances import check_positive
from ..errors import ConfigError


@dataclass(frozen=True)
class Spoon:
    """A spoon or shovel lying concave-down: a handle along -x and a polygonal scoop
    (``sides``, half-width ``bowl_r``, depth ``depth``) at the +x end, opening towards -z."""

    name: str
    sides: int
    bowl_r: float
    depth: float
    wall: float
    handle_len: float
    handle_w: float
    handle_t: float
    colour: str
    category: str = "spoon"

    def __post_init__(self) -> None:
        check_positive(self.name, bowl_r=self.bowl_r, depth=self.depth, wall=self.wall, handle_len=self.handle_len,
                  handle_w=self.handle_w, handle_t=self.handle_t)
        if self.handle_t > self.depth or self.handle_w > 2 * self.bowl_r:
            raise ConfigError(f"instance {self.name!r}: the handle must be thinner and narrower than the scoop", "handle_w")
        if self.handle_len < 2 * (self.bowl_r + self.wall) + 0.03:
            raise ConfigError(f"instance {self.name!r}: handle_len too short; the centre must lie on the handle", "handle_len")

    @property
    def bowl_len(self) -> float:
        return 2 * (self.bowl_r + self.wall)

    @property
    def size(self) -> tuple[float, float, float]:
        return (self.handle_len + self.bowl_len, self.bowl_len, self.depth)


@dataclass(frozen=True)
class Cup:
    """A handle-free cup (an open polygonal tube with a floor), resting upside down (opening
    towards object -z) or, with ``upside_down=False``, upright (opening towards +z)."""

    name: str
    sides: int
    inner_r: float
    wall: float
    height: float
    colour: str
    upside_down: bool = True
    category: str = "cup"

    def __post_init__(self) -> None:
        check_positive(self.name, inner_r=self.inner_r, wall=self.wall, height=self.height)
        if 2 * (self.inner_r + self.wall) > 0.07:
            raise ConfigError(f"instance {self.name!r}: wider than the gripper can hold", "inner_r")

    @property
    def outer_r(self) -> float:
        return self.inner_r + self.wall

    @property
    def size(self) -> tuple[float, float, float]:
        return (2 * self.outer_r, 2 * self.outer_r, self.height)


@dataclass(frozen=True)
class PumpBottle:
    """A shampoo bottle standing upright with a pump: a head of radius ``head_r`` on a
    spring-loaded slide (``travel`` m, ``stiffness`` N/m) and a spout of ``spout_len`` along -x."""

    name: str
    sides: int
    radius: float
    height: float
    head_r: float
    head_h: float
    spout_len: float
    travel: float
    stiffness: float
    colour: str
    head_colour: str
    category: str = "pump_bottle"

    def __post_init__(self) -> None:
        check_positive(self.name, radius=self.radius, height=self.height, head_r=self.head_r, head_h=self.head_h,
                  spout_len=self.spout_len, travel=self.travel, stiffness=self.stiffness)

    @property
    def stem_h(self) -> float:
        return self.travel + 0.012

    @property
    def size(self) -> tuple[float, float, float]:
        r = max(self.radius, self.head_r)
        return (r + max(r, self.head_r + self.spout_len), 2 * r, self.height + self.stem_h + self.head_h)

    @property
    def axis_x(self) -> float:
        """x of the bottle's axis in the object frame (the spout shifts the bounding box)."""
        return self.size[0] / 2 - max(self.radius, self.head_r)


@dataclass(frozen=True)
class LyingBottle:
    """A capped bottle (``bottle``, an instance of :class:`CappedBottle`) lying on its side
    with the cap towards +x."""

    name: str
    bottle: str
    category: str = "lying_bottle"

    @property
    def upright(self) -> CappedBottle:
        b = get_instance(self.bottle)
        assert isinstance(b, CappedBottle)
        return b

    @property
    def colour(self) -> str:
        return self.upright.colour

    @property
    def size(self) -> tuple[float, float, float]:
        b = self.upright
        return (b.total_h, 2 * b.radius, 2 * b.radius)


@dataclass(frozen=True)
class CappedFlask(CappedBottle):
    """A hollow capped bottle (shell ``wall`` thick, open neck of outer radius ``neck_r``)
    that holds liquid; the cap sits on the same thread as a :class:`CappedBottle`'s."""

    wall: float = 0.003
    category: str = "capped_flask"

    @property
    def neck_inner_r(self) -> float:
        return self.neck_r - self.wall

    @property
    def mouth_z(self) -> float:
        """z of the neck's open end in the object frame."""
        return -self.total_h / 2 + self.height + self.neck_h


_ALL2 = (
    Spoon("spoon_round", 12, 0.022, 0.016, 0.003, 0.150, 0.018, 0.010, "orange"),
    Spoon("spoon_octo", 8, 0.020, 0.014, 0.003, 0.140, 0.016, 0.009, "blue"),
    Spoon("shovel_square", 4, 0.024, 0.018, 0.003, 0.160, 0.020, 0.010, "red"),
    Spoon("shovel_long", 4, 0.021, 0.015, 0.003, 0.175, 0.018, 0.011, "green"),
    Cup("cup_round", 12, 0.0140, 0.003, 0.085, "white"),
    Cup("cup_octo", 8, 0.0145, 0.003, 0.080, "red"),
    Cup("cup_square", 4, 0.0140, 0.003, 0.090, "teal"),
    Cup("cup_wide", 12, 0.0160, 0.003, 0.075, "blue"),
    Cup("tumbler_round", 12, 0.020, 0.003, 0.080, "yellow", False),
    Cup("tumbler_octo", 8, 0.021, 0.003, 0.075, "purple", False),
    Cup("tumbler_square", 4, 0.017, 0.003, 0.085, "green", False),
    Cup("tumbler_tall", 12, 0.019, 0.003, 0.100, "orange", False),
    PumpBottle("pump_round", 0, 0.032, 0.150, 0.014, 0.016, 0.072, 0.012, 250.0, "white", "blue"),
    PumpBottle("pump_square", 4, 0.030, 0.140, 0.013, 0.015, 0.068, 0.012, 300.0, "purple", "white"),
    PumpBottle("pump_octo", 8, 0.033, 0.160, 0.015, 0.017, 0.075, 0.012, 220.0, "green", "yellow"),
    PumpBottle("pump_tall", 0, 0.030, 0.175, 0.014, 0.016, 0.070, 0.012, 270.0, "orange", "black"),
    CappedFlask("flask_round", 0, 0.031, 0.125, 0.020, 0.016, 0.0225, 0.020, "teal", "white"),
    CappedFlask("flask_square", 4, 0.029, 0.120, 0.019, 0.015, 0.0215, 0.018, "red", "yellow"),
    CappedFlask("flask_octo", 8, 0.032, 0.135, 0.020, 0.017, 0.0230, 0.020, "yellow", "blue"),
    CappedFlask("flask_tall", 0, 0.030, 0.150, 0.019, 0.016, 0.0220, 0.019, "purple", "green"),
    LyingBottle("lbottle_round", "cbottle_round"),
    LyingBottle("lbottle_square", "cbottle_square"),
    LyingBottle("lbottle_octo", "cbottle_octo"),
    LyingBottle("lbottle_tall", "cbottle_tall"),
)
INSTANCES.update({i.name: i for i in _ALL2})
