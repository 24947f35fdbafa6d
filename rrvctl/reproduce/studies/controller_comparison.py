"""Controllers compared on the surface irregularity at V: the tuned PID against skyhook, LQR and
passive, on the linear and the nonlinear contact (beyond the paper, which compares PID with
passive only). The controllers are those of
:func:`rrvctl.reproduce.studies._control.baselines`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ...controllers import closed_loop
from ...excitation import surface_irregularity
from ...linear import linearize
from ...metrics import percent_reduction
from ...model import build_model
from ...simulate import SimulationResult, simulate_both
from ...stability import Stability, classify_stability
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import save
from ._control import (
    GA_KEY,
    LAWS,
    SKYHOOK_GAINS,
    baselines,
    eigen,
    lost_time,
    peak_force,
    peak_stroke,
    run_conditions,
    tuned_controller,
)

__all__ = ["KEY", "STUDY", "ControllersResult", "compute", "render"]

KEY = "controller_comparison"

_SUMMARY = (
    "carbody.acc_z",
    "carbody.acc_pitch",
    "actuator.front",
    "actuator.rear",
    "secondary1.stroke",
    "secondary2.stroke",
)


def _stable_cell(stability: Stability) -> str:
    """The "stable" cell of a controller table: yes, marginal (undamped modes) or NO."""
    if stability.kind == "marginal":
        return f"marginal ({len(stability.marginal)} undamped)"
    return "yes" if stability.is_stable else "NO"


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
    stability : dict of str to Stability
        Stability of the closed loop on the coupled linear model, per controller (not
        passive).
    """

    speed: float
    duration: float
    controllers: dict[str, Any]
    runs: dict[str, dict[str, SimulationResult]]
    stability: dict[str, Stability]


def compute(context: Context) -> ControllersResult:
    """Run every controller on both contact laws; the closed-loop poles of each."""
    ga = context.upstream[GA_KEY]
    speed, duration = run_conditions(ga)
    model = build_model(context.params)
    controllers = baselines(context, tuned_controller(ga))
    excitation = surface_irregularity()
    runs = {
        label: simulate_both(model, excitation, speed=speed, duration=duration, controller=ctrl)
        for label, ctrl in controllers.items()
    }
    plant = linearize(model)  # every output: each controller picks its measurements
    stability = {
        label: classify_stability(eigen(closed_loop(plant, ctrl).A))
        for label, ctrl in controllers.items()
        if ctrl is not None
    }
    return ControllersResult(
        speed=speed, duration=duration, controllers=controllers, runs=runs, stability=stability
    )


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
        "Controllers on the surface irregularity at V (nonlinear contact)",
        (*header, "stable", "contact loss [s]"),
        tuple(rows),
    )

    from ...plots import add_caption, new_figure, plot_runs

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
    add_caption(
        fig,
        "Nonlinear Hertz contact; the linearised contact agrees with it within the percentage "
        "the text gives. The PID is the digital controller the GA tuned: its "
        "traces carry the fine staircase of its 1 ms zero-order hold, each force step jolting "
        "the car body. Skyhook and LQR are continuous designs, sampled at the simulation step.",
        width=120,
    )
    figure = save(context, fig, "controller_comparison.png")

    peak = {label: pair["linear"].peak["carbody.acc_z"] for label, pair in runs.items()}
    force = {
        label: peak_force(pair["linear"]) for label, pair in runs.items() if label != "passive"
    }
    red = {label: percent_reduction(peak["passive"], v) for label, v in peak.items()}
    lqr = controllers["LQR"]
    law_gap = max(
        abs(f(pair["nonlinear"]) / f(pair["linear"]) - 1)
        for pair in runs.values()
        for _, f in metrics.values()
        if f(pair["linear"]) > 0
    )
    loss = sum(lost_time(pair["nonlinear"]) for pair in runs.values())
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
        comparison_note=(
            "Beyond the paper (it compares PID with passive only). Peak: the largest absolute "
            f"value over the {duration:g} s run; rms: the root mean square over the whole "
            f"{duration:g} s run, the dip and the settling after it."
        ),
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


STUDY = Study(KEY, compute, render, requires=(GA_KEY,))
