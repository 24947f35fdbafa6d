"""Controllers compared on the surface irregularity at V, every one on the preset's real actuator
and sensors (beyond the paper, which compares its PID with passive only).

The engineering design (tuned by ``engineering_design``), complementary skyhook and the LQG
whose weights meet the actuator's limits
(:func:`rrvctl.reproduce.studies._control.real_controllers`) run in the simulator behind the
preset's servo, computation delay, force saturation and bump stops, on the linear and on the
nonlinear contact; their stability is that of the exact sampled loop
(:func:`rrvctl.digital.sampled_stability`). The paper's tuned PID appears only in its own
formulation (an ideal force on the true absolute displacement), labelled so; behind the real
actuator its sampled loop is judged too.
"""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "ControllersResult", "compute", "render"]

from dataclasses import dataclass
from typing import Any

from ...digital import sampled_stability
from ...excitation import surface_irregularity
from ...metrics import percent_reduction
from ...simulate import SimulationResult, simulate_both
from ...stability import format_spectral_radius
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import save
from ._control import (
    ENGINEERING_KEY,
    GA_KEY,
    LAWS,
    PAPER_LABEL,
    SKYHOOK_GAINS,
    TUNED_FROM,
    design_controller,
    engineering_settings,
    lost_time,
    paper_formulation,
    peak_force,
    peak_stroke,
    real_controllers,
    real_loop,
    run_conditions,
    tuned_baselines,
    tuned_controller,
)

KEY = "controller_comparison"

_SUMMARY = (
    "carbody.acc_z",
    "carbody.acc_pitch",
    "actuator.front",
    "actuator.rear",
    "secondary1.stroke",
    "secondary2.stroke",
)


@dataclass(frozen=True)
class ControllersResult:
    """The numbers of the controller comparison.

    Parameters
    ----------
    speed, duration : float
        Speed V [m/s] and run time [s] of the tuning.
    controllers : dict of str to controller or None
        By label; None for passive.
    runs : dict of str to dict of str to SimulationResult
        ``runs[label][law]``.
    stability : dict of str to dict
        :func:`rrvctl.digital.sampled_stability` of each controller's sampled loop (the real
        actuator; the ideal force for the paper's formulation).
    force_limit : float
        The actuator's force rating [N].
    lqg : dict
        The LQG's weight search (:meth:`rrvctl.baselines.LimitedLQG.as_dict`).
    paper_real : dict
        :func:`rrvctl.digital.sampled_stability` of the paper's PID behind the real actuator.
    """

    speed: float
    duration: float
    controllers: dict[str, Any]
    runs: dict[str, dict[str, SimulationResult]]
    stability: dict[str, dict[str, Any]]
    force_limit: float
    lqg: dict[str, Any]
    paper_real: dict[str, Any]


def compute(context: Context) -> ControllersResult:
    """Run every controller on both contact laws; the sampled-loop stability of each."""
    ga = context.upstream[GA_KEY]
    speed, duration = run_conditions(ga)
    loop = real_loop(context.params, engineering_settings(context.quick))
    design = design_controller(context.upstream[ENGINEERING_KEY], loop)
    real, lqg = real_controllers(loop, design)
    real.update(tuned_baselines(context.upstream[ENGINEERING_KEY]))
    actuator = loop.plant.actuator
    excitation = surface_irregularity()
    runs = {
        label: simulate_both(
            loop.model,
            excitation,
            speed=speed,
            duration=duration,
            controller=ctrl,
            actuator=actuator,
        )
        for label, ctrl in {"passive": None, **real}.items()
    }
    stability = {label: sampled_stability(loop.plant, ctrl) for label, ctrl in real.items()}
    # the paper's formulation: its digital PID on an ideal force (no servo, no delay)
    paper = tuned_controller(ga)
    runs[PAPER_LABEL] = simulate_both(
        loop.model, excitation, speed=speed, duration=duration, controller=paper, actuator="ideal"
    )
    ideal, paper_loop, _ = paper_formulation(loop, ga)
    stability[PAPER_LABEL] = sampled_stability(ideal, paper_loop)
    return ControllersResult(
        speed=speed,
        duration=duration,
        controllers={"passive": None, **real, PAPER_LABEL: paper},
        runs=runs,
        stability=stability,
        force_limit=float(actuator.force_limit),
        lqg=lqg.as_dict(),
        paper_real=sampled_stability(loop.plant, paper_loop),
    )


def _stable_cell(stability: dict[str, Any]) -> str:
    """The sampled loop's verdict and spectral radius."""
    return f"{stability['classification']} ({format_spectral_radius(stability['spectral_radius'])})"


def controller_styles(labels: list[str]) -> dict[str, dict[str, Any]]:
    """Line styles of the comparison figure, by label: passive wide and pale behind (a
    controller on it stays visible), the paper's formulation dashed grey, each controller a
    colour of its own and a GA-tuned baseline (:data:`TUNED_FROM`) its structure's, dash-dot."""
    styles: dict[str, dict[str, Any]] = {}
    for i, label in enumerate(labels):
        if label == PAPER_LABEL:
            styles[label] = {"color": "0.45", "ls": "--", "lw": 1.0}
        elif label == "passive":
            styles[label] = {"color": "0.2", "lw": 3.2, "alpha": 0.35}
        elif TUNED_FROM.get(label) in styles:
            styles[label] = {**styles[TUNED_FROM[label]], "ls": "-."}
        else:
            styles[label] = {"color": f"C{i}"}
    return styles


def render(result: ControllersResult, context: Context) -> StudyResult:
    """The comparisons, the table, the figure and the text."""
    speed, duration, controllers = result.speed, result.duration, result.controllers
    runs, stability = result.runs, result.stability
    metrics = {
        "peak vertical acceleration": ("m/s^2", lambda r: r.peak["carbody.acc_z"]),
        "peak pitch acceleration": ("rad/s^2", lambda r: r.peak["carbody.acc_pitch"]),
        "rms vertical acceleration": ("m/s^2", lambda r: r.rms["carbody.acc_z"]),
        "rms pitch acceleration": ("rad/s^2", lambda r: r.rms["carbody.acc_pitch"]),
        "peak actuator force": ("N", peak_force),
        "peak secondary stroke": ("m", peak_stroke),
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
                    "",
                )
            )
        rows.append(
            (
                label,
                *(f"{values[m][1]:.4g}" for m in metrics),
                "-" if label == "passive" else _stable_cell(stability[label]),
                f"{lost_time(pair['nonlinear']):.3g}",
            )
        )
    header = ("controller", *(f"{m} [{u}]" for m, (u, _) in metrics.items()))
    table = Table(
        f"Controllers on the surface irregularity at V = {speed:g} m/s (nonlinear contact); "
        "every controller but the paper's formulation behind the preset's actuator "
        f"({result.force_limit / 1e3:.3g} kN rating)",
        (*header, "sampled loop (spectral radius)", "contact loss [s]"),
        tuple(rows),
    )

    from ...plots import add_caption, new_figure, plot_runs

    results = {label: pair["nonlinear"] for label, pair in runs.items()}
    styles = controller_styles(list(results))
    fig, axes = new_figure(4, 1, width=10.0, height=2.4, sharex=True)
    panels = list(axes[:, 0])
    plot_runs(
        results,
        ["carbody.acc_z", "carbody.acc_pitch", "actuator.front", "actuator.rear"],
        styles=styles,
        axes=panels,
    )
    handles, names = panels[0].get_legend_handles_labels()
    panels[0].legend(
        handles,
        [name.replace(" (", "\n(") for name in names],
        fontsize="x-small",
        loc="upper left",
        bbox_to_anchor=(1.01, 1.0),
        title="controller",
    )
    fig.suptitle(f"Controllers on the surface irregularity at V = {speed:g} m/s (nonlinear)")
    add_caption(
        fig,
        "Nonlinear Hertz contact. Engineering design, complementary skyhook and LQG run behind "
        "the preset's actuator (servo, one sample of computation delay, force saturation, bump "
        "stops) on the accelerometers and stroke sensors"
        + (
            "; dash-dot: the same structure tuned by the engineering design's GA"
            if any(label in TUNED_FROM for label in results)
            else ""
        )
        + ". Wide pale grey: passive. Dashed grey: "
        "the paper's tuned PID in its own formulation (an ideal force on the true absolute "
        "displacement), not a system "
        f"that can be built (behind the real actuator its loop is "
        f"{result.paper_real['classification']}).",
        width=130,
    )
    figure = save(context, fig, "controller_comparison.png")

    peak = {label: pair["linear"].peak["carbody.acc_z"] for label, pair in runs.items()}
    force = {
        label: peak_force(pair["nonlinear"]) for label, pair in runs.items() if label != "passive"
    }
    red = {label: percent_reduction(peak["passive"], v) for label, v in peak.items()}
    law_gap = max(
        abs(f(pair["nonlinear"]) / f(pair["linear"]) - 1)
        for pair in runs.values()
        for _, f in metrics.values()
        if f(pair["linear"]) > 0
    )
    loss = sum(lost_time(pair["nonlinear"]) for pair in runs.values())
    lqg = result.lqg
    real = [label for label in result.controllers if label not in ("passive", PAPER_LABEL)]
    over = [label for label in real if force[label] > result.force_limit * (1 + 1e-9)]
    unstable = [label for label, s in stability.items() if s["classification"] != "stable"]
    summary = (
        f"On the surface irregularity at V = {speed:g} m/s, every controller behind the preset's "
        "actuator (servo, one sample of computation delay, force saturation, bump stops) on the "
        "accelerometers and stroke sensors, the peak car-body vertical acceleration falls by "
        + ", ".join(f"{red[label]:.0f} % ({label})" for label in real)
        + f"; complementary skyhook has the gains {SKYHOOK_GAINS[0]:.0e} N s/m and "
        f"{SKYHOOK_GAINS[1]:.0e} N s/rad, the LQG the acceptable force "
        f"{lqg['acceptable_force_N'] / 1e3:.3g} kN and stroke {20 * lqg['stroke_scale']:.3g} mm "
        "that its weight search chose to meet the actuator's limits"
        + ("" if lqg["meets"] else f" (it still violates: {', '.join(lqg['failed'])})")
        + ". Peak actuator forces: "
        + ", ".join(f"{label} {force[label] / 1e3:.2g} kN" for label in real)
        + (
            f", all within the {result.force_limit / 1e3:.3g} kN rating"
            if not over
            else f"; above the {result.force_limit / 1e3:.3g} kN rating: {', '.join(over)}"
        )
        + ". The engineering design is tuned for Wb comfort on random track over the speed "
        "range (the comfort sweep and the engineering design), not for this dip. "
        + (
            "Every sampled loop is stable"
            if not unstable
            else "Not stable in the sampled loop: " + ", ".join(unstable)
        )
        + f"; linear and nonlinear contact agree within {100 * law_gap:.2g} % on these measures"
        + (" (no loss of contact)." if loss == 0 else f" ({loss:.3g} s out of contact in all).")
        + f' The paper\'s PID is shown only in its own formulation, "{PAPER_LABEL}": '
        f"{red[PAPER_LABEL]:.0f} % with {force[PAPER_LABEL] / 1e3:.2g} kN from an ideal force "
        "acting at once on a displacement no sensor measures; behind the real actuator its "
        f"sampled loop is {result.paper_real['classification']} (spectral radius "
        f"{format_spectral_radius(result.paper_real['spectral_radius'])}). The paper compares "
        "PID with passive only."
    )
    return StudyResult(
        key="controller_comparison",
        title="Controllers on the real actuator - engineering design, skyhook, LQG, passive",
        summary=summary,
        comparisons=tuple(comparisons),
        comparison_note=(
            "Beyond the paper (it compares PID with passive only). Peak: the largest absolute "
            f"value over the {duration:g} s run; rms: the root mean square over the whole "
            f"{duration:g} s run, the dip and the settling after it. Linear and nonlinear: the "
            "linearised and the Hertz contact, both behind the real actuator."
        ),
        tables=(table,),
        figures=(figure,),
        data={
            "speed_m_per_s": speed,
            "duration_s": duration,
            "force_limit_n": result.force_limit,
            "controllers": {
                label: (None if c is None else c.describe()) for label, c in controllers.items()
            },
            "actuator": {
                label: "ideal force" if label == PAPER_LABEL else "preset"
                for label in controllers
                if label != "passive"
            },
            "lqg_weight_search": lqg,
            "sampled_stability": stability,
            "paper_pid_real_actuator_stability": result.paper_real,
            "runs": {
                label: {law: pair[law].summary(list(_SUMMARY)) for law in LAWS}
                for label, pair in runs.items()
            },
        },
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY, ENGINEERING_KEY))
