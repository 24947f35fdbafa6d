"""What every study of ``rrvctl reproduce`` receives and returns.

A study is a function ``study(context) -> StudyResult``. It computes on ``context.params``,
draws its figures into ``context.figures_dir`` (through :func:`rrvctl.plots.save_figure`) and
returns its numbers as plain JSON data. The runner caches each result by its inputs, so a study
must depend on nothing but the context (and the results of the studies it names in
``requires``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..parameters import Parameters

__all__ = ["Comparison", "Context", "Study", "StudyResult", "Table"]


@dataclass(frozen=True)
class Comparison:
    """One quantity: the paper's value beside the linear model's and the nonlinear simulator's.

    Parameters
    ----------
    quantity : str
        What is compared, e.g. ``"peak car-body acceleration, passive, V"``.
    unit : str
        Unit of the three values (``""`` for a ratio, ``"%"``).
    paper : float or None
        The paper's value; None where the paper gives none (studies beyond the paper).
    linear, nonlinear : float or None
        This project's value on the linearised contact and on the nonlinear Hertz contact; None
        where one of them does not apply (say so in ``note``).
    note : str
        The difference explained in words where it is large, or why a value is missing.
    """

    quantity: str
    unit: str
    paper: float | None
    linear: float | None
    nonlinear: float | None
    note: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {
            "quantity": self.quantity,
            "unit": self.unit,
            "paper": self.paper,
            "linear": self.linear,
            "nonlinear": self.nonlinear,
            "note": self.note,
        }


@dataclass(frozen=True)
class Table:
    """A free-form table of the report (a heading row and rows of cells already formatted)."""

    title: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def as_dict(self) -> dict[str, Any]:
        return {
            "title": self.title,
            "header": list(self.header),
            "rows": [list(r) for r in self.rows],
        }


@dataclass(frozen=True)
class StudyResult:
    """What a study returns.

    Parameters
    ----------
    key : str
        Identifier, also the key in ``results.json`` (e.g. ``"fig3_sleepers"``).
    title : str
        Heading in the report (e.g. ``"Fig. 3 - number of sleepers"``).
    summary : str
        Markdown paragraph(s): what was computed, what came out, how it compares with the paper.
    comparisons : tuple of Comparison
        Paper / linear / nonlinear values; rendered as the study's main table.
    tables : tuple of Table
        Further tables (e.g. the GA's gains, the closed-loop poles).
    figures : tuple of str
        File names of the figures written in ``context.figures_dir``.
    data : dict
        Any further JSON-able numbers worth keeping (series, settings).
    """

    key: str
    title: str
    summary: str
    comparisons: tuple[Comparison, ...] = ()
    tables: tuple[Table, ...] = ()
    figures: tuple[str, ...] = ()
    data: dict[str, Any] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {
            "key": self.key,
            "title": self.title,
            "summary": self.summary,
            "comparisons": [c.as_dict() for c in self.comparisons],
            "tables": [t.as_dict() for t in self.tables],
            "figures": list(self.figures),
            "data": self.data,
        }

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> StudyResult:
        return cls(
            key=d["key"],
            title=d["title"],
            summary=d["summary"],
            comparisons=tuple(Comparison(**c) for c in d["comparisons"]),
            tables=tuple(
                Table(t["title"], tuple(t["header"]), tuple(tuple(r) for r in t["rows"]))
                for t in d["tables"]
            ),
            figures=tuple(d["figures"]),
            data=d["data"],
        )


@dataclass(frozen=True)
class Context:
    """The inputs every study sees.

    Parameters
    ----------
    params : Parameters
        The vehicle and track (the preset given to ``rrvctl reproduce``).
    preset : str
        Its name or file, for the report.
    quick : bool
        Fewer generations and coarser sweeps (a few minutes in all on 2 cores).
    seed : int
        Seed of every random choice (GA, random track).
    workers : int
        Processes for the GA and the sweeps (1 when ``scheduler`` is set).
    figures_dir : Path
        Where the study writes its figures.
    progress : bool
        Show progress bars (on a terminal, not in CI).
    scheduler : str, optional
        Address ``"tcp://host:port"`` of a Dask scheduler: the GA and the sweeps run on that
        cluster instead of ``workers`` local processes. Pass both on to the public API
        (``workers=context.workers, scheduler=context.scheduler``); results do not depend on
        either.
    upstream : dict
        Results of the studies named in the study's ``requires``, by key.
    """

    params: Parameters
    preset: str
    quick: bool
    seed: int
    workers: int
    figures_dir: Path
    progress: bool = False
    scheduler: str | None = None
    upstream: dict[str, StudyResult] = field(default_factory=dict)


@dataclass(frozen=True)
class Study:
    """A registered study: its key, the function computing it, the studies it builds on.

    Parameters
    ----------
    key : str
        Identifier (the :attr:`StudyResult.key` the function returns).
    run : callable
        ``run(context) -> StudyResult``.
    requires : tuple of str
        Keys of the studies whose results ``run`` reads from ``context.upstream``.
    """

    key: str
    run: Callable[[Context], StudyResult]
    requires: tuple[str, ...] = ()
