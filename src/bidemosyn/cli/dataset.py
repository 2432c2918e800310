"""``bidemosyn dataset``: inspect a dataset dir, or rebuild its formats from the shards."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from ..dataset.writer import WriterConfig
from .common import emit_json, emit_summary, err_console, handle_errors
from .options import FIELDS, config_options


def register(app: typer.Typer) -> None:
    group = typer.Typer(help="Inspect or rebuild synthesized datasets.", no_args_is_help=True)
    app.add_typer(group, name="dataset")

    @group.command("info")
    @handle_errors
    def info(
        directory: Path = typer.Argument(..., help="dataset dir (holds episodes.jsonl)"),
        as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
    ) -> None:
        """Counts, formats and the first episode's shapes of a finalized dataset."""
        summary = dataset_summary(directory)
        if as_json:
            emit_json(summary)
            return
        err_console.print(f"[bold]{directory}[/]: {summary['accepted']}/{summary['captures']} accepted")
        for fmt, n in summary["formats"].items():
            err_console.print(f"  {fmt}: {n} episodes")
        for key, shape in summary.get("shapes", {}).items():
            err_console.print(f"  {key}: {tuple(shape)}")

    @group.command("build")
    @handle_errors
    @config_options(WriterConfig, "writer", only=("formats",))
    def build(
        directory: Path = typer.Argument(..., help="dataset dir written by synthesize"),
        writer: dict[str, Any] = FIELDS,
        as_json: bool = typer.Option(False, "--json", help="print report.json's content"),
    ) -> None:
        """Rebuild formats, report.json and figures from the shards (no new capture)."""
        from ..dataset.journal import JOURNAL_NAME
        from ..dataset.writer import DatasetWriter

        if not (directory / JOURNAL_NAME).exists():
            from ..errors import InputError

            raise InputError(f"not a dataset dir (no {JOURNAL_NAME})", directory)
        report = DatasetWriter(directory, formats=writer["formats"], resume=True).finalize()
        emit_summary(report.to_json(), as_json, f"built {', '.join(report.extra['formats']) or 'nothing'}: {report.accepted} episodes")


def dataset_summary(directory: Path) -> dict:
    """What ``dataset info`` prints: counts from episodes.jsonl and each built format."""
    from ..errors import InputError
    from ..dataset.journal import JOURNAL_NAME, read_journal
    from ..dataset.reader import READ_FORMATS, open_dataset

    journal = Path(directory) / JOURNAL_NAME
    if not journal.exists():
        raise InputError(f"not a dataset dir (no {JOURNAL_NAME})", directory)
    records = read_journal(journal).records
    out: dict = {
        "captures": len(records),
        "accepted": sum(1 for r in records if r["accepted"]),
        "formats": {},
    }
    for fmt in READ_FORMATS:
        try:
            ds = open_dataset(directory, fmt)
        except InputError:
            continue
        out["formats"][fmt] = len(ds)
        if len(ds) and "shapes" not in out:
            ep = ds.episode(0)
            out["shapes"] = {k: list(getattr(ep, k).shape) for k in ("point_cloud", "state", "action", "tcp_pose", "joints")}
    return out
