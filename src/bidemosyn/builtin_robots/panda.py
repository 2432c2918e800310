"""``panda-pair``: two Franka Emika Pandas (7 joints each) from the ``example-robot-data``
wheel (extra ``robots``), mounted on the short edges of a 1.1 m × 0.7 m table, facing each
other."""

from __future__ import annotations

from typing import Any

from .packages import example_robot_data_dir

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
    return {
        "name": "panda-pair",
        "model": str(urdf),
        "arms": arms,
        # above the near long edge looking at the table, as the primary's main_cam
        "camera": {"name": "main_cam", "width": 960, "height": 540,
                   "pos": [0.0, -0.95, 1.0], "look_at": [0.0, 0.0, 0.0], "fovy": 60.0},
        "table": {"center": [0.0, 0.0, 0.0], "size": [1.1, 0.7]},
        "workspace": {"center": [0.0, 0.0], "size": [0.675, 0.615]},
        "mounts": {
            "left": {"prefix": "left_", "pos": [-0.55, 0.0, 0.0], "yaw_deg": 0.0},
            "right": {"prefix": "right_", "pos": [0.55, 0.0, 0.0], "yaw_deg": 180.0},
        },
        "package_dirs": {"example-robot-data": str(root.parent)},
        "robot_prefixes": ["left_", "right_"],
    }
