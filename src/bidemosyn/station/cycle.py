"""One station cycle: capture -> perceive -> align -> validate -> save.

The capture is written as a capture dir under ``RUN_DIR/captures`` (under a hidden name)
while the capture, as the pipeline reads it back from that dir, is perceived once: that
perception gives the objects' cells and yaws (``grid``, ``cell``, ``yaw_deg`` in
``meta.json``, written before the dir is renamed into place), the page's view of the scene
and the pipeline's perceive stage. :meth:`Synthesizer.run`
(synthesize's own per-capture pipeline) then turns it into an episode or a rejection, and
the dataset writer stores it and appends its journal line, exactly as ``bidemosyn
synthesize`` does on the same dir.
"""

from __future__ import annotations

import shutil
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import replace
from typing import Any, NamedTuple

from ..capture import Capture, as_saved
from ..errors import BiDemoSynError
from ..readers import read_json
from .dataset_run import DatasetRun
from .detect import SceneView, view_of_perception
from .sources.base import Grab


class CycleResult(NamedTuple):
    """What one cycle did: the ``capture`` dir name, ``accepted``, the rejection's ``stage``,
    ``reason`` and ``detail``, the objects' ``cells`` and ``timing_ms`` per step
    (``perceive``; ``save``: the capture dir's writing that outlasted the perception;
    ``pipeline``, ``write``, ``total``;
    the station adds ``grab``, the source's capture, and ``wait``, for the perception thread).
    Not in :meth:`to_json`: the pipeline's ``outcome`` (the
    :class:`~bidemosyn.dataset.Episode` or :class:`~bidemosyn.dataset.Rejection` handed to
    the writer), the ``saved`` capture as the pipeline read it, and the page's ``view`` of it."""

    capture: str
    accepted: bool
    stage: str | None
    reason: str | None
    detail: str
    cells: dict[str, int]
    timing_ms: dict[str, float]
    outcome: Any = None
    saved: Capture | None = None
    view: SceneView | None = None

    def to_json(self) -> dict[str, Any]:
        doc = self._asdict()
        for key in ("outcome", "saved", "view"):
            doc.pop(key)
        return doc


def capture_meta(run: DatasetRun, meta: dict[str, Any], view: SceneView, kind: str) -> dict[str, Any]:
    """The capture's ``meta.json``: the source's meta, the grid, each object's cell (an
    object outside its zone has none) and ``yaw_deg``, the yaw of its set (degrees from the
    demo's) it stands at (an object off its yaws has none), and the source kind."""
    cells = {n: c for n, c in view.cells().items() if c is not None}
    doc = dict(meta)
    doc["grid"] = run.grid
    if cells:
        doc["cell"] = next(iter(cells.values())) if len(run.zones) == 1 else cells
    else:
        doc.pop("cell", None)
    pairs = run.coverage.pairs(view.cells(), view.yaw_devs())
    yaws = {n: run.yaws_deg[n][p[1]] for n, p in pairs.items() if p is not None}
    if yaws:
        doc["yaw_deg"] = yaws
    else:
        doc.pop("yaw_deg", None)
    doc["station"] = {"source": kind}
    return doc


def run_cycle(run: DatasetRun, grab: Grab, kind: str) -> CycleResult:
    """Save ``grab`` as a new capture dir of ``run``, perceive it once, run the pipeline on
    it (the capture as read back, that perception) and store the outcome.

    The capture dir's files are written on a thread of their own while the capture, as
    :func:`~bidemosyn.capture.load_capture` would read it back
    (:func:`~bidemosyn.capture.as_saved`), is perceived; the dir is renamed into place with
    its ``meta.json`` before the pipeline runs."""
    from .capture_dir import publish_capture_dir, stage_capture_dir

    t0 = time.perf_counter()
    timing: dict[str, float] = {}

    def lap(step: str, since: float) -> float:
        now = time.perf_counter()
        timing[step] = round((now - since) * 1000, 1)
        return now

    cap = grab.capture
    name = run.new_name(grab.name)
    final = run.captures / name
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="station-capture-dir") as pool:
        staging = pool.submit(stage_capture_dir, cap, final, grab.files)
        try:
            loaded = as_saved(cap, final)  # the pixels and depth (mm) the pipeline reads from the dir
            try:
                seen = run.synth.perceive(loaded)
                view = view_of_perception(seen, loaded, run.seed, run.zones)
            except BiDemoSynError as exc:  # the pipeline perceives again and records the rejection
                seen, view = None, SceneView({}, str(exc))
            t = lap("perceive", t0)
            meta = capture_meta(run, cap.meta, view, kind)
            tmp = staging.result()
        except BaseException:
            _discard(staging)
            raise
    t = lap("save", t)  # the part of the dir's writing the perception did not hide
    try:
        path = publish_capture_dir(tmp, final, meta)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)  # never a half-made capture dir left behind
        raise
    saved = replace(loaded, meta=read_json(path / "meta.json"), path=path)  # as load_capture(path) reads it
    item = run.synth.run_capture(saved, seen=seen)
    t = lap("pipeline", t)
    record = run.writer.add(item)
    run.coverage.add(record)
    lap("write", t)
    timing["total"] = round((time.perf_counter() - t0) * 1000, 1)
    cells = {n: c for n, c in view.cells().items() if c is not None}
    return CycleResult(name, bool(record["accepted"]), record.get("stage"), record.get("reason"),
                       str(record.get("detail") or ""), cells, timing, item, saved, view)


def _discard(staging: Future) -> None:
    """Remove the staged dir of a cycle that failed (once its writing has ended)."""
    try:
        tmp = staging.result()
    except BaseException:
        return
    shutil.rmtree(tmp, ignore_errors=True)
