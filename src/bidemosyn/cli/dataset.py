"""``bidemosyn dataset``: inspect a dataset dir, verify its stored bytes, or rebuild its formats from the shards."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Optional

import typer

from ..dataset.writer import WriterConfig
from .common import EXIT_INPUT, emit_json, emit_summary, err_console, handle_errors, new_file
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
        """Counts, formats and the first episode's shapes of a finalized dataset (exit 2 when
        a format is damaged or disagrees with episodes.jsonl)."""
        summary = dataset_summary(directory)
        if as_json:
            emit_json(summary)
        else:
            err_console.print(f"[bold]{directory}[/]: {summary['accepted']}/{summary['captures']} accepted")
            for fmt, n in summary["formats"].items():
                err_console.print(f"  {fmt}: {n} episodes")
            for key, shape in summary.get("shapes", {}).items():
                err_console.print(f"  {key}: {tuple(shape)}")
        for fmt, why in summary["damaged"].items():
            err_console.print(f"[bold red]error:[/] {fmt}: {why}", highlight=False, soft_wrap=True)
        if summary["damaged"]:
            err_console.print(f"run `bidemosyn dataset verify {directory}` for every damaged file", highlight=False)
            raise typer.Exit(EXIT_INPUT)

    @group.command("verify")
    @handle_errors
    def verify(
        directory: Path = typer.Argument(..., help="dataset dir (holds episodes.jsonl)"),
        as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
    ) -> None:
        """Check every shard and format file against its recorded sha256, and the formats
        against episodes.jsonl (counts, order, per-episode digests). Exit 0 when whole, 2
        with the list of damaged files otherwise."""
        from ..dataset.verify import verify_dataset

        result = verify_dataset(directory)
        if as_json:
            emit_json(result.to_json())
        for p in result.problems:
            err_console.print(f"[bold red]damaged:[/] {p.file}: {p.problem}", highlight=False, soft_wrap=True)
        if result.ok:
            if not as_json:
                formats = ", ".join(f"{f} {n}" for f, n in result.formats.items()) or "none built"
                err_console.print(f"{directory}: whole ({result.files} files checked; {result.accepted}/"
                                  f"{result.captures} accepted; episodes per format: {formats})")
            return
        err_console.print(f"{len(result.problems)} problem(s) in {directory}", highlight=False)
        raise typer.Exit(EXIT_INPUT)

    @group.command("view")
    @handle_errors
    def view(
        directory: Path = typer.Argument(..., help="dataset dir (holds episodes.jsonl and a built format)"),
        episode: int = typer.Option(0, "--episode", help="episode index in the dataset (0 = the first accepted capture)"),
        captures: Optional[Path] = typer.Option(None, "--captures", help="folder of the capture dirs the dataset "
                                                "was synthesized from (default: the one dataset.json records)"),
        png: Optional[Path] = typer.Option(None, "--png", help="write the capture image with the episode drawn on "
                                           "it here (a new file)"),
        rrd: Optional[Path] = typer.Option(None, "--rrd", help="write a Rerun recording of the episode here (a new "
                                           "file; extra 'viz')"),
        as_json: bool = typer.Option(False, "--json", help="print one JSON document"),
    ) -> None:
        """Draw one episode on the image of its capture (TCP paths, keyposes with gripper
        state, perceived object frames) and/or write it as a Rerun recording (the capture's
        point cloud, keypose frames, paths, object boxes and the robot along the path)."""
        from ..dataset.view import episode_png, load_episode_view, write_png

        from ..errors import InputError

        if png is None and rrd is None:
            raise InputError("nothing to write: give --png OUT.png and/or --rrd OUT.rrd")
        if png is not None and rrd is not None and png.absolute() == rrd.absolute():
            raise InputError("--png and --rrd name the same file: give two paths", png)
        for path, option in ((png, "--png"), (rrd, "--rrd")):
            if path is not None:
                new_file(path, option)  # before any work: an existing file is refused at once
        if rrd is not None:
            from ..dataset.view_rrd import require_rerun

            require_rerun()  # a missing extra is named before the episode is loaded
        v = load_episode_view(directory, episode, captures)
        written: dict[str, str] = {}
        if png is not None:
            written["png"] = str(write_png(episode_png(v), png))
        if rrd is not None:
            from ..dataset.view_rrd import episode_rrd

            written["rrd"] = str(episode_rrd(v, rrd, directory / "dataset.json"))
        emit_summary({"episode": episode, "capture": v.capture.name, "capture_dir": str(v.capture.path),
                      "dense": v.dense, **written}, as_json,
                     f"episode {episode} ({v.capture.name}): wrote {', '.join(written.values())}")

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
        w = DatasetWriter(directory, formats=writer["formats"], resume=True)
        for r in w.recovery:
            where = "" if r["action"] == "adopted" else (
                f" -> {r.get('quarantine', 'nothing to keep')}; its capture is to be redone (`synthesize --resume`)")
            err_console.print(f"[bold yellow]warning:[/] {r['file']}: {r['problem']}: {r['action']}{where}",
                              highlight=False, soft_wrap=True)
        report = w.finalize()
        emit_summary(report.to_json(), as_json, f"built {', '.join(report.extra['formats']) or 'nothing'}: {report.accepted} episodes")


def dataset_summary(directory: Path) -> dict:
    """What ``dataset info`` prints: counts from episodes.jsonl and each built format;
    ``damaged`` maps each format that does not read back whole, or whose episode count
    differs from the accepted lines, to why."""
    from ..errors import InputError
    from ..dataset.journal import JOURNAL_NAME, read_journal
    from ..dataset.manifest import FORMAT_RELPATHS
    from ..dataset.reader import READ_FORMATS, open_dataset

    journal = Path(directory) / JOURNAL_NAME
    if not journal.exists():
        raise InputError(f"not a dataset dir (no {JOURNAL_NAME})", directory)
    records = read_journal(journal).records
    out: dict = {
        "captures": len(records),
        "accepted": sum(1 for r in records if r["accepted"]),
        "formats": {},
        "damaged": {},
    }
    for fmt in READ_FORMATS:
        if not (Path(directory) / FORMAT_RELPATHS[fmt]).exists():
            continue  # not built
        try:
            with open_dataset(directory, fmt) as ds:
                out["formats"][fmt] = len(ds)
                if len(ds) and "shapes" not in out:
                    ep = ds.episode(0)
                    out["shapes"] = {k: list(getattr(ep, k).shape) for k in ("point_cloud", "state", "action", "tcp_pose", "joints")}
        except (InputError, OSError, ValueError, KeyError) as exc:
            out["damaged"][fmt] = str(exc)
            continue
        if len(ds) != out["accepted"]:
            out["damaged"][fmt] = (f"holds {len(ds)} episodes but {JOURNAL_NAME} lists {out['accepted']} accepted "
                                   "captures (a damaged journal or format: `bidemosyn dataset build` recovers "
                                   "journal lines from the shards and rebuilds the formats)")
    return out
