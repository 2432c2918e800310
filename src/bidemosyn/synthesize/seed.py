"""Seed demos: a demo dir made ready for synthesis (deconstructed and perceived once).

With several seeds (few-shot, section A4), each capture uses the seed whose objects are
closest in pose and size (:func:`select_seed`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..align import ObjectPose
from ..capture import load_capture
from ..deconstruct import Deconstruction, deconstruct
from ..demo import Demonstration, load_demo
from ..errors import InputError
from ..geometry import make_T, rotation_angle
from ..deconstruct.collision_hook import collision_hook_for
from ..perception import perceive
from ..perception.specs import specs_for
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
    """

    demo: Demonstration
    spec: TaskSpec | None
    deco: Deconstruction
    object_specs: list
    estimates: dict
    poses: dict[str, ObjectPose]

    @property
    def name(self) -> str:
        return self.demo.path.name if self.demo.path is not None else self.demo.task


def load_seed(demo_dir: str | Path, *, segmenter: str | None = None, workcell=None, seed: int = 0) -> Seed:
    """Load, deconstruct and perceive a demo dir. Its ``observation/`` capture is required."""
    demo = load_demo(demo_dir)
    spec = find_task_spec(demo_dir)
    if demo.observation_dir is None:
        raise InputError(
            "synthesis needs the demo's first frame: expected an observation/ capture dir", Path(demo_dir)
        )
    hook, _ = collision_hook_for(demo)
    deco = deconstruct(demo, spec=spec, collision_free=hook)
    specs = specs_for(demo, spec)
    seg = segmenter or (spec.segmenter if spec is not None else "classic")
    estimates = perceive(load_capture(demo.observation_dir), specs, seg, workcell=workcell, seed=seed)
    poses = {n: ObjectPose(e.T_world_obj, np.asarray(e.size)) for n, e in estimates.items()}
    return Seed(demo, spec, deco, specs, estimates, poses)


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
