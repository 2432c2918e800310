"""Where installed wheels keep their robot descriptions."""

from __future__ import annotations

import importlib.metadata
import os
from pathlib import Path

from ..errors import MissingExtraError


def cache_dir() -> Path:
    """Where generated workcell files go: ``$BIDEMOSYN_CACHE``, else ``$XDG_CACHE_HOME/bidemosyn``,
    else ``~/.cache/bidemosyn``."""
    if os.environ.get("BIDEMOSYN_CACHE"):
        return Path(os.environ["BIDEMOSYN_CACHE"])
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "bidemosyn"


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
