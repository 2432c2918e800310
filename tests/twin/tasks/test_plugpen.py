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


def test_the_demo_keeps_the_reference_layout_where_the_robot_is_clear(make_scene):
    """On the primary platform the reference grasps and alignment place are clear of the
    robot itself: the script is that layout's, exactly."""
    from bidemosyn.twin.tasks.plugpen import clear_when_aligned, layouts

    task, scene = get_task("plugpen"), make_scene("plugpen")
    first = layouts(scene)[0]
    assert first.marker_x == -scene.instance("marker").tip_len / 2 - 0.01 and first.cap_x == 0.0
    reference = task.scripted(scene, first)
    assert clear_when_aligned(scene, reference)
    script = task.script(scene)
    for a, b in zip(script.keyposes, reference.keyposes):
        assert np.array_equal(a.left.T_world_tcp, b.left.T_world_tcp) and np.array_equal(a.right.T_world_tcp, b.right.T_world_tcp)


def test_layouts_spread_the_grasps_only_as_far_as_the_objects_allow(make_scene):
    from bidemosyn.twin.tasks.plugpen import _finger_half_width, layouts

    scene = make_scene("plugpen")
    mi, ci = scene.instance("marker"), scene.instance("cap")
    pad = _finger_half_width(scene, "left")
    out = layouts(scene)
    assert len({(round(lay.marker_x, 9), round(lay.cap_x, 9)) for lay in out}) > 1
    assert min(lay.marker_x for lay in out) >= -mi.size[0] / 2 + pad - 1e-9
    assert max(lay.cap_x for lay in out) <= ci.length / 2 - pad + 1e-9


def test_a_layout_whose_arms_meet_is_not_clear(make_scene):
    """Aligned with the cap's grasp on the marker's grasp, the two hands overlap."""
    from bidemosyn.twin.tasks.plugpen import Layout, clear_when_aligned, layouts

    task, scene = get_task("plugpen"), make_scene("plugpen")
    ref = layouts(scene)[0]
    crossed = task.scripted(scene, Layout(ref.marker_x, -0.06, ref.align))  # the cap grasped past its socket
    assert not clear_when_aligned(scene, crossed)
