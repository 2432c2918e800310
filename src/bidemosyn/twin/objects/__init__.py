"""The twin's task objects: category-level instances (size, shape and colour differ within
every category) and the builders that add them to an ``MjSpec`` as free bodies.

One module per category holds its instance dataclass(es), its instances and its builder;
:mod:`.base` holds what they share and :mod:`.registry` the tables over all of them
(``get_instance``, ``add_object``); :mod:`.liquid` adds liquid particles.
"""

from .base import (
    COLOURS, CONTAINER, GRIPPER_MAX_WIDTH, OBJECT_FRICTION, RGBA, SOLID, Builder, Instance, ObjectHandle,
    check_graspable, check_positive, rgba,
)
from .bottle import BOTTLES, Bottle, bottle_fill
from .capped_bottle import CAP_GAP, CAP_JOINTS, CAPPED_BOTTLES, LYING_BOTTLES, CappedBottle, LyingBottle, add_cap_thread
from .capped_flask import CAPPED_FLASKS, SHOULDER_H, CappedFlask
from .cup import CUPS, Cup
from .liquid import add_particles
from .marker import MARKER_CAPS, MARKERS, Marker, MarkerCap
from .mug import MUGS, Mug
from .pump_bottle import PUMP_BOTTLES, PUMP_DAMPING, PumpBottle, pump_layout, pump_outlet
from .registry import BUILDERS, DENSITY, INSTANCES, add_object, by_category, get_instance
from .spoon import SPOONS, Spoon

__all__ = [
    "BOTTLES", "BUILDERS", "CAPPED_BOTTLES", "CAPPED_FLASKS", "CAP_GAP", "CAP_JOINTS", "COLOURS", "CONTAINER",
    "CUPS", "DENSITY", "GRIPPER_MAX_WIDTH", "INSTANCES", "LYING_BOTTLES", "MARKERS", "MARKER_CAPS", "MUGS",
    "OBJECT_FRICTION", "PUMP_BOTTLES", "PUMP_DAMPING", "RGBA", "SHOULDER_H", "SOLID", "SPOONS",
    "Bottle", "Builder", "CappedBottle", "CappedFlask", "Cup", "Instance", "LyingBottle", "Marker", "MarkerCap",
    "Mug", "ObjectHandle", "PumpBottle", "Spoon",
    "add_cap_thread", "add_object", "add_particles", "bottle_fill", "by_category", "check_graspable",
    "check_positive", "get_instance", "pump_layout", "pump_outlet", "rgba",
]
