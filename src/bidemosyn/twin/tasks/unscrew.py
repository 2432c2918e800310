"""unscrew: the left arm grasps an upright capped bottle and holds it; the right arm grasps
the cap and twists it counter-clockwise in fixed 120 deg turns until it comes off (appendix A).

The right arm cannot reach the whole table, so the left arm first carries the bottle to a
hold point near the centre and keeps it 2 cm above the table. The left grasp is a side
pinch approaching 30 deg off the arm's axis and pitched 50 deg down, which every cell of the
grid can reach.

Fitted to the workcell's arms (each a no-op on the gripper and arms the figures were
written for, :data:`~.poses.REFERENCE`): finger tips that reach less far past the TCP go
deeper (:func:`~.poses.tip_offset`); a hand whose palm would touch the bottle at that pitch
grasps flatter (:func:`grasp_pitch`) and high enough for its hand to clear the table; and
the hold point is the nearest to ``HOLD_XY`` at which both arms reach every keypose of the
hand-off and every move between them stays clear of the other arm, the arm itself and the
table (:func:`hold_point`); the right arm waits on the workspace's edge while the left one
grasps and carries (:func:`waiting_pose`).

Physics: :mod:`bidemosyn.twin.thread` (one counter-clockwise turn of 4 mm pitch).
Success: the thread has run out after the required turns (within 5 deg) and the cap is at
least ``LIFT_OFF`` away from its seat, above the neck.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ...demo import Arm, ArmState, Keypose
from ...geometry import T_inv, make_T, rot_x, rot_z, transform_points
from ..grid import Grid
from ..objects import CAP_GAP, CappedBottle
from ..scene_model import ObjectPlacement, Scene
from ..shapes import prism_width
from ..thread import engaged, turns
from .base import Anchor, Script, Task, TaskObject
from .object_fit import arm_grasp_range, fitted_instances
from .pouring import first_move_lift
from .poses import WORLD, at, backed, down, fit_gripper, gripper, hand_low, kp, lifted, palm_points, side, tip_offset
from .unscrew_carry import HELD, held_anchor, turned_carry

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
PITCH_STEP_DEG = 10.0    # flatter left grasps tried in these steps, down to horizontal
PALM_CLEARANCE = 0.002   # m between the left hand without its fingers and the bottle's body
HAND_TABLE_CLEARANCE = 0.01  # m between the left hand's box and the table at the grasp
HOLD_STEP, HOLD_RANGE = 0.02, 0.16  # m: the hold points tried round HOLD_XY (grid step, half width)
FIRST_HOLD_KEYPOSE = 6   # the keyposes from the carry on: the bottle at the hold point
SEGMENT_SAMPLES = 4      # joint-space points checked inside each hand-off move (the executor's straight lines)
WAIT_STEP, WAIT_BEYOND = 0.02, 0.10  # m: waiting points tried past the workspace edge (step, farthest)
WAIT_RISES = (0.0, 0.05, 0.10)  # m: heights above home at which the waiting points are tried
SAME_BRANCH_RAD = 0.5    # rad: arrival configurations closer than this in every joint count as one branch
APPROACH_LIFT = 0.03     # m: the approach's first keypose above the line of the grasp's approach
APPROACH_LIFT_STEP = 0.005  # m: lower approaches tried in these steps where the fingers' margin is narrow
APPROACH_KEYPOSE = 2     # the keypose the approach reaches beside the bottle (backed 3 cm from the grasp)


def approach_drift(scene: Scene, script: Script, k: int, T_world_bottle: np.ndarray) -> float:
    """Metres the left TCP strays, across the pinch (the fingers' closing axis), from the
    vertical plane through the bottle's axis along the approach on the executor's straight
    joint move into keypose ``k`` of ``script`` (:func:`~.unscrew_carry.executor_goals`); inf
    where a keypose is out of reach."""
    from ...robot.path import check_resolution, interpolate
    from ..executor import ik_solver
    from .unscrew_carry import executor_goals

    goals = executor_goals(scene, script.keyposes, k + 1)
    if goals is None:
        return float("inf")
    robot = ik_solver(scene).robot
    across = script.keyposes[k].left.T_world_tcp[:3, gripper(scene, "left").axis]  # the closing axis
    c = T_world_bottle[:3, 3]
    return max(abs(float((robot.fk(Arm.LEFT, q)[:3, 3] - c)[:2] @ across[:2]))
               for q in interpolate(goals[k - 1]["left"], goals[k]["left"], check_resolution(robot)))


def approach_lift(scene: Scene, build: Callable[[float], Script], T_world_bottle: np.ndarray, b: CappedBottle) -> float:
    """Metres (``APPROACH_LIFT`` or less, in ``APPROACH_LIFT_STEP`` steps) the approach's first
    keypose stands above the grasp's line in the script ``build(lift)``: the highest at which
    the move down beside the bottle strays across the pinch (:func:`approach_drift`) by at most
    half the fingers' margin (:func:`side_margin`); 0 where none does. The reference's fingers
    have 9 mm to either side of the bottle, Baxter's 2.5 mm."""
    lifts = np.arange(APPROACH_LIFT, 0.0, -APPROACH_LIFT_STEP)
    for h in lifts:
        if approach_drift(scene, build(float(h)), APPROACH_KEYPOSE, T_world_bottle) <= side_margin(scene, b) / 2:
            return float(h)
    return 0.0


def side_margin(scene: Scene, b: CappedBottle) -> float:
    """Metres between each open left finger and the bottle's body when the pinch is
    centred: half the measured opening less the bottle's width."""
    return (gripper(scene, "left").opening - float(b.grasp_width)) / 2


_PLACEMENT_YAWS: dict[str, float] = {}


def pinch_facing_yaw(task: Task, workcell) -> float:
    """The bottle turn (rad) of :meth:`Unscrew.placement_yaw` on ``workcell``."""
    obj = task.objects[0]
    bottles = [fitted_instances(task, workcell, {obj.name: n})[obj.name] for n in dict.fromkeys(obj.id + obj.ood)]
    most = arm_grasp_range(workcell, obj.arm.value).most
    closing = np.deg2rad(APPROACH_DEG + 90.0)

    def excess(turn: float) -> float:  # m: the widest span past what the gripper holds
        return max(prism_width(b.sides, b.radius, closing - turn) - most for b in bottles)

    facing = {float((closing + np.pi / b.sides) % (2 * np.pi / b.sides) - np.pi / b.sides) for b in bottles if b.sides}
    turns = sorted({0.0} | facing, key=lambda t: (abs(t), t))
    fits = [t for t in turns if excess(t) <= 0.0]
    return fits[0] if fits else min(turns, key=excess)


def cap_seat(b: CappedBottle) -> np.ndarray:
    """The seated cap centre (3,) in the bottle's object frame."""
    return np.array([0.0, 0.0, b.cap_seat_z + CAP_GAP])


def left_grasp(p_axis: np.ndarray, tip_offset: float = 0.0, pitch_deg: float = PITCH_DEG) -> np.ndarray:
    """Left TCP pose (4, 4) pinching the bottle whose axis passes through ``p_axis`` (3,),
    pitched ``pitch_deg`` down; the TCP stops ``GRASP_SHALLOW`` short of the axis so the
    gripper rail clears the shoulder, less ``tip_offset`` (m, :func:`~.poses.tip_offset`):
    finger tips that reach less far past the TCP than the reference's go as far past the
    axis as the reference's do."""
    T = side("left", p_axis, np.deg2rad(APPROACH_DEG))
    R = T[:3, :3] @ rot_x(np.deg2rad(pitch_deg))
    return make_T(R, np.asarray(p_axis, float) - (GRASP_SHALLOW + tip_offset) * R[:, 2])


def palm_gap(scene: Scene, T_world_tcp: np.ndarray, T_world_bottle: np.ndarray, b: CappedBottle) -> float:
    """Metres between the left hand without its fingers (:func:`~.poses.palm_points`) with its
    TCP at ``T_world_tcp`` and the side of the bottle's body (radius ``b.radius`` round its
    axis, table to shoulder); +inf when no palm point lies at the body's height."""
    pts = transform_points(T_world_tcp, palm_points(scene, "left"))
    rel = pts - T_world_bottle[:3, 3]
    z0 = scene.workcell.table_height
    level = (pts[:, 2] >= z0) & (pts[:, 2] <= z0 + b.height)
    if not np.any(level):
        return float("inf")
    return float(np.min(np.linalg.norm(rel[level, :2], axis=1)) - b.radius)


def grasp_pitch(scene: Scene, T_world_bottle: np.ndarray, b: CappedBottle) -> tuple[float, float]:
    """(pitch in deg, TCP height above the table in m) of the demo's left grasp: ``PITCH_DEG``
    and ``GRASP_Z`` where the palm clears the bottle by ``PALM_CLEARANCE``; else the steepest
    pitch, in ``PITCH_STEP_DEG`` steps down to horizontal, at which it does (or the flattest
    when none does); the TCP raised where the hand's box would come nearer the table than
    ``HAND_TABLE_CLEARANCE``."""
    z0 = scene.workcell.table_height
    xy = T_world_bottle[:2, 3]
    tip = tip_offset(scene, "left")
    pitches = np.arange(PITCH_DEG, -1e-9, -PITCH_STEP_DEG)
    for i, pitch in enumerate(pitches):
        z = GRASP_Z
        gl = left_grasp([xy[0], xy[1], z0 + z], tip, pitch)
        lift = z0 + HAND_TABLE_CLEARANCE - hand_low(scene, "left", gl)  # the hand's box clears the table
        if lift > 0:
            z += lift
            gl = left_grasp([xy[0], xy[1], z0 + z], tip, pitch)
        if palm_gap(scene, gl, T_world_bottle, b) >= PALM_CLEARANCE or i == len(pitches) - 1:
            return float(pitch), float(z)
    raise AssertionError("unreachable")


def waiting_pose(scene: Scene, arm: str, placements: list[list[dict[Arm, np.ndarray]]] | None = None,
                 script: Script | None = None) -> np.ndarray:
    """(4, 4) Where ``arm`` waits while the other arm grasps and carries: its TCP now (home)
    where that already lies outside the workspace; else the TCP moved horizontally from the
    workspace centre towards the arm's base, onto the workspace's edge (so that the other arm
    has the whole workspace) or, in ``WAIT_STEP`` steps, beyond it (up to ``WAIT_BEYOND``) or
    back towards home, at each rise of ``WAIT_RISES``: the first of those the arm reaches
    clear of itself, the other arm at home and the table that keeps clear of the other arm's
    moves for the most of ``placements`` (:meth:`_HandOff.placements` of ``script``: a
    look-ahead over the other arm's grasps across the grid; without them the first it
    reaches); its TCP now where it reaches none."""
    T = scene.tcp_pose(arm)
    ws = scene.workcell.workspace
    c, half = np.asarray(ws.center, float), np.asarray(ws.size, float) / 2
    u = scene.body_pose(scene.workcell.arms[arm].base_body)[:2, 3] - c
    u /= np.linalg.norm(u)
    rel = T[:2, 3] - c
    if np.any(np.abs(rel) >= half):
        return T
    # the smallest s >= 0 with rel + s u on the rectangle's boundary
    edge = min(float((np.sign(u[i]) * half[i] - rel[i]) / u[i]) for i in range(2) if abs(u[i]) > 1e-9)
    n_out, n_in = int(round(WAIT_BEYOND / WAIT_STEP)), int(edge // WAIT_STEP)
    steps = [edge + j * WAIT_STEP for j in range(n_out + 1)] + [edge - j * WAIT_STEP for j in range(1, n_in + 1)]
    check = _HandOff.of(scene)
    best, best_n = T, -1
    for rise in WAIT_RISES:
        for d in steps:
            out = T.copy()
            out[:2, 3] += d * u
            out[2, 3] += rise
            res = check.solver.solve(Arm(arm), out, check.home[Arm(arm)])
            for a in (Arm.LEFT, Arm.RIGHT):
                check.world.set_gripper(a, 0.0)
            if not res.success or not check.world.is_free({Arm(arm): np.asarray(res.q, float)}):
                continue
            if placements is None or script is None:
                return out
            n = check.clear_of(placements, script, Arm(arm), np.asarray(res.q, float))
            if n == len(placements):
                return out
            if n > best_n:
                best, best_n = out, n
    return best


class _HandOff:
    """IK and collision checks of the workcell's robot for :func:`hold_point` (cached per
    workcell file): each arm follows its keyposes from home, each solution nearest the last."""

    _cache: dict[str, "_HandOff"] = {}

    def __init__(self, scene: Scene):
        from ...robot.collision import CollisionWorld
        from ...robot.ik import IKSolver
        from ...robot.model import RobotModel

        robot = RobotModel.from_workcell(scene.workcell)
        self.solver = IKSolver(robot)
        self.world = CollisionWorld(robot)
        self.home = {a: robot.home(a) for a in (Arm.LEFT, Arm.RIGHT)}

    @classmethod
    def of(cls, scene: Scene) -> "_HandOff":
        key = str(scene.workcell.path)
        if key not in cls._cache:
            cls._cache[key] = cls(scene)
        return cls._cache[key]

    def placements(self, scene: Scene, task: Task, script: Script, first: int, name: str) -> list[list[dict[Arm, np.ndarray]]]:
        """Joints of both arms at keyposes 0 to ``first - 1`` of ``script`` (IK from home, each
        solution nearest the last) with the keyposes anchored to object ``name`` moved to each
        cell centre of the task's grid (:meth:`~bidemosyn.twin.grid.Grid.centres`) and turned
        about its axis by the first of the oracle's yaws (:func:`~bidemosyn.twin.oracle.symmetry_yaws`)
        at which the arms reach every keypose clear of themselves, as the oracle re-targets
        them; one list per cell where some yaw does."""
        from ..symmetry import symmetry_yaws

        obj = next(o for o in task.objects if o.name == name)
        T_obj = scene.object_pose(name)
        yaws = symmetry_yaws(scene.instance(name), scene.workcell.arms[obj.arm.value].gripper_max_opening)
        out = []
        for c in task.grid.centres(scene.workcell.workspace, obj.side):
            for deg in yaws:
                T_moved = make_T(T_obj[:3, :3] @ rot_z(np.deg2rad(deg)), [c[0], c[1], T_obj[2, 3]])
                path = self._follow(script, first, T_moved @ T_inv(T_obj), name)
                if path is not None:
                    out.append(path)
                    break
        return out

    def _follow(self, script: Script, first: int, T_shift: np.ndarray, name: str) -> list[dict[Arm, np.ndarray]] | None:
        """Both arms' joints through keyposes 0 to ``first - 1`` of ``script`` with those
        anchored to ``name`` moved by ``T_shift`` (4, 4, world), each clear of the robot itself
        with the grippers as the keypose before left them; None where one is out of reach or
        collides."""
        q, path = dict(self.home), []
        for i, (k, an) in enumerate(zip(script.keyposes[:first], script.anchors[:first])):
            for j, arm in enumerate((Arm.LEFT, Arm.RIGHT)):
                T = k.arm(arm.value).T_world_tcp
                res = self.solver.solve(arm, T_shift @ T if an[j] == ("object", name) else T, q[arm])
                if not res.success:
                    return None
                q[arm] = np.asarray(res.q, float)
                self.world.set_gripper(arm, float(script.keyposes[max(i - 1, 0)].arm(arm.value).gripper))
            if not self.world.is_free(q):
                return None
            path.append(dict(q))
        return path

    @staticmethod
    def arrivals(placements: list[list[dict[Arm, np.ndarray]]]) -> list[dict[Arm, np.ndarray]]:
        """The last joints of each of ``placements`` (:meth:`placements`), one per branch
        (``SAME_BRANCH_RAD``): the configurations, an arm of more than six joints in several
        IK branches, that the arms may arrive in at the hand-off."""
        out: list[dict[Arm, np.ndarray]] = []
        for path in placements:
            q = path[-1]
            if not any(all(np.max(np.abs(q[a] - o[a])) < SAME_BRANCH_RAD for a in q) for o in out):
                out.append(q)
        return out

    def clear_of(self, placements: list[list[dict[Arm, np.ndarray]]], script: Script, arm: Arm, q_arm: np.ndarray) -> int:
        """How many of ``placements`` keep clear of ``arm`` held at ``q_arm``: the other arm's
        straight joint moves between their keyposes (ends and ``SEGMENT_SAMPLES`` points
        between, grippers as ``script``'s keypose before left them) meet neither ``arm`` nor
        the table."""
        other, n = arm.other, 0
        for path in placements:
            ok = True
            for i in range(1, len(path)):
                for a in (Arm.LEFT, Arm.RIGHT):
                    self.world.set_gripper(a, float(script.keyposes[i - 1].arm(a.value).gripper))
                q0, q1 = path[i - 1][other], path[i][other]
                if not all(self.world.is_free({other: q0 + s * (q1 - q0), arm: q_arm})
                           for s in np.linspace(0.0, 1.0, SEGMENT_SAMPLES + 2)):
                    ok = False
                    break
            n += ok
        for a in (Arm.LEFT, Arm.RIGHT):
            self.world.set_gripper(a, 0.0)
        return n

    def feasible(self, script: Script, first: int, arrival: dict[Arm, np.ndarray] | None = None,
                 scene: Scene | None = None) -> bool:
        """True when both arms reach keyposes ``first`` on of ``script`` (IK from home through
        every keypose before them, or from ``arrival``: each arm's joints at keypose
        ``first - 1``) and, from keypose ``first`` on, the robot stays clear of itself, the
        other arm and the table along each straight joint move into a keypose (its ends and
        ``SEGMENT_SAMPLES`` points between), with the grippers as the keypose before left
        them. With ``scene`` each move's goal is the twin executor's
        (:func:`~bidemosyn.twin.executor.choose_branches`: another IK branch where the nearest
        one's move collides or jumps), so the check follows the branches the executor takes."""
        q = dict(self.home)
        for i, k in enumerate(script.keyposes):
            if arrival is not None and i < first:
                q = dict(arrival)
                continue
            q_prev = dict(q)
            for arm in (Arm.LEFT, Arm.RIGHT):
                res = self.solver.solve(arm, k.arm(arm.value).T_world_tcp, q[arm])
                if not res.success:
                    return False
                q[arm] = np.asarray(res.q, float)
            if i < first:
                continue
            if scene is not None:
                from ..executor import ExecutorConfig, choose_branches

                grip = {a.value: int(script.keyposes[i - 1].arm(a.value).gripper) for a in q}
                goal = choose_branches(scene, {a.value: q_prev[a] for a in q}, {a.value: q[a] for a in q},
                                       {a.value: k.arm(a.value).T_world_tcp for a in q}, grip, ExecutorConfig())
                q = {a: np.asarray(goal[a.value], float) for a in q}
            for arm in (Arm.LEFT, Arm.RIGHT):  # the gripper changes once the keypose is reached
                self.world.set_gripper(arm, float(script.keyposes[i - 1].arm(arm.value).gripper))
            for s in np.linspace(0.0, 1.0, SEGMENT_SAMPLES + 2):  # from the keypose before, its gripper changed
                if not self.world.is_free({a: q_prev[a] + s * (q[a] - q_prev[a]) for a in q}):
                    return False
        return True


def with_cap_at(script: Script, dz: float) -> Script:
    """``script`` with the right hand's keyposes anchored to the carried bottle moved ``dz`` (m)
    up: the hand-off for an instance whose cap sits ``dz`` higher in the hand (the oracle's
    ``carried`` re-targeting)."""
    if dz == 0.0:
        return script
    ks = [Keypose(k.t, k.left, ArmState(lifted(k.right.T_world_tcp, dz), k.right.gripper)) if an[1].kind == "carried" else k
          for k, an in zip(script.keyposes, script.anchors)]
    return Script(ks, script.anchors)


def hold_point(scene: Scene, build: Callable[[np.ndarray], Script], cap_dz: tuple[float, ...] = (0.0,),
               arrivals: list[dict[Arm, np.ndarray]] | None = None) -> np.ndarray:
    """(2,) world x, y of the hold point: ``HOLD_XY`` from the workspace centre on the table
    (:func:`~.poses.at`), or the nearest point of a ``HOLD_STEP`` grid round it (within
    ``HOLD_RANGE``) at which the script ``build(xy)`` passes :meth:`_HandOff.feasible` from
    the carry on, with the cap at each height of ``cap_dz`` (m, :func:`with_cap_at`) and the
    arms arriving from home or in each configuration of ``arrivals`` (:meth:`_HandOff.arrivals`:
    a look-ahead over the branches the arms reach the carry in from other placements); where
    no point passes for every arrival, the nearest that passes for the most; ``HOLD_XY`` when
    none passes for any."""
    base = at(scene, HOLD_XY)
    check = _HandOff.of(scene)
    n = int(round(HOLD_RANGE / HOLD_STEP))
    offsets = [np.array([i, j], float) * HOLD_STEP for i in range(-n, n + 1) for j in range(-n, n + 1)]
    offsets.sort(key=lambda o: (float(np.hypot(*o)), float(o[0]), float(o[1])))
    starts = [None] + list(arrivals or [])
    order, fails = list(range(1, len(starts))), [0] * len(starts)
    best, best_n = base, 0
    for o in offsets:
        script = build(base + o)
        if not all(check.feasible(with_cap_at(script, dz), FIRST_HOLD_KEYPOSE) for dz in cap_dz):
            continue
        failed = 0
        for q in order:  # those that failed before first; stop once it cannot beat the best
            if not all(check.feasible(with_cap_at(script, dz), FIRST_HOLD_KEYPOSE, starts[q], scene) for dz in cap_dz):
                failed += 1
                fails[q] += 1
                if len(starts) - failed <= best_n:
                    break
        order.sort(key=lambda q: -fails[q])
        if failed == 0:
            return base + o
        if len(starts) - failed > best_n:
            best, best_n = base + o, len(starts) - failed
    return best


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

    def placement_yaw(self, workcell, name):
        """The bottle's turn on ``workcell`` (rad, cached per workcell file), in the demo and in
        every sampled scene: 0 where every instance of the task's splits, fitted to the
        gripper, spans no more along the left pinch's closing axis (world yaw
        ``APPROACH_DEG + 90``) than the left gripper holds (:func:`~.object_fit.arm_grasp_range`);
        else the smallest turn that puts a face of a polygonal bottle across that axis at which
        they all fit (or span the least past it). A 48 mm square bottle pinched 30 deg off its
        faces spans 65.6 mm: it fits the twin's 80 mm grippers, not Baxter's 57.7 mm."""
        key = str(workcell.path)
        if key not in _PLACEMENT_YAWS:
            _PLACEMENT_YAWS[key] = pinch_facing_yaw(self, workcell)
        return _PLACEMENT_YAWS[key]

    def grasps(self, instances):
        """The left hand round the bottle and the right hand across its cap."""
        b = instances["bottle"]
        return super().grasps(instances) + [("bottle", Arm.RIGHT.value, 2 * float(b.cap_r))]

    def script(self, scene: Scene) -> Script:
        T_b = scene.object_pose("bottle")
        b = scene.instance("bottle")
        pitch, grasp_z = grasp_pitch(scene, T_b, b)
        gl = left_grasp([T_b[0, 3], T_b[1, 3], scene.workcell.table_height + grasp_z], tip_offset(scene, "left"), pitch)
        ready = scene.tcp_pose("right")
        check = _HandOff.of(scene)
        draft = self._script(scene, T_b, b, gl, at(scene, HOLD_XY), ready)
        lift = approach_lift(scene, lambda h: self._script(scene, T_b, b, gl, at(scene, HOLD_XY), ready, approach_lift=h),
                             T_b, b)
        draft = self._script(scene, T_b, b, gl, at(scene, HOLD_XY), ready, approach_lift=lift)
        first_lift = first_move_lift(scene, self, draft, "left")  # the move from home clears the bottle
        draft = self._script(scene, T_b, b, gl, at(scene, HOLD_XY), ready, first_lift, lift)
        placements = check.placements(scene, self, draft, FIRST_HOLD_KEYPOSE, "bottle")
        wait = waiting_pose(scene, "right", placements, draft)
        build = lambda xy: self._script(scene, T_b, b, gl, xy, wait, first_lift, lift)  # noqa: E731
        # the hand-off must also fit the other instances, whose caps sit higher or lower in the hand
        cap_dz = tuple(sorted({0.0} | {float(cap_seat(fitted_instances(self, scene.workcell, {"bottle": n})["bottle"])[2]
                                              - cap_seat(b)[2]) for n in self.objects[0].id}))
        arrivals = check.arrivals(check.placements(scene, self, build(at(scene, HOLD_XY)), FIRST_HOLD_KEYPOSE, "bottle"))
        return build(hold_point(scene, build, cap_dz, arrivals))

    def _script(self, scene: Scene, T_b: np.ndarray, b: CappedBottle, gl: np.ndarray, hold_xy: np.ndarray,
                wait: np.ndarray, first_lift: float = 0.0, approach_lift: float = APPROACH_LIFT) -> Script:
        """The demo with the left grasp ``gl`` (4, 4), the bottle held at ``hold_xy`` (2,), the
        right arm waiting at ``wait`` (4, 4, its own tool frame) until the hand-off, the left
        arm's first keypose ``first_lift`` (m) higher (:func:`~.pouring.first_move_lift`) and
        its second ``approach_lift`` (m) above the approach's line."""
        # the bottle at the hold point: same height above the table as now, plus HOLD_LIFT
        B_hold = make_T(T_b[:3, :3], [hold_xy[0], hold_xy[1], T_b[2, 3] + HOLD_LIFT])
        hold = B_hold @ T_inv(T_b) @ gl
        carry = lifted(hold, 0.03)
        cap_w = transform_points(B_hold, cap_seat(b))
        rise = b.pitch * TWIST_DEG / 360
        ready = scene.tcp_pose("right")
        obj, carried, held = Anchor("object", "bottle"), Anchor("carried", "bottle"), held_anchor("bottle")
        ks, an = [], []

        def add(t, left, lg, right, rg, la, ra):
            ks.append(kp(t, left, lg, right, rg))
            an.append((la, ra))

        add(0.0, lifted(backed(gl, 0.12), 0.12 + first_lift), 0, ready, 0, obj, WORLD)
        add(1.5, lifted(backed(gl, 0.07), approach_lift), 0, ready, 0, obj, WORLD)
        add(2.0, backed(gl, 0.03), 0, ready, 0, obj, WORLD)
        add(2.5, gl, 0, ready, 0, obj, WORLD)
        add(3.5, gl, 1, ready, 0, obj, WORLD)
        add(4.5, lifted(gl, 0.03), 1, ready, 0, obj, WORLD)
        add(6.5, carry, 1, ready, 0, held, WORLD)
        t = 7.5
        grip_up = CAP_GRIP_UP + tip_offset(scene, "right")  # the finger tips as far down the cap as the reference's
        grip = lambda k, yaw: down("right", cap_w + [0, 0, grip_up + k * rise], np.deg2rad(yaw))  # noqa: E731
        add(t, hold, 1, lifted(grip(0, CAP_YAW_DEG), 0.06), 0, held, carried)
        add(t := t + 1.5, hold, 1, grip(0, CAP_YAW_DEG), 0, held, carried)
        add(t := t + 1.0, hold, 1, grip(0, CAP_YAW_DEG), 1, held, carried)
        for k in range(N_TWISTS):
            twisted = grip(k + 1, CAP_YAW_DEG + TWIST_DEG)
            add(t := t + 1.5, hold, 1, twisted, 1, held, carried)
            if k < N_TWISTS - 1:
                add(t := t + 1.0, hold, 1, twisted, 0, held, carried)
                add(t := t + 1.5, hold, 1, grip(k + 1, CAP_YAW_DEG), 0, held, carried)
                add(t := t + 1.0, hold, 1, grip(k + 1, CAP_YAW_DEG), 1, held, carried)
        add(t + 2.0, hold, 1, lifted(grip(N_TWISTS, CAP_YAW_DEG + TWIST_DEG), 0.06), 1, held, carried)
        script = fit_gripper(scene, Script(ks, an))
        if np.array_equal(wait, ready):
            return script
        return Script([k if not np.array_equal(k.right.T_world_tcp, ready) else
                       Keypose(k.t, k.left, ArmState(wait, k.right.gripper)) for k in script.keyposes], script.anchors)

    def check_success(self, scene: Scene) -> bool:
        th = scene.threads["bottle"]
        b = scene.instance("bottle")
        if engaged(scene.data, th) or turns(scene.data, th) < b.turns - TURN_TOL_DEG / 360:
            return False
        T_b = scene.object_pose("bottle")
        p = transform_points(T_inv(T_b), scene.body_pose(scene.objects["bottle"].parts["cap"])[:3, 3])
        off = p - cap_seat(b)
        return bool(np.linalg.norm(off) >= LIFT_OFF and off[2] > -0.005)

    def retarget_anchor(self, anchor, demo_gt, scene, demo_instances):
        if anchor.kind == HELD:  # the demo's world pose, turned with the grasp by retargeted()
            return np.eye(4)
        if anchor.kind != "carried":
            return super().retarget_anchor(anchor, demo_gt, scene, demo_instances)
        # The bottle reaches the demo's hold pose (upright, same yaw); its cap sits higher or
        # lower by the difference of the instances' cap seats.
        bD, bC = fitted_instances(self, scene.workcell, demo_instances)["bottle"], scene.instance("bottle")
        return make_T(p=cap_seat(bC) - cap_seat(bD))

    def retargeted(self, keyposes, script, scene):
        """The left arm's carry and hold turned about the bottle's axis with its grasp where
        the demo's would swing the bottle into the table (:func:`~.unscrew_carry.turned_carry`)."""
        return turned_carry(scene, keyposes, script, "bottle", _HandOff.of(scene).feasible)
