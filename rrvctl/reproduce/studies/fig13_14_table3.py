"""Figs. 13-14 and Table 3 of the paper: the tuned PID at 0.8V, V and 1.2V, on the linear and
the nonlinear contact."""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "SpeedsResult", "compute", "render"]

from dataclasses import dataclass
from typing import Any

from ...excitation import surface_irregularity
from .._study import Comparison, Context, Study, StudyResult, Table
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
    surface_evaluations,
)

KEY = "fig13_14_table3"


def speed_words(factor: float) -> str:
    """``"0.8V"``, ``"V"``, ``"1.2V"``."""
    return "V" if factor == 1.0 else f"{factor:g}V"


@dataclass(frozen=True)
class SpeedsResult:
    """The numbers of the runs at the paper's three speeds.

    Parameters
    ----------
    speed, duration : float
        Speed V [m/s] and run time [s] of the tuning.
    evaluations : dict of float to dict
        By speed factor (0.8, 1, 1.2), per contact law the passive and the active run
        (:func:`rrvctl.tuning.tune.evaluate_controller`).
    """

    speed: float
    duration: float
    evaluations: dict[float, Any]


def compute(context: Context) -> SpeedsResult:
    """Run the vehicle passive and with the tuned PID at 0.8V, V and 1.2V."""
    speed, duration, evaluations = surface_evaluations(context, PAPER_TABLE3)
    return SpeedsResult(speed=speed, duration=duration, evaluations=evaluations)


def render(result: SpeedsResult, context: Context) -> StudyResult:
    """Table 3, the comparisons, Figs. 13-14 and the text."""
    speed, duration, evaluations = result.speed, result.duration, result.evaluations
    comparisons, rows = [], []
    for factor, ev in evaluations.items():
        at = speed_words(factor)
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
                    (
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
                    "",
                )
            )
        comparisons.append(
            Comparison(
                f"peak actuator force, {at}",
                "N",
                None,
                peak_force(ev["linear"].active),
                peak_force(ev["nonlinear"].active),
                "front or rear actuator",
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
                    "0: never leaves the band" if settled[name] == 0.0 else "",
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
                f"{lost_time(ev['nonlinear'].active):.3g}",
            )
        )
    table = Table(
        "Table 3 (columns corrected): peak acceleration reduction, paper | linear | nonlinear",
        ("speed", "km/h", "vertical", "pitch", "active contact loss [s]"),
        tuple(rows),
    )

    from ...plots import add_caption, new_figure, plot_runs

    # the figures stop where every response has died out (the runs go on to `duration`)
    end = min(duration, 2.0 * surface_irregularity().start / (0.8 * speed) + 2.0)

    def panels(names: list[str], title: str, file: str) -> str:
        """One row per signal, one column per speed: the active runs, linear and nonlinear."""
        fig, axes = new_figure(len(names), len(evaluations), width=13.0, height=2.9, sharex=True)
        for j, (factor, ev) in enumerate(evaluations.items()):
            gap = curve_gap(ev["linear"].active, ev["nonlinear"].active, names)
            results = {
                "linear contact": ev["linear"].active,
                f"nonlinear contact ({gap_words(gap)})": ev["nonlinear"].active,
            }
            groups = {label: j for label in results}
            plot_runs(results, names, styles=law_styles(groups), axes=list(axes[:, j]))
            axes[0, j].set_title(
                f"{speed_words(factor)} = {factor * speed:.1f} m/s ({factor * speed * 3.6:.0f} "
                "km/h)"
            )
            for ax in axes[:, j]:
                ax.set_xlim(0.0, end)
            # under the column, where no curve is (the same two entries for every row)
            axes[0, j].get_legend().remove()
            axes[-1, j].legend(
                loc="upper center", bbox_to_anchor=(0.5, -0.32), ncols=2, fontsize="x-small"
            )
        for row in axes:  # one scale per signal across the speeds
            lo = min(ax.get_ylim()[0] for ax in row)
            hi = max(ax.get_ylim()[1] for ax in row)
            for ax in row:
                ax.set_ylim(lo, hi)
        fig.suptitle(title)
        add_caption(
            fig,
            "Lines: linearised contact; circles: nonlinear Hertz contact, drawn sparsely "
            "because the curves coincide (the legend gives the largest difference relative to "
            "the peak). " + ZOH_CAPTION,
        )
        return save(context, fig, file)

    figures = (
        panels(
            list(ACC),
            "Fig. 13: car-body accelerations with the tuned PID at 0.8V, V, 1.2V",
            "fig13_accelerations_speeds.png",
        ),
        panels(
            ["actuator.front", "actuator.rear"],
            "Fig. 14: actuator forces of the tuned PID at 0.8V, V, 1.2V",
            "fig14_actuator_forces.png",
        ),
    )
    lin = {f: evaluations[f]["linear"].reduction_pct() for f in evaluations}
    trend = {name: lin[0.8][name] > lin[1.0][name] > lin[1.2][name] for name in ACC}
    forces = [peak_force(evaluations[f]["linear"].active) for f in evaluations]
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
        + "; the sizes differ for the reasons given under Fig. 12 (estimated vehicle and "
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
        comparison_note=(
            "Reductions: the paper's Table 3 with its column headers corrected (58 % vertical "
            "and 73 % pitch at V, as its text says). Peaks: Figs. 13-14 show them without "
            "numbers. Settling time: last exit from the paper's band (0.02 m/s^2, 0.002 "
            "rad/s^2), from the start of the run; the paper gives its times at V only and does "
            "not say from when it counts."
        ),
        comparisons=tuple(comparisons),
        tables=(table,),
        figures=figures,
        data=data,
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY,))
