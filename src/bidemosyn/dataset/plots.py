"""Figures of a dataset: grid coverage (``coverage.png``) and rejections (``rejections.png``).

Coverage reads each line's ``meta["cell"]`` and ``meta["grid"]``:

- ``cell`` ``[i, j]`` with ``grid`` ``[ni, nj]``: one heatmap;
- ``cell`` ``{obj: [i, j]}`` with ``grid`` ``{obj: [ni, nj]}`` or one shared ``[ni, nj]``:
  one heatmap per object (e.g. the left and right halves of a two-object task);
- ``cell`` an int with ``grid`` ``[ni, nj]``: row-major index.

Each square shows accepted / captures in that cell; cells with captures but no accepted
episode are outlined in red. Without usable grid metadata the figure says so.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


def _cells(meta: dict[str, Any]) -> dict[str, tuple[tuple[int, int], tuple[int, int]]]:
    """``{group: ((i, j), (ni, nj))}`` from one line's meta; empty if unusable."""
    cell, grid = meta.get("cell"), meta.get("grid")
    if cell is None or grid is None:
        return {}
    cells = cell if isinstance(cell, dict) else {"": cell}
    out = {}
    for name, c in cells.items():
        g = grid.get(name) if isinstance(grid, dict) else grid
        try:
            ni, nj = int(g[0]), int(g[1])
            if ni <= 0 or nj <= 0:  # an empty grid holds no cell
                continue
            if isinstance(c, (int, np.integer)):
                c = divmod(int(c), nj)
            i, j = int(c[0]), int(c[1])
        except (TypeError, ValueError, IndexError, KeyError, OverflowError, AttributeError):
            continue  # not two finite counts and a cell in them: the line is left out of the figure
        if 0 <= i < ni and 0 <= j < nj:
            out[str(name)] = ((i, j), (ni, nj))
    return out


def coverage_counts(records: list[dict[str, Any]]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{group: (captures (ni, nj), accepted (ni, nj))}`` from journal records."""
    acc: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for rec in records:
        for name, ((i, j), shape) in _cells(rec.get("meta") or {}).items():
            caps, accs = acc.setdefault(name, (np.zeros(shape, int), np.zeros(shape, int)))
            if caps.shape != shape:  # a line with another grid size: ignore it
                continue
            caps[i, j] += 1
            accs[i, j] += int(bool(rec["accepted"]))
    return dict(sorted(acc.items()))


def plot_coverage(records: list[dict[str, Any]], path: Path, title: str = "") -> Path:
    """Write the coverage heatmap(s) to ``path`` (PNG)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    counts = coverage_counts(records)
    n = max(1, len(counts))
    fig, axes = plt.subplots(1, n, figsize=(4.2 * n, 4.0), squeeze=False)
    if not counts:
        ax = axes[0, 0]
        ax.axis("off")
        ax.text(0.5, 0.5, "no grid metadata\n(meta 'cell' and 'grid')", ha="center", va="center")
    for ax, (name, (caps, accs)) in zip(axes[0], counts.items()):
        rate = np.where(caps > 0, accs / np.maximum(caps, 1), np.nan)
        im = ax.imshow(rate, vmin=0, vmax=1, cmap="viridis", origin="lower")
        for (i, j), c in np.ndenumerate(caps):
            if c:
                ax.text(j, i, f"{accs[i, j]}/{c}", ha="center", va="center", fontsize=7, color="w")
                if accs[i, j] == 0:
                    ax.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, ec="red", lw=1.5))
        ax.set_title(f"{name or 'grid'}: {int(accs.sum())}/{int(caps.sum())} accepted")
        ax.set_xlabel("cell j")
        ax.set_ylabel("cell i")
        fig.colorbar(im, ax=ax, fraction=0.046, label="accept rate")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def plot_rejections(rejected: dict[str, dict[str, int]], total: int, path: Path) -> Path:
    """Horizontal bar chart of rejection counts by ``stage/reason``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = sorted(((f"{s}/{r}", c) for s, rs in rejected.items() for r, c in rs.items()), key=lambda x: x[1])
    fig, ax = plt.subplots(figsize=(6, 0.4 * max(len(rows), 2) + 1.2))
    if rows:
        labels, vals = zip(*rows)
        ax.barh(labels, vals, color="tab:red")
        for y, v in enumerate(vals):
            ax.text(v, y, f" {v} ({100 * v / max(total, 1):.1f}%)", va="center", fontsize=8)
    else:
        ax.text(0.5, 0.5, "no rejections", ha="center", va="center", transform=ax.transAxes)
    ax.set_xlabel(f"captures (of {total})")
    ax.set_title("rejections by stage/reason")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path

