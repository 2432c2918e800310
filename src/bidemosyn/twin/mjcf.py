"""MJCF text of UR-like arms with parallel grippers, and of a table scene holding two.

Used by :mod:`bidemosyn.twin.workcells` to write the twin's platforms. The XML is plain,
self-contained MJCF (no includes, no meshes) so that ``mujoco.MjSpec.from_file`` can load it
and other stages can add object bodies to the worldbody.

Arm layout (UR-like, three parallel middle axes), in the arm base frame (x forward, z up),
at q = 0 the arm points straight up::

    j1  z axis at height d1          (base yaw)
    j2  y axis, lateral offset s2    (shoulder)
    j3  y axis, a2 above j2, lateral -s3 (elbow)
    j4  y axis, a3 above j3, lateral d4 - s2 + s3 (wrist 1)
    j5  z axis, d5 above j4          (wrist 2)
    j6  y axis, d6 along +y from j5  (wrist 3 = flange axis)

The flange z axis is the approach direction; the TCP site sits ``tool`` metres along it,
at the centre of the finger pads.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ArmSpec:
    """Link lengths (m), joint limits (rad), masses (kg) and gripper size of one arm model."""

    d1: float
    a2: float
    a3: float
    d4: float
    d5: float
    d6: float
    s2: float = 0.12  # lateral shoulder offset; s2 - s3 + (wrist offset) = d4
    s3: float = 0.10
    radii: tuple[float, ...] = (0.065, 0.055, 0.045, 0.04, 0.04, 0.04)
    masses: tuple[float, ...] = (3.5, 6.0, 3.0, 1.2, 1.2, 0.5)
    limit: float = math.radians(175)
    torque: tuple[float, ...] = (150, 150, 150, 28, 28, 28)
    kp: tuple[float, ...] = (6000, 6000, 4000, 1500, 1500, 1000)
    armature: tuple[float, ...] = (0.4, 0.4, 0.3, 0.1, 0.1, 0.1)
    max_opening: float = 0.08
    finger_length: float = 0.05
    tool: float = 0.16
    grip_force: float = 60.0  # N on the coupling tendon (half per finger)


@dataclass(frozen=True)
class ArmMount:
    prefix: str
    pos: tuple[float, float, float]
    yaw: float  # rad, rotation of the base about world z
    color: str = "0.75 0.77 0.8 1"
    quat: tuple[float, float, float, float] | None = None  # overrides yaw when given (wxyz)


def fmt(*v: float) -> str:
    """Numbers as MJCF attribute text."""
    return " ".join(f"{x:.6g}" for x in v)


def _yaw_quat(yaw: float) -> str:
    return fmt(math.cos(yaw / 2), 0, 0, math.sin(yaw / 2))


def arm_body(spec: ArmSpec, mount: ArmMount, indent: str = "    ") -> str:
    """The MJCF body tree of one arm with its gripper."""
    p, r, m = mount.prefix, spec.radii, spec.masses
    w = spec.s2 - spec.s3  # lateral position of the elbow segment
    wrist = spec.d4 - w  # lateral step at wrist 1
    half = spec.max_opening / 2
    fl = spec.finger_length
    pad_z = spec.tool
    col = f'rgba="{mount.color}"'
    dark = 'rgba="0.15 0.15 0.17 1"'
    lines = [
        f'<body name="{p}base" pos="{fmt(*mount.pos)}" quat="{fmt(*mount.quat) if mount.quat else _yaw_quat(mount.yaw)}">',
        f'  <geom name="{p}base_geom" type="cylinder" size="{fmt(r[0] + 0.01, spec.d1 / 2)}" pos="0 0 {spec.d1 / 2:.6g}" {col} mass="2"/>',
        f'  <body name="{p}link1" pos="0 0 {spec.d1:.6g}" gravcomp="1">',
        f'    <joint name="{p}j1" axis="0 0 1" range="{fmt(-spec.limit, spec.limit)}" armature="{spec.armature[0]}" damping="2"/>',
        f'    <inertial pos="0 0 0" mass="{m[0]}" diaginertia="0.01 0.01 0.01"/>',
        f'    <geom name="{p}link1_geom" type="capsule" fromto="0 -0.03 0 0 {spec.s2 + 0.03:.6g} 0" size="{r[0]}" {col}/>',
        f'    <body name="{p}link2" pos="0 {spec.s2:.6g} 0" gravcomp="1">',
        f'      <joint name="{p}j2" axis="0 1 0" range="{fmt(-spec.limit, spec.limit)}" armature="{spec.armature[1]}" damping="2"/>',
        f'      <inertial pos="0 0 {spec.a2 / 2:.6g}" mass="{m[1]}" diaginertia="0.1 0.1 0.01"/>',
        f'      <geom name="{p}link2_geom" type="capsule" fromto="0 0 0 0 0 {spec.a2:.6g}" size="{r[1]}" {col}/>',
        f'      <body name="{p}link3" pos="0 {-spec.s3:.6g} {spec.a2:.6g}" gravcomp="1">',
        f'        <joint name="{p}j3" axis="0 1 0" range="{fmt(-spec.limit, spec.limit)}" armature="{spec.armature[2]}" damping="2"/>',
        f'        <inertial pos="0 0 {spec.a3 / 2:.6g}" mass="{m[2]}" diaginertia="0.05 0.05 0.005"/>',
        f'        <geom name="{p}link3_elbow" type="capsule" fromto="0 -0.03 0 0 {spec.s3 + 0.02:.6g} 0" size="{r[2] + 0.005:.6g}" {col}/>',
        f'        <geom name="{p}link3_geom" type="capsule" fromto="0 0 0.06 0 0 {spec.a3:.6g}" size="{r[2]}" {col}/>',
        f'        <body name="{p}link4" pos="0 {wrist:.6g} {spec.a3:.6g}" gravcomp="1">',
        f'          <joint name="{p}j4" axis="0 1 0" range="{fmt(-spec.limit, spec.limit)}" armature="{spec.armature[3]}" damping="1"/>',
        f'          <inertial pos="0 0 0" mass="{m[3]}" diaginertia="0.005 0.005 0.005"/>',
        f'          <geom name="{p}link4_geom" type="capsule" fromto="0 {-wrist + 0.02:.6g} 0 0 0.03 0" size="{r[3]}" {col}/>',
        f'          <body name="{p}link5" pos="0 0 {spec.d5:.6g}" gravcomp="1">',
        f'            <joint name="{p}j5" axis="0 0 1" range="{fmt(-spec.limit, spec.limit)}" armature="{spec.armature[4]}" damping="1"/>',
        f'            <inertial pos="0 0 0" mass="{m[4]}" diaginertia="0.005 0.005 0.005"/>',
        f'            <geom name="{p}link5_geom" type="capsule" fromto="0 0 {-spec.d5 + r[3]:.6g} 0 0 0" size="{r[4]}" {col}/>',
        f'            <geom name="{p}link5_cap" type="capsule" fromto="0 -0.03 0 0 {spec.d6 - 0.03:.6g} 0" size="{r[4]}" {col}/>',
        f'            <body name="{p}link6" pos="0 {spec.d6:.6g} 0" quat="0.707107 -0.707107 0 0" gravcomp="1">',
        f'              <joint name="{p}j6" axis="0 0 1" range="{fmt(-spec.limit, spec.limit)}" armature="{spec.armature[5]}" damping="1"/>',
        f'              <inertial pos="0 0 0.05" mass="{m[5] + 0.8:.6g}" diaginertia="0.003 0.003 0.002"/>',
        f'              <geom name="{p}flange_geom" type="cylinder" size="0.04 0.01" pos="0 0 0.0" {dark}/>',
        f'              <geom name="{p}gripper_housing" type="box" size="{half + 0.012:.6g} 0.03 0.035" pos="0 0 0.045" {dark}/>',
        f'              <geom name="{p}gripper_rail" type="box" size="{half + 0.012:.6g} 0.015 0.012" pos="0 0 {0.08 + 0.012:.6g}" {dark}/>',
        f'              <site name="{p}tcp" pos="0 0 {spec.tool:.6g}" size="0.006" rgba="1 0.2 0.2 1" group="5"/>',
        f'              <site name="{p}flange" pos="0 0 0" size="0.004" rgba="0.2 1 0.2 1" group="5"/>',
    ]
    for tag, sign in (("a", 1), ("b", -1)):
        # finger body frame at the open inner-pad surface; the joint slides it inwards
        lines += [
            f'              <body name="{p}finger_{tag}" pos="{sign * half:.6g} 0 0" gravcomp="1">',
            f'                <joint name="{p}finger_{tag}_joint" type="slide" axis="{-sign} 0 0" range="0 {half:.6g}" armature="0.05" damping="120"/>',
            f'                <inertial pos="{sign * 0.008:.6g} 0 {pad_z - 0.03:.6g}" mass="0.05" diaginertia="1e-5 1e-5 1e-5"/>',
            f'                <geom name="{p}finger_{tag}_link" type="box" size="0.006 0.01 {(pad_z - fl / 2 - 0.104) / 2:.6g}" '
            f'pos="{sign * 0.012:.6g} 0 {(pad_z - fl / 2 + 0.104) / 2:.6g}" {dark}/>',
            f'                <geom name="{p}finger_{tag}_pad" type="box" size="0.006 0.011 {fl / 2:.6g}" pos="{sign * 0.006:.6g} 0 {pad_z:.6g}" '
            'friction="1.3 0.02 0.0005" condim="6" solref="0.004 1" solimp="0.95 0.99 0.001" priority="1" rgba="0.25 0.25 0.28 1"/>',
            "              </body>",
        ]
    lines += ["            </body>", "          </body>", "        </body>", "      </body>", "    </body>", "  </body>", "</body>"]
    return "\n".join(indent + ln for ln in lines)


def arm_extras(spec: ArmSpec, prefix: str) -> tuple[str, str, str]:
    """(tendon, equality, actuator) MJCF snippets of one arm."""
    p = prefix
    half = spec.max_opening / 2
    tendon = (
        f'    <fixed name="{p}gripper_tendon">\n'
        f'      <joint joint="{p}finger_a_joint" coef="0.5"/>\n      <joint joint="{p}finger_b_joint" coef="0.5"/>\n    </fixed>'
    )
    equality = f'    <joint name="{p}finger_couple" joint1="{p}finger_a_joint" joint2="{p}finger_b_joint" solref="0.005 1"/>'
    acts = []
    for i in range(6):
        acts.append(
            f'    <position name="{p}a{i + 1}" joint="{p}j{i + 1}" kp="{spec.kp[i]}" dampratio="1" '
            f'forcerange="{fmt(-spec.torque[i], spec.torque[i])}" ctrlrange="{fmt(-spec.limit, spec.limit)}"/>'
        )
    # ctrl 0 = open, 1 = closed; the target (1.5 x the closing stroke) lies past the stroke,
    # so a closed gripper always squeezes with the saturated force, whatever the width
    kp = 4 * spec.grip_force / half
    acts.append(
        f'    <general name="{p}gripper" tendon="{p}gripper_tendon" ctrlrange="0 1" ctrllimited="true" '
        f'gainprm="{kp * 1.5 * half:.6g}" biastype="affine" biasprm="0 {-kp:.6g} 0" '
        f'forcerange="{fmt(-spec.grip_force, spec.grip_force)}" forcelimited="true"/>'
    )
    return tendon, equality, "\n".join(acts)


def look_at_xyaxes(pos: tuple[float, float, float], target: tuple[float, float, float], right=(1.0, 0.0, 0.0)) -> str:
    """MJCF ``xyaxes`` of a camera at ``pos`` looking at ``target``, image x along ``right``."""
    f = [t - p for t, p in zip(target, pos)]
    n = math.sqrt(sum(c * c for c in f))
    f = [c / n for c in f]
    z = [-c for c in f]
    x = list(right)
    d = sum(a * b for a, b in zip(x, z))
    x = [a - d * b for a, b in zip(x, z)]
    n = math.sqrt(sum(c * c for c in x))
    x = [c / n for c in x]
    y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]]
    return fmt(*x, *y)


def scene_xml(
    name: str,
    spec: ArmSpec,
    mounts: tuple[ArmMount, ArmMount],
    camera: str,
    home: dict[str, tuple[float, ...]],
    extra_bodies: str = "",
) -> str:
    """A complete MJCF scene: table (top at z = 0), two arms, camera, lights, ``home`` key."""
    tendons, equalities, actuators = zip(*(arm_extras(spec, m.prefix) for m in mounts))
    arms = "\n".join(arm_body(spec, m) for m in mounts)
    qpos = []
    for m in mounts:
        qpos += list(home[m.prefix]) + [0.0, 0.0]
    ctrl = []
    for m in mounts:
        ctrl += list(home[m.prefix]) + [0.0]
    return f"""<mujoco model="{name}">
  <!-- generated by python -m bidemosyn.twin.workcells; world origin = table-top centre, z up -->
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  <visual>
    <global offwidth="960" offheight="540"/>
    <quality shadowsize="4096"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.4 0.4 0.4" specular="0.1 0.1 0.1"/>
  </visual>
  <asset>
    <texture name="floor_tex" type="2d" builtin="checker" rgb1="0.32 0.33 0.35" rgb2="0.28 0.29 0.31" width="256" height="256"/>
    <material name="floor_mat" texture="floor_tex" texrepeat="6 6"/>
    <material name="table_mat" rgba="0.62 0.55 0.45 1"/>
  </asset>
  <default>
    <geom condim="4" friction="1.0 0.01 0.0005" solref="0.01 1" solimp="0.9 0.95 0.001"/>
  </default>
  <worldbody>
    <light name="key_light" pos="0.3 -0.8 2.0" dir="-0.15 0.4 -1" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <light name="fill_light" pos="-0.5 0.6 1.8" dir="0.2 -0.3 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" type="plane" pos="0 0 -0.75" size="3 3 0.1" material="floor_mat"/>
    <geom name="table" type="box" pos="0 0 -0.02" size="0.55 0.35 0.02" material="table_mat"/>
    <geom name="table_leg" type="box" pos="0 0 -0.385" size="0.45 0.25 0.345" rgba="0.4 0.36 0.3 1" contype="0" conaffinity="0"/>
{camera}
{extra_bodies}
{arms}
  </worldbody>
  <contact>
{chr(10).join(f'    <exclude body1="{m.prefix}base" body2="{m.prefix}{b}"/>' for m in mounts for b in ("link1", "link2"))}
  </contact>
  <tendon>
{chr(10).join(tendons)}
  </tendon>
  <equality>
{chr(10).join(equalities)}
  </equality>
  <actuator>
{chr(10).join(actuators)}
  </actuator>
  <keyframe>
    <key name="home" qpos="{fmt(*qpos)}" ctrl="{fmt(*ctrl)}"/>
  </keyframe>
</mujoco>
"""
