"""Joint logs -> a demo dir: one common clock, FK through the workcell's model, binary
gripper commands, keyposes at the pauses (:func:`~bidemosyn.deconstruct.keyposes.stream_to_keyposes`),
written atomically into a new folder."""

from __future__ import annotations

import os
import shutil
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..capture import load_capture
from ..deconstruct.keyposes import PauseDetection, stream_to_keyposes
from ..demo import ARMS, Arm, ArmState, DemoObject, Demonstration, Keypose, Stream, load_demo, save_demo
from ..errors import ConfigError, InputError
from ..geometry import T_to_pose7
from ..robot.model import RobotModel
from .config import ImportConfig
from .gripper import command_from_value, default_threshold, opening_from_fingers
from .joint_log import JointLog, find_channel, hold, interpolate

class ArmTrack(NamedTuple):
    """One arm on the common clock: joints (N, n), gripper commands (N,), and where the
    gripper came from (``"left_gripper on topic '/g'"``)."""

    joints: np.ndarray
    gripper: np.ndarray
    gripper_source: str


def parse_objects(text: str) -> list[DemoObject]:
    """``"bottle:left:bottle,mug:right"`` -> objects (``name:arm[:prompt]``, prompt defaults to the name)."""
    out = []
    for item in (s.strip() for s in text.split(",")):
        if not item:
            continue
        parts = item.split(":")
        if len(parts) not in (2, 3) or not parts[0] or parts[1] not in ("left", "right"):
            raise ConfigError(f"--objects: expected name:arm[:prompt] with arm left or right, got {item!r}", "objects")
        out.append(DemoObject(parts[0], parts[2] if len(parts) == 3 and parts[2] else parts[0], Arm(parts[1])))
    if len({o.name for o in out}) != len(out):
        raise ConfigError(f"--objects names an object twice: {text!r}", "objects")
    if not out:
        raise ConfigError("--objects: give at least one object (name:arm[:prompt])", "objects")
    return out


def common_clock(logs: list[JointLog], rate: float) -> np.ndarray:
    """Times at ``rate`` Hz over the span that every log covers."""
    t0, t1 = max(log.t[0] for log in logs), min(log.t[-1] for log in logs)
    if t1 - t0 < 1.0 / rate:
        spans = "; ".join(f"{log.where}: {log.t[0]:.3f}..{log.t[-1]:.3f} s" for log in logs)
        raise InputError(f"the joint channels overlap for less than one sample at {rate:g} Hz ({spans})", logs[0].path)
    n = int(np.floor((t1 - t0) * rate + 1e-6)) + 1
    return t0 + np.arange(n) / rate


def arm_tracks(logs: list[JointLog], robot: RobotModel, config: ImportConfig) -> tuple[np.ndarray, dict[Arm, ArmTrack]]:
    """The common clock (N,) and each arm's joints and gripper commands on it."""
    if not logs:
        raise InputError("the log has no joint channels")
    sources: dict[Arm, list[JointLog]] = {}
    for arm in ARMS:
        sources[arm] = []
        for j in robot.arms[arm].joints:
            log = find_channel(logs, j)
            if log is None:
                where = "; ".join(f"{lg.where}: {', '.join(lg.names)}" for lg in logs)[:600]
                topics = " and ".join(dict.fromkeys(lg.where for lg in logs))
                raise InputError(f"{topics} has no joint '{j}' (the {arm.value} arm of workcell "
                                 f"'{robot.workcell.name}'); the log has: {where}", logs[0].path)
            sources[arm].append(log)
    used = list({id(lg): lg for lgs in sources.values() for lg in lgs}.values())
    t = common_clock(used, config.rate)
    tracks = {}
    for arm in ARMS:
        a = robot.arms[arm]
        q = np.stack([interpolate(lg, j, t) for lg, j in zip(sources[arm], a.joints)], axis=1)
        tracks[arm] = ArmTrack(q, *_gripper(logs, robot, arm, t, config))
    return t, tracks


def _gripper(logs: list[JointLog], robot: RobotModel, arm: Arm, t: np.ndarray, config: ImportConfig) -> tuple[np.ndarray, str]:
    a, cfg = robot.arms[arm], robot.workcell.arms[arm.value]
    name = f"{arm.value}_gripper"
    log = find_channel(logs, name)
    if log is not None:
        thr = config.gripper_threshold
        thr = default_threshold(config.gripper_value, cfg.gripper_max_opening) if thr is None else thr
        return command_from_value(hold(log, name, t), config.gripper_value, thr), f"{name} on {log.where}"
    fingers = list(cfg.gripper_joints)
    found = [find_channel(logs, j) for j in fingers]
    if fingers and all(found):
        q = np.stack([interpolate(lg, j, t) for lg, j in zip(found, fingers)], axis=1)
        opening = opening_from_fingers(q, a.gripper_open, a.gripper_closed)
        thr = 0.5 if config.gripper_threshold is None else config.gripper_threshold
        return (opening < thr).astype(int), f"finger joints {', '.join(fingers)} on {found[0].where}"
    also = f" or the finger joints {', '.join(fingers)}" if fingers else ""
    raise InputError(f"no gripper signal for the {arm.value} arm: expected a channel '{name}'{also} "
                     "(give --gripper-topic for a ROS log)", logs[0].path)


def build_demo(logs: list[JointLog], robot: RobotModel, objects: list[DemoObject], *, task: str, workcell: str,
               config: ImportConfig = ImportConfig(), source: dict[str, Any] | None = None) -> Demonstration:
    """The demo of a joint log: stream (t from 0, FK TCP poses, gripper commands) and keyposes
    with joints; ``source`` is kept in ``demo.json`` as ``source``."""
    t, tracks = arm_tracks(logs, robot, config)
    poses = {arm: np.array([T_to_pose7(robot.fk(arm, q)) for q in tracks[arm].joints]) for arm in ARMS}
    stream = Stream(t - t[0], poses[Arm.LEFT], tracks[Arm.LEFT].gripper, poses[Arm.RIGHT], tracks[Arm.RIGHT].gripper)
    keyposes = []
    for k in stream_to_keyposes(stream, PauseDetection(config.speed_threshold, config.angular_threshold, config.min_pause)):
        i = int(np.argmin(np.abs(stream.t - k.t)))
        states = [ArmState(k.arm(a).T_world_tcp, k.arm(a).gripper, tracks[a].joints[i]) for a in ARMS]
        keyposes.append(Keypose(k.t, *states))
    info = dict(source or {})
    gap = max(float(np.max(np.diff(lg.t), initial=0.0)) for lg in logs)
    info.update({"rate_hz": config.rate, "samples": len(t), "duration_s": float(stream.t[-1]), "max_gap_s": gap,
                 "gripper": {a.value: tracks[a].gripper_source for a in ARMS}})
    return Demonstration(task, workcell, objects, keyposes, stream=stream, extra={"source": info})


def check_new_dir(out: Path) -> Path:
    """``out`` as a demo dir to create: an :class:`InputError` if it exists and is not an empty folder."""
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise InputError("exists and is not empty; demo import never overwrites (give a new --out)", out)
    return out


def write_demo_dir(demo: Demonstration, out: str | Path, observation: str | Path | None = None) -> Path:
    """Write ``demo`` (and a copy of the capture dir ``observation``) into the new folder
    ``out``: everything goes into a temporary sibling, is loaded back, then renamed into place."""
    out = check_new_dir(Path(out))
    if observation is not None:
        load_capture(observation)  # validates before anything is written
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.parent / f".{out.name}.import-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        save_demo(demo, tmp)
        if observation is not None:
            shutil.copytree(observation, tmp / "observation")
        load_demo(tmp)
        check_new_dir(out)
        if out.exists():
            out.rmdir()
        os.rename(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    demo.path = out
    return out
