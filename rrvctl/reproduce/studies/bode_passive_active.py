"""Bode passive against active: the frequency response from the track profile to the car-body
accelerations (beyond the paper, which shows none).

Exact frequency responses of the linear model (:func:`rrvctl.analysis.
closed_loop_frequency_response`, wheelbase filtering at V by exact delays) for the paper's
formulation: its tuned PID in the paper's continuous loop with an ideal actuator
(``ideal=True``), loop margins of each PID channel in that loop
(:func:`rrvctl.analysis.continuous_loop_margins`), and a linear-against-nonlinear check: the
steady amplitude of time-domain runs over a harmonic track (2 mm) at a few frequencies, on both
contact laws, against the linear frequency response there.
"""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "BodeResult", "compute", "render"]

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...analysis import closed_loop_frequency_response, continuous_loop_margins
from ...excitation import HarmonicProfile
from ...executors import resolve_executor
from ...frequency import CARBODY_BAND_HZ, refined_peak
from ...model import build_model
from ...model.coupled import CoupledModel
from ...simulate import SimulationResult, simulate
from .._study import Comparison, Context, Study, StudyResult
from ..report import MISSING
from ._common import save
from ._control import (
    ACC,
    ACC_UNITS,
    ACC_WORDS,
    GA_KEY,
    LAWS,
    finite,
    fmt,
    lost_time,
    run_conditions,
    tuned_controller,
)

KEY = "bode_passive_active"

CARBODY_BAND = CARBODY_BAND_HZ
"""Frequency band of the car-body modes [Hz] (:data:`rrvctl.frequency.CARBODY_BAND_HZ`)."""

SINE_AMPLITUDE = 2e-3
"""Amplitude of the harmonic track of the linear-vs-nonlinear frequency-response check [m]."""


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
            actuator="ideal" if controller is not None else None,  # the paper's loop
        )
        return {
            **{name: _harmonic_amplitude(result, name, freq, start) for name in ACC},
            "contact_loss_s": lost_time(result),
        }


@dataclass(frozen=True)
class BodeResult:
    """The numbers of the frequency-response study.

    Parameters
    ----------
    speed : float
        Speed V [m/s].
    freq : ndarray
        Frequencies [Hz].
    h : dict of str to ndarray
        Complex response ``(n_freq, 2)`` from the track profile to :data:`ACC`
        [(m/s^2)/m, (rad/s^2)/m], ``"passive"`` and ``"PID (tuned)"``.
    margins : dict
        Loop margins per PID channel of the paper's continuous ideal-actuator loop
        (:func:`rrvctl.analysis.continuous_loop_margins`).
    check_freqs : tuple of float
        Frequencies of the harmonic-track runs [Hz].
    check : dict
        ``check[label][freq][law]``: steady amplitudes of :data:`ACC` and
        ``contact_loss_s`` of the harmonic-track runs.
    frf_at : dict of str to ndarray
        The frequency response at ``check_freqs``.
    worst_f : float
        Check frequency where the active linear run is farthest from the frequency response [Hz].
    worst_k : int
        Index in :data:`ACC` of that output.
    gap_fine : float
        Relative gap there with the PID sampled at every simulation step [-].
    peaks : dict of (str, str, str) to (float, float)
        ``peaks[(label, output, band)]``: the peak of ``|H|`` and its frequency [Hz] in
        ``band`` (``"car-body band"`` or ``"overall"``), refined between the grid's
        neighbours of the grid maximum (:func:`rrvctl.frequency.refined_peak`), so it
        does not depend on the grid.
    """

    speed: float
    freq: np.ndarray
    h: dict[str, np.ndarray]
    margins: dict[str, dict[str, float]]
    check_freqs: tuple[float, ...]
    check: dict[str, dict[float, dict[str, dict[str, float]]]]
    frf_at: dict[str, np.ndarray]
    worst_f: float
    worst_k: int
    gap_fine: float
    peaks: dict[tuple[str, str, str], tuple[float, float]]


def _bands(freq: np.ndarray) -> dict[str, tuple[float, float]]:
    return {"car-body band": CARBODY_BAND, "overall": (float(freq[0]), float(freq[-1]))}


def _refined_peaks(model, controllers, freq, h, speed) -> dict:
    """The peaks of every ``|H|`` per band the grid reaches, refined around the grid maxima
    (:func:`rrvctl.frequency.refined_peak`)."""
    peaks = {}
    for label, ctrl in controllers:
        for k, name in enumerate(ACC):

            def magnitude_at(f_hz, ctrl=ctrl, name=name):
                return np.abs(
                    closed_loop_frequency_response(
                        model, ctrl, 2 * np.pi * f_hz, outputs=[name], speed=speed, ideal=True
                    )[:, 0]
                )

            for band_name, band in _bands(freq).items():
                if np.any((freq >= band[0]) & (freq <= band[1])):
                    peak = refined_peak(magnitude_at, freq, np.abs(h[label][:, k]), band)
                    peaks[(label, name, band_name)] = peak
    return peaks


def compute(context: Context) -> BodeResult:
    """Frequency responses, loop margins and the harmonic-track runs."""
    ga = context.upstream[GA_KEY]
    controller = tuned_controller(ga)
    speed, _ = run_conditions(ga)
    model = build_model(context.params)
    # to 80 Hz: at 12.5 n Hz the four wheels see the profile in phase (0.6 m divides the wheel
    # spacings at 7.5 m/s) and the pitch response vanishes exactly, which a log axis cannot show
    freq = np.geomspace(0.1, 80.0, 200 if context.quick else 600)
    omega = 2 * np.pi * freq
    h = {
        label: closed_loop_frequency_response(
            model, ctrl, omega, outputs=list(ACC), speed=speed, ideal=True
        )
        for label, ctrl in (("passive", None), ("PID (tuned)", controller))
    }
    margin_omega = 2 * np.pi * np.geomspace(0.01, 300.0, 800 if context.quick else 3000)
    margins = continuous_loop_margins(model, controller, omega=margin_omega)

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
            model,
            ctrl,
            2 * np.pi * np.asarray(check_freqs),
            outputs=list(ACC),
            speed=speed,
            ideal=True,
        )
        for label, ctrl in (("passive", None), ("PID (tuned)", controller))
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
    peaks = _refined_peaks(model, (("passive", None), ("PID (tuned)", controller)), freq, h, speed)

    return BodeResult(
        speed=speed,
        freq=freq,
        h=h,
        margins=margins,
        check_freqs=check_freqs,
        check=check,
        frf_at=frf_at,
        worst_f=worst_f,
        worst_k=worst_k,
        gap_fine=float(gap_fine),
        peaks=peaks,
    )


_MARGIN_NOTE = (
    "the continuous loop of the paper's formulation, broken at this channel with the other "
    "open; the engineering study gives the same controller's margins in its sampled loop "
    "(zero-order hold and one sample of computation delay, the other channel closed), "
    "which differ (the sampling and the delay cost phase)"
)


def render(result: BodeResult, context: Context) -> StudyResult:
    """The comparisons, the figure and the text of the frequency-response study."""
    r = result
    speed, freq, h, margins, check, frf_at = r.speed, r.freq, r.h, r.margins, r.check, r.frf_at
    check_freqs, worst_f, worst_k, gap_fine = r.check_freqs, r.worst_f, r.worst_k, r.gap_fine

    comparisons = []
    peaks = {}
    for name in ACC:
        unit = f"({ACC_UNITS[name]})/m"
        for words, band in _bands(freq).items():
            for label in h:
                value, at = r.peaks[(label, name, words)]
                peaks[(name, words, label)] = (value, at)
                comparisons.append(
                    Comparison(
                        f"peak |H| track profile -> car-body {ACC_WORDS[name]} acceleration, "
                        f"{label}, {words} "
                        f"({band[0]:g}-{band[1]:g} Hz)",
                        unit,
                        None,
                        value,
                        None,
                        f"at {at:.2f} Hz (refined between the frequency grid's points)",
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
                        f"|H| track profile -> car-body {ACC_WORDS[name]} acceleration, "
                        f"{label}, {f:g} Hz",
                        f"({ACC_UNITS[name]})/m",
                        None,
                        lin_td,
                        amp["nonlinear"][name] / SINE_AMPLITUDE,
                        "both columns the same time-domain run on a harmonic track, linearised "
                        f"and Hertz contact "
                        f"({100 * (amp['nonlinear'][name] / amp['linear'][name] - 1):+.2f} % "
                        f"nonlinear against linear); the continuous frequency response gives "
                        f"{frf:.4g}, {100 * (frf / lin_td - 1):+.1f} % from the linear run"
                        + (
                            " (it leaves out the digital controller's sampling and hold)"
                            if label != "passive"
                            else ""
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
                finite(m["gain_margin"]),
                None,
                _MARGIN_NOTE,
            ),
            Comparison(
                f"phase margin, {channel} loop",
                "deg",
                None,
                finite(m["phase_margin_deg"]),
                None,
                f"at the gain crossover {m['crossover_hz']:.3g} Hz; {_MARGIN_NOTE}",
            ),
        ]

    from ...plots import add_caption, new_figure, plot_frequency_magnitude

    fig, axes = new_figure(2, 2, width=12.0, height=3.4, sharex=True)
    for k, name in enumerate(ACC):
        points = {
            f"{label}, nonlinear run": (
                np.asarray(check_freqs),
                np.array([check[label][f]["nonlinear"][name] for f in check_freqs])
                / SINE_AMPLITUDE,
            )
            for label in check
        }
        unit = "(m/s$^2$)/m" if name == "carbody.acc_z" else "(rad/s$^2$)/m"
        plot_frequency_magnitude(
            freq,
            {label: resp[:, k] for label, resp in h.items()},
            ax=axes[0, k],
            ylabel=f"|H| [{unit}]",
            points=points,
            title=f"track profile to car-body {ACC_WORDS[name]} acceleration",
            phase_ax=axes[1, k],
        )
        axes[0, k].set_xlabel("")
        axes[1, k].set_title(f"phase, car-body {ACC_WORDS[name]}", fontsize=9)
    axes[0, 0].get_legend().remove()  # the same entries: one legend, beside the right column
    fig.suptitle(
        f"Bode plot, track profile to car-body acceleration at V = {speed:g} m/s\n(linear "
        "frequency response; markers: nonlinear runs on a harmonic track)"
    )
    add_caption(
        fig,
        "|H|: acceleration amplitude per metre of track-profile amplitude, one profile under "
        "the four wheels with the exact wheelbase delays. The phase (unwrapped, relative to "
        "the profile at the leading wheel) falls with the wheelbase delays and steps at the "
        "notches where |H| dips, the wheelbase filter: at those wavelengths the wheels see "
        "the profile in antiphase.",
    )
    figure = save(context, fig, "bode_passive_active.png")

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
    loss_any = sum(
        amp["nonlinear"]["contact_loss_s"] for per_f in check.values() for amp in per_f.values()
    )
    gm = {c: fmt(finite(margins[c]["gain_margin"]), 3) for c in margins}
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
        "never crosses -180 deg). These are the paper's formulation: its tuned PID in the "
        "continuous loop with an ideal actuator (no servo, no computation delay); the "
        "engineering design's study gives the margins of the sampled loop with the real "
        "actuator. The paper shows no frequency response.\n\n"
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
        "margins": {c: {k: finite(v) for k, v in m.items()} for c, m in margins.items()},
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
        comparison_note=(
            "A frequency response is linear by nature: the peaks of |H| and the loop margins "
            "have no nonlinear value. The rows at single frequencies are the "
            "linear-against-nonlinear check, as in every other study both columns time "
            "domain: the steady amplitude of a run on a "
            f"{SINE_AMPLITUDE * 1e3:g} mm harmonic track per metre of profile, linear = on the "
            "linearised contact, nonlinear = on the Hertz contact; with the PID, the runs hold "
            "the digital controller (sampled and held every 1 ms). The continuous frequency "
            "response at that frequency, which leaves the sampling out, is in each row's note "
            "(the figure's lines). Margins: "
            f"the loop broken at one channel, the other open; gain margin {MISSING}: the phase "
            "never crosses -180 deg (infinite margin)."
        ),
        comparisons=tuple(comparisons),
        figures=(figure,),
        data=data,
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY,))
