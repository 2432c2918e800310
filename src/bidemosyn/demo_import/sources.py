"""The log formats by name: ``read_log(kind, source, ...)`` dispatches to the reader, then
renames channels (``--joint-map``)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..errors import ConfigError, InputError, UnknownNameError
from .csv_log import read_csv_log
from .joint_log import JointLog, rename
from .lerobot import read_lerobot
from .mcap_log import read_mcap
from .rosbag import read_rosbag2

SOURCES = ("rosbag2", "mcap", "lerobot", "csv")


def parse_joint_map(text: str | None) -> dict[str, str]:
    """``"a=left_j1,b=left_j2"`` -> ``{"a": "left_j1", "b": "left_j2"}`` (log name = new name)."""
    out: dict[str, str] = {}
    for item in (s.strip() for s in (text or "").split(",")):
        if not item:
            continue
        old, sep, new = item.partition("=")
        if not sep or not old.strip() or not new.strip():
            raise ConfigError(f"--joint-map: expected LOG_NAME=NAME, got {item!r}", "joint_map")
        out[old.strip()] = new.strip()
    return out


def read_log(kind: str, source: str | Path, *, joint_topic: str = "/joint_states", gripper_topics: Sequence[str] = (),
             clock: str = "log", episode: int = 0, state_column: str = "observation.state",
             state_names: Sequence[str] | None = None, joint_map: dict[str, str] | None = None) -> list[JointLog]:
    """The joint logs of ``source`` read as ``kind`` (one of :data:`SOURCES`), channels renamed by ``joint_map``."""
    if kind == "rosbag2":
        logs = read_rosbag2(source, joint_topic, gripper_topics, clock)
    elif kind == "mcap":
        logs = read_mcap(source, joint_topic, gripper_topics, clock)
    elif kind == "lerobot":
        logs = read_lerobot(source, episode, state_column, state_names)
    elif kind == "csv":
        logs = read_csv_log(source)
    else:
        raise UnknownNameError("log format", kind, SOURCES)
    if not joint_map:
        return logs
    out = [rename(log, joint_map) for log in logs]
    for log in out:
        if len(set(log.names)) != len(log.names):
            raise InputError(f"--joint-map gives two channels of {log.where} the same name: {', '.join(log.names)}", log.path)
    return out
