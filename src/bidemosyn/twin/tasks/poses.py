"""Small helpers for writing scripted demos: gripper frames and keypose builders.

TCP frames: z is the approach direction (out of the flange), the fingers close along x.
``down(arm, p, yaw)`` is a top-down grasp whose fingers close across an object lying at
``yaw``; each arm uses the wrist roll nearest its home pose.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from ...demo import Arm, ArmState, Keypose
from ...geometry import make_T, rot_x, rot_y, rot_z, rotation_angle
from .base import Anchor, Script

# x_tcp, y_tcp, z_tcp as columns; fingers close along world y for yaw 0
_DOWN = {
    "left": np.column_stack([[0, -1, 0], [-1, 0, 0], [0, 0, -1]]).astype(float),
    "right": np.column_stack([[0, 1, 0], [1, 0, 0], [0, 0, -1]]).astype(float),
}
WORLD = Anchor("world")


def down(arm: str, p: np.ndarray, yaw: float = 0.0) -> np.ndarray:
    """Top-down TCP pose (4, 4) at ``p`` (3,), fingers closing across world y rotated by ``yaw``."""
    return make_T(rot_z(yaw) @ _DOWN[arm], p)


def side(arm: str, p: np.ndarray, toward: float, tilt: float = 0.0) -> np.ndarray:
    """Horizontal TCP pose (4, 4) at ``p`` approaching along world yaw ``toward`` (rad),
    fingers closing horizontally; ``tilt`` then rolls the tool about world x by that angle."""
    z = np.array([np.cos(toward), np.sin(toward), 0.0])
    x = np.array([-np.sin(toward), np.cos(toward), 0.0]) * (1 if arm == "left" else -1)
    y = np.cross(z, x)
    return make_T(rot_x(tilt) @ np.column_stack([x, y, z]), p)


def approach_y(scene: Any, arm: str) -> float:
    """+1 or -1: the world-y direction in which ``arm``'s horizontal side pinches approach.

    The scripts approach along +y, from the camera side, which suits arms on the table's
    short edges (the primary platform). An arm whose base stands behind the workspace's far
    edge (the humanoid's torso) approaches along -y instead, from its own side: reaching
    round to the camera side would lay its forearm on the table."""
    ws = scene.workcell.workspace
    base_y = scene.body_pose(scene.workcell.arms[arm].base_body)[1, 3]
    return -1.0 if base_y > ws.center[1] + ws.size[1] / 2 else 1.0


def task_origin(scene: Any) -> np.ndarray:
    """(3,) The point every script's fixed places are given from: the workspace centre on the
    table top (world). It is the world origin on the twin's platforms (primary, humanoid),
    so their scripts are unchanged; on another workcell the places move with its workspace."""
    wc = scene.workcell
    return np.array([wc.workspace.center[0], wc.workspace.center[1], wc.table_height], float)


def at(scene: Any, p: np.ndarray) -> np.ndarray:
    """A script's fixed place ``p`` ((2,) x/y or (3,) x/y/z, relative to :func:`task_origin`)
    in the world frame."""
    p = np.asarray(p, float)
    return task_origin(scene)[: p.size] + p


class Gripper(NamedTuple):
    """An arm's open gripper as the scripts use it, measured from the workcell's model
    (:func:`bidemosyn.robot.regions.finger_boxes`), metres in the TCP frame: ``axis`` the TCP
    axis the fingers close along (0 x, 1 y), ``opening`` between the open fingers' inner faces,
    ``length`` of the fingers along the approach (z), ``tip`` how far the finger tips reach past
    the TCP, ``flange`` the TCP's distance from the arm's last joint and ``hand`` the box
    ``(lo, hi)`` (3,) each round the collision geoms of the hand and its open fingers (the
    bodies below the last arm joint), or None where it has none, and ``closed`` between the
    closed fingers' inner faces (0 where they meet). ``opening`` and ``closed`` are taken
    between the finger geoms that lie wholly on their own finger's side of the gap (a
    finger's base that reaches across behind the other does not pinch)."""

    axis: int
    opening: float
    length: float
    tip: float
    flange: float
    hand: tuple[np.ndarray, np.ndarray] | None = None
    closed: float = 0.0


REFERENCE = Gripper(0, 0.080, 0.081, 0.025, 0.160)
"""The gripper the scripts' figures were written for: the primary's (fingers closing along TCP
x, 80 mm open, tips 25 mm past the TCP at the pad centre, TCP 0.16 m from the flange). The
humanoid's is the same but 75 mm open."""

_GRIPPERS: dict[tuple[str, str], Gripper] = {}


def gripper(scene: Any, arm: str) -> Gripper:
    """``arm``'s measured :class:`Gripper` on the scene's workcell (:func:`workcell_gripper`)."""
    return workcell_gripper(scene.workcell, arm)


def workcell_gripper(workcell: Any, arm: str) -> Gripper:
    """``arm``'s measured :class:`Gripper` on ``workcell`` (cached per workcell file).
    Lengths are rounded to 0.1 mm, so a gripper built like :data:`REFERENCE` gives its
    figures exactly and the scripts' arithmetic (``tip_offset``) stays bit-identical."""
    key = (str(workcell.path), arm)
    if key not in _GRIPPERS:
        import mujoco

        from ...robot.model import RobotModel, collision_geoms, geom_corners, subtree
        from ...robot.regions import finger_boxes

        robot = RobotModel.from_workcell(workcell)
        a = robot.arms[Arm(arm)]
        if len(a.gripper_qpos_adr) < 2:  # nothing to measure: take the reference's shape
            w = float(workcell.arms[arm].gripper_max_opening)
            _GRIPPERS[key] = REFERENCE._replace(opening=round(w, 4))
            return _GRIPPERS[key]
        f = finger_boxes(robot, Arm(arm))
        m, d = robot.model, mujoco.MjData(robot.model)
        d.qpos[: len(robot.qpos0)] = robot.qpos0
        d.qpos[a.qpos_adr] = a.home
        mujoco.mj_kinematics(m, d)
        R, p = d.site_xmat[a.tcp_site].reshape(3, 3), d.site_xpos[a.tcp_site]
        d.qpos[a.gripper_qpos_adr] = a.gripper_open
        mujoco.mj_kinematics(m, d)
        flange = -float(((d.xanchor[int(a.joint_ids[-1])] - p) @ R)[2])
        geoms = collision_geoms(m, subtree(m, int(m.jnt_bodyid[int(a.joint_ids[-1])])))
        pts = np.concatenate([(geom_corners(m, d, g) - p) @ R for g in geoms])
        hand = (pts.min(axis=0), pts.max(axis=0))
        opening, closed, tip = _finger_faces(robot, a, f.axis, f.opening)
        _GRIPPERS[key] = Gripper(f.axis, round(opening, 4), round(f.length, 4), round(float(tip), 4), round(flange, 4),
                                 hand, round(closed, 4))
    return _GRIPPERS[key]


def _geom_points(m: Any, d: Any, g: int) -> np.ndarray:
    """(N, 3) world points that bound geom ``g``: a mesh's own vertices (its bounding box's
    corners reach past a rounded finger tip: 5.6 mm on ALOHA's), else the box corners."""
    from ...robot.model import geom_corners

    if int(m.geom_type[g]) != 7:  # mjGEOM_MESH
        return geom_corners(m, d, g)
    mesh = int(m.geom_dataid[g])
    v = m.mesh_vert[m.mesh_vertadr[mesh]: m.mesh_vertadr[mesh] + m.mesh_vertnum[mesh]]
    return v @ d.geom_xmat[g].reshape(3, 3).T + d.geom_xpos[g]


def _finger_faces(robot: Any, a: Any, axis: int, opening: float) -> tuple[float, float, float]:
    """(open, closed, tip) metres: between the two fingers' inner faces along the closing
    ``axis`` (TCP frame), open at ``a.gripper_open`` and closed at ``a.gripper_closed`` (0
    where the fingers meet), over the geoms that lie on their own finger's side of the
    midplane when open, and how far the open fingers reach past the TCP along its z.
    ``opening`` (the whole fingers' gap) is kept where a finger has no such geom."""
    import mujoco

    from ...robot.model import collision_geoms, subtree

    m, d = robot.model, mujoco.MjData(robot.model)
    adr = set(a.gripper_qpos_adr.tolist())
    joints = [j for j in range(m.njnt) if int(m.jnt_qposadr[j]) in adr][:2]
    geoms = [collision_geoms(m, subtree(m, int(m.jnt_bodyid[j]))) for j in joints]

    reach = []

    def spans(q: np.ndarray) -> list[list[tuple[float, float]]]:
        d.qpos[: len(robot.qpos0)] = robot.qpos0
        d.qpos[a.qpos_adr] = a.home
        d.qpos[a.gripper_qpos_adr] = q
        mujoco.mj_kinematics(m, d)
        R, p = d.site_xmat[a.tcp_site].reshape(3, 3), d.site_xpos[a.tcp_site]
        out = []
        for gs in geoms:
            c = [(_geom_points(m, d, g) - p) @ R for g in gs]
            out.append([(float(v[:, axis].min()), float(v[:, axis].max())) for v in c])
            reach.extend(float(v[:, 2].max()) for v in c)
        return out

    wide = spans(a.gripper_open)
    tip = max(reach)
    if len(wide) < 2 or not all(wide):
        return opening, 0.0, tip
    centre = [np.mean([(lo + hi) / 2 for lo, hi in f]) for f in wide]
    low, high = (0, 1) if centre[0] < centre[1] else (1, 0)
    mid = (centre[0] + centre[1]) / 2
    keep_low = [i for i, (_, hi) in enumerate(wide[low]) if hi <= mid]
    keep_high = [i for i, (lo, _) in enumerate(wide[high]) if lo >= mid]
    if not keep_low or not keep_high:
        return opening, 0.0, tip

    def gap(f: list[list[tuple[float, float]]]) -> float:
        return min(f[high][i][0] for i in keep_high) - max(f[low][i][1] for i in keep_low)

    return gap(wide), max(0.0, gap(spans(a.gripper_closed))), tip


def hand_low(scene: Any, arm: str, T_world_tcp: np.ndarray) -> float:
    """The lowest world z of ``arm``'s hand box (:class:`Gripper`) with its TCP at ``T_world_tcp``
    (a pose in the script's tool frame, before :func:`fit_gripper`); -inf where unmeasured."""
    g = gripper(scene, arm)
    if g.hand is None:
        return -np.inf
    lo, hi = g.hand
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    tools = _tools(scene, arm)
    R = T_world_tcp[:3, :3] @ (tools[0][:3, :3] if tools else np.eye(3))  # either turn: the box is about symmetric
    return float(np.min(corners @ R[2]) + T_world_tcp[2, 3])


_PALMS: dict[tuple[str, str], np.ndarray] = {}
PALM_GRID = 0.005  # m between the points sampled in a geom that is not a mesh


def palm_points(scene: Any, arm: str) -> np.ndarray:
    """(N, 3) points of ``arm``'s hand without its fingers (the collision geoms of the bodies
    below the last arm joint, finger bodies left out), metres in the script's tool frame
    (:func:`fit_gripper`'s turn undone), open at home; a mesh gives points on its convex hull
    (what it collides with), any other geom a ``PALM_GRID`` grid filling its bounding box.
    Empty where the gripper has no two finger joints to tell the fingers by (cached per
    workcell file)."""
    key = (str(scene.workcell.path), arm)
    if key not in _PALMS:
        import mujoco

        from ...robot.model import RobotModel, collision_geoms, subtree

        robot = RobotModel.from_workcell(scene.workcell)
        a = robot.arms[Arm(arm)]
        m, d = robot.model, mujoco.MjData(robot.model)
        if len(a.gripper_qpos_adr) < 2:
            _PALMS[key] = np.zeros((0, 3))
            return _PALMS[key]
        d.qpos[: len(robot.qpos0)] = robot.qpos0
        d.qpos[a.qpos_adr] = a.home
        d.qpos[a.gripper_qpos_adr] = a.gripper_open
        mujoco.mj_kinematics(m, d)
        adr = set(a.gripper_qpos_adr.tolist())
        fingers = {b for j in range(m.njnt) if int(m.jnt_qposadr[j]) in adr for b in subtree(m, int(m.jnt_bodyid[j]))}
        hand = [b for b in subtree(m, int(m.jnt_bodyid[int(a.joint_ids[-1])])) if b not in fingers]
        pts = []
        for g in collision_geoms(m, hand):
            R_g, p_g = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g]
            if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
                i = int(m.geom_dataid[g])
                v = m.mesh_vert[m.mesh_vertadr[i]: m.mesh_vertadr[i] + m.mesh_vertnum[i]]
                pts.append(_hull_surface(v) @ R_g.T + p_g)
            else:  # a grid filling the geom's bounding box
                c, h = m.geom_aabb[g, :3], m.geom_aabb[g, 3:]
                axes = [np.linspace(-hi, hi, int(np.ceil(2 * hi / PALM_GRID)) + 1) for hi in h]
                grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3) + c
                pts.append(grid @ R_g.T + p_g)
        R, p = d.site_xmat[a.tcp_site].reshape(3, 3), d.site_xpos[a.tcp_site]
        local = (np.concatenate(pts) - p) @ R if pts else np.zeros((0, 3))
        tools = _tools(scene, arm)
        _PALMS[key] = local @ tools[0][:3, :3].T if tools else local
    return _PALMS[key]


def _hull_surface(vertices: np.ndarray) -> np.ndarray:
    """(N, 3) points on the faces of the convex hull of ``vertices`` (M, 3) (what a mesh geom
    collides with), at most ``PALM_GRID`` apart along each face's edges."""
    from scipy.spatial import ConvexHull

    v = np.asarray(vertices, float)
    out = [v]
    for a, b, c in v[ConvexHull(v).simplices]:
        n = max(1, int(np.ceil(max(np.linalg.norm(b - a), np.linalg.norm(c - a)) / PALM_GRID)))
        i, j = np.array([(i, j) for i in range(n + 1) for j in range(n + 1 - i)], float).T / n
        out.append(a + np.outer(i, b - a) + np.outer(j, c - a))
    return np.concatenate(out)


def tool_turn(scene: Any, arm: str) -> np.ndarray:
    """(4, 4) One turn about the TCP's z from a script's tool frame to ``arm``'s own (identity
    where they agree): for geometry that looks the same under either turn (the hand's box)."""
    tools = _tools(scene, arm)
    return tools[0] if tools else np.eye(4)


def tip_offset(scene: Any, arm: str) -> float:
    """Metres by which ``arm``'s finger tips reach farther past its TCP than the reference's
    (0.0 on the primary and the humanoid, -15.5 mm on the Panda): add it to a top-down TCP
    height written for the reference so that the tips end up equally far above the table."""
    return gripper(scene, arm).tip - REFERENCE.tip


def _tools(scene: Any, arm: str) -> tuple[np.ndarray, ...]:
    """The (4, 4) turns about the TCP's z from a script's tool frame (fingers closing along x)
    to ``arm``'s own: none when they agree, else the two that bring its closing axis onto x."""
    axis = gripper(scene, arm).axis
    if axis == 0:
        return ()
    if axis == 1:
        return make_T(rot_z(np.pi / 2)), make_T(rot_z(-np.pi / 2))
    raise ValueError(f"{arm} arm: its fingers close along the TCP's approach axis (z); no script can use it")


def fit_gripper(scene: Any, script: Script) -> Script:
    """``script`` (written for fingers closing along the TCP's x) for the scene's grippers: each
    arm's poses are turned about their own z so that its fingers close along the script's x,
    by +90 or -90 deg, whichever puts the arm's first scripted pose nearer its TCP now (the
    wrist roll nearest home, as :func:`down` picks). A pose equal to the arm's TCP now (a
    script's "stay at home") is the arm's own already and is kept. Unchanged (the same
    object) where every gripper closes along x (the twin's platforms)."""
    here = {a: scene.tcp_pose(a) for a in ("left", "right")}
    tools: dict[str, np.ndarray | None] = {}
    for a in here:
        cands = _tools(scene, a)
        moved = [k.arm(a).T_world_tcp for k in script.keyposes if not np.array_equal(k.arm(a).T_world_tcp, here[a])]
        tools[a] = None if not cands or not moved else \
            min(cands, key=lambda C: rotation_angle(here[a][:3, :3].T @ (moved[0] @ C)[:3, :3]))
    if all(t is None for t in tools.values()):
        return script

    def fit(a: str, st: ArmState) -> ArmState:
        if tools[a] is None or np.array_equal(st.T_world_tcp, here[a]):
            return st
        return ArmState(st.T_world_tcp @ tools[a], st.gripper, st.joints)

    return Script([Keypose(k.t, fit("left", k.left), fit("right", k.right)) for k in script.keyposes], script.anchors)


def kp(t: float, left: np.ndarray, lg: int, right: np.ndarray, rg: int) -> Keypose:
    return Keypose(float(t), ArmState(left, int(lg)), ArmState(right, int(rg)))


def lifted(T: np.ndarray, dz: float) -> np.ndarray:
    """``T`` moved up by ``dz`` metres in the world frame."""
    out = T.copy()
    out[2, 3] += dz
    return out


def backed(T: np.ndarray, d: float) -> np.ndarray:
    """``T`` moved ``d`` metres back along its own approach axis (TCP z)."""
    out = T.copy()
    out[:3, 3] -= d * T[:3, 2]
    return out


def shifted(T: np.ndarray, d: np.ndarray) -> np.ndarray:
    out = T.copy()
    out[:3, 3] += np.asarray(d, float)
    return out


__all__ = ["REFERENCE", "WORLD", "Gripper", "fit_gripper", "gripper", "workcell_gripper", "hand_low", "palm_points", "tool_turn", "tip_offset", "approach_y", "at", "task_origin", "backed", "down", "side", "kp", "lifted", "shifted", "rot_x", "rot_y", "rot_z"]
