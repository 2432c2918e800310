"""Is a perceived object the size of the seed demo's? A gross misperception is rejected.

Instances differ from the demo's (the ood splits hold objects 30 mm taller), but not by a
multiple: a perceived box more than ``SIZE_FACTOR`` times the demo object's largest side
(plus ``SIZE_SLACK``) is a wrong segment (e.g. a cup merged with the table or a
neighbour), and an episode validated around the wrong box fails on the real object.

Instances differ in their largest side (a taller bottle, a longer pen), much less across
it: the box's middle side (its sides sorted, the second largest: a cup's width, a lying
pen's diameter) more than ``SIZE_SLACK`` beyond the demo object's middle side, plus three
standard deviations of that width's noise (two edges, each the object's depth noise
``depth_sigma`` off), takes in more than the object (a same-coloured neighbour, or a circle
fitted through a cut outline).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

SIZE_FACTOR = 2.0
SIZE_SLACK = 0.02  # m
WIDTH_NOISE_SIGMAS = 3.0  # standard deviations of a perceived width's noise allowed beyond SIZE_SLACK


def middle_side_limit(ref_size: np.ndarray, depth_sigma: float) -> float:
    """The largest plausible middle side (m) of an object whose demo box is ``ref_size``
    (3,) m, perceived with depth noise ``depth_sigma`` (m): the demo's middle side plus
    ``SIZE_SLACK`` plus ``WIDTH_NOISE_SIGMAS`` standard deviations of a width between two
    edges each ``depth_sigma`` off."""
    return float(np.sort(ref_size)[1]) + SIZE_SLACK + WIDTH_NOISE_SIGMAS * np.sqrt(2.0) * float(depth_sigma)


def implausible_size(est: Mapping, reference: Mapping) -> str | None:
    """Why a perceived object (``est``: name -> estimate with ``size`` (3,) m and
    ``depth_sigma`` m) cannot be the demo's (``reference``: the seed's estimates), or None
    when every one could be."""
    for name, e in est.items():
        ref = reference.get(name)
        if ref is None:
            continue
        limit = SIZE_FACTOR * float(np.max(ref.size)) + SIZE_SLACK
        big = float(np.max(e.size))
        if big > limit:
            return (f"object '{name}': perceived {big * 100:.1f} cm across, the demo's is "
                    f"{float(np.max(ref.size)) * 100:.1f} cm; expected at most {limit * 100:.1f} cm (a wrong segment)")
        mid_limit = middle_side_limit(np.asarray(ref.size, float), getattr(e, "depth_sigma", 0.0))
        mid = float(np.sort(np.asarray(e.size, float))[1])
        if mid > mid_limit:
            return (f"object '{name}': perceived {mid * 100:.1f} cm wide (its middle side), the demo's is "
                    f"{float(np.sort(ref.size)[1]) * 100:.1f} cm; expected at most {mid_limit * 100:.1f} cm "
                    "(more than the object: a neighbour or a fit through a cut outline)")
    return None
