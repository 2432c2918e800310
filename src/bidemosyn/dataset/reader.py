"""Read a finalized dataset back, episode by episode, from any of its formats.

>>> ds = open_dataset("runs/pouring")          # zarr if built, else hdf5, else lerobot
>>> ep = ds.episode(0); ep.state.shape          # (K, 26)

Used by training and by ``bidemosyn twin replay``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from ..errors import InputError, UnknownNameError
from .hdf5_format import HDF5_RELPATH
from .lerobot_format import LEROBOT_RELPATH
from .manifest import check_format
from .zarr_format import ZARR_FORMAT, ZARR_RELPATH


class EpisodeData(NamedTuple):
    """One stored episode (K keyposes, P points, J joints per arm, T dense steps).

    point_cloud (P, 6); state (K, 26); action (K, 14); tcp_pose (K, 2, 7) world pose7 of
    (left, right); gripper (K, 2); joints (K, 2, J); dense_joints (T, 2, J) or None;
    dense_gripper (T, 2) or None; dense_dt (s) or None; capture; objects; meta.
    """

    capture: str
    point_cloud: np.ndarray
    state: np.ndarray
    action: np.ndarray
    tcp_pose: np.ndarray
    gripper: np.ndarray
    joints: np.ndarray
    dense_joints: np.ndarray | None
    dense_gripper: np.ndarray | None
    dense_dt: float | None
    objects: dict[str, Any]
    meta: dict[str, Any]


READ_FORMATS = ("zarr", "hdf5", "lerobot")


def open_dataset(path: str | Path, format: str | None = None) -> "ZarrDataset | Hdf5Dataset | LeRobotReader":
    """Open a dataset dir (or a ``data.zarr`` / ``data.hdf5`` / lerobot dir directly).

    ``format`` picks one of ``zarr``, ``hdf5``, ``lerobot``; by default the first built. A
    format whose files differ from those its ``dataset.json`` records (a file missing,
    truncated or added) is refused with :class:`~bidemosyn.dataset.manifest.DamagedFormatError`
    (an ``InputError``) that names them.
    """
    p = Path(path)
    if format is not None and format not in READ_FORMATS:
        raise UnknownNameError("dataset format", format, READ_FORMATS)
    if p.suffix == ".zarr" or (p / ".zgroup").exists():
        return _open_checked(p, "zarr")
    if p.suffix in (".hdf5", ".h5"):
        return _open_checked(p, "hdf5")
    if (p / "meta" / "info.json").exists():
        return _open_checked(p, "lerobot")
    candidates = {"zarr": p / ZARR_RELPATH, "hdf5": p / HDF5_RELPATH, "lerobot": p / LEROBOT_RELPATH}
    order = [format] if format else list(READ_FORMATS)
    for name in order:
        if candidates[name].exists():
            return _open_checked(candidates[name], name)
    raise InputError(f"no finalized {format or 'zarr, hdf5 or lerobot'} dataset here (run finalize first)", p)


def _open_checked(path: Path, fmt: str) -> "ZarrDataset | Hdf5Dataset | LeRobotReader":
    """The reader of format ``fmt`` at ``path``, once its files match the dataset's record."""
    check_format(path, fmt)
    return READERS[fmt](path)


class _Reader:
    """Shared by the readers: ``with open_dataset(d) as ds: ...`` closes open files."""

    captures: list[str]

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __iter__(self):
        return (self.episode(i) for i in range(len(self)))  # type: ignore[attr-defined]


class _Ends:
    def __init__(self, ends: np.ndarray):
        self.ends = np.asarray(ends, np.int64)

    def slice(self, i: int) -> slice:
        if not 0 <= i < len(self.ends):
            raise IndexError(f"episode {i} out of range: the dataset has {len(self.ends)}")
        return slice(0 if i == 0 else int(self.ends[i - 1]), int(self.ends[i]))


class ZarrDataset(_Reader):
    """The DP3 zarr store (see :mod:`bidemosyn.dataset.zarr_format`)."""

    def __init__(self, path: Path):
        import zarr

        self.path = path
        try:
            self.root = zarr.open_group(str(path), mode="r")
        except Exception as exc:  # zarr raises several types for a missing or foreign store
            raise InputError(f"not a readable zarr group ({exc})", path) from None
        self.attrs = dict(self.root.attrs)
        if self.attrs.get("format") != ZARR_FORMAT:
            raise InputError(f"expected format {ZARR_FORMAT!r}, got {self.attrs.get('format')!r}", path, "format")
        self.captures: list[str] = list(self.attrs["captures"])
        self._rows = _Ends(self.root["meta/episode_ends"][:])
        self._dense = _Ends(self.root["dense/episode_ends"][:])
        self._episodes = self.root["meta"].attrs.get("episodes", [{}] * len(self.captures))

    def __len__(self) -> int:
        return len(self.captures)

    def episode(self, i: int) -> EpisodeData:
        r, d, g = self._rows.slice(i), self._dense.slice(i), self.root
        info = self._episodes[i]
        return EpisodeData(
            capture=self.captures[i],
            point_cloud=g["data/point_cloud"][r.start],
            state=g["data/state"][r],
            action=g["data/action"][r],
            tcp_pose=g["data/tcp_pose"][r],
            gripper=g["data/gripper"][r],
            joints=g["data/joints"][r],
            dense_joints=g["dense/joints"][d],
            dense_gripper=g["dense/gripper"][d],
            dense_dt=float(self.attrs["dense_dt"][i]),
            objects=info.get("objects", {}),
            meta=info.get("meta", {}),
        )


class Hdf5Dataset(_Reader):
    """The robomimic HDF5 file (see :mod:`bidemosyn.dataset.hdf5_format`)."""

    def __init__(self, path: Path):
        import h5py

        self.path = path
        try:
            self.file = h5py.File(path, "r")
        except OSError as exc:
            raise InputError(f"not a readable HDF5 file ({exc})", path) from None
        if "data" not in self.file:
            raise InputError("missing group 'data'", path, "data")
        self._names = sorted(self.file["data"].keys(), key=lambda n: int(n.split("_")[-1]))
        self.captures = [str(self.file["data"][n].attrs["capture"]) for n in self._names]

    def __len__(self) -> int:
        return len(self._names)

    def episode(self, i: int) -> EpisodeData:
        if not 0 <= i < len(self._names):
            raise IndexError(f"episode {i} out of range: the dataset has {len(self._names)}")
        g = self.file["data"][self._names[i]]
        obs = g["obs"]
        return EpisodeData(
            capture=str(g.attrs["capture"]),
            point_cloud=obs["point_cloud"][0],
            state=obs["state"][:],
            action=g["actions"][:],
            tcp_pose=obs["tcp_pose"][:],
            gripper=obs["gripper"][:],
            joints=obs["joints"][:],
            dense_joints=g["dense/joints"][:],
            dense_gripper=g["dense/gripper"][:],
            dense_dt=float(g.attrs["dense_dt"]),
            objects=json.loads(g.attrs["objects"]),
            meta=json.loads(g.attrs["meta"]),
        )

    def close(self) -> None:
        self.file.close()


class LeRobotReader(_Reader):
    """A LeRobot v3.0 dir written by this package, read with pyarrow (no lerobot needed).

    It has no dense trajectory, objects or meta (those live in the other formats).
    """

    def __init__(self, root: Path):
        import pyarrow.parquet as pq

        self.path = root
        try:
            info = json.loads((root / "meta" / "info.json").read_text())
            episodes = sorted((root / "meta" / "episodes").glob("*/*.parquet"))
            if not episodes:
                raise ValueError("no meta/episodes/*/*.parquet")
            eps = pq.read_table(episodes[0]).to_pydict()
            eps["episode_index"], info["data_path"]
        except (OSError, ValueError, KeyError, TypeError) as exc:  # pyarrow's errors are ValueError / OSError
            raise InputError(f"not a readable LeRobot dataset ({type(exc).__name__}: {exc})", root) from None
        self.info = info
        self.captures = [str(c) for c in eps.get("capture", [f"episode_{i}" for i in eps["episode_index"]])]
        self._eps = eps
        self._files: dict[tuple[int, int], dict[str, np.ndarray]] = {}

    def __len__(self) -> int:
        return len(self.captures)

    def _file(self, chunk: int, file: int) -> dict[str, np.ndarray]:
        import pyarrow.parquet as pq

        if (chunk, file) not in self._files:
            path = self.path / self.info["data_path"].format(chunk_index=chunk, file_index=file)
            try:
                table = pq.read_table(path)
            except (OSError, ValueError) as exc:
                raise InputError(f"not a readable parquet file ({exc})", path) from None
            self._files[(chunk, file)] = {n: _to_numpy(table.column(n)) for n in table.column_names}
        return self._files[(chunk, file)]

    def episode(self, i: int) -> EpisodeData:
        if not 0 <= i < len(self.captures):
            raise IndexError(f"episode {i} out of range: the dataset has {len(self.captures)}")
        data = self._file(self._eps["data/chunk_index"][i], self._eps["data/file_index"][i])
        sel = data["episode_index"] == self._eps["episode_index"][i]
        state = data["observation.state"][sel]
        K = state.shape[0]
        return EpisodeData(
            capture=self.captures[i],
            point_cloud=data["observation.pointcloud"][sel][0],
            state=state,
            action=data["action"][sel],
            tcp_pose=data["observation.tcp_pose"][sel].reshape(K, 2, 7),
            gripper=data["action"][sel][:, [6, 13]],
            joints=data["observation.joints"][sel].reshape(K, 2, -1),
            dense_joints=None,
            dense_gripper=None,
            dense_dt=None,
            objects={},
            meta={},
        )


READERS = {"zarr": ZarrDataset, "hdf5": Hdf5Dataset, "lerobot": LeRobotReader}


def _to_numpy(column: Any) -> np.ndarray:
    """A (possibly nested fixed-size-list) arrow column as an (N, ...) numpy array."""
    import pyarrow as pa

    arr = column.combine_chunks()
    shape = [len(arr)]
    while pa.types.is_fixed_size_list(arr.type):
        shape.append(arr.type.list_size)
        arr = arr.flatten()
    return arr.to_numpy(zero_copy_only=False).reshape(shape)
