"""Capped flasks, the unscrew-and-pour task's liquid source: instance and builder.

A flask is a hollow capped bottle: a polygonal shell with a floor, a conical shoulder of
boxes and an open neck, all containers for the liquid particles; its cap sits on the same
thread as a capped bottle's (:func:`.capped_bottle.add_cap_thread`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...geometry import make_T, rot_y, rot_z
from ..shapes import add_box, add_tube
from .base import CONTAINER, ObjectHandle
from .capped_bottle import CappedBottle, add_cap_thread

SHOULDER_H = 0.022  # a flask's conical shoulder: a flat one would trap the liquid in its corner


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


CAPPED_FLASKS: tuple[CappedFlask, ...] = (
    CappedFlask("flask_round", 0, 0.031, 0.125, 0.020, 0.016, 0.0225, 0.020, "teal", "white"),
    CappedFlask("flask_square", 4, 0.029, 0.120, 0.019, 0.015, 0.0215, 0.018, "red", "yellow"),
    CappedFlask("flask_octo", 8, 0.032, 0.135, 0.020, 0.017, 0.0230, 0.020, "yellow", "blue"),
    CappedFlask("flask_tall", 0, 0.030, 0.150, 0.019, 0.016, 0.0220, 0.019, "purple", "green"),
)


def build_capped_flask(spec: Any, body: Any, name: str, f: CappedFlask, kw: dict) -> ObjectHandle:
    z0 = -f.total_h / 2
    top = z0 + f.height
    sides = f.sides or 12
    r_in, n_in = f.radius - f.wall, f.neck_inner_r
    add_tube(body, make_T(), sides, r_in, f.wall, z0, top - SHOULDER_H, bottom=f.wall, **kw, **CONTAINER)
    alpha = np.arctan2(r_in - n_in, SHOULDER_H)          # the slant leans inwards by alpha from vertical
    slant = np.hypot(r_in - n_in, SHOULDER_H)
    r_mid = (r_in + n_in) / 2 + f.wall / 2 * np.cos(alpha)
    shoulder = []
    for k in range(12):
        T = make_T(rot_z(2 * np.pi * k / 12)) @ make_T(rot_y(-alpha), [r_mid, 0, top - SHOULDER_H / 2])
        shoulder.append(add_box(body, T, (f.wall / 2, (f.radius + 0.002) * np.tan(np.pi / 12), slant / 2 + 0.002),
                                **kw, **CONTAINER))
    neck = add_tube(body, make_T(), 12, n_in, f.wall, top - 0.001, f.mouth_z, **kw, **CONTAINER)
    return add_cap_thread(spec, body, name, f, kw, neck, cap_contact=CONTAINER)
