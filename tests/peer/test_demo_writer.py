from __future__ import annotations

import numpy as np

from bidemosyn.capture import load_capture
from bidemosyn.demo import load_demo
from bidemosyn.taskspec import load_task_spec


def test_the_demo_dir_loads_and_its_demo_succeeds_in_the_peer(insertion_demo):
    assert insertion_demo.execution.success and insertion_demo.execution.max_reward == 4
    demo = load_demo(insertion_demo.path)
    assert demo.workcell == "aloha" and [o.name for o in demo.objects] == ["peg", "socket"]
    assert all(kp.left.joints is not None and kp.right.joints is not None for kp in demo.keyposes)
    cap = load_capture(insertion_demo.path / "observation")
    assert cap.rgb.shape == (480, 640, 3) and np.isfinite(cap.depth).mean() > 0.3  # the table; no floor
    assert abs(cap.depth[240, 320] - 0.8) < 0.005  # the camera 0.8 m above the table top, looking down
    assert set(cap.robot_joints) == {"left", "right"}
    spec = load_task_spec(insertion_demo.path / "task.yaml")
    assert {o.category for o in spec.objects.values()} == {"box"}
