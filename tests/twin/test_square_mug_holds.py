"""The square mug holds its liquid and its bore's corners count (unscrew+pouring's 5.5 mm drops).

Before the fix, ``add_tube`` closed every tube with a disc of radius inradius + wall/2 (40 mm
for ``mug_square``) while the square bore's corners reach 53.7 mm: drops in the corners fell
through, and ``particles_in_mug`` counted only the inscribed circle (38 mm).
"""

import mujoco
import numpy as np

from bidemosyn.twin.shapes import bore_covered_by_disc, in_bore
from bidemosyn.twin.tasks.pouring import particles_in_mug
from bidemosyn.twin.tasks.unscrew_pouring import DROP_R


def test_in_bore_is_the_bore_polygon():
    corner = [[0.035, 0.035]]                      # r = 49.5 mm, inside a 38 mm square bore
    assert in_bore(corner, 4, 0.038).all()
    assert not in_bore([[0.039, 0.0]], 4, 0.038).any()
    assert not in_bore(corner, 8, 0.038).any()     # outside the octagon (corner at 41.1 mm)
    assert in_bore([[0.0, 0.0], [0.0, -0.037]], 16, 0.040).all()
    assert not bore_covered_by_disc(4, 0.038, 0.040)   # mug_square: corners 53.7 mm > 40 mm
    assert bore_covered_by_disc(16, 0.040, 0.042)      # mug_round keeps its disc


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
