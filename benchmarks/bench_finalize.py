"""CPU of one finalize job (a format or the figures) on an existing dataset dir, imports included.

Run one job per process, as a synthesis worker does once its captures are done; alternate
trees to compare them (``PYTHONPATH=<tree>/src``). The job rewrites its format in ``--dataset``,
so point it at a copy (e.g. of ``bench_synthesize.py``'s ``dataset/``):

    cp -r ROOT/bidemosyn_bench_pouring_400/dataset COPY
    PYTHONPATH=src python benchmarks/bench_finalize.py --dataset COPY --job hdf5

``--preload`` imports the finalize modules before the clock starts, as the workers of
``bidemosyn synthesize --workers N`` have them (their fork server preloads them).
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--dataset", type=Path, required=True, help="a dataset dir (a copy: its format is rewritten)")
    ap.add_argument("--job", required=True, choices=("collect", "zarr", "lerobot", "hdf5", "figures"))
    ap.add_argument("--preload", action="store_true",
                    help="import the finalize modules first (forkserver.FINALIZE_PRELOAD), as a synthesis worker has")
    args = ap.parse_args()
    if args.preload:
        import importlib
        import os

        from bidemosyn.synthesize.forkserver import FINALIZE_PRELOAD

        os.environ.setdefault("MPLBACKEND", "Agg")
        for name in FINALIZE_PRELOAD:
            importlib.import_module(name)
    from bidemosyn.dataset.build import build_format, write_figures
    from bidemosyn.dataset.collect import collect

    ds = args.dataset
    info = json.loads((ds / "dataset.json").read_text())
    records = [json.loads(line) for line in (ds / "episodes.jsonl").read_text().splitlines() if line.strip()]
    accepted = [r["capture"] for r in records if r["accepted"]]
    cpu, wall = time.process_time(), time.perf_counter()
    if args.job == "collect":
        collect(ds, accepted)
    elif args.job == "figures":
        report = json.loads((ds / "report.json").read_text())
        with tempfile.TemporaryDirectory() as tmp:
            write_figures(Path(tmp), records, report["rejected"], report["captures"], info.get("task"))
    else:
        build_format(ds, args.job, accepted, info)
    print(f"{args.job}: CPU {time.process_time() - cpu:.3f} s, wall {time.perf_counter() - wall:.3f} s "
          f"({len(accepted)} episodes)")


if __name__ == "__main__":
    main()
