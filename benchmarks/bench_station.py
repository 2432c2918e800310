"""The collection station on the twin source: one cycle's time, the feed's frame rate while
cycles run, and a scripted operator (Place next, then Save, as a page's buttons send them)
collecting N demos.

The station and its web server run in this process; the operator posts its commands to
``/api/command`` and a WebSocket client counts the feed frames it receives (the page's
view of the feed). Targets: a cycle <= 1 s, the feed >= 5 frames/s while a cycle runs,
100 demos in <= 3 minutes.

    MUJOCO_GL=egl OPENBLAS_NUM_THREADS=1 python benchmarks/bench_station.py --root ROOT [--n 100] [--sensor d435] [--grid 10x10]
"""

from __future__ import annotations

import argparse
import json
import shutil
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np


def _post(port: int, doc: dict) -> dict:
    req = urllib.request.Request(f"http://127.0.0.1:{port}/api/command", data=json.dumps(doc).encode(), method="POST")
    with urllib.request.urlopen(req, timeout=60) as r:
        return json.loads(r.read())


class FeedCounter(threading.Thread):
    """A WebSocket client of ``/ws``: the arrival time of every feed frame, and whether a
    cycle was running then."""

    def __init__(self, port: int, station):
        super().__init__(daemon=True)
        self.port, self.station = port, station
        self.frames: list[tuple[float, bool]] = []
        self.stop = threading.Event()

    def run(self) -> None:
        from websockets.sync.client import connect

        with connect(f"ws://127.0.0.1:{self.port}/ws", max_size=1 << 24) as ws:
            while not self.stop.is_set():
                try:
                    msg = ws.recv(timeout=1.0)
                except TimeoutError:
                    continue
                if isinstance(msg, bytes):
                    self.frames.append((time.monotonic(), not self.station.idle()))

    def rate(self, busy: bool | None = None) -> float:
        """Frames per second over the run (``busy``: only the frames while a cycle ran, over that time)."""
        t = np.array([f[0] for f in self.frames])
        if len(t) < 2:
            return 0.0
        if busy is None:
            return (len(t) - 1) / (t[-1] - t[0])
        flags = np.array([f[1] for f in self.frames])
        gaps = np.diff(t)
        both = flags[1:] & flags[:-1]
        return float(both.sum() / gaps[both].sum()) if both.any() else 0.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", type=Path, required=True, help="work folder (the demo is cached there)")
    ap.add_argument("--task", default="pouring")
    ap.add_argument("--n", type=int, default=100, help="demos the scripted operator collects")
    ap.add_argument("--sensor", default="d435")
    ap.add_argument("--grid", default="10x10", help="cells of each zone (100 cells: one demo each for N=100)")
    args = ap.parse_args()

    from bidemosyn.station.config import StationConfig
    from bidemosyn.station.server import Server
    from bidemosyn.station.station import Station
    from bidemosyn.twin.demo_writer import write_demo
    from bidemosyn.twin.tasks import get_task

    demo = args.root / f"{args.task}_demo"
    if not demo.exists():
        write_demo(get_task(args.task), demo)
    out = args.root / "station_run"
    shutil.rmtree(out, ignore_errors=True)
    t0 = time.perf_counter()
    st = Station(demo, out, StationConfig(port=0, sensor=args.sensor, grid=args.grid, formats=("zarr",)))
    server = Server(st, "127.0.0.1", 0).start()
    startup = time.perf_counter() - t0
    feed = FeedCounter(server.port, st)
    feed.start()
    time.sleep(2.0)  # the first view
    results = []
    t_start = time.perf_counter()
    for i in range(args.n):
        if st.run.coverage.suggest() is None:
            break
        _post(server.port, {"type": "place_next"})
        _post(server.port, {"type": "save"})
        st.wait_idle(timeout=120)
        results.append(st.state()["last"])
    wall = time.perf_counter() - t_start
    feed.stop.set()
    feed.join(timeout=5)
    cycles = np.array(st.cycle_times())
    stages = {k: float(np.median([r["timing_ms"][k] for r in results])) for k in results[0]["timing_ms"]}
    stages_p95 = {k: float(np.percentile([r["timing_ms"][k] for r in results], 95)) for k in results[0]["timing_ms"]}
    server.stop()
    t1 = time.perf_counter()
    report = st.close(finalize=True)
    doc = {
        "task": args.task, "sensor": args.sensor, "grid": args.grid, "demos": len(results),
        "accepted": int(sum(r["accepted"] for r in results)),
        "startup_s": round(startup, 2), "collect_s": round(wall, 1),
        "per_demo_s": round(wall / max(len(results), 1), 3),
        "projected_100_s": round(100 * wall / max(len(results), 1), 1),
        "cycle_s": {"median": round(float(np.median(cycles)), 3), "p95": round(float(np.percentile(cycles, 95)), 3),
                    "max": round(float(cycles.max()), 3)},
        "cycle_steps_ms_median": stages, "cycle_steps_ms_p95": stages_p95,
        "feed_fps": {"all": round(feed.rate(), 1), "while_cycle_runs": round(feed.rate(busy=True), 1)},
        "finalize_s": round(time.perf_counter() - t1, 2), "dataset_accepted": report.to_json()["accepted"],
    }
    print(json.dumps(doc, indent=1))


if __name__ == "__main__":
    main()
