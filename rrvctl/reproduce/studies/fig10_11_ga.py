"""Figs. 10-11 and Table 2 of the paper: the GA tuning of the PID gains.

Tunes ``u1`` then ``u2`` (with the tuned ``u1`` in the loop) with the paper's GA on the reduced
linear closed loop (:func:`rrvctl.tuning.tune.tune`), runs the crossover-fraction study of each
channel (:func:`rrvctl.tuning.studies.crossover_study`, Fig. 10), re-evaluates the tuned
controller's cost (Eq. 11) on the full linear and nonlinear models, and tries the paper's own
Table 2 gains on this vehicle. Every other control study builds on this one's gains
(:func:`rrvctl.reproduce.studies._control.tuned_controller`).
"""

from __future__ import annotations

__all__ = [
    "KEY",
    "STUDY",
    "GAResult",
    "compute",
    "off_scale_generations",
    "render",
    "tune_settings",
]

import dataclasses
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...controllers import PAPER_GAINS, PIDSuspension, closed_loop
from ...excitation import surface_irregularity
from ...linear import linearize
from ...model import build_model
from ...simulate import SimulationResult, simulate_both
from ...tuning.ga import GASettings
from ...tuning.studies import DEFAULT_FRACTIONS, CrossoverStudy, crossover_study
from ...tuning.tune import PAPER_CROSSOVER_FRACTIONS, TuneResult, TuneSettings, tune
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import run_options, save
from ._control import (
    ACC,
    ACC_UNITS,
    ACC_WORDS,
    COST_UNITS,
    GA_KEY,
    LAWS,
    channel_cost,
    eigen,
    lost_time,
    peak_force,
    pole_data,
    unstable_pole,
)

KEY = GA_KEY

QUICK_GENERATIONS = 15
"""GA generations of ``fig10_11_ga`` in quick mode (the paper: 100)."""
QUICK_CROSSOVER_GENERATIONS = 8
"""GA generations of each crossover-fraction run in quick mode."""
CROSSOVER_SEEDS_FULL = 3
"""Seeds per crossover fraction in full mode (the paper ran one; the spread is the point)."""

NEAR_BOUND = 1.3
"""A gain above ``upper / NEAR_BOUND`` counts as at the upper bound of the search."""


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
    """What :func:`~rrvctl.reproduce.studies._control.tuned_controller` needs to rebuild
    ``controller`` exactly."""
    return {
        "measured": controller.measured,
        "derivative_time_constant_s": controller.bounce.derivative_time_constant,
        "sample_time_s": controller.sample_time,
        "actuator_time_constant_s": controller.actuator_time_constant,
        "force_limit_n": controller.force_limit,
    }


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


def off_scale_generations(mean_history: Any, history: Any) -> int:
    """Generations whose mean cost lies beyond the plotted range of Fig. 11 (three decades
    above the largest best cost, :func:`rrvctl.plots.plot_ga_convergence`)."""
    mean = np.asarray(mean_history, dtype=float)
    return int(np.count_nonzero(mean >= 1e3 * float(np.max(history))))


def _penalty_text(result: TuneResult, settings: TuneSettings) -> str:
    """What the GA reports of its penalised candidates, per channel, in words."""
    parts, off = [], []
    for channel, ch in result.channels.items():
        parts.append(f"{channel} {ch.ga.n_penalised} of {ch.ga.n_evaluations}")
        k = off_scale_generations(ch.ga.mean_history, ch.ga.history)
        if k:
            off.append(f"{k} generation(s) of {channel}")
    text = (
        "The GA counted penalised evaluations (unstable or failed candidates, cost "
        f"{settings.ga.penalty:.0e}): " + ", ".join(parts) + "."
    )
    if off:
        text += (
            " The population mean of "
            + " and ".join(off)
            + " is beyond the plotted range, lifted by penalised members: the triangles on the "
            "top edge of Fig. 11 mark them, with their values."
        )
    return text


@dataclass(frozen=True)
class GAResult:
    """The numbers of the GA tuning.

    Parameters
    ----------
    settings : TuneSettings
        The tuning's settings (the paper's Table 1, fewer generations when quick).
    tune : TuneResult
        The tuned controller, per channel its gains, cost and GA history.
    runs : dict of str to SimulationResult
        The tuned controller on the full model, per contact law.
    crossover : dict of str to CrossoverStudy
        Fig. 10 per channel.
    seeds : tuple of int
        Seeds of the crossover study.
    crossover_generations : int
        Generations of each crossover-study run.
    paper_worst_pole : complex
        Closed-loop pole of largest real part with the paper's Table 2 gains [1/s].
    paper_runs : dict of str to SimulationResult
        The paper's gains on the full model, per contact law.
    """

    settings: TuneSettings
    tune: TuneResult
    runs: dict[str, SimulationResult]
    crossover: dict[str, CrossoverStudy]
    seeds: tuple[int, ...]
    crossover_generations: int
    paper_worst_pole: complex
    paper_runs: dict[str, SimulationResult]


def compute(context: Context) -> GAResult:
    """Tune, run the crossover study, and try the paper's gains."""
    params = context.params
    settings = tune_settings(context.quick)
    result = tune(
        params, settings=settings, progress=context.progress, check=False, **run_options(context)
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
        actuator="ideal",  # the paper's formulation: an ideal force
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
    paper_poles = eigen(closed_loop(plant, paper).A)
    worst = unstable_pole(paper_poles)
    paper_runs = simulate_both(
        model,
        excitation,
        speed=speed,
        duration=duration,
        controller=paper,
        actuator="ideal",
        raise_on_failure=False,
    )

    return GAResult(
        settings=settings,
        tune=result,
        runs=runs,
        crossover=studies,
        seeds=seeds,
        crossover_generations=generations,
        paper_worst_pole=worst,
        paper_runs=paper_runs,
    )


def render(res: GAResult, context: Context) -> StudyResult:
    """Figs. 10-11, Table 2, the GA runs, the comparisons and the text."""
    settings, result, runs, studies = res.settings, res.tune, res.runs, res.crossover
    seeds, generations, worst, paper_runs = (
        res.seeds,
        res.crossover_generations,
        res.paper_worst_pole,
        res.paper_runs,
    )
    controller = result.controller
    speed, duration = settings.speed, settings.duration

    # figures
    from ...plots import new_figure, plot_crossover_study, plot_ga_convergence

    fig, axes = new_figure(1, 2, width=11.0, height=4.0)
    for ax, channel in zip(axes[0], ("u1", "u2"), strict=True):
        plot_crossover_study(
            studies[channel], ax=ax, paper_fraction=PAPER_CROSSOVER_FRACTIONS[channel]
        )
    fig.suptitle(
        f"Fig. 10: crossover fraction ({len(seeds)} seed(s) x {generations} generations per "
        f"fraction, population {settings.ga.population_size})"
    )
    figures = [save(context, fig, "fig10_crossover.png")]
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
    figures.append(save(context, fig, "fig11_ga_convergence.png"))

    # Table 2 and the GA runs
    lower, upper = settings.lower, settings.upper
    rows, at_upper = [], []
    for channel in ("u1", "u2"):
        gains = result.channels[channel].gains
        for k, name in enumerate(("kp", "ki", "kd")):
            ours = getattr(gains, name)
            near = ours > upper[k] / NEAR_BOUND
            if near:
                at_upper.append(f"{channel} {name.capitalize()} {ours / upper[k]:.2f}")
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
        costs = {law: channel_cost(runs[law], channel, integral) for law in LAWS}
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
                "the paper plots it (Fig. 12) without a number; see the Fig. 12 section",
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
            f"{abs(worst.imag):.3g}j 1/s, natural frequency |p|/2pi = "
            f"{abs(worst) / (2 * np.pi):.2f} Hz (damped frequency Im p/2pi = "
            f"{abs(worst.imag) / (2 * np.pi):.2f} Hz), damping ratio "
            f"{-worst.real / abs(worst):.3f}; poles are a property of the linearisation",
        )
    )
    paper_note = []
    for law in LAWS:
        r = paper_runs[law]
        if not r.success:
            paper_note.append(f"{law}: {r.message}")
        elif law == "nonlinear" and lost_time(r) > 0:
            paper_note.append(
                "nonlinear: bounded only by loss of wheel-rail contact "
                f"({lost_time(r):.2f} s out of contact over the four wheels in {duration:g} s), "
                "actuator force up to "
                f"{peak_force(r) / 1e3:.0f} kN: a limit cycle, not a working suspension"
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
    costs = {(c, law): channel_cost(runs[law], c, integral) for c in ("u1", "u2") for law in LAWS}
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
        f"gains at the upper bound of the search (the table's note; a fraction of the bound, "
        f"each above 1/{NEAR_BOUND:g}): {', '.join(at_upper)}. With an ideal force actuator "
        "and a cost on displacement alone, a stiffer, more damped spring to the inertial "
        "frame is always better, so the GA runs to the bounds instead of the paper's "
        "interior optimum"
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
        f"one they are unstable (a pole pair of natural frequency {abs(worst) / (2 * np.pi):.2f} "
        f"Hz with real part {worst.real:+.2f} 1/s, as in the pole study), so Table 2 cannot be "
        "compared gain by gain.\n\n"
        + fig10_text
        + " Fig. 11: the best cost falls in steps over the generations and the mean stays "
        f"above it. {_penalty_text(result, settings)} The tuned loop's u2 cost on the full "
        f"linear model is {faithful:+.2f} % from the "
        "GA's value on the reduced 100 Hz plant (u1's GA value was taken with u2 passive, so "
        "it is not comparable), and the nonlinear contact changes the costs by at most "
        f"{nonlinear_change:.2g} %"
        + (
            " (no loss of contact on this input)."
            if lost_time(runs["nonlinear"]) == 0
            else f" ({lost_time(runs['nonlinear']):.3g} s out of contact)."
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
            "unstable_pole": pole_data(worst),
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


STUDY = Study(KEY, compute, render)
