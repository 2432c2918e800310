"""A one-shot demo dir of a peer task: the scripted keyposes at one sampled scene, solved
through the ``aloha`` IK and executed once in the peer's physics (its reward reported).

``demo.json`` (workcell ``aloha``), ``task.yaml`` (every object category ``box``, the
classic segmenter) and ``observation/``: the capture of the scene before the demo
(rgb.png, depth.png, camera.json, robot_state.json, gt.json).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import yaml

from ...demo import Arm, DemoObject, Demonstration, save_demo
from ...readers import write_text_atomic
from .capture import sample_poses, write_capture
from .execute import Execution, execute
from .keyposes import WORKCELL, KeyposeSolver, joint_waypoints
from .physics import PeerScene
from .render import TopCamera
from .scripted import script_keyposes
from .tasks import PeerTask

PROMPTS = {"peg": "red peg", "socket": "blue socket", "box": "red cube"}


class DemoResult(NamedTuple):
    path: Path
    keyposes: int
    execution: Execution


def task_yaml(task: PeerTask) -> str:
    doc = {"format": "bidemosyn.task/1", "task": task.name, "segmenter": "classic",
           "objects": {o.name: {"category": o.category, "symmetry": "none", "rests": "upright"} for o in task.objects}}
    return yaml.safe_dump(doc, sort_keys=False)


def write_demo(task: PeerTask, out: str | Path, seed: int = 0, solver: KeyposeSolver | None = None) -> DemoResult:
    """Write the demo dir of ``task`` at the peer sampler's scene ``seed`` (no yaw)."""
    out = Path(out)
    scene = PeerScene(task)
    scene.reset(sample_poses(task, seed, 0.0))
    scene.settle()
    camera = TopCamera(scene.model)
    try:
        write_capture(scene, camera, out / "observation", {"task": task.name, "peer": "gym-aloha", "sampler_seed": seed})
    finally:
        camera.close()
    solver = solver or KeyposeSolver()
    keyposes = solver.solve(script_keyposes(task.name, scene.object_poses()))
    objects = [DemoObject(o.name, PROMPTS.get(o.name, o.name), Arm(o.arm)) for o in task.objects]
    save_demo(Demonstration(task.name, WORKCELL, objects, keyposes), out)
    write_text_atomic(out / "task.yaml", task_yaml(task))
    q, g = joint_waypoints(keyposes)
    return DemoResult(out, len(keyposes), execute(scene, q, g))
