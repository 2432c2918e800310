"""Shared expectations for the dataset tests (the factory lives in conftest.py)."""

from conftest import synthetic_episode

from bidemosyn.dataset import episode_arrays

NAMES = [f"cap_{i:02d}" for i in range(5)]


def expected(name: str):
    """The arrays the factory gives capture ``name`` of :data:`NAMES` (seed = its index)."""
    return episode_arrays(synthetic_episode(name, seed=NAMES.index(name)))
