"""pouring on a small arm that is not built in: two UR3s (0.5 m reach) written by
benchmarks/unseen_robots.py as docs/robots.md tells a user. The side pinch along y is out of
reach in the rows nearest the camera, and with it the reference pour point: the pinch turns
toward the arm, and where the pour is still out of reach it moves toward the left arm."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

UNSEEN = Path(__file__).resolve().parents[3] / "benchmarks" / "unseen_robots.py"


@pytest.fixture(scope="module")
def ur3_scene(tmp_path_factory):
    pytest.importorskip("cmeel", reason="example-robot-data (extra 'robots') is not installed")
    spec = importlib.util.spec_from_file_location("unseen_robots", UNSEEN)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    path = mod.write_workcell("ur3-pair", tmp_path_factory.mktemp("robots"))
    from bidemosyn.twin.scene import build_scene
    from bidemosyn.twin.tasks import get_task

    return build_scene(get_task("pouring"), platform=str(path))


def _side_pinch_reach(scene, task):
    """(cells the side pinch along y reaches, cells) for the bottle's side of the grid."""
    from bidemosyn.demo import Arm
    from bidemosyn.robot.collision import CollisionWorld
    from bidemosyn.twin.tasks.pouring import _ik_solver, bottle_grasp, grasp_height
    from bidemosyn.twin.tasks.poses import approach_y

    solver = _ik_solver(scene)
    world = CollisionWorld(solver.robot)
    world.set_gripper(Arm.LEFT, 0.0)
    z = scene.workcell.table_height + grasp_height(scene, scene.instance("bottle").height, 1.0)
    cells = task.grid.centres(scene.workcell.workspace, task.object("bottle").side)
    n = sum(bool(solver.solve(Arm.LEFT, bottle_grasp([c[0], c[1], z], approach_y(scene, "left")), scene.joints("left"),
                              is_free=lambda q: world.is_free({Arm.LEFT: q})).success) for c in cells)
    return n, len(cells)


def test_the_pinch_turns_where_a_small_arm_misses_the_side_pinch_in_many_cells(ur3_scene):
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.twin.tasks.pouring import PINCH_KEEP_FRACTION, grasp_height, pinch_toward

    task = get_task("pouring")
    n, cells = _side_pinch_reach(ur3_scene, task)
    assert n < PINCH_KEEP_FRACTION * cells
    toward = pinch_toward(ur3_scene, task, grasp_height(ur3_scene, ur3_scene.instance("bottle").height, 1.0))
    assert toward is not None and 0.0 < np.rad2deg(toward) < 90.0  # turned toward the arm's own side (+x)
    # the bottle stands turned with it, so that a square bottle meets the pinch face on
    assert task.placement_yaw(ur3_scene.workcell, "bottle") == pytest.approx(toward - np.pi / 2)


def test_the_pour_moves_toward_a_small_left_arm_until_both_arms_reach_it(ur3_scene, monkeypatch):
    from bidemosyn.twin.tasks import get_task, pouring
    from bidemosyn.twin.tasks.pouring import MUG_TARGET, POUR_FROM, POUR_SHIFT_STEP, pour_reached, pour_shift

    task = get_task("pouring")
    # with the side pinch along y (kept), the reference pour point is out of the left UR3's reach
    monkeypatch.setattr(pouring, "pinch_toward", lambda *a: None)
    reference = task._fitted(ur3_scene, (0.0, 0.0))
    total = len(reference.keyposes) - (POUR_FROM - 2) + 1
    assert pour_reached(ur3_scene, reference) < total  # the reference pour point is out of reach
    shift = pour_shift(ur3_scene, task, reference)
    assert shift > 0 and round(shift / POUR_SHIFT_STEP, 6).is_integer()
    moved = task._fitted(ur3_scene, (0.0, 0.0), 0.0, shift)
    assert pour_reached(ur3_scene, moved) == total
    if shift > POUR_SHIFT_STEP:  # the smallest shift that reaches: one step less does not
        assert pour_reached(ur3_scene, task._fitted(ur3_scene, (0.0, 0.0), 0.0, shift - POUR_SHIFT_STEP)) < total
    # the mug hovers that much nearer the left arm (-x), the bottle tilts over it
    d = moved.keyposes[POUR_FROM].right.T_world_tcp[:3, 3] - reference.keyposes[POUR_FROM].right.T_world_tcp[:3, 3]
    np.testing.assert_allclose(d, [-shift, 0.0, 0.0], atol=1e-9)
    assert MUG_TARGET[0] - shift > -ur3_scene.workcell.workspace.size[0] / 2


def test_the_scripted_demo_pours_on_two_ur3s(ur3_scene):
    from bidemosyn.twin.executor import ExecutorConfig, execute
    from bidemosyn.twin.tasks import get_task

    task = get_task("pouring")
    res = execute(ur3_scene, task.script(ur3_scene).keyposes, ExecutorConfig())
    assert res.ok, res
    assert task.check_success(ur3_scene)
