"""inserting: a handle-free cup stands upside down, a closed marker lies on the table. The
left arm pinches the cup's side, lifts it and flips it 180 deg (two 90 deg rolls about its
approach axis); the right arm grasps the marker from above, turns it vertical and lowers its
back end into the upright cup (appendix A).

Physics: the cup's bore leaves 2.5-6 mm of radial clearance around the marker, so the two
hands must agree to a few millimetres (the paper's +-2 mm tolerance).
Success: the marker's back end is at least ``MIN_DEPTH`` below the rim, inside the bore,
the cup opens upwards within ``MAX_TILT_DEG`` and the two axes agree within that angle.
"Inside the bore" tests the end's axis point against the bore's polygon (``shapes.in_bore``,
so a square cup's corners count), not the marker's footprint: below the rim the walls'
contacts keep the marker's body in the bore, so its axis alone says which side of a wall it is.
"""

from __future__ import annotations

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, make_T, rot_x, rot_y, rot_z, transform_points
from ..grid import Grid
from ..objects import Cup, Marker, get_instance
from ..scene_model import ObjectPlacement, Scene
from ..shapes import in_bore
from .base import Anchor, Script, Task, TaskObject
from .poses import WORLD, approach_y, at, backed, down, kp, lifted, side

PAD_CLEAR = 0.029
CUP_GRIP_BELOW_TOP = 0.018     # the left pads pinch the upside-down cup this far below its top
CUP_AT = np.array([-0.08, 0.04, 0.25])   # cup centre once flipped (world)
MARKER_GRIP_X = 0.02           # the right arm grips the marker this far towards its tip
GAP = 0.02                     # the marker's end stops this far above the rim before inserting
INSERT_DEPTH = 0.03
MIN_DEPTH = 0.015
SIDE_STEP = 0.12               # the marker turns vertical this far to the right of the cup
PITCH_DEG = 30.0               # the left approach points this far below horizontal
MAX_TILT_DEG = 20.0


def back_end(m: Marker) -> np.ndarray:
    """The marker's back end (3,) in its object frame (the tip is at +x)."""
    return np.array([-m.size[0] / 2, 0.0, 0.0])


def cup_point(T_world_cup: np.ndarray, p_world: np.ndarray) -> np.ndarray:
    """``p_world`` (3,) in the cup's frame: the opening is at z = -h/2, the floor at +h/2."""
    return transform_points(T_inv(T_world_cup), p_world)


def end_in_bore(c: Cup, p_cup: np.ndarray) -> bool:
    """Whether the point ``p_cup`` (3,), cup frame (m), is in the bore: inside its polygon
    (``shapes.in_bore``) and between ``MIN_DEPTH`` below the rim (z = -h/2) and the floor.
    The upside-down cup's tube frame is ``rot_x(pi)`` of this one: y flips, which maps the
    bore's regular polygon (a face normal to +x) onto itself, so the cup-frame xy serves."""
    depth_ok = -c.height / 2 + MIN_DEPTH <= p_cup[2] <= c.height / 2
    return bool(depth_ok and in_bore(p_cup[:2], c.sides, c.inner_r)[0])


class Inserting(Task):
    name = "inserting"
    objects = (
        TaskObject("cup", "cup", "cup", Arm.LEFT, "axial", "upright", "cup_round",
                   ("cup_round", "cup_octo", "cup_square"), ("cup_wide",), "left", ObjectPlacement(-0.17, 0.03, 0.0)),
        TaskObject("marker", "marker", "marker", Arm.RIGHT, "none", "lying", "marker_round",
                   ("marker_round", "marker_octo", "marker_square"), ("marker_thick",), "right",
                   ObjectPlacement(0.17, 0.03, 0.0)),
    )
    grid = Grid(rows=4, cols=3, split=True)
    orientations_deg = (-30.0, -15.0, 0.0, 15.0, 30.0)
    success_rule = (f"marker end >= {MIN_DEPTH * 1000:.0f} mm below the rim inside the bore, cup upright and "
                    f"axes aligned within {MAX_TILT_DEG:.0f} deg")

    def script(self, scene: Scene) -> Script:
        cup_at = at(scene, CUP_AT)  # relative to the workspace centre on the table
        T_c, T_m = scene.object_pose("cup"), scene.object_pose("marker")
        c, m = get_instance(scene.instances["cup"]), get_instance(scene.instances["marker"])
        assert isinstance(c, Cup) and isinstance(m, Marker)
        z0 = scene.workcell.table_height
        # a side pinch pitched down: flipping it about world y needs no wrist roll beyond joint 6's range
        gl = side("left", [T_c[0, 3], T_c[1, 3], z0 + c.height - CUP_GRIP_BELOW_TOP], approach_y(scene, "left") * np.pi / 2)
        gl = make_T(gl[:3, :3] @ rot_x(np.deg2rad(PITCH_DEG)), gl[:3, 3])
        cup_in_hand = T_inv(T_c) @ gl
        C_up = make_T(T_c[:3, :3], cup_at)
        C_half = make_T(rot_y(np.pi / 2) @ T_c[:3, :3], cup_at)
        C_flip = make_T(rot_y(np.pi) @ T_c[:3, :3], cup_at)
        yaw = float(np.arctan2(T_m[1, 0], T_m[0, 0]))
        gr = down("right", transform_points(T_m, [MARKER_GRIP_X, 0, 0])[:2].tolist() + [z0 + PAD_CLEAR], yaw)
        marker_in_hand = T_inv(T_m) @ gr
        rim_z = cup_at[2] + c.height / 2
        R_vert = rot_z(np.pi) @ rot_y(-np.pi / 2)      # tip up, the right tool pointing along -x

        def marker_at(end_z: float, dx: float = 0.0) -> np.ndarray:
            """The vertical marker with its back end over the cup's axis (plus ``dx``) at ``end_z``."""
            end = R_vert @ back_end(m)
            return make_T(R_vert, [cup_at[0] + dx - end[0], cup_at[1] - end[1], end_z - end[2]])

        tcp_l = lambda C: C @ cup_in_hand   # noqa: E731
        tcp_r = lambda M: M @ marker_in_hand  # noqa: E731
        oc, om, ins = Anchor("object", "cup"), Anchor("object", "marker"), Anchor("insert", "marker")
        ks, an = [], []

        def add(dt, left, lg, right, rg, la=WORLD, ra=WORLD):  # dt: seconds after the previous keypose
            ks.append(kp(ks[-1].t + dt if ks else 0.0, left, lg, right, rg))
            an.append((la, ra))

        home = scene.tcp_pose("right")
        # the left arm flips the cup first; the right arm waits at home, then brings the marker
        add(0.0, lifted(backed(gl, 0.05), 0.03), 0, home, 0, oc)
        add(1.5, backed(gl, 0.05), 0, home, 0, oc)
        add(1.0, gl, 0, home, 0, oc)
        add(1.0, gl, 1, home, 0, oc)
        add(1.0, lifted(gl, 0.08), 1, home, 0, oc)
        add(1.5, tcp_l(C_up), 1, home, 0)
        add(1.5, tcp_l(C_half), 1, home, 0)
        add(1.5, tcp_l(C_flip), 1, lifted(gr, 0.25), 0, WORLD, om)   # over the top, clear of the left forearm
        add(1.0, tcp_l(C_flip), 1, lifted(gr, 0.10), 0, WORLD, om)
        add(1.5, tcp_l(C_flip), 1, gr, 0, WORLD, om)
        add(1.0, tcp_l(C_flip), 1, gr, 1, WORLD, om)
        add(1.0, tcp_l(C_flip), 1, lifted(gr, 0.10), 1, WORLD, om)
        add(1.5, tcp_l(C_flip), 1, tcp_r(marker_at(rim_z + GAP + 0.08, SIDE_STEP)), 1)
        add(1.5, tcp_l(C_flip), 1, tcp_r(marker_at(rim_z + GAP + 0.04)), 1)
        add(1.5, tcp_l(C_flip), 1, tcp_r(marker_at(rim_z + GAP)), 1, WORLD, ins)
        add(1.5, tcp_l(C_flip), 1, tcp_r(marker_at(rim_z - INSERT_DEPTH)), 1, WORLD, ins)
        return Script(ks, an)

    def check_success(self, scene: Scene) -> bool:
        c, m = get_instance(scene.instances["cup"]), get_instance(scene.instances["marker"])
        T_c, T_m = scene.object_pose("cup"), scene.object_pose("marker")
        end = cup_point(T_c, transform_points(T_m, back_end(m)))
        opening = -T_c[:3, 2]
        cup_tilt = np.rad2deg(np.arccos(np.clip(opening[2], -1, 1)))
        axis_tilt = np.rad2deg(np.arccos(np.clip(abs(T_m[:3, 0] @ T_c[:3, 2]), -1, 1)))
        return bool(end_in_bore(c, end) and cup_tilt <= MAX_TILT_DEG and axis_tilt <= MAX_TILT_DEG)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind != "insert":
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        # the rim rises with the cup's height, the marker's end drops with its length
        cD, cC = get_instance(demo_instances["cup"]), get_instance(scene.instances["cup"])
        mD, mC = get_instance(demo_instances["marker"]), get_instance(scene.instances["marker"])
        return make_T(p=[0, 0, (cC.height - cD.height) / 2 + (mC.size[0] - mD.size[0]) / 2])
