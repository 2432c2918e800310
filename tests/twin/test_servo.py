"""The twin's generated arm servos: derived from the model, firm against a push at the TCP,
stable at the time step; the twin's own platforms keep theirs."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bidemosyn.twin.scene import build_scene
from bidemosyn.twin.servo import ServoConfig, lever_arms, uses_generated_servos
from bidemosyn.workcell import load_workcell


def test_the_twins_own_platforms_keep_their_servos():
    assert not uses_generated_servos(load_workcell("primary"))
    assert not uses_generated_servos(load_workcell("humanoid"))


def test_lever_arms_bound_the_distance_from_each_axis_to_the_tcp():
    scene = build_scene("plugpen", platform="primary", settle=False)
    m, d = scene.model, scene.data
    mujoco.mj_forward(m, d)
    for idx in scene.arms.values():
        r = lever_arms(m, d, idx.dadr, idx.tcp_site)
        p = d.site_xpos[idx.tcp_site]
        for dof, r_j in zip(idx.dadr, r):
            j = m.dof_jntid[dof]
            v = p - d.xanchor[j]
            assert np.linalg.norm(v - d.xaxis[j] * (v @ d.xaxis[j])) <= r_j + 1e-9
        assert np.all(np.diff(r) <= 1e-9)  # nearer the tip, shorter


@pytest.fixture(scope="module")
def aloha_scene():
    pytest.importorskip("gym_aloha", reason="the aloha extra is not installed")
    return build_scene("plugpen", platform="aloha")


def test_a_generated_servo_holds_a_push_at_the_tcp(aloha_scene):
    """20 N pushing the TCP along its approach moves it by at most the configured 1 mm per
    joint, where ALOHA's own wrists (kp 10-50) gave way by millimetres per newton."""
    s = aloha_scene
    m, d = s.model, s.data
    cfg = ServoConfig()
    assert np.all(m.dof_frictionloss[s.arms["left"].dadr] == 0)
    idx = s.arms["left"]
    p0 = d.site_xpos[idx.tcp_site].copy()
    z = d.site_xmat[idx.tcp_site].reshape(3, 3)[:, 2]
    body = m.site_bodyid[idx.tcp_site]
    force = 20.0
    for _ in range(500):  # 1 s
        d.xfrc_applied[:] = 0
        mujoco.mj_applyFT(m, d, force * z, np.zeros(3), d.site_xpos[idx.tcp_site], body, d.qfrc_applied)
        s.step()
        d.qfrc_applied[:] = 0
    moved = float(np.linalg.norm(d.site_xpos[idx.tcp_site] - p0))
    assert np.all(np.isfinite(d.qpos))
    assert moved <= len(idx.dadr) * force / cfg.tcp_stiffness
    assert moved > 0  # the push did reach the arm


def test_generated_gripper_fingers_open_fully(aloha_scene):
    """A generated gripper actuator's fingers carry no dry friction (ALOHA's file gives them
    30 N, which held them 13 mm short of open against the actuator's 5000 N/m)."""
    s = aloha_scene
    m, d = s.model, s.data
    s.step(int(round(0.5 / m.opt.timestep)))
    for idx in s.arms.values():
        assert np.all(m.dof_frictionloss[idx.finger_dadr] == 0)
        q = d.qpos[[m.jnt_qposadr[m.dof_jntid[k]] for k in idx.finger_dadr]]
        upper = m.jnt_range[[m.dof_jntid[k] for k in idx.finger_dadr], 1]
        assert np.all(np.abs(q - upper) < 5e-4)
