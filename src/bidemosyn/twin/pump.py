"""The pump of a shampoo bottle: pressing its head down the spring-loaded slide by at least
``trigger`` metres dispenses ``per_stroke`` drops from the spout; the head must rise past
half the trigger depth before the next stroke.

The drops are liquid particles kept in the bottle's reservoir (inside its closed shell). A
dispensed drop leaves the spout's outlet, one every ``interval`` seconds, with a small
outward speed: that is the pump moving liquid from the reservoir to the outlet, the same
physics every step whoever presses. The arms only ever touch the head.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

OUTLET_SPEED = np.array([-0.06, 0.0, -0.05])   # m/s, along the spout (object -x) and down


@dataclass
class Pump:
    """State of one pump. ``drops`` are particle body ids in dispensing order; ``emitted``
    counts the dispensed ones; ``max_depth`` is the deepest press so far (m)."""

    slide_qadr: int
    head_body: int
    outlet_head: np.ndarray
    drops: np.ndarray
    drop_qadr: np.ndarray
    drop_dadr: np.ndarray
    drop_origin: np.ndarray
    trigger: float
    per_stroke: int
    interval: float = 0.03
    emitted: int = 0
    pending: int = 0
    armed: bool = True
    max_depth: float = 0.0
    last_t: float = field(default=-1.0)

    def depth(self, data: Any) -> float:
        return float(-data.qpos[self.slide_qadr])

    def outlet_world(self, data: Any) -> np.ndarray:
        R = data.xmat[self.head_body].reshape(3, 3)
        return data.xpos[self.head_body] + R @ self.outlet_head

    def __call__(self, scene: Any) -> None:
        """The per-step physics (a scene hook)."""
        d = scene.data
        depth = self.depth(d)
        self.max_depth = max(self.max_depth, depth)
        if self.armed and depth >= self.trigger:
            self.armed = False
            self.pending += self.per_stroke
        elif not self.armed and depth < self.trigger / 2:
            self.armed = True
        if self.pending and self.emitted < len(self.drops) and d.time - self.last_t >= self.interval:
            k = self.emitted
            R = d.xmat[self.head_body].reshape(3, 3)
            d.qpos[self.drop_qadr[k]] = self.outlet_world(d) - self.drop_origin[k]
            d.qvel[self.drop_dadr[k]] = R @ OUTLET_SPEED
            self.emitted += 1
            self.pending -= 1
            self.last_t = d.time


def make_pump(scene: Any, name: str, drops: np.ndarray, outlet_head: np.ndarray, trigger: float,
              per_stroke: int) -> Pump:
    """The pump of object ``name`` in a compiled scene (its handle has a ``head`` part and a
    ``pump`` joint); ``drops`` (N,) are particle body ids, each with three slide joints."""
    m = scene.model
    h = scene.objects[name]
    jnt = [np.flatnonzero(m.jnt_bodyid == b) for b in drops]
    return Pump(
        slide_qadr=int(m.jnt_qposadr[m.joint(h.joints["pump"]).id]),
        head_body=int(m.body(h.parts["head"]).id),
        outlet_head=np.asarray(outlet_head, float),
        drops=np.asarray(drops, int),
        drop_qadr=np.array([m.jnt_qposadr[j] for j in jnt], int).reshape(len(drops), 3),
        drop_dadr=np.array([m.jnt_dofadr[j] for j in jnt], int).reshape(len(drops), 3),
        drop_origin=m.body_pos[drops].copy(),
        trigger=trigger,
        per_stroke=per_stroke,
    )
