"""Every object category's builder and density, every instance by name, and
:func:`add_object`, which adds one instance to an ``MjSpec`` as a free body.

The tables are written out here, one entry per category, so that which categories and
instances exist never depends on what happens to have been imported.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...errors import UnknownNameError
from ...geometry import R_to_quat
from .base import OBJECT_FRICTION, Builder, Instance, ObjectHandle, rgba
from .bottle import BOTTLES, build_bottle
from .capped_bottle import CAPPED_BOTTLES, LYING_BOTTLES, build_capped_bottle, build_lying_bottle
from .capped_flask import CAPPED_FLASKS, build_capped_flask
from .clutter import CANS, CARTONS, CLUTTER_CUPS, PAPER_BALLS, TOOLS, build_can, build_carton, build_paper_ball, build_tool
from .cup import CUPS, build_cup
from .marker import MARKER_CAPS, MARKERS, build_marker, build_marker_cap
from .mug import MUGS, build_mug
from .pump_bottle import PUMP_BOTTLES, build_pump_bottle
from .spoon import SPOONS, build_spoon

BUILDERS: dict[str, Builder] = {
    "marker": build_marker,
    "marker_cap": build_marker_cap,
    "bottle": build_bottle,
    "mug": build_mug,
    "capped_bottle": build_capped_bottle,
    "spoon": build_spoon,
    "cup": build_cup,
    "pump_bottle": build_pump_bottle,
    "capped_flask": build_capped_flask,
    "lying_bottle": build_lying_bottle,
    "carton": build_carton,
    "can": build_can,
    "paper_ball": build_paper_ball,
    "tool": build_tool,
}
"""Category -> the builder that adds an instance's geoms to its free body."""

DENSITY: dict[str, float] = {  # kg/m^3 of each category's geoms (a cap or pump head sets its own)
    "marker": 700.0, "marker_cap": 700.0, "bottle": 900.0, "mug": 900.0, "capped_bottle": 350.0,
    "spoon": 700.0, "cup": 700.0, "pump_bottle": 500.0, "capped_flask": 700.0, "lying_bottle": 350.0,
    "carton": 300.0, "can": 400.0, "paper_ball": 150.0, "tool": 900.0,
}

_ALL: tuple[Instance, ...] = (
    *MARKERS, *MARKER_CAPS, *BOTTLES, *MUGS, *CAPPED_BOTTLES,
    *SPOONS, *CUPS, *PUMP_BOTTLES, *CAPPED_FLASKS, *LYING_BOTTLES,
    *CARTONS, *CANS, *CLUTTER_CUPS, *PAPER_BALLS, *TOOLS,
)
INSTANCES: dict[str, Instance] = {i.name: i for i in _ALL}
"""Instance name -> instance, for every category."""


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


def add_object(spec: Any, name: str, instance: Instance, T_world_obj: np.ndarray) -> ObjectHandle:
    """Add ``instance`` as a free body called ``name`` at ``T_world_obj`` (4, 4)."""
    body = spec.worldbody.add_body(
        name=name, pos=T_world_obj[:3, 3].tolist(), quat=R_to_quat(T_world_obj[:3, :3]).tolist()
    )
    body.add_freejoint(name=f"{name}_free")
    kw = {"rgba": rgba(instance.colour), "friction": OBJECT_FRICTION, "condim": 4,
          "density": DENSITY[instance.category]}
    if instance.category not in BUILDERS:
        raise TypeError(f"no builder for {type(instance).__name__}")
    return BUILDERS[instance.category](spec, body, name, instance, kw)
