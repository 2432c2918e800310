"""Built-in workcells from installed robot descriptions: skipped without example-robot-data."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from bidemosyn.errors import MissingExtraError
from tests.factories import project


def load_or_skip(name: str):
    """The workcell ``name``; skips the test when its robot package (extra) is missing."""
    from bidemosyn.workcell import load_workcell

    try:
        return load_workcell(name)
    except MissingExtraError as exc:
        pytest.skip(str(exc))


def at_home(name: str):
    """(workcell, model, data) of built-in ``name``, compiled through robot.loading, arms at home."""
    from bidemosyn.robot.loading import load_spec

    wc = load_or_skip(name)
    m = load_spec(wc).compile()
    d = mujoco.MjData(m)
    for arm in wc.arms.values():
        for j, q in zip(arm.joints, arm.home):
            d.qpos[m.jnt_qposadr[m.joint(j).id]] = q
    mujoco.mj_forward(m, d)
    return wc, m, d


def assert_camera_sees_workspace_and_home_grippers(name: str) -> None:
    wc, m, d = at_home(name)
    W, H = wc.camera.width, wc.camera.height
    assert m.vis.global_.offwidth >= W and m.vis.global_.offheight >= H
    (cx, cy), (sx, sy) = wc.workspace.center, wc.workspace.size
    points = [np.array([cx + ax * sx / 2, cy + ay * sy / 2, wc.table_height]) for ax in (-1, 1) for ay in (-1, 1)]
    points += [d.site_xpos[m.site(arm.tcp_site).id] for arm in wc.arms.values()]
    for p in points:
        u, v = project(m, d, wc.camera.name, p, W, H)
        assert 0 <= u <= W and 0 <= v <= H, f"{p} projects to ({u:.0f}, {v:.0f}), outside {W}x{H}"


def assert_check_figures(name: str) -> None:
    """The robot check protocol on a small sample meets its targets (timings loosely: the
    machine is shared)."""
    from bidemosyn.robot.check import run_check
    from bidemosyn.robot.workspace_reach import ReachConfig

    load_or_skip(name)
    r = run_check(name, samples=40, seed=0, reach=ReachConfig(spacing_m=0.1))
    assert r.ik_success >= 0.99
    assert r.reach.either_share == 1.0 and all(a.own_half_share == 1.0 for a in r.reach.arms.values())
    assert r.n_plan >= 3 and r.plan_success >= 0.9
    assert r.ik_ms_median < 5 and r.plan_ms_median < 1000
