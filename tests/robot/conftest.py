"""Factories for the robot tests: the three platforms and small scenes."""

from __future__ import annotations

from pathlib import Path

import pytest

from bidemosyn.robot import RobotModel

PLATFORMS = ("primary", "humanoid", "panda")


@pytest.fixture(scope="session")
def panda_workcell(tmp_path_factory) -> Path:
    """Two Franka Pandas from the example-robot-data wheel (extra ``robots``)."""
    pytest.importorskip("cmeel", reason="example-robot-data (extra 'robots') is not installed")
    from bidemosyn.errors import MissingExtraError
    from bidemosyn.workcell import resolve_workcell

    try:
        return resolve_workcell("panda-pair")
    except MissingExtraError as exc:
        pytest.skip(str(exc))


@pytest.fixture(scope="session")
def robots(request) -> dict[str, RobotModel]:
    return {}


@pytest.fixture(params=PLATFORMS)
def robot(request, robots) -> RobotModel:
    """Each platform in turn (session-cached)."""
    name = request.param
    if name not in robots:
        source = request.getfixturevalue("panda_workcell") if name == "panda" else name
        robots[name] = RobotModel.from_workcell(source)
    return robots[name]


@pytest.fixture(scope="session")
def primary() -> RobotModel:
    return RobotModel.from_workcell("primary")


@pytest.fixture
def robot_of(request, robots):
    """``robot_of(name)``: the platform ``name`` (``primary``, ``humanoid``, ``panda``), session-cached."""
    def get(name: str) -> RobotModel:
        if name not in robots:
            source = request.getfixturevalue("panda_workcell") if name == "panda" else name
            robots[name] = RobotModel.from_workcell(source)
        return robots[name]
    return get
