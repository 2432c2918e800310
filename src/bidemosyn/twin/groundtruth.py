"""Twin-only ground truth and capture dirs: ``gt.json``, ``meta.json``, ``robot_state.json``.

``gt.json`` = ``{"objects": {name: {"pose": pose7, "instance": str, "size": [l, w, h]}}}``,
recorded after the objects have settled, plus, in a scene with distractors,
``"distractors": {name: {"pose", "instance", "size", "colour"}}``. The synthesis pipeline
never reads it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..readers import read_json, write_json_atomic
from ..capture import save_capture
from ..errors import InputError
from ..geometry import T_to_pose7
from .distractors import Distractor, distractors_from_meta
from .scene import ObjectPlacement, Scene
from .sensors import SensorModel, sense_capture


def ground_truth(scene: Scene) -> dict[str, Any]:
    """The ``gt.json`` document of the scene as it is now."""
    doc: dict[str, Any] = {"objects": {
        name: {"pose": T_to_pose7(scene.object_pose(name)).tolist(), "instance": h.instance.name,
               "size": [float(v) for v in h.instance.size]}
        for name, h in scene.objects.items()
    }}
    if scene.distractors:
        doc["distractors"] = {
            name: {"pose": T_to_pose7(scene.body_pose(h.body)).tolist(), "instance": h.instance.name,
                   "size": [float(v) for v in h.instance.size], "colour": h.instance.colour}
            for name, h in scene.distractors.items()
        }
    return doc


def write_capture_dir(scene: Scene, directory: str | Path, meta: dict[str, Any],
                      sensor: SensorModel | None = None) -> Path:
    """Render the scene and write a complete twin capture dir (with ``gt.json``). With a
    ``sensor`` the capture is what that model records (:func:`~.sensors.sense_capture`, the
    model and its parameters in ``meta.json``); without one, the clean render."""
    capture = sense_capture(scene, sensor, meta)
    d = save_capture(capture, directory)
    write_json_atomic(d / "gt.json", ground_truth(scene))
    return d


class SceneArgs(NamedTuple):
    """What rebuilds a twin scene: the ``task`` name, ``instances`` (object -> instance name),
    ``placement`` (object -> :class:`~.scene.ObjectPlacement`), the ``platform`` (workcell)
    and the ``distractors`` around the task objects."""

    task: str
    instances: dict[str, str]
    placement: dict[str, ObjectPlacement]
    platform: str
    distractors: tuple[Distractor, ...] = ()


def scene_args_from_meta(meta: dict[str, Any], where: Path | None = None) -> SceneArgs:
    """The :class:`SceneArgs` (task, instances, placement, platform) from a twin capture's ``meta.json`` contents."""
    missing = [k for k in ("task", "instances", "placement") if k not in meta]
    if missing:
        raise InputError(f"not a twin capture's meta: missing {', '.join(missing)}", where)
    placement = {n: ObjectPlacement(*map(float, v)) for n, v in meta["placement"].items()}
    return SceneArgs(str(meta["task"]), {n: str(v) for n, v in meta["instances"].items()}, placement,
                     str(meta.get("platform", "primary")), distractors_from_meta(meta.get("distractors"), where))


def scene_args_from_capture(directory: str | Path) -> SceneArgs:
    """The :class:`SceneArgs` (task, instances, placement, platform) that rebuild the scene of a twin capture dir."""
    d = Path(directory)
    meta = read_json(d / "meta.json")
    if not isinstance(meta, dict) or "task" not in meta:
        raise InputError("not a twin capture: meta.json lacks 'task'", d / "meta.json")
    if "instances" in meta and "placement" in meta:
        return scene_args_from_meta(meta, d / "meta.json")
    gt = read_json(d / "gt.json")
    objects = gt.get("objects") if isinstance(gt, dict) else None
    if not isinstance(objects, dict):
        raise InputError("expected an 'objects' mapping", d / "gt.json", "objects")
    instances = {n: str(o["instance"]) for n, o in objects.items()}
    placement = {n: _settled_placement(o["pose"]) for n, o in objects.items()}  # no placement recorded
    clutter = gt.get("distractors") or {}
    distractors = distractors_from_meta(
        {n: {"instance": o["instance"], "colour": o.get("colour"), "placement": list(_settled_placement(o["pose"]))}
         for n, o in clutter.items()}, d / "gt.json")
    return SceneArgs(str(meta["task"]), instances, placement, str(meta.get("platform", "primary")), distractors)


def _settled_placement(pose7: Any) -> ObjectPlacement:
    """The placement (position and yaw about z) of a settled pose ``[x, y, z, qw, qx, qy, qz]``."""
    x, y, _, qw, qx, qy, qz = (float(v) for v in pose7)
    return ObjectPlacement(x, y, float(np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))))

