"""Helpers of every study: the progress bar and saving a figure."""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

from .._study import Context

__all__ = ["bar", "save"]


def bar(context: Context, items: Sequence[Any], desc: str) -> Iterable[Any]:
    """``items`` with a progress bar on a terminal (``context.progress``)."""
    from tqdm import tqdm

    return tqdm(items, desc=desc, leave=False, disable=not context.progress, unit="run")


def save(context: Context, fig: Any, name: str) -> str:
    """Write ``fig`` as ``context.figures_dir / name``; return ``name``."""
    from ...plots import save_figure

    save_figure(fig, context.figures_dir / name)
    return name
