"""``bidemosyn demo import``: a demo dir from a robot's joint log."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer

from .common import emit_json, err_console, handle_errors
from .options import FIELDS, config_options

demo_app = typer.Typer(name="demo", help="Demo dirs from recorded robot logs.", no_args_is_help=True,
                       add_completion=False)


def register(app: typer.Typer) -> None:
    """Attach ``demo`` to the main app."""
    from ..demo_import.config import ImportConfig

    @demo_app.command("import")
    @handle_errors
    @config_options(ImportConfig, "settings",
                    unset={"gripper_threshold": "0.5 normalised; with --gripper-value width half the "
                                                "workcell's gripper_max_opening (m)"})
    def import_(source: Path = typer.Argument(..., help="the log: a rosbag2 folder, an .mcap file, a LeRobot "
                                                       "dataset folder or a .csv file"),
                workcell: str = typer.Option(..., "--workcell", help="workcell name or workcell.yaml path"),
                kind: str = typer.Option(..., "--from", help="rosbag2, mcap, lerobot or csv"),
                out: Path = typer.Option(..., "--out", help="demo dir to create (a new or empty folder)"),
                task: str = typer.Option("imported", "--task", help="task name written into demo.json"),
                objects: Optional[str] = typer.Option(None, "--objects", help="name:arm[:prompt],... (arm left or "
                                                      "right); default: the twin task's objects when --task names one"),
                joint_topic: str = typer.Option("/joint_states", "--joint-topic",
                                                help="ROS: the sensor_msgs/msg/JointState topic of the arm joints"),
                gripper_topic: Optional[list[str]] = typer.Option(
                    None, "--gripper-topic", help="ROS: TOPIC (a JointState of finger joints, or a "
                    "Float64MultiArray of two values, left then right) or left=TOPIC / right=TOPIC (a Float64 or one-value array); "
                    "repeatable. Default: the grippers are on the joint topic"),
                clock: str = typer.Option("log", "--clock", help="ROS: stamp messages by their recording time "
                                          "(log) or by header.stamp where they have one (header)"),
                episode: int = typer.Option(0, "--episode", help="LeRobot: episode_index to import"),
                state_column: str = typer.Option("observation.state", "--state-column",
                                                 help="LeRobot: the joint vector column"),
                state_names: Optional[str] = typer.Option(None, "--state-names", help="LeRobot: comma-separated "
                                                          "channel names of the vector (default: meta/info.json)"),
                joint_map: Optional[str] = typer.Option(None, "--joint-map", help="LOG_NAME=NAME,...: rename the "
                                                        "log's channels to the workcell's joints or left_gripper/right_gripper"),
                observation: Optional[Path] = typer.Option(None, "--observation",
                                                           help="a capture dir to copy in as observation/"),
                json: bool = typer.Option(False, "--json", help="print one JSON summary on stdout"),
                settings: dict = FIELDS) -> None:
        """Turn a recorded joint log into stream.npz and demo.json (FK through the workcell's
        model, keyposes at the pauses); see docs/demo_import.md."""
        import numpy as np

        from ..demo_import.sources import parse_joint_map, read_log
        from ..demo_import.build import build_demo, check_new_dir, parse_objects, write_demo_dir
        from ..robot.model import RobotModel
        from ..workcell import load_workcell

        check_new_dir(out)
        config = ImportConfig(**settings)
        objs = parse_objects(objects) if objects is not None else _task_objects(task)
        wc = load_workcell(workcell)
        names = [s.strip() for s in state_names.split(",") if s.strip()] if state_names else None
        logs = read_log(kind, source, joint_topic=joint_topic, gripper_topics=gripper_topic or (), clock=clock,
                        episode=episode, state_column=state_column, state_names=names,
                        joint_map=parse_joint_map(joint_map))
        wc_field = str(Path(workcell).resolve()) if Path(workcell).is_file() else workcell
        src = {"log": str(source.resolve()), "format": kind}
        if kind in ("rosbag2", "mcap"):
            src |= {"joint_topic": joint_topic, "gripper_topics": list(gripper_topic or ()), "clock": clock}
        elif kind == "lerobot":
            src |= {"episode": episode, "column": state_column}
        demo = build_demo(logs, RobotModel.from_workcell(wc), objs, task=task, workcell=wc_field, config=config,
                          source=src)
        path = write_demo_dir(demo, out, observation)
        s = demo.stream
        summary = {"demo": str(path), "task": task, "workcell": wc_field, "keyposes": len(demo.keyposes),
                   "samples": len(s.t), "duration_s": float(s.t[-1]), "rate_hz": config.rate,
                   "gripper": demo.extra["source"]["gripper"],
                   "gripper_switches": {"left": int(np.count_nonzero(np.diff(s.left_gripper))),
                                        "right": int(np.count_nonzero(np.diff(s.right_gripper)))}}
        if json:
            emit_json(summary)
        else:
            err_console.print(f"wrote {path} ({len(demo.keyposes)} keyposes from {summary['samples']} samples, "
                              f"{summary['duration_s']:.1f} s)")

    app.add_typer(demo_app, name="demo")


def _task_objects(task: str):
    """The objects of the twin task ``task``, for a log of a twin task imported without --objects."""
    from ..demo import DemoObject
    from ..errors import InputError
    from ..twin.tasks import TASKS, get_task

    if task not in TASKS:
        raise InputError(f"give --objects name:arm[:prompt],... (task '{task}' is not a twin task whose objects "
                         "could stand in)")
    return [DemoObject(o.name, o.prompt, o.arm) for o in get_task(task).objects]
