"""``bidemosyn perceive``: masks, poses, boxes and ``T_demo_capture`` of a capture's objects."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from ..errors import AmbiguousObjectError, InputError
from .common import emit_json, handle_errors, new_file


WEIGHTED = ("florence2-sam2", "yoloe")
"""The segmenters that take ``--weights``."""


def run_perceive(capture_dir: Path, demo_dir: Path, segmenter: str | None = None,
                 weights: Path | None = None) -> tuple[dict, object, dict]:
    """Perceive the demo's observation and the capture; returns (json doc, capture, estimates).

    Every input is checked before any perception runs: the demo, its task spec and its
    workcell (a named workcell that does not load is an error), ``--segmenter``,
    ``--weights``, the capture and both frames' ``robot_state.json`` against the workcell."""
    from ..capture import check_robot_joints, load_capture
    from ..demo import load_demo
    from ..errors import InputError
    from ..geometry import T_to_pose7
    from ..perception import align, perceive
    from ..perception.orientation import ambiguous_orientation
    from ..perception.segment import segmenter_names
    from ..perception.specs import specs_from_demo
    from ..workcell import load_named_workcell

    if segmenter is not None and segmenter not in segmenter_names():
        raise InputError(f"unknown segmenter {segmenter!r}; valid names: {', '.join(segmenter_names())}",
                         field="--segmenter")
    if weights is not None and not weights.exists():
        raise InputError("not found; --weights takes a local weights file or folder", weights)
    demo = load_demo(demo_dir)
    obs = demo.observation_dir
    if obs is None:
        raise InputError("the demo has no observation/ capture dir (its first RGB-D frame)", Path(demo_dir))
    specs, task_seg = specs_from_demo(demo)
    name = segmenter or task_seg or "classic"
    if weights is not None and name not in WEIGHTED:
        raise InputError(f"the segmenter {name!r} takes no weights; --weights applies to {', '.join(WEIGHTED)}",
                         field="--weights")
    wc = load_named_workcell(demo.workcell, demo.path / "demo.json")
    capture = load_capture(capture_dir)
    check_robot_joints(capture, wc)
    observation = load_capture(obs)
    check_robot_joints(observation, wc)
    options = {"weights": weights} if weights is not None else {}
    demo_est = perceive(observation, specs, name, workcell=wc, **options)
    try:
        est = perceive(capture, specs, name, reference=demo_est, workcell=wc, **options)
    except AmbiguousObjectError as exc:
        raise InputError(f"stage perceive, reason ambiguous-object: {exc}") from exc
    if (why := ambiguous_orientation(est)) is not None:
        raise InputError(f"stage perceive, reason ambiguous-orientation: {why}", Path(capture_dir))
    doc = {"objects": {n: {"pose": T_to_pose7(e.T_world_obj).tolist(), "size": e.size.tolist(),
                           "points": int(len(e.points)),
                           "T_demo_capture": align(demo_est[n], e).tolist()} for n, e in est.items()}}
    return doc, capture, est


def register(app: typer.Typer) -> None:
    @app.command("perceive")
    @handle_errors
    def perceive_cmd(
        capture_dir: Path = typer.Argument(..., help="Capture dir (rgb.png, depth, camera.json)."),
        demo: Path = typer.Option(..., "--demo", help="Demo dir; its observation/ gives the reference poses."),
        segmenter: Optional[str] = typer.Option(None, "--segmenter",
                                                help="classic (default), masks, florence2-sam2, yoloe."),
        weights: Optional[Path] = typer.Option(None, "--weights", help="Local weights for florence2-sam2/yoloe."),
        json_out: bool = typer.Option(False, "--json", help="Print one JSON document on stdout."),
        viz: Optional[Path] = typer.Option(None, "--viz", help="Write masks, centroids and axes over the RGB "
                                           "to this new PNG."),
    ) -> None:
        """Segment the objects, estimate pose (Eq. 8-9) and box, and align to the demo (Eq. 11)."""
        if viz is not None:
            new_file(viz, "--viz")
            if not viz.parent.is_dir():
                raise InputError("no such folder; --viz writes into an existing folder", viz.parent)
        doc, capture, est = run_perceive(capture_dir, demo, segmenter, weights)
        if viz is not None:
            from ..perception.viz import save_overlay

            save_overlay(capture, est, new_file(viz, "--viz"))
        if json_out:
            emit_json(doc)
            return
        from rich.console import Console
        from rich.table import Table

        t = Table("object", "x, y, z (m)", "quat wxyz", "size l, w, h (m)", "points")
        for n, o in doc["objects"].items():
            p = o["pose"]
            t.add_row(n, " ".join(f"{v:.4f}" for v in p[:3]), " ".join(f"{v:.3f}" for v in p[3:]),
                      " ".join(f"{v:.3f}" for v in o["size"]), str(o["points"]))
        Console().print(t)
