"""Writers of small robot logs for the import tests, each with the library the reader uses.

A log here is ``t`` (N,) seconds, ``names`` (J,), ``q`` (N, J) and ``grip`` {arm: (N,) 0/1}.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

T0_NS = 1_700_000_000_000_000_000


def ns(t: float) -> int:
    return T0_NS + int(round(t * 1e9))


def _store():
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_HUMBLE)


def joint_state(ts, t: float, names, q):
    T = ts.types
    stamp = T["builtin_interfaces/msg/Time"](sec=ns(t) // 10**9, nanosec=ns(t) % 10**9)
    return T["sensor_msgs/msg/JointState"](
        header=T["std_msgs/msg/Header"](stamp=stamp, frame_id=""), name=list(names),
        position=np.asarray(q, float), velocity=np.zeros(0), effort=np.zeros(0))


def float64(ts, value: float):
    return ts.types["std_msgs/msg/Float64"](data=float(value))


def float64_array(ts, values):
    T = ts.types
    layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
    return T["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.asarray(values, float))


def changes(grip: dict[str, np.ndarray]) -> list[int]:
    """Sample indices where either gripper command changes (and 0)."""
    g = np.stack([grip["left"], grip["right"]], axis=1)
    return [0] + (np.flatnonzero(np.any(np.diff(g, axis=0) != 0, axis=1)) + 1).tolist()


def write_rosbag2(path: Path, t, names, q, grip, *, gripper: str = "array", empty_topic: str | None = None,
                  storage: str = "sqlite3") -> Path:
    """One JointState topic ``/joint_states``; the grippers as a two-value Float64MultiArray
    ``/gripper_command`` published on change (``gripper="array"``), or nothing more
    (``gripper="joints"``: the finger joints are columns of ``names``)."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    ts = _store()
    js, arr = "sensor_msgs/msg/JointState", "std_msgs/msg/Float64MultiArray"
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=9, storage_plugin=plugin) as w:
        cj = w.add_connection("/joint_states", js, typestore=ts)
        if empty_topic:
            w.add_connection(empty_topic, js, typestore=ts)
        msgs = [(ns(ti), 0, cj, ts.serialize_cdr(joint_state(ts, ti, names, qi), js)) for ti, qi in zip(t, q)]
        if gripper == "array":
            cg = w.add_connection("/gripper_command", arr, typestore=ts)
            msgs += [(ns(t[i]), 1, cg, ts.serialize_cdr(float64_array(ts, [grip["left"][i], grip["right"][i]]), arr))
                     for i in changes(grip)]
        for stamp, _, conn, data in sorted(msgs, key=lambda m: m[:2]):
            w.write(conn, stamp, data)
    return path


def write_mcap(path: Path, t, names, q, grip, *, arms: dict[str, list[int]]) -> Path:
    """Each arm's joints as its own JointState on ``/joint_states`` (two publishers, two name
    sets), each gripper a Float64 on ``/{arm}/gripper`` at every sample."""
    from mcap.writer import Writer

    ts = _store()
    with path.open("wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="bidemosyn-tests")
        sids = {m: w.register_schema(name=m, encoding="ros2msg", data=ts.generate_msgdef(m, ros_version=2)[0].encode())
                for m in ("sensor_msgs/msg/JointState", "std_msgs/msg/Float64")}
        cj = w.register_channel("/joint_states", "cdr", sids["sensor_msgs/msg/JointState"])
        cg = {a: w.register_channel(f"/{a}/gripper", "cdr", sids["std_msgs/msg/Float64"]) for a in ("left", "right")}
        seq = 0
        for i, ti in enumerate(t):
            for a, cols in arms.items():
                msg = joint_state(ts, ti, [names[c] for c in cols], q[i, cols])
                w.add_message(cj, ns(ti), bytes(ts.serialize_cdr(msg, "sensor_msgs/msg/JointState")), ns(ti), seq)
                data = bytes(ts.serialize_cdr(float64(ts, grip[a][i]), "std_msgs/msg/Float64"))
                w.add_message(cg[a], ns(ti), data, ns(ti), seq)
                seq += 1
        w.finish()
    return path


def write_lerobot(root: Path, t, names, q, grip, *, episode: int = 1, with_names: bool = True) -> Path:
    """A LeRobot-v3-style dataset: ``data/chunk-000/file-000.parquet`` holding episode 0 (a
    decoy: the same rows reversed) and ``episode``; the grippers are openings (1 open, 0
    closed) at the end of ``observation.state``; ``meta/info.json`` names the vector."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    state = np.concatenate([q, 1.0 - np.stack([grip["left"], grip["right"]], axis=1)], axis=1)
    columns = list(names) + ["left_gripper", "right_gripper"]
    n = len(t)
    rows = np.concatenate([state[::-1], state])
    table = pa.table({
        "observation.state": pa.array(rows.astype(np.float32).tolist(), pa.list_(pa.float32(), len(columns))),
        "timestamp": pa.array(np.r_[t, t].astype(np.float32)),
        "frame_index": pa.array(np.r_[np.arange(n), np.arange(n)].astype(np.int64)),
        "episode_index": pa.array(np.r_[np.zeros(n), np.full(n, episode)].astype(np.int64)),
    })
    (root / "data" / "chunk-000").mkdir(parents=True)
    pq.write_table(table, root / "data" / "chunk-000" / "file-000.parquet")
    feature = {"dtype": "float32", "shape": [len(columns)]}
    if with_names:
        feature["names"] = {"motors": columns}
    (root / "meta").mkdir()
    (root / "meta" / "info.json").write_text(json.dumps({"codebase_version": "v3.0", "fps": 20,
                                                          "features": {"observation.state": feature}}))
    return root


def write_csv(path: Path, t, names, q, grip) -> Path:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["t", *names, "left_gripper", "right_gripper"])
        for i, ti in enumerate(t):
            w.writerow([repr(float(ti)), *map(repr, map(float, q[i])), int(grip["left"][i]), int(grip["right"][i])])
    return path
