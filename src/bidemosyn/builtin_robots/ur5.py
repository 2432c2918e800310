"""``ur5-pair``: two Universal Robots UR5 arms (6 joints each, the joint-limited description:
+-pi) from the ``example-robot-data`` wheel (extra ``robots``), mounted on the short edges of
a 1.1 m x 0.7 m table facing each other, like ``panda-pair``.

The UR5 description ends at the flange (``tool0``) with no gripper, so each arm gets the
generic parallel gripper of :mod:`bidemosyn.robot.gripper` (80 mm opening, 50 mm fingers,
TCP ``<side>_gripper_tcp`` at the pad centre).
"""

from __future__ import annotations

from typing import Any

from .packages import example_robot_data_dir
from .table_pair import table_pair

UR5_HOME = [-0.263, -1.763, 1.799, -1.607, -1.571, -0.263]  # rad: TCP 0.25 m above the table, 0.42 m in front of the base, pointing down (fingers closing across y)
MOUNT_X = 0.62  # m: the bases stand just beyond the short edges


def ur5_pair() -> dict[str, Any]:
    """The workcell document of two UR5s, each with a generated parallel gripper."""
    root = example_robot_data_dir()
    urdf = root / "ur_description" / "urdf" / "ur5_joint_limited_robot.urdf"
    arms, grippers = {}, {}
    for side in ("left", "right"):
        p = f"{side}_"
        g = f"{p}gripper"
        grippers[side] = {"body": f"{p}tool0", "name": g}
        arms[side] = {
            "joints": [f"{p}{j}_joint" for j in ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")],
            "tcp_site": f"{g}_tcp",
            "gripper_actuator": f"{g}_act",
            "gripper_joints": [f"{g}_finger_a_joint", f"{g}_finger_b_joint"],
            "gripper_max_opening": 0.08,
            "base_body": f"{p}base_link",
            "home": UR5_HOME,
        }
    return {**table_pair("ur5-pair", urdf, arms, MOUNT_X, root.parent), "grippers": grippers}
