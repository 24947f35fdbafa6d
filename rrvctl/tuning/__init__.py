"""Tuning of controller gains: a genetic algorithm with MATLAB ``ga`` semantics and NSGA-II.

Both are built on DEAP primitives; see :mod:`rrvctl.tuning.ga`.
"""

from . import ga

# Explicit re-exports (``name as name``, PEP 484) of everything in ``ga.__all__``.
from .ga import CROSSOVERS as CROSSOVERS
from .ga import MUTATIONS as MUTATIONS
from .ga import PENALISED_ERRORS as PENALISED_ERRORS
from .ga import SELECTIONS as SELECTIONS
from .ga import GAResult as GAResult
from .ga import GASettings as GASettings
from .ga import GAState as GAState
from .ga import ParetoResult as ParetoResult
from .ga import generation_counts as generation_counts
from .ga import rank_scaling as rank_scaling
from .ga import run_ga as run_ga
from .ga import run_nsga2 as run_nsga2

__all__ = list(ga.__all__)
