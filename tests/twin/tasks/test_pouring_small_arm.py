"""pouring on a small arm that is not built in: two UR3s (0.5 m reach) written by
benchmarks/unseen_robots.py as docs/robots.md tells a user. The reference pour point lies
beyond the left UR3's reach of the horizontal pinch; the pour moves toward the left arm."""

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


def test_the_pour_moves_toward_a_small_left_arm_until_both_arms_reach_it(ur3_scene):
    from bidemosyn.twin.tasks import get_task
    from bidemosyn.twin.tasks.pouring import MUG_TARGET, POUR_FROM, POUR_SHIFT_STEP, pour_reached, pour_shift

    task = get_task("pouring")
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


def test_the_scripted_demo_pours_on_two_ur3s(ur3_scene, tmp_path):
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.tasks import get_task

    res = write_demo(get_task("pouring"), tmp_path / "demo", platform=str(ur3_scene.workcell.path))
    assert res.execution.ok and res.execution.success, res.execution
