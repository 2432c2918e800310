"""The space a perceived object fills, for the validator's collision checks: its estimated
pose and box mapped onto a collision shape of :data:`bidemosyn.robot.obstacles.SHAPES`."""

from __future__ import annotations

import numpy as np

ROUND_MARGIN = 0.002  # m added to a round object's (and a mug's cup) radius: fit error


def collision_shape(shape: str, rests: str, T_world_obj: np.ndarray, size: np.ndarray,
                    origin: str = "center") -> tuple[np.ndarray, np.ndarray, str]:
    """What the object fills, for collision checks: (``T_world_obj`` (4, 4), box size (3,),
    collision shape of :data:`bidemosyn.robot.obstacles.SHAPES`).

    - an upright ``cylinder`` or ``spout`` seen round (the estimator reports a circle fit as
      equal footprint sides): a cylinder, its radius grown by ``ROUND_MARGIN``; a ``spout``
      object is its body's column (its box spans the empty space under the spout);
    - an upright ``mug``: a cup at the box's back and a handle block (see the robot's
      ``mug`` shape), the cup's radius half the box's width plus ``ROUND_MARGIN``. A prism
      cup's corners may stick out: a regular octagon's by 8 % of its half width less the
      margin (1.6 mm for the twin's octagonal mug), a square's by 41 %;
    - everything else, prisms and lying objects included (a lying marker may be square): its box.

    The shape is centred on the box: an ``origin="contact"`` frame (on the table) is raised
    by half the height."""
    T, size = np.array(T_world_obj, float), np.asarray(size, float)
    if origin == "contact":
        T[:3, 3] += T[:3, 2] * size[2] / 2
    if rests == "any":
        rests = "lying" if size[0] > 1.3 * size[2] else "upright"
    if rests != "upright":
        return T, size, "box"
    if shape == "spout" and size[0] > size[1]:
        T[:3, 3] -= T[:3, 0] * (size[0] - size[1]) / 2  # the body's axis
        size = np.array([size[1], size[1], size[2]])
    if shape in ("cylinder", "spout") and abs(size[0] - size[1]) < 1e-9:
        return T, size + [2 * ROUND_MARGIN, 2 * ROUND_MARGIN, 0.0], "cylinder"
    if shape == "mug" and size[0] >= size[1]:
        grow = 2 * ROUND_MARGIN  # the cup's diameter; the same centre keeps the cup's axis
        return T, size + [grow, grow, 0.0], "mug"
    return T, size, "box"
