"""plugpen's checker: the cap on the marker's tip counts, apart or tilted it does not."""

from __future__ import annotations
import mujoco
import numpy as np
from bidemosyn.geometry import R_to_quat
from bidemosyn.geometry import rot_y
from bidemosyn.twin.tasks import get_task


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
