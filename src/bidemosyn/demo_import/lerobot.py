"""Read one episode of a LeRobot dataset (v2.x or v3.0 parquet) with ``pyarrow``.

The joint vector is a list column (``observation.state`` by default, or ``action`` for the
commanded joints); its channel names come from ``--state-names`` or from the column's
``names`` in ``meta/info.json``. Time is the ``timestamp`` column (seconds), or
``frame_index / fps``. Rows are selected by ``episode_index``.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from .joint_log import JointLog, make_log


def read_lerobot(root: str | Path, episode: int = 0, column: str = "observation.state",
                 state_names: Sequence[str] | None = None) -> list[JointLog]:
    """Episode ``episode`` of the dataset at ``root`` (its folder, or one parquet file) as one log."""
    import pyarrow.parquet as pq  # a dependency of bidemosyn (the LeRobot writer)

    root = Path(root)
    if not root.exists():
        raise InputError("LeRobot dataset not found", root)
    info = _info(root)
    files = [root] if root.is_file() else sorted((root / "data").rglob("*.parquet"))
    if not files:
        raise InputError("no parquet files under data/", root)
    parts, episodes = [], set()
    for f in files:
        try:
            schema = pq.read_schema(f)
            if column not in schema.names:
                raise InputError(f"no column '{column}'; columns: {', '.join(schema.names)}", f)
            wanted = [c for c in (column, "timestamp", "frame_index", "episode_index") if c in schema.names]
            table = pq.read_table(f, columns=wanted)
        except InputError:
            raise
        except Exception as exc:  # pyarrow's errors for a file that is not parquet
            raise InputError(f"not a readable parquet file ({exc})", f) from None
        if "episode_index" in table.column_names:
            idx = np.asarray(table.column("episode_index").to_numpy())
            episodes.update(np.unique(idx).tolist())
            table = table.filter(idx == episode)
        elif episode != 0:
            raise InputError(f"no episode_index column, so only episode 0 can be read (got {episode})", f)
        if table.num_rows:
            parts.append((f, table))
    if not parts:
        raise InputError(f"no rows of episode {episode}; the dataset has episodes "
                         f"{', '.join(map(str, sorted(episodes))) or '(none)'}", root)
    t_all, x_all = [], []
    for f, table in parts:
        x = np.asarray(table.column(column).to_pylist(), float)
        if x.ndim != 2:
            raise InputError(f"column '{column}' must hold one fixed-length vector per row", f)
        t_all.append(_times(table, info, f))
        x_all.append(x)
    x = np.concatenate(x_all)
    names = _names(state_names, info, column, x.shape[1], root)
    return [make_log(np.concatenate(t_all), names, x, root, column)]


def _info(root: Path) -> dict[str, Any]:
    path = (root.parent.parent.parent if root.is_file() else root) / "meta" / "info.json"
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise InputError(f"not valid JSON ({exc})", path) from None


def _times(table: Any, info: dict[str, Any], path: Path) -> np.ndarray:
    if "timestamp" in table.column_names:
        return np.asarray(table.column("timestamp").to_numpy(), float)
    fps = info.get("fps")
    if "frame_index" in table.column_names and isinstance(fps, (int, float)) and fps > 0:
        return np.asarray(table.column("frame_index").to_numpy(), float) / fps
    raise InputError("no 'timestamp' column (nor 'frame_index' with meta/info.json 'fps')", path)


def _names(given: Sequence[str] | None, info: dict[str, Any], column: str, n: int, root: Path) -> tuple[str, ...]:
    if given:
        names = tuple(given)
        if len(names) != n:
            raise InputError(f"--state-names gives {len(names)} names but column '{column}' has {n} values", root)
        return names
    raw = info.get("features", {}).get(column, {}).get("names")
    if isinstance(raw, dict):  # {"motors": [...]}
        lists = [v for v in raw.values() if isinstance(v, list)]
        raw = lists[0] if len(lists) == 1 else None
    if isinstance(raw, list) and len(raw) == n and all(isinstance(s, str) for s in raw):
        return tuple(raw)
    raise InputError(f"the {n} values of column '{column}' have no names in meta/info.json; give "
                     "--state-names (the workcell's joint names and left_gripper/right_gripper, in column order)", root)
