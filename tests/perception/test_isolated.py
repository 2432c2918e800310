"""Points alone vs points of a surface patch."""

import numpy as np

from bidemosyn.perception.isolated import isolated_points


def test_scattered_points_are_isolated_and_a_patch_is_not():
    g = np.linspace(0.0, 0.02, 11)  # a 2 cm patch sampled every 2 mm
    patch = np.array([[x, y, 0.0] for x in g for y in g])
    rng = np.random.default_rng(0)
    scattered = rng.uniform(0.05, 0.5, (30, 3))  # far from the patch and from each other
    alone = isolated_points(np.concatenate([patch, scattered]), 0.005)
    assert not alone[: len(patch)].any()
    assert alone[len(patch):].mean() > 0.9
    assert isolated_points(np.zeros((0, 3)), 0.005).shape == (0,)
