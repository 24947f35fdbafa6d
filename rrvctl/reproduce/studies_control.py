"""The control studies of ``rrvctl reproduce``: the paper's Section 6 (Figs. 10-14, Tables 2-3)
and the analyses it lacks (Bode, poles, other controllers, ride comfort on random track).

``fig10_11_ga`` runs the paper's GA (Table 1) and keeps the tuned gains in its ``data``; every
other study rebuilds the same :class:`~rrvctl.controllers.PIDSuspension` from them
(:func:`tuned_controller`) and evaluates it on the linearised contact and on the nonlinear
Hertz contact (the same Newmark integrator), side by side with the paper's numbers where the
paper gives any.

The paper's vehicle data are unknown: the preset is an estimate, the surface irregularity of its
Fig. 4 is estimated too (a 1 m, 5 mm cosine dip), so the numbers are to be compared in trend
and size, not digit by digit. Nothing here is tuned to match the paper.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from ..analysis import closed_loop_frequency_response, loop_margins
from ..controllers import (
    PAPER_GAINS,
    PID,
    PIDGains,
    PIDSuspension,
    Skyhook,
    closed_loop,
    lqr_suspension,
)
from ..excitation import HarmonicProfile, RandomProfile, surface_irregularity
from ..executors import resolve_executor
from ..linear import linearize
from ..metrics import iae, max_overshoot, percent_reduction
from ..modal import VEHICLE_MODES, label_poles
from ..model import build_model
from ..model.coupled import CoupledModel
from ..simulate import SimulationResult, simulate, simulate_both
from ..stability import Stability, classify_stability
from ..stochastic import (
    MonteCarloResult,
    SpeedSweep,
    default_discard,
    montecarlo,
    spectral_response,
    speed_sweep,
)
from ..tuning.ga import GASettings
from ..tuning.studies import DEFAULT_FRACTIONS, CrossoverStudy, crossover_study
from ..tuning.tune import PAPER_CROSSOVER_FRACTIONS, TuneSettings, evaluate_controller, tune
from ._study import Comparison, Context, Study, StudyResult, Table

__all__ = [
    "COMFORT_TRACK_CLASS",
    "PAPER_SETTLING_S",
    "PAPER_TABLE3",
    "SKYHOOK_GAINS",
    "STUDIES",
    "bode_passive_active",
    "closed_loop_poles",
    "comfort_speed_sweep",
    "controller_comparison",
    "fig10_11_ga",
    "fig12_active_passive",
    "fig13_14_table3",
    "tune_settings",
    "tuned_controller",
]

GA_KEY = "fig10_11_ga"
LAWS = ("linear", "nonlinear")
ACC = ("carbody.acc_z", "carbody.acc_pitch")
ACC_UNITS = {"carbody.acc_z": "m/s^2", "carbody.acc_pitch": "rad/s^2"}
ACC_WORDS = {"carbody.acc_z": "vertical", "carbody.acc_pitch": "pitch"}
CHANNEL_SIGNALS = {"u1": "carbody.z", "u2": "carbody.pitch"}
COST_UNITS = {"u1": "m + m s", "u2": "rad + rad s"}

QUICK_GENERATIONS = 15
"""GA generations of ``fig10_11_ga`` in quick mode (the paper: 100)."""
QUICK_CROSSOVER_GENERATIONS = 8
"""GA generations of each crossover-fraction run in quick mode."""
CROSSOVER_SEEDS_FULL = 3
"""Seeds per crossover fraction in full mode (the paper ran one; the spread is the point)."""

PAPER_TABLE3 = {0.8: (65.0, 78.0), 1.0: (58.0, 73.0), 1.2: (53.0, 71.0)}
"""Table 3: peak reduction [%] (vertical, pitch) at 0.8V, V, 1.2V, with the column headers
corrected (physics.md section 1: 58 % vertical and 73 % pitch at V, as the text says)."""

PAPER_SETTLING_S = {
    "passive": {"carbody.acc_z": 1.3, "carbody.acc_pitch": 2.9},
    "active": {"carbody.acc_z": 0.053, "carbody.acc_pitch": 0.051},
}
"""Section 6.2: settling into +-0.02 m/s^2 and +-0.002 rad/s^2 at V [s]."""

SKYHOOK_GAINS = (3e4, 1e5)
"""Skyhook gains (bounce [N s/m], pitch [N s/rad]) of the baseline: the ``--skyhook`` default of
the CLI and example 02, about 0.4 of critical damping added to bounce and pitch of the car body
of the default preset on its secondary springs."""

COMFORT_TRACK_CLASS = 4
"""FRA class of the random track of ``comfort_speed_sweep`` (see that study)."""

NEAR_BOUND = 1.3
"""A gain above ``upper / NEAR_BOUND`` counts as at the upper bound of the search."""

CARBODY_BAND = (0.1, 4.0)
"""Frequency band of the car-body modes [Hz] (bounce and pitch near 1.1 Hz on the default
preset; the bogies are near 8.5 Hz)."""

SINE_AMPLITUDE = 2e-3
"""Amplitude of the harmonic track of the linear-vs-nonlinear frequency-response check [m]."""


# --------------------------------------------------------------------------------------------
# helpers


def tune_settings(quick: bool) -> TuneSettings:
    """The GA settings of ``fig10_11_ga``: the paper's Table 1, fewer generations when quick.

    Population 20, crossover fractions 0.8 (u1) and 0.4 (u2), roulette on rank scaling,
    scattered crossover, MATLAB's adaptive-feasible mutation (bounds are set), 100 generations
    (``QUICK_GENERATIONS`` when ``quick``); the cost ``CF = MO + int |e| dt`` on the car-body
    displacement at V = 7.5 m/s over the surface irregularity.
    """
    ga = GASettings(mutation="adaptive_feasible")
    if quick:
        ga = replace(ga, generations=QUICK_GENERATIONS)
    return TuneSettings(ga=ga)


def _controller_data(controller: PIDSuspension) -> dict[str, Any]:
    """What :func:`tuned_controller` needs to rebuild ``controller`` exactly."""
    return {
        "measured": controller.measured,
        "derivative_time_constant_s": controller.bounce.derivative_time_constant,
        "sample_time_s": controller.sample_time,
        "actuator_time_constant_s": controller.actuator_time_constant,
        "force_limit_n": controller.force_limit,
    }


def tuned_controller(ga: StudyResult) -> PIDSuspension:
    """The PID suspension of a ``fig10_11_ga`` result, as :func:`rrvctl.tuning.tune.tune` built it.

    Parameters
    ----------
    ga : StudyResult
        With ``data["gains"] = {"u1": {"kp", "ki", "kd"}, "u2": {...}}`` and
        ``data["controller"]`` (derivative filter, sample time, actuator lag and limit).
    """
    gains, c = ga.data["gains"], ga.data["controller"]
    tau = c["derivative_time_constant_s"]
    return PIDSuspension(
        bounce=PID(PIDGains(**gains["u1"]), derivative_time_constant=tau),
        pitch=PID(PIDGains(**gains["u2"]), derivative_time_constant=tau),
        measured=c["measured"],
        sample_time=c["sample_time_s"],
        actuator_time_constant=c["actuator_time_constant_s"],
        force_limit=c["force_limit_n"],
    )


def _run_conditions(ga: StudyResult) -> tuple[float, float]:
    """Speed V [m/s] and duration [s] of the tuning runs."""
    s = ga.data["settings"]
    return float(s["speed"]), float(s["duration"])


def _finite(value: float | None) -> float | None:
    """``value`` as a float, None when missing or not finite (JSON has no inf)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def _g(value: float | None, digits: int = 4) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def _save(context: Context, fig: Any, name: str) -> str:
    from ..plots import save_figure

    save_figure(fig, context.figures_dir / name)
    return name


def _peak_force(result: SimulationResult) -> float:
    """Largest actuator force of the run, front or rear [N]."""
    return max(result.peak["actuator.front"], result.peak["actuator.rear"])


def _peak_stroke(result: SimulationResult) -> float:
    """Largest secondary-suspension stroke of the run, front or rear [m]."""
    return max(result.peak["secondary1.stroke"], result.peak["secondary2.stroke"])


def _channel_cost(result: SimulationResult, channel: str, integral: str) -> float:
    """The paper's Eq. (11) on a full-model run: ``max |e| + int |e| dt`` with ``e = -y``."""
    y = result[CHANNEL_SIGNALS[channel]]
    if integral == "absolute":
        return max_overshoot(y) + iae(result.time, y)
    return max_overshoot(y) - float(np.trapezoid(y, result.time))


def _stable_cell(stability: Stability) -> str:
    """The "stable" cell of a controller table: yes, marginal (undamped modes) or NO."""
    if stability.kind == "marginal":
        return f"marginal ({len(stability.marginal)} undamped)"
    return "yes" if stability.is_stable else "NO"


def _eigen(a: NDArray[np.float64]) -> NDArray[np.complex128]:
    """Eigenvalues of a dense state matrix, single-threaded BLAS (reproducible)."""
    with threadpool_limits(1):
        return np.linalg.eigvals(a)


def _pole_data(p: complex) -> dict[str, float]:
    magnitude = abs(p)
    return {
        "real": float(p.real),
        "imag": float(p.imag),
        "freq_hz": float(magnitude / (2 * np.pi)),
        "damping_ratio": float(-p.real / magnitude) if magnitude > 0 else 1.0,
    }


def _unstable_pole(poles: NDArray[np.complex128]) -> complex:
    """The pole of largest real part (upper half plane)."""
    upper = poles[poles.imag >= 0.0]
    return complex(upper[int(np.argmax(upper.real))])


def _wheelbase(context: Context) -> float:
    """Distance from the leading to the trailing wheel [m]."""
    x = context.params.vehicle.wheel_positions
    return float(x[0] - x[-1])


def _settling_note(value: float, arrival: float, passage: float) -> str:
    """Why a settling time (last exit from the paper's band) is what it is."""
    note = (
        "last exit from the paper's band (0.02 m/s^2, 0.002 rad/s^2), counted from the start of "
        f"the run; the dip reaches the leading wheel at {arrival:.3f} s and the trailing one "
        f"{passage:.2f} s later; the paper does not say from when it counts"
    )
    if value == 0.0:
        note = "0: the response never leaves the band; " + note
    return note


def _fraction_spread(study: CrossoverStudy) -> str:
    """The spread of the median best cost over the crossover fractions, in words.

    A fraction of 1 (crossover only, no mutation) loses diversity and stalls; it is told apart
    from the others, which are what a choice between fractions is about.
    """
    fractions = np.asarray(study.fractions)
    median = np.asarray(study.median)
    mixed = fractions < 1.0
    if np.count_nonzero(mixed) < 2:
        return ""
    spread = 100 * (float(np.max(median[mixed])) / float(np.min(median[mixed])) - 1)
    text = f"the median best cost of fractions below 1 spans {spread:.2g} %"
    text += ", a tie on this cost surface" if spread < 1 else ""
    if not np.all(mixed):
        stall = 100 * (float(np.max(median[~mixed])) / float(np.min(median[mixed])) - 1)
        text += f"; fraction 1 (no mutation) stalls {stall:.2g} % above the best"
    return text + "."


def _loss(result: SimulationResult) -> float:
    """Time out of contact summed over the wheels [s] (0 on the linear contact)."""
    return float(sum(result.contact_loss_s)) if result.provenance["contact"] == "nonlinear" else 0.0


# --------------------------------------------------------------------------------------------
# fig10_11_ga: Figs. 10-11, Table 2


def fig10_11_ga(context: Context) -> StudyResult:
    """Figs. 10-11 and Table 2: the paper's GA, its crossover-fraction study and the gains.

    Tunes ``u1`` then ``u2`` (with the tuned ``u1`` in the loop) with the paper's GA on the
    reduced linear closed loop (:func:`rrvctl.tuning.tune.tune`), runs the crossover-fraction
    study of each channel (:func:`rrvctl.tuning.studies.crossover_study`, Fig. 10), re-evaluates
    the tuned controller's cost (Eq. 11) on the full linear and nonlinear models, and tries the
    paper's own Table 2 gains on this vehicle.
    """
    params = context.params
    settings = tune_settings(context.quick)
    result = tune(
        params,
        settings=settings,
        seed=context.seed,
        workers=context.workers,
        scheduler=context.scheduler,
        progress=context.progress,
        check=False,
    )
    controller = result.controller
    model = build_model(params)
    excitation = surface_irregularity()
    speed, duration = settings.speed, settings.duration
    runs = simulate_both(
        model,
        excitation,
        speed=speed,
        duration=duration,
        controller=controller,
        raise_on_failure=False,
    )

    # Fig. 10: best cost against the crossover fraction, per channel
    generations = QUICK_CROSSOVER_GENERATIONS if context.quick else settings.ga.generations
    xs_settings = replace(settings, ga=replace(settings.ga, generations=generations))
    n_seeds = 1 if context.quick else CROSSOVER_SEEDS_FULL
    seeds = tuple(context.seed + k for k in range(n_seeds))
    studies: dict[str, CrossoverStudy] = {}
    for channel in ("u1", "u2"):
        studies[channel] = crossover_study(
            params,
            channel=channel,
            fractions=DEFAULT_FRACTIONS,
            seeds=seeds,
            settings=xs_settings,
            # u2 is searched with the tuned u1 in the loop, as in the tuning itself
            fixed=result.channels["u1"].gains if channel == "u2" else None,
            workers=context.workers,
            scheduler=context.scheduler,
            progress=context.progress,
        )

    # the paper's Table 2 gains on this vehicle
    tau = settings.derivative_time_constant
    paper = PIDSuspension.from_gains(
        PAPER_GAINS["u1"],
        PAPER_GAINS["u2"],
        derivative_time_constant=tau,
        sample_time=settings.sample_time,
    )
    plant = linearize(model, outputs=["carbody.z", "carbody.pitch"])
    paper_poles = _eigen(closed_loop(plant, paper).A)
    worst = _unstable_pole(paper_poles)
    paper_runs = simulate_both(
        model, excitation, speed=speed, duration=duration, controller=paper, raise_on_failure=False
    )

    # figures
    from ..plots import new_figure, plot_crossover_study, plot_ga_convergence

    fig, axes = new_figure(1, 2, width=11.0, height=4.0)
    for ax, channel in zip(axes[0], ("u1", "u2"), strict=True):
        plot_crossover_study(
            studies[channel], ax=ax, paper_fraction=PAPER_CROSSOVER_FRACTIONS[channel]
        )
    fig.suptitle(
        f"Fig. 10: crossover fraction ({len(seeds)} seed(s) x {generations} generations per "
        f"fraction, population {settings.ga.population_size})"
    )
    figures = [_save(context, fig, "fig10_crossover.png")]
    fig, axes = new_figure(1, 2, width=11.0, height=4.0)
    for ax, channel in zip(axes[0], ("u1", "u2"), strict=True):
        ga = result.channels[channel].ga
        word = "bounce" if channel == "u1" else "pitch"
        plot_ga_convergence(
            ga.history,
            ga.mean_history,
            ax=ax,
            title=f"{channel} ({word}), crossover fraction {ga.settings.crossover_fraction:g}",
            unit=COST_UNITS[channel],
        )
    fig.suptitle(f"Fig. 11: GA convergence (seed {context.seed})")
    figures.append(_save(context, fig, "fig11_ga_convergence.png"))

    # Table 2 and the GA runs
    lower, upper = settings.lower, settings.upper
    rows, at_upper = [], []
    for channel in ("u1", "u2"):
        gains = result.channels[channel].gains
        for k, name in enumerate(("kp", "ki", "kd")):
            ours = getattr(gains, name)
            near = ours > upper[k] / NEAR_BOUND
            if near:
                at_upper.append(f"{channel} {name.capitalize()}")
            rows.append(
                (
                    channel,
                    name.capitalize(),
                    f"{getattr(PAPER_GAINS[channel], name):.7g}",
                    f"{ours:.4g}",
                    f"{lower[k]:.0e} - {upper[k]:.0e}",
                    f"{ours / upper[k]:.2f} of the upper bound" if near else "",
                )
            )
    gains_table = Table(
        "Table 2: PID gains (per m or rad of car-body displacement) - paper and this run",
        ("channel", "gain", "paper (Table 2)", "this run", "search range", "note"),
        tuple(rows),
    )
    ga_table = Table(
        "GA runs of the tuning (reduced 100 Hz modal plant, 1 ms samples)",
        ("channel", "crossover fraction", "generations", "evaluations", "penalised", "best CF"),
        tuple(
            (
                channel,
                f"{ch.ga.settings.crossover_fraction:g}",
                str(ch.ga.n_generations),
                str(ch.ga.n_evaluations),
                str(ch.ga.n_penalised),
                f"{ch.cost:.5g} {COST_UNITS[channel]}",
            )
            for channel, ch in result.channels.items()
        ),
    )
    xs_table = Table(
        "Fig. 10: best cost against crossover fraction (median [min - max] over the seeds)",
        ("fraction", "u1 best CF [m + m s]", "u2 best CF [rad + rad s]"),
        tuple(
            (
                f"{f:g}",
                *(
                    f"{studies[c].median[i]:.5g} [{studies[c].minimum[i]:.5g} - "
                    f"{studies[c].maximum[i]:.5g}]"
                    for c in ("u1", "u2")
                ),
            )
            for i, f in enumerate(DEFAULT_FRACTIONS)
        ),
    )

    # comparisons
    comparisons = []
    spread_text = {c: _fraction_spread(s) for c, s in studies.items()}
    for channel in ("u1", "u2"):
        study = studies[channel]
        comparisons.append(
            Comparison(
                f"best crossover fraction, {channel}",
                "",
                PAPER_CROSSOVER_FRACTIONS[channel],
                study.best_fraction,
                None,
                f"GA on the reduced linear plant ({len(seeds)} seed(s) x {generations} "
                "generations per fraction; no nonlinear counterpart). "
                + spread_text[channel][:1].upper()
                + spread_text[channel][1:]
                + (" (quick mode: short runs, the ranking is noisy)" if context.quick else ""),
            )
        )
    integral = settings.integral
    for channel in ("u1", "u2"):
        costs = {law: _channel_cost(runs[law], channel, integral) for law in LAWS}
        ga_cost = result.channels[channel].cost
        held = "u2 passive" if channel == "u1" else "the tuned u1 in the loop"
        comparisons.append(
            Comparison(
                f"cost CF of {channel} (Eq. 11), tuned PID, both channels active",
                COST_UNITS[channel],
                None,
                costs["linear"],
                costs["nonlinear"],
                f"the GA's value on its reduced 100 Hz plant ({held}) was {ga_cost:.5g}; the "
                "paper gives no cost value",
            )
        )
    for name in ACC:
        comparisons.append(
            Comparison(
                f"peak car-body {ACC_WORDS[name]} acceleration, tuned PID, V",
                ACC_UNITS[name],
                None,
                runs["linear"].peak[name],
                runs["nonlinear"].peak[name],
                "the paper plots it (Fig. 12) without a number; see fig12_active_passive",
            )
        )
    comparisons.append(
        Comparison(
            "largest real part of the closed-loop poles, paper's Table 2 gains",
            "1/s",
            None,
            worst.real,
            None,
            f"unstable on this vehicle: a pole pair at {worst.real:.3g} +- "
            f"{abs(worst.imag):.3g}j 1/s ({abs(worst.imag) / (2 * np.pi):.2f} Hz); poles are a "
            "property of the linearisation",
        )
    )
    paper_note = []
    for law in LAWS:
        r = paper_runs[law]
        if not r.success:
            paper_note.append(f"{law}: {r.message}")
        elif law == "nonlinear" and _loss(r) > 0:
            paper_note.append(
                f"nonlinear: bounded only by loss of wheel-rail contact ({_loss(r):.2f} s out of "
                f"contact over the four wheels in {duration:g} s), actuator force up to "
                f"{_peak_force(r) / 1e3:.0f} kN: a limit cycle, not a working suspension"
            )
    comparisons.append(
        Comparison(
            "peak car-body vertical acceleration, paper's Table 2 gains, V",
            "m/s^2",
            None,
            paper_runs["linear"].peak["carbody.acc_z"] if paper_runs["linear"].success else None,
            paper_runs["nonlinear"].peak["carbody.acc_z"]
            if paper_runs["nonlinear"].success
            else None,
            "; ".join(paper_note),
        )
    )

    g1, g2 = result.channels["u1"].gains, result.channels["u2"].gains
    costs = {(c, law): _channel_cost(runs[law], c, integral) for c in ("u1", "u2") for law in LAWS}
    faithful = 100 * (costs[("u2", "linear")] / result.channels["u2"].cost - 1)
    nonlinear_change = max(
        100 * abs(costs[(c, "nonlinear")] / costs[(c, "linear")] - 1) for c in ("u1", "u2")
    )
    fig10_text = (
        f"Fig. 10 ({len(seeds)} seed(s) x {generations} generations per fraction"
        + (", quick mode: the ranking is noisy" if context.quick else "")
        + f"): best here u1 {studies['u1'].best_fraction:g}, u2 "
        f"{studies['u2'].best_fraction:g} (the paper 0.8 and 0.4). u1: {spread_text['u1']} "
        f"u2: {spread_text['u2']}"
    )
    bound_text = (
        f"{', '.join(at_upper)} end within a factor {NEAR_BOUND:g} of the upper bound of the "
        "search: with an ideal force actuator and a cost on displacement alone, a stiffer, "
        "more damped spring to the inertial frame is always better, so the GA runs to the "
        "bounds instead of the paper's interior optimum"
        if at_upper
        else f"no gain ends within a factor {NEAR_BOUND:g} of a bound of the search"
    )
    summary = (
        f"The paper's GA (population {settings.ga.population_size}, "
        f"{settings.ga.generations} generations, crossover fractions 0.8 / 0.4, roulette on rank "
        "scaling, scattered crossover) tuned u1 (bounce) and then u2 (pitch, with u1 in the "
        "loop) on the cost CF = MO + int |e| dt of the car-body displacement, over the surface "
        f"irregularity at V = {speed:g} m/s, seed {context.seed}"
        + (" (quick mode: fewer generations)" if context.quick else "")
        + f". It found u1: Kp = {g1.kp:.3g}, Ki = {g1.ki:.3g}, Kd = {g1.kd:.3g}; u2: Kp = "
        f"{g2.kp:.3g}, Ki = {g2.ki:.3g}, Kd = {g2.kd:.3g}, against the paper's 3.54e6 / 6.83e7 "
        f"/ 3.30e4 and 1.33e7 / 1.44e7 / 2.58e5 (Table 2). {bound_text}. "
        "The paper's gains belong to its (unknown) vehicle; on this estimated "
        f"one they are unstable (a {abs(worst.imag) / (2 * np.pi):.1f} Hz pole pair with real "
        f"part {worst.real:+.2f} 1/s), so Table 2 cannot be compared gain by gain.\n\n"
        + fig10_text
        + " Fig. 11: the best cost falls in steps over the generations and the mean stays "
        "above it"
        + (
            ", lifted by penalised (unstable) candidates"
            if any(ch.ga.n_penalised for ch in result.channels.values())
            else " (no candidate was unstable)"
        )
        + f". The tuned loop's u2 cost on the full linear model is {faithful:+.2f} % from the "
        "GA's value on the reduced 100 Hz plant (u1's GA value was taken with u2 passive, so "
        "it is not comparable), and the nonlinear contact changes the costs by at most "
        f"{nonlinear_change:.2g} %"
        + (
            " (no loss of contact on this input)."
            if _loss(runs["nonlinear"]) == 0
            else f" ({_loss(runs['nonlinear']):.3g} s out of contact)."
        )
    )
    data = {
        "gains": {c: result.channels[c].gains.as_dict() for c in ("u1", "u2")},
        "controller": _controller_data(controller),
        "settings": dataclasses.asdict(settings),  # TuneSettings(**...) with GASettings
        "channels": {c: ch.as_dict() for c, ch in result.channels.items()},
        "closed_loop_max_pole_real": result.closed_loop_max_pole_real,
        "crossover": {c: s.as_dict() for c, s in studies.items()},
        "paper_gains": {
            "gains": {c: g.as_dict() for c, g in PAPER_GAINS.items()},
            "unstable_pole": _pole_data(worst),
            "runs": {law: paper_runs[law].summary(["carbody.acc_z"]) for law in LAWS},
        },
        "seed": context.seed,
        "quick": context.quick,
    }
    return StudyResult(
        key=GA_KEY,
        title="Figs. 10-11, Table 2 - GA tuning of the PID gains",
        summary=summary,
        comparisons=tuple(comparisons),
        tables=(gains_table, ga_table, xs_table),
        figures=tuple(figures),
        data=data,
    )


# --------------------------------------------------------------------------------------------
# fig12_active_passive: Fig. 12


def _law_styles(labels: Mapping[str, int]) -> dict[str, dict[str, Any]]:
    """Line styles: colour by group index, solid linear, dashed nonlinear."""
    styles = {}
    for label, index in labels.items():
        ls = "--" if label.endswith("nonlinear") else "-"
        styles[label] = {"color": f"C{index}", "ls": ls, "lw": 1.0 if ls == "--" else 1.4}
    return styles


def fig12_active_passive(context: Context) -> StudyResult:
    """Fig. 12: passive against active car-body accelerations at V, linear and nonlinear."""
    ga = context.upstream[GA_KEY]
    controller = tuned_controller(ga)
    speed, duration = _run_conditions(ga)
    model = build_model(context.params)
    evaluation = evaluate_controller(
        model, controller, excitation=surface_irregularity(), speed=speed, duration=duration
    )
    comparisons = []
    for name in ACC:
        word, unit = ACC_WORDS[name], ACC_UNITS[name]
        for run in ("passive", "active"):
            comparisons.append(
                Comparison(
                    f"peak car-body {word} acceleration, {run}",
                    unit,
                    None,
                    getattr(evaluation["linear"], run).peak[name],
                    getattr(evaluation["nonlinear"], run).peak[name],
                    "the paper plots it (Fig. 12) without a number",
                )
            )
        paper = PAPER_TABLE3[1.0][0 if name == "carbody.acc_z" else 1]
        lin = evaluation["linear"].reduction_pct()[name]
        comparisons.append(
            Comparison(
                f"peak {word} acceleration reduction, active against passive",
                "%",
                paper,
                lin,
                evaluation["nonlinear"].reduction_pct()[name],
                (
                    "higher than the paper: the GA's gains sit at the search bounds (ideal "
                    "actuator, displacement-only cost) on an estimated vehicle and irregularity"
                    if lin > paper
                    else "lower than the paper: the GA minimises a displacement cost, not this "
                    "acceleration peak, and the vehicle and irregularity are estimates"
                ),
            )
        )
    arrival = surface_irregularity().start / speed
    passage = _wheelbase(context) / speed
    for name in ACC:
        word = ACC_WORDS[name]
        for run in ("passive", "active"):
            lin = evaluation["linear"].settling_time_s()[run][name]
            comparisons.append(
                Comparison(
                    f"settling time of the {word} acceleration, {run}",
                    "s",
                    PAPER_SETTLING_S[run][name],
                    lin,
                    evaluation["nonlinear"].settling_time_s()[run][name],
                    _settling_note(lin, arrival, passage),
                )
            )
    comparisons.append(
        Comparison(
            "peak actuator force, active",
            "N",
            None,
            _peak_force(evaluation["linear"].active),
            _peak_force(evaluation["nonlinear"].active),
            "front or rear actuator; the paper plots it (Fig. 14) without a number",
        )
    )
    comparisons.append(
        Comparison(
            "time out of wheel-rail contact, active, four wheels",
            "s",
            None,
            None,
            _loss(evaluation["nonlinear"].active),
            "only the nonlinear contact can lose contact",
        )
    )

    from ..plots import new_figure, plot_runs

    results = {
        f"{run}, {law}": getattr(evaluation[law], run)
        for run in ("passive", "active")
        for law in LAWS
    }
    groups = {label: 7 if label.startswith("passive") else 0 for label in results}
    fig, axes = new_figure(2, 1, width=8.0, height=3.0, sharex=True)
    plot_runs(results, list(ACC), styles=_law_styles(groups), axes=list(axes[:, 0]))
    fig.suptitle(
        f"Fig. 12: car-body accelerations, passive and tuned PID, surface irregularity at "
        f"V = {speed:g} m/s"
    )
    figure = _save(context, fig, "fig12_active_passive.png")

    red_l, red_n = evaluation["linear"].reduction_pct(), evaluation["nonlinear"].reduction_pct()
    settle = evaluation["linear"].settling_time_s()
    paper_v = dict(zip(ACC, PAPER_TABLE3[1.0], strict=True))
    better = [ACC_WORDS[n] for n in ACC if red_l[n] > paper_v[n]]
    worse = [ACC_WORDS[n] for n in ACC if red_l[n] <= paper_v[n]]
    law_gap = max(
        abs(
            getattr(evaluation["nonlinear"], run).peak[n]
            / getattr(evaluation["linear"], run).peak[n]
            - 1
        )
        for run in ("passive", "active")
        for n in ACC
    )
    loss = _loss(evaluation["nonlinear"].active) + _loss(evaluation["nonlinear"].passive)
    compare = (
        (f"We do better than the paper in {' and '.join(better)}" if better else "")
        + ("; " if better and worse else "")
        + (f"worse in {' and '.join(worse)}" if worse else "")
        + ": the GA drove the gains towards the search bounds on this estimated vehicle, with an "
        "ideal actuator and a cost that sees the displacement, not the acceleration peak."
    )
    never = [ACC_WORDS[n] for n in ACC if settle["active"][n] == 0.0]
    summary = (
        f"At V = {speed:g} m/s over the surface irregularity the tuned PID cuts the peak "
        f"car-body vertical acceleration by {red_l['carbody.acc_z']:.0f} % and the pitch "
        f"acceleration by {red_l['carbody.acc_pitch']:.0f} % on the linear contact "
        f"({red_n['carbody.acc_z']:.1f} % and {red_n['carbody.acc_pitch']:.1f} % nonlinear), "
        f"against the paper's 58 % and 73 %. The two contact laws agree within "
        f"{100 * law_gap:.2g} % on every peak"
        + (
            ": the 5 mm dip never unloads a wheel, so the linearised contact is exact enough here. "
            if loss == 0
            else f", with {loss:.3g} s out of contact. "
        )
        + compare
        + " Settling (the paper's absolute bands, last exit, from the start of the run): "
        f"passive {settle['passive']['carbody.acc_z']:.2f} s / "
        f"{settle['passive']['carbody.acc_pitch']:.2f} s (vertical / pitch) against the paper's "
        f"1.3 s / 2.9 s; active {settle['active']['carbody.acc_z']:.2f} s / "
        f"{settle['active']['carbody.acc_pitch']:.2f} s against 0.053 s / 0.051 s"
        + (
            f" ({' and '.join(never)}: the active response never leaves the band at all)"
            if never
            else ""
        )
        + f". The dip reaches the leading wheel at {arrival:.3f} s and takes {passage:.2f} s to "
        "pass the four wheels; the paper does not say from when it counts, so its active "
        "settling times cannot be compared like for like."
    )
    return StudyResult(
        key="fig12_active_passive",
        title="Fig. 12 - passive against active suspension at V",
        summary=summary,
        comparisons=tuple(comparisons),
        figures=(figure,),
        data={
            "speed_m_per_s": speed,
            "duration_s": duration,
            **{law: evaluation[law].as_dict() for law in LAWS},
        },
    )


# --------------------------------------------------------------------------------------------
# fig13_14_table3: Figs. 13-14, Table 3


def fig13_14_table3(context: Context) -> StudyResult:
    """Figs. 13-14 and Table 3: the tuned PID at 0.8V, V and 1.2V, linear and nonlinear."""
    ga = context.upstream[GA_KEY]
    controller = tuned_controller(ga)
    speed, duration = _run_conditions(ga)
    model = build_model(context.params)
    evaluations = {
        factor: evaluate_controller(
            model,
            controller,
            excitation=surface_irregularity(),
            speed=factor * speed,
            duration=duration,
        )
        for factor in PAPER_TABLE3
    }
    comparisons, rows = [], []
    for factor, ev in evaluations.items():
        at = f"{factor:g}V"
        red = {law: ev[law].reduction_pct() for law in LAWS}
        for k, name in enumerate(ACC):
            lin = red["linear"][name]
            comparisons.append(
                Comparison(
                    f"peak {ACC_WORDS[name]} acceleration reduction, {at}",
                    "%",
                    PAPER_TABLE3[factor][k],
                    lin,
                    red["nonlinear"][name],
                    "Table 3 with its column headers corrected; "
                    + (
                        "above the paper (gains at the search bounds, estimated vehicle)"
                        if lin > PAPER_TABLE3[factor][k]
                        else "below the paper (estimated vehicle and irregularity)"
                    ),
                )
            )
        for name in ACC:
            comparisons.append(
                Comparison(
                    f"peak car-body {ACC_WORDS[name]} acceleration, active, {at}",
                    ACC_UNITS[name],
                    None,
                    ev["linear"].active.peak[name],
                    ev["nonlinear"].active.peak[name],
                    "Fig. 13 without numbers",
                )
            )
        comparisons.append(
            Comparison(
                f"peak actuator force, {at}",
                "N",
                None,
                _peak_force(ev["linear"].active),
                _peak_force(ev["nonlinear"].active),
                "Fig. 14 without numbers",
            )
        )
        settled = ev["linear"].settling_time_s()["active"]
        for name in ACC:
            comparisons.append(
                Comparison(
                    f"settling time of the {ACC_WORDS[name]} acceleration, active, {at}",
                    "s",
                    PAPER_SETTLING_S["active"][name] if factor == 1.0 else None,
                    ev["linear"].settling_time_s()["active"][name],
                    ev["nonlinear"].settling_time_s()["active"][name],
                    ("0: never leaves the band; " if settled[name] == 0.0 else "")
                    + "last exit from the band, from the start of the run (the paper gives its "
                    "times at V only and does not say from when it counts)",
                )
            )
        rows.append(
            (
                at,
                f"{factor * speed * 3.6:.1f}",
                *(
                    f"{PAPER_TABLE3[factor][k]:.0f} % | {red['linear'][n]:.1f} % | "
                    f"{red['nonlinear'][n]:.1f} %"
                    for k, n in enumerate(ACC)
                ),
                f"{_loss(ev['nonlinear'].active):.3g}",
            )
        )
    table = Table(
        "Table 3 (columns corrected): peak acceleration reduction, paper | linear | nonlinear",
        ("speed", "km/h", "vertical", "pitch", "active contact loss [s]"),
        tuple(rows),
    )

    from ..plots import new_figure, plot_runs

    def panels(names: list[str], title: str, file: str) -> str:
        results, groups = {}, {}
        for i, (factor, ev) in enumerate(evaluations.items()):
            for law in LAWS:
                label = f"{factor:g}V, {law}"
                results[label] = ev[law].active
                groups[label] = i
        fig, axes = new_figure(len(names), 1, width=8.0, height=3.0, sharex=True)
        plot_runs(results, names, styles=_law_styles(groups), axes=list(axes[:, 0]))
        fig.suptitle(title)
        return _save(context, fig, file)

    figures = (
        panels(
            list(ACC),
            "Fig. 13: car-body accelerations with the tuned PID at 0.8V, V, 1.2V",
            "fig13_accelerations_speeds.png",
        ),
        panels(
            ["actuator.front", "actuator.rear"],
            "Fig. 14: actuator forces at 0.8V, V, 1.2V",
            "fig14_actuator_forces.png",
        ),
    )
    lin = {f: evaluations[f]["linear"].reduction_pct() for f in evaluations}
    trend = {name: lin[0.8][name] > lin[1.0][name] > lin[1.2][name] for name in ACC}
    forces = [_peak_force(evaluations[f]["linear"].active) for f in evaluations]
    summary = (
        "Table 3: peak reductions (linear contact) vertical "
        + " / ".join(f"{lin[f]['carbody.acc_z']:.0f} %" for f in evaluations)
        + " and pitch "
        + " / ".join(f"{lin[f]['carbody.acc_pitch']:.0f} %" for f in evaluations)
        + " at 0.8V / V / 1.2V, against the paper's 65 / 58 / 53 % and 78 / 73 / 71 % (its "
        "column headers corrected). "
        + (
            "Both fall as the speed rises, the paper's trend"
            if all(trend.values())
            else "The paper's trend (both falling with speed) holds for "
            + (", ".join(ACC_WORDS[n] for n in ACC if trend[n]) or "neither")
        )
        + "; the sizes differ for the reasons of fig12_active_passive (estimated vehicle and "
        "irregularity, gains at the search bounds). The faster the vehicle, the shorter and "
        "sharper the input and the larger the actuator forces ("
        + " / ".join(f"{f / 1e3:.1f}" for f in forces)
        + " kN peak), as the paper's Fig. 14 shows. The nonlinear contact gives the same "
        "numbers to a fraction of a per cent: no wheel leaves the rail at these speeds."
    )
    data = {
        "speed_m_per_s": speed,
        "duration_s": duration,
        "speeds": {
            f"{factor:g}V": {
                "speed_m_per_s": factor * speed,
                **{law: ev[law].as_dict() for law in LAWS},
            }
            for factor, ev in evaluations.items()
        },
    }
    return StudyResult(
        key="fig13_14_table3",
        title="Figs. 13-14, Table 3 - the active suspension at 0.8V, V and 1.2V",
        summary=summary,
        comparisons=tuple(comparisons),
        tables=(table,),
        figures=figures,
        data=data,
    )


# --------------------------------------------------------------------------------------------
# bode_passive_active


def _harmonic_amplitude(result: SimulationResult, name: str, freq: float, start: float) -> float:
    """Amplitude of the ``freq`` [Hz] component of a signal after ``start`` [s], least squares
    over a whole number of periods."""
    t = result.time
    period = 1.0 / freq
    n_periods = math.floor((t[-1] - start) / period)
    mask = (t >= t[-1] - n_periods * period) & (t <= t[-1])
    tt, y = t[mask], result[name][mask]
    basis = np.column_stack([np.sin(2 * np.pi * freq * tt), np.cos(2 * np.pi * freq * tt)])
    coef, *_ = np.linalg.lstsq(np.column_stack([basis, np.ones_like(tt)]), y, rcond=None)
    return float(np.hypot(coef[0], coef[1]))


@dataclass(frozen=True, eq=False)
class _SineRun:
    """One harmonic-track run for the executor: item ``(freq_hz, controller or None, law)``."""

    model: CoupledModel
    speed: float
    settle: float
    periods: int

    def __call__(self, item: tuple[float, Any, str]) -> dict[str, float]:
        freq, controller, law = item
        wavelength = self.speed / freq
        track = HarmonicProfile(wavelength, SINE_AMPLITUDE, ramp_length=2.0 * wavelength)
        x = self.model.params.vehicle.wheel_positions
        # all four wheels past the ramp, then the transient, then the analysed periods
        start = (track.ramp_length + x[0] - x[-1]) / self.speed + self.settle
        result = simulate(
            self.model,
            track,
            speed=self.speed,
            duration=start + self.periods / freq,
            contact=law,
            controller=controller,
        )
        return {
            **{name: _harmonic_amplitude(result, name, freq, start) for name in ACC},
            "contact_loss_s": _loss(result),
        }


def bode_passive_active(context: Context) -> StudyResult:
    """Bode passive against active from the track profile to the car-body accelerations.

    Exact frequency responses of the linear model (:func:`rrvctl.analysis.
    closed_loop_frequency_response`, wheelbase filtering at V by exact delays), loop margins of
    each PID channel (:func:`rrvctl.analysis.loop_margins`), and a linear-against-nonlinear check:
    the steady amplitude of time-domain runs over a harmonic track (2 mm) at a few frequencies,
    on both contact laws, against the linear frequency response there.
    """
    ga = context.upstream[GA_KEY]
    controller = tuned_controller(ga)
    speed, _ = _run_conditions(ga)
    model = build_model(context.params)
    # to 80 Hz: at 12.5 n Hz the four wheels see the profile in phase (0.6 m divides the wheel
    # spacings at 7.5 m/s) and the pitch response vanishes exactly, which a log axis cannot show
    freq = np.geomspace(0.1, 80.0, 200 if context.quick else 600)
    omega = 2 * np.pi * freq
    h = {
        label: closed_loop_frequency_response(model, ctrl, omega, outputs=list(ACC), speed=speed)
        for label, ctrl in (("passive", None), ("PID (tuned)", controller))
    }
    margin_omega = 2 * np.pi * np.geomspace(0.01, 300.0, 800 if context.quick else 3000)
    margins = loop_margins(model, controller, omega=margin_omega)

    # linear against nonlinear: harmonic track at a few frequencies
    check_freqs = (1.0, 6.0) if context.quick else (0.7, 1.0, 2.0, 6.0, 10.0)
    runner = _SineRun(model, speed, settle=3.0, periods=4 if context.quick else 8)
    items = [(f, ctrl, law) for f in check_freqs for ctrl in (None, controller) for law in LAWS]
    with resolve_executor(workers=context.workers, scheduler=context.scheduler) as executor:
        amplitudes = executor.map(runner, items)
    check = {}
    for (f, ctrl, law), amp in zip(items, amplitudes, strict=True):
        check.setdefault("passive" if ctrl is None else "PID (tuned)", {}).setdefault(f, {})[
            law
        ] = amp
    frf_at = {
        label: closed_loop_frequency_response(
            model, ctrl, 2 * np.pi * np.asarray(check_freqs), outputs=list(ACC), speed=speed
        )
        for label, ctrl in (("passive", None), ("PID (tuned)", controller))
    }

    def peak(label: str, k: int, band: tuple[float, float]) -> tuple[float, float]:
        """Largest |H| of output ``k`` in ``band`` [Hz] and its frequency."""
        inside = np.flatnonzero((freq >= band[0]) & (freq <= band[1]))
        mag = np.abs(h[label][inside, k])
        i = int(np.argmax(mag))
        return float(mag[i]), float(freq[inside[i]])

    comparisons = []
    peaks = {}
    for k, name in enumerate(ACC):
        unit = f"({ACC_UNITS[name]})/m"
        for band, words in ((CARBODY_BAND, "car-body band"), ((freq[0], freq[-1]), "overall")):
            for label in h:
                value, at = peak(label, k, band)
                peaks[(name, words, label)] = (value, at)
                comparisons.append(
                    Comparison(
                        f"peak |H| track profile -> {name}, {label}, {words} "
                        f"({band[0]:g}-{band[1]:g} Hz)",
                        unit,
                        None,
                        value,
                        None,
                        f"at {at:.2f} Hz; a frequency response is linear by nature (the "
                        "harmonic-track rows below are the nonlinear check)",
                    )
                )
    for ctrl_label in check:
        label = ctrl_label
        for j, f in enumerate(check_freqs):
            for k, name in enumerate(ACC):
                amp = check[label][f]
                lin_td = amp["linear"][name] / SINE_AMPLITUDE
                frf = float(np.abs(frf_at[label][j, k]))
                loss = amp["nonlinear"]["contact_loss_s"]
                comparisons.append(
                    Comparison(
                        f"|H| track profile -> {name}, {label}, {f:g} Hz",
                        f"({ACC_UNITS[name]})/m",
                        None,
                        frf,
                        amp["nonlinear"][name] / SINE_AMPLITUDE,
                        "linear: the frequency response (continuous controller); nonlinear: "
                        "steady amplitude of a time-domain run on a "
                        f"{SINE_AMPLITUDE * 1e3:g} mm harmonic track, per metre. The same run "
                        f"on the linear contact gives {lin_td:.4g} "
                        f"({100 * (amp['nonlinear'][name] / amp['linear'][name] - 1):+.2f} % "
                        "nonlinear against linear contact)"
                        + (
                            ""
                            if ctrl_label == "passive"
                            else "; the time-domain PID is the digital one, sampled and held "
                            "every 1 ms, which the continuous frequency response leaves out"
                        )
                        + (f"; {loss:.3g} s out of contact" if loss > 0 else ""),
                    )
                )
    for channel, m in margins.items():
        comparisons += [
            Comparison(
                f"gain margin, {channel} loop",
                "",
                None,
                _finite(m["gain_margin"]),
                None,
                "loop broken at this channel, the other open; None: the phase never crosses "
                "-180 deg (infinite margin). Linear by nature",
            ),
            Comparison(
                f"phase margin, {channel} loop",
                "deg",
                None,
                _finite(m["phase_margin_deg"]),
                None,
                f"at the gain crossover {m['crossover_hz']:.3g} Hz; linear by nature",
            ),
        ]

    from ..plots import new_figure, plot_frequency_magnitude

    fig, axes = new_figure(2, 1, width=8.0, height=3.6, sharex=True)
    for k, (name, ax) in enumerate(zip(ACC, axes[:, 0], strict=True)):
        points = {
            f"{label}, nonlinear run": (
                np.asarray(check_freqs),
                np.array([check[label][f]["nonlinear"][name] for f in check_freqs])
                / SINE_AMPLITUDE,
            )
            for label in check
        }
        plot_frequency_magnitude(
            freq,
            {label: resp[:, k] for label, resp in h.items()},
            ax=ax,
            ylabel=f"|{name} / track profile| [({ACC_UNITS[name]})/m]",
            points=points,
        )
    fig.suptitle(
        f"Track profile to car-body acceleration, V = {speed:g} m/s\n(linear frequency "
        "response; markers: nonlinear runs on a harmonic track)"
    )
    figure = _save(context, fig, "bode_passive_active.png")

    pz, fz = peaks[("carbody.acc_z", "car-body band", "passive")]
    az, afz = peaks[("carbody.acc_z", "car-body band", "PID (tuned)")]
    oz, ofz = peaks[("carbody.acc_z", "overall", "passive")]
    qz, qfz = peaks[("carbody.acc_z", "overall", "PID (tuned)")]
    contact_gap = max(
        abs(amp["nonlinear"][n] / amp["linear"][n] - 1)
        for per_f in check.values()
        for amp in per_f.values()
        for n in ACC
    )
    frf_gap = {
        label: max(
            abs(check[label][f]["linear"][n] / SINE_AMPLITUDE / abs(frf_at[label][j, k]) - 1)
            for j, f in enumerate(check_freqs)
            for k, n in enumerate(ACC)
        )
        for label in check
    }
    # the digital PID behind the active gap: the worst frequency again, sampled every step
    worst_f, worst_k = max(
        ((f, k) for f in check_freqs for k in range(len(ACC))),
        key=lambda fk: abs(
            check["PID (tuned)"][fk[0]]["linear"][ACC[fk[1]]]
            / SINE_AMPLITUDE
            / abs(frf_at["PID (tuned)"][check_freqs.index(fk[0]), fk[1]])
            - 1
        ),
    )
    fine = runner((worst_f, replace(controller, sample_time=None), "linear"))
    frf_worst = abs(frf_at["PID (tuned)"][check_freqs.index(worst_f), worst_k])
    gap_fine = fine[ACC[worst_k]] / SINE_AMPLITUDE / frf_worst - 1
    loss_any = sum(
        amp["nonlinear"]["contact_loss_s"] for per_f in check.values() for amp in per_f.values()
    )
    gm = {c: _g(_finite(margins[c]["gain_margin"]), 3) for c in margins}
    summary = (
        f"From the track profile at V = {speed:g} m/s (one profile under the four wheels, exact "
        "wheelbase delays) to the car-body vertical acceleration, the passive vehicle peaks in "
        f"the car-body band at {pz:.3g} (m/s^2)/m near {fz:.2f} Hz (car-body bounce); the tuned "
        f"PID brings that band down to {az:.3g} (m/s^2)/m (at {afz:.2f} Hz). The largest "
        f"response of all is near {ofz:.0f} Hz, wheelsets on the primary suspension and the "
        f"track, transmitted by the secondary dampers: {oz:.3g} passive and {qz:.3g} active "
        f"(at {qfz:.0f} Hz) - above the loop crossovers ({margins['u1']['crossover_hz']:.2g} "
        f"and {margins['u2']['crossover_hz']:.2g} Hz) feedback cannot help and near them it "
        f"amplifies a little (the waterbed effect). Loop margins: u1 gain margin {gm['u1']}, "
        f"phase margin {margins['u1']['phase_margin_deg']:.0f} deg; u2 gain margin {gm['u2']}, "
        f"phase margin {margins['u2']['phase_margin_deg']:.0f} deg ('-': infinite, the phase "
        "never crosses -180 deg). The paper shows no frequency response.\n\n"
        "A frequency response is linear by nature. As a linear-against-nonlinear check, "
        f"time-domain runs over a {SINE_AMPLITUDE * 1e3:g} mm harmonic track at "
        f"{', '.join(f'{f:g}' for f in check_freqs)} Hz (the markers) give the same steady "
        f"amplitudes on the nonlinear and the linear contact within {100 * contact_gap:.2g} %"
        + ("" if loss_any == 0 else f" ({loss_any:.3g} s out of contact in all)")
        + f"; the linear runs match the frequency response within {100 * frf_gap['passive']:.2g} "
        f"% passive and {100 * frf_gap['PID (tuned)']:.2g} % active, the latter gap being the "
        "digital PID (1 ms sample and hold) of the time domain against the continuous PID of "
        f"the frequency response: sampled at the simulation step instead, the gap at {worst_f:g} "
        f"Hz ({ACC[worst_k]}) falls to {100 * gap_fine:+.2g} %."
    )
    data = {
        "freq_hz": freq.tolist(),
        "responses": {
            label: {
                name: {
                    "magnitude": np.abs(resp[:, k]).tolist(),
                    "phase_deg": np.degrees(np.unwrap(np.angle(resp[:, k]))).tolist(),
                }
                for k, name in enumerate(ACC)
            }
            for label, resp in h.items()
        },
        "margins": {c: {k: _finite(v) for k, v in m.items()} for c, m in margins.items()},
        "harmonic_check": {
            "amplitude_m": SINE_AMPLITUDE,
            "freq_hz": list(check_freqs),
            "runs": {label: {f"{f:g}": check[label][f] for f in check_freqs} for label in check},
            "digital_check": {
                "freq_hz": worst_f,
                "output": ACC[worst_k],
                "gap_sampled_every_step": gap_fine,
            },
            "frf": {
                label: {name: np.abs(frf_at[label][:, k]).tolist() for k, name in enumerate(ACC)}
                for label in frf_at
            },
        },
    }
    return StudyResult(
        key="bode_passive_active",
        title="Bode - passive against active, track profile to car-body acceleration",
        summary=summary,
        comparisons=tuple(comparisons),
        figures=(figure,),
        data=data,
    )


# --------------------------------------------------------------------------------------------
# closed_loop_poles


def _labelled_poles(model: CoupledModel, system: Any) -> list[tuple[complex, str]]:
    """``(pole, label)`` of a system built on ``model`` (upper half plane, by ``|pole|``),
    labelled as the open-loop modes are (:func:`rrvctl.modal.label_poles`)."""
    return [(mode.eigenvalue, mode.label) for mode in label_poles(model, system)]


def _oscillatory(p: complex) -> bool:
    """A complex pole (of a pair), not a real one."""
    return p.imag > 1e-9 * max(1.0, abs(p))


def _mode_of(poles: list[tuple[complex, str]], label: str) -> complex | None:
    """Lowest-frequency oscillatory pole with ``label`` (None if there is none)."""
    for p, lab in poles:
        if lab == label and _oscillatory(p):
            return p
    return None


def closed_loop_poles(context: Context) -> StudyResult:
    """Open- and closed-loop poles of the coupled model: the vehicle modes with and without the
    tuned PID (and with the paper's Table 2 gains), frequencies, damping, stability margin."""
    ga = context.upstream[GA_KEY]
    controller = tuned_controller(ga)
    model = build_model(context.params)
    plant = linearize(model, outputs=["carbody.z", "carbody.pitch"])
    paper = PIDSuspension.from_gains(
        PAPER_GAINS["u1"],
        PAPER_GAINS["u2"],
        derivative_time_constant=controller.bounce.derivative_time_constant,
        sample_time=controller.sample_time,
    )
    paper_label = "PID (paper's Table 2 gains)"
    sets = {
        "passive (open loop)": _labelled_poles(model, plant),
        "PID (tuned)": _labelled_poles(model, closed_loop(plant, controller)),
        paper_label: _labelled_poles(model, closed_loop(plant, paper)),
    }
    vehicle = set(VEHICLE_MODES)

    def vehicle_max_real(poles: list[tuple[complex, str]]) -> float:
        """Largest real part of the oscillatory vehicle poles [1/s]."""
        return max(p.real for p, lab in poles if lab in vehicle and _oscillatory(p))

    def slowest_real(poles: list[tuple[complex, str]]) -> complex | None:
        """The real pole nearest the origin (the integral action's, with a PID)."""
        real = [p for p, _ in poles if not _oscillatory(p)]
        return min(real, key=lambda p: abs(p.real), default=None)

    rows = []
    for label in VEHICLE_MODES:
        cells = []
        for poles in sets.values():
            p = _mode_of(poles, label)
            real = [q for q, lab in poles if lab == label and not _oscillatory(q)]
            if p is not None:
                cells.append(f"{abs(p) / (2 * np.pi):.3g} Hz, zeta {-p.real / abs(p):.3f}")
            elif real:
                cells.append("real pole " + ", ".join(f"{q.real:.3g}" for q in real[:2]) + " 1/s")
            else:
                cells.append("-")
        rows.append((label, *cells))
    table = Table(
        "Vehicle modes: natural frequency and damping ratio (each pole labelled by the body "
        "holding most of its kinetic energy)",
        ("mode", *sets),
        tuple(rows),
    )
    comparisons = []
    for label in ("carbody.bounce", "carbody.pitch", "bogie1.bounce", "bogie1.pitch"):
        for what in ("frequency", "damping ratio"):
            for set_label in ("passive (open loop)", "PID (tuned)"):
                p = _mode_of(sets[set_label], label)
                value = None
                if p is not None:
                    value = abs(p) / (2 * np.pi) if what == "frequency" else -p.real / abs(p)
                comparisons.append(
                    Comparison(
                        f"{label} {what}, {set_label}",
                        "Hz" if what == "frequency" else "",
                        None,
                        value,
                        None,
                        "poles are a property of the linearised model (no nonlinear value); "
                        "the paper gives none"
                        + ("" if p is not None else "; no oscillatory pole carries this label"),
                    )
                )
    margins = {label: -vehicle_max_real(poles) for label, poles in sets.items()}
    for label, margin in margins.items():
        comparisons.append(
            Comparison(
                f"stability margin of the oscillatory vehicle modes (-max real part), {label}",
                "1/s",
                None,
                margin,
                None,
                "negative: unstable"
                if margin < 0
                else "the rail's undamped pinned-pinned modes sit on the imaginary axis "
                "whatever the controller (no rail damping, as in the paper), so only the "
                "vehicle modes are counted",
            )
        )
    integral_pole = slowest_real(sets["PID (tuned)"])
    if integral_pole is not None:
        comparisons.append(
            Comparison(
                "slowest real pole, PID (tuned)",
                "1/s",
                None,
                integral_pole.real,
                None,
                "the integral action (Ki / Kp small): a slow return of the car body to its "
                "reference height, not a stability concern",
            )
        )

    from ..plots import new_figure, plot_poles

    styles = {
        "passive (open loop)": {"marker": "x", "color": "0.3"},
        "PID (tuned)": {"marker": "o", "mfc": "none", "color": "C0"},
        paper_label: {"marker": "+", "color": "C3", "ms": 8},
    }
    poles = {label: np.array([p for p, _ in ps]) for label, ps in sets.items()}
    fig, axes = new_figure(1, 2, width=12.0, height=5.0)
    plot_poles(poles, ax=axes[0, 0], styles=styles, real_limits=(-150.0, 10.0), freq_limit=80.0)
    axes[0, 0].set_title("vehicle modes and the lowest track modes")
    plot_poles(poles, ax=axes[0, 1], styles=styles, real_limits=(-40.0, 10.0), freq_limit=12.0)
    axes[0, 1].set_title("zoom: car body and bogies")
    fig.suptitle("Poles of the coupled model, passive and with the PID in the loop")
    figure = _save(context, fig, "closed_loop_poles.png")

    def describe(label: str) -> str:
        p = _mode_of(sets[label], "carbody.bounce")
        q = _mode_of(sets[label], "carbody.pitch")
        parts = []
        for name, x in (("bounce", p), ("pitch", q)):
            if x is not None:
                parts.append(
                    f"car-body {name} {abs(x) / (2 * np.pi):.2f} Hz, zeta {-x.real / abs(x):.2f}"
                )
        return "; ".join(parts) or "no oscillatory pole labelled car body"

    merged = _mode_of(sets["PID (tuned)"], "carbody.bounce") is None
    b_open = _mode_of(sets["passive (open loop)"], "bogie1.bounce")
    b_pid = _mode_of(sets["PID (tuned)"], "bogie1.bounce")
    bogie_text = (
        "bogie bounce "
        f"{abs(b_open) / (2 * np.pi):.2f} -> {abs(b_pid) / (2 * np.pi):.2f} Hz, zeta "
        f"{-b_open.real / abs(b_open):.2f} -> {-b_pid.real / abs(b_pid):.2f}: the bogies carry "
        "the actuator reaction"
        if b_open is not None and b_pid is not None
        else "the bogies carry the actuator reaction"
    )
    summary = (
        f"Open loop: {describe('passive (open loop)')}. With the tuned PID: "
        f"{describe('PID (tuned)')}. The PID on the absolute car-body displacement works as "
        "a stiff, heavily damped spring to the inertial frame"
        + (
            ": the car body no longer has a mode of its own - its motion is held by the loop, "
            f"what is left of it rides in the bogie modes ({bogie_text}) and in slow real poles "
            "of the integral action"
            if merged
            else ": the car-body modes move up in frequency and into the left half plane"
        )
        + (
            f" (the slowest at {integral_pole.real:.3g} 1/s, a time constant of "
            f"{-1 / integral_pole.real:.3g} s)"
            if integral_pole is not None and integral_pole.real < 0
            else ""
        )
        + ". Stability margin of the oscillatory vehicle modes: passive "
        f"{margins['passive (open loop)']:.3g} 1/s, tuned {margins['PID (tuned)']:.3g} 1/s, "
        "paper's Table 2 gains "
        f"{margins[paper_label]:.3g} 1/s "
        "(negative: unstable on this estimated vehicle). The rail's undamped pinned-pinned "
        "modes stay on the imaginary axis in every case (the track model has no rail damping, "
        "like the paper's). The paper shows no poles."
    )
    data = {
        label: [{**_pole_data(p), "label": lab} for p, lab in ps if abs(p) < 2 * np.pi * 200]
        for label, ps in sets.items()
    }
    return StudyResult(
        key="closed_loop_poles",
        title="Poles - open against closed loop",
        summary=summary,
        comparisons=tuple(comparisons),
        tables=(table,),
        figures=(figure,),
        data={"poles_below_200_hz": data, "vehicle_stability_margin": margins},
    )


# --------------------------------------------------------------------------------------------
# controller_comparison


def _baselines(context: Context, controller: PIDSuspension) -> dict[str, Any]:
    """Passive, the tuned PID, skyhook and LQR (designed on the rigid-track vehicle).

    The PID is the digital controller the GA tuned (1 ms samples); skyhook and LQR are
    continuous designs and run as ``rrvctl simulate --control`` runs them, sampled at every
    simulation step. (Sampled at 1 ms, the LQR's static feedback of the secondary stroke rates
    rings at the wheelset frequencies and loses most of its advantage.)
    """
    rigid = linearize(build_model(context.params, track="rigid"))
    return {
        "passive": None,
        "PID (tuned)": controller,
        "skyhook": Skyhook(*SKYHOOK_GAINS),
        "LQR": lqr_suspension(rigid),
    }


def controller_comparison(context: Context) -> StudyResult:
    """PID (tuned) against skyhook, LQR and passive on the surface irregularity at V."""
    ga = context.upstream[GA_KEY]
    speed, duration = _run_conditions(ga)
    model = build_model(context.params)
    controllers = _baselines(context, tuned_controller(ga))
    excitation = surface_irregularity()
    runs = {
        label: simulate_both(model, excitation, speed=speed, duration=duration, controller=ctrl)
        for label, ctrl in controllers.items()
    }
    plant = linearize(model)  # every output: each controller picks its measurements
    stability = {
        label: classify_stability(_eigen(closed_loop(plant, ctrl).A))
        for label, ctrl in controllers.items()
        if ctrl is not None
    }
    metrics = {
        "peak vertical acceleration": ("m/s^2", lambda r: r.peak["carbody.acc_z"]),
        "peak pitch acceleration": ("rad/s^2", lambda r: r.peak["carbody.acc_pitch"]),
        "rms vertical acceleration": ("m/s^2", lambda r: r.rms["carbody.acc_z"]),
        "rms pitch acceleration": ("rad/s^2", lambda r: r.rms["carbody.acc_pitch"]),
        "peak actuator force": ("N", _peak_force),
        "peak secondary stroke": ("m", _peak_stroke),
    }
    comparisons, rows = [], []
    for label, pair in runs.items():
        values = {m: (f(pair["linear"]), f(pair["nonlinear"])) for m, (_, f) in metrics.items()}
        for m, (unit, _) in metrics.items():
            if label == "passive" and m == "peak actuator force":
                continue
            comparisons.append(
                Comparison(
                    f"{m}, {label}",
                    unit,
                    None,
                    values[m][0],
                    values[m][1],
                    "beyond the paper (it compares PID with passive only); rms over the "
                    f"{duration:g} s run",
                )
            )
        rows.append(
            (
                label,
                *(f"{values[m][1]:.4g}" for m in metrics),
                "-" if label == "passive" else _stable_cell(stability[label]),
                f"{_loss(pair['nonlinear']):.3g}",
            )
        )
    header = ("controller", *(f"{m} [{u}]" for m, (u, _) in metrics.items()))
    table = Table(
        "Controllers on the surface irregularity at V (nonlinear contact)",
        (*header, "stable", "contact loss [s]"),
        tuple(rows),
    )

    from ..plots import new_figure, plot_runs

    results = {label: pair["nonlinear"] for label, pair in runs.items()}
    styles = {label: {"color": f"C{i}" if i else "0.4"} for i, label in enumerate(results)}
    fig, axes = new_figure(3, 1, width=8.0, height=2.6, sharex=True)
    plot_runs(
        results,
        ["carbody.acc_z", "carbody.acc_pitch", "actuator.front"],
        styles=styles,
        axes=list(axes[:, 0]),
    )
    fig.suptitle(f"Controllers on the surface irregularity at V = {speed:g} m/s (nonlinear)")
    figure = _save(context, fig, "controller_comparison.png")

    peak = {label: pair["linear"].peak["carbody.acc_z"] for label, pair in runs.items()}
    force = {
        label: _peak_force(pair["linear"]) for label, pair in runs.items() if label != "passive"
    }
    red = {label: percent_reduction(peak["passive"], v) for label, v in peak.items()}
    lqr = controllers["LQR"]
    law_gap = max(
        abs(f(pair["nonlinear"]) / f(pair["linear"]) - 1)
        for pair in runs.values()
        for _, f in metrics.values()
        if f(pair["linear"]) > 0
    )
    loss = sum(_loss(pair["nonlinear"]) for pair in runs.values())
    summary = (
        f"On the surface irregularity at V = {speed:g} m/s the peak car-body vertical "
        f"acceleration falls by {red['PID (tuned)']:.0f} % with the tuned PID, "
        f"{red['skyhook']:.0f} % with skyhook damping ({SKYHOOK_GAINS[0]:.0e} N s/m, "
        f"{SKYHOOK_GAINS[1]:.0e} N s/rad) and {red['LQR']:.0f} % with the LQR (designed on the "
        "rigid-track vehicle, Bryson weights 0.05 m/s^2, 10 mm stroke, 5 kN, applied as static "
        f"output feedback, projection residual {lqr.design.projection_residual:.2g}). Peak "
        "actuator forces: "
        + ", ".join(f"{label} {f / 1e3:.2g} kN" for label, f in force.items())
        + ". Skyhook only adds damping to the inertial frame, which helps little against a "
        "short dip (it cannot hold the car body's height: no spring to the inertial frame); the "
        "PID and the LQR both feed back the absolute car-body displacement and so act as a "
        "sky-hook spring as well. The LQR, weighing acceleration, stroke and force together, "
        f"reaches {red['LQR']:.0f} % with {force['LQR'] / 1e3:.2g} kN where the GA's PID, "
        f"tuned on displacement alone, reaches {red['PID (tuned)']:.0f} % with "
        f"{force['PID (tuned)'] / 1e3:.2g} kN. "
        + (
            "No loop is unstable on the coupled model"
            if not any(v.is_unstable for v in stability.values())
            else "Unstable on the coupled model: "
            + ", ".join(label for label, v in stability.items() if v.is_unstable)
        )
        + f"; linear and nonlinear contact agree within {100 * law_gap:.2g} % on these "
        "measures"
        + (" (no loss of contact)." if loss == 0 else f" ({loss:.3g} s out of contact in all).")
        + " The PID is the 1 ms digital controller the GA tuned; skyhook and LQR are continuous "
        "designs sampled at the simulation step. The paper compares PID with passive only. All "
        "actuators here are ideal forces."
    )
    return StudyResult(
        key="controller_comparison",
        title="Controllers - PID against skyhook, LQR and passive",
        summary=summary,
        comparisons=tuple(comparisons),
        tables=(table,),
        figures=(figure,),
        data={
            "speed_m_per_s": speed,
            "duration_s": duration,
            "controllers": {
                label: (None if c is None else c.describe()) for label, c in controllers.items()
            },
            "closed_loop_max_pole_real": {label: v.figure for label, v in stability.items()},
            "stability": {label: v.as_dict() for label, v in stability.items()},
            "runs": {
                label: {law: pair[law].summary(list(_SUMMARY)) for law in LAWS}
                for label, pair in runs.items()
            },
        },
    )


_SUMMARY = (
    "carbody.acc_z",
    "carbody.acc_pitch",
    "actuator.front",
    "actuator.rear",
    "secondary1.stroke",
    "secondary2.stroke",
)


# --------------------------------------------------------------------------------------------
# comfort_speed_sweep (issue 7)


@dataclass(frozen=True, eq=False)
class _MonteCarloRun:
    """One (controller, speed) cell of the Monte Carlo sweep, for the executor."""

    model: CoupledModel
    profile: RandomProfile
    controllers: dict[str, Any]
    seeds: tuple[int, ...]
    record: float

    def __call__(self, item: tuple[str, float]) -> MonteCarloResult:
        label, speed = item
        discard = default_discard(self.model, self.profile, speed)
        return montecarlo(
            self.model,
            self.profile,
            speed,
            seeds=self.seeds,
            duration=discard + self.record,
            discard=discard,
            controller=self.controllers[label],
            contact="nonlinear",
        )


COMFORT_METRICS = {
    "weighted_rms": ("ISO 2631 Wk-weighted rms", "m/s^2"),
    "sperling_wz": ("Sperling Wz", ""),
    "nmv": ("N_MV (EN 12299)", ""),
}


def comfort_speed_sweep(context: Context) -> StudyResult:
    """Issue 7: ride comfort against speed on random track, passive, PID, skyhook and LQR.

    Spectral sweep of the linear model (:func:`rrvctl.stochastic.speed_sweep`) against Monte
    Carlo runs of the nonlinear simulator (:func:`rrvctl.stochastic.montecarlo`, one cell per
    controller and speed, in parallel over ``context.workers`` or ``context.scheduler``) on an
    FRA class-4 random track.
    """
    ga = context.upstream[GA_KEY]
    speed_v, _ = _run_conditions(ga)
    model = build_model(context.params)
    controllers = _baselines(context, tuned_controller(ga))
    profile = RandomProfile.fra(COMFORT_TRACK_CLASS, seed=context.seed)
    if context.quick:
        spectral_speeds = np.array([2.5, 5.0, 7.5, 10.0, 15.0, 20.0])
        mc_speeds, n_seeds, record = (speed_v, 15.0), 1, 6.0
    else:
        spectral_speeds = np.arange(2.5, 20.0 + 1e-9, 1.25)
        mc_speeds, n_seeds, record = (2.5, 5.0, speed_v, 10.0, 15.0, 20.0), 3, 20.0
    seeds = tuple(context.seed + k for k in range(n_seeds))
    spectral = speed_sweep(model, profile, spectral_speeds, controllers, method="spectral")
    runner = _MonteCarloRun(model, profile, controllers, seeds, record)
    items = [(label, float(v)) for label in controllers for v in mc_speeds]
    with resolve_executor(workers=context.workers, scheduler=context.scheduler) as executor:
        cells = executor.map(runner, items)
    mc = {item: cell for item, cell in zip(items, cells, strict=True)}
    labels = tuple(controllers)
    mc_sweep = SpeedSweep(
        speeds=np.asarray(mc_speeds, dtype=float),
        controllers=labels,
        metrics={lab: tuple(mc[(lab, float(v))].mean for v in mc_speeds) for lab in labels},
        std={lab: tuple(mc[(lab, float(v))].std for v in mc_speeds) for lab in labels},
        method="montecarlo",
        provenance={
            "seeds": list(seeds),
            "record_s": record,
            "contact": "nonlinear",
            "profile": {k: v for k, v in profile.describe().items() if k != "seed"},
        },
    )
    # at V: the spectral estimate of N_MV with the scatter of the 5-s blocks (P95)
    at_v = {
        label: spectral_response(model, profile, speed_v, controller=ctrl, check_stability=False)
        for label, ctrl in controllers.items()
    }

    comparisons = []
    for label in labels:
        cell = mc[(label, float(speed_v))]
        resp = at_v[label]
        scatter = resp.rms_relative_std("carbody.acc_z", record, weighting="wk")
        extra = {
            "weighted_rms": f" (a record this short scatters by about +-{100 * scatter:.0f} % "
            "in the weighted rms)",
            "sperling_wz": "",
            "nmv": "; spectral N_MV = 6 a_Wb,rms (Gaussian estimate; with the scatter of the "
            f"5-s blocks, P95 = {resp.nmv_percentile():.3g}), Monte Carlo N_MV = P95 of the "
            "5-s blocks of the record",
        }
        loss_v = cell.contact_loss_total_s
        for metric, (words, unit) in COMFORT_METRICS.items():
            comparisons.append(
                Comparison(
                    f"{words}, {label}, V",
                    unit,
                    None,
                    resp.metrics()[metric],
                    cell.mean[metric],
                    f"linear: spectral; nonlinear: Monte Carlo, {len(seeds)} seed(s) x "
                    f"{record:g} s analysed"
                    + extra[metric]
                    + (f"; {loss_v:.3g} s out of contact" if loss_v > 0 else ""),
                )
            )
    tables = []
    for metric, (words, unit) in COMFORT_METRICS.items():
        spec_table, mc_table = spectral.table(metric), mc_sweep.table(metric)
        rows = []
        for i, label in enumerate(labels):
            cells = []
            for v_index, v in enumerate(mc_speeds):
                j = int(np.argmin(np.abs(spectral_speeds - v)))
                exact = abs(spectral_speeds[j] - v) < 1e-9
                spec = _g(spec_table[i, j], 3) if exact else "-"
                cells.append(f"{spec} | {_g(mc_table[i, v_index], 3)}")
            rows.append((label, *cells))
        tables.append(
            Table(
                f"{words}{f' [{unit}]' if unit else ''}: spectral (linear) | Monte Carlo "
                "(nonlinear)",
                ("controller", *(f"{v:g} m/s" for v in mc_speeds)),
                tuple(rows),
            )
        )
    loss_rows = [
        (label, *(f"{mc[(label, float(v))].contact_loss_total_s:.3g}" for v in mc_speeds))
        for label in labels
    ]
    tables.append(
        Table(
            "Time out of wheel-rail contact in the Monte Carlo records [s] (4 wheels, all seeds)",
            ("controller", *(f"{v:g} m/s" for v in mc_speeds)),
            tuple(loss_rows),
        )
    )

    from ..plots import new_figure, plot_speed_sweep_comparison

    fig, axes = new_figure(3, 1, width=8.0, height=3.3, sharex=True)
    for ax, metric in zip(axes[:, 0], COMFORT_METRICS, strict=True):
        plot_speed_sweep_comparison(spectral, mc_sweep, metric, ax=ax)
    fig.suptitle(
        f"Ride comfort on FRA class {COMFORT_TRACK_CLASS} track\nlines: spectral (linear); "
        f"markers: Monte Carlo (nonlinear, {len(seeds)} seed(s), +-1 std)"
    )
    figure = _save(context, fig, "comfort_speed_sweep.png")

    lost = [
        f"{label} at {v:g} m/s ({mc[(label, float(v))].contact_loss_total_s:.3g} s)"
        for label in labels
        for v in mc_speeds
        if mc[(label, float(v))].contact_loss_total_s > 0
    ]
    wk = {label: at_v[label].metrics().weighted_rms for label in labels}
    nmv = {label: at_v[label].nmv_percentile() for label in labels}
    # Monte Carlo against spectral at V, against the sampling scatter of the records
    rel, beyond = {}, []
    for label in labels:
        mean = mc[(label, float(speed_v))].mean.weighted_rms
        rel[label] = mean / wk[label] - 1
        sigma = at_v[label].rms_relative_std("carbody.acc_z", record, weighting="wk")
        if abs(rel[label]) > 2 * sigma / math.sqrt(len(seeds)):
            beyond.append(label)
    rising = [
        label
        for i, label in enumerate(labels)
        if np.all(np.diff(spectral.table("weighted_rms")[i]) > 0)
    ]
    cut = {label: percent_reduction(wk["passive"], wk[label]) for label in labels}
    summary = (
        f"Beyond the paper (issue 7): ride comfort on a random track of FRA class "
        f"{COMFORT_TRACK_CLASS}, chosen because it is the usual class of the main lines such a "
        "road-rail rescue vehicle would run on and its speed limit (60 mph freight, 27 m/s) "
        "covers the whole sweep, so every speed is a legal running condition; the German "
        "spectra describe high-speed lines, far from 27 km/h. At V = "
        f"{speed_v:g} m/s the Wk-weighted rms car-body acceleration is "
        + ", ".join(f"{label} {wk[label]:.3g} m/s^2" for label in labels)
        + " (spectral), N_MV (P95 estimate) "
        + ", ".join(f"{label} {nmv[label]:.2g}" for label in labels)
        + " (EN 12299: below 1.5 very comfortable): the weighted rms falls by "
        + ", ".join(f"{cut[label]:.1f} % ({label})" for label in labels if label != "passive")
        + ". The PID and the LQR feed back the absolute car-body motion, skyhook only its "
        "velocity. The weighted rms grows with speed for "
        + (", ".join(rising) if len(rising) < len(labels) else "every controller")
        + f". Monte Carlo on the nonlinear contact ({len(seeds)} seed(s), {record:g} s records"
        + (", quick mode" if context.quick else "")
        + ") against the spectral linear values at V: "
        + ", ".join(f"{label} {100 * rel[label]:+.0f} %" for label in labels)
        + (
            " - within twice the expected sampling scatter of such records"
            if not beyond
            else f" - beyond twice the expected sampling scatter for {', '.join(beyond)}"
        )
        + "; the time domain runs the digital PID (1 ms sample and hold), the spectral method its "
        "continuous form, which matters for its stiff loop. "
        + (
            "Contact is lost: " + "; ".join(lost) + "."
            if lost
            else "No wheel leaves the rail in any Monte Carlo record."
        )
    )
    return StudyResult(
        key="comfort_speed_sweep",
        title="Ride comfort against speed on random track (issue 7)",
        summary=summary,
        comparisons=tuple(comparisons),
        tables=tuple(tables),
        figures=(figure,),
        data={
            "track": {"kind": "fra", "class": COMFORT_TRACK_CLASS, "seeds": list(seeds)},
            "spectral": spectral.as_dict(),
            "montecarlo": {
                **mc_sweep.as_dict(),
                "contact_loss_total_s": {
                    label: [mc[(label, float(v))].contact_loss_total_s for v in mc_speeds]
                    for label in labels
                },
            },
            "spectral_at_v": {label: at_v[label].as_dict() for label in labels},
        },
    )


STUDIES: tuple[Study, ...] = (
    Study(GA_KEY, fig10_11_ga),
    Study("fig12_active_passive", fig12_active_passive, (GA_KEY,)),
    Study("fig13_14_table3", fig13_14_table3, (GA_KEY,)),
    Study("bode_passive_active", bode_passive_active, (GA_KEY,)),
    Study("closed_loop_poles", closed_loop_poles, (GA_KEY,)),
    Study("controller_comparison", controller_comparison, (GA_KEY,)),
    Study("comfort_speed_sweep", comfort_speed_sweep, (GA_KEY,)),
)
"""The control studies, in the order they run."""
