"""unscrew: the left arm grasps an upright capped bottle and holds it; the right arm grasps
the cap and twists it counter-clockwise in fixed 120 deg turns until it comes off (appendix A).

The right arm cannot reach the whole table, so the left arm first carries the bottle to a
fixed hold point near the centre and keeps it 2 cm above the table. The left grasp is a
side pinch approaching 30 deg off the arm's axis and pitched 50 deg down, which every cell
of the grid can reach.

Physics: :mod:`bidemosyn.twin.thread` (one counter-clockwise turn of 4 mm pitch).
Success: the thread has run out after the required turns (within 5 deg) and the cap is at
least ``LIFT_OFF`` away from its seat, above the neck.
"""

from __future__ import annotations

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, make_T, rot_x, transform_points
from ..grid import Grid
from ..objects import CAP_GAP, CappedBottle, get_instance
from ..scene_model import ObjectPlacement, Scene
from ..thread import engaged, turns
from .base import Anchor, Script, Task, TaskObject
from .poses import WORLD, at, backed, down, fit_gripper, kp, lifted, side

HOLD_XY = np.array([-0.03, -0.02])
HOLD_LIFT = 0.02
GRASP_SHALLOW = 0.015
GRASP_Z = 0.045          # left TCP height above the table in the demo
APPROACH_DEG, PITCH_DEG = 60.0, 50.0
TWIST_DEG, N_TWISTS = 125.0, 3  # 3 x 125 deg: a little past one turn, as a person would
CAP_YAW_DEG = 5.0        # right wrist roll at the first cap grasp (keeps joint 6 inside its limits)
CAP_GRIP_UP = 0.013      # right TCP above the cap centre: pads clear the shoulder
LIFT_OFF = 0.015
TURN_TOL_DEG = 5.0


def cap_seat(b: CappedBottle) -> np.ndarray:
    """The seated cap centre (3,) in the bottle's object frame."""
    return np.array([0.0, 0.0, b.cap_seat_z + CAP_GAP])


def left_grasp(p_axis: np.ndarray) -> np.ndarray:
    """Left TCP pose (4, 4) pinching the bottle whose axis passes through ``p_axis`` (3,); the
    TCP stops ``GRASP_SHALLOW`` short of the axis so the gripper rail clears the shoulder."""
    T = side("left", p_axis, np.deg2rad(APPROACH_DEG))
    R = T[:3, :3] @ rot_x(np.deg2rad(PITCH_DEG))
    return make_T(R, np.asarray(p_axis, float) - GRASP_SHALLOW * R[:, 2])


class Unscrew(Task):
    name = "unscrew"
    objects = (
        TaskObject("bottle", "capped_bottle", "bottle", Arm.LEFT, "axial", "upright", "cbottle_round",
                   ("cbottle_round", "cbottle_square", "cbottle_octo"), ("cbottle_tall",), "all",
                   ObjectPlacement(-0.10, 0.05, 0.0)),
    )
    grid = Grid(rows=6, cols=6)
    success_rule = (f"thread run out after {N_TWISTS} x {TWIST_DEG:.0f} deg counter-clockwise "
                    f"(+-{TURN_TOL_DEG:.0f} deg) and cap >= {LIFT_OFF * 1000:.0f} mm off its seat")

    def script(self, scene: Scene) -> Script:
        hold_xy = at(scene, HOLD_XY)  # relative to the workspace centre on the table
        T_b = scene.object_pose("bottle")
        b = get_instance(scene.instances["bottle"])
        z_table = scene.workcell.table_height
        gl = left_grasp([T_b[0, 3], T_b[1, 3], z_table + GRASP_Z])
        # the bottle at the hold point: same height above the table as now, plus HOLD_LIFT
        B_hold = make_T(T_b[:3, :3], [hold_xy[0], hold_xy[1], T_b[2, 3] + HOLD_LIFT])
        hold = B_hold @ T_inv(T_b) @ gl
        carry = lifted(hold, 0.03)
        cap_w = transform_points(B_hold, cap_seat(b))
        rise = b.pitch * TWIST_DEG / 360
        ready = scene.tcp_pose("right")
        obj, carried = Anchor("object", "bottle"), Anchor("carried", "bottle")
        ks, an = [], []

        def add(t, left, lg, right, rg, la, ra):
            ks.append(kp(t, left, lg, right, rg))
            an.append((la, ra))

        add(0.0, lifted(backed(gl, 0.12), 0.12), 0, ready, 0, obj, WORLD)
        add(1.5, lifted(backed(gl, 0.07), 0.03), 0, ready, 0, obj, WORLD)
        add(2.0, backed(gl, 0.03), 0, ready, 0, obj, WORLD)
        add(2.5, gl, 0, ready, 0, obj, WORLD)
        add(3.5, gl, 1, ready, 0, obj, WORLD)
        add(4.5, lifted(gl, 0.03), 1, ready, 0, obj, WORLD)
        add(6.5, carry, 1, ready, 0, WORLD, WORLD)
        t = 7.5
        grip = lambda k, yaw: down("right", cap_w + [0, 0, CAP_GRIP_UP + k * rise], np.deg2rad(yaw))  # noqa: E731
        add(t, hold, 1, lifted(grip(0, CAP_YAW_DEG), 0.06), 0, WORLD, carried)
        add(t := t + 1.5, hold, 1, grip(0, CAP_YAW_DEG), 0, WORLD, carried)
        add(t := t + 1.0, hold, 1, grip(0, CAP_YAW_DEG), 1, WORLD, carried)
        for k in range(N_TWISTS):
            twisted = grip(k + 1, CAP_YAW_DEG + TWIST_DEG)
            add(t := t + 1.5, hold, 1, twisted, 1, WORLD, carried)
            if k < N_TWISTS - 1:
                add(t := t + 1.0, hold, 1, twisted, 0, WORLD, carried)
                add(t := t + 1.5, hold, 1, grip(k + 1, CAP_YAW_DEG), 0, WORLD, carried)
                add(t := t + 1.0, hold, 1, grip(k + 1, CAP_YAW_DEG), 1, WORLD, carried)
        add(t + 2.0, hold, 1, lifted(grip(N_TWISTS, CAP_YAW_DEG + TWIST_DEG), 0.06), 1, WORLD, carried)
        return fit_gripper(scene, Script(ks, an))

    def check_success(self, scene: Scene) -> bool:
        th = scene.threads["bottle"]
        b = get_instance(scene.instances["bottle"])
        if engaged(scene.data, th) or turns(scene.data, th) < b.turns - TURN_TOL_DEG / 360:
            return False
        T_b = scene.object_pose("bottle")
        p = transform_points(T_inv(T_b), scene.body_pose(scene.objects["bottle"].parts["cap"])[:3, 3])
        off = p - cap_seat(b)
        return bool(np.linalg.norm(off) >= LIFT_OFF and off[2] > -0.005)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind != "carried":
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        # The bottle reaches the demo's hold pose (upright, same yaw); its cap sits higher or
        # lower by the difference of the instances' cap seats.
        bD, bC = get_instance(demo_instances["bottle"]), get_instance(scene.instances["bottle"])
        return make_T(p=cap_seat(bC) - cap_seat(bD))

