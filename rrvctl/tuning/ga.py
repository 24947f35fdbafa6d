"""Genetic algorithms for controller tuning: MATLAB ``ga`` semantics on DEAP primitives.

:func:`run_ga` reproduces the generation scheme of MATLAB's ``ga`` (Global Optimization Toolbox),
which the paper used to tune its PID gains, with DEAP's operators where they fit:

1. rank fitness scaling (``fitscalingrank``): expectation ∝ 1/sqrt(rank), summing to the number
   of parents;
2. selection of ``2 n_crossover + n_mutation`` parents on those expectations (``selectionroulette``
   by default; ``selectionstochunif`` and ``selectiontournament`` as options), then shuffled;
3. the next generation = ``n_elite`` elites (best of the current one, not re-evaluated) +
   ``n_crossover`` scattered-crossover children (``crossoverscattered``, one child per pair, DEAP's
   :func:`~deap.tools.cxUniform` with probability 0.5) + ``n_mutation`` mutation children
   (``mutationgaussian`` through DEAP's :func:`~deap.tools.mutGaussian`, or
   ``mutationadaptfeasible``);
4. stop at ``generations`` or when the average relative change of the best cost over the last
   ``stall_generations`` generations is at most ``function_tolerance`` (the ``averageChange`` stall
   test of MATLAB R2014a and later).

:func:`run_nsga2` is DEAP's NSGA-II (``selNSGA2``, ``selTournamentDCD``,
``cxSimulatedBinaryBounded``, ``mutPolynomialBounded``) for multi-objective tuning.

Candidates are plain 1-D float arrays inside the bounds ``lower <= x <= upper``; map gains to a
log scale, if wanted, in the cost function. A candidate whose cost is not finite, or whose
evaluation raises :class:`~rrvctl.exceptions.RrvctlError`, :class:`ArithmeticError` or
:class:`numpy.linalg.LinAlgError`, gets the penalty cost instead of stopping the run (an unstable
closed loop is a bad candidate, not a crash).

Randomness: DEAP's operators draw from the global :mod:`random` module, so both runners seed it
from ``seed`` on entry (and every other draw of the algorithm uses it too), and restore the caller's
:mod:`random` state on exit. Evaluations happen only through ``map`` on arrays, in order, so a
process pool gives exactly the serial result. MATLAB's own random stream cannot be reproduced:
compare distributions over seeds with the paper, not single runs.
"""

from __future__ import annotations

import builtins
import dataclasses
import json
import logging
import math
import os
import random
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from deap import base, tools
from numpy.typing import ArrayLike, NDArray
from tqdm import tqdm

from .._io import read_json, remove_stale_temporaries, write_text_atomic
from .._provenance import canonical, content_hash, first_difference
from .._validation import float_array
from .._version import __version__
from ..exceptions import ParameterError, RrvctlError
from ..progress import Progress

_log = logging.getLogger(__name__)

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

SELECTIONS = ("roulette", "stochastic_uniform", "tournament")
"""Selection functions: MATLAB's ``selectionroulette``, ``selectionstochunif``,
``selectiontournament``, all working on the rank-scaled expectations."""

CROSSOVERS = ("scattered",)
"""Crossover functions: MATLAB's ``crossoverscattered``."""

MUTATIONS = ("gaussian", "adaptive_feasible")
"""Mutation functions: MATLAB's ``mutationgaussian`` and ``mutationadaptfeasible``."""

PENALISED_ERRORS = (RrvctlError, ArithmeticError, np.linalg.LinAlgError)
"""Exceptions of a cost evaluation that give the candidate the penalty cost."""

_MIN_STEP = math.sqrt(np.finfo(float).eps)
"""Smallest adaptive-feasible step size (MATLAB: ``sqrt(eps)``)."""

_ACTIVE_BOUND_TOLERANCE = 1e-3
"""Distance to a bound below which the bound is active for the adaptive-feasible mutation,
in units of the search space (MATLAB: ``max(sqrt(eps), ConstraintTolerance)``, default 1e-3)."""

_STEP_GROWTH = 4.0
"""Factor of the adaptive-feasible step after a successful / unsuccessful generation (MATLAB)."""

_CHECKPOINT_FORMAT = "rrvctl.tuning.ga checkpoint"
_CHECKPOINT_VERSION = 2
"""Version 2: the content hash over the whole state (``content_hash``)."""

_RESUME_COST_RTOL = 1e-9
"""Relative difference allowed between ``best_cost`` and the cost of ``best_x`` evaluated again
on resume: the same code on the same inputs, up to the round-off of another CPU or BLAS."""


# --------------------------------------------------------------------------------------------
# validation helpers


def _integer(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ParameterError(f"`{name}` must be an integer; got {value!r}")
    if value < low:
        raise ParameterError(f"`{name}` must be >= {low}; got {value}")
    return int(value)


def _real(
    name: str,
    value: Any,
    *,
    low: float | None = None,
    high: float | None = None,
    low_open: bool = False,
) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError(f"`{name}` must be a number; got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"`{name}` must be finite; got {value}")
    if low is not None and (value <= low if low_open else value < low):
        raise ParameterError(f"`{name}` must be {'>' if low_open else '>='} {low:g}; got {value:g}")
    if high is not None and value > high:
        raise ParameterError(f"`{name}` must be <= {high:g}; got {value:g}")
    return value


def _choice(name: str, value: Any, table: Sequence[str]) -> str:
    if value not in table:
        raise ParameterError(f"`{name}` must be one of {', '.join(table)}; got {value!r}")
    return value


def _bounds(lower: ArrayLike, upper: ArrayLike) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    arrays = []
    for name, values in (("lower", lower), ("upper", upper)):
        array = float_array(
            values, "`{name}` must be an array of numbers; got {value!r}", copy=True, name=name
        )
        if array.ndim != 1 or array.size == 0:
            raise ParameterError(f"`{name}` must be a non-empty 1-D array; got shape {array.shape}")
        if not np.all(np.isfinite(array)):
            raise ParameterError(f"`{name}` must be finite; got {array.tolist()}")
        arrays.append(array)
    lo, up = arrays
    if lo.shape != up.shape:
        raise ParameterError(
            f"`lower` and `upper` must have the same length; got {lo.size} and {up.size}"
        )
    if np.any(lo >= up):
        i = int(np.flatnonzero(lo >= up)[0])
        raise ParameterError(f"`upper[{i}]` must be > `lower[{i}]`; got {up[i]:g} <= {lo[i]:g}")
    lo.setflags(write=False)
    up.setflags(write=False)
    return lo, up


def _normalise_seed(seed: Any) -> int:
    """An integer seed recorded in the result: ``seed`` itself, or fresh entropy for ``None``."""
    if seed is None:
        return int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
    if isinstance(seed, np.random.Generator):
        return int(seed.integers(2**63))
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(
            f"`seed` must be None, a non-negative integer or a numpy Generator; got {seed!r}"
        )
    return int(seed)


def _mapper(map_: Any) -> Callable[..., Iterable[Any]]:
    if map_ is None:
        return builtins.map
    if not callable(map_):
        raise ParameterError(f"`map` must be a map-like callable, map(f, items); got {map_!r}")
    return map_


# --------------------------------------------------------------------------------------------
# settings


@dataclass(frozen=True)
class GASettings:
    """Options of :func:`run_ga`, named and defaulted after MATLAB's ``optimoptions('ga')``.

    The defaults are the paper's run: 20 individuals, 100 generations, stall 100 generations,
    tolerance 1e-10 (in effect a fixed 100-generation run: 20 + 100 × 19 = 1 920 evaluations).

    Parameters
    ----------
    population_size : int
        Individuals per generation (``PopulationSize``), >= 2.
    generations : int
        Maximum number of generations (``MaxGenerations``), >= 1.
    crossover_fraction : float
        Fraction of the non-elite children made by crossover (``CrossoverFraction``), in [0, 1].
    elite_count : int or None
        Individuals copied unchanged into the next generation (``EliteCount``), in
        ``[0, population_size)``. ``None`` is MATLAB's current default
        ``ceil(0.05 population_size)`` (1 for 20 individuals); releases before R2018 used 2.
    stall_generations : int
        Window of the stall test (``MaxStallGenerations``), >= 1.
    function_tolerance : float
        Tolerance of the stall test (``FunctionTolerance``), >= 0.
    selection : {"roulette", "stochastic_uniform", "tournament"}
        Selection on the rank-scaled expectations (see :data:`SELECTIONS`). MATLAB's own default
        is ``"stochastic_uniform"``; roulette is the paper's choice.
    tournament_size : int
        Players per tournament for ``selection="tournament"`` (MATLAB default 4), >= 2; must stay
        4 for the other selections.
    crossover : {"scattered"}
        Crossover function (see :data:`CROSSOVERS`).
    mutation : {"gaussian", "adaptive_feasible"}
        Mutation function (see :data:`MUTATIONS`). MATLAB switches to ``"adaptive_feasible"``
        when bounds are given; ``"gaussian"`` children are clipped to the bounds here.
    mutation_scale : float
        ``"gaussian"``: standard deviation in the first generation as a fraction of the bounds
        width (MATLAB's ``scale``). ``"adaptive_feasible"``: factor on the step, 1 being MATLAB.
        > 0.
    mutation_shrink : float
        ``"gaussian"`` only: the standard deviation falls linearly to
        ``(1 - mutation_shrink)`` times its first value at the last generation (MATLAB's
        ``shrink``), in [0, 1]; must stay 1 for ``"adaptive_feasible"``.
    penalty : float
        Cost given to a candidate whose evaluation is not finite or raises one of
        :data:`PENALISED_ERRORS`, > 0. It must exceed every genuine cost.

    Notes
    -----
    A keyword that the chosen functions would ignore (``tournament_size``, ``mutation_shrink``)
    must keep its default, so no setting is silently dropped.
    """

    population_size: int = 20
    generations: int = 100
    crossover_fraction: float = 0.8
    elite_count: int | None = None
    stall_generations: int = 100
    function_tolerance: float = 1e-10
    selection: str = "roulette"
    tournament_size: int = 4
    crossover: str = "scattered"
    mutation: str = "gaussian"
    mutation_scale: float = 1.0
    mutation_shrink: float = 1.0
    penalty: float = 1e10

    def __post_init__(self) -> None:
        def put(name: str, value: Any) -> None:
            object.__setattr__(self, name, value)

        put("population_size", _integer("population_size", self.population_size, 2))
        put("generations", _integer("generations", self.generations, 1))
        put(
            "crossover_fraction",
            _real("crossover_fraction", self.crossover_fraction, low=0.0, high=1.0),
        )
        if self.elite_count is not None:
            elite = _integer("elite_count", self.elite_count, 0)
            if elite >= self.population_size:
                raise ParameterError(
                    f"`elite_count` must be < `population_size` ({self.population_size}); "
                    f"got {elite}"
                )
            put("elite_count", elite)
        put("stall_generations", _integer("stall_generations", self.stall_generations, 1))
        put(
            "function_tolerance",
            _real("function_tolerance", self.function_tolerance, low=0.0),
        )
        _choice("selection", self.selection, SELECTIONS)
        put("tournament_size", _integer("tournament_size", self.tournament_size, 2))
        if self.selection != "tournament" and self.tournament_size != 4:
            raise ParameterError(
                "`tournament_size` applies to selection='tournament' only and must stay 4 "
                f"with selection={self.selection!r}; got {self.tournament_size}"
            )
        _choice("crossover", self.crossover, CROSSOVERS)
        _choice("mutation", self.mutation, MUTATIONS)
        put("mutation_scale", _real("mutation_scale", self.mutation_scale, low=0.0, low_open=True))
        put(
            "mutation_shrink",
            _real("mutation_shrink", self.mutation_shrink, low=0.0, high=1.0),
        )
        if self.mutation != "gaussian" and self.mutation_shrink != 1.0:
            raise ParameterError(
                "`mutation_shrink` applies to mutation='gaussian' only and must stay 1 "
                f"with mutation={self.mutation!r}; got {self.mutation_shrink:g}"
            )
        put("penalty", _real("penalty", self.penalty, low=0.0, low_open=True))

    @property
    def n_elite(self) -> int:
        """Elite count with MATLAB's default ``ceil(0.05 population_size)`` resolved."""
        if self.elite_count is None:
            return -(-self.population_size // 20)  # ceil(0.05 N) in exact integer arithmetic
        return self.elite_count


def generation_counts(settings: GASettings) -> tuple[int, int, int, int]:
    """Children of each kind per generation, counted as MATLAB's ``ga`` does.

    Parameters
    ----------
    settings : GASettings

    Returns
    -------
    n_elite, n_crossover, n_mutation, n_parents : int
        ``n_crossover = round(crossover_fraction (population_size - n_elite))`` (rounding half
        away from zero, as MATLAB's ``round``), ``n_mutation`` the rest, and
        ``n_parents = 2 n_crossover + n_mutation``.

    Examples
    --------
    MathWorks' example: 20 individuals, 2 elites, crossover fraction 0.8:

    >>> generation_counts(GASettings(population_size=20, elite_count=2))
    (2, 14, 4, 32)
    """
    if not isinstance(settings, GASettings):
        raise ParameterError(f"`settings` must be a GASettings; got {settings!r}")
    n_elite = settings.n_elite
    rest = settings.population_size - n_elite
    n_crossover = math.floor(settings.crossover_fraction * rest + 0.5)
    n_mutation = rest - n_crossover
    return n_elite, n_crossover, n_mutation, 2 * n_crossover + n_mutation


def rank_scaling(costs: ArrayLike, n_parents: int) -> NDArray[np.float64]:
    """MATLAB's rank fitness scaling (``fitscalingrank``) of costs to be minimised.

    Parameters
    ----------
    costs : array_like, shape (n,)
        Costs of the population (lower is better).
    n_parents : int
        Number of parents to be selected, >= 1.

    Returns
    -------
    ndarray, shape (n,)
        Expectations: the individual of rank ``r`` (1 = lowest cost; ties ranked by position)
        gets ``1/sqrt(r)``, scaled so that the expectations sum to ``n_parents``.

    Notes
    -----
    Scaling by rank makes roulette selection work for minimisation and keeps it independent of
    the cost's magnitude; DEAP's ``selRoulette`` on raw costs would favour the worst candidates.
    """
    values = np.asarray(costs, dtype=float)
    if values.ndim != 1 or values.size == 0:
        raise ParameterError(f"`costs` must be a non-empty 1-D array; got shape {values.shape}")
    n_parents = _integer("n_parents", n_parents, 1)
    order = np.argsort(values, kind="stable")
    expectation = np.empty(values.size)
    expectation[order] = 1.0 / np.sqrt(np.arange(1, values.size + 1))
    return n_parents * expectation / expectation.sum()


# --------------------------------------------------------------------------------------------
# selection (indices into the population, drawn from the global `random`)


def _select_roulette(expectation: NDArray[np.float64], n: int, settings: GASettings) -> list[int]:
    # selectionroulette: each parent is the first slot of the cumulative wheel beyond a draw.
    wheel = np.cumsum(expectation) / n
    draws = np.array([random.random() for _ in range(n)])
    picks = np.searchsorted(wheel, draws, side="right")
    return np.minimum(picks, expectation.size - 1).tolist()


def _select_stochastic_uniform(
    expectation: NDArray[np.float64], n: int, settings: GASettings
) -> list[int]:
    # selectionstochunif: n equally spaced pointers on the wheel, one random offset.
    wheel = np.cumsum(expectation) / n
    pointers = random.random() / n + np.arange(n) / n
    picks = np.searchsorted(wheel, pointers, side="right")
    return np.minimum(picks, expectation.size - 1).tolist()


def _select_tournament(expectation: NDArray[np.float64], n: int, settings: GASettings) -> list[int]:
    # selectiontournament: the player with the highest expectation wins (the first on ties).
    size = expectation.size
    parents = []
    for _ in range(n):
        players = [random.randrange(size) for _ in range(settings.tournament_size)]
        winner = players[0]
        for player in players[1:]:
            if expectation[player] > expectation[winner]:
                winner = player
        parents.append(winner)
    return parents


_SELECTION_FUNCTIONS = {
    "roulette": _select_roulette,
    "stochastic_uniform": _select_stochastic_uniform,
    "tournament": _select_tournament,
}


# --------------------------------------------------------------------------------------------
# crossover and mutation


def _crossover_scattered(parent1: NDArray[np.float64], parent2: NDArray[np.float64]) -> list[float]:
    # crossoverscattered: each gene from either parent with probability 1/2; one child per pair.
    child, _ = tools.cxUniform(parent1.tolist(), parent2.tolist(), 0.5)
    return child


def _mutate_gaussian(
    parents: NDArray[np.float64],
    generation: int,
    settings: GASettings,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
) -> list[list[float]]:
    # mutationgaussian: sigma = scale (1 - shrink g/G) (upper - lower), every gene mutated.
    scale = settings.mutation_scale * (
        1.0 - settings.mutation_shrink * generation / settings.generations
    )
    sigma = (scale * (upper - lower)).tolist()
    children = []
    for parent in parents:
        (child,) = tools.mutGaussian(parent.tolist(), 0.0, sigma, 1.0)
        children.append(np.clip(child, lower, upper).tolist())
    return children


def _update_step(step: float, generation: int, history: Sequence[float]) -> float:
    """Adaptive-feasible step before making generation ``generation`` (MATLAB's rule)."""
    if generation <= 2:
        return 1.0
    if history[-1] < history[-2]:  # the last generation improved the best cost
        return min(1.0, step * _STEP_GROWTH)
    return max(_MIN_STEP, step / _STEP_GROWTH)


def _mads_basis(n: int, step: float) -> NDArray[np.float64]:
    """Random basis of MADS directions (columns), as MATLAB's ``boxdirections``/``uncondirections``.

    Lower-triangular integers in ``[0, 1/sqrt(step) + 1)`` below a diagonal of ``±1/sqrt(step)``,
    rows and columns permuted together.
    """
    poll = 1.0 / math.sqrt(step)
    basis = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            draw = random.random()
            if j < i:
                # MATLAB: round((poll + 1) rand - 0.5), i.e. floor((poll + 1) rand)
                basis[i, j] = math.floor((poll + 1.0) * draw)
    for i in range(n):
        basis[i, i] = poll if random.random() >= 0.5 else -poll
    order = list(range(n))
    random.shuffle(order)
    return basis[np.ix_(order, order)]


def _mutate_adaptive_feasible(
    parents: NDArray[np.float64],
    step: float,
    settings: GASettings,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
) -> list[list[float]]:
    # mutationadaptfeasible: try the signed basis and tangent-cone directions in random order and
    # keep the first mutant inside the bounds; the parent itself if none is.
    n = lower.size
    length = step * settings.mutation_scale
    children = []
    for parent in parents:
        basis = _mads_basis(n, step)
        active = (np.abs(parent - lower) <= _ACTIVE_BOUND_TOLERANCE) | (
            np.abs(parent - upper) <= _ACTIVE_BOUND_TOLERANCE
        )
        tangent = np.eye(n)[:, np.flatnonzero(active)]  # directions along the active bounds
        directions = [*basis.T, *tangent.T]
        trials = [(sign, d) for d in directions for sign in (1.0, -1.0)]
        random.shuffle(trials)
        child = parent
        for sign, direction in trials:
            mutant = parent + length * sign * direction
            if np.all(mutant >= lower) and np.all(mutant <= upper):
                child = mutant
                break
        children.append(child.tolist())
    return children


# --------------------------------------------------------------------------------------------
# evaluation


class _PenalisedCost:
    """Picklable wrapper of a cost: ``x -> (cost, penalised)``, the penalty on failure."""

    def __init__(self, cost: Callable[[NDArray[np.float64]], float], penalty: float) -> None:
        self.cost = cost
        self.penalty = penalty

    def __call__(self, x: NDArray[np.float64]) -> tuple[float, bool]:
        try:
            value = float(self.cost(x))
        except PENALISED_ERRORS:
            return self.penalty, True
        if not math.isfinite(value):
            return self.penalty, True
        if value >= self.penalty:  # the cost's own penalty (unstable, infeasible): counted too
            return value, True
        return value, False


def _evaluate(
    mapper: Callable[..., Iterable[Any]], wrapped: Callable[..., Any], xs: Sequence[Any]
) -> list[Any]:
    candidates = [np.array(x, dtype=float) for x in xs]
    results = list(mapper(wrapped, candidates))
    if len(results) != len(candidates):
        raise ParameterError(
            f"`map` must return one result per candidate; got {len(results)} for {len(candidates)}"
        )
    return results


# --------------------------------------------------------------------------------------------
# results


@dataclass(frozen=True, eq=False)
class GAState:
    """What the ``callback`` of :func:`run_ga` sees after each generation.

    Parameters
    ----------
    generation : int
        Generations completed (1 after the first one).
    x : ndarray, shape (n_var,)
        Best candidate found so far.
    cost : float
        Its cost.
    mean_cost : float
        Mean cost of the current population (penalties included).
    n_evaluations : int
        Cost evaluations so far.
    population : ndarray, shape (population_size, n_var)
    costs : ndarray, shape (population_size,)
    """

    generation: int
    x: NDArray[np.float64]
    cost: float
    mean_cost: float
    n_evaluations: int
    population: NDArray[np.float64]
    costs: NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class GAResult:
    """Outcome of :func:`run_ga`.

    Parameters
    ----------
    x : ndarray, shape (n_var,)
        Best candidate found (in the units of the search space).
    cost : float
        Its cost.
    history : ndarray, shape (n_generations,)
        Best cost of the population after each generation, ``history[0]`` after the first
        generation (MATLAB's ``state.Best``; the initial population is not included).
        Non-increasing whenever elites are kept.
    mean_history : ndarray, shape (n_generations,)
        Mean cost of the population after each generation (penalties included).
    n_evaluations : int
        Cost evaluations, the initial population's included (elites are not re-evaluated).
    n_generations : int
        Generations run.
    n_penalised : int
        Evaluations that got the penalty cost.
    seed : int
        Seed of the run (drawn from fresh entropy when ``seed=None`` was passed): passing it again
        repeats the run.
    settings : GASettings
    lower, upper : ndarray, shape (n_var,)
        Bounds of the search space.
    population : ndarray, shape (population_size, n_var)
        Final generation.
    costs : ndarray, shape (population_size,)
        Costs of the final generation.
    stop_reason : str
        Why the run stopped.
    version : str
        rrvctl version that ran it.
    """

    x: NDArray[np.float64]
    cost: float
    history: NDArray[np.float64]
    mean_history: NDArray[np.float64]
    n_evaluations: int
    n_generations: int
    n_penalised: int
    seed: int
    settings: GASettings
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    population: NDArray[np.float64]
    costs: NDArray[np.float64]
    stop_reason: str
    version: str = __version__


def _frozen(values: Any) -> NDArray[np.float64]:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


# --------------------------------------------------------------------------------------------
# run state and checkpoints


@dataclass
class _RunState:
    generation: int
    population: NDArray[np.float64]
    costs: NDArray[np.float64]
    history: list[float]
    mean_history: list[float]
    n_evaluations: int
    n_penalised: int
    best_x: NDArray[np.float64]
    best_cost: float
    step: float

    def record(self) -> None:
        """Append the current generation to the histories and update the best candidate."""
        i = int(np.argmin(self.costs))
        self.history.append(float(self.costs[i]))
        self.mean_history.append(float(np.mean(self.costs)))
        if self.costs[i] < self.best_cost:
            self.best_cost = float(self.costs[i])
            self.best_x = self.population[i].copy()


def _settings_dict(settings: GASettings) -> dict[str, Any]:
    return dataclasses.asdict(settings)


def _write_checkpoint(
    path: Path,
    state: _RunState,
    settings: GASettings,
    seed: int,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    context: dict[str, Any],
) -> None:
    version, internal, gauss_next = random.getstate()
    payload = {
        "format": _CHECKPOINT_FORMAT,
        "format_version": _CHECKPOINT_VERSION,
        "rrvctl_version": __version__,
        "context": context,
        "settings": _settings_dict(settings),
        "seed": seed,
        "lower": lower.tolist(),
        "upper": upper.tolist(),
        "generation": state.generation,
        "population": state.population.tolist(),
        "costs": state.costs.tolist(),
        "history": state.history,
        "mean_history": state.mean_history,
        "n_evaluations": state.n_evaluations,
        "n_penalised": state.n_penalised,
        "best_x": state.best_x.tolist(),
        "best_cost": state.best_cost,
        "step": state.step,
        "random_state": [version, list(internal), gauss_next],
    }
    # A SHA-256 over everything above (its canonical JSON): any edit is refused on resume.
    payload["content_hash"] = content_hash(payload)
    # Atomic and flushed to disk: a crash leaves the previous checkpoint or this one, in full.
    write_text_atomic(path, json.dumps(payload), fsync=True)


def _read_checkpoint(
    path: Path,
    settings: GASettings,
    seed: Any,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    context: dict[str, Any],
) -> tuple[_RunState, int, tuple[Any, ...]]:
    where = f"`checkpoint` {str(path)!r}"
    if not path.exists():
        raise ParameterError(f"{where} does not exist; cannot resume")
    payload = read_json(path, what="`checkpoint`")  # a directory, binary, not UTF-8: one line
    if not isinstance(payload, dict) or payload.get("format") != _CHECKPOINT_FORMAT:
        raise ParameterError(f"{where} is not an rrvctl GA checkpoint")
    if payload.get("format_version") != _CHECKPOINT_VERSION:
        raise ParameterError(
            f"{where} has format version {payload.get('format_version')!r}; "
            f"this rrvctl reads version {_CHECKPOINT_VERSION}"
        )
    sealed = payload.pop("content_hash", None)
    if sealed != content_hash(payload):
        raise ParameterError(
            f"{where} fails its integrity check (its content hash does not match its contents: "
            "edited or damaged since it was written); it cannot be resumed: start afresh "
            "without resuming"
        )
    written_by = payload.get("rrvctl_version")
    if written_by != __version__:
        raise ParameterError(
            f"{where} was written by rrvctl {written_by!r} and this is rrvctl {__version__!r}: "
            "a checkpoint is resumed by the version that wrote it; start afresh without resuming"
        )
    try:
        _check_made_for(where, payload, settings, seed, lower, upper, context)
        return _state_from_checkpoint(where, payload, settings, lower, upper)
    except ParameterError:
        raise
    except (KeyError, IndexError, TypeError, ValueError, OverflowError) as err:
        raise ParameterError(f"{where} is malformed ({type(err).__name__}: {err})") from None


def _check_made_for(
    where: str,
    payload: dict[str, Any],
    settings: GASettings,
    seed: Any,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    context: dict[str, Any],
) -> None:
    """Refuse a checkpoint written for another run: context, settings, seed, bounds."""
    advice = "resume with the inputs it was written for, or start afresh without resuming"
    saved_context = payload.get("context", {})
    if not isinstance(saved_context, dict):
        raise ParameterError(f"{where}: `context` must be a table; got {saved_context!r}")
    found = first_difference(saved_context, context)
    if found is not None:
        key, then, now = found
        raise ParameterError(
            f"{where} was written for another run: `{key}` is {then!r} there and {now!r} "
            f"here; {advice}"
        )
    saved = payload["settings"]
    if not isinstance(saved, dict):
        raise ParameterError(f"{where}: `settings` must be a table; got {saved!r}")
    current = _settings_dict(settings)
    for name in sorted(set(saved) | set(current)):
        if saved.get(name) != current.get(name):
            raise ParameterError(
                f"`settings.{name}` differs from the checkpoint's: checkpoint "
                f"{saved.get(name)!r}, now {current.get(name)!r}; {advice}"
            )
    saved_seed = payload["seed"]
    if isinstance(saved_seed, bool) or not isinstance(saved_seed, int) or saved_seed < 0:
        raise ParameterError(f"{where}: `seed` must be an integer >= 0; got {saved_seed!r}")
    if seed is not None and _normalise_seed(seed) != saved_seed:
        raise ParameterError(
            f"`seed` differs from the checkpoint's: checkpoint {saved_seed}, now {seed!r}; {advice}"
        )
    for name, bound in (("lower", lower), ("upper", upper)):
        if payload[name] != bound.tolist():
            raise ParameterError(
                f"`{name}` differs from the checkpoint's: checkpoint {payload[name]}, "
                f"now {bound.tolist()}; {advice}"
            )


def _checked_array(where: str, name: str, value: Any, shape: tuple[int, ...]) -> NDArray:
    """``value`` as a float array of ``shape`` with finite entries, or a ParameterError."""
    message = "{where}: `{name}` must be numbers; got {value!r:.80}"
    if isinstance(value, bool) or not isinstance(value, list | int | float):
        raise ParameterError(message.format(where=where, name=name, value=value))
    array = float_array(value, message, copy=True, where=where, name=name)
    if array.shape != shape:
        raise ParameterError(f"{where}: `{name}` must have shape {shape}; got {array.shape}")
    if not np.all(np.isfinite(array)):
        bad = np.argwhere(~np.isfinite(array))[0]
        index = "".join(f"[{i}]" for i in bad)
        raise ParameterError(f"{where}: `{name}{index}` must be finite; got {array[tuple(bad)]}")
    return array


def _checked_int(where: str, name: str, value: Any, low: int, high: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(f"{where}: `{name}` must be an integer; got {value!r}")
    if value < low or (high is not None and value > high):
        rule = f">= {low}" if high is None else f"in [{low}, {high}]"
        raise ParameterError(f"{where}: `{name}` must be {rule}; got {value}")
    return value


def _checked_random_state(where: str, value: Any) -> tuple[Any, ...]:
    """The :func:`random.getstate` tuple of a checkpoint, checked by a scratch generator."""
    rule = (
        "must be [3, 625 integers in [0, 2^32) with the last <= 624, null or a number]"
        " (random.getstate)"
    )
    if not isinstance(value, list) or len(value) != 3:
        raise ParameterError(f"{where}: `random_state` {rule}; got {value!r:.80}")
    version, internal, gauss_next = value
    if (
        version != 3
        or not isinstance(internal, list)
        or len(internal) != 625
        or not all(isinstance(w, int) and not isinstance(w, bool) for w in internal)
        or not all(0 <= w < 2**32 for w in internal)
        or not 0 <= internal[-1] <= 624
        or not (gauss_next is None or (isinstance(gauss_next, float) and math.isfinite(gauss_next)))
    ):
        raise ParameterError(f"{where}: `random_state` {rule}; got {value!r:.80}")
    state = (version, tuple(internal), gauss_next)
    try:
        random.Random().setstate(state)
    except (TypeError, ValueError, OverflowError) as err:
        raise ParameterError(f"{where}: `random_state` {rule}: {err}") from None
    return state


def _state_from_checkpoint(
    where: str,
    payload: dict[str, Any],
    settings: GASettings,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
) -> tuple[_RunState, int, tuple[Any, ...]]:
    """The run state of a checkpoint made for this run, every entry checked.

    Shapes, finiteness, candidates inside the bounds, a generation count that agrees with the
    histories and the evaluation counter, a best candidate that is the best of the population
    when elites are kept, an adaptive step in its range, a well-formed :mod:`random` state.
    """
    n, n_var = settings.population_size, lower.size
    generation = _checked_int(where, "generation", payload["generation"], 0, settings.generations)
    population = _checked_array(where, "population", payload["population"], (n, n_var))
    costs = _checked_array(where, "costs", payload["costs"], (n,))
    history = _checked_array(where, "history", payload["history"], (generation,))
    mean_history = _checked_array(where, "mean_history", payload["mean_history"], (generation,))
    best_x = _checked_array(where, "best_x", payload["best_x"], (n_var,))
    best_cost = float(_checked_array(where, "best_cost", payload["best_cost"], ()))
    step = float(_checked_array(where, "step", payload["step"], ()))
    rows = [(f"population[{i}]", row) for i, row in enumerate(population)]
    for name, x in [("best_x", best_x), *rows]:
        outside = np.flatnonzero((x < lower) | (x > upper))
        if outside.size:
            j = int(outside[0])
            raise ParameterError(
                f"{where}: `{name}[{j}]` must lie within the bounds [{lower[j]:g}, {upper[j]:g}]; "
                f"got {x[j]:g}"
            )
    n_elite = settings.n_elite
    expected = n + generation * (n - n_elite)  # elites are not re-evaluated
    n_evaluations = _checked_int(where, "n_evaluations", payload["n_evaluations"], 0)
    if n_evaluations != expected:
        raise ParameterError(
            f"{where}: `n_evaluations` must be {expected} after generation {generation} of "
            f"{n} individuals with {n_elite} elites; got {n_evaluations}"
        )
    n_penalised = _checked_int(where, "n_penalised", payload["n_penalised"], 0, n_evaluations)
    if generation and history[-1] != costs.min():
        raise ParameterError(
            f"{where}: `history[-1]` must be the best cost of the population ({costs.min():g}); "
            f"got {history[-1]:g}"
        )
    if best_cost > costs.min() or (generation and best_cost > history.min()):
        raise ParameterError(
            f"{where}: `best_cost` must be the lowest cost evaluated; got {best_cost:g} above "
            f"{min(costs.min(), history.min(initial=np.inf)):g}"
        )
    if n_elite and not (
        best_cost == costs.min()
        and np.any(np.all(population[costs == best_cost] == best_x, axis=1))
    ):
        raise ParameterError(
            f"{where}: `best_x` and `best_cost` must be an individual of the population and its "
            f"cost (elites are kept); got {best_x.tolist()} with cost {best_cost:g}"
        )
    if not _MIN_STEP <= step <= 1.0:
        raise ParameterError(f"{where}: `step` must be in [{_MIN_STEP:.3g}, 1]; got {step:g}")
    random_state = _checked_random_state(where, payload["random_state"])
    state = _RunState(
        generation=generation,
        population=population,
        costs=costs,
        history=history.tolist(),
        mean_history=mean_history.tolist(),
        n_evaluations=n_evaluations,
        n_penalised=n_penalised,
        best_x=best_x,
        best_cost=best_cost,
        step=step,
    )
    return state, int(payload["seed"]), random_state


def _check_best_cost(
    path: Path,
    state: _RunState,
    mapper: Callable[..., Iterable[Any]],
    wrapped: _PenalisedCost,
) -> None:
    """Evaluate a resumed checkpoint's ``best_x`` again: its cost must be ``best_cost``.

    Catches a checkpoint whose best candidate was never evaluated with this cost (another
    problem's, or edited and sealed again); the evaluation does not count in the run.
    """
    # through the run's map: the cost may be a handle that only its workers hold
    again, _ = _evaluate(mapper, wrapped, [state.best_x])[0]
    if not math.isclose(again, state.best_cost, rel_tol=_RESUME_COST_RTOL, abs_tol=0.0):
        raise ParameterError(
            f"`checkpoint` {str(path)!r}: `best_x` {state.best_x.tolist()} evaluates to cost "
            f"{again:.10g}, not the recorded `best_cost` {state.best_cost:.10g}; the checkpoint "
            "is not of this problem: start afresh without resuming"
        )


# --------------------------------------------------------------------------------------------
# the GA


def _stop_reason(state: _RunState, settings: GASettings) -> str:
    g = state.generation
    if g >= settings.generations:
        return f"maximum number of generations reached ({settings.generations})"
    window = settings.stall_generations
    if g > window:
        # MATLAB's averageChange test over the best costs of generations g - W .. g
        first, last = state.history[g - 1 - window], state.history[g - 1]
        change = abs(first - last) / (window * max(1.0, abs(last)))
        if change <= settings.function_tolerance:
            return (
                f"average relative change of the best cost over the last {window} generations "
                f"({change:.3g}) <= function_tolerance ({settings.function_tolerance:g})"
            )
    return ""


def _step(
    state: _RunState,
    settings: GASettings,
    lower: NDArray[np.float64],
    upper: NDArray[np.float64],
    mapper: Callable[..., Iterable[Any]],
    wrapped: _PenalisedCost,
) -> None:
    """Replace the population by the next generation (MATLAB's ``stepGA``)."""
    generation = state.generation + 1
    n_elite, n_crossover, _, n_parents = generation_counts(settings)
    expectation = rank_scaling(state.costs, n_parents)
    parents = _SELECTION_FUNCTIONS[settings.selection](expectation, n_parents, settings)
    random.shuffle(parents)  # as ga, against locality effects
    order = np.argsort(state.costs, kind="stable")
    elites = state.population[order[:n_elite]]
    elite_costs = state.costs[order[:n_elite]]

    pop = state.population
    kids = [
        _crossover_scattered(pop[parents[2 * i]], pop[parents[2 * i + 1]])
        for i in range(n_crossover)
    ]
    mutation_parents = pop[parents[2 * n_crossover :]]
    if settings.mutation == "gaussian":
        kids += _mutate_gaussian(mutation_parents, generation, settings, lower, upper)
    else:
        state.step = _update_step(state.step, generation, state.history)
        kids += _mutate_adaptive_feasible(mutation_parents, state.step, settings, lower, upper)

    results = _evaluate(mapper, wrapped, kids)
    kid_costs = np.array([cost for cost, _ in results], dtype=float)
    state.n_penalised += sum(bool(flag) for _, flag in results)
    state.n_evaluations += len(kids)
    state.population = np.vstack([elites, np.array(kids, dtype=float).reshape(-1, lower.size)])
    state.costs = np.concatenate([elite_costs, kid_costs])
    state.generation = generation
    state.record()


def _log_block(generation: int, generations: int, best: float | None) -> None:
    """A progress record every tenth of the run (an INFO record of ``rrvctl.tuning.ga``).

    The command line shows them when stderr is not a terminal, where tqdm draws nothing.
    """
    block = max(1, math.ceil(generations / 10))
    if generation % block == 0 or generation == generations:
        cost = "" if best is None else f", best cost {best:.6g}"
        _log.info("GA: generation %d of at most %d%s", generation, generations, cost)


def run_ga(
    cost: Callable[[NDArray[np.float64]], float],
    lower: ArrayLike,
    upper: ArrayLike,
    settings: GASettings | None = None,
    *,
    seed: int | np.random.Generator | None = None,
    map: Callable[..., Iterable[Any]] | None = None,
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool = False,
    callback: Callable[[GAState], Any] | None = None,
    context: Mapping[str, Any] | None = None,
) -> GAResult:
    """Minimise ``cost`` within bounds with a genetic algorithm of MATLAB ``ga`` semantics.

    Parameters
    ----------
    cost : callable
        ``cost(x) -> float`` for a candidate ``x`` of shape ``(n_var,)`` (a fresh array), lower
        is better. Must be deterministic, and picklable when ``map`` ships it to other
        processes (a module-level function or an instance of a module-level class). Non-finite
        values and the exceptions :data:`PENALISED_ERRORS` give the penalty cost.
    lower, upper : array_like, shape (n_var,)
        Bounds of the search space, ``lower < upper``, finite. The initial population is
        uniform inside them and every child stays inside them.
    settings : GASettings, optional
        Algorithm options; ``GASettings()`` (the paper's) by default.
    seed : int, numpy Generator or None
        Seed of the run. ``None`` draws fresh entropy; the seed used is in the result.
    map : callable, optional
        ``map(function, candidates)`` evaluating one generation at once, in order: the builtin
        :func:`map` by default, or e.g. ``multiprocessing.Pool(...).map`` or a
        ``concurrent.futures`` executor's ``map``. The result does not depend on it.
    checkpoint : path-like, optional
        JSON file rewritten atomically after the initial population and after every generation
        with all the state needed to continue (population, costs, histories, counters, adaptive
        step, :mod:`random` state, settings, seed, bounds and ``context``).
    resume : bool
        Continue from ``checkpoint`` instead of starting afresh. The continued run gives exactly
        the result of an uninterrupted one. The checkpoint must have been written with the same
        ``context``, settings, bounds and seed (``seed=None`` takes the checkpoint's), and its
        contents must be consistent: shapes, finite values, candidates inside the bounds,
        histories and evaluation count that agree with its generation count, a well-formed
        :mod:`random` state. It must carry the SHA-256 of its contents (any edit is refused),
        have been written by this rrvctl version, and its best candidate, evaluated once more
        (not counted in ``n_evaluations``), must have its recorded cost. A missing checkpoint
        is an error, not a fresh start. Temporary files a killed run left beside the
        checkpoint are removed first.
    progress : bool
        Show a tqdm progress bar on stderr (only when stderr is a terminal).
    callback : callable, optional
        ``callback(state: GAState)`` after each generation (after its checkpoint is written);
        return True to stop the run. Its use of :mod:`random` does not disturb the run.
    context : mapping, optional
        What the run is made for, JSON-friendly (e.g. the problem's preset, a hash of its
        parameters, the speed): written to the checkpoint and compared on ``resume``, since the
        cost function itself cannot be compared. A checkpoint made for another context is
        refused, naming the first key that differs.

    Returns
    -------
    GAResult

    Raises
    ------
    ParameterError
        Invalid arguments, or a checkpoint that does not match them.

    Notes
    -----
    Generation scheme, counts and stall test: see the module docstring and
    :func:`generation_counts`. Departures from MATLAB:

    - ``"gaussian"`` children are clipped to the bounds (MATLAB's ``mutationgaussian`` ignores
      them, which is why MATLAB uses the adaptive-feasible mutation on bounded problems).
    - ``"adaptive_feasible"``: MATLAB's step-size rule (1 in the first two generations, then ×4
      after a generation that lowered the best cost and ÷4 otherwise, within [sqrt(eps), 1]),
      random MADS basis and tangent-cone directions of the active bounds, first mutant inside
      the bounds kept, parent kept if none is. Simplified: bounds are the only constraints, the
      feasibility test has no tolerance, the step is updated every generation (MATLAB: each call
      of the mutation function), and the signed directions are tried in a random order. The step
      is in the units of the search space (``mutation_scale`` 1 is MATLAB's scale): choose
      bounds where a unit is a meaningful move, such as log10 gains (one unit = one decade).
    - The best candidate is the best ever evaluated; with elites (the default) it is also the
      best of the final population, as MATLAB returns.
    - Only the ``averageChange`` stall test; no time or fitness limits.
    """
    if not callable(cost):
        raise ParameterError(f"`cost` must be callable, cost(x) -> float; got {cost!r}")
    settings = GASettings() if settings is None else settings
    if not isinstance(settings, GASettings):
        raise ParameterError(f"`settings` must be a GASettings; got {settings!r}")
    lo, up = _bounds(lower, upper)
    mapper = _mapper(map)
    if callback is not None and not callable(callback):
        raise ParameterError(f"`callback` must be callable or None; got {callback!r}")
    path = None if checkpoint is None else Path(checkpoint)
    if resume and path is None:
        raise ParameterError("`resume=True` needs a `checkpoint` path to resume from")
    wrapped = _PenalisedCost(cost, settings.penalty)
    if context is not None and not isinstance(context, Mapping):
        raise ParameterError(f"`context` must be a mapping or None; got {context!r}")
    made_for = canonical(dict(context or {}))

    if path is not None:  # the temporary files of a killed run's checkpoint writes
        remove_stale_temporaries(path.parent, target=path.name)
    caller_random_state = random.getstate()
    try:
        if resume and path is not None:
            state, seed_used, random_state = _read_checkpoint(
                path, settings, seed, lo, up, made_for
            )
            _check_best_cost(path, state, mapper, wrapped)
            random.setstate(random_state)
        else:
            seed_used = _normalise_seed(seed)
            random.seed(seed_used)
            population = [
                [lo[j] + random.random() * (up[j] - lo[j]) for j in range(lo.size)]
                for _ in range(settings.population_size)
            ]
            results = _evaluate(mapper, wrapped, population)
            costs = np.array([c for c, _ in results], dtype=float)
            best = int(np.argmin(costs))
            state = _RunState(
                generation=0,
                population=np.array(population, dtype=float),
                costs=costs,
                history=[],
                mean_history=[],
                n_evaluations=len(population),
                n_penalised=sum(bool(flag) for _, flag in results),
                best_x=np.array(population[best], dtype=float),
                best_cost=float(costs[best]),
                step=1.0,
            )
            if path is not None:
                _write_checkpoint(path, state, settings, seed_used, lo, up, made_for)

        with tqdm(
            total=settings.generations,
            initial=state.generation,
            desc="ga",
            unit="gen",
            disable=None if progress else True,
            leave=False,
        ) as bar:
            timed = Progress(
                settings.generations, "GA", unit="generations", initial=state.generation,
                at_most=True,
            )  # fmt: skip
            while True:
                reason = _stop_reason(state, settings)
                if reason:
                    break
                _step(state, settings, lo, up, mapper, wrapped)
                if path is not None:
                    _write_checkpoint(path, state, settings, seed_used, lo, up, made_for)
                bar.update(1)
                bar.set_postfix(best=f"{state.best_cost:.6g}", refresh=False)
                _log_block(state.generation, settings.generations, state.best_cost)
                timed.update()
                if callback is not None:
                    run_random_state = random.getstate()
                    try:
                        stop = callback(
                            GAState(
                                generation=state.generation,
                                x=_frozen(state.best_x),
                                cost=state.best_cost,
                                mean_cost=state.mean_history[-1],
                                n_evaluations=state.n_evaluations,
                                population=_frozen(state.population),
                                costs=_frozen(state.costs),
                            )
                        )
                    finally:
                        random.setstate(run_random_state)
                    if stop:
                        reason = f"stopped by the callback after generation {state.generation}"
                        break
    finally:
        random.setstate(caller_random_state)

    return GAResult(
        x=_frozen(state.best_x),
        cost=state.best_cost,
        history=_frozen(state.history),
        mean_history=_frozen(state.mean_history),
        n_evaluations=state.n_evaluations,
        n_generations=state.generation,
        n_penalised=state.n_penalised,
        seed=seed_used,
        settings=settings,
        lower=lo,
        upper=up,
        population=_frozen(state.population),
        costs=_frozen(state.costs),
        stop_reason=reason,
    )


# --------------------------------------------------------------------------------------------
# NSGA-II

_FITNESS_CLASSES: dict[int, type[base.Fitness]] = {}


def _fitness_class(n_objectives: int) -> type[base.Fitness]:
    """DEAP fitness minimising ``n_objectives`` values, made once per count.

    Made under a private module-level name (``_FitnessMin2``, ...) instead of in
    ``deap.creator``, so it pickles and leaves DEAP's global namespace alone.
    """
    cls = _FITNESS_CLASSES.get(n_objectives)
    if cls is None:
        name = f"_FitnessMin{n_objectives}"
        namespace = {"weights": (-1.0,) * n_objectives, "__module__": __name__}
        cls = type(name, (base.Fitness,), namespace)
        globals()[name] = cls
        _FITNESS_CLASSES[n_objectives] = cls
    return cls


class _Individual(list):
    """Genes as a list of floats with a DEAP ``fitness``, as DEAP's NSGA-II tools expect."""

    fitness: base.Fitness


class _PenalisedObjectives:
    """Picklable wrapper: ``x -> (objectives or None, penalised)``."""

    def __init__(self, costs: Callable[[NDArray[np.float64]], Sequence[float]], penalty: float):
        self.costs = costs
        self.penalty = penalty

    def __call__(self, x: NDArray[np.float64]) -> tuple[tuple[float, ...] | None, bool]:
        try:
            values = tuple(float(v) for v in self.costs(x))
        except PENALISED_ERRORS:
            return None, True
        if all(math.isfinite(v) for v in values):
            return values, False
        return tuple(v if math.isfinite(v) else self.penalty for v in values), True


@dataclass(frozen=True, eq=False)
class ParetoResult:
    """Outcome of :func:`run_nsga2`: the non-dominated candidates of the final population.

    Parameters
    ----------
    x : ndarray, shape (n, n_var)
        Non-dominated candidates (duplicates removed), sorted by the first objective (then the
        next ones).
    objectives : ndarray, shape (n, n_obj)
        Their objective values.
    n_evaluations : int
        Evaluations of the objective function.
    n_generations : int
    n_penalised : int
        Evaluations with a failed or non-finite objective (given the penalty).
    seed : int
        Seed of the run.
    population_size : int
    version : str
        rrvctl version that ran it.
    """

    x: NDArray[np.float64]
    objectives: NDArray[np.float64]
    n_evaluations: int
    n_generations: int
    n_penalised: int
    seed: int
    population_size: int
    version: str = __version__


def run_nsga2(
    costs: Callable[[NDArray[np.float64]], Sequence[float]],
    lower: ArrayLike,
    upper: ArrayLike,
    *,
    population_size: int = 40,
    generations: int = 50,
    seed: int | np.random.Generator | None = None,
    map: Callable[..., Iterable[Any]] | None = None,
    crossover_eta: float = 20.0,
    mutation_eta: float = 20.0,
    crossover_probability: float = 0.9,
    mutation_probability: float | None = None,
    penalty: float = 1e10,
    progress: bool = False,
) -> ParetoResult:
    """Multi-objective minimisation within bounds with NSGA-II (Deb et al. 2002), on DEAP.

    Parameters
    ----------
    costs : callable
        ``costs(x) -> sequence of floats``, the objectives to minimise (the same number for every
        candidate). Deterministic; picklable when ``map`` uses other processes. A failed
        evaluation (:data:`PENALISED_ERRORS`) gives every objective the penalty, a non-finite
        objective gets the penalty.
    lower, upper : array_like, shape (n_var,)
        Bounds of the search space, ``lower < upper``, finite.
    population_size : int
        Individuals per generation, a multiple of 4 (DEAP's ``selTournamentDCD``), >= 4.
    generations : int
        Generations, >= 1.
    seed : int, numpy Generator or None
        Seed of the run (fresh entropy for ``None``; recorded in the result).
    map : callable, optional
        Map-like evaluating a generation at once (see :func:`run_ga`).
    crossover_eta, mutation_eta : float
        Distribution indices of the simulated binary crossover and the polynomial mutation, > 0
        (large: children close to their parents).
    crossover_probability : float
        Probability that a pair is crossed, in [0, 1] (Deb's 0.9).
    mutation_probability : float or None
        Probability that a gene is mutated, in [0, 1]; ``None`` is ``1/n_var``.
    penalty : float
        Objective value of failed evaluations, > 0.
    progress : bool
        Show a tqdm progress bar on stderr (only when stderr is a terminal).

    Returns
    -------
    ParetoResult

    Notes
    -----
    DEAP's NSGA-II example loop: binary tournaments on dominance and crowding distance
    (``selTournamentDCD``), crossover and mutation of each pair, then ``selNSGA2`` keeps the best
    ``population_size`` of parents and children (elitist).
    """
    if not callable(costs):
        raise ParameterError(f"`costs` must be callable, costs(x) -> tuple; got {costs!r}")
    lo, up = _bounds(lower, upper)
    mu = _integer("population_size", population_size, 4)
    if mu % 4:
        raise ParameterError(
            f"`population_size` must be a multiple of 4 (selTournamentDCD); got {mu}"
        )
    n_gen = _integer("generations", generations, 1)
    eta_c = _real("crossover_eta", crossover_eta, low=0.0, low_open=True)
    eta_m = _real("mutation_eta", mutation_eta, low=0.0, low_open=True)
    p_cx = _real("crossover_probability", crossover_probability, low=0.0, high=1.0)
    p_mut = (
        1.0 / lo.size
        if mutation_probability is None
        else _real("mutation_probability", mutation_probability, low=0.0, high=1.0)
    )
    bad_penalty = _real("penalty", penalty, low=0.0, low_open=True)
    mapper = _mapper(map)
    wrapped = _PenalisedObjectives(costs, bad_penalty)
    low_list, up_list = lo.tolist(), up.tolist()
    seed_used = _normalise_seed(seed)
    counters = {"evaluations": 0, "penalised": 0}
    n_objectives: list[int] = []  # fixed by the first successful evaluation

    def evaluate(individuals: list[_Individual]) -> None:
        results = _evaluate(mapper, wrapped, individuals)
        counters["evaluations"] += len(results)
        counters["penalised"] += sum(bool(flag) for _, flag in results)
        if not n_objectives:
            lengths = {len(values) for values, _ in results if values is not None}
            if not lengths:
                raise ParameterError(
                    "`costs` failed for every candidate of the initial population; cannot tell "
                    "the number of objectives"
                )
            n_objectives.append(min(lengths))
        n_obj = n_objectives[0]
        fitness = _fitness_class(n_obj)
        for individual, (values, _) in zip(individuals, results, strict=True):
            if values is None:
                values = (bad_penalty,) * n_obj
            if len(values) != n_obj or n_obj == 0:
                raise ParameterError(
                    f"`costs` must return the same number (>= 1) of objectives for every "
                    f"candidate; got {len(values)} and {n_obj}"
                )
            individual.fitness = fitness(values)

    def clone(individual: _Individual) -> _Individual:
        return _Individual(individual)

    caller_random_state = random.getstate()
    try:
        random.seed(seed_used)
        population = [
            _Individual(random.uniform(a, b) for a, b in zip(low_list, up_list, strict=True))
            for _ in range(mu)
        ]
        evaluate(population)
        population = tools.selNSGA2(population, mu)  # assigns the crowding distances
        with tqdm(
            total=n_gen, desc="nsga2", unit="gen", disable=None if progress else True, leave=False
        ) as bar:
            timed = Progress(n_gen, "NSGA-II", unit="generations")
            for _ in range(n_gen):
                offspring = [clone(ind) for ind in tools.selTournamentDCD(population, mu)]
                for child1, child2 in zip(offspring[::2], offspring[1::2], strict=True):
                    if random.random() <= p_cx:
                        tools.cxSimulatedBinaryBounded(child1, child2, eta_c, low_list, up_list)
                    tools.mutPolynomialBounded(child1, eta_m, low_list, up_list, p_mut)
                    tools.mutPolynomialBounded(child2, eta_m, low_list, up_list, p_mut)
                evaluate(offspring)
                population = tools.selNSGA2(population + offspring, mu)
                bar.update(1)
                _log_block(bar.n, n_gen, None)
                timed.update()
    finally:
        random.setstate(caller_random_state)

    front = tools.sortNondominated(population, mu, first_front_only=True)[0]
    x = np.array([list(ind) for ind in front], dtype=float)
    f = np.array([ind.fitness.values for ind in front], dtype=float)
    _, unique = np.unique(x, axis=0, return_index=True)
    x, f = x[unique], f[unique]
    order = np.lexsort(f.T[::-1])  # first objective first, ties by the next ones
    return ParetoResult(
        x=_frozen(x[order]),
        objectives=_frozen(f[order]),
        n_evaluations=counters["evaluations"],
        n_generations=n_gen,
        n_penalised=counters["penalised"],
        seed=seed_used,
        population_size=mu,
    )
