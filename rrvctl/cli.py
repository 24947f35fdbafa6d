"""The ``rrvctl`` command line: a few lines per sub-command over the public API.

Bad usage or parameters print one line to stderr and exit with code 2; no traceback for user
mistakes and no half-written output file.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from . import __version__
from .exceptions import ParameterError, RrvctlError
from .parameters import Parameters, replace_path
from .presets import DEFAULT_PRESET, list_presets, load_preset, load_track

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own errors: usage line + exit 2
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"rrvctl: error: {message}\n")


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer; got {text!r}") from None
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0; got {value}")
    return value


def _non_negative_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer; got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0; got {value}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number; got {text!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0; got {text!r}")
    return value


def _params(args: argparse.Namespace) -> Parameters:
    params = load_preset(args.preset, track=getattr(args, "track_preset", None))
    if getattr(args, "sleepers", None) is not None:
        params = replace_path(params, "track.n_sleepers", args.sleepers)
    return params


def _emit(args: argparse.Namespace, payload: dict, text: Callable[[dict], str]) -> None:
    if args.json:
        json.dump(payload, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(text(payload))


# --------------------------------------------------------------------------------------------
# sub-commands


def cmd_presets(args: argparse.Namespace) -> None:
    infos = list_presets()
    payload = {
        "default": DEFAULT_PRESET,
        "presets": [
            {"name": i.name, "kind": i.kind, "track": i.track, "citation": i.citation}
            for i in infos
        ],
    }

    def text(p: dict) -> str:
        lines = []
        for item in p["presets"]:
            mark = " (default)" if item["name"] == p["default"] else ""
            track = f", on {item['track']}" if item["track"] else ""
            lines.append(f"{item['name']}{mark}  [{item['kind']}{track}]\n    {item['citation']}")
        return "\n".join(lines) + "\n"

    _emit(args, payload, text)


def cmd_modes(args: argparse.Namespace) -> None:
    from .modal import modal_analysis
    from .model import build_model

    params = _params(args)
    model = build_model(params, track=args.track)
    analysis = modal_analysis(model)
    modes = [m.as_dict() for m in analysis.modes]
    payload = {
        "preset": params.name,
        "track": args.track,
        "n_sleepers": params.track.n_sleepers if args.track == "elastic" else 0,
        "n_dof": model.n_dof,
        "stability": analysis.stability().as_dict(),
        "modes": modes,
    }

    def text(p: dict) -> str:
        shown = p["modes"] if args.all else [m for m in p["modes"] if m["freq_hz"] <= args.fmax]
        lines = [
            f"{p['preset']} on {p['track']} track: {p['n_dof']} DOF, {len(p['modes'])} modes "
            f"({len(shown)} shown{'' if args.all else f' up to {args.fmax:g} Hz; --all for all'})",
            f"{'mode':<20}{'freq [Hz]':>12}{'damping [-]':>14}",
        ]
        lines += [
            f"{m['label']:<20}{m['freq_hz']:>12.3f}{m['damping_ratio']:>14.3f}" for m in shown
        ]
        lines.append(f"stability: {analysis.stability().summary()}")
        return "\n".join(lines) + "\n"

    _emit(args, payload, text)


def cmd_static(args: argparse.Namespace) -> None:
    from .model import build_model

    params = _params(args)
    model = build_model(params, track=args.track)
    eq = model.equilibrium
    payload = {
        "preset": params.name,
        "track": args.track,
        "wheel_loads_n": eq.wheel_loads.tolist(),
        "total_weight_n": float(-model.weight.sum()),
        "contact_compression_m": eq.compression.tolist(),
        "contact_stiffness_n_per_m": eq.contact_stiffness.tolist(),
        "newton_iterations": eq.iterations,
        "residual_n": eq.residual,
        "displacements_m": {name: float(eq.q[i]) for i, name in enumerate(model.dof_names[:10])},
    }

    def text(p: dict) -> str:
        lines = [
            f"{p['preset']} on {p['track']} track, static equilibrium "
            f"(half vehicle weight {p['total_weight_n'] / 1e3:.2f} kN)",
            f"{'wheel':<8}{'load [kN]':>12}{'compression [um]':>18}{'k_H [MN/m]':>14}",
        ]
        for i in range(4):
            lines.append(
                f"{i + 1:<8}{p['wheel_loads_n'][i] / 1e3:>12.3f}"
                f"{p['contact_compression_m'][i] * 1e6:>18.2f}"
                f"{p['contact_stiffness_n_per_m'][i] / 1e6:>14.1f}"
            )
        lines += [f"{name:<16}{value:>14.6g}" for name, value in p["displacements_m"].items()]
        return "\n".join(lines) + "\n"

    _emit(args, payload, text)


def cmd_receptance(args: argparse.Namespace) -> None:
    import dataclasses
    from pathlib import Path

    from .frequency import receptance

    # the track alone: a track file, or the track a vehicle preset names
    source = args.track_preset or args.preset
    track = load_track(source)
    if args.sleepers is not None:
        track = dataclasses.replace(track, n_sleepers=args.sleepers)
    freq = np.geomspace(args.fmin, args.fmax, args.n)
    result = receptance(track, freq, at=args.at)
    if args.plot:
        from .plots import plot_receptance, save_figure

        artists = plot_receptance(result)
        save_figure(artists[0].figure, args.plot)
    payload = {"preset": Path(source).stem, **result.as_dict()}

    def text(p: dict) -> str:
        mag = np.asarray(p["magnitude_m_per_n"])
        peak = int(np.argmax(mag))
        return (
            f"{p['preset']}: track receptance at {p['at']} (x = {p['position_m']:.2f} m)\n"
            f"static stiffness {p['static_stiffness_n_per_m'] / 1e6:.2f} MN/m; largest "
            f"receptance {mag[peak]:.3e} m/N at {p['freq_hz'][peak]:.1f} Hz\n"
        )

    _emit(args, payload, text)


def cmd_bode(args: argparse.Namespace) -> None:
    from .frequency import frequency_response
    from .model import build_model

    params = _params(args)
    model = build_model(params, track=args.track)
    freq = np.geomspace(args.fmin, args.fmax, args.n)
    omega = 2 * np.pi * freq
    resp = frequency_response(
        model, omega, inputs=[args.input], outputs=[args.output], speed=args.speed
    )
    h = np.asarray(resp.complex).reshape(-1)
    curves = {"passive": h}
    controller = _controller(args, params)
    if controller is not None:
        from .analysis import closed_loop_frequency_response
        from .frequency import PROFILE_INPUT
        from .signals import canonical_name

        name = canonical_name(
            args.input,
            ["track.profile", *[f"contact{i}.irregularity" for i in range(1, 5)]],
            what="input with --control",
        )
        active = closed_loop_frequency_response(
            model,
            controller,
            omega,
            outputs=[args.output],
            speed=args.speed if name == PROFILE_INPUT else None,
        )
        wheel = None if name == PROFILE_INPUT else int(name[len("contact")]) - 1
        curves[args.control] = active[:, 0] if wheel is None else active[:, 0, wheel]
    if args.plot:
        from .plots import plot_bode, save_figure

        artists = plot_bode(
            freq,
            curves,
            title=f"{params.name} ({args.track} track): {args.input} -> {args.output}",
            ylabel="|H|",
        )
        save_figure(artists[0].figure, args.plot)
    payload = {
        "preset": params.name,
        "track": args.track,
        "input": args.input,
        "output": args.output,
        "freq_hz": freq.tolist(),
        "magnitude": np.abs(h).tolist(),
        "phase_deg": np.degrees(np.unwrap(np.angle(h))).tolist(),
    }
    if controller is not None:
        payload["active"] = {
            "control": args.control,
            "magnitude": np.abs(curves[args.control]).tolist(),
            "phase_deg": np.degrees(np.unwrap(np.angle(curves[args.control]))).tolist(),
        }

    def text(p: dict) -> str:
        mag = np.asarray(p["magnitude"])
        peak = int(np.argmax(mag))
        return (
            f"{p['preset']} ({p['track']} track): {p['input']} -> {p['output']}\n"
            f"peak |H| = {mag[peak]:.4g} at {p['freq_hz'][peak]:.3f} Hz; "
            f"|H| at {p['freq_hz'][0]:g} Hz = {mag[0]:.4g}\n"
        )

    _emit(args, payload, text)


SUMMARY_SIGNALS = (
    "carbody.acc_z",
    "carbody.acc_pitch",
    "carbody.z",
    "carbody.pitch",
    "contact1.force",
    "contact2.force",
    "contact3.force",
    "contact4.force",
    "secondary1.stroke",
    "secondary2.stroke",
    "actuator.front",
    "actuator.rear",
)


def _output_path(path: str, law: str, both: bool) -> str:
    if not both:
        return path
    stem, _dot, suffix = path.rpartition(".")
    return f"{stem}.{law}.{suffix}"


def _read_gains(path: str, params: Parameters, *, force: bool = False) -> dict[str, Any]:
    """The ``channels`` of a ``rrvctl tune --json`` output (or ``{"u1": {...}, "u2": {...}}``),
    refused when tuned for other parameters than ``params`` unless ``force`` (a warning)."""
    try:
        with open(path) as handle:
            data = json.load(handle)
    except FileNotFoundError:
        raise ParameterError(f"`--gains` file {path!r} does not exist") from None
    except json.JSONDecodeError as err:
        raise ParameterError(f"`--gains` file {path!r} is not valid JSON: {err}") from None
    from .tuning.tune import check_gains_provenance

    warning = check_gains_provenance(data, params, source=f"`--gains` file {path!r}", force=force)
    if warning:
        print(f"rrvctl: warning: {warning}", file=sys.stderr)
    channels = data.get("channels", data) if isinstance(data, dict) else None
    if not isinstance(channels, dict) or not set(channels) <= {"u1", "u2"} or not channels:
        raise ParameterError(
            f"`--gains` file {path!r} must hold `channels` with u1 and/or u2 gains (the output "
            "of `rrvctl tune --json`)"
        )
    out = {}
    for name, gains in channels.items():
        try:
            out[name] = tuple(float(gains[k]) for k in ("kp", "ki", "kd"))
        except (KeyError, TypeError, ValueError):
            raise ParameterError(
                f"`--gains` file {path!r}: channel {name} needs numbers kp, ki, kd"
            ) from None
    return out


def _controller(args: argparse.Namespace, params: Parameters):
    from .controllers import PAPER_GAINS, PIDSuspension, Skyhook, lqr_suspension

    if args.control == "passive":
        if args.gains:
            raise ParameterError("`--gains` goes with `--control pid`")
        return None
    if args.control == "pid":
        gains = (
            _read_gains(args.gains, params, force=args.force)
            if args.gains
            else {k: tuple(vars(v).values()) for k, v in PAPER_GAINS.items()}
        )
        zero = (0.0, 0.0, 0.0)
        return PIDSuspension.from_gains(
            gains.get("u1", zero), gains.get("u2", zero), sample_time=args.sample_time
        )
    if args.gains:
        raise ParameterError("`--gains` goes with `--control pid`")
    if args.control == "skyhook":
        return Skyhook(c_bounce=args.skyhook[0], c_pitch=args.skyhook[1])
    from .linear import linearize
    from .model import build_model

    return lqr_suspension(linearize(build_model(params, track="rigid")))


def cmd_tune(args: argparse.Namespace) -> None:
    from .tuning import GASettings
    from .tuning.tune import TuneSettings, tune

    params = _params(args)
    fractions = {"u1": 0.8, "u2": 0.4}
    if args.crossover_fraction is not None:
        fractions = {"u1": args.crossover_fraction, "u2": args.crossover_fraction}
    ga = GASettings(
        population_size=args.population,
        generations=args.generations,
        mutation="adaptive_feasible",
    )
    settings = TuneSettings(
        speed=args.speed, duration=args.duration, ga=ga, crossover_fractions=fractions
    )
    if args.resume and not args.checkpoint:
        raise ParameterError("`--resume` needs `--checkpoint FILE`")
    channels = ["u1", "u2"] if args.channel == "both" else [args.channel]
    result = tune(
        params,
        channels=channels,
        settings=settings,
        seed=args.seed,
        workers=1 if args.scheduler else args.workers,
        scheduler=args.scheduler,
        checkpoint=args.checkpoint,
        resume=args.resume,
        progress=not args.json and sys.stderr.isatty(),
    )
    payload = result.as_dict()

    def text(p: dict) -> str:
        lines = [f"{p['preset']}: PID gains tuned by the GA (seed {p['seed']})"]
        for name, ch in p["channels"].items():
            lines.append(
                f"  {name}: Kp = {ch['kp']:.4g}, Ki = {ch['ki']:.4g}, Kd = {ch['kd']:.4g}, "
                f"cost {ch['cost']:.4g} after {ch['n_evaluations']} evaluations"
            )
        lines.append(f"closed loop: {result.stability.summary()}")
        for law in ("linear_check", "nonlinear_check"):
            red = p[law]["reduction_pct"]
            lines.append(
                f"{law.split('_')[0]:>9}: peak reduction vertical {red['carbody.acc_z']:.1f} %, "
                f"pitch {red['carbody.acc_pitch']:.1f} %"
            )
        return "\n".join(lines) + "\n"

    _emit(args, payload, text)


def cmd_simulate(args: argparse.Namespace) -> None:
    from .excitation import parse_spec
    from .model import build_model
    from .simulate import simulate

    params = _params(args)
    excitation = parse_spec(args.irregularity, wheel_radius=params.vehicle.wheel_radius)
    model = build_model(params, track=args.track)
    controller = _controller(args, params)
    laws = ["linear", "nonlinear"] if args.model == "both" else [args.model]
    results = {
        law: simulate(
            model,
            excitation,
            speed=args.speed,
            duration=args.duration,
            contact=law,
            integrator=args.integrator,
            dt=args.dt,
            controller=controller,
        )
        for law in laws
    }
    if args.plot:
        from .plots import plot_time_histories, save_figure

        artists = plot_time_histories(results)
        artists[0].figure.suptitle(
            f"{params.name}, {args.irregularity} at {args.speed:g} m/s ({args.track} track)"
        )
        save_figure(artists[0].figure, args.plot)
    if args.out:
        for law, result in results.items():
            path = _output_path(args.out, law, len(results) > 1)
            if path.endswith(".csv"):
                result.to_csv(path)
            else:
                result.to_npz(path)
    payload = {law: r.summary(list(SUMMARY_SIGNALS)) for law, r in results.items()}
    for law, result in results.items():
        payload[law]["dt_s"] = result.provenance["dt_s"]
        payload[law]["integrator"] = result.provenance["integrator"]

    def text(p: dict) -> str:
        names = ("carbody.acc_z", "carbody.acc_pitch", "contact1.force")
        lines = [f"{params.name}, {args.irregularity} at {args.speed:g} m/s, {args.duration:g} s"]
        lines.append(f"{'peak':<22}" + "".join(f"{law:>14}" for law in p))
        for name in names:
            lines.append(f"{name:<22}" + "".join(f"{p[law]['peak'][name]:>14.5g}" for law in p))
        if "nonlinear" in p:
            loss = ", ".join(f"{x * 1e3:.2f}" for x in p["nonlinear"]["contact_loss_s"])
            lines.append(f"contact loss per wheel [ms]: {loss}")
        return "\n".join(lines) + "\n"

    _emit(args, payload, text)


_SEED_KEY = re.compile(r"[:,]\s*seed\s*=", re.IGNORECASE)


def _random_track(spec: str, wheel_radius: float):
    """The ``--track`` of ``comfort``: a random profile (fra or german) only."""
    from .excitation import parse_spec

    if spec.partition(":")[0].strip().lower() not in ("fra", "german"):  # before any file read
        raise ParameterError(
            "`--track` must be a random profile, fra:class=K[,seed=S] or "
            f"german:low|high[,seed=S]; got {spec!r}"
        )
    try:
        return parse_spec(spec, wheel_radius=wheel_radius)  # a RandomProfile for fra, german
    except ParameterError as err:
        raise ParameterError(f"`--track` {spec!r}: {err}") from None


def cmd_comfort(args: argparse.Namespace) -> None:
    from .model import build_model
    from .stochastic import montecarlo, spectral_response

    params = _params(args)
    profile = _random_track(args.track, params.vehicle.wheel_radius)
    model = build_model(params, track=args.track_model)
    controller = _controller(args, params)
    payload: dict[str, Any] = {
        "preset": params.name,
        "track": args.track,
        "track_model": args.track_model,
        "speed_m_per_s": args.speed,
        "control": args.control,
    }
    if args.method in ("spectral", "both"):
        resp = spectral_response(model, profile, args.speed, controller=controller)
        payload["spectral"] = resp.as_dict()
    if args.method in ("montecarlo", "both"):
        first = profile.seed if _SEED_KEY.search(args.track) else 0  # seed=S: the first seed
        runs = montecarlo(
            model,
            profile,
            args.speed,
            seeds=range(first, first + args.seeds),
            duration=args.duration,
            controller=controller,
            contact=args.contact,
            workers=1 if args.scheduler else args.workers,
            scheduler=args.scheduler,
        )
        payload["montecarlo"] = runs.as_dict()

    def text(p: dict) -> str:
        methods = [m for m in ("spectral", "montecarlo") if m in p]
        rows = [
            ("rms", "rms [m/s^2]"),
            ("weighted_rms", "Wk-weighted rms [m/s^2]"),
            ("weighted_rms_wb", "Wb-weighted rms [m/s^2]"),
            ("sperling_wz", "Sperling Wz [-]"),
            ("nmv", "N_MV vertical [-]"),
        ]
        lines = [
            f"{p['preset']} ({p['track_model']} track), {p['track']} at {p['speed_m_per_s']:g} "
            f"m/s, {p['control']}: car-body vertical acceleration",
            f"{'':<26}" + "".join(f"{m:>20}" for m in methods),
        ]
        for key, label in rows:
            cells = []
            for m in methods:
                value = p[m][key]
                cell = "-" if value is None else f"{value:.4g}"
                if m == "montecarlo" and value is not None and p[m]["std"][key] is not None:
                    cell += f" +-{p[m]['std'][key]:.2g}"
                cells.append(f"{cell:>20}")
            lines.append(f"{label:<26}" + "".join(cells))
        for name in ("secondary1.stroke", "secondary2.stroke"):
            cells = "".join(f"{p[m]['output_rms'][name] * 1e3:>20.4g}" for m in methods)
            lines.append(f"{'rms ' + name + ' [mm]':<26}{cells}")
        if "montecarlo" in p:
            mc = p["montecarlo"]
            lines.append(
                f"Monte Carlo: {mc['n_seeds']} seeds x {mc['duration_s']:g} s ({mc['contact']} "
                f"contact, first {mc['discard_s']:.2f} s dropped); contact loss "
                f"{mc['contact_loss_total_s'] * 1e3:.2f} ms in all"
            )
        if "spectral" in p:
            lines.append(
                "spectral N_MV = 6 a_Wb,rms (Gaussian stationary estimate); with the scatter "
                f"of the 5-s blocks, P95: {p['spectral']['nmv_p95']:.4g}"
            )
        return "\n".join(lines) + "\n"

    _emit(args, payload, text)


def cmd_reproduce(args: argparse.Namespace) -> None:
    from .reproduce import reproduce

    report = reproduce(
        args.out_dir,
        preset=args.preset,
        quick=args.quick,
        seed=args.seed,
        workers=1 if args.scheduler else args.workers,
        scheduler=args.scheduler,
    )
    cached = sum(r.cached for r in report.studies.values())
    sys.stdout.write(
        f"rrvctl reproduce: {len(report.studies)} studies ({cached} from the cache) in "
        f"{report.run_time_s:.0f} s\nreport: {report.report_md}\n        {report.report_html}\n"
        f"        {report.results_json}\n"
    )


def cmd_bench(args: argparse.Namespace) -> None:
    from ._io import write_text_atomic
    from .bench import format_table, run_benchmark

    result = run_benchmark(quick=args.quick, workers=args.workers, scheduler=args.scheduler)
    if args.bench_out:
        write_text_atomic(args.bench_out, json.dumps(result, indent=2) + "\n")
    _emit(args, result, format_table)


# --------------------------------------------------------------------------------------------
# parser


def _scheduler_argument(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run on this Dask distributed cluster instead of local processes (needs "
        "rrvctl[dask]; the result does not depend on it)",
    )


def _control_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--control", choices=("passive", "pid", "skyhook", "lqr"), default="passive")
    p.add_argument(
        "--gains", metavar="FILE.json", help="PID gains: the output of rrvctl tune --json"
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="apply --gains tuned for another preset or other parameters (with a warning)",
    )
    p.add_argument(
        "--sample-time",
        type=_positive_float,
        default=1e-3,
        help="PID sample time in the time domain [s] (default 1e-3)",
    )
    p.add_argument(
        "--skyhook",
        type=_positive_float,
        nargs=2,
        default=(3e4, 1e5),
        metavar=("C_BOUNCE", "C_PITCH"),
        help="skyhook gains [N s/m, N s/rad]",
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rrvctl`` (exposed for the docs and the tests)."""
    parser = _Parser(
        prog="rrvctl",
        description="Vertical dynamics and active suspension of a road-rail vehicle on an "
        "elastic track.",
    )
    parser.add_argument("--version", action="version", version=f"rrvctl {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    def common(
        p: argparse.ArgumentParser, *, track: bool = True, sleepers: bool = True, what="vehicle"
    ) -> None:
        p.add_argument(
            "--preset",
            default=DEFAULT_PRESET,
            help=f"{what} preset name or .toml file (default {DEFAULT_PRESET})",
        )
        p.add_argument("--track-preset", help="track preset or .toml file replacing the preset's")
        if sleepers:
            p.add_argument("--sleepers", type=_positive_int, help="number of sleepers N")
        if track:
            p.add_argument("--track", choices=("elastic", "rigid"), default="elastic")
        p.add_argument("--json", action="store_true", help="print JSON to stdout")

    p = sub.add_parser("presets", help="list the shipped parameter presets")
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    p.set_defaults(func=cmd_presets)

    p = sub.add_parser("modes", help="natural frequencies and damping of the coupled model")
    common(p)
    p.add_argument("--all", action="store_true", help="list every mode, track modes included")
    p.add_argument("--fmax", type=_positive_float, default=120.0, help="text listing up to [Hz]")
    p.set_defaults(func=cmd_modes)

    p = sub.add_parser("static", help="static equilibrium under gravity (nonlinear contact)")
    common(p)
    p.set_defaults(func=cmd_static)

    p = sub.add_parser("receptance", help="direct receptance of the track alone at the rail top")
    common(p, track=False, what="track (or vehicle, for the track it names)")
    p.add_argument("--at", choices=("sleeper", "midspan"), default="sleeper")
    p.add_argument("--fmin", type=_positive_float, default=5.0, help="[Hz]")
    p.add_argument("--fmax", type=_positive_float, default=3000.0, help="[Hz]")
    p.add_argument("--n", type=_positive_int, default=400, help="number of frequencies")
    p.add_argument("--plot", metavar="FILE.png", help="write a figure")
    p.set_defaults(func=cmd_receptance)

    p = sub.add_parser("bode", help="frequency response between any named input and output")
    common(p)
    p.add_argument("--input", required=True, help="e.g. contact1.irregularity, track.profile")
    p.add_argument("--output", required=True, help="e.g. carbody.acc_z, contact1.force")
    p.add_argument(
        "--speed", type=_positive_float, default=7.5, help="[m/s], for track.profile (default 7.5)"
    )
    p.add_argument("--fmin", type=_positive_float, default=0.1, help="[Hz]")
    p.add_argument("--fmax", type=_positive_float, default=100.0, help="[Hz]")
    p.add_argument("--n", type=_positive_int, default=500, help="number of frequencies")
    p.add_argument("--plot", metavar="FILE.png", help="write a figure")
    _control_arguments(p)
    p.set_defaults(func=cmd_bode)

    p = sub.add_parser("simulate", help="time-domain run, linear and nonlinear contact")
    common(p)
    p.add_argument(
        "--irregularity",
        required=True,
        metavar="SPEC",
        help="dip:length=1,depth=0.005 | bump:... | joint:length=,depth= | "
        "sine:wavelength=W,amplitude=A[,start=0][,ramp_length=2W] | flat:length=[,wheel=K]"
        "[,shape=rounded|new] | fra:class=K[,seed=S] | german:low|high[,seed=S] | file:PATH.csv",
    )
    p.add_argument("--speed", type=_positive_float, required=True, help="[m/s]")
    p.add_argument("--duration", type=_positive_float, required=True, help="[s]")
    p.add_argument("--model", choices=("linear", "nonlinear", "both"), default="both")
    p.add_argument("--integrator", default="newmark", help="newmark (default), zhai, solve_ivp")
    p.add_argument("--dt", type=_positive_float, help="time step [s] (default automatic)")
    p.add_argument("--out", metavar="FILE.npz", help="write the time histories (.npz or .csv)")
    p.add_argument("--plot", metavar="FILE.png", help="write a figure")
    _control_arguments(p)
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("tune", help="GA tuning of the PID active suspension (the paper's)")
    common(p, track=False)
    p.add_argument("--channel", choices=("u1", "u2", "both"), default="both")
    p.add_argument("--population", type=_positive_int, default=20)
    p.add_argument("--generations", type=_positive_int, default=100)
    p.add_argument(
        "--crossover-fraction",
        type=float,
        help="for both channels (default the paper's 0.8 for u1, 0.4 for u2)",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=max(1, os.cpu_count() or 1),
        help="processes evaluating each generation (default: all cores; the result does not "
        "depend on it)",
    )
    p.add_argument(
        "--checkpoint", metavar="FILE", help="checkpoint base name, one file per channel"
    )
    p.add_argument("--resume", action="store_true", help="continue from --checkpoint")
    p.add_argument("--speed", type=_positive_float, default=7.5, help="[m/s] (default 7.5)")
    p.add_argument("--duration", type=_positive_float, default=3.0, help="[s] (default 3)")
    _scheduler_argument(p)
    p.set_defaults(func=cmd_tune)

    p = sub.add_parser("comfort", help="ride comfort on a random track: spectral, Monte Carlo")
    common(p, track=False)
    p.add_argument(
        "--track",
        required=True,
        metavar="SPEC",
        help="fra:class=K[,seed=S] | german:low|high[,seed=S] (S: first Monte Carlo seed, "
        "default 0)",
    )
    p.add_argument(
        "--track-model",
        choices=("elastic", "rigid"),
        default="elastic",
        help="track model under the vehicle (default elastic)",
    )
    p.add_argument("--speed", type=_positive_float, required=True, help="[m/s]")
    p.add_argument("--method", choices=("spectral", "montecarlo", "both"), default="both")
    p.add_argument("--seeds", type=_positive_int, default=3, help="Monte Carlo runs (default 3)")
    p.add_argument(
        "--duration",
        type=_positive_float,
        default=20.0,
        help="simulated time of each Monte Carlo run [s] (default 20)",
    )
    p.add_argument(
        "--contact",
        choices=("nonlinear", "linear"),
        default="nonlinear",
        help="contact law of the Monte Carlo runs (default nonlinear)",
    )
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=1,
        help="processes running the Monte Carlo seeds (default 1; the result does not depend "
        "on it)",
    )
    _scheduler_argument(p)
    _control_arguments(p)
    p.set_defaults(func=cmd_comfort)

    p = sub.add_parser(
        "reproduce", help="every study of the paper: report.md, report.html, results.json"
    )
    p.add_argument(
        "--out",
        dest="out_dir",
        metavar="DIR",
        default="rrvctl-report",
        help="output folder (default ./rrvctl-report); finished studies are cached in it",
    )
    p.add_argument(
        "--quick", action="store_true", help="fewer GA generations, coarser sweeps (minutes)"
    )
    p.add_argument(
        "--preset",
        default=DEFAULT_PRESET,
        help=f"vehicle preset name or .toml file (default {DEFAULT_PRESET})",
    )
    p.add_argument("--seed", type=_non_negative_int, default=0, help="seed of every random choice")
    p.add_argument(
        "--workers",
        type=_positive_int,
        default=max(1, os.cpu_count() or 1),
        help="processes for the GA and the sweeps (default: all cores; the results do not "
        "depend on it)",
    )
    _scheduler_argument(p)
    p.set_defaults(func=cmd_reproduce)

    p = sub.add_parser("bench", help="performance benchmark: each case against its baseline")
    p.add_argument("--json", action="store_true", help="print JSON to stdout")
    p.add_argument("--quick", action="store_true", help="short windows, a small GA (a minute)")
    p.add_argument("--out", dest="bench_out", metavar="FILE.json", help="also write the JSON")
    p.add_argument(
        "--workers", type=_positive_int, default=2, help="processes of the parallel GA case"
    )
    _scheduler_argument(p)
    p.set_defaults(func=cmd_bench)
    return parser


def _check_ranges(args: argparse.Namespace) -> None:
    if hasattr(args, "fmin") and args.fmin >= args.fmax:
        raise ParameterError(f"`--fmin` must be < `--fmax`; got {args.fmin:g} >= {args.fmax:g}")
    out = getattr(args, "out", None)
    if out and not out.lower().endswith((".npz", ".csv")):
        raise ParameterError(f"`--out` must end in .npz or .csv; got {out!r}")
    plot = getattr(args, "plot", None)
    if plot and not plot.lower().endswith((".png", ".pdf", ".svg")):
        raise ParameterError(f"`--plot` must end in .png, .pdf or .svg; got {plot!r}")
    bench_out = getattr(args, "bench_out", None)
    if bench_out and not bench_out.lower().endswith(".json"):  # checked before a long run
        raise ParameterError(f"`--out` must end in .json; got {bench_out!r}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rrvctl`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        _check_ranges(args)
        args.func(args)
    except ParameterError as err:
        print(f"rrvctl {args.command}: error: {err}", file=sys.stderr)
        return EXIT_USAGE
    except RrvctlError as err:
        print(f"rrvctl {args.command}: failed: {err}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # e.g. `rrvctl modes --json | head`
        sys.stderr.close()
        return 0
    return 0


def _run() -> Any:  # pragma: no cover - python -m rrvctl
    sys.exit(main())
