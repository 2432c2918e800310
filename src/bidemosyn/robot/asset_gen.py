"""Writes the twin's dual-arm MJCF scenes (primary and humanoid) from a few parameters.

The shipped ``twin/assets/<name>/robot.xml`` files are the output of this module; rerun
``python -m bidemosyn.robot.asset_gen`` after changing a parameter (and copy changed home
angles into the matching ``workcell.yaml``).
"""

from __future__ import annotations

import math
from pathlib import Path

from .mjcf_gen import ArmMount, ArmSpec, fmt, look_at_xyaxes, scene_xml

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
HUMANOID_SHOULDER = (0.22, 0.42, 0.30)  # |x|, y, z of the arm bases on the torso
HUMANOID_HOME = {
    "left_": (0.976, -0.381, 2.471, 1.052, -2.166, -0.524),
    "right_": (-0.976, 0.381, -2.471, -1.052, 2.166, 0.524),
}
HEAD_CAMERA_POS = (0.0, 0.42, 1.0)
HEAD_CAMERA_TARGET = (0.0, 0.04, 0.0)


def _shoulder_quat(side: int) -> tuple[float, float, float, float]:
    """Base orientation: z (the first joint axis) points forward (world -y) and 30 deg
    outward (towards ``side`` * x), so the elbows swing out to the sides."""
    out = math.radians(30) * side
    qx = (math.cos(math.pi / 4), math.sin(math.pi / 4), 0.0, 0.0)  # base z -> world -y
    qz = (math.cos(out / 2), 0.0, 0.0, math.sin(out / 2))  # then yaw about world z
    w1, x1, y1, z1 = qz
    w2, x2, y2, z2 = qx
    return (
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    )


def humanoid_xml() -> str:
    """Two CR7-like arms side by side on a torso behind the far long edge (y > 0), their
    bases facing the table (base z axis along world -y), and a head camera."""
    sx, sy, sz = HUMANOID_SHOULDER
    mounts = (
        ArmMount("left_", (-sx, sy, sz), 0.0, quat=_shoulder_quat(-1)),
        ArmMount("right_", (sx, sy, sz), 0.0, quat=_shoulder_quat(1)),
    )
    torso = (
        '    <body name="torso_link" pos="0 0.5 0">\n'
        '      <geom name="torso_body" type="box" pos="0 0.02 0.1" size="0.17 0.07 0.35" rgba="0.3 0.32 0.36 1"/>\n'
        '      <geom name="torso_shoulders" type="box" pos="0 0.0 0.3" size="0.26 0.06 0.07" rgba="0.3 0.32 0.36 1"/>\n'
        '      <geom name="torso_neck" type="cylinder" pos="0 0.02 0.5" size="0.04 0.13" rgba="0.3 0.32 0.36 1"/>\n'
        '      <geom name="torso_head" type="box" pos="0 0.04 0.96" size="0.09 0.07 0.1" rgba="0.85 0.86 0.88 1"/>\n'
        '      <geom name="torso_headpost" type="cylinder" pos="0 0.06 0.73" size="0.025 0.14" rgba="0.3 0.32 0.36 1"/>\n'
        "    </body>"
    )
    cam = (
        f'    <camera name="head_cam" pos="{fmt(*HEAD_CAMERA_POS)}" '
        f'xyaxes="{look_at_xyaxes(HEAD_CAMERA_POS, HEAD_CAMERA_TARGET, right=(-1.0, 0.0, 0.0))}" fovy="60"/>'
    )
    return scene_xml("bidemosyn_humanoid", CR7, mounts, cam, HUMANOID_HOME, extra_bodies=torso)


def main() -> None:
    (ASSETS / "primary" / "robot.xml").write_text(primary_xml())
    (ASSETS / "humanoid" / "robot.xml").write_text(humanoid_xml())


if __name__ == "__main__":
    main()
