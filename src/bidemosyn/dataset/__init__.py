"""Datasets of synthesized demonstrations: crash-safe writing, DP3 zarr, LeRobot v3, robomimic HDF5.

- :class:`Episode` / :class:`Rejection`: what the pipeline produces for one capture.
- :func:`fps_sample`: compiled farthest-point sampling of object clouds.
- :class:`DatasetWriter`: atomic per-episode shards + ``episodes.jsonl``, ``resume``, and
  ``finalize`` into the formats, ``report.json`` and the figures.
- :func:`open_dataset`: read any format back as :class:`EpisodeData` (a damaged format is refused).
- :func:`~bidemosyn.dataset.verify.verify_dataset`: every shard and format file against its
  checksums and the journal (``bidemosyn dataset verify``).

See docs/datasets.md.
"""

from .build import FORMATS
from .episode import Episode, EpisodeArrays, EpisodeProblem, Rejection, episode_arrays
from .fps import fps_sample
from .prepare import PreparedEpisode, prepare_episode
from .reader import EpisodeData, open_dataset
from .report import Report
from .writer import DatasetWriter, WriterConfig

__all__ = [
    "FORMATS",
    "DatasetWriter",
    "Episode",
    "EpisodeArrays",
    "EpisodeData",
    "EpisodeProblem",
    "PreparedEpisode",
    "Rejection",
    "Report",
    "WriterConfig",
    "episode_arrays",
    "fps_sample",
    "open_dataset",
    "prepare_episode",
]
