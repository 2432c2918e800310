"""The twin source: the MuJoCo twin's scene of the demo's task stands in for the real table.

The operator moves an object (drags its marker on the feed, or clicks *Place next*); the
scene is rebuilt with the object at its new place and settles, as ``twin capture`` builds
its scenes. The feed is the clean render of the scene, rendered again only when the scene
changed (between two changes it is the same image); a capture goes through the sensor
model (``--sensor``) and carries the twin's ``meta.json`` (task, instances, placement) and
``gt.json``, so ``twin replay`` judges the station's episodes like any twin capture's. The
pipeline never reads either file.

Every MuJoCo and OpenGL call runs on one thread of its own (an OpenGL context is current in
one thread only), so the feed, the cycle and the page's requests may call from any thread.
"""

from __future__ import annotations

import threading
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import numpy as np

from ...errors import InputError, UnknownNameError
from .base import Frame, Grab


def _release_gl() -> None:
    """Free the twin renderer's contexts of this thread (:func:`bidemosyn.twin.render.release_renderers`)."""
    from ...twin import render

    render.release_renderers()


class TwinSource:
    """The twin's scene of ``task`` on ``platform`` (a workcell name or path), captured
    through sensor model ``sensor`` (``ideal``, ``d435``, ``stereo``); ``seed`` seeds the
    sensor noise of each capture (with its index)."""

    kind = "twin"

    def __init__(self, task: str, platform: str, sensor: str = "d435", seed: int = 0):
        from ...twin.tasks import get_task

        self.task = get_task(task)
        self.platform, self.seed = platform, seed
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="twin")
        self._lock = threading.Lock()
        self._grab_lock = threading.Lock()
        self._version = 0
        self._frame: Frame | None = None
        self._grab: Grab | None = None
        self._grabs = 0
        self._pool.submit(self._init, sensor).result()

    # ------------------------------------------------------------------ the twin thread
    def _init(self, sensor: str) -> None:
        from ...twin.sensors import make_sensor

        from ...workcell import load_workcell

        self.sensor = make_sensor(sensor)
        self.workcell = load_workcell(self.platform)
        wc = self.workcell
        self.instances = dict(self.task.default_instances())
        from ...twin.scene_model import ObjectPlacement

        ox, oy = wc.workspace.center
        self.demo_yaw = {n: p.yaw + self.task.placement_yaw(wc, n) for n, p in self.task.default_placement().items()}
        self.placement = {n: ObjectPlacement(p.x + ox, p.y + oy, self.demo_yaw[n])
                          for n, p in self.task.default_placement().items()}
        self._build()

    def _build(self) -> None:
        from ...twin.scene import build_scene

        self.scene = build_scene(self.task, self.instances, self.placement, platform=self.platform)
        with self._lock:
            self._version += 1

    def _render(self) -> Frame:
        from ...twin.render import render_rgbd

        with self._lock:
            version = self._version
        rgb, _ = render_rgbd(self.scene)
        return Frame(rgb, version)

    def _sense(self) -> Grab:
        from ...twin.groundtruth import ground_truth
        from ...twin.sensors import sense_capture

        with self._lock:
            version = self._version
        self._grabs += 1
        meta = {"task": self.task.name, "platform": self.platform, "seed": self.seed, "index": self._grabs,
                "instances": dict(self.instances),
                "placement": {n: [p.x, p.y, p.yaw] for n, p in self.placement.items()}}
        cap = sense_capture(self.scene, self.sensor, meta)
        return Grab(cap, version, None, {"gt.json": ground_truth(self.scene)})

    def _place(self, name: str, x: float, y: float, yaw_deg: float | None) -> None:
        from ...twin.scene_model import ObjectPlacement

        old = self.placement[name]
        yaw = old.yaw if yaw_deg is None else self.demo_yaw[name] + float(np.deg2rad(yaw_deg))
        self.placement = {**self.placement, name: ObjectPlacement(float(x), float(y), float(yaw))}
        self._build()

    # ------------------------------------------------------------------ the source protocol
    def frame(self) -> Frame:
        """The clean render of the scene, rendered again only after a change."""
        with self._lock:
            current = self._frame if self._frame is not None and self._frame.version == self._version else None
        if current is not None:
            return current
        frame = self._pool.submit(self._render).result()
        with self._lock:
            self._frame = frame
        return frame

    def grab(self) -> Grab:
        """A capture of the scene through the sensor model; the same one again while the
        scene has not changed."""
        with self._grab_lock:  # two callers of one scene share one capture
            with self._lock:
                cached = self._grab if self._grab is not None and self._grab.version == self._version else None
            if cached is not None:
                return cached
            grab = self._pool.submit(self._sense).result()
            with self._lock:
                self._grab = grab
            return grab

    def place(self, name: str, x: float, y: float, yaw_deg: float | None = None) -> None:
        """Object ``name`` at world ``x, y`` (m), ``yaw_deg`` from the demo's yaw (None: kept); settled."""
        if name not in self.placement:
            raise UnknownNameError("object", name, sorted(self.placement))
        if not all(np.isfinite([x, y])) or (yaw_deg is not None and not np.isfinite(yaw_deg)):
            raise InputError(f"expected finite x, y and yaw, got {x!r}, {y!r}, {yaw_deg!r}", field="place")
        self._pool.submit(self._place, name, x, y, yaw_deg).result()

    def place_all(self, places: dict[str, tuple[float, float, float | None]]) -> None:
        """Several objects at once (one rebuild): ``{name: (x, y, yaw_deg)}``."""
        def job() -> None:
            from ...twin.scene_model import ObjectPlacement

            new = dict(self.placement)
            for name, (x, y, yaw_deg) in places.items():
                if name not in new:
                    raise UnknownNameError("object", name, sorted(new))
                yaw = new[name].yaw if yaw_deg is None else self.demo_yaw[name] + float(np.deg2rad(yaw_deg))
                new[name] = ObjectPlacement(float(x), float(y), float(yaw))
            self.placement = new
            self._build()

        self._pool.submit(job).result()

    def close(self) -> None:
        """Free the twin's OpenGL contexts on the thread they are current in, then stop it:
        a context left current in a finished thread cannot be made current in another
        (a second source in the same process would render nothing)."""
        try:
            self._pool.submit(_release_gl).result()
        finally:
            self._pool.shutdown(wait=True)

    def describe(self) -> dict[str, Any]:
        return {"kind": self.kind, "task": self.task.name, "platform": self.platform, "sensor": self.sensor.describe()}
