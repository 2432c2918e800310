"""Is a perceived object the size of the seed demo's? A gross misperception is rejected.

Instances differ from the demo's (the ood splits hold objects 30 mm taller), but not by a
multiple: a perceived box more than ``SIZE_FACTOR`` times the demo object's largest side
(plus ``SIZE_SLACK``) is a wrong segment (e.g. a cup merged with the table or a
neighbour), and an episode validated around the wrong box fails on the real object.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

SIZE_FACTOR = 2.0
SIZE_SLACK = 0.02  # m


def implausible_size(est: Mapping, reference: Mapping) -> str | None:
    """Why a perceived object (``est``: name -> estimate with ``size`` (3,) m) cannot be the
    demo's (``reference``: the seed's estimates), or None when every one could be."""
    for name, e in est.items():
        ref = reference.get(name)
        if ref is None:
            continue
        limit = SIZE_FACTOR * float(np.max(ref.size)) + SIZE_SLACK
        big = float(np.max(e.size))
        if big > limit:
            return (f"object '{name}': perceived {big * 100:.1f} cm across, the demo's is "
                    f"{float(np.max(ref.size)) * 100:.1f} cm; expected at most {limit * 100:.1f} cm (a wrong segment)")
    return None
