"""CPU per capture of the synthesis pipeline, stage by stage, in one process or in workers.

The stage clock of :class:`~bidemosyn.synthesize.pipeline.Synthesizer` reads CPU time here
(``time.process_time``) instead of wall time, so other jobs on the machine inflate the
figures much less than they inflate ``bench_synthesize.py``'s wall times. Uses the inputs
that ``bench_synthesize.py`` cached under ``--root``.

With ``--workers N`` the captures run in the worker processes of ``bidemosyn synthesize``
(:class:`~bidemosyn.synthesize.workers.WorkerPool`, the same start-up and messages), each
worker's stage clock reading its own CPU time; the figures then compare with one process:
what the workers add per capture beyond the work itself. Their start-up (fork server
imports, seeds, first capture) is reported apart.

    MUJOCO_GL=egl OPENBLAS_NUM_THREADS=1 python benchmarks/bench_capture_cpu.py --root ROOT [--first 0 --count 100] [--workers 2]
"""

from __future__ import annotations

import argparse
import hashlib
import time
import types
from collections import defaultdict
from pathlib import Path

import numpy as np


def _cpu_clock() -> None:
    """The pipeline's stage clock and ``prepare_episode``'s read this process's CPU time."""
    import bidemosyn.dataset.prepare as prepare
    import bidemosyn.synthesize.pipeline as pipeline

    pipeline.time = prepare.time = types.SimpleNamespace(perf_counter=time.process_time)


def _work_cpu(capture: str):
    """One capture in a worker (as ``bidemosyn synthesize`` runs it), its stages timed in CPU time."""
    from bidemosyn.synthesize import workers

    _cpu_clock()
    t = time.process_time()
    item = workers._work(capture)
    return item, (time.process_time() - t) * 1e3


def _in_process(root: Path, captures, config):
    import cv2

    from bidemosyn.dataset import Episode, prepare_episode
    from bidemosyn.synthesize.run import build_synthesizer

    cv2.setNumThreads(1)  # as in a worker
    _cpu_clock()
    synth = build_synthesizer([root / "demo"], config)
    t0 = time.process_time()
    for c in captures:
        item = synth.run(c)
        yield prepare_episode(item) if isinstance(item, Episode) else item
    print(f"one process: CPU {(time.process_time() - t0) * 1e3 / len(captures):.1f} ms per capture (prepare included)")


def _in_workers(root: Path, captures, config, workers: int):
    from bidemosyn.synthesize.run import _load_seeds, check_seeds, make_checker
    from bidemosyn.synthesize.workers import WorkerPool, _proc_cpu, prestart

    prestart()
    check = check_seeds([root / "demo"])
    seeds = _load_seeds([root / "demo"], config, check, make_checker(check.workcell, config))
    pool = WorkerPool(workers, seeds, check.workcell, config)
    try:
        pids = [p.pid for p in pool._pool._pool]
        start = sum(_proc_cpu(p) for p in pids)
        inner = []
        for item, ms in pool._pool.imap_unordered(_work_cpu, [str(c) for c in captures], chunksize=1):
            inner.append(ms)
            yield item
        total = sum(_proc_cpu(p) for p in pids)
        print(f"{workers} workers: CPU {1e3 * (total - start) / len(captures):.1f} ms per capture in the workers "
              f"(inside the capture call: {np.mean(inner):.1f} ms; prepare included)")
    finally:
        pool.close()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", type=Path, required=True, help="bench_synthesize.py's --root")
    ap.add_argument("--task", default="pouring")
    ap.add_argument("--captures", type=int, default=400, help="bench_synthesize.py's --captures (names the folder)")
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--workers", type=int, default=0, help="0: one process; N: N worker processes")
    args = ap.parse_args()
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import list_captures

    root = args.root / f"bidemosyn_bench_{args.task}_{args.captures}"
    captures = list_captures(root / "captures")[args.first : args.first + args.count]
    config = SynthesisConfig()
    items = (_in_workers(root, captures, config, args.workers) if args.workers > 0
             else _in_process(root, captures, config))
    stages: dict[str, list[float]] = defaultdict(list)
    done = {}
    for item in items:
        done[item.capture] = item
        for k, v in item.timing_ms.items():
            stages[k].append(v)
    digest, accepted = hashlib.sha256(), 0
    for name in sorted(done):  # capture order, whichever process finished first
        item = done[name]
        if hasattr(item, "shard"):
            accepted += 1
            for v in item.shard.arrays:
                digest.update(np.ascontiguousarray(v).tobytes())
        else:
            digest.update(repr((item.capture, item.stage, item.reason, item.detail)).encode())
    print(f"{accepted}/{len(captures)} accepted")
    for k, v in stages.items():
        print(f"  {k:15s} median {np.median(v):6.1f}  mean {np.mean(v):6.1f}  p95 {np.percentile(v, 95):6.1f} ms CPU")
    print(f"episodes' arrays and rejections, sha256: {digest.hexdigest()}")


if __name__ == "__main__":
    main()
