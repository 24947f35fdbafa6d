"""What every study of ``rrvctl reproduce`` receives and returns.

A study (:class:`Study`) is a ``compute(context)`` returning a plain result object and a
``render(result, context)`` turning it into a :class:`StudyResult`: the comparisons, tables,
text and figures of its section of the report. The runner caches each rendered result by its
inputs, so a study must depend on nothing but the context (and the results of the studies it
names in ``requires``). :class:`Study` says how to add one.
"""

from __future__ import annotations

import dataclasses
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
        return dataclasses.asdict(self)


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
    comparison_note : str
        What holds for every row of that table (how the values were obtained), said once
        above it; each row's ``note`` keeps only what is particular to that row.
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
    comparison_note: str = ""

    def as_dict(self) -> dict[str, Any]:
        return {
            "key": self.key,
            "title": self.title,
            "summary": self.summary,
            "comparisons": [c.as_dict() for c in self.comparisons],
            "comparison_note": self.comparison_note,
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
            comparison_note=d.get("comparison_note", ""),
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
    """A registered study: its key, how it computes, how it renders, the studies it builds on.

    A study is one module of :mod:`rrvctl.reproduce.studies` with two functions:

    ``compute(context) -> result``
        All the numerics: simulations, sweeps, tunings, poles. It returns a *plain result
        object*, a frozen dataclass defined in the same module whose fields are numbers,
        arrays and rrvctl's own result objects (:class:`~rrvctl.simulate.SimulationResult`,
        :class:`~rrvctl.stochastic.SpeedSweep`, ...): no figure, no prose, nothing from
        matplotlib, so that it can be tested on its own.
    ``render(result, context) -> StudyResult``
        Everything a reader sees: the paper / linear / nonlinear comparisons, the tables, the
        summary text and the figures (drawn with :mod:`rrvctl.plots` into
        ``context.figures_dir``, matplotlib imported inside the function). It computes nothing
        that takes time.

    The runner calls ``render(compute(context), context)``, caches the :class:`StudyResult`
    and knows the study through this object only.

    How to add a study
    ------------------
    1. Write ``rrvctl/reproduce/studies/<key>.py`` (copy the layout of a study of the same
       kind, e.g. ``fig8_rigid_vs_coupled.py`` for passive simulations or
       ``controller_comparison.py`` for one building on the tuned controller): a module
       docstring saying what the study shows and on which sources it rests, the result
       dataclass, ``compute``, ``render`` and at the end
       ``STUDY = Study(KEY, compute, render, requires=(...))``.
    2. Read what it needs from the context only: ``context.params`` (the preset),
       ``context.quick`` (coarser grids, shorter runs), ``context.seed`` (every random choice),
       ``context.workers`` / ``context.scheduler`` (pass both to the public API that takes
       them), and ``context.upstream[key]`` for the :class:`StudyResult` of each study named
       in ``requires`` (e.g. the tuned controller through
       :func:`rrvctl.reproduce.studies._control.tuned_controller`). Nothing else may change
       its numbers: the cache key is built from these inputs and the source of the module.
    3. Add the module's ``STUDY`` to ``STUDIES`` in :mod:`rrvctl.reproduce.registry`, at the
       place its section should take in the report.
    4. Test ``compute`` on a small case in ``tests/unit/test_reproduce_<key>.py`` (closed
       forms or limits, without matplotlib) and let ``tests/test_reproduce.py`` run it in the
       quick report. Keep its quick mode to seconds.

    Helpers shared by several studies live in the private modules ``studies/_*.py``; a
    study's cache key covers the source of its own module and of the private modules it
    imports.

    Parameters
    ----------
    key : str
        Identifier (the :attr:`StudyResult.key` the renderer returns; also the module name).
    compute : callable
        ``compute(context) -> result``.
    render : callable
        ``render(result, context) -> StudyResult``.
    requires : tuple of str
        Keys of the studies whose results ``compute`` reads from ``context.upstream``.
    """

    key: str
    compute: Callable[[Context], Any]
    render: Callable[[Any, Context], StudyResult]
    requires: tuple[str, ...] = ()

    def run(self, context: Context) -> StudyResult:
        """``render(compute(context), context)``."""
        return self.render(self.compute(context), context)
