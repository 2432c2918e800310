"""Each task's checker: true in a success state, false in failure states (physical state only)."""

import mujoco
import numpy as np
import pytest

from bidemosyn.geometry import R_to_quat, rot_y
from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.thread import engaged


def _set_free(scene, name, p, R=np.eye(3)):
    j = scene.model.body(scene.objects[name].body).jntadr[0]
    a = scene.model.jnt_qposadr[j]
    scene.data.qpos[a:a + 7] = [*p, *R_to_quat(R)]
    mujoco.mj_forward(scene.model, scene.data)


def _plug(scene, depth, dy=0.0, tilt_deg=0.0):
    mi, ci = scene.objects["marker"].instance, scene.objects["cap"].instance
    _set_free(scene, "marker", [0, 0, 0.2])
    x_c = mi.size[0] / 2 - depth + ci.length / 2
    _set_free(scene, "cap", [x_c, dy, 0.2], rot_y(np.deg2rad(tilt_deg)))


def test_plugpen_checker(make_scene):
    task, scene = get_task("plugpen"), make_scene("plugpen")
    assert not task.check_success(scene)  # lying apart on the table
    _plug(scene, 0.014)
    assert task.check_success(scene)
    _plug(scene, 0.003)
    assert not task.check_success(scene)  # only touching the socket
    _plug(scene, 0.014, dy=0.012)
    assert not task.check_success(scene)  # beside the bore
    _plug(scene, 0.014, tilt_deg=40)
    assert not task.check_success(scene)  # crossed axes


def _drops_at(scene, p_world):
    m, d = scene.model, scene.data
    for b, p in zip(scene.particles, p_world):
        a = m.jnt_qposadr[m.body_jntadr[b]]
        d.qpos[a:a + 3] = np.asarray(p) - m.body_pos[b]
    mujoco.mj_forward(m, d)


def test_pouring_checker_counts_particles_inside_the_mug(make_scene):
    task, scene = get_task("pouring"), make_scene("pouring")
    assert not task.check_success(scene)  # all in the bottle
    mug = scene.objects["mug"].instance
    T = scene.object_pose("mug")
    centre = T[:3, 3] + T[:3, :3] @ [mug.axis_x, 0, 0]
    n = len(scene.particles)
    inside = [centre + [0, 0, -mug.height / 2 + 0.02 + 0.001 * k] for k in range(n)]
    outside = [centre + [0.3, 0.1, 0.01 * k] for k in range(n)]
    half = (n + 1) // 2
    _drops_at(scene, inside[:half] + outside[half:])
    assert task.check_success(scene)
    _drops_at(scene, inside[:half - 1] + outside[half - 1:])
    assert not task.check_success(scene)
    _drops_at(scene, [centre + [mug.inner_r + 0.01, 0, 0]] * n)  # just outside the wall
    assert not task.check_success(scene)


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
