"""reorient: a spoon or shovel lies concave-down; the right arm grasps its centre from above,
lifts it and rolls it 90 deg about its long axis, hands it over to the left arm, which rolls
it another 90 deg and places it concave-up on the table (appendix A).

The handover is a pure contact exchange: the left arm pinches the handle's edges (approaching
its face from the far side) while the right arm still holds the centre, then the right arm
opens and backs away. Nothing is welded or attached.
Success: the scoop opens upwards within ``MAX_TILT_DEG`` of vertical, the spoon rests on the
table (low, still) and no finger touches it.
"""

from __future__ import annotations

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, make_T, rot_x, rot_z
from ..grid import Grid
from ..objects import Spoon, get_instance
from ..scene_model import ObjectPlacement, Scene
from .base import Anchor, Script, Task, TaskObject
from .poses import WORLD, at, backed, down, kp, lifted

PAD_CLEAR = 0.0275               # right TCP above the table for the top-down pinch of the handle
HANDOVER = np.array([0.05, -0.02, 0.24])   # spoon centre at the handover (world)
LEFT_OFFSET = 0.06               # the left arm pinches the handle this far from the centre
LEFT_BACK = 0.019                # left TCP stands off the handle centre (pads reach past it)
PLACE_XY = np.array([-0.13, 0.0])
DROP = 0.003
MAX_TILT_DEG = 10.0
MAX_REST_SPEED = 0.05


def _tcp_on_spoon(R_world_obj: np.ndarray, p_obj: np.ndarray, T_world_obj: np.ndarray) -> np.ndarray:
    """TCP pose (4, 4) with orientation given in the spoon frame, at spoon-frame point ``p_obj``."""
    return T_world_obj @ make_T(R_world_obj, p_obj)


def handle_centre(s: Spoon) -> np.ndarray:
    """The handle's centre line at the spoon's centre (3,), object frame."""
    return np.array([0.0, 0.0, -s.depth / 2 + s.handle_t / 2])


def rest_height(s: Spoon) -> float:
    """Height of the handle's centre above the table when the spoon rests concave-up."""
    return s.depth - s.handle_t / 2


def concave_up_tilt_deg(T_world_obj: np.ndarray) -> float:
    """Angle (deg) between the scoop's opening direction (object -z) and world up."""
    return float(np.rad2deg(np.arccos(np.clip(-T_world_obj[2, 2], -1.0, 1.0))))


class Reorient(Task):
    name = "reorient"
    objects = (
        TaskObject("spoon", "spoon", "spoon", Arm.RIGHT, "none", "lying", "spoon_round",
                   ("spoon_round", "spoon_octo", "shovel_square"), ("shovel_long",), "right",
                   ObjectPlacement(0.16, 0.02, 0.0)),
    )
    grid = Grid(rows=4, cols=3, split=True)
    orientations_deg = (-45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0)
    success_rule = (f"the scoop opens upwards within {MAX_TILT_DEG:.0f} deg, resting on the table, "
                    "released by both grippers")

    def script(self, scene: Scene) -> Script:
        handover = at(scene, HANDOVER)  # relative to the workspace centre on the table
        place_xy = at(scene, PLACE_XY)  # relative to the workspace centre on the table
        T_s = scene.object_pose("spoon")
        s = get_instance(scene.instances["spoon"])
        assert isinstance(s, Spoon)
        z0 = scene.workcell.table_height
        yaw = float(np.arctan2(T_s[1, 0], T_s[0, 0]))
        gr = down("right", [T_s[0, 3], T_s[1, 3], z0 + PAD_CLEAR], yaw)
        in_hand_r = T_inv(T_s) @ gr
        S_hand = make_T(rot_x(np.pi / 2), handover)           # rolled 90 deg: the face looks at -y
        r_hand = S_hand @ in_hand_r
        # left: approach the handle's face along object +z, fingers across its width (object y)
        R_l = np.column_stack([[0, 1, 0], [-1, 0, 0], [0, 0, 1]]).astype(float)
        p_l = handle_centre(s) + [-LEFT_OFFSET, 0, 0] - LEFT_BACK * np.array([0, 0, 1.0])
        l_grasp = _tcp_on_spoon(R_l, p_l, S_hand)
        in_hand_l = T_inv(S_hand) @ l_grasp
        S_flip = make_T(rot_x(np.pi), [place_xy[0], place_xy[1], z0 + s.depth / 2 + DROP])
        l_place = S_flip @ in_hand_l
        l_ready = scene.tcp_pose("left")   # out of the right arm's way until the handover
        r_up = lifted(gr, 0.10)
        obj, placed = Anchor("object", "spoon"), Anchor("placed", "spoon")
        ks, an = [], []

        def add(dt, left, lg, right, rg, la=WORLD, ra=WORLD):  # dt: seconds after the previous keypose
            ks.append(kp(ks[-1].t + dt if ks else 0.0, left, lg, right, rg))
            an.append((la, ra))

        add(0.0, l_ready, 0, r_up, 0, WORLD, obj)
        add(1.5, l_ready, 0, gr, 0, WORLD, obj)
        add(1.0, l_ready, 0, gr, 1, WORLD, obj)
        add(1.0, l_ready, 0, lifted(gr, 0.08), 1, WORLD, obj)
        aligned = make_T(p=[0.5 * (T_s[0, 3] + handover[0]), 0.5 * (T_s[1, 3] + handover[1]), handover[2]])
        add(1.5, l_ready, 0, aligned @ in_hand_r, 1, WORLD, Anchor("midway", "spoon"))
        add(1.0, l_ready, 0, r_hand, 1)
        add(1.5, backed(l_grasp, 0.08), 0, r_hand, 1)
        add(1.0, l_grasp, 0, r_hand, 1)
        add(1.0, l_grasp, 1, r_hand, 1)
        add(1.0, l_grasp, 1, r_hand, 0)
        r_away = lifted(backed(r_hand, 0.12), 0.08)
        add(1.0, l_grasp, 1, backed(r_hand, 0.06), 0)
        add(1.0, l_grasp, 1, r_away, 0)
        add(1.5, lifted(l_place, 0.08), 1, r_away, 0, placed)
        add(1.5, l_place, 1, r_away, 0, placed)
        add(1.0, l_place, 0, r_away, 0, placed)
        add(1.0, lifted(l_place, 0.08), 0, r_away, 0, placed)
        return Script(ks, an)

    def check_success(self, scene: Scene) -> bool:
        import mujoco

        s = get_instance(scene.instances["spoon"])
        T = scene.object_pose("spoon")
        body = scene.model.body(scene.objects["spoon"].body).id
        vel = np.zeros(6)
        mujoco.mj_objectVelocity(scene.model, scene.data, mujoco.mjtObj.mjOBJ_BODY, body, vel, 0)
        low = T[2, 3] < scene.workcell.table_height + s.size[2] / 2 + 0.01
        fingers = set().union(*(a.finger_geoms for a in scene.arms.values()))
        touched = any(
            (int(c.geom[0]) in fingers and scene.model.geom_bodyid[c.geom[1]] == body)
            or (int(c.geom[1]) in fingers and scene.model.geom_bodyid[c.geom[0]] == body)
            for c in scene.data.contact[: scene.data.ncon])
        return bool(concave_up_tilt_deg(T) <= MAX_TILT_DEG and low and not touched
                    and np.linalg.norm(vel[3:]) < MAX_REST_SPEED)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind == "midway":  # halfway between the spoon's position and the handover
            d = scene.object_pose("spoon")[:2, 3] - demo_gt["spoon"][:2, 3]
            return make_T(p=[d[0] / 2, d[1] / 2, 0.0])
        if anchor.kind != "placed":
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        # the spoon rests concave-up: its handle stands higher or lower by the instance geometry
        sD, sC = get_instance(demo_instances["spoon"]), get_instance(scene.instances["spoon"])
        return make_T(p=[0, 0, rest_height(sC) - rest_height(sD)])


_ = rot_z
