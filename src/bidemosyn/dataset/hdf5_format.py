"""robomimic HDF5: one file ``<dataset>/hdf5/data.hdf5`` holding every accepted demo.

Layout (demo ``i`` in capture-name order, K_i keyposes)::

    data                 attrs: total (rows), env_args (JSON), format, task
    data/demo_i          attrs: num_samples K_i, capture, meta (JSON), objects (JSON), dense_dt
    data/demo_i/obs/point_cloud (K_i, P, 6)   obs/state (K_i, 26)   obs/tcp_pose (K_i, 2, 7)
    data/demo_i/obs/gripper (K_i, 2)          obs/joints (K_i, 2, J)
    data/demo_i/actions  (K_i, 14)            rewards, dones (K_i,): 1 on the last row
    data/demo_i/dense/joints (T_i, 2, J)      dense/gripper (T_i, 2)
    mask/train           names of all demos (bytes)

Datasets are written without timestamps, so the same inputs give a byte-identical file.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from .collect import Collected

HDF5_RELPATH = Path("hdf5") / "data.hdf5"
OBS_KEYS = {"point_cloud": "point_cloud", "state": "state", "tcp_pose": "tcp_pose", "gripper": "gripper", "joints": "joints"}


def write_hdf5(col: Collected, path: Path, info: dict[str, Any]) -> Path:
    """Write ``col`` as a robomimic HDF5 file at ``path``."""
    import h5py

    names = []
    with h5py.File(path, "w", libver=("earliest", "v110")) as f:
        data = f.create_group("data", track_order=True)
        for i, capture in enumerate(col.captures):
            name = f"demo_{i}"
            names.append(name)
            rs, ds, h = col.episode_slice(i), col.dense_slice(i), col.headers[i]
            g = data.create_group(name)
            obs = g.create_group("obs")
            for key, src in OBS_KEYS.items():
                _put(obs, key, col.rows[src][rs])
            _put(g, "actions", col.rows["action"][rs])
            k = rs.stop - rs.start
            done = np.zeros(k, np.float32)
            done[-1] = 1.0
            _put(g, "rewards", done)
            _put(g, "dones", done)
            dense = g.create_group("dense")
            _put(dense, "joints", col.dense["dense_joints"][ds])
            _put(dense, "gripper", col.dense["dense_gripper"][ds])
            g.attrs["num_samples"] = k
            g.attrs["capture"] = capture
            g.attrs["dense_dt"] = float(h["dense_dt"])
            g.attrs["meta"] = json.dumps(h.get("meta", {}), sort_keys=True)
            g.attrs["objects"] = json.dumps(h.get("objects", {}), sort_keys=True)
        data.attrs["total"] = int(col.episode_ends[-1]) if len(col) else 0
        data.attrs["env_args"] = json.dumps(
            {
                "env_name": f"bidemosyn/{info.get('task')}",
                "type": "bidemosyn",
                "env_kwargs": {"workcell": info.get("workcell"), "base_poses": info.get("base_poses")},
            },
            sort_keys=True,
        )
        data.attrs["format"] = "bidemosyn.robomimic/1"
        data.attrs["task"] = str(info.get("task"))
        mask = f.create_group("mask")
        mask.create_dataset("train", data=np.array(names, dtype="S"), track_times=False)
    return path


def _put(group: Any, name: str, arr: np.ndarray) -> None:
    """A contiguous dataset without timestamps, via h5py's low-level API (~2x faster than
    ``create_dataset`` when writing thousands of small arrays)."""
    import h5py

    arr = np.ascontiguousarray(arr)
    dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
    dcpl.set_obj_track_times(False)
    space = h5py.h5s.create_simple(arr.shape) if arr.ndim else h5py.h5s.create(h5py.h5s.SCALAR)
    dset = h5py.h5d.create(group.id, name.encode(), h5py.h5t.py_create(arr.dtype), space, dcpl=dcpl)
    if arr.size:
        dset.write(h5py.h5s.ALL, h5py.h5s.ALL, arr)
