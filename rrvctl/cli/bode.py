"""``rrvctl bode``: frequency response between a named input and output."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from .._provenance import track_preset
from ..exceptions import ParameterError
from ..parameters import Parameters
from ..stability import format_spectral_radius
from ._control import _controller, _lead, _short_margins
from ._options import (
    Payload,
    Result,
    _check_frequencies,
    _params,
    add_control,
    add_frequencies,
    add_json,
    add_model_options,
    add_plot,
    add_speed,
)
from ._output import _note


def configure_bode(p: argparse.ArgumentParser) -> None:
    add_model_options(p)
    add_json(p)
    p.add_argument(
        "--input",
        required=True,
        metavar="NAME",
        help="input signal: contact1.irregularity .. contact4.irregularity, actuator.front, "
        "actuator.rear, or track.profile (one profile under all wheels, delayed by the "
        "wheelbase at --speed)",
    )
    p.add_argument(
        "--output",
        required=True,
        metavar="NAME",
        help="output signal, e.g. carbody.acc_z, carbody.pitch, contact1.force, "
        "secondary1.stroke (either spelling, carbody.acc_z or carbody_acc_z)",
    )
    add_speed(p, default=7.5, note=", for the wheelbase delays of track.profile")
    add_frequencies(p, fmin=0.1, fmax=100.0, n=500)
    add_plot(p)
    add_control(p)


def run_bode(args: argparse.Namespace) -> Result:
    from ..frequency import frequency_response
    from ..model import build_model
    from ..signals import signal_unit

    freq = _check_frequencies(args)
    active = args.control != "passive"
    params = _params(args, dense="the closed-loop state-space model" if active else None)
    model = build_model(params, track=args.track)
    omega = 2 * np.pi * freq
    resp = frequency_response(
        model, omega, inputs=[args.input], outputs=[args.output], speed=args.speed
    )
    h = np.asarray(resp.complex).reshape(-1)
    curves = {"passive": h}
    controller = _controller(args, params)
    label = args.control if not args.ideal_actuator else f"{args.control}-ideal"

    def passive_at(f_hz: np.ndarray) -> np.ndarray:
        r = frequency_response(
            model, 2 * np.pi * f_hz, inputs=[args.input], outputs=[args.output], speed=args.speed
        )
        return np.abs(np.asarray(r.complex).reshape(-1))

    magnitude_at = {"passive": passive_at}
    if controller is not None:
        curves[label] = _active_curve(args, params, model, controller, omega)
        magnitude_at[label] = lambda f_hz: np.abs(
            _active_curve(args, params, model, controller, 2 * np.pi * f_hz)
        )
    unit = _grouped(f"{signal_unit(args.output)}/{signal_unit(args.input)}")
    loop = None if controller is None else _loop_payload(args, model, controller, label, curves)
    if args.plot:
        from ..plots import plot_bode, save_figure

        steady = loop is None or loop["loop"]["stability"] == "stable"
        artists = plot_bode(
            freq,
            curves,
            title=f"{params.name} ({args.track} track): H = {args.output} / {args.input}",
            ylabel="|H|",
            unit=unit,
            unstable=() if steady else (label,),
        )
        save_figure(artists[0].figure, args.plot, literal=(params.name,))
    steady = loop is None or loop["loop"]["stability"] == "stable"
    shown = {k: v for k, v in magnitude_at.items() if k == "passive" or steady}
    payload = {
        "preset": params.name,
        "track": args.track,
        "track_preset": track_preset(params, args.track),
        "input": args.input,
        "output": args.output,
        "unit": unit,
        "freq_hz": freq.tolist(),
        **_curve(h),
        "peaks": _peaks(freq, {k: np.abs(curves[k]) for k in shown}, shown),
    }
    if loop is not None:
        payload.update(loop)
    return payload, _text


def _active_curve(
    args: argparse.Namespace, params: Parameters, model: Any, controller: Any, omega: np.ndarray
) -> np.ndarray:
    """The closed-loop response of ``--output`` to ``--input`` (a track input) at ``omega``:
    the sampled loop that runs, refused above its Nyquist frequency, or the ideal one."""
    from ..analysis import closed_loop_frequency_response
    from ..frequency import PROFILE_INPUT
    from ..signals import canonical_name

    name = canonical_name(
        args.input,
        ["track.profile", *[f"contact{i}.irregularity" for i in range(1, 5)]],
        what="input with --control",
    )
    if not args.ideal_actuator:
        dt = getattr(controller, "sample_time", None) or params.actuator.sample_time
        if args.fmax > 0.5 / dt * (1 + 1e-12):
            raise ParameterError(
                f"`--fmax` must not exceed the Nyquist frequency {0.5 / dt:g} Hz of the "
                f"sampled loop (sample time {dt:g} s) with --control; got {args.fmax:g} "
                "(--ideal-actuator for the paper's continuous loop)"
            )
    active = closed_loop_frequency_response(
        model,
        controller,
        omega,
        outputs=[args.output],
        speed=args.speed if name == PROFILE_INPUT else None,
        ideal=args.ideal_actuator,
    )
    wheel = None if name == PROFILE_INPUT else int(name[len("contact")]) - 1
    return active[:, 0] if wheel is None else active[:, 0, wheel]


def _curve(values: np.ndarray) -> Payload:
    """Magnitude and unwrapped phase [deg] of a complex frequency response."""
    return {
        "magnitude": np.abs(values).tolist(),
        "phase_deg": np.degrees(np.unwrap(np.angle(values))).tolist(),
    }


def _loop_payload(
    args: argparse.Namespace, model: Any, controller: Any, label: str, curves: dict
) -> Payload:
    """The active curve and the loop's margins and stability, with a warning when unstable."""
    from ..actuator import IDEAL_ACTUATOR
    from ..analysis import sampled_loop_analysis

    ideal = args.ideal_actuator
    loop = sampled_loop_analysis(model, controller, actuator=IDEAL_ACTUATOR if ideal else None)
    payload = {
        "active": {
            "control": label,
            "loop": "ideal" if ideal else "sampled",
            **_curve(curves[label]),
        },
        "loop": {
            "margins": loop["margins"],
            "sampled_spectral_radius": loop["sampled_spectral_radius"],
            "stability": loop["stability"],
            "dominant_pole_hz": loop["dominant_pole_hz"],
            "growth_rate": loop["growth_rate"],
            "actuator": loop["actuator"],
            "ideal_actuator": ideal,
        },
    }
    if loop["stability"] != "stable":
        _note(
            args,
            f"the {'ideal-actuator' if ideal else 'sampled'} closed loop is "
            f"{loop['stability']} (spectral radius "
            f"{format_spectral_radius(loop['sampled_spectral_radius'])}): its "
            "curve is no steady-state response",
            kind="warning",
        )
    return payload


def _peaks(f: np.ndarray, mags: dict[str, np.ndarray], magnitude_at: dict) -> list[Payload]:
    """The peak of each curve in the whole range and, where the grid reaches beyond it, in
    the car-body band, refined between the grid points (:func:`rrvctl.frequency.refined_peak`,
    as the reproduced Bode study does); no active peak for a loop that is not stable."""
    from ..frequency import CARBODY_BAND_HZ, refined_peak

    lo, hi = CARBODY_BAND_HZ
    bands = {"whole range": (float(f[0]), float(f[-1]))}
    if np.any((f >= lo) & (f <= hi)) and (f[0] < lo or f[-1] > hi):
        bands["car-body band"] = CARBODY_BAND_HZ
    out = []
    for where, band in bands.items():
        entry: Payload = {"band": where, "band_hz": list(band)}
        for label, mag in mags.items():
            peak, at = refined_peak(magnitude_at[label], f, mag, band)
            entry[label] = {"magnitude": peak, "freq_hz": at}
        out.append(entry)
    return out


def _text(p: Payload) -> str:
    """The text of ``rrvctl bode``: peaks (the whole range, the car-body band) and ends of each
    curve, the reductions where each peak is taken, the loop's stability and margins; no
    active column, reduction or margins for a loop that is not stable."""
    steady = "loop" not in p or p["loop"]["stability"] == "stable"
    columns = {"passive": p}
    if "active" in p and steady:
        columns[p["active"]["control"]] = p["active"]
    f = np.asarray(p["freq_hz"])
    mags = [np.asarray(c["magnitude"]) for c in columns.values()]
    rows: list[tuple[str, list[str]]] = [("", list(columns))]
    peaks = {}
    for entry in p["peaks"]:
        lo, hi = entry["band_hz"]
        where = f"{entry['band']} {lo:g}-{hi:g} Hz"
        peaks[where] = [(entry[c]["magnitude"], entry[c]["freq_hz"]) for c in columns]
    for where, values in peaks.items():
        rows.append((f"peak |H| [{p['unit']}], {where}", [f"{v:.4g}" for v, _ in values]))
        rows.append(("  at [Hz]", [f"{at:.3f}" for _, at in values]))
    rows.append((f"|H| at {f[0]:g} Hz", [f"{m[0]:.4g}" for m in mags]))
    rows.append((f"|H| at {f[-1]:g} Hz", [f"{m[-1]:.4g}" for m in mags]))
    if len(columns) == 2:
        for where, ((passive, _), (active, _)) in peaks.items():
            rows.append(
                (f"peak reduction [%], {where}", ["", f"{100 * (1 - active / passive):.1f}"])
            )
    width = max(len(label) for label, _ in rows) + 2
    lines = [f"{p['preset']} ({p['track']} track): {p['input']} -> {p['output']}"]
    lines += [f"{label:<{width}}" + "".join(f"{c:>14}" for c in cells) for label, cells in rows]
    if "loop" in p:
        lines += _loop_lines(p)
    return "\n".join(lines) + "\n"


def _loop_lines(p: Payload) -> list[str]:
    """Which loop the active curve is, its stability and, for a stable loop, its margins per
    channel; for a loop that is not stable, why (spectral radius, dominant pole) and no
    margins."""
    loop, act = p["loop"], p["loop"]["actuator"]
    control = p["active"]["control"]
    if loop["ideal_actuator"]:
        lines = [
            f"{control}: the paper's continuous loop, ideal actuator (no "
            "servo, no sampling, no computation delay)"
        ]
        what = f"ideal actuator sampled at {act['sample_time']:g} s, no delay"
    else:
        from ..actuator import order_words

        lines = [
            f"{control}: the sampled loop that runs, at z = exp(j w dt) "
            "(zero-order-hold equivalent towards the Nyquist frequency)"
        ]
        what = (
            f"{order_words(act['order'])} servo {act['bandwidth_hz']:g} Hz, "
            f"{act['computation_delay_samples']} sample delay at {act['sample_time']:g} s"
        )
    radius = loop["sampled_spectral_radius"]
    if loop["stability"] != "stable":
        lines.append(
            f"sampled loop ({what}): {loop['stability'].upper()}, spectral radius "
            f"{format_spectral_radius(radius)} (a closed-loop pole on or outside the unit "
            f"circle, near {loop['dominant_pole_hz']:.3g} Hz, growing at "
            f"{loop['growth_rate']:.3g} 1/s)"
        )
        lines.append(
            f"  not printed for a loop that is not stable: the {control} column, the peak "
            "reductions and the margins (its curve is no steady-state response; the JSON "
            "keeps it)"
        )
        return lines
    lines.append(f"sampled loop ({what}): stable, spectral radius {format_spectral_radius(radius)}")
    for ch, m in loop["margins"].items():
        lines.append(
            f"  {ch}: gain margin {m['gain_margin_db']:.2f} dB, phase margin "
            f"{m['phase_margin_deg']:.1f} deg{_lead(m)}, delay margin "
            f"{1e3 * m['delay_margin_s']:.3g} ms, Ms {m['sensitivity_peak']:.3g}"
        )
    if note := _short_margins(loop["margins"]):
        lines.append(note)
    return lines


def _grouped(unit: str) -> str:
    """``m/s^2/m`` -> ``(m/s^2)/m``: a compound unit over another, unambiguous."""
    top, _, bottom = unit.rpartition("/")
    return f"({top})/{bottom}" if "/" in top else unit
