"""One capture in, one episode or one rejection out.

Stages, each timed (``timing_ms``) and each a possible rejection stage:
``load`` (read and validate the capture dir; its ``robot_state.json`` must fit the
workcell's arms, reason ``bad-robot-state``; an arm without recorded joints starts at the
demo's first keypose, whose joints must fit the arm, reason ``no-start-joints``), ``perceive`` (segment, pose, box),
``align`` (Eq. 11 and 12, recombination), ``ik`` (reachability, joint limits,
singularity), ``collision`` / ``plan`` (collision-free segments, RRT-Connect where the
straight one collides), ``sample`` (the episode's object point cloud). Alignment and
validation are timed together (``align+validate``): for an axially symmetric object the
pipeline retries turns about its axis until one validates, then every turn with
``LAMBDA_RETRY``, then (with both λ) the turns kept in the hand; a rejection reports the
plain alignment's failure (turn 0, configured λ).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..align import AlignParams, ObjectPose, T_demo_capture, align_keyposes, identity_alignment
from ..capture import check_robot_joints, load_capture
from ..dataset import Episode, Rejection, fps_sample
from ..demo import ARMS, ArmState, Keypose
from ..errors import AmbiguousObjectError, BiDemoSynError, ConfigError, InputError
from ..geometry import T_to_pose7, make_T, rot_x, rot_z
from ..perception.perceive import PerceivedScene, perceive_scene
from ..perception.collision_shape import collision_boxes
from ..perception.orientation import ambiguous_orientation
from ..perception.plausible import implausible_size
from ..robot import RobotModel
from ..validate.trajectory import DENSE_DT, TrajectoryChecker
from .config import SynthesisConfig
from .seed import Seed, follow_reference_yaw, select_seed, start_joints


SYMMETRY_TURNS = tuple(np.deg2rad([0, 30, -30, 60, -60, 90, -90, 135, -135, 180]))
"""Turns (rad) about an axially symmetric object's axis tried, in order, when the demo's
grasp does not validate: the object looks the same, so every turn is an equally true pose
(the twin's oracle makes the same choice)."""


CLUTTER_PREFIX = "clutter_"
"""Collision-world names of the objects on the table that no prompt names: ``clutter_<i>_<j>``
is slice j of object i (largest first), an obstacle that nothing may touch."""


LAMBDA_RETRY = 0.8
"""λ of the retry when no turn validates with the configured λ: the low end of the paper's
range (0.8-1.0, "sufficient for stable grasp transfer", appendix). A smaller instance offset
moves a grasp less with the object's size: on a shorter bottle the holding arm's grasp
rises less toward the cap the other arm twists, which keeps the grippers apart."""


def _axial(seed: Seed) -> list[str]:
    return [s.name for s in seed.object_specs if s.symmetry == "axial"]


def _turned(seed: Seed, poses: dict[str, ObjectPose], turn: float) -> dict[str, ObjectPose]:
    """``poses`` with every axially symmetric object turned by ``turn`` about its axis
    (z when upright, x when lying)."""
    if not turn:
        return poses
    out = dict(poses)
    for s in seed.object_specs:
        if s.symmetry == "axial" and s.name in poses:
            R = rot_z(turn) if s.rests == "upright" else rot_x(turn)
            out[s.name] = ObjectPose(poses[s.name].T_world_obj @ make_T(R), poses[s.name].size)
    return out


def _same_tcps(a: list, b: list) -> bool:
    """True when two keypose sequences put both TCPs at the same poses."""
    return all(np.allclose(x.arm(arm).T_world_tcp, y.arm(arm).T_world_tcp, atol=1e-9)
               for x, y in zip(a, b) for arm in ARMS)


class _Clock:
    """Per-stage wall times of one capture, and rejections that carry them."""

    def __init__(self, name: str):
        self.name, self.timing, self._t = name, {}, time.perf_counter()

    def lap(self, stage: str) -> None:
        now = time.perf_counter()
        self.timing[stage] = round((now - self._t) * 1000, 3)
        self._t = now

    def reject(self, stage: str, reason: str, detail: str = "", objects=None, meta=None):
        self.lap(stage)
        return Rejection(self.name, stage, reason, detail, objects or {}, dict(self.timing), meta or {})


def object_cloud(estimates, points: int, seed: int) -> np.ndarray:
    """The episode observation: every object's masked points, xyz (world, m) + rgb in [0, 1],
    farthest-point sampled to ``points`` rows (points, 6) float32. Training and test time
    (``twin eval``) share it."""
    cloud = np.concatenate(
        [np.hstack([e.points, np.asarray(e.colors, np.float32) / 255.0]) for e in estimates.values()]
    ).astype(np.float32)
    return fps_sample(cloud, points, seed=seed)


def make_checker(workcell, config: SynthesisConfig) -> TrajectoryChecker:
    """The validator of a run: the workcell's robot, the run's seed."""
    return TrajectoryChecker(RobotModel.from_workcell(workcell), seed=config.seed)


class Synthesizer:
    """Turns capture dirs into episodes; build one per worker process."""

    def __init__(self, seeds: Sequence[Seed], workcell, config: SynthesisConfig = SynthesisConfig(), checker=None):
        if not seeds:
            raise ConfigError("seeds: at least one seed demo is needed, got none", "seeds")
        self.seeds, self.workcell, self.config = list(seeds), workcell, config
        self.checker = checker or make_checker(workcell, config)
        self.align_params = AlignParams(lam=config.lam)

    def run(self, capture_dir: str | Path, seen: PerceivedScene | None = None):
        """An :class:`~bidemosyn.dataset.Episode` or a :class:`~bidemosyn.dataset.Rejection`.
        ``seen``: :meth:`perceive`'s result on this very capture (the station perceives it
        once, for its page and the pipeline); None: perceived here."""
        clock = _Clock(Path(capture_dir).name)
        try:
            capture = load_capture(capture_dir)
        except BiDemoSynError as exc:
            return clock.reject("load", "unreadable-capture", str(exc))
        except OSError as exc:  # a file that vanished or cannot be read while the run goes on
            return clock.reject("load", "unreadable-capture", f"{exc.filename or capture_dir}: {exc.strerror or exc}")
        clock.lap("load")
        return self._run_loaded(capture, clock, seen)

    def run_capture(self, capture, seen: PerceivedScene | None = None):
        """Like :meth:`run` for a capture already in memory (``twin eval``'s baseline, the
        station's capture as read back from its dir); ``seen`` as for :meth:`run`."""
        return self._run_loaded(capture, _Clock(capture.name), seen)

    def perceive(self, capture) -> PerceivedScene:
        """The pipeline's perception of ``capture`` (the first seed's objects and reference,
        the run's segmenter and seed); raises what :func:`perceive_scene` raises."""
        seed = self.seeds[0]
        seg = self.config.segmenter or (seed.spec.segmenter if seed.spec is not None else "classic")
        return perceive_scene(capture, seed.object_specs, seg, reference=seed.estimates, workcell=self.workcell,
                              seed=self.config.seed)

    def _run_loaded(self, capture, clock: "_Clock", seen: PerceivedScene | None = None):
        meta = dict(capture.meta)
        try:
            check_robot_joints(capture, self.workcell)
        except InputError as exc:
            return clock.reject("load", "bad-robot-state", str(exc), meta=meta)
        seed = self.seeds[0]
        try:
            seen = seen if seen is not None else self.perceive(capture)
        except AmbiguousObjectError as exc:
            return clock.reject("perceive", "ambiguous-object", str(exc), meta=meta)
        except BiDemoSynError as exc:
            return clock.reject("perceive", "object-not-found", str(exc), meta=meta)
        est = seen.objects
        clutter = {f"{CLUTTER_PREFIX}{i}_{j}": (b.T_world_obj, b.size)
                   for i, o in enumerate(seen.obstacles) for j, b in enumerate(o.parts)}
        if (why := implausible_size(est, seed.estimates)) is not None:
            return clock.reject("perceive", "implausible-size", why, meta=meta)
        if (why := ambiguous_orientation(est)) is not None:
            return clock.reject("perceive", "ambiguous-orientation", why, meta=meta)
        poses = {n: ObjectPose(e.T_world_obj, np.asarray(e.size)) for n, e in est.items()}
        if len(self.seeds) > 1:
            seed = self.seeds[select_seed(self.seeds, poses)]
            poses = {n: self._rebase(seed, n, p) for n, p in poses.items()}
        meta["seed_demo"] = seed.name
        objects = {
            n: {"pose": T_to_pose7(p.T_world_obj).tolist(), "T_demo_capture": T_demo_capture(seed.poses[n], p).tolist()}
            for n, p in poses.items()
        }
        clock.lap("perceive")
        if (why := self._no_start_joints(capture, seed)) is not None:
            return clock.reject("load", "no-start-joints", why, objects, meta)
        q_start = self._start_joints(capture, seed)
        boxes = collision_boxes(seed.object_specs, poses, {n: e.points for n, e in est.items()},
                                {n: e.depth_sigma for n, e in est.items()}, capture.camera.T_world_camera[:3, 3])
        if (bad := next((m for m in boxes.mismatch.values() if m), None)) is not None:
            return clock.reject("perceive", "shape-mismatch", bad, objects, meta)
        first = None  # the plain alignment's failure names the cause; later retries' may not
        plain: dict[tuple[float, float], list] = {}  # (λ, turn) -> keyposes with the turned frame carried
        for params, turn, in_hand in self._alignments(seed):
            if self.config.align:
                try:
                    keyposes = align_keyposes(seed.demo.keyposes, seed.deco, seed.poses, _turned(seed, poses, turn), params,
                                              carry_objects=poses if in_hand else None)
                except KeyError as exc:
                    return clock.reject("align", "missing-anchor", str(exc), objects, meta)
                if in_hand and _same_tcps(keyposes, plain[(params.lam, turn)]):
                    continue  # nothing carried turns: the same keyposes failed already
                plain.setdefault((params.lam, turn), keyposes)
            else:
                keyposes = identity_alignment(seed.demo.keyposes)
            res = self.checker.check(keyposes, seed.deco, boxes.shapes, q_start, seed.demo.keyposes, obstacles=clutter,
                                     keep_level=seed.upright_objects)
            if res.ok:
                break
            first = first or res
        clock.lap("align+validate")
        if not res.ok:
            return clock.reject(first.stage, first.reason, first.detail, objects, meta)
        if turn:
            meta["symmetry_turn_deg"] = round(float(np.degrees(turn)), 1)
        if in_hand:
            meta["symmetry_turn_in_hand"] = True
        if params.lam != self.align_params.lam:
            meta["lambda"] = params.lam
        cloud = object_cloud(est, self.config.points, self.config.seed)
        clock.lap("sample")
        return Episode(
            capture=clock.name,
            task=seed.demo.task,
            point_cloud=cloud,
            keyposes=res.keyposes,
            dense_joints=res.dense,
            dense_gripper=res.dense_gripper,
            dense_dt=DENSE_DT,
            objects=objects,
            meta={**meta, "planned_segments": res.planned},
            timing_ms=dict(clock.timing),
            start=self._start_keypose(q_start),
        )

    def _alignments(self, seed: Seed) -> list[tuple[AlignParams, float, bool]]:
        """The (Eq. 12 parameters, symmetry turn, carried object turned) triples tried in
        order: every turn with the configured λ, then every turn with ``LAMBDA_RETRY`` when
        that is smaller (a carried object's turned frame follows the demo path, so the
        carry's TCP path is the demo's); then the same non-zero turns with the carried
        object's own frame on the demo path, the TCP turned round it (``align_keyposes``'s
        ``carry_objects``): a round cup carried under a spout beyond the holding arm's
        reach, held from the side that faces the arm."""
        if not self.config.align:
            return [(self.align_params, 0.0, False)]
        turns = SYMMETRY_TURNS if _axial(seed) else (0.0,)
        lams = [self.align_params] + ([replace(self.align_params, lam=LAMBDA_RETRY)] if self.config.lam > LAMBDA_RETRY else [])
        return [(p, t, False) for p in lams for t in turns] + [(p, t, True) for p in lams for t in turns if t]

    def _no_start_joints(self, capture, seed: Seed) -> str | None:
        """Why the capture has no start joints, or None: an arm that ``robot_state.json`` does
        not give falls back to the demo's first keypose, whose joints must then fit the arm."""
        rec = capture.robot_joints or {}
        for a in ARMS:
            q = seed.demo.keyposes[0].arm(a).joints
            n = self.checker.robot.arms[a].n
            if a.value not in rec and q is not None and len(q) != n:
                where = seed.demo.path / "demo.json" if seed.demo.path is not None else "demo.json"
                return (f"the capture has no start joints of the {a.value} arm (no robot_state.json entry) and "
                        f"{where}: field 'keyposes[0].{a.value}.joints' has {len(q)} values, the arm has {n} "
                        "joints: record robot_state.json or fix the demo's joints")
        return None

    def _start_joints(self, capture, seed: Seed) -> dict[str, np.ndarray]:
        """Where the arms stood when the scene was captured (:func:`~.seed.start_joints`)."""
        return start_joints(self.checker.robot, capture.robot_joints, seed)

    def _start_keypose(self, q_start: dict[str, np.ndarray]):
        """The episode's start state: FK of the start joints, grippers open."""
        robot = self.checker.robot
        arms = [ArmState(robot.fk(a, q_start[a.value]), 0, q_start[a.value]) for a in ARMS]
        return Keypose(0.0, arms[0], arms[1])

    @staticmethod
    def _rebase(seed: Seed, name: str, pose: ObjectPose) -> ObjectPose:
        spec = next(s for s in seed.object_specs if s.name == name)
        if spec.symmetry != "axial":
            return pose
        return ObjectPose(follow_reference_yaw(pose.T_world_obj, seed.poses[name].T_world_obj), pose.size)
