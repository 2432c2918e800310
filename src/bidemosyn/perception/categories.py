"""Category priors: the shape model and plausible size of each known object category.

The classic segmenter matches point clusters to objects with these sizes; the pose
estimator picks its primitive fit from the shape. Unknown categories fall back to the
``generic`` shape and no size prior, so any category still works, with less help.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

SHAPES = ("cylinder", "mug", "spout", "box", "generic")


class CategoryPrior(NamedTuple):
    """Shape model and size range of a category.

    Attributes:
        shape: one of :data:`SHAPES`.
        symmetry: default symmetry ("axial" or "none").
        rests: default resting state ("upright" or "lying").
        size_min, size_max: (3,) plausible oriented-box sizes ``l, w, h`` (metres) as seen
            on the table: ``l >= w`` are horizontal extents, ``h`` is the height.
        aspect: plausible range of ``h / l`` (a bottle is tall, a mug is not).
    """

    shape: str
    symmetry: str
    rests: str
    size_min: tuple[float, float, float]
    size_max: tuple[float, float, float]
    aspect: tuple[float, float] = (0.0, np.inf)


LYING_ASPECT = 0.8
"""The largest ``h / l`` of a lying cap, marker or pen (unitless): its height is its diameter,
at most 0.8 of its length (a marker's cap: 22 mm across, 46 mm long, 0.48)."""

GENERIC = CategoryPrior("generic", "none", "upright", (0.005, 0.005, 0.005), (0.6, 0.6, 0.5))

CATEGORIES: dict[str, CategoryPrior] = {
    "bottle": CategoryPrior("cylinder", "axial", "upright", (0.03, 0.03, 0.08), (0.14, 0.14, 0.35), (1.4, np.inf)),
    "capped bottle": CategoryPrior("cylinder", "axial", "upright", (0.03, 0.03, 0.08), (0.14, 0.14, 0.35),
                                   (1.4, np.inf)),
    "cup": CategoryPrior("cylinder", "axial", "upright", (0.04, 0.04, 0.04), (0.13, 0.13, 0.18)),
    "can": CategoryPrior("cylinder", "axial", "upright", (0.04, 0.04, 0.05), (0.12, 0.12, 0.25)),
    "mug": CategoryPrior("mug", "none", "upright", (0.06, 0.04, 0.05), (0.18, 0.13, 0.16), (0.0, 1.2)),
    # a lying cylinder is longer than it is high: h / l below LYING_ASPECT (a ball, a cube is not)
    "cap": CategoryPrior("cylinder", "none", "lying", (0.02, 0.008, 0.008), (0.09, 0.04, 0.04), (0.0, LYING_ASPECT)),
    "marker": CategoryPrior("cylinder", "none", "lying", (0.06, 0.008, 0.008), (0.2, 0.04, 0.04), (0.0, LYING_ASPECT)),
    "pen": CategoryPrior("cylinder", "none", "lying", (0.06, 0.006, 0.006), (0.2, 0.03, 0.03), (0.0, LYING_ASPECT)),
    "box": CategoryPrior("box", "none", "upright", (0.02, 0.02, 0.01), (0.4, 0.4, 0.3)),
    # a (capped) bottle lying on its side: x along its axis, towards the thinner end (the cap)
    "lying bottle": CategoryPrior("cylinder", "axial", "lying", (0.08, 0.03, 0.03), (0.35, 0.14, 0.14)),
    # a bottle whose pump spout sticks out sideways at the top (x towards the spout)
    "pump bottle": CategoryPrior("spout", "none", "upright", (0.06, 0.03, 0.08), (0.25, 0.14, 0.35), (0.6, np.inf)),
}

ALIASES = {
    "marker body": "marker",
    "marker pen": "marker",
    "marker cap": "cap",
    "pen cap": "cap",
    "bottle cap": "cap",
    "lid": "cap",
    "mug cup": "mug",
    "glass": "cup",
    "bottle with cap": "capped bottle",
    "shampoo bottle": "pump bottle",
    "capped flask": "capped bottle",
    "flask": "bottle",
    "soap dispenser": "pump bottle",
    "block": "box",
    "cube": "box",
}


def category_prior(category: str) -> CategoryPrior:
    """The prior of ``category`` (case-insensitive, aliases and plural 's' accepted);
    :data:`GENERIC` for an unknown category."""
    key = " ".join(category.lower().replace("_", " ").split())
    key = ALIASES.get(key, key)
    if key not in CATEGORIES and key.endswith("s"):
        key = ALIASES.get(key[:-1], key[:-1])
    return CATEGORIES.get(key, GENERIC)


def size_cost(size: np.ndarray, prior: CategoryPrior) -> float:
    """How far an observed size ``l, w, h`` (3,) lies outside the prior's range (and its
    ``h / l`` outside the aspect range), in summed log ratios (0 inside)."""
    lo, hi = np.asarray(prior.size_min), np.asarray(prior.size_max)
    s = np.maximum(np.asarray(size, float), 1e-4)
    below = np.log(np.maximum(lo / s, 1.0))
    above = np.log(np.maximum(s / hi, 1.0))
    aspect = s[2] / s[0]
    a_lo, a_hi = prior.aspect
    return float(np.sum(below + above) + np.log(max(a_lo / aspect, 1.0)) + np.log(max(aspect / a_hi, 1.0)))


COLOR_WORDS: dict[str, tuple[int, int, int]] = {
    "red": (200, 30, 30),
    "green": (30, 160, 50),
    "blue": (30, 60, 200),
    "yellow": (230, 210, 30),
    "orange": (240, 130, 20),
    "purple": (130, 40, 160),
    "pink": (240, 120, 170),
    "white": (235, 235, 235),
    "black": (25, 25, 25),
    "gray": (128, 128, 128),
    "grey": (128, 128, 128),
    "brown": (120, 70, 30),
    "cyan": (30, 200, 210),
}


def prompt_color(prompt: str) -> tuple[int, int, int] | None:
    """The RGB of the first colour word in ``prompt``, or None."""
    for word in prompt.lower().replace(",", " ").split():
        if word in COLOR_WORDS:
            return COLOR_WORDS[word]
    return None
