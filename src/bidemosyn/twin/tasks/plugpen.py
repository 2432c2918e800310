"""plugpen: the left arm grasps a lying marker, the right arm its cap; they lift, align the
tip with the cap's socket and insert it (appendix A).

Physics: the cap is a polygonal tube whose bore is 2.5-4 mm wider (radially) than the
marker's tip, so insertion needs the two grasps aligned to a few millimetres.
Success: the tip's end lies at least ``MIN_DEPTH`` inside the bore, within its radius, with
the two axes within ``MAX_TILT_DEG``.
"""

from __future__ import annotations

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, make_T, transform_points
from ..grid import Grid
from ..objects import Marker, MarkerCap
from ..scene_model import ObjectPlacement, Scene
from .base import Anchor, Script, Task, TaskObject
from .object_fit import fitted_instances
from .poses import WORLD, at, down, fit_gripper, kp, lifted, tip_offset

PAD_CLEAR = 0.029  # TCP height above the table for a top-down pinch: the reference's pad tips 4 mm clear
MIN_DEPTH = 0.008
MAX_TILT_DEG = 20.0
ALIGN_GAP = 0.03
INSERT_DEPTH = 0.014
ALIGN_MARKER = np.array([-0.06, 0.0, 0.24])


def tip_end(m: Marker) -> np.ndarray:
    """The writing tip's end (3,) in the marker's object frame."""
    return np.array([m.size[0] / 2, 0.0, 0.0])


def socket(c: MarkerCap) -> np.ndarray:
    """The centre of the cap's opening (3,) in the cap's object frame."""
    return np.array([-c.length / 2, 0.0, 0.0])


class PlugPen(Task):
    name = "plugpen"
    objects = (
        TaskObject("marker", "marker", "marker", Arm.LEFT, "none", "lying", "marker_round",
                   ("marker_round", "marker_octo", "marker_square"), ("marker_thick",), "left",
                   ObjectPlacement(-0.17, 0.02, 0.0)),
        TaskObject("cap", "marker_cap", "pen cap", Arm.RIGHT, "none", "lying", "cap_round",
                   ("cap_round", "cap_octo", "cap_square"), ("cap_long",), "right",
                   ObjectPlacement(0.17, 0.02, 0.0)),
    )
    grid = Grid(rows=4, cols=3, split=True)
    orientations_deg = (-30.0, -15.0, 0.0, 15.0, 30.0)
    scale_together = (("marker", "cap"),)  # the tip must keep fitting the bore
    success_rule = (f"tip end >= {MIN_DEPTH * 1000:.0f} mm inside the cap's bore, within its radius, "
                    f"axes within {MAX_TILT_DEG:.0f} deg")

    def script(self, scene: Scene) -> Script:
        align_marker = at(scene, ALIGN_MARKER)  # relative to the workspace centre on the table
        T_m, T_c = scene.object_pose("marker"), scene.object_pose("cap")
        mi, ci = scene.instance("marker"), scene.instance("cap")
        z = scene.workcell.table_height + PAD_CLEAR
        zl, zr = z + tip_offset(scene, "left"), z + tip_offset(scene, "right")  # tips 4 mm clear on any gripper
        yaw = lambda T: float(np.arctan2(T[1, 0], T[0, 0]))  # noqa: E731
        p_m = transform_points(T_m, [-mi.tip_len / 2 - 0.01, 0, 0])
        gl = down("left", [p_m[0], p_m[1], zl], yaw(T_m))
        gr = down("right", [T_c[0, 3], T_c[1, 3], zr], yaw(T_c))
        M_star = make_T(p=align_marker)
        al = M_star @ T_inv(T_m) @ gl
        C_star = make_T(p=transform_points(M_star, tip_end(mi)) + [ALIGN_GAP + ci.length / 2, 0, 0])
        ar = C_star @ T_inv(T_c) @ gr
        ins = ar.copy()
        ins[0, 3] -= ALIGN_GAP + INSERT_DEPTH
        L, R = Anchor("object", "marker"), Anchor("object", "cap")
        mate = Anchor("mate", "cap")
        keyposes = [
            kp(0.0, lifted(gl, 0.08), 0, lifted(gr, 0.08), 0),
            kp(2.0, gl, 0, gr, 0),
            kp(3.0, gl, 1, gr, 1),
            kp(4.5, lifted(gl, 0.15), 1, lifted(gr, 0.15), 1),
            kp(7.0, al, 1, ar, 1),
            kp(9.0, al, 1, ins, 1),
        ]
        anchors = [(L, R)] * 4 + [(WORLD, mate)] * 2
        return fit_gripper(scene, Script(keyposes, anchors))

    def check_success(self, scene: Scene) -> bool:
        mi, ci = scene.instance("marker"), scene.instance("cap")
        T_m, T_c = scene.object_pose("marker"), scene.object_pose("cap")
        tip = transform_points(T_inv(T_c) @ T_m, tip_end(mi))
        depth = tip[0] - socket(ci)[0]
        radial = float(np.hypot(tip[1], tip[2]))
        tilt = np.rad2deg(np.arccos(np.clip(T_m[:3, 0] @ T_c[:3, 0], -1, 1)))
        return bool(depth >= MIN_DEPTH and tip[0] <= ci.length / 2 and radial < ci.bore_r and tilt <= MAX_TILT_DEG)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind != "mate":
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        # The left arm carries the marker to the demo's world pose; shift the cap so that its
        # socket meets this instance's tip exactly as in the demo.
        demo = fitted_instances(self, scene.workcell, demo_instances)
        mD, cD = demo["marker"], demo["cap"]
        mC, cC = scene.instance("marker"), scene.instance("cap")
        shift = (tip_end(mC) - tip_end(mD)) + (socket(cD) - socket(cC))
        return make_T(p=shift)

