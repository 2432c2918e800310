"""pouring's checker counts the particles inside the mug, in a square mug's corners too."""

import mujoco
import numpy as np

from bidemosyn.twin.tasks import get_task
from bidemosyn.twin.tasks.pouring import particles_in_mug
from bidemosyn.twin.tasks.unscrew_pouring import DROP_R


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


def test_drops_in_a_square_mugs_corners_stay_and_count(make_scene):
    scene = make_scene("unscrew+pouring", {"mug": "mug_square"})
    m, d = scene.model, scene.data
    mug = scene.objects["mug"].instance
    T = scene.object_pose("mug")
    c = mug.inner_r - DROP_R - 0.0005               # a drop touching both walls of a corner
    z = -mug.height / 2 + mug.wall + DROP_R + 0.002
    corners = [[mug.axis_x + sx * c, sy * c, z] for sx in (-1, 1) for sy in (-1, 1)]
    drops = scene.particles[:4]
    for b, p in zip(drops, corners):
        a = m.jnt_qposadr[m.body_jntadr[b]]
        d.qpos[a:a + 3] = T[:3, :3] @ p + T[:3, 3] - m.body_pos[b]
        d.qvel[m.jnt_dofadr[m.body_jntadr[b]]:][:3] = 0.0
    mujoco.mj_forward(m, d)
    before = particles_in_mug(scene)
    assert before == 4, f"drops in the bore's corners should count, got {before}"
    scene.step(int(0.5 / m.opt.timestep))
    z_mug = (np.linalg.inv(scene.object_pose("mug")) @ np.c_[d.xpos[drops], np.ones(4)].T)[2]
    assert (z_mug > -mug.height / 2 + mug.wall).all(), f"drops fell through the mug's bottom: z = {z_mug}"
    assert particles_in_mug(scene) == 4
