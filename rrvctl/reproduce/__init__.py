"""``rrvctl reproduce``: every study of the paper, its figures and a report.

>>> from rrvctl.reproduce import reproduce            # doctest: +SKIP
>>> report = reproduce("rrvctl-report", quick=True)   # doctest: +SKIP
>>> report.studies["fig3_sleepers"].result.comparisons[0]   # doctest: +SKIP

A study is a function ``study(context) -> StudyResult`` registered as a :class:`Study` in
``studies_paper.STUDIES`` (the model verification, Figs. 3-8) or ``studies_control.STUDIES``
(the active suspension, Figs. 10-14 and beyond); see :mod:`rrvctl.reproduce._study`.
"""

from ._study import Comparison, Context, Study, StudyResult, Table
from .runner import Report, StudyRecord, input_hash, registered_studies, reproduce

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
