"""``baxter``: the dual-arm Rethink Baxter (7 joints per arm, one URDF with both arms and
its electric parallel grippers) from the ``example-robot-data`` wheel (extra ``robots``),
standing at the near long edge of a 1.1 m x 0.7 m table and facing across it.

What the description lacks and the workcell adds (:mod:`bidemosyn.robot.loading`):

* the robot's pose (``base``): its root (the torso's base frame, at the arm mounts' level
  minus 0.12 m) at ``BASE_POS``, turned by 90 deg so that it faces +y and its left arm is
  at -x like the twin's;
* the TCP: a site between the fingertips, ``TCP_DEPTH`` out of the gripper base (1 cm past
  the URDF's ``<side>_gripper`` endpoint frame), z along the approach, x the closing axis;
* the table (top at z = 0) and a camera above the table's far edge looking at the robot across it
  (from behind, its head hides the table);
* position actuators on the 14 arm joints and one 0..1 actuator per gripper on the tendon
  of its two finger slides (which mirror each other: ``l`` opens along +y, ``r`` along -y);
* the torso and pedestal collision meshes are COLLADA, which MuJoCo cannot read: they
  become the convex hulls of their vertices.
"""

from __future__ import annotations

from typing import Any

from .packages import example_robot_data_dir

BASE_POS = [0.0, -0.62, 0.05]  # m, world: the root's position (behind the near long edge)
BASE_YAW_DEG = 90.0
TCP_DEPTH = 0.1427  # m below the gripper base link: the middle of the fingertip pads
HOME = {
    "left": [-0.786, -1.478, -0.14, 1.892, 0.014, 1.158, -1.717],
    "right": [0.786, -1.478, 0.14, 1.892, -0.014, 1.158, 1.717],
}  # rad (s0, s1, e0, e1, w0, w1, w2): TCP 0.25 m above the table at x = -/+0.2, pointing down
OPENING = 0.068  # m between the standard narrow fingertips when open


def baxter() -> dict[str, Any]:
    """The workcell document of Baxter from ``baxter_description/urdf/baxter.urdf``."""
    root = example_robot_data_dir()
    urdf = root / "baxter_description" / "urdf" / "baxter.urdf"
    arms, sites = {}, {}
    for side, f in (("left", "l"), ("right", "r")):
        tcp = f"{side}_tcp"
        # the finger slides move along the gripper base's y: the site turns 90 deg about z so
        # that the fingers close along its x (the TCP convention)
        sites[tcp] = {"body": f"{side}_gripper_base_link", "pos": [0.0, 0.0, TCP_DEPTH],
                      "quat": [0.7071068, 0.0, 0.0, 0.7071068]}
        arms[side] = {
            "joints": [f"{side}_{j}" for j in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")],
            "tcp_site": tcp,
            "gripper_actuator": f"{side}_gripper_act",
            "gripper_joints": [f"{f}_gripper_l_finger_joint", f"{f}_gripper_r_finger_joint"],
            "gripper_max_opening": OPENING,
            "base_body": f"{side}_arm_mount",
            "home": HOME[side],
        }
    return {
        "name": "baxter",
        "model": str(urdf),
        "arms": arms,
        "camera": {"name": "main_cam", "width": 960, "height": 540,
                   "pos": [0.0, 0.75, 1.05], "look_at": [0.0, -0.05, 0.0], "fovy": 58.0},
        "table": {"center": [0.0, 0.0, 0.0], "size": [1.1, 0.7]},
        "workspace": {"center": [0.0, -0.05], "size": [0.6, 0.4]},
        "base": {"pos": BASE_POS, "yaw_deg": BASE_YAW_DEG},
        "sites": sites,
        # the SRDF (srdf/baxter_manipulation.srdf) disables these: the elbow's and the
        # forearm's extra collision cylinders overlap the next link when the joint bends
        "allowed_contacts": [[f"{side}_{a}", f"{side}_{b}"] for side in ("left", "right")
                             for a, b in (("upper_elbow_visual", "upper_forearm"),
                                          ("upper_forearm_visual", "lower_forearm"),
                                          ("upper_elbow_visual", "lower_elbow"),
                                          ("upper_forearm_visual", "upper_forearm"))],
        "package_dirs": {"example-robot-data": str(root.parent)},
        "robot_prefixes": ["left_", "right_", "l_gripper_", "r_gripper_"],
    }
