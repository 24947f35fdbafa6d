"""Figs. 6-7 of the paper: the wheel-rail force of a wheel flat, with Newton & Clark's inputs.

:func:`rrvctl.presets.newton_clark` (82 kN, 500 kg unsprung, 117 km/h, 50 mm x 0.3 mm rounded
flat), independent of the report's preset: the paper's comparison is with Newton & Clark's test
and Sun & Dhanasekar's model, not with its own vehicle.
"""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "WheelFlatResult", "compute", "render"]

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..._provenance import track_preset
from ...model import build_model
from ...presets import newton_clark
from ...simulate import simulate
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import bar, save
from ._verification import LAWS, Series, hand_wheel_load

KEY = "fig6_7_wheel_flat"

FLAT_DURATION = 0.08  # [s]: the flat reaches the rail at 15 ms, 60 ms of ringing after it
FLAT_DT = 1e-5  # [s]: resolves the ~0.3 ms contact loss and the 1 kHz ringing
FLAT_WINDOW = 0.06  # [s] of force after the impact analysed for its dominant period


def _dominant_period(force: np.ndarray, start: int, dt: float, band: tuple[float, float]) -> float:
    """Period [s] of the largest spectral peak of ``force[start:]`` over ``band`` [Hz]."""
    seg = np.asarray(force[start : start + round(FLAT_WINDOW / dt)], dtype=float)
    seg = (seg - seg.mean()) * np.hanning(seg.size)
    n_fft = 8 * seg.size  # zero padding: a finer frequency grid
    spectrum = np.abs(np.fft.rfft(seg, n_fft))
    freq = np.fft.rfftfreq(n_fft, dt)
    inside = (freq > band[0]) & (freq < band[1])
    return float(1.0 / freq[inside][np.argmax(spectrum[inside])])


@dataclass(frozen=True)
class WheelFlatResult:
    """The numbers of the wheel-flat runs.

    Parameters
    ----------
    case : NewtonClarkCase
        The inputs (:func:`rrvctl.presets.newton_clark`).
    static_load : float
        Static wheel load of the model [N].
    hand_load : float
        ``(M_c/4 + M_b/2 + M_w) g`` [N].
    compression : float
        Static Hertz compression of wheel 1 [m].
    stats : dict
        ``stats[law]``: ``peak_force``, ``min_force`` [N], ``impact_time``, ``loss`` [s],
        ``period`` [s], ``ringing`` [Hz], ``carbody_acc`` [m/s^2], ``others_lost`` [s].
    contact_loss : dict of str to list
        Intervals ``(start, end)`` [s] out of contact of wheel 1, per law.
    runs : dict of str to Series
        Wheel-1 force and flat profile per law.
    """

    case: Any
    static_load: float
    hand_load: float
    compression: float
    stats: dict[str, dict[str, float]]
    contact_loss: dict[str, list[tuple[float, float]]]
    runs: dict[str, Series]


def compute(context: Context) -> WheelFlatResult:
    """Simulate the flat on both contact laws and analyse the force after the impact."""
    case = newton_clark()
    model = build_model(case.params)
    runs = {}
    for law in bar(context, LAWS, KEY):
        runs[law] = simulate(
            model, case.flat, speed=case.speed, duration=FLAT_DURATION, dt=FLAT_DT, contact=law
        )
    stats: dict[str, dict[str, float]] = {}
    for law, run in runs.items():
        force = run["contact1.force"]
        impact = int(np.argmax(force))
        lost = run.contact_loss[0]
        stats[law] = {
            "peak_force": float(force[impact]),
            "min_force": float(force.min()),
            "impact_time": float(run.time[impact]),
            "loss": float(sum(b - a for a, b in lost)),
            "period": _dominant_period(force, impact, FLAT_DT, (20.0, 3000.0)),
            "ringing": 1.0 / _dominant_period(force, impact, FLAT_DT, (300.0, 3000.0)),
            "carbody_acc": float(run.peak["carbody.acc_z"]),
            "others_lost": float(sum(run.contact_loss_s[1:])),
        }
    return WheelFlatResult(
        case=case,
        static_load=float(model.equilibrium.wheel_loads[0]),
        hand_load=hand_wheel_load(case.params),
        compression=float(model.equilibrium.compression[0]),
        stats=stats,
        contact_loss={law: run.contact_loss[0] for law, run in runs.items()},
        runs={
            law: Series.of(run, ("contact1.force", "contact1.irregularity"))
            for law, run in runs.items()
        },
    )


def render(result: WheelFlatResult, context: Context) -> StudyResult:
    """The comparisons, the hand checks, the figure and the text of Figs. 6-7."""
    r = result
    case, p0, hand, stats, runs = r.case, r.static_load, r.hand_load, r.stats, r.runs
    lin, non = stats["linear"], stats["nonlinear"]
    comparisons = (
        Comparison(
            "static wheel load P0",
            "kN",
            case.static_load / 1e3,
            p0 / 1e3,
            p0 / 1e3,
            f"Newton & Clark's test load, an input: the static equilibrium gives it back (hand "
            f"value (M_c/4 + M_b/2 + M_w) g = {hand / 1e3:.3f} kN).",
        ),
        Comparison(
            "minimum wheel-rail force",
            "kN",
            0.0,
            lin["min_force"] / 1e3,
            non["min_force"] / 1e3,
            "The paper: 'the contact force reduces to zero. This means the wheel and the rail "
            "separate for a while.' The nonlinear Hertz contact does exactly that; the "
            "linearised contact cannot separate and pulls the wheel down with a tension.",
        ),
        Comparison(
            "time out of contact (linear: time in tension)",
            "ms",
            None,
            1e3 * lin["loss"],
            1e3 * non["loss"],
            "No number in the paper. Only the flat wheel leaves the rail "
            f"(the others: {1e3 * non['others_lost']:.3g} ms).",
        ),
        Comparison(
            "peak impact force",
            "kN",
            None,
            lin["peak_force"] / 1e3,
            non["peak_force"] / 1e3,
            "Newton & Clark's measured peak is in their figure only (not quoted in any source "
            "found). The linearised contact, stiffer in unloading and softer in the impact, "
            "misses the peak by a few per cent.",
        ),
        Comparison(
            "impact factor peak / P0",
            "",
            None,
            lin["peak_force"] / p0,
            non["peak_force"] / p0,
            "The paper calls the peak 'enormous'; several times the static load.",
        ),
        Comparison(
            "dominant period of the force after the impact",
            "ms",
            10.0,
            1e3 * lin["period"],
            1e3 * non["period"],
            "The paper: 'approximately 10 milliseconds' (stated for its Fig. 6 case, Uzzal et "
            "al.'s vehicle, whose data are not given; the Newton & Clark inputs stand in). The "
            "oscillation is the unsprung mass bouncing on the track (P2 resonance); its period "
            f"is the largest spectral peak, 20 Hz - 3 kHz, of the {1e3 * FLAT_WINDOW:.0f} ms "
            "after the impact.",
        ),
        Comparison(
            "ringing frequency after the impact (300 Hz - 3 kHz)",
            "Hz",
            None,
            lin["ringing"],
            non["ringing"],
            "Not discussed in the paper: the wheel and the rail beneath it vibrating on the "
            "Hertz spring (P1), near the undamped rail's pinned-pinned modes; it dies out "
            "within ~6 ms.",
        ),
        Comparison(
            "peak car-body acceleration",
            "m/s^2",
            None,
            lin["carbody_acc"],
            non["carbody_acc"],
            "The paper: the contact-force details have 'a negligible effect on car-body "
            "vibration'; the flat barely reaches the car body.",
        ),
    )
    checks = Table(
        "Checks against hand limits",
        ("quantity", "hand value", "model"),
        (
            ("static wheel load [kN]", f"{hand / 1e3:.3f}", f"{p0 / 1e3:.3f}"),
            (
                "flat depth L^2/(16 R) [mm]",
                f"{case.flat.length**2 / (16 * case.flat.wheel_radius) * 1e3:.3f}",
                f"{case.flat.depth * 1e3:.3f}",
            ),
            (
                "Hertz compression (P0 G)^(2/3) [um]",
                f"{case.params.hertz_constant * p0 ** (2 / 3) * 1e6:.2f}",
                f"{r.compression * 1e6:.2f}",
            ),
        ),
    )

    from ...plots import new_figure

    fig, axes = new_figure(3, 1, height=2.4)
    ax_eta, ax_f, ax_zoom = axes[:, 0]
    nl = runs["nonlinear"]
    ax_eta.plot(1e3 * nl.time, 1e3 * nl["contact1.irregularity"], "k-", lw=1.2)
    ax_eta.set_ylabel("wheel-flat profile\nunder wheel 1 [mm]")
    ax_eta.set_title(
        "Figs. 6-7 - wheel flat, Newton & Clark's inputs: 82 kN, 500 kg, 117 km/h, 50 mm x 0.3 mm",
        fontsize=9,
    )
    t_imp = 1e3 * non["impact_time"]
    for ax in (ax_f, ax_zoom):
        for law, style in (("nonlinear", "-"), ("linear", "--")):
            run = runs[law]
            ax.plot(
                1e3 * run.time, run["contact1.force"] / 1e3, style, lw=1.1, label=f"{law} contact"
            )
        ax.axhline(p0 / 1e3, color="0.5", ls=":", lw=0.9, label="static load P0")
        ax.axhline(0.0, color="k", lw=0.6)
        for a, b in r.contact_loss["nonlinear"]:
            ax.axvspan(1e3 * a, 1e3 * b, color="tab:red", alpha=0.25, lw=0)
        ax.set_ylabel("wheel-rail force,\nwheel 1 [kN]")
        ax.legend(fontsize=8, loc="upper right")
    ax_zoom.set_xlim(t_imp - 3.0, t_imp + 12.0)
    ax_zoom.set_title("zoom on the impact (red: contact lost, nonlinear)", fontsize=9)
    for ax in axes[:, 0]:
        ax.set_xlabel("time [ms]")
        ax.grid(True, alpha=0.3)
    figures = (save(context, fig, "fig6_7_wheel_flat.png"),)

    summary = (
        "Newton & Clark's wheel-flat test (82 kN static wheel load, 500 kg unsprung mass, "
        "117 km/h, a 50 mm long, 0.3 mm deep rounded flat) on the Zhai 2009 coach and Zhai "
        "2004 track (their vehicle is not given; the report's preset plays no part here). As "
        f"in the paper, the force first falls to zero: the wheel leaves the rail for "
        f"{1e3 * non['loss']:.2f} ms, then strikes it with {non['peak_force'] / 1e3:.0f} kN, "
        f"{non['peak_force'] / p0:.1f} times the static load, ringing at "
        f"{non['ringing']:.0f} Hz (wheel on rail) and oscillating with a period of "
        f"{1e3 * non['period']:.0f} ms (wheelset on track), against the paper's 'approximately "
        "10 milliseconds'. The linearised contact cannot lose contact: its force goes to "
        f"{lin['min_force'] / 1e3:.0f} kN (tension) and its peak is "
        f"{lin['peak_force'] / 1e3:.0f} kN. Of the verification studies this is the one where "
        "the two contact laws differ visibly, and the nonlinear one is the physical one."
    )
    return StudyResult(
        key="fig6_7_wheel_flat",
        title="Figs. 6-7 - wheel-flat impact (Newton & Clark)",
        summary=summary,
        comparisons=comparisons,
        tables=(checks,),
        figures=figures,
        data={
            "case": {
                "preset": case.params.name,
                "track_preset": track_preset(case.params),
                "static_load_n": case.static_load,
                "speed_m_per_s": case.speed,
                "flat": case.flat.describe(),
                "citation": case.citation,
            },
            "dt_s": FLAT_DT,
            "duration_s": FLAT_DURATION,
            "stats": stats,
            "contact_loss_s": r.contact_loss,
        },
    )


STUDY = Study(KEY, compute, render)
