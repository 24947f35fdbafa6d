"""Helpers of every study: the progress bar and saving a figure."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from .._study import Context

__all__ = ["bar", "gap_words", "save"]


def bar(context: Context, items: Sequence[Any], desc: str) -> Iterable[Any]:
    """``items`` with a progress bar on a terminal (``context.progress``) and, in a log, a
    line every :data:`rrvctl.progress.PROGRESS_INTERVAL` seconds with the fraction done and
    the time left (:func:`rrvctl.progress.track`)."""
    from ...progress import track

    return track(items, desc, bar=context.progress, unit="run")


def gap_words(gap: float) -> str:
    """How close two curves are, for a legend: ``"identical to 2e-04"`` below 0.1 %,
    ``"within 3 %"`` above (``gap`` relative to the peak)."""
    if gap <= 0:
        return "identical"
    return f"identical to {gap:.0e}" if gap < 1e-3 else f"within {100 * gap:.2g} %"


def save(context: Context, fig: Any, name: str) -> str:
    """Write ``fig`` as ``context.figures_dir / name``; return ``name``. The preset's name
    is shown as typed in every text of the figure (never parsed as mathtext)."""
    from ...plots import save_figure

    save_figure(fig, context.figures_dir / name, literal=(context.params.name,))
    return name
