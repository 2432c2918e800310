"""The primary gripper holds a 0.5 kg bottle while the wrist tilts it by 90 degrees."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bidemosyn.workcell import load_workcell


def _scene_with_bottle(mass: float = 0.5, radius: float = 0.03):
    wc = load_workcell("primary")
    spec = mujoco.MjSpec.from_file(str(wc.model_path))
    m0 = spec.compile()
    d0 = mujoco.MjData(m0)
    mujoco.mj_resetDataKeyframe(m0, d0, 0)
    mujoco.mj_kinematics(m0, d0)
    sid = m0.site("left_tcp").id
    p_tcp = d0.site_xpos[sid].copy()
    z_tcp = d0.site_xmat[sid].reshape(3, 3)[:, 2]
    # bottle axis along the approach axis, its centre 55 mm past the TCP (clear of the rail)
    body = spec.worldbody.add_body(name="bottle", pos=p_tcp + 0.055 * z_tcp, gravcomp=1)
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[radius, 0.09, 0], mass=mass, name="bottle_geom")
    m = spec.compile()
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, 0)
    return m, d


def _bottle_in_tcp(m, d) -> np.ndarray:
    sid, bid = m.site("left_tcp").id, m.body("bottle").id
    return d.site_xmat[sid].reshape(3, 3).T @ (d.xpos[bid] - d.site_xpos[sid])


@pytest.mark.parametrize("radius", [0.02, 0.035])
def test_closed_gripper_holds_tilted_bottle(radius: float) -> None:
    m, d = _scene_with_bottle(radius=radius)
    grip, wrist = m.actuator("left_gripper").id, m.actuator("left_a4").id
    mujoco.mj_step(m, d, 250)
    d.ctrl[grip] = 1.0
    mujoco.mj_step(m, d, 250)
    m.body_gravcomp[m.body("bottle").id] = 0.0  # now gravity pulls on the bottle
    mujoco.mj_step(m, d, 250)
    before = _bottle_in_tcp(m, d)
    width = 0.08 - 2 * d.qpos[m.jnt_qposadr[m.joint("left_finger_a_joint").id]]
    assert width == pytest.approx(2 * radius, abs=0.002), "fingers should stop on the bottle"
    q4 = d.ctrl[wrist]
    for i in range(500):
        d.ctrl[wrist] = q4 - (np.pi / 2) * min(1.0, i / 400)
        mujoco.mj_step(m, d)
    mujoco.mj_step(m, d, 250)
    z_tcp = d.site_xmat[m.site("left_tcp").id].reshape(3, 3)[:, 2]
    assert abs(z_tcp[2]) < 0.1, "the tool axis should now be horizontal"
    drift = np.linalg.norm(_bottle_in_tcp(m, d) - before)
    assert drift < 0.003, f"bottle slipped {drift * 1000:.1f} mm in the grasp"


def test_open_gripper_drops_bottle() -> None:
    m, d = _scene_with_bottle()
    m.body_gravcomp[m.body("bottle").id] = 0.0
    z0 = d.qpos[-7 + 2]
    mujoco.mj_step(m, d, 250)
    assert d.qpos[-7 + 2] < z0 - 0.1, "an open gripper must not hold anything"
