"""ROS 2 messages as :class:`~.joint_log.JointLog`: the topics to read and how each message
type becomes channels. Shared by the rosbag2 and MCAP readers.

- ``sensor_msgs/msg/JointState``: one channel per ``name`` (``position``); messages with
  different name sets on one topic give one log each.
- ``std_msgs/msg/Float64`` on an arm's gripper topic (``left=/topic``): ``left_gripper``.
- ``std_msgs/msg/Float64MultiArray``: on an arm's topic one value (``{arm}_gripper``); on a
  topic for both arms two values, ``[left, right]``.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..errors import ConfigError, InputError, MissingExtraError
from .joint_log import JointLog, make_log

JOINT_STATE = "sensor_msgs/msg/JointState"
FLOAT64 = "std_msgs/msg/Float64"
FLOAT64_ARRAY = "std_msgs/msg/Float64MultiArray"
SUPPORTED = (JOINT_STATE, FLOAT64, FLOAT64_ARRAY)
CLOCKS = ("log", "header")


class TopicRequest(NamedTuple):
    """One topic to read: ``arm`` is ``left``/``right`` for an arm's gripper topic, else None."""

    topic: str
    arm: str | None = None
    gripper: bool = False


def topic_requests(joint_topic: str, gripper_topics: Sequence[str] = ()) -> list[TopicRequest]:
    """The joint topic and the gripper topics, each ``TOPIC`` (a JointState of finger joints
    or a two-value ``[left, right]`` array) or ``ARM=TOPIC`` (one arm's command)."""
    out = [TopicRequest(joint_topic)]
    for spec in gripper_topics:
        arm, sep, topic = spec.partition("=")
        if not sep:
            arm, topic = None, spec
        elif arm not in ("left", "right"):
            raise ConfigError(f"--gripper-topic: expected TOPIC or left=TOPIC / right=TOPIC, got {spec!r}", "gripper_topic")
        if not topic:
            raise ConfigError(f"--gripper-topic: empty topic in {spec!r}", "gripper_topic")
        out.append(TopicRequest(topic, arm, True))
    return out


def typestore() -> Any:
    """The ROS 2 (Humble) type store of ``rosbags``, which reads CDR."""
    try:
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise MissingExtraError("rosbags", "logs", "importing a ROS 2 log") from None
    return get_typestore(Stores.ROS2_HUMBLE)


def check_type(msgtype: str, request: TopicRequest, path: Path) -> None:
    if msgtype not in SUPPORTED:
        raise InputError(f"topic '{request.topic}' has type {msgtype}; supported: {', '.join(SUPPORTED)}", path)
    if not request.gripper and msgtype != JOINT_STATE:
        raise InputError(f"the joint topic '{request.topic}' has type {msgtype}, expected {JOINT_STATE}", path)
    if msgtype == FLOAT64 and request.arm is None:
        raise InputError(f"topic '{request.topic}' ({FLOAT64}) carries one arm's gripper: give "
                         f"--gripper-topic left={request.topic} or right={request.topic}", path)


def to_logs(request: TopicRequest, msgtype: str, messages: Iterable[tuple[int, Any]], path: Path,
            clock: str = "log", origin_ns: int = 0) -> list[JointLog]:
    """Decoded messages ``(log time ns, message)`` of one topic -> its logs.

    ``clock`` ``log`` stamps each message with its recording time; ``header`` with its
    ``header.stamp`` where it has a non-zero one. Times are seconds after ``origin_ns``.
    """
    if clock not in CLOCKS:
        raise ConfigError(f"clock must be one of {', '.join(CLOCKS)}, got {clock!r}", "clock")
    check_type(msgtype, request, path)
    groups: dict[tuple[str, ...], tuple[list[float], list[np.ndarray]]] = {}
    for i, (log_ns, msg) in enumerate(messages):
        ns = log_ns
        if clock == "header" and hasattr(msg, "header"):
            stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
            ns = stamp or log_ns
        names, values = _channels(request, msgtype, msg, path, i)
        ts, rows = groups.setdefault(names, ([], []))
        ts.append((ns - origin_ns) * 1e-9)
        rows.append(values)
    if not groups:
        raise InputError(f"topic '{request.topic}' has no messages", path)
    return [make_log(np.asarray(ts), names, np.asarray(rows), path, request.topic)
            for names, (ts, rows) in groups.items() if names]


def _channels(request: TopicRequest, msgtype: str, msg: Any, path: Path, i: int) -> tuple[tuple[str, ...], np.ndarray]:
    where = f"topic '{request.topic}' message {i}"
    if msgtype == JOINT_STATE:
        names, pos = tuple(msg.name), np.asarray(msg.position, float)
        if len(pos) != len(names):
            raise InputError(f"{where}: {len(names)} joint names but {len(pos)} positions", path)
        return names, pos
    values = np.atleast_1d(np.asarray(msg.data, float))
    if request.arm is not None:
        if len(values) != 1:
            raise InputError(f"{where}: expected one gripper value for the {request.arm} arm, got {len(values)}", path)
        return (f"{request.arm}_gripper",), values
    if len(values) != 2:
        raise InputError(f"{where}: expected two gripper values [left, right], got {len(values)} "
                         "(give left=TOPIC or right=TOPIC for one arm's topic)", path)
    return ("left_gripper", "right_gripper"), values


def missing_topics(requests: Sequence[TopicRequest], present: Iterable[str], path: Path) -> None:
    """An :class:`InputError` naming the first requested topic that the file lacks."""
    have = sorted(set(present))
    for r in requests:
        if r.topic not in have:
            raise InputError(f"no topic '{r.topic}'; the log has: {', '.join(have) or '(none)'}", path)
