"""GA tuning of the PID active suspension, as in the paper, with the checks it lacks.

:func:`tune` runs the paper's GA (Table 1) for ``u1`` (bounce) then ``u2`` (pitch, with the
tuned ``u1`` in the loop: the paper tunes the actuators one after the other) on the reduced
linear closed loop, then evaluates the best gains on the full linear model and on the nonlinear
simulator, passive against active, and reports both.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from .._provenance import content_hash, parameters_hash, track_preset
from ..controllers import PID, PIDGains, PIDSuspension
from ..exceptions import ParameterError
from ..excitation import Excitation, surface_irregularity
from ..executors import Executor, resolve_executor
from ..metrics import percent_reduction, settling_time
from ..model import build_model
from ..model.coupled import CoupledModel
from ..parameters import Parameters
from ..stability import Stability, classify_stability
from .ga import GASettings, run_ga
from .problem import CHANNELS, ReducedPlant, TuningProblem, lag_actuator, reduced_plant
from .result import ChannelResult, _channel_seeds, _check_gain_bounds, finite_json, run_header

_log = logging.getLogger(__name__)

__all__ = [
    "FORMULATIONS",
    "PAPER_CROSSOVER_FRACTIONS",
    "SETTLING_BANDS",
    "ChannelResult",
    "PassiveActive",
    "TuneResult",
    "TuneSettings",
    "build_problem",
    "check_gains_provenance",
    "evaluate_controller",
    "tune",
]

FORMULATIONS = ("paper", "engineering")
"""The tuning formulations: the paper's, and the engineering one
(:mod:`rrvctl.tuning.engineering`)."""

PAPER_CROSSOVER_FRACTIONS = {"u1": 0.8, "u2": 0.4}
"""Table 1 of the paper: crossover fraction of each actuator's GA."""

SETTLING_BANDS = {"carbody.acc_z": 0.02, "carbody.acc_pitch": 0.002}
"""The paper's absolute settling bands [m/s^2, rad/s^2] (Section 6.2)."""

ACC_SIGNALS = ("carbody.acc_z", "carbody.acc_pitch")


@dataclass(frozen=True)
class TuneSettings:
    """What the tuning runs on and how.

    Parameters
    ----------
    speed : float
        Vehicle speed [m/s] (the paper: 27 km/h = 7.5 m/s).
    duration : float
        Simulated time of each evaluation [s].
    sample_time : float
        Controller sample time [s]; the reduced plant is sampled at it and the nonlinear check
        runs the same digital controller.
    f_max : float
        Modes kept in the reduced plant [Hz].
    lower, upper : tuple of float
        Bounds of (Kp, Ki, Kd) [N/m, N/(m s), N s/m for u1; per rad for u2].
    log_space : bool
        Search ``log10`` of the gains (they span 1e3-1e8).
    integral : {"absolute", "signed"}
        ``int |e| dt`` (default) or the printed ``int e dt``.
    derivative_time_constant : float
        PID derivative filter [s].
    actuator_time_constant : float, optional
        First-order actuator lag [s]; None (the paper) for an ideal force.
    force_limit : float, optional
        Actuator saturation [N]; None (the paper) for none.
    ga : GASettings
        Population, generations ... (the paper's Table 1 by default); the crossover fraction
        is taken per channel from ``crossover_fractions``.
    crossover_fractions : dict
        ``{"u1": 0.8, "u2": 0.4}`` (Table 1).
    sequential : bool
        Tune ``u2`` with the tuned ``u1`` in the loop (default) or with ``u1`` passive.
    """

    speed: float = 7.5
    duration: float = 3.0
    sample_time: float = 1e-3
    f_max: float = 100.0
    lower: tuple[float, float, float] = (1e4, 1e4, 1e3)
    upper: tuple[float, float, float] = (1e8, 1e8, 1e6)
    log_space: bool = True
    integral: str = "absolute"
    derivative_time_constant: float = 1e-3
    actuator_time_constant: float | None = None
    force_limit: float | None = None
    ga: GASettings = field(default_factory=lambda: GASettings(mutation="adaptive_feasible"))
    crossover_fractions: dict[str, float] = field(
        default_factory=lambda: dict(PAPER_CROSSOVER_FRACTIONS)
    )
    sequential: bool = True

    def __post_init__(self) -> None:
        for name in ("speed", "duration", "sample_time", "f_max", "derivative_time_constant"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise ParameterError(f"`{name}` must be > 0; got {value!r}")
        _check_gain_bounds(self.lower, self.upper)
        if set(self.crossover_fractions) != set(CHANNELS):
            raise ParameterError("`crossover_fractions` needs exactly the keys u1 and u2")

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Search-space bounds (log10 when ``log_space``)."""
        low, high = np.asarray(self.lower, float), np.asarray(self.upper, float)
        return (np.log10(low), np.log10(high)) if self.log_space else (low, high)


@dataclass(frozen=True)
class PassiveActive:
    """Passive and active runs of one model (linear or nonlinear) and their comparison."""

    passive: Any
    active: Any

    def peaks(self) -> dict[str, dict[str, float]]:
        """Peak |car-body acceleration| of each run."""
        return {
            run: {name: getattr(self, run).peak[name] for name in ACC_SIGNALS}
            for run in ("passive", "active")
        }

    def reduction_pct(self) -> dict[str, float]:
        """Percent reduction of the peak accelerations, active against passive."""
        return {
            name: percent_reduction(self.passive.peak[name], self.active.peak[name])
            for name in ACC_SIGNALS
        }

    def settling_time_s(self) -> dict[str, dict[str, float]]:
        """Last exit from the paper's absolute bands, measured from the start of the run."""
        return {
            run: {
                name: settling_time(getattr(self, run).time, getattr(self, run)[name], band)
                for name, band in SETTLING_BANDS.items()
            }
            for run in ("passive", "active")
        }

    def as_dict(self) -> dict[str, Any]:
        """Peaks, reductions, settling times, actuator force peaks."""
        return {
            "peak": self.peaks(),
            "reduction_pct": self.reduction_pct(),
            "settling_time_s": self.settling_time_s(),
            "actuator_peak_n": {
                "front": self.active.peak["actuator.front"],
                "rear": self.active.peak["actuator.rear"],
            },
            "contact_loss_s": self.active.contact_loss_s
            if self.active.provenance.get("contact") == "nonlinear"
            else None,
        }


def evaluate_controller(
    model: CoupledModel,
    controller: PIDSuspension,
    *,
    excitation: Excitation,
    speed: float,
    duration: float,
) -> dict[str, PassiveActive]:
    """Passive and active runs on the linear and the nonlinear contact, side by side.

    The paper's formulation: the active runs have its ideal actuator (``actuator="ideal"`` of
    :func:`rrvctl.simulate.simulate`: an ideal force, or the controller's own first-order lag,
    without computation delay or bump stops).
    """
    from ..simulate import simulate

    out = {}
    for law in ("linear", "nonlinear"):
        common = {"speed": speed, "duration": duration, "contact": law, "raise_on_failure": False}
        passive = simulate(model, excitation, dt=None, **common)
        active = simulate(model, excitation, controller=controller, actuator="ideal", **common)
        out[law] = PassiveActive(passive, active)
    return out


@dataclass(frozen=True)
class TuneResult:
    """Everything :func:`tune` found.

    Attributes
    ----------
    channels : dict of str to ChannelResult
        The GA run and the best gains of each tuned channel.
    controller : PIDSuspension
        The tuned controller (a channel not tuned keeps its ``fixed`` gains or stays passive).
    closed_loop_max_pole_real : float
        Largest real part of the continuous closed-loop poles on the full linear model [1/s],
        round-off included (``stability.figure``).
    closed_loop_poles : tuple of complex
        Those in the upper half plane among the 40 poles of lowest ``|lambda|`` [rad/s].
    stability : Stability
        The continuous closed loop on the full linear model classified by
        :func:`rrvctl.stability.classify_stability`: ``"marginal"`` when only the rail's
        undamped modes sit on the imaginary axis, with those modes named.
    evaluation : dict of str to PassiveActive
        ``{"linear": ..., "nonlinear": ...}``: passive against active on the full models;
        empty when :func:`tune` ran with ``check=False``.
    settings : TuneSettings
    seed : int
    preset : str
    track_preset : str or None
        Name of the track preset of the parameters (None for a set built in code).
    parameters_sha256 : str
        Content hash of the tuned parameters (:func:`check_gains_provenance` compares it).
    report : dict, optional
        :func:`rrvctl.tuning.engineering.loop_report` of the tuned PID in the sampled loop it
        was tuned for (the paper's actuator: ideal unless a lag was set), judged against the
        preset's real actuator limits and the engineering settings' random track and speeds.
    controller_ss : dict, optional
        Per channel, the discrete controller (``A, B, C, D, dt``, inputs, outputs).
    """

    channels: dict[str, ChannelResult]
    controller: PIDSuspension
    closed_loop_max_pole_real: float
    closed_loop_poles: tuple[complex, ...]
    evaluation: dict[str, PassiveActive]
    settings: TuneSettings
    seed: int
    preset: str
    stability: Stability | None = None
    track_preset: str | None = None
    parameters_sha256: str = ""
    report: dict[str, Any] | None = None
    controller_ss: dict[str, dict[str, Any]] | None = None

    def as_dict(self) -> dict[str, Any]:
        """The JSON of ``rrvctl tune`` (keys are part of the interface).

        Without the check on the full models (``tune(..., check=False)``) the keys of the check,
        ``reduction_pct``, ``settling_time_s``, ``linear_check`` and ``nonlinear_check``, are
        there with the value None.
        """
        linear = self.evaluation.get("linear")
        nonlinear = self.evaluation.get("nonlinear")
        channels = {name: result.as_dict() for name, result in self.channels.items()}
        for name, entry in channels.items():
            entry["controller_ss"] = (self.controller_ss or {}).get(name)
        report = finite_json(dict(self.report or {}))
        return {
            **run_header("paper", self),
            "bounds": {
                "lower": list(self.settings.lower),
                "upper": list(self.settings.upper),
                "log_space": self.settings.log_space,
            },
            "penalised": {name: r.ga.n_penalised for name, r in self.channels.items()},
            "margins": report.pop("margins", None),
            **report,
            "channels": channels,
            "closed_loop_max_pole_real": self.closed_loop_max_pole_real,
            "stability": None if self.stability is None else self.stability.as_dict(),
            "closed_loop_poles": [
                {
                    "real": p.real,
                    "imag": p.imag,
                    "freq_hz": abs(p) / (2 * np.pi),
                    "damping_ratio": -p.real / abs(p) if abs(p) > 0 else 1.0,
                }
                for p in self.closed_loop_poles
            ],
            "reduction_pct": None if linear is None else linear.reduction_pct(),
            "settling_time_s": None if linear is None else linear.settling_time_s(),
            "linear_check": None if linear is None else linear.as_dict(),
            "nonlinear_check": None if nonlinear is None else nonlinear.as_dict(),
            "settings": {
                "speed_m_per_s": self.settings.speed,
                "duration_s": self.settings.duration,
                "sample_time_s": self.settings.sample_time,
                "f_max_hz": self.settings.f_max,
                "lower": list(self.settings.lower),
                "upper": list(self.settings.upper),
                "log_space": self.settings.log_space,
                "integral": self.settings.integral,
                "population_size": self.settings.ga.population_size,
                "generations": self.settings.ga.generations,
                "crossover_fractions": self.settings.crossover_fractions,
                "selection": self.settings.ga.selection,
                "crossover": self.settings.ga.crossover,
                "mutation": self.settings.ga.mutation,
                "sequential": self.settings.sequential,
            },
        }


def build_problem(
    plant, eta: np.ndarray, channel: str, held: PIDGains | None, settings: TuneSettings
) -> TuningProblem:
    """The tuning problem of ``channel`` with ``held`` gains on the other one, per ``settings``."""
    return TuningProblem(
        plant=plant,
        eta=eta,
        channel=channel,
        fixed=held,
        log_space=settings.log_space,
        integral=settings.integral,
        derivative_time_constant=settings.derivative_time_constant,
        actuator_time_constant=settings.actuator_time_constant,
        force_limit=settings.force_limit,
        penalty=settings.ga.penalty,
    )


def _wheel_midpoints(model, excitation, speed, dt, duration) -> np.ndarray:
    n = round(duration / dt)
    times = (np.arange(n) + 0.5) * dt
    return np.ascontiguousarray(
        excitation.wheel_inputs(times, speed, model.params.vehicle.wheel_positions)
    )


def _plant_and_inputs(
    model: CoupledModel, excitation: Excitation, settings: TuneSettings
) -> tuple[ReducedPlant, np.ndarray]:
    """The GA's reduced sampled plant (with the lag actuator) and its wheel inputs.

    Returns
    -------
    plant : ReducedPlant
        :func:`~rrvctl.tuning.problem.reduced_plant` at ``settings.sample_time`` and
        ``settings.f_max``, with the first-order actuator lag of ``settings``.
    eta : ndarray, shape (4, n)
        Wheel-rail irregularity [m] at the midpoints of the ``n`` sampling intervals of
        ``settings.duration``, at ``settings.speed``.
    """
    plant = reduced_plant(
        model,
        dt=settings.sample_time,
        f_max=settings.f_max,
        actuator=lag_actuator(settings.actuator_time_constant, settings.sample_time),
    )
    eta = _wheel_midpoints(
        model, excitation, settings.speed, settings.sample_time, settings.duration
    )
    return plant, eta


def tune(
    params: Parameters,
    *,
    channels: Sequence[str] = CHANNELS,
    settings: TuneSettings | None = None,
    excitation: Excitation | None = None,
    seed: int = 0,
    workers: int = 1,
    map: Callable | None = None,
    executor: Executor | str | None = None,
    scheduler: Any = None,
    checkpoint: str | Path | None = None,
    resume: bool = False,
    progress: bool = False,
    fixed: dict[str, PIDGains] | None = None,
    check: bool = True,
    formulation: str = "paper",
    engineering: Any = None,
) -> Any:
    """Tune the PID active suspension with the GA, in the paper's or the engineering formulation.

    Parameters
    ----------
    params : Parameters
    channels : sequence of {"u1", "u2"}
        Channels to tune; a channel not tuned uses ``fixed[channel]`` or stays passive.
    settings : TuneSettings, optional
    excitation : Excitation, optional
        Default: the paper's surface irregularity (:func:`rrvctl.excitation.surface_irregularity`).
    seed : int
        Seeds both GA runs (through ``numpy.random.SeedSequence``).
    workers : int
        Processes evaluating each generation (1: serial). Results do not depend on it.
    map : callable, optional
        Any map-like (a pool's) used instead of ``workers``.
    executor : Executor or {"serial", "processes", "dask"}, optional
        Where the evaluations run (:func:`rrvctl.executors.resolve_executor`); the problem
        is shipped to the workers once per channel.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address ``"tcp://host:port"`` (or client): evaluate on that cluster.
    checkpoint : path, optional
        Base name of the per-channel checkpoint files (``<name>.u1.json`` ...). Each records
        what its run is made for (formulation, preset, parameters hash, channel, settings,
        excitation, the gains held on the other channel) next to the GA's settings, seed and
        bounds.
    resume : bool
        Continue from the checkpoints: the first tuned channel's must exist (a later one's may
        be missing: the interrupted run had not reached it), and each is refused when made for
        another run.
    progress : bool
        Progress bars.
    fixed : dict, optional
        Gains of channels that are not tuned.
    check : bool
        Evaluate the result on the full linear and nonlinear models (default).
    formulation : {"paper", "engineering"}
        ``"paper"`` (the default of this function, whereas ``rrvctl tune`` defaults to
        ``--formulation engineering``: here ``settings``, ``excitation`` and ``check`` are the
        paper formulation's, and a call that passes them keeps meaning what it meant; pass
        ``formulation="engineering"`` for the design the command line makes): the
        paper's cost and ideal plant, :class:`TuneSettings`. ``"engineering"``:
        :func:`rrvctl.tuning.engineering.tune_engineering` (``settings``, ``excitation`` and
        ``check`` do not apply; ``checkpoint`` and ``resume`` work as for the paper's, the
        checkpoints recording the formulation, so one of the other formulation is refused).
    engineering : EngineeringSettings, optional
        The engineering formulation's settings; for the paper's, the random track, speeds and
        geometry of the report of the tuned loop (``TuneResult.report``). Its ``structure``
        ``"lqg"`` tunes the LQG's weights instead (:func:`rrvctl.tuning.lqg.tune_lqg`).

    Returns
    -------
    TuneResult, EngineeringResult or LQGResult
    """
    from .engineering import EngineeringSettings, loop_report, tune_engineering

    if formulation not in FORMULATIONS:
        raise ParameterError(
            f"`formulation` must be one of {', '.join(FORMULATIONS)}; got {formulation!r}"
        )
    if engineering is not None and not isinstance(engineering, EngineeringSettings):
        raise ParameterError(f"`engineering` must be EngineeringSettings; got {engineering!r}")
    if formulation == "engineering" and engineering is not None and engineering.structure == "lqg":
        from .lqg import tune_lqg

        if set(channels) != {"u1", "u2"}:
            raise ParameterError(
                "`structure` 'lqg' designs both channels in one controller: `channels` must be "
                f"u1 and u2; got {list(channels)}"
            )
        return tune_lqg(
            params, settings=engineering, seed=seed, workers=workers, map=map,
            executor=executor, scheduler=scheduler, progress=progress, checkpoint=checkpoint,
            resume=resume,
        )  # fmt: skip
    if formulation == "engineering":
        return tune_engineering(
            params, settings=engineering, channels=channels, seed=seed, workers=workers,
            map=map, executor=executor, scheduler=scheduler, progress=progress, fixed=fixed,
            checkpoint=checkpoint, resume=resume,
        )  # fmt: skip
    settings = settings or TuneSettings()
    excitation = excitation or surface_irregularity()
    if resume and checkpoint is None:
        raise ParameterError("`resume=True` needs a `checkpoint` base name to resume from")
    unknown = [c for c in channels if c not in CHANNELS]
    if unknown or not channels:
        raise ParameterError(f"`channels` must be among u1, u2; got {list(channels)}")
    model = build_model(params)
    plant, eta = _plant_and_inputs(model, excitation, settings)
    lower, upper = settings.bounds()
    seeds = _channel_seeds(seed)
    made_for = {
        "formulation": "paper",
        "preset": params.name,
        "parameters_sha256": parameters_hash(params),
        "settings_sha256": content_hash(settings),
        "excitation_sha256": content_hash(excitation),
    }
    first = next(c for c in CHANNELS if c in channels)
    found: dict[str, PIDGains] = dict(fixed or {})
    results: dict[str, ChannelResult] = {}
    pool = resolve_executor(executor, workers=workers, scheduler=scheduler, map=map)
    with pool, threadpool_limits(1):  # small matrices: no BLAS threads
        for channel in CHANNELS:
            if channel not in channels:
                continue
            other = "u2" if channel == "u1" else "u1"
            held = found.get(other) if (settings.sequential or other in (fixed or {})) else None
            problem = build_problem(plant, eta, channel, held, settings)
            fraction = settings.crossover_fractions[channel]
            ga_settings = replace(settings.ga, crossover_fraction=fraction)
            path = None if checkpoint is None else Path(f"{checkpoint}.{channel}.json")
            _log.info(
                "tune: channel %s, population %d, at most %d generations",
                channel,
                ga_settings.population_size,
                ga_settings.generations,
            )
            with pool.bind(problem) as (cost, mapper):  # the problem shipped once
                ga = run_ga(
                    cost,
                    lower,
                    upper,
                    ga_settings,
                    seed=seeds[channel],
                    map=mapper,
                    checkpoint=path,
                    resume=resume and (channel == first or path.exists()),
                    progress=progress,
                    context={
                        **made_for,
                        "channel": channel,
                        "held_gains": None if held is None else [held.kp, held.ki, held.kd],
                    },
                )
            gains = problem.gains(ga.x)
            found[channel] = gains
            results[channel] = ChannelResult(gains=gains, cost=float(ga.cost), ga=ga)
    tau = settings.derivative_time_constant
    zero = PIDGains(0.0, 0.0, 0.0)
    controller = PIDSuspension(
        bounce=PID(found.get("u1", zero), derivative_time_constant=tau),
        pitch=PID(found.get("u2", zero), derivative_time_constant=tau),
        sample_time=settings.sample_time,
        actuator_time_constant=settings.actuator_time_constant,
        force_limit=settings.force_limit,
    )
    poles = _closed_loop_poles(model, controller)
    stability = _closed_loop_stability(model, controller)
    report, controller_ss = _paper_report(model, controller, settings, engineering, loop_report)
    evaluation = (
        evaluate_controller(
            model,
            controller,
            excitation=excitation,
            speed=settings.speed,
            duration=settings.duration,
        )
        if check
        else {}
    )
    return TuneResult(
        channels=results,
        controller=controller,
        closed_loop_max_pole_real=stability.figure,
        closed_loop_poles=tuple(
            complex(p) for p in poles[np.argsort(np.abs(poles))][:40] if p.imag >= 0
        ),
        evaluation=evaluation,
        settings=settings,
        seed=seed,
        preset=params.name,
        track_preset=track_preset(params),
        stability=stability,
        parameters_sha256=made_for["parameters_sha256"],
        report=report,
        controller_ss=controller_ss,
    )


def _paper_report(model, controller, settings, engineering, loop_report):
    """The paper's tuned PID in its own sampled loop, judged as a design (see TuneResult)."""
    from ..digital import DiscreteController, discrete_controller, sampled_plant
    from ..sensors import SensorSet
    from .engineering import EngineeringSettings, _channel_ss

    actuator = lag_actuator(settings.actuator_time_constant, settings.sample_time)
    real = model.params.actuator
    base = engineering or EngineeringSettings()
    judged = replace(
        base,
        stroke_limit=base.stroke_limit or real.stroke_limit,
        force_limit=base.force_limit or real.force_limit,
    )
    with threadpool_limits(1):
        # the paper's PID reads the true displacement: no sensors, no anti-aliasing filter
        ideal = SensorSet(antialias_hz=None)
        plant = sampled_plant(model, actuator=actuator, sensors=ideal, f_max=settings.f_max)
        digital = replace(controller, actuator_time_constant=None, sample_time=None)
        report = loop_report(
            plant,
            digital,
            settings=judged,
            wheel_positions=model.params.vehicle.wheel_positions,
        )
    exported = DiscreteController(discrete_controller(digital, plant.dt))
    report["actuator"] = {
        "order": actuator.order,
        "bandwidth_hz": actuator.bandwidth_hz if actuator.order else None,
        "computation_delay_samples": actuator.computation_delay_samples,
    }
    return report, {ch: _channel_ss(exported, ch) for ch in CHANNELS}


def _closed_loop_stability(model: CoupledModel, controller: PIDSuspension) -> Stability:
    """The continuous closed loop on the full linear model, classified, its poles labelled."""
    from ..controllers import closed_loop
    from ..linear import linearize
    from ..modal import label_poles

    plant = linearize(model, outputs=["carbody.z", "carbody.pitch"])
    return classify_stability(label_poles(model, closed_loop(plant, controller)))


def check_gains_provenance(
    payload: Any, params: Parameters, *, source: str = "gains", force: bool = False
) -> str:
    """Refuse gains tuned for other parameters than ``params``.

    Parameters
    ----------
    payload : dict
        A gains file's content: the output of ``rrvctl tune --json`` (:meth:`TuneResult.as_dict`)
        carries ``preset`` and ``parameters_sha256``; hand-written gains (no ``preset``) are the
        user's own and are not checked.
    params : Parameters
        What the gains are about to be applied to.
    source : str
        How to name the gains in the message (e.g. ``"`--gains` file 'g.json'"``).
    force : bool
        Apply them anyway: return the warning instead of raising.

    Returns
    -------
    str
        ``""`` when the gains were tuned for these parameters (or carry no provenance), else
        (with ``force``) a one-line warning.

    Raises
    ------
    ParameterError
        Gains tuned for other parameters, without ``force``. Compared is the content hash of
        the parameters (a renamed copy of a preset matches), or the preset name for files
        written before the hash was recorded.
    """
    if not isinstance(payload, dict) or "preset" not in payload:
        return ""
    preset, saved = payload.get("preset"), payload.get("parameters_sha256")
    now = parameters_hash(params)
    if saved:
        if saved == now:
            return ""
        track = payload.get("track_preset")  # files written before it was recorded have none

        def named(vehicle: Any, track_name: Any) -> str:
            return f"{vehicle!r}" + (f" on track {track_name!r}" if track else "")

        what = (
            f"tuned for the parameters of preset {named(preset, track)} (sha256 "
            f"{str(saved)[:12]}...), not these of {named(params.name, params.track_name)} "
            f"(sha256 {now[:12]}...)"
        )
    elif preset == params.name:
        return ""
    else:
        what = f"tuned for preset {preset!r}, not {params.name!r}"
    if not force:
        raise ParameterError(f"{source} was {what}; pass --force to apply them anyway")
    return f"{source} was {what}; applied anyway (--force)"


def _closed_loop_poles(model: CoupledModel, controller: PIDSuspension) -> np.ndarray:
    """Continuous closed-loop poles on the full linear model [1/s]."""
    from ..controllers import closed_loop
    from ..linear import linearize

    plant = linearize(model, outputs=["carbody.z", "carbody.pitch"])
    return np.linalg.eigvals(closed_loop(plant, controller).A)
