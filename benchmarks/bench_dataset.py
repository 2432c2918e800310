"""Dataset writing speed: per-episode cost of ``add``, cost of ``finalize``, FPS sampling.

    PYTHONPATH=src python benchmarks/bench_dataset.py [--episodes 400] [--json]

Synthetic episodes of K=10 keyposes, P=1024 points, J=6 joints, T=200 dense steps. The
pipeline must reach 30 accepted demos/s with 2 workers, i.e. 33 ms per demo in the parent,
so writing should stay well under 5 ms per episode.
"""

from __future__ import annotations

import argparse
import json
import os
import pickle
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "dataset"))
from dataset_factory import synthetic_episode  # noqa: E402  (the tests' factory)

from bidemosyn.dataset import DatasetWriter, fps_sample, prepare_episode  # noqa: E402
from bidemosyn.dataset.fps import fps_sample_numpy  # noqa: E402


def bench_writer(n: int, durable: bool, formats: tuple[str, ...], prepared: bool = False) -> dict:
    """``prepared``: episodes go through ``prepare_episode`` first (as pipeline workers would),
    so ``add`` only writes; the prepare cost is reported separately."""
    eps = [synthetic_episode(f"cap_{i:05d}", seed=i, K=10, P=1024, J=6, T=200) for i in range(n)]
    prep_ms = None
    if prepared:
        c = time.process_time()
        eps = [prepare_episode(ep) for ep in eps]
        prep_ms = (time.process_time() - c) / n * 1e3
    with tempfile.TemporaryDirectory() as tmp:
        w = DatasetWriter(Path(tmp) / "ds", formats=formats, durable=durable, meta={"task": "pouring"})
        per = []
        t0, c0 = time.perf_counter(), time.process_time()
        for ep in eps:
            t = time.perf_counter()
            w.add(ep)
            per.append((time.perf_counter() - t) * 1e3)
        add_s, add_cpu = time.perf_counter() - t0, time.process_time() - c0
        t1, c1 = time.perf_counter(), time.process_time()
        report = w.finalize()
        fin_s, fin_cpu = time.perf_counter() - t1, time.process_time() - c1
    return {
        "episodes": n,
        "durable": durable,
        "formats": list(formats),
        "prepare_cpu_ms_in_worker": prep_ms,
        "add_ms_median": float(np.median(per)),
        "add_ms_p95": float(np.percentile(per, 95)),
        "add_ms_mean": add_s / n * 1e3,
        "add_cpu_ms_mean": add_cpu / n * 1e3,
        "finalize_s": fin_s,
        "finalize_cpu_s": fin_cpu,
        "finalize_ms_by_part": {k: round(v, 1) for k, v in report.extra["finalize_ms"].items()},
        "total_ms_per_episode": (add_s + fin_s) / n * 1e3,
    }


def bench_pickle(n: int = 50) -> float:
    """ms to send one episode from a worker to the parent (pickle dumps + loads)."""
    eps = [synthetic_episode(f"c{i}", seed=i, K=10, P=1024, J=6, T=200) for i in range(n)]
    t = time.perf_counter()
    for ep in eps:
        pickle.loads(pickle.dumps(ep, protocol=pickle.HIGHEST_PROTOCOL))
    return (time.perf_counter() - t) / n * 1e3


def bench_fps(sizes: tuple[int, ...] = (2000, 5000, 20000), n: int = 1024, reps: int = 5) -> dict:
    """ms per cloud: fps_sample (bucket FPS), fpsample's vanilla FPS, and a numpy loop."""
    import fpsample

    rng = np.random.default_rng(0)
    out = {}
    for N in sizes:
        cloud = rng.normal(size=(N, 6)).astype(np.float32)

        def timed(fn, r: int) -> float:
            t = time.perf_counter()
            for i in range(r):
                fn(i)
            return (time.perf_counter() - t) / r * 1e3

        fast = timed(lambda i: fps_sample(cloud, n, seed=i), reps)
        vanilla = timed(lambda i: fpsample.fps_sampling(cloud[:, :3], n, start_idx=i), reps)
        slow = timed(lambda i: fps_sample_numpy(cloud, n, seed=i), 1)
        out[f"N={N}->{n}"] = {
            "fps_sample_ms": round(fast, 2),
            "fpsample_vanilla_ms": round(vanilla, 2),
            "numpy_loop_ms": round(slow, 1),
            "speedup_vs_numpy": round(slow / fast, 1),
        }
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=400)
    ap.add_argument("--json", action="store_true", help="print one JSON document")
    ap.add_argument("--out", type=Path, help="also write the JSON results to this file")
    args = ap.parse_args()
    res = {
        "writer_durable": bench_writer(args.episodes, True, ("zarr", "lerobot", "hdf5")),
        "writer_not_durable": bench_writer(args.episodes, False, ("zarr", "lerobot", "hdf5")),
        "writer_zarr_only": bench_writer(args.episodes, True, ("zarr",)),
        "writer_prepared_in_workers": bench_writer(args.episodes, True, ("zarr", "lerobot", "hdf5"), prepared=True),
        "pickle_ms_per_episode": round(bench_pickle(), 3),
        "fps": bench_fps(),
    }
    if args.out:
        args.out.write_text(json.dumps(res, indent=1))
    if args.json:
        print(json.dumps(res))
        return
    print(f"load average at start: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    for key in ("writer_durable", "writer_not_durable", "writer_zarr_only", "writer_prepared_in_workers"):
        r = res[key]
        print(
            f"{key:>19}: add median {r['add_ms_median']:.2f} ms, p95 {r['add_ms_p95']:.2f} ms, "
            f"CPU {r['add_cpu_ms_mean']:.2f} ms; finalize {r['finalize_s']:.2f} s wall, "
            f"{r['finalize_cpu_s']:.2f} s CPU ({r['finalize_ms_by_part']}); "
            f"total {r['total_ms_per_episode']:.2f} ms/episode over {r['episodes']} episodes"
            + (f"; prepare in worker {r['prepare_cpu_ms_in_worker']:.2f} ms CPU" if r["prepare_cpu_ms_in_worker"] else "")
        )
    print(f"pickle worker->parent: {res['pickle_ms_per_episode']:.3f} ms/episode")
    for k, v in res["fps"].items():
        print(
            f"FPS {k}: fps_sample {v['fps_sample_ms']} ms, fpsample vanilla {v['fpsample_vanilla_ms']} ms, "
            f"numpy loop {v['numpy_loop_ms']} ms ({v['speedup_vs_numpy']}x)"
        )


if __name__ == "__main__":
    main()
