"""The twin's scripted pouring demo as a joint log, for the round-trip tests."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pytest


class PouringLog(NamedTuple):
    """The demo dir, its stream's joints by IK and what stream_to_keyposes finds in its stream."""

    demo: object  # Demonstration
    t: np.ndarray  # (N,)
    names: list[str]  # 12 arm joints, left then right
    q: np.ndarray  # (N, 12)
    grip: dict  # arm -> (N,) 0/1
    keyposes: list  # stream_to_keyposes(demo.stream)


@pytest.fixture(scope="session")
def pouring_log(tmp_path_factory) -> PouringLog:
    """write_demo(pouring); the joints of every stream sample by IK of its TCP poses (each
    seeded with the previous sample's solution, the first with home), so that FK of the log
    reproduces the stream to 1e-6 m."""
    from bidemosyn.deconstruct.keyposes import stream_to_keyposes
    from bidemosyn.demo import ARMS, load_demo
    from bidemosyn.geometry import pose7_to_T
    from bidemosyn.robot import IKConfig, IKSolver, RobotModel
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.tasks import get_task

    root = tmp_path_factory.mktemp("pouring-log")
    write_demo(get_task("pouring"), root / "demo")
    demo = load_demo(root / "demo")
    robot = RobotModel.from_workcell("primary")
    ik = IKSolver(robot, IKConfig(pos_tol=1e-6, rot_tol=1e-5, max_iters=200))
    s = demo.stream
    cols, names = [], []
    for arm in ARMS:
        q_prev, qs = robot.home(arm), []
        for pose in s.pose(arm):
            res = ik.solve(arm, pose7_to_T(pose), q_ref=q_prev)
            assert res.success, (arm, res.reason, res.pos_error)
            qs.append(res.q)
            q_prev = res.q
        cols.append(np.array(qs))
        names += list(robot.arms[arm].joints)
    grip = {"left": s.left_gripper.copy(), "right": s.right_gripper.copy()}
    return PouringLog(demo, s.t.copy(), names, np.concatenate(cols, axis=1), grip, stream_to_keyposes(s))
