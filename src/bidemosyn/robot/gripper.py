"""A generic parallel gripper generated in MjSpec, for arm descriptions that ship none (UR5).

The gripper hangs on a flange body whose z axis points out of the flange (``tool0`` in ROS
descriptions). Named from ``name`` (e.g. ``left_gripper``):

* body ``<name>`` (the palm: a box ``palm_depth`` deep along z, at the flange);
* bodies ``<name>_finger_a`` / ``<name>_finger_b`` on slide joints ``<name>_finger_a_joint`` /
  ``<name>_finger_b_joint`` that move along +y / -y; q runs from 0 (closed: the pads touch
  at the centre) to ``max_opening / 2`` (open), so the opening is ``2 q``;
* an equality constraint couples the fingers (b follows a);
* site ``<name>_tcp`` at the pad centre, z the approach direction (the flange's z).

The workcell names the finger joints as ``gripper_joints``; :mod:`.loading` then adds the
0..1 gripper actuator on their tendon. Pads: friction 1.3, condim 6, as the twin's grippers.
"""

from __future__ import annotations

import mujoco


def add_parallel_gripper(
    spec: mujoco.MjSpec,
    flange: mujoco.MjsBody,
    name: str,
    max_opening: float,
    finger_length: float = 0.05,
    palm_depth: float = 0.03,
    finger_thickness: float = 0.012,
    finger_width: float = 0.02,
) -> str:
    """Add the gripper ``name`` below ``flange``; returns the TCP site's name."""
    half_open = max_opening / 2
    palm_half_y = half_open + finger_thickness + 0.005
    palm = flange.add_body(name=name, pos=[0, 0, 0])
    palm.add_geom(name=f"{name}_palm", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[0, 0, palm_depth / 2],
                  size=[finger_width / 2 + 0.01, palm_half_y, palm_depth / 2], rgba=[0.2, 0.2, 0.22, 1], mass=0.3)
    z_finger = palm_depth + finger_length / 2
    for tag, sign in (("a", 1.0), ("b", -1.0)):
        finger = palm.add_body(name=f"{name}_finger_{tag}", pos=[0, 0, 0])
        finger.add_joint(name=f"{name}_finger_{tag}_joint", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, sign, 0],
                         range=[0, half_open], limited=mujoco.mjtLimited.mjLIMITED_TRUE, damping=2.0, armature=0.01)
        finger.add_geom(name=f"{name}_pad_{tag}", type=mujoco.mjtGeom.mjGEOM_BOX,
                        pos=[0, sign * finger_thickness / 2, z_finger],
                        size=[finger_width / 2, finger_thickness / 2, finger_length / 2],
                        friction=[1.3, 0.005, 0.0001], condim=6, rgba=[0.3, 0.3, 0.33, 1], mass=0.05)
    spec.add_equality(name=f"{name}_coupling", type=mujoco.mjtEq.mjEQ_JOINT, name1=f"{name}_finger_b_joint",
                      name2=f"{name}_finger_a_joint", objtype=mujoco.mjtObj.mjOBJ_JOINT,
                      data=[0, 1, 0, 0, 0] + [0] * 7)
    tcp = f"{name}_tcp"
    palm.add_site(name=tcp, pos=[0, 0, palm_depth + finger_length - 0.02], size=[0.005, 0, 0], group=5)
    return tcp
