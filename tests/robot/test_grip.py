"""The squeeze of generated gripper actuators: sized by :class:`GripForce`, and it holds."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from bidemosyn.errors import InputError
from bidemosyn.robot.gripper import GRAVITY, GripForce
from bidemosyn.robot.loading import load_spec
from bidemosyn.workcell import load_workcell


def test_pad_force_holds_the_payload_with_the_safety_factor() -> None:
    g = GripForce(payload=0.4, accel=2.0, safety_factor=1.5, twist_torque=0.0)
    mu = 0.8
    # two pads of friction mu carry safety_factor x the payload's weight plus its inertia
    assert 2 * mu * g.pad_force(mu) == pytest.approx(1.5 * 0.4 * (GRAVITY + 2.0))


def test_pad_force_also_carries_the_twist_torque() -> None:
    mu, still = 1.3, GripForce(twist_torque=0.0)
    g = GripForce(twist_torque=0.06, twist_radius=0.02)
    # the torque pulls at the pads with 0.06 / 0.02 = 3 N, carried on top of the payload
    assert 2 * mu * (g.pad_force(mu) - still.pad_force(mu)) == pytest.approx(g.safety_factor * 3.0)
    assert GripForce(twist_radius=0.01).pad_force(mu) > GripForce().pad_force(mu)  # a thinner object needs more
    assert GripForce().pad_force(mu) == pytest.approx(20.93, abs=0.01)  # the defaults (docs/robots.md)


def test_grip_section_errors_name_the_field(tmp_path: Path) -> None:
    assert GripForce.from_document(None, tmp_path) == GripForce()
    assert GripForce.from_document({"payload": "0.3"}, tmp_path).payload == 0.3
    with pytest.raises(InputError, match="grip.safety_factor"):
        GripForce.from_document({"safety_factor": 0}, tmp_path)
    with pytest.raises(InputError, match="grip"):
        GripForce.from_document({"weight": 1.0}, tmp_path)
    assert GripForce.from_document({"twist_torque": 0}, tmp_path).twist_torque == 0.0
    with pytest.raises(InputError, match="grip.twist_radius"):
        GripForce.from_document({"twist_radius": 0}, tmp_path)


def _held_box_drop(wc, mass: float) -> float:
    """m that a box of ``mass`` (kg) between the closed left fingers falls in 1 s of gravity."""
    spec = load_spec(wc)
    m = spec.compile()
    d = mujoco.MjData(m)
    arm = wc.arms["left"]
    for j, q in zip(arm.joints, arm.home):
        d.qpos[m.jnt_qposadr[m.joint(j).id]] = q
        d.ctrl[m.actuator(f"{j}_pos").id] = q
    mujoco.mj_forward(m, d)
    site = m.site(arm.tcp_site).id
    R, p = d.site_xmat[site].reshape(3, 3), d.site_xpos[site].copy()
    # a box 30 mm across the closing axis (TCP x), its top 5 mm below the fingertips' base
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, R.flatten())
    box = spec.worldbody.add_body(name="held_box", pos=p.tolist(), quat=quat.tolist(), gravcomp=1.0)
    box.add_freejoint()
    box.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.015, 0.012, 0.008], mass=mass)
    m = spec.compile()
    d2 = mujoco.MjData(m)
    d2.qpos[: d.qpos.size] = d.qpos
    d2.qpos[d.qpos.size : d.qpos.size + 3] = p
    d2.qpos[d.qpos.size + 3 : d.qpos.size + 7] = quat
    d2.ctrl[:] = d.ctrl
    d2.ctrl[m.actuator(arm.gripper_actuator).id] = 1.0
    mujoco.mj_step(m, d2, 400)  # close on the floating box
    b = m.body("held_box").id
    z0 = d2.xpos[b, 2]
    m.body_gravcomp[b] = 0.0
    mujoco.mj_step(m, d2, 500)
    return float(z0 - d2.xpos[b, 2])


def test_a_generated_gripper_holds_its_payload_and_not_much_more(panda_workcell: Path) -> None:
    wc = load_workcell(panda_workcell)
    grip = GripForce()
    # soft contacts creep a few mm under load (1.8 mm for 0.1 kg, 5 mm for 1 kg in 1 s)
    assert _held_box_drop(wc, grip.payload) < 0.01, "the payload should stay in the closed fingers"
    # friction can carry safety_factor x (payload (g + accel) + twist_torque / twist_radius) / g
    # kg against gravity alone
    limit = grip.safety_factor * (grip.payload * (GRAVITY + grip.accel) + grip.twist_torque / grip.twist_radius) / GRAVITY
    assert _held_box_drop(wc, 2 * limit) > 0.02, "twice what friction can carry should slide out"
