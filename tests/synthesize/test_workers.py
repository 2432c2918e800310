"""Workers start from the parent's seeds: no seed perception, no GL context, no import on
a capture (the fork server preloaded them)."""

from __future__ import annotations

import sys

from bidemosyn.synthesize import SynthesisConfig
from bidemosyn.synthesize.run import _load_seeds, check_seeds
from bidemosyn.synthesize.workers import WorkerPool


def _probe(capture: str) -> tuple[str, int, list[str], bool, bool]:
    """Runs in a worker: one capture, then what the worker had to open or import."""
    from bidemosyn.perception import robot_mask
    from bidemosyn.synthesize import workers

    before = set(sys.modules)
    item = workers._work(capture)
    imported = sorted(set(sys.modules) - before)
    renderers = sum(len(m._renderers) for m in robot_mask._MASKERS.values())
    return type(item).__name__, renderers, imported, "scipy.optimize" in sys.modules, workers._WORKER is not None


def test_workers_reuse_the_parents_seeds_and_mask_render(twin_pouring):
    demo, captures = twin_pouring
    config = SynthesisConfig()
    check = check_seeds([demo])
    seeds = _load_seeds([demo], config, check)  # perceives the demo frame here, rendering its robot mask
    pool = WorkerPool(2, seeds, check.workcell, config)
    try:
        caps = sorted(str(p) for p in captures.iterdir())
        jobs = [pool.submit(_probe, c) for c in caps]
        outcomes = [j.result() for j in jobs]
        assert pool.cpu_seconds() > 0
    finally:
        pool.close()
    pool.close()  # twice is fine
    assert all(ready for *_, ready in outcomes)
    assert sum(kind == "PreparedEpisode" for kind, *_ in outcomes) >= 3
    # the captures share the demo frame's camera and joints: the render came with the seeds
    assert all(renderers == 0 for _, renderers, *_ in outcomes)
    # a worker's first capture imports nothing (scipy.spatial: 0.35 s of CPU per worker)
    assert [imported for _, _, imported, *_ in outcomes] == [[] for _ in outcomes]
    assert not any(scipy for *_, scipy, _ in outcomes)  # the segmenter's assignment needs no SciPy optimiser
