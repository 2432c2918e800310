"""Turn an :class:`Episode` into its storable form, in a worker process if you like.

:meth:`DatasetWriter.add <bidemosyn.dataset.writer.DatasetWriter.add>` accepts an
``Episode`` and prepares it itself; a pipeline with worker processes can call
:func:`prepare_episode` in the workers instead, so that the parent only writes bytes.
"""

from __future__ import annotations

import time
from typing import Any, NamedTuple

from .episode import Episode, EpisodeProblem, Rejection, episode_arrays
from .journal import to_jsonable
from .shard import Shard

WRITE_STAGE = "write"
INVALID = "invalid_episode"


class PreparedEpisode(NamedTuple):
    """A checked episode: its shard (arrays + header) and its journal fields.

    ``shape`` is ``{"K", "P", "J", "T"}``: keyposes, points, joints per arm, dense steps.
    """

    capture: str
    shard: Shard
    objects: dict[str, Any]
    timing_ms: dict[str, float]
    meta: dict[str, Any]
    shape: dict[str, int]


def prepare_episode(ep: Episode) -> PreparedEpisode | Rejection:
    """Check and convert ``ep``; a bad episode becomes a ``Rejection`` at stage ``"write"``
    with reason ``"invalid_episode"`` and a detail naming the field (it never raises)."""
    t0 = time.perf_counter()
    objects, meta = to_jsonable(ep.objects), to_jsonable(ep.meta)
    try:
        arrays = episode_arrays(ep)
    except EpisodeProblem as exc:
        timing = {**ep.timing_ms, WRITE_STAGE: (time.perf_counter() - t0) * 1e3}
        return Rejection(str(ep.capture), WRITE_STAGE, INVALID, str(exc), objects, timing, meta)
    header = {"capture": ep.capture, "task": ep.task, "objects": objects, "meta": meta, "dense_dt": float(ep.dense_dt)}
    shape = {
        "K": int(arrays.state.shape[0]),
        "P": int(arrays.point_cloud.shape[0]),
        "J": int(arrays.joints.shape[2]),
        "T": int(arrays.dense_joints.shape[0]),
    }
    timing = {**ep.timing_ms, "prepare": (time.perf_counter() - t0) * 1e3}
    return PreparedEpisode(ep.capture, Shard(arrays, header), objects, timing, meta, shape)
