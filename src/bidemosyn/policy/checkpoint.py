"""Checkpoint files: ``RUN_DIR/checkpoint.pt``, written atomically (temp file + rename).

Contents (format ``bidemosyn.policy/1``): the training config, the horizon K, the model
and EMA state dicts (normalisation statistics included as buffers), optimiser and LR
scheduler states, epochs and steps done, per-epoch losses, task and dataset path.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from ..errors import InputError
from ._torch import require_torch

CHECKPOINT_FORMAT = "bidemosyn.policy/1"
CHECKPOINT_NAME = "checkpoint.pt"


def checkpoint_path(run_dir: str | Path) -> Path:
    p = Path(run_dir)
    return p if p.suffix == ".pt" else p / CHECKPOINT_NAME


def save_checkpoint(run_dir: str | Path, payload: dict[str, Any]) -> Path:
    """Write the checkpoint atomically; a crash mid-write leaves the previous one intact."""
    torch = require_torch("saving a policy checkpoint")
    path = checkpoint_path(run_dir)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save({"format": CHECKPOINT_FORMAT, **payload}, tmp)
    os.replace(tmp, path)
    return path


def load_checkpoint(run_dir: str | Path, map_location: str = "cpu") -> dict[str, Any]:
    """Read and check a checkpoint; errors name the file."""
    torch = require_torch("loading a policy checkpoint")
    path = checkpoint_path(run_dir)
    if not path.is_file():
        raise InputError("no checkpoint (train one with 'bidemosyn train --out RUN_DIR')", path)
    try:
        data = torch.load(path, map_location=map_location, weights_only=True)
    except Exception as exc:
        raise InputError(f"not a readable checkpoint ({type(exc).__name__}: {exc})", path) from None
    if not isinstance(data, dict) or data.get("format") != CHECKPOINT_FORMAT:
        fmt = data.get("format") if isinstance(data, dict) else None
        raise InputError(f"expected format '{CHECKPOINT_FORMAT}', got {fmt!r}", path, "format")
    return data
