"""A station run is a dataset: the demo's synthesizer and the dataset writer of
``bidemosyn synthesize`` on ``RUN_DIR``, the capture dirs under ``RUN_DIR/captures``.

The run's identity is synthesize's (:func:`~bidemosyn.synthesize.run.run_identity`), so
``--resume`` refuses another demo or other settings, and ``bidemosyn synthesize --captures
RUN_DIR/captures`` runs the same pipeline over the same captures.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ..dataset import DatasetWriter
from ..dataset.journal import read_journal
from ..demo import ARMS, load_demo
from ..geometry import T_to_pose7
from ..synthesize.config import SynthesisConfig
from ..synthesize.run import build_synthesizer, check_seeds, run_identity
from .config import StationConfig, grid_shape, yaw_set
from .coverage import DEMO_YAW, Coverage, coverage_from_records
from .zones import Zone, object_zones

CAPTURES = "captures"
"""The folder of ``RUN_DIR`` that holds the station's capture dirs."""

DEFAULT_GRID = (4, 3)
"""Cells of each zone (rows x cols) where neither ``--grid`` nor a twin task gives them."""


class DatasetRun:
    """The demo's :class:`~bidemosyn.synthesize.Synthesizer`, the open writer, the zones and
    the coverage of ``out_dir`` (resumed with ``resume``)."""

    def __init__(self, demo_dir: str | Path, out_dir: str | Path, config: StationConfig, resume: bool = False,
                 synthesis: SynthesisConfig = SynthesisConfig(), source: dict[str, Any] | None = None):
        self.demo_dir, self.out_dir = Path(demo_dir), Path(out_dir)
        self.config, self.synthesis = config, synthesis
        check = check_seeds([self.demo_dir])
        self.task, self.workcell = check.task, check.workcell
        self.demo = load_demo(self.demo_dir)
        self.synth = build_synthesizer([self.demo_dir], synthesis)
        self.seed = self.synth.seeds[0]
        robot = self.synth.checker.robot
        meta = {
            "task": check.task, "workcell": str(check.workcell.path),
            "base_poses": {a.value: T_to_pose7(robot.arms[a].T_world_base).tolist() for a in ARMS},
            "seeds": [str(self.demo_dir.resolve())], "align": synthesis.align, "lambda": synthesis.lam,
            "seed": synthesis.seed, "station": source or {},
        }
        run = run_identity([self.demo_dir], check, synthesis, config.formats)
        self.writer = DatasetWriter(self.out_dir, config.formats, resume=resume, meta=meta, run=run)
        self.captures = self.out_dir / CAPTURES
        self.captures.mkdir(exist_ok=True)
        self.zones = self._zones(robot)
        self.yaws_deg = self._yaws()
        records = read_journal(self.out_dir / "episodes.jsonl").records
        self.coverage: Coverage = coverage_from_records(self.zones, records, self.yaws_deg)
        self._next = 1 + max([_index(r["capture"]) for r in records] +
                             [_index(p.name) for p in self.captures.iterdir()] + [0])

    def _zones(self, robot) -> dict[str, Zone]:
        sides: dict[str, str] = {}
        rows_cols = grid_shape(self.config.grid) if self.config.grid else None
        from ..errors import UnknownNameError
        from ..twin.tasks import get_task

        try:
            twin_task = get_task(self.task)
        except UnknownNameError:  # not a twin task: the zones follow the demo's arms
            twin_task = None
        if twin_task is not None:
            sides = {o.name: o.side for o in twin_task.objects}
            rows_cols = rows_cols or (twin_task.grid.rows, twin_task.grid.cols)
        rows, cols = rows_cols or DEFAULT_GRID
        arms = {o.name: o.arm.value for o in self.demo.objects}
        base_x = {a.value: float(robot.arms[a].T_world_base[0, 3]) for a in ARMS}
        return object_zones(self.workcell.workspace, arms, base_x, rows, cols, sides)

    def _yaws(self) -> dict[str, tuple[float, ...]]:
        """Per object its yaw offsets (degrees from the demo's yaw): ``--yaws``, else the twin
        task's orientations, else the demo's yaw only; the demo's yaw only for an axially
        symmetric object (its yaw is free)."""
        yaws = yaw_set(self.config.yaws) if self.config.yaws else None
        if yaws is None:
            from ..errors import UnknownNameError
            from ..twin.tasks import get_task

            try:
                yaws = tuple(float(y) for y in get_task(self.task).orientations_deg)
            except UnknownNameError:
                yaws = DEMO_YAW
        axial = {s.name for s in self.seed.object_specs if s.symmetry == "axial"}
        return {n: DEMO_YAW if n in axial else yaws for n in self.zones}

    @property
    def grid(self) -> list[int]:
        z = next(iter(self.zones.values()))
        return [z.rows, z.cols]

    def new_name(self, hint: str | None = None) -> str:
        """A capture dir name not used in this run: ``hint`` when free, else ``station_NNNNN``."""
        done = self.writer.done_captures()
        if hint and re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}", hint):
            if hint not in done and not (self.captures / hint).exists():
                return hint
        while True:
            name = f"station_{self._next:05d}"
            self._next += 1
            if name not in done and not (self.captures / name).exists():
                return name

    def finalize(self, extra: dict[str, Any] | None = None):
        """Build the formats, ``report.json`` and figures (synthesize's finalize)."""
        return self.writer.finalize(extra or {})

    def close(self) -> None:
        self.writer.close()


def _index(name: str) -> int:
    m = re.fullmatch(r"station_(\d+)", str(name))
    return int(m.group(1)) if m else 0
