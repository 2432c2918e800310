"""``bidemosyn robot ...``: check a workcell's IK, validation and planning figures."""

from __future__ import annotations

import typer

from .common import emit_json, err_console, handle_errors


def register(app: typer.Typer) -> None:
    robot_app = typer.Typer(help="Robot model, IK, collision checking and planning.", no_args_is_help=True)
    app.add_typer(robot_app, name="robot")

    @robot_app.command("check")
    @handle_errors
    def check(
        workcell: str = typer.Argument(..., help="Built-in workcell name (primary, humanoid) or a workcell.yaml path."),
        samples: int = typer.Option(200, "--samples", min=1, help="IK targets; trajectories and blocked scenes: samples // 10 (at least 5)."),
        seed: int = typer.Option(0, "--seed", help="Random seed of every sampled configuration and scene."),
        json_out: bool = typer.Option(False, "--json", help="Print only the JSON figures on stdout."),
    ) -> None:
        """Measure IK success and speed, trajectory validation and planning times (the ``robot check`` protocol)."""
        import numpy as np
        from rich.progress import Progress

        from ..robot.check import run_check

        with Progress(console=err_console, transient=True) as bar:
            tasks: dict[str, int] = {}

            def tick(stage: str, i: int, n: int) -> None:
                if stage not in tasks:
                    tasks[stage] = bar.add_task(stage, total=n)
                bar.update(tasks[stage], completed=i)

            report = run_check(workcell, samples=samples, seed=seed, progress=tick)
        if json_out:
            emit_json(report.summary())
            return
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"robot check: {workcell} (seed {seed})")
        for col in ("figure", "value", "cases", "target"):
            table.add_column(col)
        table.add_row("IK success (1 mm, 0.5 deg)", f"{report.ik_success:.1%}", str(report.n_ik), ">= 99%")
        table.add_row("IK median", f"{report.ik_ms_median:.3f} ms", str(report.n_ik), "<= 0.5 ms")
        table.add_row("validation median (8 keyposes)", f"{report.validate_ms_median:.2f} ms", str(report.n_validate), "<= 10 ms")
        table.add_row("planning median (blocked)", f"{report.plan_ms_median:.1f} ms", str(report.n_plan), "<= 100 ms")
        table.add_row("planning success", f"{report.plan_success:.1%}", str(report.n_plan), "")
        if report.reach is not None:
            for arm, r in report.reach.arms.items():
                table.add_row(f"{arm.value} arm: own half of the workspace reached top-down", f"{r.own_half_share:.0%}",
                              str(len(r.points_xy)), "100%")
            table.add_row("workspace reached by either arm", f"{report.reach.either_share:.0%}", "", "100%")
        Console().print(table)
        for arm, r in (report.reach.arms.items() if report.reach is not None else ()):
            box = r.missed_box()
            if box is not None:
                lo, hi = np.round(box[0], 3).tolist(), np.round(box[1], 3).tolist()
                err_console.print(f"warning: the {arm.value} arm misses {1 - r.own_half_share:.0%} of its own half of the "
                                  f"workspace top-down (missed points within x, y {lo} .. {hi}); objects placed there "
                                  "are out of its reach: shrink or move workcell.yaml's 'workspace', or move the arm")
