"""Capture dirs from the peer's own scene samplers (``sample_box_pose``,
``sample_insertion_pose``) plus a yaw about the vertical, objects settled, RGB-D from the
top camera, the arms at the peer's start pose (``robot_state.json``) and the settled true
poses in ``gt.json`` (evaluation only: the pipeline never reads it)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...capture import Capture, save_capture
from ...readers import write_json_atomic
from .physics import PeerScene, yawed
from .render import TopCamera, camera_model
from .tasks import PeerTask


def sample_poses(task: PeerTask, seed: int, yaw_deg: float) -> dict[str, np.ndarray]:
    """The peer sampler's poses for ``seed``, each object turned by a yaw uniform in
    ±``yaw_deg`` (its own stream, seeded by ``seed``; 0 leaves the sampler's poses)."""
    poses = task.sample(seed)
    if yaw_deg > 0:
        rng = np.random.default_rng([seed, 20])
        poses = {k: yawed(p, float(np.deg2rad(rng.uniform(-yaw_deg, yaw_deg)))) for k, p in poses.items()}
    return poses


def ground_truth(scene: PeerScene) -> dict[str, Any]:
    """``gt.json``: every object's settled pose7, instance and size (l, w, h)."""
    return {"objects": {o.name: {"pose": scene.object_pose(o.name).tolist(), "instance": o.body,
                                 "size": list(o.size)} for o in scene.task.objects}}


def read_ground_truth(directory: str | Path) -> dict[str, np.ndarray]:
    """Object name -> settled pose7 from a capture dir's ``gt.json``."""
    from ...readers import read_json

    gt = read_json(Path(directory) / "gt.json")
    return {k: np.asarray(v["pose"], float) for k, v in gt["objects"].items()}


def write_capture(scene: PeerScene, camera: TopCamera, directory: str | Path, meta: dict[str, Any]) -> Path:
    """Render the scene as it stands into a capture dir (depth as uint16 mm PNG)."""
    import mujoco

    mujoco.mj_forward(scene.model, scene.data)
    rgb, depth = camera.render(scene.data)
    joints = {arm: scene.joints(arm) for arm in ("left", "right")}
    cap = Capture(rgb, depth, camera_model(scene.model, scene.data), dict(meta), joints)
    d = save_capture(cap, directory)
    write_json_atomic(d / "gt.json", ground_truth(scene))
    return d


def write_captures(task: PeerTask, out: str | Path, count: int, seed: int, yaw_deg: float = 0.0,
                   progress: Any = None) -> list[Path]:
    """``count`` capture dirs ``<out>/<task>_<i>``: sampler seed ``seed + i``."""
    out = Path(out)
    scene = PeerScene(task)
    camera = TopCamera(scene.model)
    dirs = []
    try:
        for i in range(count):
            s = seed + i
            scene.reset(sample_poses(task, s, yaw_deg))
            scene.settle()
            meta = {"task": task.name, "peer": "gym-aloha", "sampler_seed": s, "yaw_deg": yaw_deg}
            dirs.append(write_capture(scene, camera, out / f"{task.name}_{i:04d}", meta))
            if progress is not None:
                progress(i + 1, count)
    finally:
        camera.close()
    return dirs
