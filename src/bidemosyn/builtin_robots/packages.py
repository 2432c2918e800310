"""Where installed wheels keep their robot descriptions."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

from ..errors import MissingExtraError


def distribution_dir(dist_name: str, relative: str, extra: str, what: str) -> Path:
    """``relative`` inside the installed distribution ``dist_name``; a missing wheel or
    folder raises :class:`MissingExtraError` naming the pip ``extra``."""
    try:
        dist = importlib.metadata.distribution(dist_name)
    except importlib.metadata.PackageNotFoundError:
        raise MissingExtraError(dist_name, extra, what) from None
    root = Path(str(dist.locate_file(relative)))
    if not root.exists():
        raise MissingExtraError(dist_name, extra, f"{what} (not found at {root})")
    return root


def example_robot_data_dir() -> Path:
    """``.../share/example-robot-data/robots`` of the installed ``example-robot-data`` wheel."""
    return distribution_dir("example-robot-data", "cmeel.prefix/share/example-robot-data/robots", "robots",
                            "the robot descriptions of example-robot-data")
