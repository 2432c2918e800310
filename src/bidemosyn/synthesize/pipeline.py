"""One capture in, one episode or one rejection out.

Stages, each timed (``timing_ms``) and each a possible rejection stage:
``load`` (read and validate the capture dir), ``perceive`` (segment, pose, box),
``align`` (Eq. 11 and 12, recombination), ``ik`` (reachability, joint limits,
singularity), ``collision`` / ``plan`` (collision-free segments, RRT-Connect where the
straight one collides), ``sample`` (the episode's object point cloud).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..align import AlignParams, ObjectPose, align_keyposes, identity_alignment
from ..capture import load_capture
from ..errors import BiDemoSynError
from ..geometry import T_to_pose7
from .seed import Seed, follow_reference_yaw, select_seed
from .validate import DENSE_DT, TrajectoryChecker


@dataclass(frozen=True)
class SynthesisConfig:
    """Settings of a synthesis run.

    Attributes:
        lam: λ of Eq. 12.
        align: False for the ``--no-align`` ablation (demo keyposes unchanged).
        points: points per episode cloud (FPS).
        seed: seed of every random choice (perception RANSAC, FPS, planning).
        segmenter: perception backend, or None for the task spec's.
    """

    lam: float = 1.0
    align: bool = True
    points: int = 1024
    seed: int = 0
    segmenter: str | None = None

    def __post_init__(self) -> None:
        AlignParams(lam=self.lam)  # validates λ
        if self.points < 16:
            raise ValueError(f"points must be at least 16, got {self.points}")


class Synthesizer:
    """Turns capture dirs into episodes; build one per worker process."""

    def __init__(self, seeds: Sequence[Seed], workcell, config: SynthesisConfig = SynthesisConfig()):
        from ..robot import RobotModel

        if not seeds:
            raise ValueError("at least one seed demo is needed")
        self.seeds, self.workcell, self.config = list(seeds), workcell, config
        self.checker = TrajectoryChecker(RobotModel.from_workcell(workcell))
        self.align_params = AlignParams(lam=config.lam)

    def run(self, capture_dir: str | Path):
        """An :class:`~bidemosyn.dataset.Episode` or a :class:`~bidemosyn.dataset.Rejection`."""
        from ..dataset import Episode, Rejection, fps_sample
        from ..perception import perceive

        name = Path(capture_dir).name
        timing: dict[str, float] = {}
        clock = [time.perf_counter()]

        def lap(stage: str) -> None:
            now = time.perf_counter()
            timing[stage] = round((now - clock[0]) * 1000, 3)
            clock[0] = now

        def reject(stage: str, reason: str, detail: str = "", objects=None, meta=None):
            lap(stage)
            return Rejection(name, stage, reason, detail, objects or {}, dict(timing), meta or {})

        try:
            capture = load_capture(capture_dir)
        except BiDemoSynError as exc:
            return reject("load", "unreadable-capture", str(exc))
        lap("load")
        meta = dict(capture.meta)
        seed = self.seeds[0]
        seg = self.config.segmenter or (seed.spec.segmenter if seed.spec is not None else "classic")
        try:
            est = perceive(capture, seed.object_specs, seg, reference=seed.estimates, workcell=self.workcell, seed=self.config.seed)
        except BiDemoSynError as exc:
            return reject("perceive", "object-not-found", str(exc), meta=meta)
        poses = {n: ObjectPose(e.T_world_obj, np.asarray(e.size)) for n, e in est.items()}
        if len(self.seeds) > 1:
            seed = self.seeds[select_seed(self.seeds, poses)]
            poses = {n: self._rebase(seed, n, p) for n, p in poses.items()}
        meta["seed_demo"] = seed.name
        objects = {
            n: {"pose": T_to_pose7(p.T_world_obj).tolist(), "T_demo_capture": (p.T_world_obj @ np.linalg.inv(seed.poses[n].T_world_obj)).tolist()}
            for n, p in poses.items()
        }
        lap("perceive")
        if self.config.align:
            try:
                keyposes = align_keyposes(seed.demo.keyposes, seed.deco, seed.poses, poses, self.align_params)
            except KeyError as exc:
                return reject("align", "missing-anchor", str(exc), objects, meta)
        else:
            keyposes = identity_alignment(seed.demo.keyposes)
        lap("align")
        q_start = _start_joints(seed)
        boxes = {n: (p.T_world_obj, p.size) for n, p in poses.items()}
        res = self.checker.check(keyposes, seed.deco, boxes, q_start)
        if not res.ok:
            return reject(res.stage, res.reason, res.detail, objects, meta)
        lap("validate")
        cloud = np.concatenate(
            [np.hstack([e.points, np.asarray(e.colors, np.float32) / 255.0]) for e in est.values()]
        ).astype(np.float32)
        cloud = fps_sample(cloud, self.config.points, seed=self.config.seed)
        lap("sample")
        return Episode(
            capture=name,
            task=seed.demo.task,
            point_cloud=cloud,
            keyposes=res.keyposes,
            dense_joints=res.dense,
            dense_gripper=res.dense_gripper,
            dense_dt=DENSE_DT,
            objects=objects,
            meta={**meta, "planned_segments": res.planned},
            timing_ms=dict(timing),
        )

    @staticmethod
    def _rebase(seed: Seed, name: str, pose: ObjectPose) -> ObjectPose:
        spec = next(s for s in seed.object_specs if s.name == name)
        if spec.symmetry != "axial":
            return pose
        return ObjectPose(follow_reference_yaw(pose.T_world_obj, seed.poses[name].T_world_obj), pose.size)


def _start_joints(seed: Seed) -> dict[str, np.ndarray] | None:
    """The demo's recorded start joints, when demo.json has them."""
    k0 = seed.demo.keyposes[0]
    if k0.left.joints is None or k0.right.joints is None:
        return None
    return {"left": np.asarray(k0.left.joints), "right": np.asarray(k0.right.joints)}
