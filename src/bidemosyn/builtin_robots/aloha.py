"""``aloha``: the bimanual ViperX 300s of gym-aloha (extra ``aloha``), as its joint-controlled
``bimanual_viperx_*.xml`` scenes place them: bases at x = ±0.469 m facing each other across
the 1.22 m × 0.76 m table whose top is the world plane z = 0.

The workcell's model is a robot-only copy of the peer's scene (table, arms, lights and
cameras; the task objects, free bodies and keyframes removed), written next to the workcell
file in the cache folder, with what the workcell names: a TCP site between each gripper's
finger pads and named actuators (``<arm>_<joint>``; ``<arm>_gripper`` drives the left
finger, ``<arm>_gripper_mirror`` the right one). The right finger's slide axis is flipped
(range 0.021-0.057 m like the left one's, the peer's -0.057 to -0.021), so that both open
toward the same end of their range, as the robot model expects; the peer's physics keeps
its own scene.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path
from typing import Any

from ..readers import write_text_atomic
from .packages import cache_dir, distribution_dir

ARM_JOINTS = ("waist", "shoulder", "elbow", "forearm_roll", "wrist_angle", "wrist_rotate")
ALOHA_HOME = [0.0, -0.96, 1.16, 0.0, -0.3, 0.0]  # gym_aloha.constants.START_ARM_POSE, rad
TCP_X = 0.13  # m along gripper_link x: between the finger pads, 2.4 cm behind the tips
TCP_QUAT = [0.5, 0.5, 0.5, 0.5]  # z_tcp = gripper x (approach), x_tcp = gripper y (closing)
GRIPPER_MAX_OPENING = 0.066  # m between the pads with both fingers at 0.057
TABLE = {"center": [0.0, 0.6, 0.0], "size": [1.2192, 0.762]}  # tabletop.stl at body (0, .6, 0)
# the peer's samplers put object centres in x [-0.2, 0.2], y [0.4, 0.6]; plus the peg's
# half length (6 cm) turned by up to 20 degrees
WORKSPACE = {"center": [0.0, 0.5], "size": [0.56, 0.34]}
PREFIX = {"left": "vx300s_left/", "right": "vx300s_right/"}


def aloha_assets_dir() -> Path:
    """``gym_aloha/assets`` of the installed gym-aloha wheel."""
    return distribution_dir("gym-aloha", "gym_aloha/assets", "aloha", "the ALOHA robot model of gym-aloha")


@lru_cache(maxsize=4)
def robot_only_xml(assets: Path) -> str:
    """MJCF text of the peer's transfer-cube scene without its cube (every body with a free
    joint), with TCP sites, named actuators and absolute mesh paths (once per process)."""
    import mujoco

    spec = mujoco.MjSpec.from_file(str(assets / "bimanual_viperx_transfer_cube.xml"))
    spec.meshdir = str(assets)
    for body in list(spec.bodies):
        if any(j.type == mujoco.mjtJoint.mjJNT_FREE for j in body.joints):
            spec.delete(body)
    for key in list(spec.keys):
        spec.delete(key)
    # every robot body states its inertia; the peer's group range (4-5, its collision meshes)
    # would leave bodies added to this model (the twin's objects, geoms of group 0) massless
    spec.compiler.inertiagrouprange = [0, mujoco.mjNGROUP - 1]
    for side, p in PREFIX.items():
        spec.body(f"{p}gripper_link").add_site(name=f"{side}_tcp", pos=[TCP_X, 0, 0], quat=TCP_QUAT,
                                               size=[0.005, 0, 0], group=5, rgba=[0, 1, 0, 0])
    names = {f"{p}{j}": f"{side}_{j}" for side, p in PREFIX.items() for j in ARM_JOINTS}
    names |= {f"{p}left_finger": f"{side}_gripper" for side, p in PREFIX.items()}
    names |= {f"{p}right_finger": f"{side}_gripper_mirror" for side, p in PREFIX.items()}
    for act in spec.actuators:
        act.name = names[act.target]
        if act.target.endswith("right_finger"):
            act.ctrlrange = -act.ctrlrange[::-1]
    for p in PREFIX.values():  # both fingers open toward the upper end of the same range
        j = spec.joint(f"{p}right_finger")
        j.axis, j.range = -j.axis, -j.range[::-1]
    return spec.to_xml()


def aloha() -> dict[str, Any]:
    """The workcell document of the ALOHA pair; writes ``robot.xml`` into the cache folder
    (atomically, when its content differs)."""
    assets = aloha_assets_dir()
    text = robot_only_xml(assets)
    model = cache_dir() / "workcells" / "aloha" / "robot.xml"
    if not model.is_file() or model.read_text() != text:
        write_text_atomic(model, text)
    arms = {}
    for side, p in PREFIX.items():
        arms[side] = {
            "joints": [f"{p}{j}" for j in ARM_JOINTS],
            "tcp_site": f"{side}_tcp",
            "gripper_actuator": f"{side}_gripper",
            "gripper_joints": [f"{p}left_finger", f"{p}right_finger"],
            "gripper_max_opening": GRIPPER_MAX_OPENING,
            "base_body": f"{p[:-1]}",
            "home": ALOHA_HOME,
        }
    return {
        "name": "aloha",
        "model": str(model),
        "arms": arms,
        "camera": {"name": "top", "width": 640, "height": 480},
        "table": TABLE,
        "workspace": WORKSPACE,
        "source": f"gym-aloha: {assets / 'bimanual_viperx_transfer_cube.xml'}",
    }
