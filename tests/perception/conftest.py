"""Synthetic scenes for the perception tests: MuJoCo renders with exact ground truth."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from bidemosyn.perception.synthetic import SceneRenderer  # noqa: E402

@pytest.fixture(scope="session")
def render():
    """``render(objects, robot_joints=None) -> Capture``, cached per scene."""
    r = SceneRenderer()
    cache = {}

    def _render(objects, robot_joints=None):
        key = (tuple(objects), None if robot_joints is None else tuple((k, tuple(v)) for k, v in robot_joints.items()))
        if key not in cache:
            cache[key] = r.render(list(objects), robot_joints)
        return cache[key]

    return _render


@pytest.fixture
def pouring_specs():
    from bidemosyn.perception import ObjectSpec

    return [ObjectSpec("bottle", "bottle", "bottle", arm="left", symmetry="axial"),
            ObjectSpec("mug", "mug", "mug", arm="right")]


@pytest.fixture
def plugpen_specs():
    from bidemosyn.perception import ObjectSpec

    return [ObjectSpec("marker", "marker", "marker", arm="left", rests="lying"),
            ObjectSpec("cap", "cap", "cap", arm="right", rests="lying")]
