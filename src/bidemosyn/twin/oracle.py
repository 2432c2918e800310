"""The oracle: re-target the scripted demo with ground-truth object poses and execute it.

Each keypose of the script carries, per arm, an :class:`~bidemosyn.twin.tasks.base.Anchor`:
``object`` keyposes follow their object by Eq. 11 (``T_demo_capture @ T_world_tcp``),
``world`` keyposes stay, and task-specific anchors correct for instance geometry (e.g. the
cap socket meeting another marker's tip). A scene succeeds when the execution reports no
failure and the task's physical checker says yes. ``replay`` runs the script unchanged:
the negative control.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, NamedTuple

import numpy as np

from ..demo import Arm, ArmState, Keypose
from ..geometry import T_inv, make_T, rot_z
from .clearance import ObjectClearance
from .executor import ExecutionResult, collision_world, execute, ik_solver
from .sampler import SceneSpec
from .scene import Scene, build_scene
from .symmetry import SYMMETRY_YAWS_DEG, symmetry_yaws
from .tasks import get_task
from .tasks.base import Anchor, Script, Task


class DemoReference(NamedTuple):
    """The scripted demo in the default scene: its script, object poses and instances."""

    script: Script
    gt: dict[str, np.ndarray]
    instances: dict[str, str]


@lru_cache(maxsize=8)
def demo_reference(task_name: str, platform: str = "primary") -> DemoReference:
    """Build the default scene of a task (once per process) and script its demo."""
    task = get_task(task_name)
    scene = build_scene(task, platform=platform)
    return DemoReference(task.script(scene), {n: scene.object_pose(n) for n in scene.objects}, scene.instances)




def retarget(task: Task, ref: DemoReference, scene: Scene) -> list[Keypose]:
    """The demo's keyposes re-targeted to the objects of ``scene`` (ground truth).

    The yaw of an axially symmetric object about its own axis is not part of its pose (no
    camera sees it), so for such objects the oracle picks the first yaw of
    ``SYMMETRY_YAWS_DEG`` for which the arm's object-anchored keyposes are reachable and free
    of self-collision, and the motion through them (the straight joint-space segments the
    executor follows) keeps clear of the scene's other objects (:mod:`.clearance`); 0 (plain
    Eq. 11) when it is, or when none is."""
    yaw = {o.name: _feasible_yaw(task, ref, scene, o.name) for o in task.objects if o.symmetry == "axial"}
    out = []
    for k, (anc_l, anc_r) in zip(ref.script.keyposes, ref.script.anchors):
        states = []
        for arm, anc in (("left", anc_l), ("right", anc_r)):
            T = _anchor_T(task, ref, scene, anc, yaw.get(anc.name, 0.0) if anc.kind == "object" else 0.0)
            st = k.arm(arm)
            states.append(ArmState(T @ st.T_world_tcp, st.gripper))
        out.append(Keypose(k.t, states[0], states[1]))
    return out


def _anchor_T(task: Task, ref: DemoReference, scene: Scene, anc: Any, yaw: float) -> np.ndarray:
    T = task.retarget_anchor(anc, ref.gt, scene, ref.instances)
    if yaw:  # turn the object frame about its own (vertical) axis: T_obj_cap @ Rz(yaw) @ T_obj_cap^-1
        T_obj = scene.object_pose(anc.name)
        T = T_obj @ make_T(rot_z(yaw)) @ T_inv(T_obj) @ T
    return T


def _feasible_yaw(task: Task, ref: DemoReference, scene: Scene, name: str) -> float:
    solver = ik_solver(scene)
    world = collision_world(scene)
    others = ObjectClearance(scene, solver.robot, exclude=name)
    arm = task.object(name).arm.value
    side = 0 if arm == "left" else 1
    steps = [k.arm(arm) for k, anc in zip(ref.script.keyposes, ref.script.anchors) if anc[side] == ("object", name)]
    grip0 = int(round(scene.data.ctrl[scene.arms[arm].gripper]))
    for deg in symmetry_yaws(scene.objects[name].instance, scene.workcell.arms[arm].gripper_max_opening):
        T = _anchor_T(task, ref, scene, task_anchor(name), np.deg2rad(deg))
        q, grip, ok = scene.joints(arm), grip0, True
        for st in steps:  # the gripper changes once a keypose is reached, so segments move with the previous one
            res = solver.solve(arm, T @ st.T_world_tcp, q)
            if (not res.success or not world.is_free({Arm(arm): res.q})
                    or not others.segment_clear(arm, q, np.asarray(res.q, float), grip)):
                ok = False
                break
            q, grip = np.asarray(res.q, float), st.gripper
        if ok:
            return float(np.deg2rad(deg))
    return 0.0


def task_anchor(name: str) -> Any:
    return Anchor("object", name)


class CellOutcome(NamedTuple):
    spec: SceneSpec
    result: ExecutionResult


@dataclass
class OracleReport:
    """Outcome of an oracle (or negative-control) sweep."""

    task: str
    outcomes: list[CellOutcome] = field(default_factory=list)

    @property
    def cells(self) -> int:
        return len(self.outcomes)

    @property
    def succeeded(self) -> int:
        return sum(bool(o.result.success) for o in self.outcomes)

    @property
    def rate(self) -> float:
        return self.succeeded / self.cells if self.cells else 0.0

    def to_json(self) -> dict[str, Any]:
        failures: dict[str, int] = {}
        for o in self.outcomes:
            if not o.result.success:
                key = o.result.reason or "task not achieved"
                failures[key] = failures.get(key, 0) + 1
        return {"task": self.task, "cells": self.cells, "succeeded": self.succeeded, "rate": self.rate,
                "failures": failures}


def run_scene(task: Task, spec: SceneSpec, keyposes_for: Callable[[Scene], Sequence[Keypose]],
              platform: str = "primary") -> ExecutionResult:
    """Build the scene of ``spec`` (its distractors included), execute ``keyposes_for(scene)``
    and check success."""
    scene = build_scene(task, spec.instances, spec.placement, platform=platform, distractors=spec.distractors)
    res = execute(scene, keyposes_for(scene))
    return res._replace(success=res.ok and task.check_success(scene))


def sweep(task: Task, specs: Sequence[SceneSpec], *, unchanged: bool = False, platform: str = "primary",
          progress: Callable[[int], None] | None = None) -> OracleReport:
    """Run the oracle over ``specs``; with ``unchanged`` replay the demo as it is (negative control)."""
    ref = demo_reference(task.name, platform)
    report = OracleReport(task.name)
    for spec in specs:
        fn = (lambda s: ref.script.keyposes) if unchanged else (lambda s: retarget(task, ref, s))
        report.outcomes.append(CellOutcome(spec, run_scene(task, spec, fn, platform)))
        if progress is not None:
            progress(1)
    return report


def success_map(report: OracleReport, task: Task, path: str) -> None:
    """Write a PNG of the success rate per grid cell (of the first object's region)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = task.grid
    ok = np.zeros(g.cells)
    n = np.zeros(g.cells)
    for o in report.outcomes:
        n[o.spec.cell] += 1
        ok[o.spec.cell] += bool(o.result.success)
    rate = np.where(n > 0, ok / np.maximum(n, 1), np.nan).reshape(g.rows, g.cols)
    fig, ax = plt.subplots(figsize=(1.2 * g.cols + 1.5, 1.0 * g.rows + 1))
    im = ax.imshow(rate, origin="lower", vmin=0, vmax=1, cmap="RdYlGn")
    for r in range(g.rows):
        for c in range(g.cols):
            i = r * g.cols + c
            ax.text(c, r, f"{int(ok[i])}/{int(n[i])}", ha="center", va="center", fontsize=8)
    ax.set_xticks(range(g.cols))
    ax.set_yticks(range(g.rows))
    ax.set_xlabel("column (world x)")
    ax.set_ylabel("row (world y)")
    ax.set_title(f"{task.name}: oracle {report.succeeded}/{report.cells} ({report.rate:.0%})")
    fig.colorbar(im, ax=ax, label="success rate")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
