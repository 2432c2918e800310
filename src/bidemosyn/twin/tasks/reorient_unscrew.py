"""reorient+unscrew (long horizon): a capped bottle lies on its side, cap towards object +x.
The left arm grasps its body from above, lifts it, turns it upright (cap up) and stands it at
a fixed hold point just above the table, keeping hold; the right arm then unscrews the cap as
in unscrew (appendix A).

Physics: the thread of :mod:`bidemosyn.twin.thread` inside a lying bottle (the bottle's own
frame is a rigid child turned so that its axis is the object's +x).
Success: the bottle stands within ``MAX_TILT_DEG`` of upright, the thread has run out after
the required turns and the cap is at least ``LIFT_OFF`` off its seat.
"""

from __future__ import annotations

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, make_T, rot_y, rot_z, transform_points
from ..grid import Grid
from ..objects import LyingBottle, get_instance
from ..scene_model import ObjectPlacement, Scene
from ..thread import engaged, turns
from .base import Anchor, Script, Task, TaskObject
from .poses import WORLD, at, down, kp, lifted
from .twist import add_twists
from .unscrew import LIFT_OFF, TURN_TOL_DEG, cap_seat

HOLD = np.array([-0.04, -0.02])   # where the upright bottle stands (world x, y)
STAND_GAP = 0.08                  # its bottom hangs this far above the table (the elbow stays up)
GRASP_ABOVE_AXIS = 0.012          # the left TCP above the lying bottle's axis
MAX_TILT_DEG = 20.0
R_CORE = rot_y(np.pi / 2)         # the upright bottle's frame in the lying object frame
R_UP = rot_z(np.pi / 2) @ rot_y(-np.pi / 2)   # lying frame -> upright (cap up); the left tool then points +y


def body_centre(lb: LyingBottle) -> np.ndarray:
    """The middle of the bottle's body (below the neck) in the lying object frame (3,)."""
    b = lb.upright
    return np.array([-b.total_h / 2 + b.height / 2, 0.0, 0.0])


def cap_in_object(lb: LyingBottle) -> np.ndarray:
    """The seated cap's centre (3,) in the lying object frame."""
    return R_CORE @ cap_seat(lb.upright)


class ReorientUnscrew(Task):
    name = "reorient+unscrew"
    objects = (
        TaskObject("bottle", "lying_bottle", "bottle", Arm.LEFT, "axial", "lying", "lbottle_round",
                   ("lbottle_round", "lbottle_square", "lbottle_octo"), ("lbottle_tall",), "left",
                   ObjectPlacement(-0.17, 0.03, 0.0)),
    )
    grid = Grid(rows=6, cols=6, split=True)
    orientations_deg = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
    success_rule = (f"bottle upright within {MAX_TILT_DEG:.0f} deg, thread run out (+-{TURN_TOL_DEG:.0f} deg) "
                    f"and cap >= {LIFT_OFF * 1000:.0f} mm off its seat")

    def script(self, scene: Scene) -> Script:
        hold = at(scene, HOLD)  # relative to the workspace centre on the table
        T_b = scene.object_pose("bottle")
        lb = get_instance(scene.instances["bottle"])
        assert isinstance(lb, LyingBottle)
        z0 = scene.workcell.table_height
        yaw = float(np.arctan2(T_b[1, 0], T_b[0, 0]))
        p = transform_points(T_b, body_centre(lb))
        gl = down("left", [p[0], p[1], p[2] + GRASP_ABOVE_AXIS], yaw)
        in_hand = T_inv(T_b) @ gl
        B_up = make_T(R_UP, [hold[0], hold[1], z0 + lb.size[0] / 2 + STAND_GAP])
        hold = B_up @ in_hand
        cap_w = transform_points(B_up, cap_in_object(lb))
        ready = scene.tcp_pose("right")
        obj, stand, cap = Anchor("object", "bottle"), Anchor("stand", "bottle"), Anchor("cap", "bottle")
        ks, an = [], []

        def add(dt, left, lg, right, rg, la=WORLD, ra=WORLD):  # dt: seconds after the previous keypose
            ks.append(kp(ks[-1].t + dt if ks else 0.0, left, lg, right, rg))
            an.append((la, ra))

        add(0.0, lifted(gl, 0.10), 0, ready, 0, obj)
        add(1.5, gl, 0, ready, 0, obj)
        add(1.0, gl, 1, ready, 0, obj)
        add(1.0, lifted(gl, 0.20), 1, ready, 0, obj)
        add(2.0, lifted(hold, 0.14), 1, ready, 0, stand)
        add(1.0, lifted(hold, 0.04), 1, ready, 0, stand)
        add(1.5, hold, 1, ready, 0, stand)
        add_twists(add, hold, cap_w, lb.upright.pitch, cap, stand)
        return Script(ks, an)

    def check_success(self, scene: Scene) -> bool:
        th = scene.threads["bottle"]
        lb = get_instance(scene.instances["bottle"])
        b = lb.upright
        if engaged(scene.data, th) or turns(scene.data, th) < b.turns - TURN_TOL_DEG / 360:
            return False
        T_core = scene.body_pose("bottle_core")
        tilt = np.rad2deg(np.arccos(np.clip(T_core[2, 2], -1, 1)))
        p = transform_points(T_inv(T_core), scene.body_pose(scene.objects["bottle"].parts["cap"])[:3, 3])
        off = p - cap_seat(b)
        return bool(tilt <= MAX_TILT_DEG and np.linalg.norm(off) >= LIFT_OFF and off[2] > -0.005)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind not in ("stand", "cap"):
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        # the left grasp keeps the lying object frame; standing up, a longer bottle's bottom
        # would sink: lift the hold by the length difference (and the cap by its seat)
        lD, lC = get_instance(demo_instances["bottle"]), get_instance(scene.instances["bottle"])
        dz = (lC.size[0] - lD.size[0]) / 2
        if anchor.kind == "cap":
            dz += (R_UP @ cap_in_object(lC))[2] - (R_UP @ cap_in_object(lD))[2]
        return make_T(p=[0, 0, dz])
