"""Read a ROS 2 bag (a rosbag2 folder, sqlite3 or MCAP storage) with ``rosbags``."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..errors import InputError, MissingExtraError
from .joint_log import JointLog
from .ros_messages import missing_topics, to_logs, topic_requests, typestore


def read_rosbag2(path: str | Path, joint_topic: str = "/joint_states", gripper_topics: Sequence[str] = (),
                 clock: str = "log") -> list[JointLog]:
    """The joint topic and the gripper topics of a rosbag2 folder as logs (see
    :mod:`.ros_messages` for the message types and ``gripper_topics``)."""
    try:
        from rosbags.rosbag2 import Reader, ReaderError
    except ImportError:
        raise MissingExtraError("rosbags", "logs", "importing a ROS 2 bag") from None
    path = Path(path)
    if not path.exists():
        raise InputError("ROS 2 bag not found", path)
    requests = topic_requests(joint_topic, gripper_topics)
    store = typestore()
    try:
        with Reader(path) as reader:
            missing_topics(requests, (c.topic for c in reader.connections), path)
            origin = reader.start_time
            out: list[JointLog] = []
            for r in requests:
                conns = [c for c in reader.connections if c.topic == r.topic]
                msgtype = conns[0].msgtype
                raw = ((ns, data) for _, ns, data in reader.messages(connections=conns))
                msgs = ((ns, store.deserialize_cdr(data, msgtype)) for ns, data in raw)
                out += to_logs(r, msgtype, msgs, path, clock, origin)
    except (ReaderError, FileNotFoundError) as exc:
        raise InputError(f"not a readable ROS 2 bag ({exc})", path) from None
    return out
