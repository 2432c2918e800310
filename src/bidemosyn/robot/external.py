"""Robot descriptions shipped by third-party PyPI packages (to test that any robot works).

``example-robot-data`` (extra ``robots``) ships the Franka Emika Panda URDF with STL
collision meshes. :func:`write_panda_workcell` writes a workcell that mounts two Panda
copies on the short edges of the standard table, facing each other; nothing downloads at
run time, the files come from the installed wheel.
"""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import yaml

from ..errors import MissingExtraError
from ..workcell import WORKCELL_FORMAT

PANDA_HOME = [0.0, -0.5, 0.0, -2.2, 0.0, 1.7, 0.785]


def example_robot_data_dir() -> Path:
    """``.../share/example-robot-data/robots`` of the installed ``example-robot-data`` wheel."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise MissingExtraError("example-robot-data", "robots", "the third-party Panda workcell") from None
    root = Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    if not root.is_dir():
        raise MissingExtraError("example-robot-data", "robots", f"the robot descriptions (not found at {root})")
    return root


def write_panda_workcell(dest: Path) -> Path:
    """Write ``dest/workcell.yaml`` for two Pandas (7 joints each) and return its path."""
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
    data = {
        "format": WORKCELL_FORMAT,
        "name": "panda-pair",
        "model": str(urdf),
        "arms": arms,
        "camera": {"name": "none", "width": 960, "height": 540},
        "table": {"center": [0.0, 0.0, 0.0], "size": [1.1, 0.7]},
        "workspace": {"center": [0.0, 0.0], "size": [0.675, 0.615]},
        "mounts": {
            "left": {"prefix": "left_", "pos": [-0.55, 0.0, 0.0], "yaw_deg": 0.0},
            "right": {"prefix": "right_", "pos": [0.55, 0.0, 0.0], "yaw_deg": 180.0},
        },
        "package_dirs": {"example-robot-data": str(root.parent)},
        "robot_prefixes": ["left_", "right_"],
    }
    dest.mkdir(parents=True, exist_ok=True)
    path = dest / "workcell.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path
