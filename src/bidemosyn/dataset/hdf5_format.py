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
    """Write ``col`` as a robomimic HDF5 file at ``path``.

    Groups, datasets and attributes are made with h5py's low-level API and shared property
    lists, types and spaces (the file is byte-identical to what ``create_group``,
    ``create_dataset`` and ``attrs[...] =`` give, at a third of the CPU for ~6000 objects);
    each demo's repeated cloud is built in a reused buffer, not as one (R, P, 6) array.
    """
    import h5py

    w = _LowLevel()
    names = []
    with h5py.File(path, "w", libver=("earliest", "v110")) as f:
        data = f.create_group("data", track_order=True)
        clouds = col.point_clouds
        buf = np.empty((0, *clouds.shape[1:]), clouds.dtype)
        for i, capture in enumerate(col.captures):
            name = f"demo_{i}"
            names.append(name)
            rs, ds, h = col.episode_slice(i), col.dense_slice(i), col.headers[i]
            k = rs.stop - rs.start
            if buf.shape[0] < k:
                buf = np.empty((k, *clouds.shape[1:]), clouds.dtype)
            buf[:k] = clouds[i]
            g = w.group(data.id, name)
            obs = w.group(g, "obs")
            w.put(obs, "point_cloud", buf[:k])
            for key in OBS_KEYS:
                if key != "point_cloud":
                    w.put(obs, key, col.rows[key][rs])
            w.put(g, "actions", col.rows["action"][rs])
            done = np.zeros(k, np.float32)
            done[-1] = 1.0
            w.put(g, "rewards", done)
            w.put(g, "dones", done)
            dense = w.group(g, "dense")
            w.put(dense, "joints", col.dense["dense_joints"][ds])
            w.put(dense, "gripper", col.dense["dense_gripper"][ds])
            w.attr(g, "num_samples", k)
            w.attr(g, "capture", capture)
            w.attr(g, "dense_dt", float(h["dense_dt"]))
            w.attr(g, "meta", json.dumps(h.get("meta", {}), sort_keys=True))
            w.attr(g, "objects", json.dumps(h.get("objects", {}), sort_keys=True))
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


class _LowLevel:
    """h5py low-level calls with the property lists, types and scalar space made once:
    the same objects as h5py's high-level ``create_group`` (no creation order, no
    timestamps), ``create_dataset`` (contiguous, no timestamps) and ``attrs[name] = v``
    (int64 / float64 / variable-length UTF-8 scalars)."""

    def __init__(self) -> None:
        import h5py

        self.h5 = h5py
        self.lcpl = h5py.h5p.create(h5py.h5p.LINK_CREATE)
        self.lcpl.set_create_intermediate_group(True)
        self.lcpl.set_char_encoding(h5py.h5t.CSET_ASCII)
        self.gcpl = h5py.h5p.create(h5py.h5p.GROUP_CREATE)
        self.gcpl.set_obj_track_times(False)
        self.dcpl = h5py.h5p.create(h5py.h5p.DATASET_CREATE)
        self.dcpl.set_obj_track_times(False)
        self.scalar = h5py.h5s.create_simple(())
        self.types: dict[Any, tuple[Any, Any]] = {}

    def group(self, parent: Any, name: str) -> Any:
        return self.h5.h5g.create(parent, name.encode(), lcpl=self.lcpl, gcpl=self.gcpl)

    def put(self, parent: Any, name: str, arr: np.ndarray) -> None:
        """A contiguous dataset ``name`` holding ``arr``."""
        h5 = self.h5
        arr = np.ascontiguousarray(arr)
        space = h5.h5s.create_simple(arr.shape) if arr.ndim else h5.h5s.create(h5.h5s.SCALAR)
        dset = h5.h5d.create(parent, name.encode(), self._type(arr.dtype)[1], space, dcpl=self.dcpl)
        if arr.size:
            dset.write(h5.h5s.ALL, h5.h5s.ALL, arr)

    def attr(self, parent: Any, name: str, value: int | float | str) -> None:
        """A scalar attribute, typed as h5py types a Python int, float or str."""
        dtype = self.h5.string_dtype() if isinstance(value, str) else np.asarray(value).dtype
        data = np.asarray(value, dtype=dtype)
        logical, exact = self._type(dtype)
        a = self.h5.h5a.create(parent, name.encode(), logical, self.scalar)
        a.write(data, mtype=exact)
        a.close()

    def _type(self, dtype: np.dtype) -> tuple[Any, Any]:
        """(logical, bit-exact) HDF5 types of ``dtype``, made once per dtype."""
        if dtype not in self.types:
            self.types[dtype] = (self.h5.h5t.py_create(dtype, logical=True), self.h5.h5t.py_create(dtype))
        return self.types[dtype]
