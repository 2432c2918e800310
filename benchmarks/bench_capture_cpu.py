"""CPU per capture of the synthesis pipeline, stage by stage, in one process.

The stage clock of :class:`~bidemosyn.synthesize.pipeline.Synthesizer` reads CPU time here
(``time.process_time``) instead of wall time, so other jobs on the machine inflate the
figures much less than they inflate ``bench_synthesize.py``'s wall times. Uses the inputs
that ``bench_synthesize.py`` cached under ``--root``.

    MUJOCO_GL=egl OPENBLAS_NUM_THREADS=1 python benchmarks/bench_capture_cpu.py --root ROOT [--first 0 --count 100]
"""

from __future__ import annotations

import argparse
import hashlib
import time
import types
from collections import defaultdict
from pathlib import Path

import numpy as np


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--root", type=Path, required=True, help="bench_synthesize.py's --root")
    ap.add_argument("--task", default="pouring")
    ap.add_argument("--captures", type=int, default=400, help="bench_synthesize.py's --captures (names the folder)")
    ap.add_argument("--first", type=int, default=0)
    ap.add_argument("--count", type=int, default=100)
    args = ap.parse_args()
    import cv2

    import bidemosyn.synthesize.pipeline as pipeline
    from bidemosyn.dataset import Episode, prepare_episode
    from bidemosyn.synthesize import SynthesisConfig
    from bidemosyn.synthesize.run import build_synthesizer, list_captures

    cv2.setNumThreads(1)  # as in a worker
    pipeline.time = types.SimpleNamespace(perf_counter=time.process_time)  # the stage clock reads CPU time
    root = args.root / f"bidemosyn_bench_{args.task}_{args.captures}"
    synth = build_synthesizer([root / "demo"], SynthesisConfig())
    captures = list_captures(root / "captures")[args.first : args.first + args.count]
    stages: dict[str, list[float]] = defaultdict(list)
    digest, accepted = hashlib.sha256(), 0
    t0 = time.process_time()
    for c in captures:
        item = synth.run(c)
        if isinstance(item, Episode):
            t = time.process_time()
            item = prepare_episode(item)
            stages["prepare"].append((time.process_time() - t) * 1e3)
        if hasattr(item, "shard"):
            accepted += 1
            for v in item.shard.arrays:
                digest.update(np.ascontiguousarray(v).tobytes())
        else:
            digest.update(repr((item.capture, item.stage, item.reason, item.detail)).encode())
        for k, v in item.timing_ms.items():
            if k != "prepare":
                stages[k].append(v)
    per = (time.process_time() - t0) * 1e3 / len(captures)
    print(f"{accepted}/{len(captures)} accepted; CPU {per:.1f} ms per capture (prepare included)")
    for k, v in stages.items():
        print(f"  {k:15s} median {np.median(v):6.1f}  mean {np.mean(v):6.1f}  p95 {np.percentile(v, 95):6.1f} ms CPU")
    print(f"episodes' arrays and rejections, sha256: {digest.hexdigest()}")


if __name__ == "__main__":
    main()
