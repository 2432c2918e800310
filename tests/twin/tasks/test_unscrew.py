"""unscrew's checker: the cap released, turned off its thread and lifted."""

from __future__ import annotations
import mujoco
import numpy as np
import pytest
from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.thread import engaged


@pytest.mark.parametrize("released, turns, lift, expected", [
    (True, 1.0, 0.03, True),     # unscrewed and lifted off
    (True, 1.0, 0.0, False),     # loose but still on the neck
    (False, 0.5, 0.002, False),  # half a turn: still threaded
    (True, 0.5, 0.03, False),    # released without the required turns
])
def test_unscrew_checker(make_scene, released, turns, lift, expected):
    task, scene = get_task("unscrew"), make_scene("unscrew")
    assert not task.check_success(scene)
    th = scene.threads["bottle"]
    scene.data.qpos[th.qadr_turn] = 2 * np.pi * turns
    scene.data.qpos[th.qadr_rise] = lift
    if released:
        scene.data.eq_active[th.eq_ids] = 0
    mujoco.mj_forward(scene.model, scene.data)
    assert engaged(scene.data, th) is not released
    assert task.check_success(scene) is expected
