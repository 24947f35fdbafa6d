"""Studies around the paper's GA tuning: crossover fraction, seeds, and a Pareto front.

- :func:`crossover_study`: best cost against the GA's crossover fraction for one channel, over
  several seeds (the paper's Fig. 10, which shows one MATLAB run per fraction).
- :func:`seed_study`: the whole tuning (``u1`` then ``u2``) repeated with several seeds; the
  spread of the best cost and the gains found. MATLAB's random stream cannot be reproduced,
  so the paper's single run is to be compared with this distribution, not with one run.
- :func:`pareto_front`: a multi-objective alternative to the paper's single cost, with NSGA-II:
  ride comfort (peak car-body acceleration) against actuator effort (peak actuator force).

Every study evaluates on the same reduced, sampled plant as :func:`rrvctl.tuning.tune.tune`
(:func:`rrvctl.tuning.problem.reduced_plant`), built once per study, and runs
:func:`rrvctl.tuning.ga.run_ga` on the :class:`~rrvctl.tuning.problem.TuningProblem` that
``tune`` would build, with the per-channel seeds ``tune`` derives from a run's seed. So the
run of a study for seed ``s`` is the run of ``tune(params, ..., seed=s, check=False)`` with
the same settings, and no study depends on ``workers`` or ``map``.

The studies build the plant and evaluate with one BLAS thread (``threadpoolctl``): faster on
these small matrices, and independent of the machine's core count. The modal realisation of
the reduced plant (eigenvector signs and scaling) depends on the BLAS thread count, which
changes the costs at round-off (1e-9 relative) and so, eventually, a GA's path: compare with a
``tune`` run under ``threadpool_limits(1)`` for bit-identical runs.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from .._provenance import track_preset
from .._version import __version__
from ..controllers import PIDGains
from ..exceptions import ParameterError
from ..excitation import Excitation, surface_irregularity
from ..executors import Executor, resolve_executor
from ..model import build_model
from ..parameters import Parameters
from ..progress import track
from ..stability import UNSTABLE_RADIUS
from .ga import run_ga, run_nsga2
from .problem import CHANNELS, ReducedPlant, TuningProblem
from .tune import (
    ChannelResult,
    TuneSettings,
    _channel_seeds,
    _plant_and_inputs,
    build_problem,
)

__all__ = [
    "COMFORT_SIGNALS",
    "DEFAULT_FRACTIONS",
    "ComfortForceObjectives",
    "CrossoverStudy",
    "ParetoFront",
    "SeedStudy",
    "Spread",
    "crossover_study",
    "pareto_front",
    "seed_study",
]

DEFAULT_FRACTIONS = (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
"""Crossover fractions of the paper's Fig. 10."""

COMFORT_SIGNALS = {"u1": "carbody.acc_z", "u2": "carbody.acc_pitch"}
"""Comfort measure of each channel: the peak of this car-body acceleration [m/s^2, rad/s^2]."""

_ROWS = {
    "carbody.acc_z": 2,
    "carbody.acc_pitch": 3,
    "actuator.front": 4,
    "actuator.rear": 5,
}
"""Rows of :func:`rrvctl.tuning.problem.closed_loop_response`'s outputs."""

# --------------------------------------------------------------------------------------------
# validation and shared machinery


def _check_channel(channel: Any) -> str:
    if channel not in CHANNELS:
        raise ParameterError(f"`channel` must be one of u1, u2; got {channel!r}")
    return channel


def _check_seeds(seeds: Iterable[Any]) -> tuple[int, ...]:
    try:
        values = tuple(seeds)
    except TypeError:
        raise ParameterError(f"`seeds` must be an iterable of integers; got {seeds!r}") from None
    if not values:
        raise ParameterError("`seeds` must hold at least one seed; got none")
    for seed in values:
        if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
            raise ParameterError(f"`seeds` must be non-negative integers; got {seed!r}")
    values = tuple(int(s) for s in values)
    if len(set(values)) != len(values):
        raise ParameterError(f"`seeds` must be distinct; got {list(values)}")
    return values


def _check_seed(seed: Any) -> int:
    return _check_seeds([seed])[0]


def _check_fractions(fractions: Iterable[Any]) -> tuple[float, ...]:
    try:
        values = tuple(fractions)
    except TypeError:
        raise ParameterError(
            f"`fractions` must be an iterable of numbers; got {fractions!r}"
        ) from None
    if not values:
        raise ParameterError("`fractions` must hold at least one crossover fraction; got none")
    for value in values:
        ok = isinstance(value, int | float | np.integer | np.floating) and not isinstance(
            value, bool
        )
        if not ok or not 0.0 <= float(value) <= 1.0:
            raise ParameterError(f"`fractions` must be numbers in [0, 1]; got {value!r}")
    values = tuple(float(v) for v in values)
    if len(set(values)) != len(values):
        raise ParameterError(f"`fractions` must be distinct; got {list(values)}")
    return values


def _check_settings(settings: Any) -> TuneSettings:
    settings = TuneSettings() if settings is None else settings
    if not isinstance(settings, TuneSettings):
        raise ParameterError(f"`settings` must be a TuneSettings or None; got {settings!r}")
    return settings


def _check_fixed(fixed: Any) -> PIDGains | None:
    if fixed is not None and not isinstance(fixed, PIDGains):
        raise ParameterError(f"`fixed` must be a PIDGains or None; got {fixed!r}")
    return fixed


def _executor(workers: Any, map_: Any, executor: Any, scheduler: Any) -> Executor:
    """Where a study evaluates (:func:`rrvctl.executors.resolve_executor`); a context manager."""
    return resolve_executor(executor, workers=workers, scheduler=scheduler, map=map_)


@dataclass(frozen=True, eq=False)
class _Setup:
    """The reduced plant and wheel inputs of one study, built once, and the runs on them."""

    plant: ReducedPlant
    eta: NDArray[np.float64]
    settings: TuneSettings
    parallel: Executor
    progress: bool

    @classmethod
    def build(
        cls,
        params: Parameters,
        settings: TuneSettings,
        excitation: Excitation | None,
        parallel: Executor,
        progress: bool,
    ) -> _Setup:
        excitation = excitation or surface_irregularity()
        plant, eta = _plant_and_inputs(build_model(params), excitation, settings)
        return cls(plant=plant, eta=eta, settings=settings, parallel=parallel, progress=progress)

    def problem(self, channel: str, held: PIDGains | None) -> TuningProblem:
        """The problem :func:`~rrvctl.tuning.tune.tune` builds for ``channel``."""
        return build_problem(self.plant, self.eta, channel, held, self.settings)

    def runs(
        self, problem: TuningProblem, jobs: Sequence[tuple[float, int]]
    ) -> list[ChannelResult]:
        """GA runs of ``problem``, one per ``(crossover fraction, seed)``.

        The run for ``(f, s)`` is the one ``tune(..., seed=s)`` makes of ``problem.channel``
        when its crossover fraction is ``f``.
        """
        lower, upper = self.settings.bounds()
        results = []
        # small matrices: no BLAS threads; the problem shipped once
        with threadpool_limits(1), self.parallel.bind(problem) as (cost, mapper):
            for fraction, seed in track(jobs, f"GA runs {problem.channel}", unit="runs"):
                ga = run_ga(
                    cost,
                    lower,
                    upper,
                    replace(self.settings.ga, crossover_fraction=fraction),
                    seed=_channel_seeds(seed)[problem.channel],
                    map=mapper,
                    progress=self.progress,
                )
                results.append(ChannelResult(gains=problem.gains(ga.x), cost=float(ga.cost), ga=ga))
        return results

    def held_gains(self, channel: str, fixed: PIDGains | None, seed: int) -> PIDGains | None:
        """Gains of the other channel during the search of ``channel``, as ``tune`` holds them.

        ``fixed`` if given; for ``u2`` with ``settings.sequential`` the ``u1`` gains the paper's
        GA finds (``settings.crossover_fractions["u1"]``, 0.8 by default) with ``seed``;
        otherwise None (the other channel passive).
        """
        if fixed is not None:
            return fixed
        if channel == "u2" and self.settings.sequential:
            fraction = self.settings.crossover_fractions["u1"]
            return self.runs(self.problem("u1", None), [(fraction, seed)])[0].gains
        return None


def _gains_dict(gains: PIDGains) -> dict[str, float]:
    return {"kp": gains.kp, "ki": gains.ki, "kd": gains.kd}


def _held_dict(gains: PIDGains | None) -> dict[str, float] | None:
    return None if gains is None else _gains_dict(gains)


def _settings_dict(settings: TuneSettings) -> dict[str, Any]:
    return {
        "speed_m_per_s": settings.speed,
        "duration_s": settings.duration,
        "sample_time_s": settings.sample_time,
        "f_max_hz": settings.f_max,
        "lower": list(settings.lower),
        "upper": list(settings.upper),
        "log_space": settings.log_space,
        "integral": settings.integral,
        "actuator_time_constant_s": settings.actuator_time_constant,
        "force_limit_n": settings.force_limit,
        "population_size": settings.ga.population_size,
        "generations": settings.ga.generations,
        "crossover_fractions": dict(settings.crossover_fractions),
        "selection": settings.ga.selection,
        "crossover": settings.ga.crossover,
        "mutation": settings.ga.mutation,
        "penalty": settings.ga.penalty,
        "sequential": settings.sequential,
    }


def _frozen(values: Any) -> NDArray[np.float64]:
    array = np.array(values, dtype=float)
    array.setflags(write=False)
    return array


# --------------------------------------------------------------------------------------------
# results


@dataclass(frozen=True)
class Spread:
    """Median and spread of a sample of best costs.

    Parameters
    ----------
    median, minimum, maximum : float
        Of the sample [units of the cost: m + m s for ``u1``, rad + rad s for ``u2``].
    q1, q3 : float
        25th and 75th percentiles (linear interpolation, numpy's default).
    """

    median: float
    minimum: float
    maximum: float
    q1: float
    q3: float

    @classmethod
    def of(cls, values: Sequence[float] | NDArray[np.float64]) -> Spread:
        """Spread of ``values`` (non-empty)."""
        v = np.asarray(values, dtype=float)
        q1, median, q3 = np.percentile(v, [25.0, 50.0, 75.0])
        return cls(
            median=float(median),
            minimum=float(np.min(v)),
            maximum=float(np.max(v)),
            q1=float(q1),
            q3=float(q3),
        )

    @property
    def iqr(self) -> float:
        """Interquartile range ``q3 - q1``."""
        return self.q3 - self.q1

    def as_dict(self) -> dict[str, float]:
        """``{"median", "min", "max", "q1", "q3", "iqr"}``."""
        return {
            "median": self.median,
            "min": self.minimum,
            "max": self.maximum,
            "q1": self.q1,
            "q3": self.q3,
            "iqr": self.iqr,
        }


@dataclass(frozen=True, eq=False)
class CrossoverStudy:
    """Best cost of one channel against the GA's crossover fraction (the paper's Fig. 10).

    Parameters
    ----------
    channel : {"u1", "u2"}
    fractions : tuple of float, length n_f
        Crossover fractions run.
    seeds : tuple of int, length n_s
        Seeds of the runs (of :func:`~rrvctl.tuning.tune.tune`, which derives the channel's GA
        seed from them).
    runs : tuple of tuple of ChannelResult, shape (n_f, n_s)
        ``runs[i][j]``: the run at ``fractions[i]`` with ``seeds[j]``.
    held : PIDGains or None
        Gains of the other channel during the searches (None: passive).
    settings : TuneSettings
    preset : str
        Name of the parameter set.
    track_preset : str or None
        Name of the track preset of the parameters (None for a set built in code).
    version : str
        rrvctl version that ran it.
    """

    channel: str
    fractions: tuple[float, ...]
    seeds: tuple[int, ...]
    runs: tuple[tuple[ChannelResult, ...], ...]
    held: PIDGains | None
    settings: TuneSettings
    preset: str
    track_preset: str | None = None
    version: str = __version__

    @property
    def costs(self) -> NDArray[np.float64]:
        """Best cost of each run, shape (n_f, n_s) [m + m s for u1, rad + rad s for u2]."""
        return _frozen([[run.cost for run in row] for row in self.runs])

    @property
    def spread(self) -> tuple[Spread, ...]:
        """Median and spread of the best cost over the seeds, one per fraction."""
        return tuple(Spread.of(row) for row in self.costs)

    @property
    def median(self) -> NDArray[np.float64]:
        """Median best cost of each fraction, shape (n_f,)."""
        return _frozen([s.median for s in self.spread])

    @property
    def minimum(self) -> NDArray[np.float64]:
        """Lowest best cost of each fraction, shape (n_f,)."""
        return _frozen([s.minimum for s in self.spread])

    @property
    def maximum(self) -> NDArray[np.float64]:
        """Highest best cost of each fraction, shape (n_f,)."""
        return _frozen([s.maximum for s in self.spread])

    @property
    def best_fraction(self) -> float:
        """Fraction with the lowest median best cost (ties: the lower minimum, then the first)."""
        order = np.lexsort((self.minimum, self.median))
        return self.fractions[int(order[0])]

    def as_dict(self) -> dict[str, Any]:
        """``{"channel", "fractions", "seeds", "cost", "median", "min", "max", "best_fraction",
        "spread", "gains", "n_evaluations", "history", "held", "settings", ...}``."""
        return {
            "channel": self.channel,
            "fractions": list(self.fractions),
            "seeds": list(self.seeds),
            "cost": self.costs.tolist(),
            "median": self.median.tolist(),
            "min": self.minimum.tolist(),
            "max": self.maximum.tolist(),
            "best_fraction": self.best_fraction,
            "spread": [s.as_dict() for s in self.spread],
            "gains": [[_gains_dict(run.gains) for run in row] for row in self.runs],
            "n_evaluations": [[run.ga.n_evaluations for run in row] for row in self.runs],
            "history": [[run.ga.history.tolist() for run in row] for row in self.runs],
            "held": _held_dict(self.held),
            "settings": _settings_dict(self.settings),
            "preset": self.preset,
            "track_preset": self.track_preset,
            "version": self.version,
        }


@dataclass(frozen=True, eq=False)
class SeedStudy:
    """The whole tuning repeated with several seeds.

    Parameters
    ----------
    seeds : tuple of int, length n_s
    channels : dict of str to tuple of ChannelResult
        ``channels["u1"][j]``: the ``u1`` run with ``seeds[j]`` (likewise ``u2``, tuned with
        that run's ``u1`` gains held when ``settings.sequential``).
    settings : TuneSettings
    preset : str
    track_preset : str or None
        Name of the track preset of the parameters (None for a set built in code).
    version : str
    """

    seeds: tuple[int, ...]
    channels: dict[str, tuple[ChannelResult, ...]]
    settings: TuneSettings
    preset: str
    track_preset: str | None = None
    version: str = __version__

    def costs(self, channel: str) -> NDArray[np.float64]:
        """Best cost of ``channel`` for each seed, shape (n_s,)."""
        return _frozen([run.cost for run in self.channels[_check_channel(channel)]])

    def gains(self, channel: str) -> tuple[PIDGains, ...]:
        """Gains of ``channel`` found with each seed."""
        return tuple(run.gains for run in self.channels[_check_channel(channel)])

    def spread(self, channel: str) -> Spread:
        """Median, min, max and quartiles of ``channel``'s best cost over the seeds."""
        return Spread.of(self.costs(channel))

    def as_dict(self) -> dict[str, Any]:
        """``{"seeds", "channels": {name: {"cost", "spread", "gains", "history", ...}}, ...}``."""
        return {
            "seeds": list(self.seeds),
            "channels": {
                name: {
                    "cost": self.costs(name).tolist(),
                    "spread": self.spread(name).as_dict(),
                    "gains": [_gains_dict(g) for g in self.gains(name)],
                    "n_evaluations": [run.ga.n_evaluations for run in runs],
                    "history": [run.ga.history.tolist() for run in runs],
                    "crossover_fraction": self.settings.crossover_fractions[name],
                }
                for name, runs in self.channels.items()
            },
            "settings": _settings_dict(self.settings),
            "preset": self.preset,
            "track_preset": self.track_preset,
            "version": self.version,
        }


@dataclass(frozen=True, eq=False)
class ParetoFront:
    """Non-dominated trade-off of ride comfort against actuator effort for one channel.

    Parameters
    ----------
    channel : {"u1", "u2"}
    signal : str
        The comfort signal, ``"carbody.acc_z"`` (u1) or ``"carbody.acc_pitch"`` (u2).
    x : ndarray, shape (n, 3)
        Search points of the front (``log10`` gains when ``settings.log_space``), sorted by
        force.
    gains : tuple of PIDGains, length n
        Their gains.
    acceleration : ndarray, shape (n,)
        Peak ``|signal|`` on the reduced closed loop [m/s^2 or rad/s^2], non-increasing.
    force : ndarray, shape (n,)
        Peak ``max(|actuator.front|, |actuator.rear|)`` [N], increasing.
    n_evaluations, n_generations, n_penalised : int
        Of the NSGA-II run (penalised: unstable or diverging candidates).
    population_size : int
    seed : int
    held : PIDGains or None
        Gains of the other channel during the search (None: passive).
    settings : TuneSettings
    preset : str
    track_preset : str or None
        Name of the track preset of the parameters (None for a set built in code).
    version : str
    """

    channel: str
    signal: str
    x: NDArray[np.float64]
    gains: tuple[PIDGains, ...]
    acceleration: NDArray[np.float64]
    force: NDArray[np.float64]
    n_evaluations: int
    n_generations: int
    n_penalised: int
    population_size: int
    seed: int
    held: PIDGains | None
    settings: TuneSettings
    preset: str
    track_preset: str | None = None
    version: str = __version__

    def as_dict(self) -> dict[str, Any]:
        """``{"channel", "signal", "points": [{"kp", "ki", "kd", "peak_acc", "peak_force_n"}],
        "n_evaluations", ...}``."""
        return {
            "channel": self.channel,
            "signal": self.signal,
            "points": [
                {**_gains_dict(g), "peak_acc": float(a), "peak_force_n": float(f)}
                for g, a, f in zip(self.gains, self.acceleration, self.force, strict=True)
            ],
            "n_evaluations": self.n_evaluations,
            "n_generations": self.n_generations,
            "n_penalised": self.n_penalised,
            "population_size": self.population_size,
            "seed": self.seed,
            "held": _held_dict(self.held),
            "settings": _settings_dict(self.settings),
            "preset": self.preset,
            "track_preset": self.track_preset,
            "version": self.version,
        }


# --------------------------------------------------------------------------------------------
# objectives


@dataclass(frozen=True, eq=False)
class ComfortForceObjectives:
    """Peak comfort acceleration and peak actuator force of one channel's gains; picklable.

    Parameters
    ----------
    problem : TuningProblem
        Plant, wheel inputs, channel, held gains, actuator model and penalty.

    Notes
    -----
    ``__call__(x)`` returns ``(max_k |a_k|, max_k max(|F_front,k|, |F_rear,k|))`` on the
    reduced sampled closed loop, ``a`` being ``carbody.acc_z`` for ``u1`` and
    ``carbody.acc_pitch`` for ``u2`` [m/s^2 or rad/s^2, N]. An unstable closed loop (spectral
    radius above :data:`rrvctl.stability.UNSTABLE_RADIUS`), a diverging response or a
    non-finite value gets ``problem.penalty`` on both objectives.
    """

    problem: TuningProblem

    def __post_init__(self) -> None:
        if not isinstance(self.problem, TuningProblem):
            raise ParameterError(f"`problem` must be a TuningProblem; got {self.problem!r}")

    @property
    def signal(self) -> str:
        """The comfort signal of the channel."""
        return COMFORT_SIGNALS[self.problem.channel]

    def of(self, gains: PIDGains) -> tuple[float, float]:
        """``(peak |acceleration|, peak |actuator force|)`` of ``gains``."""
        penalty = self.problem.penalty
        if self.problem.spectral_radius(gains) > UNSTABLE_RADIUS:
            return penalty, penalty
        out, status = self.problem.response(gains)
        if status != 0:
            return penalty, penalty
        acc = float(np.max(np.abs(out[_ROWS[self.signal]])))
        force = float(
            max(
                np.max(np.abs(out[_ROWS["actuator.front"]])),
                np.max(np.abs(out[_ROWS["actuator.rear"]])),
            )
        )
        if not (np.isfinite(acc) and np.isfinite(force)):
            return penalty, penalty
        return acc, force

    def __call__(self, x: NDArray[np.float64]) -> tuple[float, float]:
        return self.of(self.problem.gains(x))


# --------------------------------------------------------------------------------------------
# studies


def crossover_study(
    params: Parameters,
    *,
    channel: str = "u1",
    fractions: Iterable[float] = DEFAULT_FRACTIONS,
    seeds: Iterable[int] = (0, 1, 2),
    settings: TuneSettings | None = None,
    excitation: Excitation | None = None,
    fixed: PIDGains | None = None,
    workers: int = 1,
    map: Callable | None = None,
    executor: Executor | str | None = None,
    scheduler: Any = None,
    progress: bool = False,
) -> CrossoverStudy:
    """Best cost of one channel against the crossover fraction, over several seeds (Fig. 10).

    Parameters
    ----------
    params : Parameters
    channel : {"u1", "u2"}
    fractions : iterable of float
        Crossover fractions in [0, 1], distinct (default: Fig. 10's 0, 0.2, ..., 1).
    seeds : iterable of int
        Distinct non-negative seeds; each fraction is run with each seed. The run for seed
        ``s`` at fraction ``f`` is the one of ``tune(params, channels=[channel], seed=s,
        fixed=..., check=False)`` with ``settings.crossover_fractions[channel] = f``.
    settings : TuneSettings, optional
        Everything but the crossover fraction of ``channel`` (default ``TuneSettings()``, the
        paper's Table 1).
    excitation : Excitation, optional
        Default: the paper's surface irregularity.
    fixed : PIDGains, optional
        Gains of the other channel, held during every search. Default: for ``u2`` with
        ``settings.sequential``, the ``u1`` gains of one GA run at
        ``settings.crossover_fractions["u1"]`` (the paper's 0.8 by default) with the first seed,
        i.e. ``tune(params, channels=["u1"], seed=seeds[0]).channels["u1"].gains``; for ``u1``
        (or ``sequential=False``) the other channel passive.
    workers : int
        Processes evaluating each generation (1: serial); the result does not depend on it.
    map : callable, optional
        A map-like used instead of ``workers`` (then ``workers`` must stay 1).
    executor : Executor or {"serial", "processes", "dask"}, optional
        Where the evaluations run (:func:`rrvctl.executors.resolve_executor`).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address ``"tcp://host:port"`` (or client).
    progress : bool
        Progress bar of each GA run.

    Returns
    -------
    CrossoverStudy
    """
    channel = _check_channel(channel)
    fraction_list = _check_fractions(fractions)
    seed_list = _check_seeds(seeds)
    settings = _check_settings(settings)
    fixed = _check_fixed(fixed)
    with _executor(workers, map, executor, scheduler) as parallel:
        setup = _Setup.build(params, settings, excitation, parallel, progress)
        held = setup.held_gains(channel, fixed, seed_list[0])
        flat = setup.runs(
            setup.problem(channel, held), [(f, s) for f in fraction_list for s in seed_list]
        )
    n_s = len(seed_list)
    runs = tuple(tuple(flat[i * n_s : (i + 1) * n_s]) for i in range(len(fraction_list)))
    return CrossoverStudy(
        channel=channel,
        fractions=fraction_list,
        seeds=seed_list,
        runs=runs,
        held=held,
        settings=settings,
        preset=params.name,
        track_preset=track_preset(params),
    )


def seed_study(
    params: Parameters,
    *,
    seeds: Iterable[int] = range(5),
    settings: TuneSettings | None = None,
    excitation: Excitation | None = None,
    workers: int = 1,
    map: Callable | None = None,
    executor: Executor | str | None = None,
    scheduler: Any = None,
    progress: bool = False,
) -> SeedStudy:
    """The whole tuning (``u1`` then ``u2``) with several seeds: spread of the best costs.

    Parameters
    ----------
    params : Parameters
    seeds : iterable of int
        Distinct non-negative seeds. The runs of seed ``s`` are those of
        ``tune(params, settings=settings, seed=s, check=False)``.
    settings : TuneSettings, optional
        Default ``TuneSettings()`` (the paper's Table 1).
    excitation : Excitation, optional
        Default: the paper's surface irregularity.
    workers, map, executor, scheduler
        Where the evaluations run, as in :func:`crossover_study`.
    progress : bool
        Progress bar of each GA run.

    Returns
    -------
    SeedStudy

    Notes
    -----
    The paper reports one MATLAB run, whose random stream cannot be reproduced: compare its
    cost and gains with the distribution here. The full linear and nonlinear checks of
    :func:`~rrvctl.tuning.tune.tune` are not run; run ``tune`` with a chosen seed for them.
    """
    seed_list = _check_seeds(seeds)
    settings = _check_settings(settings)
    fractions = settings.crossover_fractions
    with _executor(workers, map, executor, scheduler) as parallel:
        setup = _Setup.build(params, settings, excitation, parallel, progress)
        u1 = setup.runs(setup.problem("u1", None), [(fractions["u1"], s) for s in seed_list])
        if settings.sequential:  # u2 with each seed's u1 gains held: one problem per seed
            u2 = [
                setup.runs(setup.problem("u2", run.gains), [(fractions["u2"], seed)])[0]
                for run, seed in zip(u1, seed_list, strict=True)
            ]
        else:
            u2 = setup.runs(setup.problem("u2", None), [(fractions["u2"], s) for s in seed_list])
    return SeedStudy(
        seeds=seed_list,
        channels={"u1": tuple(u1), "u2": tuple(u2)},
        settings=settings,
        preset=params.name,
        track_preset=track_preset(params),
    )


def pareto_front(
    params: Parameters,
    *,
    channel: str = "u1",
    population_size: int = 40,
    generations: int = 30,
    seed: int = 0,
    settings: TuneSettings | None = None,
    excitation: Excitation | None = None,
    fixed: PIDGains | None = None,
    workers: int = 1,
    map: Callable | None = None,
    executor: Executor | str | None = None,
    scheduler: Any = None,
    progress: bool = False,
) -> ParetoFront:
    """Pareto front of peak car-body acceleration against peak actuator force (NSGA-II).

    Parameters
    ----------
    params : Parameters
    channel : {"u1", "u2"}
        ``u1``: comfort is peak ``|carbody.acc_z|`` [m/s^2]; ``u2``: peak
        ``|carbody.acc_pitch|`` [rad/s^2]. Effort is the peak of both actuator forces [N].
    population_size : int
        NSGA-II population, a multiple of 4.
    generations : int
    seed : int
        Seed of the NSGA-II run (and of the ``u1`` GA run for the held gains, see ``fixed``).
    settings : TuneSettings, optional
        Plant, bounds (the search is over ``settings.bounds()``, ``log10`` gains by default),
        actuator model and penalty (``settings.ga.penalty``). Default ``TuneSettings()``.
    excitation : Excitation, optional
        Default: the paper's surface irregularity.
    fixed : PIDGains, optional
        Gains of the other channel held during the search. Default: for ``u2`` with
        ``settings.sequential``, the ``u1`` gains of ``tune(params, channels=["u1"],
        seed=seed)`` (the paper's single-objective GA); otherwise the other channel passive.
    workers, map, executor, scheduler
        Where the evaluations run, as in :func:`crossover_study`.
    progress : bool
        Progress bars.

    Returns
    -------
    ParetoFront
        The non-dominated points of the final population, sorted by increasing force (so
        non-increasing acceleration). Penalised points (unstable gains) are left out; the front
        is empty if no stable candidate was found.

    Notes
    -----
    Objectives: :class:`ComfortForceObjectives`. NSGA-II: :func:`rrvctl.tuning.ga.run_nsga2`
    with its default operators.
    """
    channel = _check_channel(channel)
    seed = _check_seed(seed)
    for name, value, low in (
        ("population_size", population_size, 4),
        ("generations", generations, 1),
    ):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < low:
            raise ParameterError(f"`{name}` must be an integer >= {low}; got {value!r}")
    if population_size % 4:
        raise ParameterError(
            f"`population_size` must be a multiple of 4 (NSGA-II's selTournamentDCD); got "
            f"{population_size}"
        )
    settings = _check_settings(settings)
    fixed = _check_fixed(fixed)
    lower, upper = settings.bounds()
    with _executor(workers, map, executor, scheduler) as parallel:
        setup = _Setup.build(params, settings, excitation, parallel, progress)
        held = setup.held_gains(channel, fixed, seed)
        objectives = ComfortForceObjectives(setup.problem(channel, held))
        with threadpool_limits(1), parallel.bind(objectives) as (costs, mapper):
            result = run_nsga2(
                costs,
                lower,
                upper,
                population_size=population_size,
                generations=generations,
                seed=seed,
                map=mapper,
                penalty=settings.ga.penalty,
                progress=progress,
            )
    acc, force = result.objectives[:, 0], result.objectives[:, 1]
    keep = (acc < settings.ga.penalty) & (force < settings.ga.penalty)
    x, acc, force = result.x[keep], acc[keep], force[keep]
    order = np.lexsort((acc, force))  # by force, ties by acceleration
    x, acc, force = x[order], acc[order], force[order]
    return ParetoFront(
        channel=channel,
        signal=objectives.signal,
        x=_frozen(x.reshape(-1, lower.size)),
        gains=tuple(objectives.problem.gains(row) for row in x),
        acceleration=_frozen(acc),
        force=_frozen(force),
        n_evaluations=result.n_evaluations,
        n_generations=result.n_generations,
        n_penalised=result.n_penalised,
        population_size=result.population_size,
        seed=result.seed,
        held=held,
        settings=settings,
        preset=params.name,
        track_preset=track_preset(params),
    )
