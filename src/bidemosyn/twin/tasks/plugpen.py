"""plugpen: the left arm grasps a lying marker, the right arm its cap; they lift, align the
tip with the cap's socket and insert it (appendix A).

Physics: the cap is a polygonal tube whose bore is 2.5-4 mm wider (radially) than the
marker's tip, so insertion needs the two grasps aligned to a few millimetres.
Success: the tip's end lies at least ``MIN_DEPTH`` inside the bore, within its radius, with
the two axes within ``MAX_TILT_DEG``.

The demo aligns where the robot keeps clear of itself: the script tries the reference grasps
and alignment place first, then grasps farther apart along the objects (the marker nearer
its back end, the cap nearer its closed end: the hands and forearms meet farther apart) and
alignment places around the reference one, and keeps the first for which both arms' IK
solutions, reached from home as the executor reaches them, stay ``ALIGN_CLEARANCE`` clear
of each other and the robot's body when aligned and inserted (Baxter's forearms meet above
two hands 11 cm apart, and its elbows reach its torso when the hands meet in front of it).
"""

from __future__ import annotations

import itertools
from typing import Any, NamedTuple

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
ALIGN_MARKER = np.array([-0.06, 0.0, 0.24])  # m, from the workspace centre on the table
ALIGN_SHIFTS = (0.0, 0.05, -0.05, 0.1, -0.1)
"""(m) Shifts of the alignment place along world x, y, z tried around :data:`ALIGN_MARKER`."""
GRASP_SPREADS = (0.0, 0.01, 0.02, 0.03, 0.04)
"""(m) How much farther apart along the objects' axes the two grasps may be tried (the marker
towards its back end, the cap towards its closed end, each as far as its length allows)."""
ALIGN_CLEARANCE = 0.0
"""(m) How far the robot's links stay from each other at the demo's alignment, so that the
other scenes' IK solutions (each reached from its own grasp) stay clear too."""
ALIGNED = (4, 5)  # the keyposes at the alignment place: aligned, inserted


class Layout(NamedTuple):
    """One way to script the demo: ``marker_x`` and ``cap_x`` (m) where each object is grasped
    along its own x axis, and ``align`` (3,) the marker's place at the alignment (world)."""

    marker_x: float
    cap_x: float
    align: np.ndarray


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
        """The demo on the first of :func:`layouts` where the robot keeps clear of itself at
        the alignment (:func:`clear_when_aligned`); the reference layout where none does."""
        first = None
        for layout in layouts(scene):
            script = self.scripted(scene, layout)
            first = first or script
            if clear_when_aligned(scene, script):
                return script
        return first

    def scripted(self, scene: Scene, layout: Layout) -> Script:
        """The demo with the grasps and the alignment place of ``layout``."""
        T_m, T_c = scene.object_pose("marker"), scene.object_pose("cap")
        mi, ci = scene.instance("marker"), scene.instance("cap")
        z = scene.workcell.table_height + PAD_CLEAR
        zl, zr = z + tip_offset(scene, "left"), z + tip_offset(scene, "right")  # tips 4 mm clear on any gripper
        yaw = lambda T: float(np.arctan2(T[1, 0], T[0, 0]))  # noqa: E731
        p_m = transform_points(T_m, [layout.marker_x, 0, 0])
        p_c = transform_points(T_c, [layout.cap_x, 0, 0])
        gl = down("left", [p_m[0], p_m[1], zl], yaw(T_m))
        gr = down("right", [p_c[0], p_c[1], zr], yaw(T_c))
        M_star = make_T(p=layout.align)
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



def layouts(scene: Scene) -> list[Layout]:
    """The :class:`Layout` candidates of the demo scene, the reference first (the marker
    grasped ``tip_len / 2 + 10 mm`` behind its centre, the cap at its centre, aligned at
    :data:`ALIGN_MARKER`), then by how far they depart from it (grasp spreads and place
    shifts together, m). A grasp keeps half the fingers' width on its object."""
    mi, ci = scene.instance("marker"), scene.instance("cap")
    pad = max(_finger_half_width(scene, a) for a in ("left", "right"))
    marker_x, cap_x = -mi.tip_len / 2 - 0.01, 0.0
    back = max(0.0, marker_x - (-mi.size[0] / 2 + pad))
    closed_end = max(0.0, ci.length / 2 - pad)
    origin = at(scene, ALIGN_MARKER)
    out: list[tuple[float, Layout]] = []
    tried = set()
    for spread in GRASP_SPREADS:
        grasps = (min(spread, back), min(spread, closed_end))
        if grasps in tried:
            continue  # both grasps already as far apart as the objects allow
        tried.add(grasps)
        for d in itertools.product(ALIGN_SHIFTS, repeat=3):
            cost = spread + float(np.linalg.norm(d))
            out.append((cost, Layout(marker_x - grasps[0], cap_x + grasps[1], origin + np.array(d))))
    out.sort(key=lambda c: c[0])
    return [layout for _, layout in out]


def _finger_half_width(scene: Scene, arm: str) -> float:
    """(m) Half the extent of ``arm``'s open fingers across the closing axis and the approach:
    along a lying object's axis, how far a top-down pinch reaches from its centre."""
    from ...robot.regions import finger_boxes
    from ...robot.model import RobotModel

    robot = RobotModel.from_workcell(scene.workcell)
    if len(robot.arms[Arm(arm)].gripper_qpos_adr) < 2:
        return 0.0
    f = finger_boxes(robot, Arm(arm))
    across = 1 - f.axis  # the TCP's other horizontal axis (x or y)
    return float(max(-min(f.first[0][across], f.second[0][across]), max(f.first[1][across], f.second[1][across])))


_CHECKERS: dict[str, Any] = {}


def clear_when_aligned(scene: Scene, script: Script, clearance: float = ALIGN_CLEARANCE) -> bool:
    """Whether both arms reach the keyposes of ``script`` (IK, each from the solution of the
    one before, from the joints they have now: as the executor solves them) and, at the
    alignment (:data:`ALIGNED`), keep ``clearance`` (m) between the robot's own links."""
    from ...demo import Arm as ArmName
    from ...robot.collision import CollisionWorld
    from ...robot.ik import IKSolver
    from ...robot.model import RobotModel

    key = (str(scene.workcell.path), clearance)
    if key not in _CHECKERS:
        robot = RobotModel.from_workcell(scene.workcell)
        _CHECKERS[key] = (IKSolver(robot), CollisionWorld(robot, margin=clearance))
    solver, world = _CHECKERS[key]
    q = {a: scene.joints(a) for a in ("left", "right")}
    for k, keypose in enumerate(script.keyposes[: max(ALIGNED) + 1]):
        for a in q:
            res = solver.solve(a, keypose.arm(a).T_world_tcp, q[a])
            if not res.success:
                return False
            q[a] = np.asarray(res.q, float)
        if k in ALIGNED and not world.is_free({ArmName.LEFT: q["left"], ArmName.RIGHT: q["right"]}):
            return False
    return True
