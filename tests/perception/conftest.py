"""Synthetic scenes for the perception tests: MuJoCo renders with exact ground truth."""

from __future__ import annotations

import os

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from bidemosyn.perception.synthetic import SceneObject, SceneRenderer  # noqa: E402

BLUE, GREEN, RED, YELLOW = (0.1, 0.3, 0.85), (0.15, 0.65, 0.2), (0.8, 0.15, 0.15), (0.85, 0.7, 0.1)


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


def pouring(bottle_xy=(-0.15, 0.05), mug_xy=(0.16, -0.04), mug_yaw=0.6):
    return (SceneObject("bottle", "bottle", bottle_xy, 0.0, BLUE),
            SceneObject("mug", "mug", mug_xy, mug_yaw, GREEN))


def plugpen(marker=((-0.12, -0.1), 0.4), cap=((0.12, 0.08), -0.9)):
    return (SceneObject("marker", "marker", marker[0], marker[1], RED),
            SceneObject("cap", "cap", cap[0], cap[1], YELLOW))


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
