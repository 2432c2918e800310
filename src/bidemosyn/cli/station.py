"""``bidemosyn station``: the collection station's web page over a capture source."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from ..station.config import StationConfig
from ..synthesize.config import SynthesisConfig
from .common import emit_summary, err_console, handle_errors
from .options import FIELDS, config_options


def register(app: typer.Typer) -> None:
    @app.command()
    @handle_errors
    @config_options(StationConfig, "station")
    @config_options(SynthesisConfig, "synthesis", flags={"lam": "--lambda"})
    def station(
        demo: Path = typer.Option(..., "--demo", help="The demo dir (with its observation/)."),
        out: Path = typer.Option(..., "--out", help="Run dir: the dataset, with the capture dirs under captures/."),
        station: dict[str, Any] = FIELDS,
        synthesis: dict[str, Any] = FIELDS,
        resume: bool = typer.Option(False, "--resume", help="Continue the run in --out (its cells are kept)."),
        json_out: bool = typer.Option(False, "--json", help="Print the dataset's report.json on stdout when stopped."),
    ) -> None:
        """Serve the collection station: live feed with the zones' grid, perceived objects,
        Save / auto cycles (capture, perceive, align, validate, save) into a dataset."""
        from ..errors import InputError
        from ..station.server import Server, _starlette
        from ..station.station import Station

        _starlette()  # a missing extra fails before any work
        try:
            config = StationConfig(**station)
            synth = SynthesisConfig(**synthesis)
        except ValueError as exc:
            raise InputError(str(exc)) from None
        if config.source == "realsense":  # the file, the extra and the device before any work
            from ..station.sources.realsense import find_device, load_calibration

            cal = load_calibration(config.calibration)
            find_device(config.serial or cal.serial)
        st = Station(demo, out, config, resume=resume, synthesis=synth)
        server = None
        try:
            server = Server(st, config.host, config.port)
            err_console.print(f"station: http://{config.host}:{config.port}/ (Ctrl-C stops and builds the dataset)")
            server.run()
        finally:
            err_console.print("station: stopping; building the dataset's formats")
            report = st.close(finalize=True)
        doc = report.to_json()
        emit_summary(doc, json_out, f"{doc['accepted']}/{doc['captures']} captures accepted -> {out}")
