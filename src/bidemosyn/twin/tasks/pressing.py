"""pressing: a shampoo bottle with a pump stands on the right, an empty cup on the left. The
left arm pinches the cup, lifts it under the spout and tilts it towards the bottle; the right
arm closes its gripper and presses the pump head vertically (appendix A).

Physics: :mod:`bidemosyn.twin.pump` (spring-loaded head; a stroke of at least ``TRIGGER``
dispenses ``DROPS`` liquid particles from the spout).
Success: the press reached ``TRIGGER`` and at least half of the dispensed drops are in the
cup (within its bore's polygon, between its floor and rim).
"""

from __future__ import annotations

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, make_T, rot_x, rot_y, transform_points
from ..grid import Grid
from ..objects import Cup, PumpBottle, add_particles, get_instance, pump_layout, pump_outlet
from ..pump import Pump, make_pump
from ..scene_model import ObjectPlacement, Scene, resting_pose
from ..shapes import in_bore
from .base import Anchor, Script, Task, TaskObject
from .poses import WORLD, backed, down, kp, lifted, side

DROP_R = 0.004
DROPS = 16
TRIGGER = 0.008               # press depth (m) that dispenses a stroke (the paper's +-5 mm task)
PRESS = 0.0105                # commanded press depth
PAD_TIP = 0.025               # the pads' tips lie this far beyond the TCP
GRIP_FRAC = 0.75              # the left pads pinch the cup at this fraction of its height
PITCH_DEG = 45.0
APPROACH = np.deg2rad(75.0)   # heading of the left pinch: mostly +y, a little +x (reaches near and far)
TILT_DEG = 20.0               # the cup's opening leans towards the bottle
RIM_BELOW_OUTLET = np.array([-0.010, 0.0, -0.028])
SUCCESS_FRACTION = 0.5


def reservoir(b: PumpBottle, count: int) -> np.ndarray:
    """Drop centres (count, 3) in the bottle's object frame: a lattice on the shell's floor."""
    gap = 2 * DROP_R + 0.001
    limit = b.radius - 0.003 - DROP_R - 0.002
    n = int(np.floor(2 * limit / gap)) + 1
    offsets = (np.arange(n) - (n - 1) / 2) * gap
    ring = [(b.axis_x + x, y) for x in offsets for y in offsets if np.hypot(x, y) <= limit]
    z = -b.size[2] / 2 + 0.003 + DROP_R + 0.001
    pts = []
    while len(pts) < count:
        pts += [(x, y, z) for x, y in ring]
        z += gap
    return np.asarray(pts[:count], float)


def head_top(b: PumpBottle) -> np.ndarray:
    """The centre of the pump head's top face (3,), object frame."""
    return np.array([b.axis_x, 0.0, pump_layout(b)["head_top"]])


def drops_in_cup(scene: Scene, pump: Pump) -> int:
    """How many dispensed drops are inside the upright cup now: within its bore's polygon
    (``shapes.in_bore``: a square tumbler's corners count) between its floor and just above
    its rim (cup object frame, whose z is the bore's axis)."""
    c = get_instance(scene.instances["cup"])
    p = transform_points(T_inv(scene.object_pose("cup")), scene.data.xpos[pump.drops[:pump.emitted]])
    inside = in_bore(p[:, :2], c.sides, c.inner_r) & (p[:, 2] > -c.height / 2) & (p[:, 2] < c.height / 2 + 0.004)
    return int(np.count_nonzero(inside))


def scene_pump(scene: Scene) -> Pump:
    return next(h for h in scene.hooks if isinstance(h, Pump))


class Pressing(Task):
    name = "pressing"
    objects = (
        TaskObject("cup", "cup", "cup", Arm.LEFT, "axial", "upright", "tumbler_round",
                   ("tumbler_round", "tumbler_octo", "tumbler_square"), ("tumbler_tall",), "left",
                   ObjectPlacement(-0.17, 0.03, 0.0)),
        TaskObject("bottle", "pump_bottle", "shampoo bottle", Arm.RIGHT, "none", "upright", "pump_round",
                   ("pump_round", "pump_square", "pump_octo"), ("pump_tall",), "right",
                   ObjectPlacement(0.15, 0.03, 0.0)),
    )
    grid = Grid(rows=6, cols=3, split=True)
    success_rule = (f"press depth >= {TRIGGER * 1000:.0f} mm (dispensing {DROPS} drops) and at least "
                    f"{SUCCESS_FRACTION:.0%} of the dispensed drops in the cup")

    def add_extras(self, spec, workcell, handles, places):
        b = handles["bottle"].instance
        T_b = resting_pose(workcell, b, places["bottle"])
        return add_particles(spec, transform_points(T_b, reservoir(b, DROPS)), DROP_R)

    def attach(self, scene: Scene) -> None:
        b = get_instance(scene.instances["bottle"])
        scene.hooks.append(make_pump(scene, "bottle", scene.particles, pump_outlet(b), TRIGGER, DROPS))

    def script(self, scene: Scene) -> Script:
        T_c, T_b = scene.object_pose("cup"), scene.object_pose("bottle")
        c, b = get_instance(scene.instances["cup"]), get_instance(scene.instances["bottle"])
        assert isinstance(c, Cup) and isinstance(b, PumpBottle)
        z0 = scene.workcell.table_height
        gl = side("left", [T_c[0, 3], T_c[1, 3], z0 + GRIP_FRAC * c.height], APPROACH)
        gl = make_T(gl[:3, :3] @ rot_x(np.deg2rad(PITCH_DEG)), gl[:3, 3])   # pitched down: the wrist clears the table
        in_hand = T_inv(T_c) @ gl
        R_tilt = rot_y(np.deg2rad(TILT_DEG)) @ T_c[:3, :3]
        rim = transform_points(T_b, pump_outlet(b)) + RIM_BELOW_OUTLET
        C_under = make_T(R_tilt, rim - R_tilt @ [0, 0, c.height / 2])
        C_near = make_T(T_c[:3, :3], C_under[:3, 3] + [-0.08, 0, 0.02])
        top = transform_points(T_b, head_top(b))
        press = down("right", top + [0, 0, PAD_TIP - PRESS], 0.0)
        above = lifted(press, PRESS + 0.03)
        home = scene.tcp_pose("right")
        oc, under, head = Anchor("object", "cup"), Anchor("under", "bottle"), Anchor("head", "bottle")
        ks, an = [], []

        def add(dt, left, lg, right, rg, la=WORLD, ra=WORLD):  # dt: seconds after the previous keypose
            ks.append(kp(ks[-1].t + dt if ks else 0.0, left, lg, right, rg))
            an.append((la, ra))

        add(0.0, lifted(backed(gl, 0.05), 0.04), 0, home, 0, oc)
        add(1.5, backed(gl, 0.05), 0, home, 0, oc)
        add(1.0, gl, 0, above, 0, oc, head)
        add(1.0, gl, 1, above, 1, oc, head)
        add(1.0, lifted(gl, 0.10), 1, above, 1, oc, head)
        add(1.5, C_near @ in_hand, 1, above, 1, under, head)
        add(1.5, C_under @ in_hand, 1, above, 1, under, head)
        add(1.5, C_under @ in_hand, 1, press, 1, under, head)
        add(0.5, C_under @ in_hand, 1, press, 1, under, head)
        add(0.5, C_under @ in_hand, 1, above, 1, under, head)
        add(1.0, C_under @ in_hand, 1, above, 1, under, head)
        return Script(ks, an)

    def check_success(self, scene: Scene) -> bool:
        pump = scene_pump(scene)
        return bool(pump.max_depth >= TRIGGER and pump.emitted > 0
                    and drops_in_cup(scene, pump) >= SUCCESS_FRACTION * pump.emitted)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind not in ("under", "head"):
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        bD, bC = get_instance(demo_instances["bottle"]), get_instance(scene.instances["bottle"])
        T_bD, T_bC = demo_gt["bottle"], scene.object_pose("bottle")
        if anchor.kind == "head":
            return make_T(p=transform_points(T_bC, head_top(bC)) - transform_points(T_bD, head_top(bD)))
        cD, cC = get_instance(demo_instances["cup"]), get_instance(scene.instances["cup"])
        axis = rot_y(np.deg2rad(TILT_DEG)) @ [0, 0, 1.0]
        shift = transform_points(T_bC, pump_outlet(bC)) - transform_points(T_bD, pump_outlet(bD))
        return make_T(p=shift - (1 - GRIP_FRAC) * (cC.height - cD.height) * axis)
