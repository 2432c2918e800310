"""Read the DP3 zarr (``<dataset>/zarr/data.zarr``, format ``bidemosyn.dp3/1``) into samples.

One episode is K rows, one per keypose; the observation is the point cloud and state of
its first row (the start state, observation horizon 1) and the target is the episode's K
actions (prediction length K). Episodes with fewer keyposes than the longest are padded
to its K by holding still: zero-motion actions that repeat the last gripper command, and
the last TCP pose repeated. See docs/policy.md for the layout.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np

from ..errors import InputError

DP3_FORMAT = "bidemosyn.dp3/1"
REQUIRED = {"data/point_cloud": 3, "data/state": 2, "data/action": 2, "data/tcp_pose": 3}


class Episodes(NamedTuple):
    """Training samples, one per episode.

    Attributes:
        points: object clouds (E, P, 6): world xyz (m) + rgb in [0, 1].
        state: start states (E, 26).
        actions: actions (E, K, 14).
        tcp_pose: absolute TCP poses pose7 (E, K, 2, 7), world frame.
        task: task name from the zarr attributes.
        path: the data.zarr directory.
        lengths: keyposes per episode before padding (E,).
    """

    points: np.ndarray
    state: np.ndarray
    actions: np.ndarray
    tcp_pose: np.ndarray
    task: str
    path: Path
    lengths: np.ndarray

    @property
    def horizon(self) -> int:
        return int(self.actions.shape[1])

    def subset(self, idx: np.ndarray) -> "Episodes":
        return self._replace(points=self.points[idx], state=self.state[idx], actions=self.actions[idx],
                             tcp_pose=self.tcp_pose[idx], lengths=self.lengths[idx])


def zarr_path(dataset: str | Path) -> Path:
    """The data.zarr of a dataset dir (or the path itself if it already is a .zarr)."""
    p = Path(dataset)
    if p.suffix == ".zarr":
        return p
    return p / "zarr" / "data.zarr"


def count_episodes(dataset: str | Path) -> int | None:
    """Number of episodes (from meta/episode_ends), or None if it cannot be read."""
    try:
        import zarr

        return int(zarr.open_group(str(zarr_path(dataset)), mode="r")["meta/episode_ends"].shape[0])
    except Exception:  # load_episodes reports the problem properly
        return None


def load_episodes(dataset: str | Path) -> Episodes:
    """Load and validate every episode; errors name the array that is wrong."""
    import zarr

    path = zarr_path(dataset)
    if not path.is_dir():
        raise InputError("no DP3 zarr here (expected DATASET_DIR/zarr/data.zarr, written by the dataset stage)", path)
    try:
        root = zarr.open_group(str(path), mode="r")
    except Exception as exc:  # zarr raises several types for a corrupt store
        raise InputError(f"not a readable zarr group ({exc})", path) from None
    fmt = root.attrs.get("format")
    if fmt != DP3_FORMAT:
        raise InputError(f"expected format '{DP3_FORMAT}', got {fmt!r}", path, "attrs.format")
    arrays = {}
    for name, ndim in {**REQUIRED, "meta/episode_ends": 1}.items():
        if name not in root:
            raise InputError("missing array", path, name)
        arr = np.asarray(root[name][...])
        if arr.ndim != ndim:
            raise InputError(f"expected {ndim} dimensions, got shape {arr.shape}", path, name)
        arrays[name] = arr
    ends = arrays["meta/episode_ends"].astype(np.int64)
    rows = len(arrays["data/state"])
    if len(ends) == 0 or np.any(np.diff(ends) <= 0) or ends[-1] != rows or ends[0] <= 0:
        raise InputError(f"must be increasing, positive and end at the row count {rows}", path, "meta/episode_ends")
    starts = np.concatenate([[0], ends[:-1]])
    lengths = ends - starts
    pc, st, ac, tcp = (arrays[k] for k in ("data/point_cloud", "data/state", "data/action", "data/tcp_pose"))
    checks = {"data/point_cloud": (pc, (rows, None, 6)), "data/state": (st, (rows, 26)),
              "data/action": (ac, (rows, 14)), "data/tcp_pose": (tcp, (rows, 2, 7))}
    for name, (arr, shape) in checks.items():
        if len(arr.shape) != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
            raise InputError(f"expected shape {shape}, got {arr.shape}", path, name)
        if not np.all(np.isfinite(arr)):
            raise InputError("contains NaN or infinite values", path, name)
    E, K = len(ends), int(lengths.max())
    actions = np.zeros((E, K, 14), np.float32)
    poses = np.zeros((E, K, 2, 7))
    for e, (s0, n) in enumerate(zip(starts, lengths)):
        actions[e, :n] = ac[s0:s0 + n]
        actions[e, n:, 6::7] = ac[s0 + n - 1, 6::7]  # hold: no motion, last gripper command
        poses[e, :n] = tcp[s0:s0 + n]
        poses[e, n:] = tcp[s0 + n - 1]
    return Episodes(
        points=pc[starts].astype(np.float32),
        state=st[starts].astype(np.float32),
        actions=actions,
        tcp_pose=poses,
        task=str(root.attrs.get("task", "") or ""),
        path=path,
        lengths=lengths.astype(np.int64),
    )
