"""The workspace-reach probe of ``robot check``: each arm's top-down reach of the workspace."""

from __future__ import annotations

import shutil

import numpy as np
import yaml
from typer.testing import CliRunner

from bidemosyn.cli import app
from bidemosyn.demo import Arm
from bidemosyn.robot import RobotModel
from bidemosyn.robot.collision import CollisionWorld
from bidemosyn.robot.workspace_reach import ReachConfig, down_pose, workspace_grid, workspace_reach
from bidemosyn.workcell import builtin_workcells

COARSE = ReachConfig(spacing_m=0.1)


def _widened(tmp_path, factor: float):
    """A copy of the primary workcell whose workspace is ``factor`` times as large."""
    dst = tmp_path / "workcell"
    shutil.copytree(builtin_workcells()["primary"].parent, dst)
    path = dst / "workcell.yaml"
    doc = yaml.safe_load(path.read_text())
    doc["workspace"]["size"] = [factor * s for s in doc["workspace"]["size"]]
    path.write_text(yaml.safe_dump(doc))
    return path


def test_down_pose_points_the_tcp_down_with_the_fingers_at_the_yaw() -> None:
    T = down_pose(0.1, -0.2, 0.3, np.pi / 2)
    np.testing.assert_allclose(T[:3, 2], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(T[:3, 0], [0, 1, 0], atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(T[:3, :3]), 1.0)
    np.testing.assert_allclose(T[:3, 3], [0.1, -0.2, 0.3])


def test_grid_covers_the_workspace_edges() -> None:
    robot = RobotModel.from_workcell("primary")
    ws = robot.workcell.workspace
    pts = workspace_grid(robot, 0.1)
    np.testing.assert_allclose(pts.min(axis=0), np.asarray(ws.center) - np.asarray(ws.size) / 2)
    np.testing.assert_allclose(pts.max(axis=0), np.asarray(ws.center) + np.asarray(ws.size) / 2)


def test_primary_arms_reach_their_own_halves_and_not_beyond_a_widened_workspace(tmp_path) -> None:
    robot = RobotModel.from_workcell("primary")
    reach = workspace_reach(robot, CollisionWorld(robot), COARSE)
    assert reach.either_share == 1.0
    for arm in (Arm.LEFT, Arm.RIGHT):
        r = reach.arms[arm]
        assert r.own_half_share == 1.0 and r.missed_box() is None
        sign = -1 if arm is Arm.LEFT else 1
        assert np.all(sign * r.points_xy[:, 0] >= -1e-9)  # the half on its base's side
    wide = RobotModel.from_workcell(_widened(tmp_path, 2.0))
    far = workspace_reach(wide, CollisionWorld(wide), COARSE)
    assert far.either_share < 1.0
    for arm in (Arm.LEFT, Arm.RIGHT):
        r = far.arms[arm]
        assert r.own_half_share < 1.0
        lo, hi = r.missed_box()
        assert np.all(hi >= lo)
    assert set(far.summary()) == {"left_own_half", "right_own_half", "either"}


def test_cli_warns_when_an_arm_misses_its_own_half(tmp_path) -> None:
    res = CliRunner().invoke(app, ["robot", "check", str(_widened(tmp_path, 2.0)), "--samples", "4"])
    assert res.exit_code == 0, res.output
    assert "warning: the left arm misses" in res.output and "workspace" in res.output
