"""A generic parallel gripper generated in MjSpec, for arm descriptions that ship none (UR5).

It copies the proportions of the twin's grippers (:mod:`bidemosyn.twin.mjcf`) so that the
twin's scripted demos suit it: the TCP ``tool`` (0.16 m) out of the flange at the centre of
the pads, fingers closing along the TCP's x axis, z the approach. The gripper hangs on a
flange body whose z axis points out of the flange (``tool0`` in ROS descriptions). Named
from ``name`` (e.g. ``left_gripper``):

* body ``<name>``: housing and rail boxes;
* bodies ``<name>_finger_a`` / ``<name>_finger_b`` on slide joints ``<name>_finger_a_joint`` /
  ``<name>_finger_b_joint`` (finger a at +x, b at -x); q runs from 0 (closed: the pads
  touch at the centre) to ``max_opening / 2`` (open), so the opening is ``2 q``;
* an equality constraint couples the fingers;
* site ``<name>_tcp`` at the pad centre.

The workcell names the finger joints as ``gripper_joints``; :mod:`.loading` then adds the
0..1 gripper actuator on their tendon. Pads: friction 1.3, condim 6, as the twin's.

:class:`GripForce` sizes the squeeze of every generated gripper actuator (this gripper's and
a URDF's fingers alike) from a payload, a twist torque, the pads' friction and a safety factor.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import mujoco

from ..errors import InputError

GRAVITY = 9.81  # m/s^2


@dataclass(frozen=True)
class GripForce:
    """The squeeze of a generated gripper: the normal force per pad that holds ``payload``
    by friction alone while the arm accelerates it and the other hand twists a part of it
    (a cap off a held bottle), with a margin.

    ``pad_force(mu) = safety_factor * (payload * (g + accel) + twist_torque / twist_radius) / (2 mu)``
    (N per pad, two pads): the pads' friction ``2 mu N`` carries the weight and inertia and,
    on top (a conservative sum of two perpendicular loads), the tangential force with which a
    torque ``twist_torque`` about the held object's axis pulls at pads ``twist_radius`` from
    it. A workcell file overrides the defaults with ``grip: {payload: kg, accel: m/s^2,
    safety_factor: x, twist_torque: N m, twist_radius: m}``. A squeeze far above it makes
    things worse, not safer: soft contacts sink in with force over stiffness, and on short
    pads (the Panda's 18 mm fingertips) a 60 N squeeze at the handle of a 0.12 kg mug gave
    penetration spikes of 3 mm and 5 kN that kicked the mug 7 deg in the hand."""

    payload: float = 1.0
    """kg: the heaviest object a gripper is meant to lift (the twin's objects weigh <= 0.2 kg)."""
    accel: float = 5.0
    """m/s^2 that the arm adds to gravity on a held object (start and stop of a move)."""
    safety_factor: float = 3.0
    """friction needed x this = friction available (with the defaults 20.9 N per pad; at 2
    without the twist term, 11.4 N, Baxter's pinched marker failed one more plugpen scene of 10)."""
    twist_torque: float = 0.05
    """N m about a held object's axis that the grip resists while the other hand twists a
    part of it: a cap on its thread (the twin's thread has 0.03 N m of dry friction and
    0.01 N m s/rad of damping, 0.05 N m at a twist of 2 rad/s)."""
    twist_radius: float = 0.015
    """m from the twisted object's axis to the pads: about the radius of the twin's caps (14
    to 16 mm), which the twisting hand grips; the held bottles are wider."""

    def pad_force(self, friction: float) -> float:
        """N of normal force per pad for a pad friction coefficient ``friction``."""
        load = self.payload * (GRAVITY + self.accel) + self.twist_torque / self.twist_radius
        return self.safety_factor * load / (2.0 * friction)

    @classmethod
    def from_document(cls, doc: Any, where: Any) -> "GripForce":
        """The ``grip`` section of a workcell (absent: the defaults); bad values raise
        :class:`~bidemosyn.errors.InputError` naming ``grip.<field>``."""
        if doc is None:
            return cls()
        names = {f.name for f in fields(cls)}
        if not isinstance(doc, dict) or set(doc) - names:
            raise InputError(f"expected a mapping with keys among {sorted(names)}", where, "grip")
        values = {}
        for k, v in doc.items():
            try:
                values[k] = float(v)
            except (TypeError, ValueError):
                values[k] = -1.0
            if not values[k] > 0 and not (k in ("accel", "twist_torque") and values[k] == 0):
                raise InputError(f"expected a positive number, got {v!r}", where, f"grip.{k}")
        return cls(**values)

DARK = [0.15, 0.15, 0.17, 1.0]


def add_parallel_gripper(
    spec: mujoco.MjSpec,
    flange: mujoco.MjsBody,
    name: str,
    max_opening: float,
    tool: float = 0.16,
    finger_length: float = 0.05,
) -> str:
    """Add the gripper ``name`` below ``flange``; returns the TCP site's name."""
    half = max_opening / 2
    box = mujoco.mjtGeom.mjGEOM_BOX
    palm = flange.add_body(name=name, pos=[0, 0, 0])
    palm.add_geom(name=f"{name}_housing", type=box, size=[half + 0.012, 0.03, 0.035], pos=[0, 0, 0.045], rgba=DARK, mass=0.6)
    palm.add_geom(name=f"{name}_rail", type=box, size=[half + 0.012, 0.015, 0.012], pos=[0, 0, 0.092], rgba=DARK, mass=0.1)
    link_half = (tool - finger_length / 2 - 0.104) / 2
    for tag, sign in (("a", 1.0), ("b", -1.0)):
        # finger body frame at the closed inner-pad surface (the centre); q moves it outwards
        finger = palm.add_body(name=f"{name}_finger_{tag}", pos=[0, 0, 0])
        finger.add_joint(name=f"{name}_finger_{tag}_joint", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[sign, 0, 0],
                         range=[0, half], limited=mujoco.mjtLimited.mjLIMITED_TRUE, damping=120.0, armature=0.05)
        finger.add_geom(name=f"{name}_finger_{tag}_link", type=box, size=[0.006, 0.01, link_half],
                        pos=[sign * 0.012, 0, 0.104 + link_half], rgba=DARK, mass=0.03)
        finger.add_geom(name=f"{name}_finger_{tag}_pad", type=box, size=[0.006, 0.011, finger_length / 2],
                        pos=[sign * 0.006, 0, tool], friction=[1.3, 0.02, 0.0005], condim=6, priority=1,
                        solref=[0.004, 1], solimp=[0.95, 0.99, 0.001, 0.5, 2], rgba=[0.25, 0.25, 0.28, 1], mass=0.02)
    spec.add_equality(name=f"{name}_coupling", type=mujoco.mjtEq.mjEQ_JOINT, name1=f"{name}_finger_b_joint",
                      name2=f"{name}_finger_a_joint", objtype=mujoco.mjtObj.mjOBJ_JOINT,
                      data=[0, 1, 0, 0, 0] + [0] * 7, solref=[0.005, 1])
    tcp = f"{name}_tcp"
    palm.add_site(name=tcp, pos=[0, 0, tool], size=[0.006, 0, 0], group=5)
    return tcp
