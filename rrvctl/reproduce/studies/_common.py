"""Helpers of every study: the progress bar and saving a figure."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from .._study import Context

__all__ = [
    "bar",
    "change_cell",
    "change_words",
    "gap_words",
    "run_options",
    "save",
    "worse_than",
]


def bar(context: Context, items: Sequence[Any], desc: str) -> Iterable[Any]:
    """``items`` with a progress bar on a terminal (``context.progress``) and, in a log, a
    line every :data:`rrvctl.progress.PROGRESS_INTERVAL` seconds with the fraction done and
    the time left (:func:`rrvctl.progress.track`)."""
    from ...progress import track

    return track(items, desc, bar=context.progress, unit="run")


def run_options(context: Context) -> dict[str, Any]:
    """The keywords of a study's parallel runs: ``seed``, ``workers``, ``scheduler``."""
    return {"seed": context.seed, "workers": context.workers, "scheduler": context.scheduler}


def gap_words(gap: float) -> str:
    """How close two curves are, for a legend: ``"identical to 2e-04"`` below 0.1 %,
    ``"within 3 %"`` above (``gap`` relative to the peak)."""
    if gap <= 0:
        return "identical"
    return f"identical to {gap:.0e}" if gap < 1e-3 else f"within {100 * gap:.2g} %"


def change_words(value: float, reference: float) -> str:
    """The change of a quantity that is better lower (an acceleration, a force) against its
    reference, in words: ``"+30 %, worse"``, ``"-20 %, better"``, ``"+0 %, the same"``."""
    if reference == 0:
        return "-" if value == 0 else "worse (reference 0)"
    pct = 100.0 * (value / reference - 1.0)
    if abs(pct) < 0.5:
        return f"{pct:+.1f} %, the same"
    return f"{pct:+.0f} %, {'worse' if pct > 0 else 'better'}"


def change_cell(value: float | None, reference: float | None, digits: str = ".3g") -> str:
    """A table cell ``"0.0539 (+30 %, worse)"``: ``value`` and its change against
    ``reference`` (:func:`change_words`); only the value without a reference, ``-`` without a
    value."""
    if value is None:
        return "-"
    if reference is None:
        return format(value, digits)
    return f"{format(value, digits)} ({change_words(value, reference)})"


def worse_than(values: dict[str, float], reference: dict[str, float], words: dict[str, str]) -> str:
    """The quantities of ``values`` above their ``reference`` (each better lower), named by
    ``words`` with their change: ``"peak pitch acceleration +30 %, bogie ... +12 %"``, or
    ``"none"``."""
    worse = [
        f"{words[k]} {100.0 * (values[k] / reference[k] - 1.0):+.0f} %"
        for k in words
        if k in values and reference.get(k) and values[k] > reference[k] * 1.005
    ]
    return ", ".join(worse) or "none"


def save(context: Context, fig: Any, name: str) -> str:
    """Write ``fig`` as ``context.figures_dir / name``; return ``name``. The preset's name
    is shown as typed in every text of the figure (never parsed as mathtext). Every defect
    :func:`rrvctl.plots.check_figure` finds (a legend over data, overlapping text, coinciding
    legend entries, a missing title, a wrapped phase) is a
    :class:`rrvctl.plots.FigureWarning`: an error in the tests, so every figure every study
    draws is checked."""
    import warnings

    from ...plots import FigureWarning, check_figure, save_figure, show_literally

    show_literally(fig, (context.params.name,))
    for defect in check_figure(fig):
        warnings.warn(f"{name}: {defect}", FigureWarning, stacklevel=2)
    save_figure(fig, context.figures_dir / name)
    return name
