"""Judge a dataset in the peer's physics, beside the ground-truth oracle and the unchanged
demo on the same scenes.

For every capture dir (with ``gt.json``) of ``captures``, the scene is rebuilt with the
objects at their true settled poses and the arms at the peer's start pose, and three plans
run through the same executor (:mod:`.execute`), each judged by the peer's reward:

* ``synthesized``: the dataset's accepted episode of that capture (its keyposes' joints and
  dense trajectory, planned detours included); a rejected capture has none;
* ``oracle``: the scripted keyposes at the true poses, through IK (:mod:`.scripted`);
* ``unchanged``: the demo's own keyposes and joints (negative control).
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ...dataset.reader import open_dataset
from ...demo import load_demo
from ...errors import InputError
from ...readers import read_json
from ...twin.replay import episode_via
from .capture import read_ground_truth
from .execute import Execution, execute
from .keyposes import KeyposeSolver, ScriptIKError, joint_waypoints
from .physics import PeerScene
from .scripted import script_keyposes
from .tasks import get_peer_task


def _episode_plan(ep: Any) -> tuple[np.ndarray, np.ndarray, list]:
    joints = np.asarray(ep.joints, float)
    return joints.reshape(len(joints), -1), np.asarray(ep.gripper, float), episode_via(joints, ep.dense_joints)


def oracle_plan(task: str, gt: dict[str, np.ndarray], solver: KeyposeSolver) -> tuple[np.ndarray, np.ndarray]:
    """The scripted keyposes at the true poses, through IK (raises ScriptIKError)."""
    return joint_waypoints(solver.solve(script_keyposes(task, gt)))


def run_plan(scene: PeerScene, gt: dict[str, np.ndarray], plan: tuple) -> Execution:
    """Execute ``plan`` ((K, 12) joints, (K, 2) gripper[, via]) in the scene rebuilt at ``gt``."""
    scene.reset(gt)
    scene.settle(0.2)
    return execute(scene, *plan)


def _rate(n: int, d: int) -> float | None:
    return round(n / d, 4) if d else None


def replay(dataset: str | Path, captures: str | Path, demo: str | Path | None = None,
           progress: Callable[[int, int], None] | None = None) -> dict[str, Any]:
    """Success rates of the synthesized episodes, the oracle and the unchanged demo (JSON)."""
    dataset, captures = Path(dataset), Path(captures)
    info = read_json(dataset / "dataset.json") if (dataset / "dataset.json").is_file() else {}
    if demo is None:
        seeds = info.get("seeds") or []
        if not seeds:
            raise InputError("no --demo given and dataset.json names no seed demo", dataset / "dataset.json", "seeds")
        demo = seeds[0]
    d = load_demo(demo)
    task = get_peer_task(d.task)
    demo_plan = joint_waypoints(d.keyposes)
    episodes = {}
    report = read_json(dataset / "report.json") if (dataset / "report.json").is_file() else {}
    if report.get("accepted", 1):  # a run that accepted nothing builds no format to open
        with open_dataset(dataset) as ds:
            for i in range(len(ds)):
                ep = ds.episode(i)
                episodes[ep.capture] = _episode_plan(ep)
    dirs = sorted(p for p in captures.iterdir() if (p / "gt.json").is_file())
    scene, solver = PeerScene(task), KeyposeSolver()
    rows = []
    for n, cap in enumerate(dirs):
        gt = read_ground_truth(cap)
        row: dict[str, Any] = {"capture": cap.name, "accepted": cap.name in episodes}
        if cap.name in episodes:
            row["synthesized"] = run_plan(scene, gt, episodes[cap.name]).max_reward
        try:
            row["oracle"] = run_plan(scene, gt, oracle_plan(task.name, gt, solver)).max_reward
        except ScriptIKError as exc:
            row["oracle"], row["oracle_error"] = 0, str(exc)
        row["unchanged"] = run_plan(scene, gt, demo_plan).max_reward
        rows.append(row)
        if progress is not None:
            progress(n + 1, len(dirs))
    top = int(scene.reward.max_reward)
    ok = {k: [r for r in rows if r.get(k, -1) >= top] for k in ("synthesized", "oracle", "unchanged")}
    accepted = [r for r in rows if r["accepted"]]
    oracle_on_accepted = sum(r["oracle"] >= top for r in accepted)
    return {
        "task": task.name, "captures": len(rows), "accepted": len(accepted), "max_reward": top,
        "synthesized": {"episodes": len(accepted), "success": len(ok["synthesized"]),
                        "rate": _rate(len(ok["synthesized"]), len(accepted)),
                        "rate_over_captures": _rate(len(ok["synthesized"]), len(rows))},
        "oracle": {"scenes": len(rows), "success": len(ok["oracle"]), "rate": _rate(len(ok["oracle"]), len(rows)),
                   "rate_on_accepted": _rate(oracle_on_accepted, len(accepted))},
        "unchanged": {"scenes": len(rows), "success": len(ok["unchanged"]), "rate": _rate(len(ok["unchanged"]), len(rows))},
        "synthesized_over_oracle": _rate(len(ok["synthesized"]), oracle_on_accepted),
        "per_capture": rows,
    }
