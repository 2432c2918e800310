"""unscrew+pouring (long horizon): a capped flask holds liquid particles, a mug stands on the
right. The left arm pinches the flask and holds it up at the unscrew hold point; the right arm
twists the cap off (as in unscrew) and drops it behind the workspace, then lifts the mug by its
handle to the pour point; the left arm tilts the flask and pours (as in pouring).

Physics: the thread of :mod:`bidemosyn.twin.thread` on a hollow flask whose cap keeps the
particles in until it comes off; the liquid as in pouring.
Success: the thread has run out after the required turns, the cap is at least ``LIFT_OFF``
from its seat, and at least half of the particles are in the mug.
"""

from __future__ import annotations

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, make_T, rot_y, transform_points
from ..grid import Grid
from ..objects import CappedFlask, add_particles, get_instance
from ..scene_model import ObjectPlacement, Scene, resting_pose
from ..thread import engaged, turns
from .base import Anchor, Script, Task, TaskObject
from .poses import WORLD, approach_y, at, backed, down, kp, lifted
from .pouring import (BOTTLE_GRASP_Z, MOUTH_ABOVE_RIM, MUG_HOVER, MUG_LIFT, MUG_TARGET, SUCCESS_FRACTION,
                      bottle_grasp, handle_grasp_point, particles_in_mug)
from .twist import add_twists
from .unscrew import LIFT_OFF, TURN_TOL_DEG, cap_seat

DROP_R = 0.0055
DROPS = 24
HOLD_XY = np.array([-0.05, 0.08])   # the flask is held here while the cap comes off (clear of the mug)
HOLD_LIFT = 0.02
POUR_DEG = 145.0    # past the neck's horizon: a narrow neck drains only once it is the lowest point
UPRIGHT_SHIFT = np.array([-0.075, 0.0, 0.03])  # the flask stands upright here before tilting: clear of the mug's wall
WAIT_OFFSET = np.array([-0.22, 0.02, 0.06])  # the open flask waits here, clear of the mug's path
CAP_DROP = np.array([0.12, 0.31, 0.08])   # the right arm lets the cap go here (behind the workspace)


def flask_fill(f: CappedFlask, count: int) -> np.ndarray:
    """Particle centres (count, 3) in the flask's object frame: layers from its floor up."""
    gap = 2 * DROP_R + 0.001
    limit = f.radius - f.wall - DROP_R - 0.001
    n = int(np.floor(2 * limit / gap)) + 1
    offsets = (np.arange(n) - (n - 1) / 2) * gap
    ring = [(x, y) for x in offsets for y in offsets if f.sides == 4 or np.hypot(x, y) <= limit]
    z = -f.total_h / 2 + f.wall + DROP_R + 0.0005
    pts: list[tuple[float, float, float]] = []
    while len(pts) < count:
        pts += [(x, y, z) for x, y in ring]
        z += gap
    return np.asarray(pts[:count], float)


class UnscrewPouring(Task):
    name = "unscrew+pouring"
    objects = (
        TaskObject("bottle", "capped_flask", "bottle", Arm.LEFT, "axial", "upright", "flask_round",
                   ("flask_round", "flask_square", "flask_octo"), ("flask_tall",), "left",
                   ObjectPlacement(-0.17, 0.03, 0.0)),
        TaskObject("mug", "mug", "mug", Arm.RIGHT, "none", "upright", "mug_round",
                   ("mug_round", "mug_octo"), ("mug_square",), "right", ObjectPlacement(0.19, 0.03, 0.0)),
    )
    grid = Grid(rows=6, cols=3, split=True)
    success_rule = (f"thread run out (+-{TURN_TOL_DEG:.0f} deg), cap >= {LIFT_OFF * 1000:.0f} mm off its seat, and "
                    f"at least {SUCCESS_FRACTION:.0%} of the liquid particles in the mug")

    def add_extras(self, spec, workcell, handles, places):
        f = handles["bottle"].instance
        T_b = resting_pose(workcell, f, places["bottle"])
        return add_particles(spec, transform_points(T_b, flask_fill(f, DROPS)), DROP_R)

    def script(self, scene: Scene) -> Script:
        hold_xy = at(scene, HOLD_XY)  # relative to the workspace centre on the table
        mug_target = at(scene, MUG_TARGET)  # relative to the workspace centre on the table
        cap_drop = at(scene, CAP_DROP)  # relative to the workspace centre on the table
        T_b, T_m = scene.object_pose("bottle"), scene.object_pose("mug")
        f, m = get_instance(scene.instances["bottle"]), get_instance(scene.instances["mug"])
        assert isinstance(f, CappedFlask)
        z0 = scene.workcell.table_height
        gl = bottle_grasp([T_b[0, 3], T_b[1, 3], z0 + BOTTLE_GRASP_Z], approach_y(scene, "left"))
        in_hand = T_inv(T_b) @ gl
        B_hold = make_T(T_b[:3, :3], [hold_xy[0], hold_xy[1], T_b[2, 3] + HOLD_LIFT])
        hold = B_hold @ in_hand
        cap_w = transform_points(B_hold, cap_seat(f))
        rim_z = z0 + MUG_HOVER + m.height
        mouth = np.array([mug_target[0] - 0.005, mug_target[1], rim_z + MOUTH_ABOVE_RIM])

        def flask_at(tilt_deg: float) -> np.ndarray:
            R = rot_y(np.deg2rad(tilt_deg)) @ T_b[:3, :3]
            return make_T(R, mouth - R @ np.array([0, 0, f.mouth_z])) @ in_hand

        upright, waiting = flask_at(0.0), flask_at(0.0)
        upright[:3, 3] += UPRIGHT_SHIFT
        waiting[:3, 3] += WAIT_OFFSET
        gr = down("right", transform_points(T_m, handle_grasp_point(m)), 0.0)
        M_goal = make_T(T_m[:3, :3], [mug_target[0] - m.axis_x, mug_target[1], z0 + MUG_HOVER + m.height / 2])
        mug_hover = M_goal @ T_inv(T_m) @ gr
        home = scene.tcp_pose("right")
        ob, om, carried = Anchor("object", "bottle"), Anchor("object", "mug"), Anchor("carried", "bottle")
        ks, an = [], []

        def add(dt, left, lg, right, rg, la=WORLD, ra=WORLD):  # dt: seconds after the previous keypose
            ks.append(kp(ks[-1].t + dt if ks else 0.0, left, lg, right, rg))
            an.append((la, ra))

        add(0.0, lifted(backed(gl, 0.10), 0.12), 0, home, 0, ob)
        add(1.5, lifted(backed(gl, 0.10), 0.02), 0, home, 0, ob)
        add(1.0, gl, 0, home, 0, ob)
        add(1.0, gl, 1, home, 0, ob)
        add(1.0, lifted(gl, 0.10), 1, home, 0, ob)
        add(2.0, lifted(hold, 0.06), 1, home, 0)
        add(1.0, hold, 1, home, 0)
        add_twists(add, hold, cap_w, f.pitch, carried)
        drop = make_T(ks[-1].right.T_world_tcp[:3, :3], cap_drop)
        add(2.0, hold, 1, drop, 1)
        add(1.0, hold, 1, drop, 0)
        add(1.0, hold, 1, lifted(drop, 0.12), 0)
        add(1.5, waiting, 1, lifted(gr, 0.10), 0, WORLD, om)
        add(1.5, waiting, 1, gr, 0, WORLD, om)
        add(1.0, waiting, 1, gr, 1, WORLD, om)
        add(1.0, waiting, 1, lifted(gr, MUG_LIFT), 1, WORLD, om)
        add(1.5, waiting, 1, lifted(mug_hover, MUG_LIFT), 1)
        add(1.0, waiting, 1, mug_hover, 1)
        add(1.5, upright, 1, mug_hover, 1)
        add(1.5, flask_at(60.0), 1, mug_hover, 1)
        add(1.5, flask_at(105.0), 1, mug_hover, 1)
        add(1.0, flask_at(POUR_DEG), 1, mug_hover, 1)
        add(2.0, flask_at(POUR_DEG), 1, mug_hover, 1)
        add(2.0, lifted(flask_at(60.0), 0.06), 1, mug_hover, 1)
        return Script(ks, an)

    def check_success(self, scene: Scene) -> bool:
        th = scene.threads["bottle"]
        f = get_instance(scene.instances["bottle"])
        if engaged(scene.data, th) or turns(scene.data, th) < f.turns - TURN_TOL_DEG / 360:
            return False
        p = transform_points(T_inv(scene.object_pose("bottle")),
                             scene.body_pose(scene.objects["bottle"].parts["cap"])[:3, 3])
        n = len(scene.particles)
        return bool(np.linalg.norm(p - cap_seat(f)) >= LIFT_OFF and n > 0
                    and particles_in_mug(scene) >= SUCCESS_FRACTION * n)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind != "carried":
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        fD, fC = get_instance(demo_instances["bottle"]), get_instance(scene.instances["bottle"])
        return make_T(p=cap_seat(fC) - cap_seat(fD))
