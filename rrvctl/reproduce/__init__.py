"""``rrvctl reproduce``: every study of the paper, its figures and a report.

>>> from rrvctl.reproduce import reproduce            # doctest: +SKIP
>>> report = reproduce("rrvctl-report", quick=True)   # doctest: +SKIP
>>> report.studies["fig3_sleepers"].result.comparisons[0]   # doctest: +SKIP

Each study is one module of :mod:`rrvctl.reproduce.studies` (the model verification, Figs.
3-8, then the active suspension, Figs. 10-14 and beyond): a ``compute(context)`` returning a
plain result object and a ``render(result, context)`` making its tables, figures and text,
registered as a :class:`Study` (whose docstring says how to add one). :mod:`.runner` runs and
caches them, :mod:`.report` writes the report.
"""

from ._study import Comparison, Context, Study, StudyResult, Table
from .report import Report, StudyRecord
from .runner import input_hash, registered_studies, reproduce

__all__ = [
    "Comparison",
    "Context",
    "Report",
    "Study",
    "StudyRecord",
    "StudyResult",
    "Table",
    "input_hash",
    "registered_studies",
    "reproduce",
]
