"""Seed demos: a demo dir made ready for synthesis (deconstructed and perceived once).

With several seeds (few-shot, section A4), each capture uses the seed whose objects are
closest in pose and size (:func:`select_seed`).

A seed must validate on its own observation: the unmodified demo, its own perceived objects
and the joints of its first frame (:func:`validate_seed`). When it does not, no capture can,
and the error names the demo dir, the keypose, the arm, the check and the measured value
against the threshold, so that a threshold that does not fit the robot shows at once.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..align import ObjectPose
from ..capture import check_robot_joints, load_capture
from ..deconstruct import Deconstruction, deconstruct
from ..demo import ARMS, Demonstration, load_demo
from ..errors import InputError
from ..geometry import make_T, rotation_angle
from ..deconstruct.collision_hook import collision_hook_for
from ..perception import perceive
from ..perception.collision_shape import collision_boxes
from ..perception.specs import specs_for, task_segmenter
from ..taskspec import TaskSpec, find_task_spec


@dataclass
class Seed:
    """A demo with everything the pipeline derives from it once.

    Attributes:
        demo: the demonstration.
        spec: its task spec (``task.yaml``) or None.
        deco: its deconstruction.
        object_specs: what perception is asked for, one per demo object.
        estimates: the demo's own perception of its first frame (``observation/``).
        poses: ``estimates`` as :class:`ObjectPose` (the P_demo of Eq. 11).
        observation_joints: the joints of the first frame (``observation/robot_state.json``),
            {arm: (n,)}, or None.
        points: the demo's perceived object points {name: (N, 3)}.
        camera_position: (3,) world position (m) of the camera that saw them.
    """

    demo: Demonstration
    spec: TaskSpec | None
    deco: Deconstruction
    object_specs: list
    estimates: dict
    poses: dict[str, ObjectPose]
    observation_joints: dict | None = None
    points: dict | None = None
    camera_position: np.ndarray | None = None

    @property
    def name(self) -> str:
        return self.demo.path.name if self.demo.path is not None else self.demo.task

    @property
    def upright_objects(self) -> frozenset[str]:
        """The objects that rest upright (``rests: upright``): containers, whose tilt the
        validator bounds while they are carried; a lying object may roll on the way."""
        return frozenset(s.name for s in self.object_specs if s.rests == "upright")


def load_seed(demo_dir: str | Path, *, segmenter: str | None = None, workcell=None, seed: int = 0, checker=None) -> Seed:
    """Load, deconstruct and perceive a demo dir. Its ``observation/`` capture is required.
    With ``checker`` (a :class:`~bidemosyn.validate.trajectory.TrajectoryChecker`) the demo is
    validated on its own observation (:func:`validate_seed`)."""
    demo = load_demo(demo_dir)
    spec = find_task_spec(demo_dir)
    if demo.observation_dir is None:
        raise InputError(
            "synthesis needs the demo's first frame: expected an observation/ capture dir", Path(demo_dir)
        )
    hook, _ = collision_hook_for(demo)
    deco = deconstruct(demo, spec=spec, collision_free=hook)
    specs = specs_for(demo, spec)
    seg = segmenter or task_segmenter(spec) or "classic"
    observation = load_capture(demo.observation_dir)
    if workcell is not None:
        check_robot_joints(observation, workcell)
    estimates = perceive(observation, specs, seg, workcell=workcell, seed=seed)
    poses = {n: ObjectPose(e.T_world_obj, np.asarray(e.size)) for n, e in estimates.items()}
    out = Seed(demo, spec, deco, specs, estimates, poses, observation.robot_joints,
               {n: e.points for n, e in estimates.items()}, np.asarray(observation.camera.T_world_camera)[:3, 3])
    if checker is not None:
        validate_seed(out, checker)
    return out


def start_joints(robot, capture_joints: Mapping | None, seed: Seed) -> dict[str, np.ndarray]:
    """Where the arms stood when a scene was captured (``capture_joints``, from
    ``robot_state.json``); else the demo's recorded start joints; else the workcell's home."""
    rec = capture_joints or {}
    k0 = seed.demo.keyposes[0]
    out = {}
    for a in ARMS:
        q = rec.get(a.value)
        if q is None or len(q) != robot.arms[a].n:
            q = k0.arm(a).joints if k0.arm(a).joints is not None else robot.home(a)
        out[a.value] = np.asarray(q, float)
    return out


def validate_seed(seed: Seed, checker) -> None:
    """Validate the unmodified demo against its own observation (its perceived objects, the
    joints of its first frame) with ``checker`` (a :class:`~bidemosyn.validate.trajectory.TrajectoryChecker`).
    Raises :class:`InputError` naming the demo dir, the keypose, the arm, the check
    (``ik``: ``unreachable`` / ``singular`` / ``joint-limit``; ``collision``:
    ``keypose-collision`` / ``collision``; ``plan``: ``no-path``) and the measured value
    against its threshold."""
    boxes = collision_boxes(seed.object_specs, seed.poses, seed.points,
                            {n: e.depth_sigma for n, e in seed.estimates.items()}, seed.camera_position)
    q0 = start_joints(checker.robot, seed.observation_joints, seed)
    res = checker.check(seed.demo.keyposes, seed.deco, boxes.shapes, q0, keep_level=seed.upright_objects)
    if res.ok:
        return
    where = f"keypose {res.keypose}" if res.keypose >= 0 else "a motion"
    arm = f", {res.arm} arm" if res.arm else ""
    check = res.reason if res.stage == "ik" or res.reason == "keypose-collision" else res.stage
    hint = {"singular": "; if this robot's demo poses are fine, lower validation.min_singular_value in the workcell file"}
    msg = (f"the demo does not validate on its own observation: {where}{arm}: check '{check}' "
           f"({res.stage}: {res.reason}): {res.measured or res.detail} [{res.detail}]"
           f"{hint.get(res.reason, '')}")
    field = f"keyposes[{res.keypose}]" + (f".{res.arm}" if res.arm and res.keypose >= 0 else "") if res.keypose >= 0 else None
    raise InputError(msg, seed.demo.path if seed.demo.path is not None else None, field)


def seed_distance(seed: Seed, capture: Mapping[str, ObjectPose], rot_scale: float = 0.1) -> float:
    """Pose-and-size distance (metres) between a seed's objects and a capture's."""
    total = 0.0
    for name, pose in seed.poses.items():
        if name not in capture:
            return float("inf")
        c = capture[name]
        total += float(np.linalg.norm(c.T_world_obj[:3, 3] - pose.T_world_obj[:3, 3]))
        total += rot_scale * rotation_angle(pose.T_world_obj[:3, :3].T @ c.T_world_obj[:3, :3])
        total += float(np.linalg.norm(np.asarray(c.size) - np.asarray(pose.size)))
    return total


def select_seed(seeds: Sequence[Seed], capture: Mapping[str, ObjectPose]) -> int:
    """Index of the seed whose objects are closest to the capture's (ties: the first)."""
    return int(np.argmin([seed_distance(s, capture) for s in seeds]))


def follow_reference_yaw(T_world_obj: np.ndarray, T_ref: np.ndarray) -> np.ndarray:
    """Pose of an axially symmetric object with its up axis kept and its yaw taken from
    ``T_ref`` (the seed's estimate), so that ``T_demo_capture`` carries no spurious yaw."""
    z = T_world_obj[:3, 2]
    x = T_ref[:3, 0] - np.dot(T_ref[:3, 0], z) * z
    if np.linalg.norm(x) < 1e-6:
        return T_world_obj
    x /= np.linalg.norm(x)
    return make_T(np.column_stack([x, np.cross(z, x), z]), T_world_obj[:3, 3])
