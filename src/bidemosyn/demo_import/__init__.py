"""Import a demo from a robot's joint log: a ROS 2 bag, an MCAP file, a LeRobot episode or a CSV.

Public API::

    logs = read_log("rosbag2", "bag/", joint_topic="/joint_states", gripper_topics=["/gripper"])
    demo = build_demo(logs, RobotModel.from_workcell("primary"), parse_objects("bottle:left"),
                      task="pouring", workcell="primary")
    write_demo_dir(demo, "demo/")        # a new folder, written atomically

``bidemosyn demo import`` is its command line (docs/demo_import.md). The names are imported
on first use, so that the CLI reads :class:`ImportConfig` without loading the robot model.
"""

from __future__ import annotations

from importlib import import_module
from typing import Any

_EXPORTS = {
    "ImportConfig": "config", "JointLog": "joint_log",
    "SOURCES": "sources", "parse_joint_map": "sources", "read_log": "sources",
    "read_rosbag2": "rosbag", "read_mcap": "mcap_log", "read_lerobot": "lerobot", "read_csv_log": "csv_log",
    "build_demo": "build", "check_new_dir": "build", "parse_objects": "build", "write_demo_dir": "build",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(import_module(f".{_EXPORTS[name]}", __name__), name)
