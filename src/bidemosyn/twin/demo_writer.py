"""Write a task's scripted one-shot demo as a public demo dir.

The script is executed in the twin like kinesthetic teaching replayed by the robot: the
executor pauses at every keypose (``PAUSE`` seconds), a 20 Hz ``stream.npz`` logs both
TCPs and gripper commands, and ``demo.json`` records the measured TCP poses and joints at
the pauses. ``observation/`` is the first capture (with ``gt.json``); ``task.yaml`` carries
the category-level knowledge the pipeline may use.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import NamedTuple

import numpy as np
import yaml

from ..demo import ArmState, DemoObject, Demonstration, Keypose, Stream, save_demo
from ..errors import BiDemoSynError
from ..geometry import T_to_pose7
from .executor import ExecutionResult, ExecutorConfig, execute
from .groundtruth import write_capture_dir
from .scene import Scene, build_scene
from .sensors import SensorModel
from .tasks.base import Task

PAUSE = 0.5
STREAM_HZ = 20.0


class DemoWriteResult(NamedTuple):
    path: Path
    execution: ExecutionResult
    keyposes: int


class _Logger:
    """Collects the stream and the measured keyposes during execution."""

    def __init__(self, scene: Scene):
        self.scene = scene
        self.rows: list[tuple] = []
        self.keyposes: list[Keypose] = []
        self.next_t = scene.data.time

    def _grip(self, arm: str) -> int:
        return int(round(self.scene.data.ctrl[self.scene.arms[arm].gripper]))

    def chunk(self, scene: Scene) -> None:
        if scene.data.time + 1e-9 < self.next_t:
            return
        self.next_t += 1.0 / STREAM_HZ
        self.rows.append((scene.data.time, T_to_pose7(scene.tcp_pose("left")), self._grip("left"),
                          T_to_pose7(scene.tcp_pose("right")), self._grip("right")))

    def keypose(self, k: int, scene: Scene) -> None:
        states = [ArmState(scene.tcp_pose(a), self._grip(a), scene.joints(a)) for a in ("left", "right")]
        self.keyposes.append(Keypose(float(scene.data.time), *states))

    def stream(self) -> Stream:
        t, lp, lg, rp, rg = (np.array(c) for c in zip(*self.rows))
        return Stream(t - t[0], lp, lg.astype(int), rp, rg.astype(int))


def write_demo(task: Task, out: str | Path, platform: str = "primary",
               sensor: SensorModel | None = None) -> DemoWriteResult:
    """Script, execute and write the one-shot demo of ``task`` into ``out``; its
    ``observation/`` is recorded through ``sensor`` (default: the clean render)."""
    out = Path(out)
    scene = build_scene(task, platform=platform)
    meta = {"task": task.name, "platform": platform, "split": "id", "cell": None, "orientation": None,
            "instances": scene.instances, "demo": True,
            "placement": {n: [p.x, p.y, p.yaw] for n, p in scene.placement.items()}}
    write_capture_dir(scene, out / "observation", meta, sensor)
    script = task.script(scene)
    log = _Logger(scene)
    cfg = replace(ExecutorConfig(), hold=PAUSE)
    res = execute(scene, script.keyposes, cfg, on_chunk=log.chunk, on_keypose=log.keypose)
    res = res._replace(success=res.ok and task.check_success(scene))
    if not res.success:
        raise BiDemoSynError(f"the scripted {task.name} demo failed in the twin ({res.reason or 'task not achieved'}"
                             f"{': ' + res.detail if res.detail else ''}); this is a bug in the task script")
    t0 = log.rows[0][0]
    keyposes = [replace(k, t=k.t - t0) for k in log.keyposes]
    demo = Demonstration(
        task=task.name, workcell=platform,
        objects=[DemoObject(o.name, o.prompt, o.arm) for o in task.objects],
        keyposes=keyposes, stream=log.stream(),
        extra={"source": "bidemosyn twin (scripted kinesthetic demo)"},
    )
    save_demo(demo, out)
    (out / "task.yaml").write_text(yaml.safe_dump(task.task_yaml(), sort_keys=False))
    return DemoWriteResult(out, res, len(keyposes))
