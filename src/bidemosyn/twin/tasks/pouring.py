"""pouring: the left arm lifts an open bottle (3/4 full of liquid particles) and tilts it
about 105 deg over a mug that the right arm has brought by its handle to the pour point
(appendix A).

Physics: the liquid is ``N`` frictionless spheres of radius ``DROP_R`` (bit-1 collisions:
they touch the containers and each other, never the robot or the table).
Success: at least half of the particles are inside the mug (within its inner radius,
between its floor and rim).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...demo import Arm
from ...geometry import T_inv, axis_angle_to_R, make_T, rot_y, rot_z, transform_points
from ...robot.primitives import HANDLE_WIDTH
from ..grid import Grid
from ..objects import Bottle, Mug, add_particles, bottle_fill, get_instance
from ..scene_model import ObjectPlacement, Scene, resting_pose
from ..shapes import in_bore
from .base import Anchor, Script, Task, TaskObject
from .object_fit import fitted_instances
from .poses import WORLD, approach_y, at, backed, down, fit_gripper, hand_low, kp, lifted, side, tip_offset, tool_turn

DROP_R = 0.0075
FILL = 0.75
MAX_DROPS = 40
MUG_TARGET = np.array([0.07, 0.0])      # cup axis at the pour point (world x, y)
MUG_LIFT, MUG_HOVER = 0.015, 0.012
POUR_DEG = 105.0
MOUTH_ABOVE_RIM = 0.035
BOTTLE_GRASP_Z = 0.07  # m above the table, for a bottle at its catalogue size (scaled with a fitted one)
GRASP_BELOW_TOP = 0.03  # m: a pinch raised to keep the hand off the table stays this far below the bottle's top
SUCCESS_FRACTION = 0.5
UPRIGHT_BACK, UPRIGHT_UP = 0.10, 0.05  # the bottle waits this far left of / above its pour pose
HAND_CLEAR = 0.02  # the pouring hand's lowest point stays this far above the table (the primary's: 22 mm)
POUR_FROM = 7      # the keyposes from here on pour (the mug hovers, the bottle tilts)
FIRST_LIFT = (0.12, 0.10)  # m: each arm's first keypose stands this far above its grasp (left, right)
FIRST_LIFT_STEP, FIRST_LIFT_MAX = 0.005, 0.15  # m: how a first keypose is raised to keep its move clear
FIRST_MOVE_SAMPLES = 20  # joint-space samples of the move from home to the first keypose
FIRST_PITCHES_DEG = (15.0, 30.0, 45.0)  # deg a horizontal first keypose may point down where no lift clears every cell
FIRST_PITCH_LIFT_EVERY = 2  # the lifts tried with each pitch: every second of first_move_lift's (10 mm apart)
SECOND_PITCH_SHARE = 0.5  # the second keypose points down by this share of the first's pitch: the hand turns level in two equal steps
PINCH_YAWS_DEG = (0.0, 45.0)  # deg from the arm's own side (+x for the left arm): the other approaches tried, in order
POUR_SHIFT_STEP, POUR_SHIFT_MAX = 0.01, 0.12  # m: how the pour point moves toward the left arm where that arm cannot reach the pour


def bottle_grasp(p_axis: np.ndarray, along_y: float = 1.0, toward: float | None = None) -> np.ndarray:
    """Left TCP pose (4, 4): a horizontal pinch approaching along ``along_y`` * y (+y: from the
    camera side; see :func:`~.poses.approach_y`), so that pouring is a roll about the approach
    axis and the wrist stays clear of the mug; or along world yaw ``toward`` (rad) where given
    (:func:`pinch_toward`)."""
    return side("left", p_axis, along_y * np.pi / 2 if toward is None else toward)


def grasp_height(scene: Scene, height: float, scale: float) -> float:
    """Metres above the table of the pinch of a bottle ``height`` m tall: ``BOTTLE_GRASP_Z``
    (scaled by ``scale`` with a fitted bottle), raised where the left hand's box
    (:func:`~.poses.hand_low`; horizontal, so the same at any approach yaw) would come within
    ``HAND_CLEAR`` of the table (Baxter's hand reaches 0.06 m below its TCP), at most to
    ``GRASP_BELOW_TOP`` below the bottle's top."""
    z0 = scene.workcell.table_height
    z = BOTTLE_GRASP_Z * scale
    low = hand_low(scene, "left", side("left", np.array([0.0, 0.0, z0 + z]), np.pi / 2))
    if low >= z0 + HAND_CLEAR:
        return z
    return float(max(z, min(z + z0 + HAND_CLEAR - low, height - GRASP_BELOW_TOP)))


def pour_tilt(toward: float | None, deg: float) -> np.ndarray:
    """(3, 3) The bottle's tilt by ``deg`` about the horizontal approach axis of its pinch
    (world yaw ``toward``; None: the side pinch along y, a tilt about world y), the sense that
    takes the mouth toward +x, the mug's side: pouring stays a roll of the wrist about the
    approach, whichever way the hand came."""
    if toward is None:
        return rot_y(np.deg2rad(deg))
    phi = toward - np.pi / 2  # world y turned onto the approach axis
    sense = 1.0 if np.sin(toward) >= 0 else -1.0
    return rot_z(phi) @ rot_y(sense * np.deg2rad(deg)) @ rot_z(-phi)


def _toward_left(scene: Scene) -> float:
    """+1 or -1: the world-x direction from the workspace centre toward the left arm's base."""
    base_x = scene.body_pose(scene.workcell.arms["left"].base_body)[0, 3]
    return 1.0 if base_x > scene.workcell.workspace.center[0] else -1.0


def pour_reached(scene: Scene, script: Script) -> int:
    """How many of the carry and pour keyposes of ``script`` (in the arms' own tool frames)
    the arms reach clear of themselves and the table, their grippers closed: the left arm's
    from the lifted bottle (keypose ``POUR_FROM`` - 2) on, each solved nearest the one before
    (the first nearest home), and the right arm's hovering mug (nearest home)."""
    from ...robot.collision import CollisionWorld

    solver = _ik_solver(scene)
    world = CollisionWorld(solver.robot)
    world.set_gripper(Arm.LEFT, 1.0)
    world.set_gripper(Arm.RIGHT, 1.0)
    n, q = 0, scene.joints("left")
    for k in script.keyposes[POUR_FROM - 2:]:
        res = solver.solve(Arm.LEFT, k.left.T_world_tcp, q, is_free=lambda q_: world.is_free({Arm.LEFT: q_}))
        if not res.success:
            continue
        n, q = n + 1, np.asarray(res.q, float)
    res = solver.solve(Arm.RIGHT, script.keyposes[POUR_FROM].right.T_world_tcp, scene.joints("right"),
                       is_free=lambda q_: world.is_free({Arm.RIGHT: q_}))
    return n + bool(res.success)


def pour_shift(scene: Scene, task: "Pouring", script: Script) -> float:
    """Metres (0, or a multiple of ``POUR_SHIFT_STEP`` up to ``POUR_SHIFT_MAX``) by which the
    pour point (``MUG_TARGET``, where the mug hovers and the bottle tilts) moves toward the
    left arm's base so that both arms reach the carry and the pour (:func:`pour_reached`):
    0 where ``script`` reaches them all; else the smallest shift that does, or the one that
    reaches the most. The bottle's horizontal pinch puts the left wrist ``Gripper.flange``
    behind the TCP, across the arm's reach: a small arm (a UR3, 0.5 m reach, TCP 0.24 m from
    its last joint) reaches the pinch only up to 0.39 m from its base, short of the
    reference's pour point."""
    total = len(script.keyposes) - (POUR_FROM - 2) + 1
    best = (pour_reached(scene, script), 0.0)
    if best[0] == total:
        return 0.0
    for shift in np.arange(POUR_SHIFT_STEP, POUR_SHIFT_MAX + 1e-9, POUR_SHIFT_STEP):
        n = pour_reached(scene, task._fitted(scene, (0.0, 0.0), 0.0, float(shift)))
        best = max(best, (n, -float(shift)))
        if n == total:
            break
    return abs(best[1])


_TOWARDS: dict[tuple[str, float], float | None] = {}


class WorkcellView:
    """What the pose helpers read of a scene (``workcell``, ``body_pose``, ``joints``), from the
    workcell alone with the arms at home: for what a task decides per workcell before a scene
    is built (:meth:`Pouring.placement_yaw`, :func:`pinch_toward`)."""

    def __init__(self, workcell: Any):
        import mujoco

        self.workcell = workcell
        self.robot = _ik_solver(self).robot
        m = self.robot.model
        self._data = mujoco.MjData(m)
        self._data.qpos[: len(self.robot.qpos0)] = self.robot.qpos0
        for a in (Arm.LEFT, Arm.RIGHT):
            self._data.qpos[self.robot.arms[a].qpos_adr] = self.robot.home(a)
        mujoco.mj_kinematics(m, self._data)

    def body_pose(self, name: str) -> np.ndarray:
        """T_world_body (4, 4) of body ``name`` with the arms at home."""
        b = self.robot.model.body(name).id
        return make_T(self._data.xmat[b].reshape(3, 3), self._data.xpos[b])

    def joints(self, arm: str) -> np.ndarray:
        """``arm``'s home joints (n,)."""
        return np.asarray(self.robot.home(Arm(arm)), float)


_VIEWS: dict[str, WorkcellView] = {}


def workcell_view(workcell: Any) -> WorkcellView:
    """The :class:`WorkcellView` of ``workcell`` (cached per workcell file)."""
    key = str(workcell.path)
    if key not in _VIEWS:
        _VIEWS[key] = WorkcellView(workcell)
    return _VIEWS[key]


def pinch_toward(scene: Scene, task: Task, z_grasp: float) -> float | None:
    """World yaw (rad) of the bottle pinch's approach, ``z_grasp`` m above the table, or None
    for the side pinch of :func:`~.poses.approach_y` (along +y or -y): None where the left arm
    reaches that pinch of a bottle at its demo placement without collision (IK nearest home,
    the robot against itself and the table); else, of the approaches turned by ``PINCH_YAWS_DEG``
    toward the arm's own side of the table (where the torso of an arm mounted close behind
    the workspace leaves no room for the forearm: Baxter's), the first that reaches the most
    cell centres of the bottle's side of the grid, the side pinch kept where none reaches
    more. Cached per workcell file and height."""
    key = (str(scene.workcell.path), round(float(z_grasp), 6))
    if key in _TOWARDS:
        return _TOWARDS[key]
    from ...robot.collision import CollisionWorld

    view = workcell_view(scene.workcell)  # the same answer for the demo scene and the sampler
    solver = _ik_solver(view)
    world = CollisionWorld(solver.robot)
    world.set_gripper(Arm.LEFT, 0.0)
    home, turn = view.joints("left"), tool_turn(view, "left")
    z = view.workcell.table_height + z_grasp
    along = approach_y(view, "left")
    yaws = [along * np.pi / 2] + [along * np.deg2rad(d) for d in PINCH_YAWS_DEG]

    def reached(toward: float, cells: np.ndarray) -> int:
        n = 0
        for c in cells:
            res = solver.solve(Arm.LEFT, bottle_grasp([c[0], c[1], z], toward=toward) @ turn, home,
                               is_free=lambda q: world.is_free({Arm.LEFT: q}))
            n += bool(res.success)
        return n

    demo = task.object("bottle").demo
    if reached(yaws[0], at(view, [demo.x, demo.y])[None]):
        _TOWARDS[key] = None
        return None
    cells = task.grid.centres(view.workcell.workspace, task.object("bottle").side)
    best = max((reached(toward, cells), -i) for i, toward in enumerate(yaws))
    _TOWARDS[key] = float(yaws[-best[1]]) if best[1] else None
    return _TOWARDS[key]


def handle_grasp_point(m: Mug) -> np.ndarray:
    """Centre (3,) of the handle's vertical bar, upper part, in the mug's object frame."""
    return np.array([m.size[0] / 2 - 0.005, 0.0, m.height / 2 - 0.014])


def particles_in_mug(scene: Scene) -> int:
    """How many liquid particles are inside the mug now: within its bore's polygon (a square
    mug's corners count; for the 16-sided round mug the same as its inscribed circle, as a
    particle's centre stays a drop's radius off the walls) between its bottom and rim."""
    m = scene.instance("mug")
    p_world = scene.data.xpos[scene.particles]
    p = transform_points(T_inv(scene.object_pose("mug")), p_world)
    inside = in_bore(p[:, :2] - [m.axis_x, 0.0], m.sides, m.inner_r) & (p[:, 2] > -m.height / 2 + m.wall) & (p[:, 2] < m.height / 2 + 0.005)
    return int(np.count_nonzero(inside))


class Pouring(Task):
    name = "pouring"
    objects = (
        TaskObject("bottle", "bottle", "bottle", Arm.LEFT, "axial", "upright", "bottle_round",
                   ("bottle_round", "bottle_square"), ("bottle_octo",), "left", ObjectPlacement(-0.17, 0.03, 0.0)),
        TaskObject("mug", "mug", "mug", Arm.RIGHT, "none", "upright", "mug_round",
                   ("mug_round", "mug_octo"), ("mug_square",), "right", ObjectPlacement(0.19, 0.03, 0.0)),
    )
    grid = Grid(rows=6, cols=3, split=True)
    success_rule = f"at least {SUCCESS_FRACTION:.0%} of the liquid particles inside the mug"

    def add_extras(self, spec, workcell, handles, places):
        b = handles["bottle"].instance
        if not isinstance(b, Bottle):
            raise TypeError(f"pouring needs an open bottle, got a {b.category}")
        T_b = resting_pose(workcell, b, places["bottle"])
        return add_particles(spec, transform_points(T_b, bottle_fill(b, DROP_R, FILL, MAX_DROPS)), DROP_R)

    def script(self, scene: Scene) -> Script:
        """The demo; where the left hand's box (:func:`~.poses.hand_low`), rolled with the
        bottle, would come within ``HAND_CLEAR`` of the table (the Panda's hand is 0.21 m
        wide along its closing axis), the mug hovers and the bottle pours higher by the
        shortfall. The twin's grippers keep ``MUG_HOVER``. Where an arm's straight joint
        move from home to its first keypose would sweep it through the table or its own
        object standing in a cell of its side (:func:`first_move_lift`; a low home turning
        the hand from pointing down to the side pinch), that keypose stands higher; where
        the left arm waiting upright or tilted 60 deg would touch the hovering mug
        (:class:`ArmClearance`; a hand wide along its closing axis), those poses rise."""
        script = self._fitted(scene, (0.0, 0.0))
        shift = pour_shift(scene, self, script)
        if shift:
            script = self._fitted(scene, (0.0, 0.0), 0.0, shift)
        lift = tuple(first_move_lift(scene, self, script, arm) for arm in ("left", "right"))
        pitch, lift_left = first_move_pitch(scene, self, script, "left", lift[0])
        lift = (lift_left, lift[1])
        return self._fitted(scene, lift, pitch, shift) if any(lift) or pitch else script

    def _fitted(self, scene: Scene, lift: tuple[float, float], pitch: float = 0.0, shift: float = 0.0) -> Script:
        script = self._script(scene, MUG_HOVER, lift, pitch, shift)
        low = min(hand_low(scene, "left", k.left.T_world_tcp) for k in script.keyposes[POUR_FROM:])
        if low < scene.workcell.table_height + HAND_CLEAR:
            script = self._script(scene, MUG_HOVER + scene.workcell.table_height + HAND_CLEAR - low, lift, pitch, shift)
        return fit_gripper(scene, script)

    def _script(self, scene: Scene, hover: float, lift: tuple[float, float] = (0.0, 0.0), pitch: float = 0.0,
                shift: float = 0.0) -> Script:
        mug_target = at(scene, MUG_TARGET)  # relative to the workspace centre on the table
        if shift:  # toward the left arm (:func:`pour_shift`)
            mug_target = mug_target + [_toward_left(scene) * shift, 0.0]
        T_b, T_m = scene.object_pose("bottle"), scene.object_pose("mug")
        b, m = scene.instance("bottle"), scene.instance("mug")
        scale = b.height / get_instance(scene.instances["bottle"]).height  # 1.0 unless fitted to the gripper
        z0 = scene.workcell.table_height
        # left: pinch the bottle, lift, carry over the pour point upright, tilt, pour, untilt
        z_grasp = grasp_height(scene, b.height, scale)
        toward = pinch_toward(scene, self, z_grasp)
        gl = bottle_grasp([T_b[0, 3], T_b[1, 3], z0 + z_grasp], approach_y(scene, "left"), toward)
        in_hand = T_inv(T_b) @ gl
        rim_z = z0 + hover + m.height
        mouth = np.array([mug_target[0] - 0.005, mug_target[1], rim_z + MOUTH_ABOVE_RIM])

        def bottle_at(tilt_deg: float) -> np.ndarray:
            R = pour_tilt(toward, tilt_deg) @ T_b[:3, :3]
            return make_T(R, mouth - R @ np.array([0, 0, b.height / 2]))

        upright = bottle_at(0.0)  # waiting beside the mug, clear of its rim, before tilting
        upright[2, 3] += UPRIGHT_UP
        upright[0, 3] -= UPRIGHT_BACK
        tcp = lambda B: B @ in_hand  # noqa: E731
        # right: pinch the handle from above, lift, bring the cup axis to the pour point, hover
        p_handle = transform_points(T_m, handle_grasp_point(m))
        if tip_offset(scene, "right"):  # shorter fingers reach as deep down the handle as the reference's
            p_handle = p_handle + [0.0, 0.0, tip_offset(scene, "right")]
        gr = down("right", p_handle, 0.0)
        M_goal = make_T(T_m[:3, :3], [mug_target[0] - m.axis_x, mug_target[1], z0 + hover + m.height / 2])
        mug_hover = M_goal @ T_inv(T_m) @ gr
        mug_clear = ArmClearance(scene, "left", "mug", M_goal, np.asarray(m.size, float) / 2, gripper=1.0)

        def clear(B: np.ndarray) -> np.ndarray:  # B raised until the left arm clears the hovering mug's box
            return lifted(B, mug_clear.lift(tcp(B)))

        ob, om = Anchor("object", "bottle"), Anchor("object", "mug")
        keyposes = [
            kp(0.0, pitched(lifted(backed(gl, 0.07), FIRST_LIFT[0] + lift[0]), pitch), 0, lifted(gr, FIRST_LIFT[1] + lift[1]), 0),
            kp(1.5, pitched(lifted(backed(gl, 0.08), 0.02), SECOND_PITCH_SHARE * pitch), 0, lifted(gr, 0.06), 0),
            kp(2.0, backed(gl, 0.035), 0, lifted(gr, 0.03), 0),
            kp(2.5, gl, 0, gr, 0),
            kp(3.5, gl, 1, gr, 1),
            kp(4.5, lifted(gl, 0.10), 1, lifted(gr, MUG_LIFT), 1),
            kp(6.0, lifted(gl, 0.10), 1, lifted(mug_hover, MUG_LIFT), 1),  # the mug goes first
            kp(7.5, tcp(clear(upright)), 1, mug_hover, 1),
            kp(9.0, tcp(clear(bottle_at(60.0))), 1, mug_hover, 1),
            kp(10.5, tcp(bottle_at(POUR_DEG)), 1, mug_hover, 1),
            kp(12.5, tcp(bottle_at(POUR_DEG)), 1, mug_hover, 1),
            kp(14.5, tcp(lifted(bottle_at(60.0), 0.06)), 1, mug_hover, 1),
        ]
        pour = lambda deg: Anchor("mouth", f"{deg}")  # noqa: E731
        anchors = [(ob, om)] * 6 + [(ob, WORLD)] + [(pour(d), WORLD) for d in (0, 60, POUR_DEG, POUR_DEG, 60)]
        return Script(keyposes, anchors)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind != "mouth":
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        # The left arm carries the bottle to the demo's world pose tilted by anchor.name deg;
        # shift it so that this instance's mouth (not its centre) takes the demo mouth's place.
        bD, bC = fitted_instances(self, scene.workcell, demo_instances)["bottle"], scene.instance("bottle")
        z_grasp = grasp_height(scene, bD.height, bD.height / get_instance(demo_instances["bottle"]).height)
        R = pour_tilt(pinch_toward(scene, self, z_grasp), float(anchor.name)) @ demo_gt["bottle"][:3, :3]
        return make_T(p=R @ np.array([0.0, 0.0, (bD.height - bC.height) / 2]))

    def placement_yaw(self, workcell, name):
        """The bottle's pinch turn on ``workcell`` (:func:`pinch_toward`; 0 for the side pinch
        along y): the bottle stands turned by it, in the demo and in every sampled scene, so
        that a square bottle meets the turned pinch face on (Baxter's 45-deg approach would
        close across its diagonal). The mug keeps its placement."""
        if name != "bottle":
            return 0.0
        view, names = workcell_view(workcell), self.default_instances()
        b = fitted_instances(self, workcell, names)["bottle"]
        toward = pinch_toward(view, self, grasp_height(view, b.height, b.height / get_instance(names["bottle"]).height))
        return 0.0 if toward is None else float(toward - approach_y(view, "left") * np.pi / 2)

    def grasps(self, instances):
        """The bottle's and the handle bar's grasps, and the handle's block as the validator
        perceives the mug (:data:`~bidemosyn.robot.primitives.HANDLE_WIDTH` of the cup's
        radius on each side of the handle, the full height): the right hand's open fingers
        pass down round it to the bar, so it must fit between them as an object they close
        on does (Baxter's right fingers, 48.2 mm open, fit a 43.2 mm block)."""
        m = instances["mug"]
        return super().grasps(instances) + [("mug", Arm.RIGHT.value, HANDLE_WIDTH * float(m.size[1]))]

    def check_success(self, scene: Scene) -> bool:
        n = len(scene.particles)
        return n > 0 and particles_in_mug(scene) >= SUCCESS_FRACTION * n


_SOLVERS: dict[str, Any] = {}


def _ik_solver(scene: Scene) -> Any:
    """The robot package's IK solver of the scene's workcell (the executor's), cached per
    workcell file."""
    key = str(scene.workcell.path)
    if key not in _SOLVERS:
        from ...robot.ik import IKSolver
        from ...robot.model import RobotModel

        _SOLVERS[key] = IKSolver(RobotModel.from_workcell(scene.workcell))
    return _SOLVERS[key]


class FirstMoveCheck:
    """The cells of ``arm``'s object side where a first keypose of ``script`` is blocked: with
    the object (a box of the instance's size) and the keyposes moved together (Eq. 11) onto
    every cell centre of the object's side of the grid, the keypose has no IK solution
    nearest home (as the executor solves it), or the straight joint-space move from home to
    it (what a position-controlled arm does; a dataset's validated path starts at that
    keypose) touches the table or the box; with ``then_next``, also where the next keypose
    (IK nearest the first) cannot be reached, or the straight move on to it touches them."""

    def __init__(self, scene: Scene, task: Task, script: Script, arm: str):
        from ...robot.collision import CollisionWorld
        from ...robot.obstacles import Obstacle

        obj = next(o for o in task.objects if o.arm.value == arm)
        self.arm, self.name = Arm(arm), obj.name
        self.half = np.asarray(scene.instance(obj.name).size, float) / 2
        self.T_obj = scene.object_pose(obj.name)
        self.solver = _ik_solver(scene)
        self.world = CollisionWorld(self.solver.robot, [Obstacle.box(obj.name, self.T_obj, self.half)])
        self.world.set_gripper(self.arm, 0.0)
        self.home = scene.joints(arm)
        self.T_next = script.keyposes[1].arm(arm).T_world_tcp
        self.shifts = [np.array([c[0] - self.T_obj[0, 3], c[1] - self.T_obj[1, 3], 0.0])
                       for c in task.grid.centres(scene.workcell.workspace, obj.side)]
        self.samples = np.linspace(0.0, 1.0, FIRST_MOVE_SAMPLES + 1)[1:]

    def _hits(self, q0: np.ndarray, q1: np.ndarray) -> bool:
        return any(any(self.name in pair or "table" in pair for pair in self.world.check({self.arm: q0 + s * (q1 - q0)}).pairs)
                   for s in self.samples)

    def blocked(self, T_first: np.ndarray, lift: float, then_next: bool = False) -> int:
        """How many cells block ``T_first`` (4, 4) raised by ``lift`` m."""
        n = 0
        for d in self.shifts:
            self.world.set_box(self.name, make_T(self.T_obj[:3, :3], self.T_obj[:3, 3] + d), self.half)
            res = self.solver.solve(self.arm, make_T(T_first[:3, :3], T_first[:3, 3] + d + [0.0, 0.0, lift]), self.home)
            q = np.asarray(res.q, float)
            if not res.success or self._hits(self.home, q):
                n += 1
            elif then_next:
                nxt = self.solver.solve(self.arm, make_T(self.T_next[:3, :3], self.T_next[:3, 3] + d), q)
                n += not nxt.success or self._hits(q, np.asarray(nxt.q, float))
        return n


def _lifts() -> np.ndarray:
    """The lifts (m) after 0 that a first keypose is tried at: every ``FIRST_LIFT_STEP`` up to ``FIRST_LIFT_MAX``."""
    return np.arange(FIRST_LIFT_STEP, FIRST_LIFT_MAX + 1e-9, FIRST_LIFT_STEP)


def first_move_lift(scene: Scene, task: Task, script: Script, arm: str) -> float:
    """Metres (0, or a multiple of ``FIRST_LIFT_STEP`` up to ``FIRST_LIFT_MAX``) by which
    ``arm``'s first keypose of ``script`` must rise so that it is blocked in no cell of its
    object's side (:class:`FirstMoveCheck`): the lowest lift that clears every cell, else the
    lowest that clears the most; 0 where the move is clear already."""
    check = FirstMoveCheck(scene, task, script, arm)
    T_first = script.keyposes[0].arm(arm).T_world_tcp
    best = (check.blocked(T_first, 0.0), 0.0)
    for lift in _lifts():
        if best[0] == 0:
            break
        best = min(best, (check.blocked(T_first, float(lift)), float(lift)))
    return best[1]


def pitched(T_world_tcp: np.ndarray, deg: float) -> np.ndarray:
    """``T_world_tcp`` (4, 4) with a horizontal approach (TCP z) turned ``deg`` down toward the
    table, about the horizontal axis across it, at the same TCP point; ``T_world_tcp`` itself
    at 0 deg or where its approach is not horizontal."""
    z = T_world_tcp[:3, 2]
    across = np.cross(z, [0.0, 0.0, 1.0])
    if not deg or abs(z[2]) > 1e-6 or np.linalg.norm(across) < 1e-9:
        return T_world_tcp
    R = axis_angle_to_R(-np.deg2rad(deg) * across / np.linalg.norm(across))
    return make_T(R @ T_world_tcp[:3, :3], T_world_tcp[:3, 3])


def first_move_pitch(scene: Scene, task: Task, script: Script, arm: str, lift: float) -> tuple[float, float]:
    """(deg, m): how far ``arm``'s first keypose of ``script``, a horizontal approach raised by
    ``lift`` (:func:`first_move_lift`), points down (:func:`pitched`) and how far it is
    raised instead, so that it is blocked, together with the move on to the next keypose
    (:class:`FirstMoveCheck` ``then_next``), in the fewest cells. A 6-joint arm's wrist reaches
    a horizontal approach only low near its base, and the move from a home above the object
    down to a low pose sweeps the open fingers through it (ALOHA: the horizontal first
    keypose is blocked in 9 of 18 cells at its best lift, pointing 45 deg down in 3):
    of ``FIRST_PITCHES_DEG`` and every ``FIRST_PITCH_LIFT_EVERY``-th lift of :func:`first_move_lift`'s, the pair that blocks
    the fewest cells replaces (0, ``lift``) where it blocks fewer; (0, ``lift``) where that
    is blocked nowhere or the approach is not horizontal."""
    T_first = script.keyposes[0].arm(arm).T_world_tcp
    if pitched(T_first, 1.0) is T_first:
        return 0.0, lift
    check = FirstMoveCheck(scene, task, script, arm)
    best = (check.blocked(T_first, lift, then_next=True), 0.0, lift)
    for deg in FIRST_PITCHES_DEG:
        if best[0] == 0:
            break
        T = pitched(T_first, deg)
        for dz in [0.0, *_lifts()[FIRST_PITCH_LIFT_EVERY - 1::FIRST_PITCH_LIFT_EVERY]]:
            best = min(best, (check.blocked(T, float(dz), then_next=True), deg, float(dz)))
            if best[0] == 0:
                break
    return best[1], best[2]


class ArmClearance:
    """Whether ``arm``, at the IK solution (nearest home) of a TCP pose, touches a box of half
    extents ``half`` (3,) at ``T_world_box`` (a task object where a script puts it), its
    gripper open (0.0) or closed (1.0); and how far a pose must rise to keep clear of it."""

    def __init__(self, scene: Scene, arm: str, name: str, T_world_box: np.ndarray, half: np.ndarray,
                 gripper: float = 0.0):
        from ...robot.collision import CollisionWorld
        from ...robot.obstacles import Obstacle

        self.arm, self.name, self.home = Arm(arm), name, scene.joints(arm)
        self.solver = _ik_solver(scene)
        self.world = CollisionWorld(self.solver.robot, [Obstacle.box(name, T_world_box, half)])
        self.world.set_gripper(self.arm, gripper)
        self.turn = tool_turn(scene, arm)

    def touches(self, T_world_tcp: np.ndarray) -> bool:
        """``T_world_tcp`` in the script's tool frame (before :func:`~.poses.fit_gripper`)."""
        res = self.solver.solve(self.arm, T_world_tcp @ self.turn, self.home)
        return bool(res.success) and any(self.name in pair for pair in self.world.check({self.arm: np.asarray(res.q)}).pairs)

    def lift(self, T_world_tcp: np.ndarray) -> float:
        """Metres (0, or a multiple of ``FIRST_LIFT_STEP`` up to ``FIRST_LIFT_MAX``) by which
        ``T_world_tcp`` must rise so that the arm keeps clear of the box; 0 where no lift does."""
        for lift in np.arange(0.0, FIRST_LIFT_MAX + 1e-9, FIRST_LIFT_STEP):
            if not self.touches(lifted(T_world_tcp, float(lift))):
                return float(lift)
        return 0.0
