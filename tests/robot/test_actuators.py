"""The arms' position actuators track joint targets (the executor commands only those)."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bidemosyn.demo import Arm
from bidemosyn.robot import CollisionWorld, RobotModel
from bidemosyn.workcell import load_workcell


@pytest.mark.parametrize("platform", ["primary", "humanoid"])
def test_position_actuators_track_a_ramped_target(platform: str) -> None:
    wc = load_workcell(platform)
    m = mujoco.MjModel.from_xml_path(str(wc.model_path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("home").id)
    world = CollisionWorld(RobotModel.from_workcell(wc))
    step = np.array([0.3, 0.2, -0.3, 0.3, 0.3, 0.5])
    for side in ("left", "right"):
        arm = wc.arms[side]
        adr = [m.jnt_qposadr[m.joint(j).id] for j in arm.joints]
        acts = [m.actuator(f"{side}_a{i + 1}").id for i in range(len(arm.joints))]
        home = np.asarray(arm.home)
        # a motion the arm can make without touching itself (mirrored arms need the mirrored step)
        target = next(home + s * step for s in (1, -1) if world.is_free({Arm(side): home + s * step}))
        lag = 0.0
        for k in range(1000):
            d.ctrl[acts] = home + min(1.0, k / 500) * (target - home)
            mujoco.mj_step(m, d)
            lag = max(lag, float(np.max(np.abs(d.qpos[adr] - d.ctrl[acts]))))
        assert lag < 0.02, f"{side}: lag {lag:.4f} rad while following a 0.6 rad/s ramp"
        assert np.max(np.abs(d.qpos[adr] - target)) < 1e-3, "settles on the target"
        assert np.max(np.abs(d.qvel)) < 1e-3, "and stays still (gravity compensated, no oscillation)"
