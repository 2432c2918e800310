"""Fixtures for the twin tests: small scene factories (MuJoCo renders headless through EGL)."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402

from bidemosyn.errors import MissingExtraError  # noqa: E402
from bidemosyn.twin.scene import build_scene  # noqa: E402
from bidemosyn.twin.tasks import get_task  # noqa: E402


@pytest.fixture
def make_scene():
    """``make_scene(task_name, instances=None, placement=None)`` -> a settled Scene."""

    def _make(name: str, instances=None, placement=None, settle: bool = True):
        return build_scene(get_task(name), instances, placement, settle=settle)

    return _make


@pytest.fixture
def builtin_scene():
    """``builtin_scene(task_name, platform)`` -> the task's scene on a built-in generated
    workcell; the test is skipped where that workcell's extra is not installed."""

    def _make(name: str, platform: str):
        try:
            return build_scene(name, platform=platform)
        except MissingExtraError as exc:
            pytest.skip(str(exc))

    return _make
