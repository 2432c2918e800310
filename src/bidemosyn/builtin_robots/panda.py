"""``panda-pair``: two Franka Emika Pandas (7 joints each) from the ``example-robot-data``
wheel (extra ``robots``), mounted on the short edges of a 1.1 m × 0.7 m table, facing each
other."""

from __future__ import annotations

from typing import Any

from .packages import example_robot_data_dir
from .table_pair import table_pair

PANDA_HOME = [0.0, -0.5, 0.0, -2.2, 0.0, 1.7, 0.785]  # rad


def panda_pair() -> dict[str, Any]:
    """The workcell document of two Pandas: the URDF with STL collision meshes, mounted twice."""
    root = example_robot_data_dir()
    urdf = root / "panda_description" / "urdf" / "panda.urdf"
    arms = {}
    for side in ("left", "right"):
        p = f"{side}_"
        arms[side] = {
            "joints": [f"{p}panda_joint{i}" for i in range(1, 8)],
            "tcp_site": f"{p}panda_hand_tcp",
            "gripper_actuator": f"{p}gripper",
            "gripper_joints": [f"{p}panda_finger_joint1", f"{p}panda_finger_joint2"],
            "gripper_max_opening": 0.08,
            "base_body": f"{p}panda_link0",
            "home": PANDA_HOME,
        }
    return table_pair("panda-pair", urdf, arms, 0.55, root.parent)
