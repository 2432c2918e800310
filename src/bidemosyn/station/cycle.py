"""One station cycle: capture -> perceive -> align -> validate -> save.

The capture is written as a capture dir under ``RUN_DIR/captures`` with its cells in
``meta.json`` (``grid``, ``cell``), then :meth:`Synthesizer.run` (synthesize's own per-capture
pipeline) turns it into an episode or a rejection, and the dataset writer stores it and
appends its journal line, exactly as ``bidemosyn synthesize`` does.
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any, NamedTuple

from .dataset_run import DatasetRun
from .detect import SceneView, view_scene
from .sources.base import Grab


class CycleResult(NamedTuple):
    """What one cycle did: the ``capture`` dir name, ``accepted``, the rejection's ``stage``,
    ``reason`` and ``detail``, the objects' ``cells`` and ``timing_ms`` per step (``grab``,
    ``view``, ``save``, ``pipeline``, ``write``, ``total``)."""

    capture: str
    accepted: bool
    stage: str | None
    reason: str | None
    detail: str
    cells: dict[str, int]
    timing_ms: dict[str, float]

    def to_json(self) -> dict[str, Any]:
        return self._asdict()


def capture_meta(run: DatasetRun, meta: dict[str, Any], view: SceneView, kind: str) -> dict[str, Any]:
    """The capture's ``meta.json``: the source's meta, the grid and each object's cell (an
    object outside its zone has none), and the source kind."""
    cells = {n: c for n, c in view.cells().items() if c is not None}
    doc = dict(meta)
    doc["grid"] = run.grid
    if cells:
        doc["cell"] = next(iter(cells.values())) if len(run.zones) == 1 else cells
    else:
        doc.pop("cell", None)
    doc["station"] = {"source": kind}
    return doc


def run_cycle(run: DatasetRun, grab: Grab, kind: str, view: SceneView | None = None) -> CycleResult:
    """Save ``grab`` as a new capture dir of ``run``, run the pipeline on it and store the
    outcome. ``view`` is the capture's perception for the cells (computed when None)."""
    t0 = time.perf_counter()
    timing: dict[str, float] = {}

    def lap(step: str, since: float) -> float:
        now = time.perf_counter()
        timing[step] = round((now - since) * 1000, 1)
        return now

    t = t0
    if view is None:
        seg = run.synthesis.segmenter or (run.seed.spec.segmenter if run.seed.spec is not None else "classic")
        view = view_scene(grab.capture, run.seed, run.workcell, run.zones, seg, run.synthesis.seed)
    t = lap("view", t)
    cap = grab.capture
    meta = capture_meta(run, cap.meta, view, kind)
    name = run.new_name(grab.name)
    path = run.write_capture(replace(cap, meta=meta), name, grab.files)
    t = lap("save", t)
    item = run.synth.run(path)
    t = lap("pipeline", t)
    record = run.writer.add(item)
    run.coverage.add(record)
    lap("write", t)
    timing["total"] = round((time.perf_counter() - t0) * 1000, 1)
    cells = {n: c for n, c in view.cells().items() if c is not None}
    return CycleResult(name, bool(record["accepted"]), record.get("stage"), record.get("reason"),
                       str(record.get("detail") or ""), cells, timing)
