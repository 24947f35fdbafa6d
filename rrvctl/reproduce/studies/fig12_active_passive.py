"""Fig. 12 of the paper: passive against active car-body accelerations at V, on the linear and
the nonlinear contact, with the gains of ``fig10_11_ga``."""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "ActivePassiveResult", "compute", "render"]

from dataclasses import dataclass
from typing import Any

from ...excitation import surface_irregularity
from .._study import Comparison, Context, Study, StudyResult
from ._common import gap_words, save
from ._control import (
    ACC,
    ACC_UNITS,
    ACC_WORDS,
    GA_KEY,
    LAWS,
    PAPER_SETTLING_S,
    PAPER_TABLE3,
    ZOH_CAPTION,
    curve_gap,
    law_styles,
    lost_time,
    peak_force,
    settling_note,
    surface_evaluations,
    wheelbase,
)

KEY = "fig12_active_passive"


@dataclass(frozen=True)
class ActivePassiveResult:
    """The numbers of the passive and active runs at V.

    Parameters
    ----------
    speed, duration : float
        Speed V [m/s] and run time [s] of the tuning.
    evaluation : dict
        Per contact law, the passive and the active run
        (:func:`rrvctl.tuning.tune.evaluate_controller`).
    arrival : float
        Time the dip reaches the leading wheel [s].
    passage : float
        Time it takes from the leading to the trailing wheel [s].
    """

    speed: float
    duration: float
    evaluation: dict[str, Any]
    arrival: float
    passage: float


def compute(context: Context) -> ActivePassiveResult:
    """Run the vehicle passive and with the tuned PID over the surface irregularity at V."""
    speed, duration, evaluations = surface_evaluations(context)
    evaluation = evaluations[1.0]
    return ActivePassiveResult(
        speed=speed,
        duration=duration,
        evaluation=evaluation,
        arrival=surface_irregularity().start / speed,
        passage=wheelbase(context) / speed,
    )


def render(result: ActivePassiveResult, context: Context) -> StudyResult:
    """The comparisons, the figure and the text of Fig. 12."""
    speed, duration, evaluation = result.speed, result.duration, result.evaluation
    arrival, passage = result.arrival, result.passage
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
                    "",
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
                    "0: the response never leaves the band" if lin == 0.0 else "",
                )
            )
    comparisons.append(
        Comparison(
            "peak actuator force, active",
            "N",
            None,
            peak_force(evaluation["linear"].active),
            peak_force(evaluation["nonlinear"].active),
            "front or rear actuator",
        )
    )
    comparisons.append(
        Comparison(
            "time out of wheel-rail contact, active, four wheels",
            "s",
            None,
            None,
            lost_time(evaluation["nonlinear"].active),
            "only the nonlinear contact can lose contact",
        )
    )

    from ...plots import add_caption, new_figure, plot_runs

    gaps = {
        run: curve_gap(
            getattr(evaluation["linear"], run), getattr(evaluation["nonlinear"], run), ACC
        )
        for run in ("passive", "active")
    }
    results, groups = {}, {}
    for run in ("passive", "active"):
        for law in LAWS:
            label = f"{run}, {law}" + (f" ({gap_words(gaps[run])})" if law == "nonlinear" else "")
            results[label] = getattr(evaluation[law], run)
            groups[label] = 7 if run == "passive" else 0
    fig, axes = new_figure(2, 1, width=8.0, height=3.0, sharex=True)
    plot_runs(results, list(ACC), styles=law_styles(groups), axes=list(axes[:, 0]))
    fig.suptitle(
        f"Fig. 12: car-body accelerations, passive and tuned PID, surface irregularity at "
        f"V = {speed:g} m/s"
    )
    add_caption(
        fig,
        "Lines: linearised contact; circles: nonlinear Hertz contact, the same run, drawn "
        "sparsely because the curves coincide (the legend gives the largest difference relative "
        "to the peak). " + ZOH_CAPTION,
        width=120,
    )
    figure = save(context, fig, "fig12_active_passive.png")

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
    loss = lost_time(evaluation["nonlinear"].active) + lost_time(evaluation["nonlinear"].passive)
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
        comparison_note=(
            "The paper plots the accelerations (Fig. 12) and the actuator forces (Fig. 14) "
            "without numbers; it gives the peak reductions (Table 3) and the settling times "
            "(Section 6.2). Settling time: " + settling_note(arrival, passage) + "."
        ),
        comparisons=tuple(comparisons),
        figures=(figure,),
        data={
            "speed_m_per_s": speed,
            "duration_s": duration,
            **{law: evaluation[law].as_dict() for law in LAWS},
        },
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY,))
