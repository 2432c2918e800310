"""Liquid as particles: small frictionless spheres that collide on bit 1 only, so they
touch the containers and each other but never the robot (see :mod:`.base`)."""

from __future__ import annotations

from typing import Any

import mujoco
import numpy as np


def add_particles(spec: Any, p_world: np.ndarray, radius: float, prefix: str = "drop") -> list[str]:
    """Liquid as ``len(p_world)`` spheres at ``p_world`` (N, 3): bit-1 collisions, frictionless,
    so each needs only three slide joints (rotation of a frictionless sphere never matters)."""
    names = []
    for k, p in enumerate(np.asarray(p_world, float)):
        name = f"{prefix}{k}"
        body = spec.worldbody.add_body(name=name, pos=p.tolist())
        for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1]):
            body.add_joint(type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis)
        body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[radius, 0, 0], rgba=[0.45, 0.7, 1.0, 0.9],
                      contype=2, conaffinity=2, condim=1, priority=2, density=1000.0, solref=[0.01, 1.0])
        names.append(name)
    return names
