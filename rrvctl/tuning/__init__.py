"""Tuning of controller gains: a genetic algorithm with MATLAB ``ga`` semantics and NSGA-II.

Both are built on DEAP primitives; see :mod:`rrvctl.tuning.ga`.
"""

from .ga import (
    CROSSOVERS,
    MUTATIONS,
    PENALISED_ERRORS,
    SELECTIONS,
    GAResult,
    GASettings,
    GAState,
    ParetoResult,
    generation_counts,
    rank_scaling,
    run_ga,
    run_nsga2,
)

__all__ = [
    "CROSSOVERS",
    "MUTATIONS",
    "PENALISED_ERRORS",
    "SELECTIONS",
    "GAResult",
    "GASettings",
    "GAState",
    "ParetoResult",
    "generation_counts",
    "rank_scaling",
    "run_ga",
    "run_nsga2",
]
