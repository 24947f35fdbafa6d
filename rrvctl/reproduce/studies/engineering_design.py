"""An engineering design on the same vehicle (beyond the paper): the paper's formulation against
the engineering GA design, complementary skyhook and LQG (each with fixed weights and tuned by
the design's own GA), all judged in the exact sampled loop.

Every controller is judged in the loop that runs (:func:`rrvctl.tuning.engineering.loop_report`:
plant ZOH, actuator servo, computation delay, discrete controller): Wb comfort on FRA class 4
track against speed, 3-sigma and quasi-static stroke, actuator force, sampled-loop margins; the
dip of the paper's Fig. 4 in the nonlinear simulator; and the robustness to +-20 % car-body
mass. The paper's tuned PID is shown twice: in its own formulation (an ideal force, the true
absolute displacement measured) and behind the preset's real actuator.
"""

from __future__ import annotations

__all__ = ["KEY", "QUICK_GENERATIONS", "STUDY", "EngineeringResult", "compute", "render"]

import dataclasses
from dataclasses import dataclass
from typing import Any

from ...exceptions import RrvctlError
from ...excitation import surface_irregularity
from ...parameters import scale_carbody_mass
from ...simulate import simulate
from ...tuning.engineering import loop_report, tune_engineering
from ...tuning.lqg import tune_lqg
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import change_cell, change_words, run_options, save, worse_than
from ._control import (
    COMFORT_ENDS,
    GA_KEY,
    PAPER_LABEL,
    QUICK_ENGINEERING_GENERATIONS,
    SIDE_EFFECT_AMPLIFICATION,
    SKYHOOK_GAINS,
    TUNED_LABELS,
    engineering_settings,
    failed_checks,
    paper_formulation,
    random_track_side_effects,
    real_controllers,
    real_loop,
    run_conditions,
    worst_reduction,
)

KEY = "engineering_design"

QUICK_GENERATIONS = QUICK_ENGINEERING_GENERATIONS
"""GA generations per channel of the engineering design in quick mode (100 in full)."""

MASS_FACTORS = (0.8, 1.2)
"""Car-body mass factors of the robustness check (the pitch inertia scaled alike, as by a
change of load)."""

_ENDS = COMFORT_ENDS

DIP_QUANTITIES = {
    "peak_acc_z": "peak car-body vertical acceleration [m/s^2]",
    "peak_acc_pitch": "peak pitch acceleration [rad/s^2]",
    "rms_acc_pitch": "rms pitch acceleration [rad/s^2]",
    "peak_bogie_acc_z": "peak bogie vertical acceleration [m/s^2]",
}
"""What the dip table shows of each run, each better lower (the header of its column)."""

SPECTRAL_WORDS = {
    "carbody.acc_z": "centre vertical",
    "carbody.acc_pitch": "pitch",
    "carbody.acc_front": "front bolster",
    "carbody.acc_rear": "rear bolster",
    "carbody.acc_front_end": "front end",
    "carbody.acc_rear_end": "rear end",
}
"""The car-body accelerations of :func:`loop_report`'s comfort, in words."""

_DIP_WORDS = {k: v.rsplit(" [", 1)[0] for k, v in DIP_QUANTITIES.items()}


@dataclass(frozen=True)
class EngineeringResult:
    """The numbers of the study.

    Parameters
    ----------
    design : dict
        ``EngineeringResult.as_dict()`` of the engineering GA.
    reports : dict of str to dict
        Per controller label, its :func:`loop_report` on the preset's vehicle.
    robustness : dict of str to dict of float to dict
        Per controller label and car-body mass factor, its :func:`loop_report`.
    dip : dict of str to dict
        Per label, the nonlinear dip run's peak car-body vertical, pitch and bogie vertical
        accelerations [m/s^2, rad/s^2], rms pitch acceleration [rad/s^2] and peak force [N]
        (or the failure message).
    speed : float
        Speed of the dip run [m/s] (the paper's V).
    side_effects : dict of str to dict
        Per controller on the real actuator, what it does on the random track to what its
        cost does not weigh (:func:`random_track_side_effects`: bogie acceleration, the
        third octaves where a car-body end is amplified).
    tuned : dict of str to dict
        Per label of :data:`TUNED_LABELS`, the controller's ``controller_ss`` and force limit
        [N], from which the studies after this one rebuild it
        (:func:`rrvctl.reproduce.studies._control.tuned_baselines`).
    """

    design: dict[str, Any]
    reports: dict[str, dict[str, Any]]
    robustness: dict[str, dict[float, dict[str, Any]]]
    dip: dict[str, dict[str, Any]]
    speed: float
    side_effects: dict[str, dict[str, Any]]
    tuned: dict[str, dict[str, Any]] = dataclasses.field(default_factory=dict)


def _dip_run(model, controller, actuator, speed, duration) -> dict[str, Any]:
    try:
        run = simulate(
            model,
            surface_irregularity(),
            speed=speed,
            duration=duration,
            controller=controller,
            actuator=actuator,
        )
    except RrvctlError as err:
        return {"failed": str(err)}
    out = {
        "peak_acc_z": float(run.peak["carbody.acc_z"]),
        "peak_acc_pitch": float(run.peak["carbody.acc_pitch"]),
        "rms_acc_pitch": float(run.rms["carbody.acc_pitch"]),
        "peak_bogie_acc_z": float(max(run.peak["bogie1.acc_z"], run.peak["bogie2.acc_z"])),
    }
    if controller is not None:
        out["peak_force"] = float(max(run.peak["actuator.front"], run.peak["actuator.rear"]))
    return out


def compute(context: Context) -> EngineeringResult:
    """Tune the engineering design, build the baselines, judge everyone in the sampled loop."""
    params = context.params
    settings = engineering_settings(context.quick)
    design = tune_engineering(params, settings=settings, **run_options(context))
    tuned = {
        "skyhook": tune_engineering(
            params, settings=dataclasses.replace(settings, structure="skyhook"),
            **run_options(context),
        ),
        "lqg": tune_lqg(params, settings=settings, **run_options(context)),
    }  # fmt: skip
    loop = real_loop(params, settings)
    controllers, lqg = real_controllers(loop, design.controller)
    controllers.update({TUNED_LABELS[k]: r.controller for k, r in tuned.items()})
    reports = {label: loop.report(ctrl) for label, ctrl in controllers.items()}
    reports["LQG"]["weight_search"] = lqg.as_dict()
    # what each search found, and how far from its bounds (a design on a bound is a finding)
    reports[TUNED_LABELS["skyhook"]]["tuned"] = {
        ch: {"kp": float(r.gains.kp)} for ch, r in tuned["skyhook"].channels.items()
    } | {
        "highpass_hz": tuned["skyhook"].controller.description.get("highpass_hz"),
        "bound_distance_decades": tuned["skyhook"].bound_proximity,
    }
    reports[TUNED_LABELS["lqg"]]["tuned"] = {
        "genes": dict(tuned["lqg"].genes),
        "bound_distance_decades": tuned["lqg"].bound_proximity,
    }
    ga = context.upstream[GA_KEY]
    ideal, paper, limits = paper_formulation(loop, ga)
    reports[PAPER_LABEL] = loop_report(
        ideal, paper, settings=limits, wheel_positions=loop.wheel_positions
    )
    reports["paper's PID, real actuator"] = loop.report(paper)
    robustness: dict[str, dict[float, dict[str, Any]]] = {label: {} for label in controllers}
    for factor in MASS_FACTORS:
        varied = real_loop(scale_carbody_mass(params, factor), settings)
        for label, ctrl in controllers.items():
            robustness[label][factor] = varied.report(ctrl)
    speed, duration = run_conditions(ga)
    actuator = loop.plant.actuator
    dip = {"passive": _dip_run(loop.model, None, actuator, speed, duration)}
    for label, ctrl in controllers.items():
        dip[label] = _dip_run(loop.model, ctrl, actuator, speed, duration)
    stable = {
        label: ctrl
        for label, ctrl in controllers.items()
        if reports[label]["sampled_stability"]["classification"] == "stable"
    }
    side = random_track_side_effects(loop, stable)
    handed = {
        TUNED_LABELS[k]: {
            "controller_ss": r.controller.as_dict(),
            "force_limit_N": r.controller.force_limit,
        }
        for k, r in tuned.items()
    }
    return EngineeringResult(design.as_dict(), reports, robustness, dip, speed, side, handed)


_worst_reduction = worst_reduction


def _margin_cell(report: dict[str, Any]) -> str:
    margins = report.get("margins") or {}
    if "error" in margins:
        return "-"
    cells = []
    for ch in ("u1", "u2"):
        m = margins.get(ch)
        if m:
            cells.append(f"{m['gain_margin_db']:.3g} dB / {m['phase_margin_deg']:.3g} deg")
    return ", ".join(cells) or "-"


def _sensitivity_cell(report: dict[str, Any]) -> str:
    """The sensitivity peaks ``Ms = max |1 / (1 + L)|`` of the two channels: above 1, the
    loop amplifies the disturbances of a band (the waterbed effect)."""
    margins = report.get("margins") or {}
    if "error" in margins:
        return "-"
    cells = [
        f"{margins[ch]['sensitivity_peak']:.2g}"
        for ch in ("u1", "u2")
        if margins.get(ch) and margins[ch].get("sensitivity_peak") is not None
    ]
    return ", ".join(cells) or "-"


def _meets_cell(report: dict[str, Any]) -> str:
    """``yes``, or ``no:`` and the constraints the loop violates."""
    failed = failed_checks(report)
    return "yes" if not failed and report.get("feasible") else "no: " + ", ".join(failed)


def _spectral_worse(rep: dict[str, Any], speeds: list[float]) -> str:
    """The car-body accelerations whose Wb rms the loop raises above passive at some speed,
    each at its worst speed: ``"pitch +12 % at 30 m/s"``, ``"none"`` (``-``: not stable)."""
    red = (rep.get("comfort") or {}).get("reduction_pct")
    if not red:
        return "-"
    cells = []
    for name, words in SPECTRAL_WORDS.items():
        if name not in red:
            continue
        k = min(range(len(speeds)), key=lambda i: red[name][i])
        if red[name][k] < -0.5:
            cells.append(f"{words} {-red[name][k]:+.0f} % at {speeds[k]:g} m/s")
    return ", ".join(cells) or "none"


def _bogie_cell(side: dict[str, Any] | None, speeds: list[float]) -> str:
    """The bogies' r.m.s. vertical acceleration against passive at the speed of the largest
    increase (or of the smallest decrease): ``"+8 % at 5 m/s, worse"``."""
    if not side or "bogie_change_pct" not in side:
        return "-"
    change = side["bogie_change_pct"]
    k = max(range(len(speeds)), key=lambda i: change[i])
    verdict = "worse" if change[k] > 0.5 else "better" if change[k] < -0.5 else "the same"
    return f"{change[k]:+.0f} % at {speeds[k]:g} m/s, {verdict}"


def _bands_cell(side: dict[str, Any] | None) -> str:
    """The third octaves a loop amplifies at a car-body end, runs of adjacent bands joined:
    ``"4-10 Hz (up to 1.15x at 15 m/s)"``, ``"none"``, ``-`` (not evaluated)."""
    if not side or "amplified_bands" not in side:
        return "-"
    bands = side["amplified_bands"]
    if not bands:
        return "none"
    runs: list[list[dict[str, Any]]] = []
    for band in bands:
        if runs and band["centre_hz"] / runs[-1][-1]["centre_hz"] < 10**0.15:  # adjacent
            runs[-1].append(band)
        else:
            runs.append([band])
    cells = []
    for run in runs:
        top = max(run, key=lambda b: b["ratio"])
        lo, hi = run[0]["centre_hz"], run[-1]["centre_hz"]
        where = f"{lo:.2g} Hz" if lo == hi else f"{lo:.2g}-{hi:.2g} Hz"
        cells.append(f"{where} (up to {top['ratio']:.2f}x at {top['speed_m_per_s']:g} m/s)")
    return ", ".join(cells)


def _tuned_words(result: EngineeringResult, pid_worst: float | None) -> str:
    """The baselines tuned with the PID's effort (:data:`TUNED_LABELS`): their worst-end Wb
    reduction at the worst speed against the PID's, and whether they meet the limits."""
    parts = []
    for structure, label in TUNED_LABELS.items():
        rep = result.reports.get(label)
        if rep is None:
            continue
        worst = _worst_reduction(rep)
        failed = failed_checks(rep)
        limits = (
            "meets every limit"
            if not failed and rep.get("feasible")
            else ("violates: " + ", ".join(failed) if failed else "is not feasible")
        )
        level = f"{worst:.0f} %" if worst is not None else "no reduction (not stable)"
        parts.append(
            f"{'complementary skyhook' if structure == 'skyhook' else 'the LQG'} "
            f"{level} and {limits}"
        )
    if not parts:
        return ""
    against = f" (the PID: {pid_worst:.0f} %)" if pid_worst is not None else ""
    return (
        "Tuned by the same GA, refinement, cost and limits as the PID, with the same seed "
        "(rrvctl tune --structure skyhook and --structure lqg), the baselines reach, at the "
        f"worse car-body end at its worst speed{against}: " + "; ".join(parts) + ". "
    )


def _trade_words(result: EngineeringResult, eng: dict[str, Any], speeds: list[float]) -> str:
    """What the engineering design makes better and what it makes worse than passive: on
    the dip and in the spectral Wb rms of the car body."""
    run, ref = result.dip.get("engineering design", {}), result.dip.get("passive", {})
    if "failed" in run or "failed" in ref or not run or not ref:
        dip = ""
    else:
        dip = (
            "On the dip, against passive, the engineering design changes "
            + "; ".join(
                "the {} by {} ({})".format(_DIP_WORDS[k], *change_words(run[k], ref[k]).split(", "))
                for k in DIP_QUANTITIES
            )
            + ". "
        )
    worse = _spectral_worse(eng, speeds)
    spectral = (
        f"On the random track it raises the Wb rms of the car body's {worse} above passive. "
        if worse not in ("none", "-")
        else ""
    )
    side = result.side_effects.get("engineering design")
    bogie = _bogie_cell(side, speeds)
    random = (
        f"On the random track its bogies' r.m.s. vertical acceleration changes by {bogie} "
        f"than passive; it amplifies a car-body end's Wb acceleration in the third octaves "
        f"{_bands_cell(side)}. "
        if bogie != "-"
        else ""
    )
    bias = eng.get("sensor_bias")
    held = (
        f"A {bias['accelerometer_bias_m_s2'] / 9.80665e-3:.3g} mg bias on its accelerometers "
        f"holds {1e3 * bias['steady_stroke_m']:.2g} mm of stroke and "
        f"{1e-3 * bias['steady_force_n']:.2g} kN of force at the worst signs "
        f"({100 * bias['stroke_fraction_of_limit']:.0f} % and "
        f"{100 * bias['force_fraction_of_rating']:.0f} % of the limits). "
        if bias
        else ""
    )
    ms = _sensitivity_cell(eng)
    band = (
        f"Its sensitivity peaks Ms (u1, u2) {ms}: above 1 the loop amplifies the disturbances "
        "of a band near its crossover rather than reducing them. "
        if ms != "-"
        else ""
    )
    return dip + spectral + random + held + band


def _share(value: float, fraction: float) -> str:
    """``"2.24 (4.5 %)"``: a value and its fraction of a limit."""
    return f"{value:.3g} ({100 * fraction:.1f} %)"


def _fmt(value: Any, scale: float = 1.0, digits: str = ".3g") -> str:
    if value is None:
        return "-"
    return format(scale * float(value), digits)


def render(result: EngineeringResult, context: Context) -> StudyResult:
    """Tables of comfort against speed, stroke, force, margins, robustness and the dip."""
    speeds = result.design["speeds_m_per_s"]
    rows = []
    for label, rep in result.reports.items():
        stable = rep["sampled_stability"]["classification"]
        red = (rep.get("comfort") or {}).get("reduction_pct")
        per_speed = (
            [f"{min(red[n][i] for n in _ENDS):.0f} %" for i in range(len(speeds))]
            if red
            else ["-"] * len(speeds)
        )
        rows.append(
            (
                label,
                stable,
                *per_speed,
                _fmt(max(rep["stroke_3sigma_m"]), 1e3) if rep.get("stroke_3sigma_m") else "-",
                _fmt(max(rep["gradient_stroke_m"]), 1e3) if rep.get("gradient_stroke_m") else "-",
                _fmt(max(rep["force_peak_n"]), 1e-3) if rep.get("force_peak_n") else "-",
                _margin_cell(rep),
                _sensitivity_cell(rep),
                _meets_cell(rep),
                _spectral_worse(rep, speeds),
                _bogie_cell(result.side_effects.get(label), speeds),
                _bands_cell(result.side_effects.get(label)),
            )
        )
    comfort = Table(
        "Every controller in the sampled loop that runs: Wb reduction at the worse car-body end "
        "(x = +-L/2) on FRA class 4 track, stroke, force, margins, and what it makes worse: "
        "the Wb rms of a car-body point, the bogies' rms acceleration, the third octaves it "
        "amplifies (those two not evaluated, -, for a loop that is unstable or not on the real "
        "actuator)",
        (
            "controller",
            "sampled loop",
            *(f"{v:g} m/s" for v in speeds),
            "3-sigma stroke [mm]",
            "quasi-static stroke [mm]",
            "force peak [kN]",
            "margins u1, u2",
            "Ms u1, u2 (above 1: amplifies a band)",
            "meets constraints",
            "worse than passive (Wb rms)",
            "bogie acceleration rms vs passive (worst speed)",
            f"third octaves amplified at a car-body end (Wb rms > "
            f"{SIDE_EFFECT_AMPLIFICATION:g} x passive)",
        ),
        tuple(rows),
    )
    bias_rows = []
    for label, rep in result.reports.items():
        bias = rep.get("sensor_bias")
        if not bias:
            bias_rows.append((label, "-", "-", "-"))
            continue
        within = (
            "yes"
            if bias["budget_fraction"] is None
            or max(bias["stroke_fraction_of_limit"], bias["force_fraction_of_rating"])
            <= bias["budget_fraction"]
            else "no"
        )
        bias_rows.append(
            (
                label,
                _share(1e3 * bias["steady_stroke_m"], bias["stroke_fraction_of_limit"]),
                _share(1e-3 * bias["steady_force_n"], bias["force_fraction_of_rating"]),
                within,
            )
        )
    some_bias = next(
        (r["sensor_bias"] for r in result.reports.values() if r.get("sensor_bias")), None
    )
    bias_words = (
        f"{some_bias['accelerometer_bias_m_s2'] / 9.80665e-3:.3g} mg on both accelerometers at the "
        "worst signs"
        + (
            f"; budget: {100 * some_bias['budget_fraction']:.0f} % of the stroke limit and of the "
            "force rating"
            if some_bias["budget_fraction"] is not None
            else ""
        )
        if some_bias
        else "no stable loop"
    )
    bias_table = Table(
        f"Sensor-bias budget: the steady stroke and force of an accelerometer bias ({bias_words}; "
        "the exact sampled loop's steady state; -: a loop that is not stable or not on the "
        "real sensors)",
        ("controller", "steady stroke [mm] (of the limit)", "steady force [kN] (of the rating)",
         "within the budget"),
        tuple(bias_rows),
    )  # fmt: skip
    robust_rows = []
    for label, by_factor in result.robustness.items():
        cells = []
        for factor in MASS_FACTORS:
            rep = by_factor[factor]
            worst = _worst_reduction(rep)
            cells += [
                f"{rep['sampled_stability']['classification']}, "
                f"{'-' if worst is None else f'{worst:.0f} %'}, {_margin_cell(rep)}",
                _meets_cell(rep),
            ]
        robust_rows.append((label, *cells))
    robust = Table(
        "Robustness: car-body mass -20 % and +20 %, the same controllers (sampled loop, worst "
        "Wb reduction, margins u1, u2; the constraints are those of the design: 3-sigma and "
        "quasi-static stroke, force, 6 dB / 45 deg)",
        (
            "controller",
            *(
                h
                for f in MASS_FACTORS
                for h in (f"mass x {f:g}", f"mass x {f:g}: meets constraints")
            ),
        ),
        tuple(robust_rows),
    )
    passive_dip = result.dip.get("passive", {})
    dip_rows = []
    for label, run in result.dip.items():
        if "failed" in run:
            dip_rows.append((label, "failed", run["failed"][:80], *["-"] * len(DIP_QUANTITIES)))
            continue
        ref = None if label == "passive" or "failed" in passive_dip else passive_dip
        dip_rows.append(
            (
                label,
                *(
                    change_cell(run.get(k), None if ref is None else ref.get(k))
                    for k in DIP_QUANTITIES
                ),
                _fmt(run.get("peak_force"), 1e-3) if "peak_force" in run else "-",
                "-" if ref is None else worse_than(run, ref, _DIP_WORDS),
            )
        )
    dip = Table(
        f"The paper's dip at {result.speed:g} m/s, nonlinear simulator with the real actuator: "
        "every quantity beside its change against passive (all better lower)",
        ("controller", *DIP_QUANTITIES.values(), "peak force [kN]", "worse than passive"),
        tuple(dip_rows),
    )

    from ...plots import merge_coinciding, new_figure

    fig, axes = new_figure(1, 1, width=9.5, height=3.4)
    ax = axes[0, 0]
    curves = []
    for label, rep in result.reports.items():
        red = (rep.get("comfort") or {}).get("reduction_pct")
        if red and rep["sampled_stability"]["classification"] == "stable":
            worst = [min(red[n][k] for n in _ENDS) for k in range(len(speeds))]
            curves.append((label, speeds, worst))
    for i, (label, x, worst) in enumerate(merge_coinciding(curves)):
        style = (
            {"color": "0.45", "ls": "--", "marker": "s", "mfc": "none"}
            if label.startswith(PAPER_LABEL)
            else {"color": f"C{i}", "marker": "o"}
        )
        ax.plot(x, worst, label=label.replace(" (", "\n("), **style)
    ax.axhline(0.0, color="k", lw=0.8, label="passive (below: worse than passive)")
    fig.suptitle(
        "Wb comfort gain of each controller in the sampled loop that runs, FRA class 4 track\n"
        "(the worse car-body end at each speed; unstable loops not drawn)",
        fontsize=9,
    )
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("Wb reduction at the\nworse car-body end [%]")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    figure = save(context, fig, "engineering_design.png")

    comparisons = []
    for label, rep in result.reports.items():
        worst_red = _worst_reduction(rep)
        comparisons.append(
            Comparison(
                f"worst Wb reduction at the car-body ends over {speeds[0]:g}-{speeds[-1]:g} m/s, "
                f"{label}",
                "%",
                None,
                worst_red,
                None,
                "no value: the loop is not stable" if worst_red is None else "",
            )
        )
    for label, run in result.dip.items():
        for key, unit in (("peak_acc_z", "m/s^2"), ("peak_acc_pitch", "rad/s^2")):
            comparisons.append(
                Comparison(
                    f"{_DIP_WORDS[key]} on the dip, {label}",
                    unit,
                    None,
                    None,
                    run.get(key),
                    run.get("failed", "")[:200],
                )
            )
    design = result.design
    eng = result.reports["engineering design"]
    worst = _worst_reduction(eng)
    gains = {ch: design["channels"][ch] for ch in ("u1", "u2")}
    paper_real = result.reports["paper's PID, real actuator"]
    lqg = result.reports["LQG"]
    search = lqg.get("weight_search") or {}
    robust_bad = [
        f"{label} at {factor:g} x mass ({', '.join(failed_checks(rep)) or 'not feasible'})"
        for label, by_factor in result.robustness.items()
        for factor, rep in by_factor.items()
        if not rep.get("feasible")
    ]

    def limits_words(label: str) -> str:
        failed = failed_checks(result.reports[label])
        return "meets every limit" if not failed else "violates: " + ", ".join(failed)

    summary = (
        "The engineering formulation of the GA (PID on the complementary-filtered car-body "
        "velocity, the preset's 10 Hz servo and one sample of computation delay in the exact "
        "sampled loop, Wb comfort on FRA class 4 track over "
        f"{', '.join(f'{v:g}' for v in speeds)} m/s, stroke, force and margin constraints) finds "
        + ", ".join(
            f"{ch}: Kp {g['kp']:.3g}, Ki {g['ki']:.3g}, Kd {g['kd']:.3g}" for ch, g in gains.items()
        )
        + f" ({design['settings']['generations']} generations), "
        + (
            f"{worst:.0f} % below passive at the worse car-body end at its worst speed, "
            if worst is not None
            else ""
        )
        + f"with margins {_margin_cell(eng)}; within the 50 mm / 10 kN actuator and the "
        f"6 dB / 45 deg margins: {'yes' if eng.get('feasible') else 'no'}. Every baseline runs "
        "on the same actuator and sensors and is held to the same limits (3-sigma and "
        "quasi-static stroke within the stroke limit, 3-sigma plus quasi-static force within the "
        "rating, sampled-loop margins 6 dB / 45 deg): complementary skyhook "
        f"({SKYHOOK_GAINS[0]:.0e} N s/m, {SKYHOOK_GAINS[1]:.0e} N s/rad) "
        f"{limits_words('complementary skyhook')}; the LQG, whose default Bryson weights ask for "
        "more force than the rating on a vertical curve, has its acceptable force and stroke "
        "chosen by a small grid search (rrvctl.baselines.lqg_within_limits, its filter "
        "knowing the sensors' noise and recovering 1 kN: the best worst-end comfort among the "
        "weights that meet every limit"
        + (
            f"; here {search['acceptable_force_N'] / 1e3:.3g} kN and "
            f"{20 * search['stroke_scale']:.3g} mm"
            if search
            else ""
        )
        + f") and {limits_words('LQG')}. "
        + _tuned_words(result, worst)
        + "The paper's PID, tuned for an ideal force on "
        "the true absolute displacement, is a corner of its search box; it is shown in its own "
        f'formulation ("{PAPER_LABEL}", not a system that can be built) and behind the real '
        f"actuator, where its sampled loop is {paper_real['sampled_stability']['classification']}. "
        + _trade_words(result, eng, speeds)
        + "Robustness to +-20 % car-body mass with the same controllers: "
        + (
            "every loop meets every constraint."
            if not robust_bad
            else "the constraints are violated by " + "; ".join(robust_bad) + "."
        )
    )
    return StudyResult(
        key=KEY,
        title="An engineering design on the same vehicle",
        summary=summary,
        comparisons=tuple(comparisons),
        comparison_note=(
            "Beyond the paper. The worst Wb reductions: spectral, on the sampled linear loop "
            "(linear column); the dip: the nonlinear simulator with the real actuator "
            "(nonlinear column)."
        ),
        tables=(comfort, bias_table, robust, dip),
        figures=(figure,),
        data={
            "design": {k: v for k, v in design.items() if k != "channels"}
            | {
                "channels": {
                    ch: {k: v for k, v in c.items() if k not in ("history", "mean_history")}
                    for ch, c in design["channels"].items()
                }
            },
            "reports": result.reports,
            "robustness": {
                label: {str(f): rep for f, rep in by.items()}
                for label, by in result.robustness.items()
            },
            "dip": result.dip,
            "random_track_side_effects": result.side_effects,
            "tuned_baselines": result.tuned,
        },
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY,))
