"""Writes the twin's dual-arm MJCF scenes (primary and humanoid) from a few parameters.

The shipped ``twin/assets/<name>/robot.xml`` files (and the humanoid's ``workcell.yaml``)
are the output of this module; rerun ``python -m bidemosyn.twin.workcells`` after changing
a parameter (and copy changed primary home angles into ``primary/workcell.yaml``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from .mjcf import ArmMount, ArmSpec, fmt, look_at_xyaxes, scene_xml
from ..errors import ConfigError

ASSETS = Path(__file__).resolve().parents[1] / "twin" / "assets"


AUBO_I5 = ArmSpec(d1=0.0985, a2=0.408, a3=0.376, d4=0.1215, d5=0.1025, d6=0.094)
PRIMARY_CAMERA_POS = (0.0, -0.35, 1.0)
PRIMARY_CAMERA_TARGET = (0.0, 0.06, 0.0)
PRIMARY_HOME = {
    "left_": (0.086, -0.512, 1.522, 0.56, -1.571, 0.086),
    "right_": (-1.09, -0.512, 1.522, 0.56, -1.571, -1.09),
}


def primary_xml() -> str:
    mounts = (ArmMount("left_", (-0.55, 0.0, 0.0), 0.0), ArmMount("right_", (0.55, 0.0, 0.0), math.pi))
    cam = (
        f'    <camera name="main_cam" pos="{fmt(*PRIMARY_CAMERA_POS)}" '
        f'xyaxes="{look_at_xyaxes(PRIMARY_CAMERA_POS, PRIMARY_CAMERA_TARGET)}" fovy="56"/>'
    )
    return scene_xml("bidemosyn_primary", AUBO_I5, mounts, cam, PRIMARY_HOME)


CR7 = ArmSpec(
    d1=0.15, a2=0.47, a3=0.42, d4=0.13, d5=0.10, d6=0.09, s2=0.13, s3=0.11,
    masses=(4.0, 7.0, 3.5, 1.3, 1.3, 0.6), max_opening=0.075,
)
@dataclass(frozen=True)
class HumanoidDesign:
    """Where and how the two CR7-like arms sit on the torso.

    shoulder: |x|, y, z (m) of the arm bases (left at -x, right at +x).
    pitch_deg: base z axis (the first joint axis) tilted down from world -y (forward) by this
        angle (0: pointing forward, 90: hanging straight down, -90: pointing up).
    out_deg: then yawed about world z towards its own side by this angle (90 with pitch 0:
        pointing sideways, away from the torso, like a human shoulder's pitch axis).
    home: joint angles (rad) of the left arm; the right arm mirrors them.
    """

    shoulder: tuple[float, float, float]
    pitch_deg: float
    out_deg: float
    home: tuple[float, ...]

    def __post_init__(self) -> None:
        if len(self.home) != 6:
            raise ConfigError(f"HumanoidDesign.home needs 6 joint angles, got {len(self.home)}", "home")
        if not -90.0 <= self.pitch_deg <= 90.0:
            raise ConfigError(f"HumanoidDesign.pitch_deg must be within -90..90, got {self.pitch_deg}", "pitch_deg")

    def homes(self) -> dict[str, tuple[float, ...]]:
        """Home angles per prefix; the mirror image negates every joint angle."""
        return {"left_": tuple(self.home), "right_": tuple(-q for q in self.home)}


# Shoulders 0.55 m above the table, first joint axes pointing sideways (75 deg out from
# forward, horizontal), like a human shoulder's pitch axis: the table then lies far from
# the first joint's axis (the shoulder singularity) and top-down grasps keep the wrist off
# its limits. The home (TCP 0.25 m above the table at x = -0.2, pointing down) was chosen
# among IK solutions so that the scripted plugpen and reorient demos run without
# self/table contact from it (see docs/robot.md).
HUMANOID = HumanoidDesign(shoulder=(0.22, 0.45, 0.55), pitch_deg=0.0, out_deg=75.0,
                          home=(-0.411, 0.488, 2.15, 0.504, 2.731, 0.262))
HEAD_CAMERA_POS = (0.0, 0.42, 1.0)
HEAD_CAMERA_TARGET = (0.0, 0.04, 0.0)


def _quat_mul(a: tuple[float, ...], b: tuple[float, ...]) -> tuple[float, float, float, float]:
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return (
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    )


def shoulder_quat(side: int, design: HumanoidDesign = HUMANOID) -> tuple[float, float, float, float]:
    """Base orientation (wxyz): z (the first joint axis) points forward (world -y), tilted
    down by ``pitch_deg`` and turned ``out_deg`` towards ``side`` * x."""
    tilt = math.radians(90.0 + design.pitch_deg) / 2  # about world x: z -> -y (90) -> -z (180)
    out = math.radians(design.out_deg) * side / 2
    return _quat_mul((math.cos(out), 0.0, 0.0, math.sin(out)), (math.cos(tilt), math.sin(tilt), 0.0, 0.0))


def humanoid_xml(design: HumanoidDesign = HUMANOID) -> str:
    """Two CR7-like arms side by side on a torso behind the far long edge (y > 0), their
    bases facing the table, and a head camera."""
    sx, sy, sz = design.shoulder
    mounts = (
        ArmMount("left_", (-sx, sy, sz), 0.0, quat=shoulder_quat(-1, design)),
        ArmMount("right_", (sx, sy, sz), 0.0, quat=shoulder_quat(1, design)),
    )
    ty = sy + 0.13  # torso centre, behind the shoulders (room for a wrist reaching along -y)
    hy = HEAD_CAMERA_POS[1] + 0.08 - ty  # head centre: its front face 1 cm behind the camera
    torso = (
        f'    <body name="torso_link" pos="0 {ty:.6g} 0">\n'
        f'      <geom name="torso_body" type="box" pos="0 0.02 {(sz - 0.07) / 2 - 0.05:.6g}" size="0.17 0.07 {(sz - 0.07) / 2 + 0.05:.6g}" rgba="0.3 0.32 0.36 1"/>\n'
        f'      <geom name="torso_shoulders" type="box" pos="0 0.0 {sz:.6g}" size="{sx + 0.04:.6g} 0.06 0.07" rgba="0.3 0.32 0.36 1"/>\n'
        f'      <geom name="torso_neck" type="cylinder" pos="0 0.02 {sz + 0.12:.6g}" size="0.04 0.06" rgba="0.3 0.32 0.36 1"/>\n'
        f'      <geom name="torso_headpost" type="cylinder" pos="0 {hy:.6g} {(sz + 0.18 + HEAD_CAMERA_POS[2] - 0.1) / 2:.6g}" '
        f'size="0.025 {max((HEAD_CAMERA_POS[2] - 0.1 - sz - 0.18) / 2, 0.01):.6g}" rgba="0.3 0.32 0.36 1"/>\n'
        f'      <geom name="torso_head" type="box" pos="0 {hy:.6g} {HEAD_CAMERA_POS[2] - 0.04:.6g}" size="0.09 0.07 0.1" rgba="0.85 0.86 0.88 1"/>\n'
        "    </body>"
    )
    cam = (
        f'    <camera name="head_cam" pos="{fmt(*HEAD_CAMERA_POS)}" '
        f'xyaxes="{look_at_xyaxes(HEAD_CAMERA_POS, HEAD_CAMERA_TARGET, right=(-1.0, 0.0, 0.0))}" fovy="60"/>'
    )
    return scene_xml("bidemosyn_humanoid", CR7, mounts, cam, design.homes(), extra_bodies=torso)


def humanoid_workcell_yaml(design: HumanoidDesign = HUMANOID) -> str:
    """The humanoid's ``workcell.yaml`` (bidemosyn.workcell/1), homes taken from ``design``."""
    homes = design.homes()
    arms = []
    for side in ("left", "right"):
        p = f"{side}_"
        arms.append(
            f"  {side}:\n"
            f"    joints: [{', '.join(f'{p}j{i}' for i in range(1, 7))}]\n"
            f"    tcp_site: {p}tcp\n"
            f"    gripper_actuator: {p}gripper\n"
            f"    gripper_joints: [{p}finger_a_joint, {p}finger_b_joint]\n"
            f"    gripper_max_opening: {CR7.max_opening:g}\n"
            f"    base_body: {p}base\n"
            f"    home: [{', '.join(f'{q:g}' for q in homes[p])}]"
        )
    sx, sy, sz = design.shoulder
    return (
        "# Auxiliary (humanoid-style) platform: two CR7-like arms (988 mm reach, 75 mm grippers)\n"
        f"# on a torso behind the far long edge, shoulders at x = -/+{sx:g}, y = {sy:g}, z = {sz:g} m,\n"
        f"# first joint axes {design.out_deg:g} deg out from forward; head camera.\n"
        "# Same world frame as primary: table-top centre, z up.\n"
        "# Generated by python -m bidemosyn.twin.workcells; do not edit by hand.\n"
        "format: bidemosyn.workcell/1\n"
        "name: humanoid\n"
        "model: robot.xml\n"
        "arms:\n" + "\n".join(arms) + "\n"
        "camera: {name: head_cam, width: 960, height: 540}\n"
        "table: {center: [0.0, 0.0, 0.0], size: [1.1, 0.7]}\n"
        "workspace: {center: [0.0, 0.0], size: [0.675, 0.615]}\n"
        "# robot geoms/bodies all start with these prefixes (for masking the robot out of captures)\n"
        "robot_prefixes: [left_, right_, torso_]\n"
        f"tool_length: {CR7.tool:g}\n"
        f"finger_length: {CR7.finger_length:g}\n"
    )


def main() -> None:
    (ASSETS / "primary" / "robot.xml").write_text(primary_xml())
    (ASSETS / "humanoid" / "robot.xml").write_text(humanoid_xml())
    (ASSETS / "humanoid" / "workcell.yaml").write_text(humanoid_workcell_yaml())


if __name__ == "__main__":
    main()
