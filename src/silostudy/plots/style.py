"""Shared figure set-up: a non-interactive backend, one look, PNG + PDF output."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..io import atomic_path  # noqa: E402

plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 150, "font.size": 10,
                     "axes.grid": True, "grid.alpha": 0.3, "legend.fontsize": 8,
                     "legend.frameon": False, "figure.constrained_layout.use": True})


def save(fig, path: str | Path) -> list[Path]:
    """Save as PNG and PDF next to each other (path without or with either suffix)."""
    stem = Path(path).with_suffix("")
    out = []
    for ext in (".png", ".pdf"):
        target = stem.with_suffix(ext)
        with atomic_path(target, suffix=ext) as tmp:     # (matplotlib picks the format by it)
            fig.savefig(tmp, bbox_inches="tight")
        out.append(target)
    plt.close(fig)
    return out


def note(ax, text: str) -> None:
    """A grey note in the middle of an axes (for a panel with nothing to show, and why)."""
    ax.text(0.5, 0.5, text, transform=ax.transAxes, ha="center", va="center", color="0.4",
            wrap=True)


def diameter_colour(index: int, count: int):
    """The colour of the index-th of `count` orifice diameters (ascending): the same viridis
    ramp in every figure, so that one D has one colour throughout."""
    return plt.get_cmap("viridis")(index / max(count - 1, 1))
