"""The station: a capture source, the dataset run, the cycle thread and the state the page shows.

Threads: the *watch* thread reads the source's feed at ``feed_fps``, encodes each new image
once (JPEG), tells whether the scene stands still, perceives each new scene (the overlay and
the sidebar) and, in auto mode, queues a cycle when the scene has stood still for
``still_s`` with every object inside its zone and one in an uncollected cell. The *cycle*
thread runs the queued cycles one after the other: a Save pressed while a cycle runs waits
in the queue. Both hand their perception to one *perception* thread (perception renders the
robot mask with an OpenGL context, current in one thread only), which also loaded the seeds.
A cycle perceives its capture once, and that perception is also the page's view of the
scene: the watch thread starts no perception of its own while a cycle is queued or runs. The
*picture* thread draws each cycle's outcome (the episode as ``bidemosyn dataset view``
draws it, or the capture with the rejection's stage and reason) as a PNG for the page.
The web server only reads the latest JPEG, picture and state, so the feed goes on while a
cycle runs.
"""

from __future__ import annotations

import queue
import threading
from concurrent.futures import Future, ThreadPoolExecutor
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..console import err_console
from ..synthesize.config import SynthesisConfig
from .config import StationConfig
from .cycle import CycleResult, run_cycle
from .dataset_run import DatasetRun
from .detect import SceneView, view_scene
from .picture import cycle_picture, png_bytes
from .requests import Command, RequestError
from .sources.base import Grab, Source, can_place
from .zones import project, table_point, zone_overlay

STILL_SIZE = (64, 36)
"""Width x height (pixels) the feed is shrunk to before two frames are compared for stillness."""


INCOMING = "incoming"
"""The folder of ``RUN_DIR`` the folder source watches unless ``--watch`` names another."""


def make_source(config: StationConfig, run: DatasetRun, out_dir: Path) -> Source:
    """The source ``config.source`` names, for the run's task and workcell."""
    if config.source == "twin":
        from .sources.twin import TwinSource

        return TwinSource(run.task, run.demo.workcell, config.sensor, seed=run.synthesis.seed)
    cam = run.workcell.camera
    if config.source == "realsense":
        from .sources.realsense import RealSenseConfig, RealSenseSource, joints_from_file

        joints = joints_from_file(config.robot_state) if config.robot_state else None
        return RealSenseSource(config.calibration, RealSenseConfig(width=cam.width, height=cam.height),
                               serial=config.serial, joints=joints)
    from .sources.folder import FolderSource

    folder = Path(config.watch) if config.watch else out_dir / INCOMING
    if not config.watch:
        folder.mkdir(exist_ok=True)
    return FolderSource(folder, config.poll_s, (cam.width, cam.height))


class Station:
    """A station run on ``out_dir`` for the demo ``demo_dir`` (``resume``: continue it)."""

    def __init__(self, demo_dir: str | Path, out_dir: str | Path, config: StationConfig = StationConfig(),
                 resume: bool = False, synthesis: SynthesisConfig = SynthesisConfig(), source: Source | None = None):
        self.config, self.out_dir = config, Path(out_dir)
        # perception renders the robot mask with an OpenGL context current in one thread only:
        # the seeds, every view and every cycle perceive on this one thread
        self._perception = ThreadPoolExecutor(max_workers=1, thread_name_prefix="station-perception")
        self._pictures = ThreadPoolExecutor(max_workers=1, thread_name_prefix="station-picture")
        self._picture: tuple[int, str | None, bytes] = (0, None, b"")
        self._picture_job: Future | None = None
        try:
            self.run = self._perception.submit(DatasetRun, demo_dir, out_dir, config, resume, synthesis,
                                               {"source": config.source}).result()
        except BaseException:
            self._perception.shutdown()
            self._pictures.shutdown()
            raise
        try:
            self.source = source or make_source(config, self.run, self.out_dir)
        except BaseException:
            self.run.close()
            self._perception.shutdown()
            self._pictures.shutdown()
            raise
        self.objects = list(self.run.zones)
        cam = self.run.workcell.camera
        self.size = (cam.width, cam.height)
        self._lock = threading.Lock()
        self._queue: queue.Queue[str] = queue.Queue()
        self._stop = threading.Event()
        self._jpeg: tuple[int, bytes] = (-1, b"")
        self._frames = 0
        self._view: tuple[int, SceneView, Grab | None] = (-1, SceneView({}, "no capture yet"), None)
        self._pending: tuple[int, Grab, Future] | None = None
        self._camera = None
        self._overlay: tuple[object, dict] = (None, {})
        self._still_since: float | None = None
        self._prev_small: np.ndarray | None = None
        self._cycled: set[int] = set()
        self._running = False
        self._last: CycleResult | None = None
        self._last_at = 0.0
        self._first_cycle: float | None = None
        self._session_accepted = 0
        self._cycle_times: list[float] = []
        self.auto = False
        self._error: str | None = None
        self.state_version = 0
        self._threads = [threading.Thread(target=self._watch, name="station-watch", daemon=True),
                         threading.Thread(target=self._cycles, name="station-cycle", daemon=True)]
        for t in self._threads:
            t.start()

    # ------------------------------------------------------------------ what the page reads
    def jpeg(self) -> tuple[int, bytes]:
        """(feed version, JPEG bytes) of the latest feed image."""
        with self._lock:
            return self._jpeg

    def picture(self) -> tuple[int, str | None, bytes]:
        """(picture version, capture name, PNG bytes) of the last cycle's picture; version 0
        and no bytes before the first cycle."""
        with self._lock:
            return self._picture

    def setup(self) -> dict[str, Any]:
        """What the page needs once: image size, objects, zones' cells in pixels, source."""
        camera = self._camera
        if camera is not None and self._overlay[0] is not camera:
            self._overlay = (camera, zone_overlay(self.run.zones, camera, self.run.workcell.table_height))
        zones = self._overlay[1] if camera is not None else {}
        return {"type": "setup", "width": self.size[0], "height": self.size[1], "objects": self.objects,
                "zones": zones, "task": self.run.task, "grid": self.run.grid, "source": self.source.kind,
                "can_place": can_place(self.source), "feed_fps": self.config.feed_fps,
                "out": self.out_dir.name}

    def state(self) -> dict[str, Any]:
        """Counters, the latest perception, the coverage, the suggestion and the last cycle."""
        with self._lock:
            version, view, _ = self._view
            cov = self.run.coverage
            counts = dict(cov.counts)
            minutes = (time.monotonic() - self._first_cycle) / 60 if self._first_cycle is not None else 0.0
            rate = self._session_accepted / minutes if minutes > 0 else 0.0
            last = self._last.to_json() if self._last is not None else None
            suggestion = self._suggestion_json()
            return {
                "type": "state", "state_version": self.state_version, "view_version": version,
                "view": view.to_json(), "coverage": cov.to_json(), "auto": self.auto,
                "still": self._still_since is not None and time.monotonic() - self._still_since >= self.config.still_s,
                "counters": {**counts, "total": counts["accepted"] + counts["rejected"], "queued": self._queue.qsize(),
                             "running": self._running, "per_minute": round(rate, 1)},
                "last": last, "last_age_s": round(time.monotonic() - self._last_at, 2) if last else None,
                "suggestion": suggestion, "error": self._error,
                "picture": {"version": self._picture[0], "capture": self._picture[1]},
            }

    def _suggestion_json(self) -> dict[str, Any] | None:
        sug = self.run.coverage.suggest()
        if sug is None or self._camera is None:
            return None
        out = {"cells": sug.cells, "yaws_deg": sug.yaws_deg, "objects": {}}
        z = self.run.workcell.table_height
        for name, cell in sug.cells.items():
            xy = self.run.zones[name].centre(cell)
            T = self.run.seed.poses[name].T_world_obj
            yaw = float(np.arctan2(T[1, 0], T[0, 0])) + np.deg2rad(sug.yaws_deg[name])
            length = 0.05
            pts = np.array([[xy[0], xy[1], z], [xy[0] + length * np.cos(yaw), xy[1] + length * np.sin(yaw), z]])
            uv = project(self._camera, pts)
            out["objects"][name] = {"xy": np.round(xy, 4).tolist(), "centre": np.round(uv[0], 1).tolist(),
                                    "arrow": np.round(uv[1], 1).tolist()}
        return out

    def frames(self) -> int:
        """Feed images read from the source so far."""
        return self._frames

    # ------------------------------------------------------------------ commands
    def command(self, cmd: Command) -> dict[str, Any]:
        """Carry out a validated command; the reply the page shows."""
        if cmd.type == "save":
            self._queue.put("save")
            self._touch()
            return {"type": "ok", "command": "save", "queued": self._queue.qsize()}
        if cmd.type == "auto":
            self.auto = bool(cmd.on)
            self._touch()
            return {"type": "ok", "command": "auto", "on": self.auto}
        if not can_place(self.source):
            raise RequestError(f"the {self.source.kind} source cannot move objects; place them by hand", "type")
        if cmd.type == "place_next":
            sug = self.run.coverage.suggest()
            if sug is None:
                raise RequestError("every cell is collected; nothing to suggest", "type")
            places = {n: (*self.run.zones[n].centre(c), sug.yaws_deg[n]) for n, c in sug.cells.items()}
            self.source.place_all(places)
            self._touch()
            return {"type": "ok", "command": "place_next", "cells": sug.cells, "yaws_deg": sug.yaws_deg}
        camera = self._camera
        if camera is None:
            raise RequestError("no feed image yet to place the object on", "u")
        p = table_point(camera, (cmd.u, cmd.v), self.run.workcell.table_height)
        ws = self.run.workcell.table
        if p is None or not ws.contains(p[:2]):
            raise RequestError(f"pixel ({cmd.u:g}, {cmd.v:g}) is not on the table", "u")
        self.source.place(cmd.object, float(p[0]), float(p[1]), cmd.yaw_deg)
        self._touch()
        return {"type": "ok", "command": "move", "object": cmd.object, "xy": [round(float(p[0]), 4), round(float(p[1]), 4)]}

    def _touch(self) -> None:
        with self._lock:
            self.state_version += 1

    # ------------------------------------------------------------------ threads
    def _watch(self) -> None:
        import cv2

        period = 1.0 / self.config.feed_fps
        while not self._stop.is_set():
            t0 = time.monotonic()
            try:
                self._watch_once(cv2)
            except Exception as exc:  # the feed goes on; the page shows what failed
                err_console.print(f"station feed: {exc}")
                with self._lock:
                    self._error = f"feed: {exc}"
                    self.state_version += 1
                self._stop.wait(0.5)
            self._stop.wait(max(0.0, period - (time.monotonic() - t0)))

    def _watch_once(self, cv2) -> None:
        frame = self.source.frame()
        self._frames += 1
        small = cv2.resize(cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2GRAY), STILL_SIZE, interpolation=cv2.INTER_AREA)
        small = small.astype(np.float32)
        moving = self._prev_small is None or float(np.mean(np.abs(small - self._prev_small))) > self.config.still_diff
        self._prev_small = small
        now = time.monotonic()
        with self._lock:
            if moving:
                self._still_since = None
            elif self._still_since is None:
                self._still_since = now
            encode = self._jpeg[0] != frame.version
        if encode:
            ok, buf = cv2.imencode(".jpg", frame.rgb[:, :, ::-1], [cv2.IMWRITE_JPEG_QUALITY, self.config.jpeg_quality])
            with self._lock:
                self._jpeg = (frame.version, buf.tobytes())
                self.state_version += 1
        if self._pending is not None and self._pending[2].done():
            version, grab, job = self._pending
            self._pending = None
            with self._lock:
                self._camera = grab.capture.camera
                if version >= self._view[0]:  # a cycle may have shown a newer scene meanwhile
                    self._view = (version, job.result(), grab)
                self.state_version += 1
        cycling = self._running or not self._queue.empty()  # the cycle's perception becomes the view
        if (not cycling and self._view[0] != frame.version
                and (self._pending is None or self._pending[0] != frame.version)):
            grab = self.source.grab()
            if grab is not None and self._pending is None:
                job = self._perception.submit(view_scene, grab.capture, self.run.synth, self.run.zones)
                self._pending = (grab.version, grab, job)
        if self.auto:
            self._maybe_auto()

    def _maybe_auto(self) -> None:
        with self._lock:
            version, view, grab = self._view
            still = self._still_since is not None and time.monotonic() - self._still_since >= self.config.still_s
            ready = (grab is not None and still and version == self._jpeg[0] and version not in self._cycled
                     and not self._running and self._queue.empty() and self.run.coverage.is_new(
                         self.run.coverage.pairs(view.cells(), view.yaw_devs())))
            if ready:
                self._cycled.add(version)
        if ready:
            self._queue.put("auto")
            self._touch()

    def _cycles(self) -> None:
        while not self._stop.is_set():
            try:
                self._queue.get(timeout=0.1)
            except queue.Empty:
                continue
            with self._lock:
                self._running = True
                self.state_version += 1
            try:
                self._cycle_once()
            except Exception as exc:
                err_console.print(f"station cycle: {exc}")
                with self._lock:
                    self._error = f"cycle: {exc}"
            finally:
                with self._lock:
                    self._running = False
                    self.state_version += 1

    def _cycle_once(self) -> None:
        t0 = time.monotonic()
        grab = self.source.grab()
        if grab is None:
            return
        t_grab = time.monotonic()
        with self._lock:
            if self._first_cycle is None:
                self._first_cycle = t0

        def cycle() -> CycleResult:
            started = time.monotonic()
            res = run_cycle(self.run, grab, self.source.kind)
            res.timing_ms["grab"] = round((t_grab - t0) * 1000, 1)
            res.timing_ms["wait"] = round((started - t_grab) * 1000, 1)  # for the perception thread
            return res

        res = self._perception.submit(cycle).result()
        with self._lock:
            self._cycled.add(grab.version)
            self._last, self._last_at = res, time.monotonic()
            self._session_accepted += int(res.accepted)
            self._cycle_times.append(time.monotonic() - t0)
            if res.view is not None and grab.version >= self._view[0]:  # the page's view of this scene
                self._camera = grab.capture.camera
                self._view = (grab.version, res.view, grab)
            self.state_version += 1
            index = max(self.run.coverage.counts["accepted"] - 1, 0)  # this episode's, when accepted
            self._picture_job = self._pictures.submit(self._draw_picture, res, index)

    def _draw_picture(self, res: CycleResult, index: int = 0) -> None:
        """The picture of ``res`` (:func:`~.picture.cycle_picture`; ``index``: its episode's
        place in the dataset) as the page's PNG."""
        try:
            png = png_bytes(cycle_picture(res.outcome, res.saved, self.run.workcell.path, index))
        except Exception as exc:  # the station goes on; the page says what failed
            err_console.print(f"station picture: {exc}")
            with self._lock:
                self._error = f"picture: {exc}"
                self.state_version += 1
            return
        with self._lock:
            self._picture = (self._picture[0] + 1, res.capture, png)
            self.state_version += 1

    def idle(self) -> bool:
        """True when no cycle runs, none waits and the last one's picture is drawn."""
        with self._lock:
            job = self._picture_job
            return not self._running and self._queue.empty() and (job is None or job.done())

    def wait_idle(self, timeout: float = 60.0) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.idle():
                return True
            time.sleep(0.02)
        return False

    def cycle_times(self) -> list[float]:
        """Seconds of every cycle so far (grab to journal line)."""
        with self._lock:
            return list(self._cycle_times)

    def close(self, finalize: bool = True):
        """Stop the threads, wait for the running cycle, build the dataset's formats
        (``finalize``) and release the run; returns the report (None without ``finalize``)."""
        self.wait_idle(timeout=120)
        self._stop.set()
        for t in self._threads:
            t.join(timeout=30)
        self.source.close()
        try:
            if finalize:
                return self.run.finalize({"station": {"source": self.source.kind}})
            self.run.close()
            return None
        finally:
            self._pictures.shutdown(wait=True)
            self._perception.shutdown(wait=True)
