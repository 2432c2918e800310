"""Read an MCAP file of ROS 2 messages: ``mcap`` reads the records, ``rosbags`` decodes the
CDR payloads (so ``mcap-ros2-support`` is not needed)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from ..errors import InputError, MissingExtraError
from .joint_log import JointLog
from .ros_messages import missing_topics, to_logs, topic_requests, typestore


def read_mcap(path: str | Path, joint_topic: str = "/joint_states", gripper_topics: Sequence[str] = (),
              clock: str = "log") -> list[JointLog]:
    """The joint topic and the gripper topics of an ``.mcap`` file as logs (see
    :mod:`.ros_messages`); every message must be CDR-encoded with a ROS 2 schema name."""
    try:
        from mcap.exceptions import McapError
        from mcap.reader import make_reader
    except ImportError:
        raise MissingExtraError("mcap", "logs", "importing an MCAP log") from None
    path = Path(path)
    if path.is_dir():
        raise InputError("is a folder; give the .mcap file (or --from rosbag2 for a bag folder)", path)
    if not path.is_file():
        raise InputError("MCAP file not found", path)
    requests = topic_requests(joint_topic, gripper_topics)
    store = typestore()
    per_topic: dict[str, tuple[str, list]] = {}
    try:
        with path.open("rb") as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            topics = ({c.topic for c in summary.channels.values()} if summary is not None else None)
            if topics is not None:
                missing_topics(requests, topics, path)
            for schema, channel, message in reader.iter_messages(topics=[r.topic for r in requests]):
                if channel.message_encoding != "cdr" or schema is None:
                    raise InputError(f"topic '{channel.topic}' is encoded as {channel.message_encoding!r}; "
                                     "only ROS 2 CDR messages are read", path)
                msgtype = schema.name
                if msgtype not in store.types:
                    msgtype = msgtype.replace("/", "/msg/", 1) if "/msg/" not in msgtype else msgtype
                _, msgs = per_topic.setdefault(channel.topic, (msgtype, []))
                msgs.append((message.log_time, message.data))
    except (McapError, ValueError, EOFError) as exc:
        raise InputError(f"not a readable MCAP file ({exc})", path) from None
    if topics is None:
        missing_topics(requests, per_topic, path)
    origin = min((m[0][0] for _, m in per_topic.values() if m), default=0)
    out: list[JointLog] = []
    for r in requests:
        msgtype, raw = per_topic.get(r.topic, ("", []))
        if not raw:
            raise InputError(f"topic '{r.topic}' has no messages", path)
        msgs = ((ns, _decode(store, data, msgtype, r.topic, path)) for ns, data in raw)
        out += to_logs(r, msgtype, msgs, path, clock, origin)
    return out


def _decode(store, data: bytes, msgtype: str, topic: str, path: Path):
    if msgtype not in store.types:
        raise InputError(f"topic '{topic}' has the unknown message type {msgtype!r}", path)
    try:
        return store.deserialize_cdr(data, msgtype)
    except Exception as exc:  # a truncated or foreign payload
        raise InputError(f"topic '{topic}': cannot decode a {msgtype} message ({exc})", path) from None
