"""The layout that ``panda-pair`` and ``ur5-pair`` share: two copies of one arm on the short
edges of a 1.1 m × 0.7 m table, facing each other, with the primary's workspace and a camera
above the near long edge."""

from __future__ import annotations

from pathlib import Path
from typing import Any


def table_pair(name: str, urdf: Path, arms: dict[str, Any], mount_x: float, package_root: Path) -> dict[str, Any]:
    """The workcell document of two mounted copies of ``urdf`` with bases at x = ∓``mount_x``
    (m); ``arms`` is the ``arms`` section, ``package_root`` the folder of ``package://`` URIs."""
    return {
        "name": name,
        "model": str(urdf),
        "arms": arms,
        # above the near long edge looking at the table, as the primary's main_cam
        "camera": {"name": "main_cam", "width": 960, "height": 540,
                   "pos": [0.0, -0.95, 1.0], "look_at": [0.0, 0.0, 0.0], "fovy": 60.0},
        "table": {"center": [0.0, 0.0, 0.0], "size": [1.1, 0.7]},
        "workspace": {"center": [0.0, 0.0], "size": [0.675, 0.615]},
        "mounts": {
            "left": {"prefix": "left_", "pos": [-mount_x, 0.0, 0.0], "yaw_deg": 0.0},
            "right": {"prefix": "right_", "pos": [mount_x, 0.0, 0.0], "yaw_deg": 180.0},
        },
        "package_dirs": {"example-robot-data": str(package_root)},
        "robot_prefixes": ["left_", "right_"],
    }
