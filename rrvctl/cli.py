"""The ``rrvctl`` command line: one function per sub-command over the public API.

Layout, for whoever adds an option or a sub-command:

- each sub-command is a :class:`Command` in :data:`COMMANDS`: a ``configure(parser)`` that adds
  its options (mostly through the shared ``add_*`` helpers below, so that an option name means
  one thing in every sub-command) and a ``run(args)`` of a few lines over the public API that
  returns a JSON-able payload and its text rendering;
- output files are declared with :func:`add_output_option`: their extension (case-insensitive)
  names the format and :func:`main` checks each one writable before any work;
- input files are read through :mod:`rrvctl._io` (one place, one kind of error).

Errors: bad usage or parameters print one line ``rrvctl <command>: error: ...`` to stderr and
exit with code 2; a run that fails (a diverging simulation, a write that fails at the end) prints
one line of the same form and exits with code 1. No traceback for either, and no half-written
output file. Progress goes to stderr: tqdm bars on a terminal, one log line per step otherwise.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import re
import sys
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import __version__, limits
from .exceptions import ParameterError, RrvctlError, SimulationError
from .parameters import Parameters, replace_path
from .presets import DEFAULT_PRESET, list_presets, load_preset, load_track

__all__ = ["COMMANDS", "EXIT_FAILURE", "EXIT_USAGE", "Command", "build_parser", "main"]

EXIT_FAILURE = 1
"""Exit code of a run that failed (divergence, a write that failed)."""
EXIT_USAGE = 2
"""Exit code of bad usage or a bad parameter, refused before any work."""

INTEGRATOR_CHOICES = ("newmark", "zhai", "solve_ivp")
"""Keys of :data:`rrvctl.simulate.INTEGRATORS` (spelt out: ``--help`` imports no solver)."""

Payload = dict[str, Any]


class _Parser(argparse.ArgumentParser):
    """argparse with rrvctl's one-line errors: ``rrvctl <command>: error: ...``, exit 2."""

    def error(self, message: str) -> None:
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


# --------------------------------------------------------------------------------------------
# argument types (argparse ``type=``): each refuses with the rule and the value


def _integer(text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer; got {text!r}") from None


def int_range(low: int, high: int | None = None, *, why: str = "") -> Callable[[str], int]:
    """An argparse type: an integer in ``[low, high]``; ``why`` explains the upper limit."""

    def parse(text: str) -> int:
        value = _integer(text)
        if value < low:
            raise argparse.ArgumentTypeError(f"must be >= {low}; got {value}")
        if high is not None and value > high:
            reason = f" ({why})" if why else ""
            raise argparse.ArgumentTypeError(f"must be <= {high}{reason}; got {value}")
        return value

    parse.__name__ = "integer"
    return parse


def float_range(
    low: float,
    high: float | None = None,
    *,
    unit: str,
    low_open: bool = True,
    why: str = "",
) -> Callable[[str], float]:
    """An argparse type: a finite number in ``(low, high]`` (``[low, high]`` if not ``low_open``)
    in ``unit``; ``why`` explains the limits."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be a number [{unit}]; got {text!r}") from None
        if not np.isfinite(value):
            raise argparse.ArgumentTypeError(f"must be finite [{unit}]; got {text!r}")
        reason = f" ({why})" if why else ""
        if value < low or (low_open and value == low):
            rule = ">" if low_open else ">="
            raise argparse.ArgumentTypeError(f"must be {rule} {low:g} [{unit}]{reason}; got {text}")
        if high is not None and value > high:
            raise argparse.ArgumentTypeError(f"must be <= {high:g} [{unit}]{reason}; got {text}")
        return value

    parse.__name__ = "number"
    return parse


def _speed_list(text: str) -> tuple[float, ...]:
    """An argparse type: comma-separated speeds > 0 [m/s]."""
    parse = float_range(0.0, limits.MAX_SPEED, unit="m/s", why=_SPEED_WHY)
    items = [item.strip() for item in text.split(",")]
    if not items or any(not item for item in items):
        raise argparse.ArgumentTypeError(f"must be speeds V1,V2,... [m/s]; got {text!r}")
    return tuple(parse(item) for item in items)


def _mass_scale_list(text: str) -> tuple[float, ...]:
    """An argparse type: comma-separated car-body mass factors in [0.5, 2]."""
    parse = float_range(
        0.5, 2.0, unit="-", low_open=False, why="a car body half to twice the preset's mass"
    )
    items = [item.strip() for item in text.split(",")]
    if any(not item for item in items):
        raise argparse.ArgumentTypeError(f"must be factors F1,F2,... in [0.5, 2]; got {text!r}")
    return tuple(parse(item) for item in items)


def _positive_int(text: str) -> int:
    value = _integer(text)
    if value <= 0:
        raise argparse.ArgumentTypeError(f"must be > 0; got {value}")
    return value


# --------------------------------------------------------------------------------------------
# shared options: one name, one meaning, in every sub-command


@dataclass(frozen=True)
class OutputOption:
    """An output-file option: its flag, ``args`` attribute and the formats it writes."""

    flag: str
    dest: str
    formats: tuple[str, ...]


def add_output_option(
    p: argparse.ArgumentParser,
    flag: str,
    *,
    formats: tuple[str, ...],
    help: str,
    dest: str | None = None,
    metavar: str | None = None,
) -> None:
    """An output file whose extension (case-insensitive) names its format, one of ``formats``.

    :func:`main` checks the extension and that the file can be written before the command
    runs; the command finds the format in ``args.formats[dest]``.
    """
    dest = dest or flag.lstrip("-").replace("-", "_")
    metavar = metavar or "FILE." + "|".join(formats).upper()
    p.add_argument(flag, dest=dest, metavar=metavar, help=help)
    outputs = [*(p.get_default("outputs") or ()), OutputOption(flag, dest, formats)]
    p.set_defaults(outputs=outputs)


def add_json(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print the result as JSON to stdout")


def add_preset(
    p: argparse.ArgumentParser, *, track_preset: bool = True, what: str = "vehicle"
) -> None:
    p.add_argument(
        "--preset",
        default=DEFAULT_PRESET,
        metavar="NAME|FILE.toml",
        help=f"{what} preset: a name from `rrvctl presets` or a .toml file (default "
        f"{DEFAULT_PRESET})",
    )
    if track_preset:
        p.add_argument(
            "--track-preset",
            metavar="NAME|FILE.toml",
            help="track preset (name or .toml file) replacing the one the vehicle preset names",
        )


def add_sleepers(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--sleepers",
        type=_positive_int,
        metavar="N",
        help="number of sleepers of the finite-element track (default the preset's)",
    )


def add_track(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--track",
        choices=("elastic", "rigid"),
        default="elastic",
        help="track model under the vehicle: the finite-element track or rigid rails "
        "(default elastic)",
    )


def add_model_options(p: argparse.ArgumentParser, *, track: bool = True) -> None:
    """``--preset``, ``--track-preset``, ``--sleepers`` and (with ``track``) ``--track``."""
    add_preset(p)
    add_sleepers(p)
    if track:
        add_track(p)


IRREGULARITY_SPECS = (
    "dip:length=1,depth=0.005 | bump:length=,height= | joint:length=,depth=[,shape=cosine|"
    "triangular] | sine:wavelength=W,amplitude=A[,start=0][,ramp_length=2W] | flat:length="
    "[,wheel=K][,shape=rounded|new] | fra:class=K[,seed=S] | german:low|high[,seed=S] | "
    "file:PATH.csv (distance [m], height [m])"
)
RANDOM_SPECS = "fra:class=K[,seed=S] | german:low|high[,seed=S]"


def add_irregularity(p: argparse.ArgumentParser, *, random_only: bool = False) -> None:
    p.add_argument(
        "--irregularity",
        required=True,
        metavar="SPEC",
        help=(
            f"random track irregularity: {RANDOM_SPECS} (S: the first Monte Carlo seed, default 0)"
            if random_only
            else f"rail irregularity under the wheels: {IRREGULARITY_SPECS}"
        ),
    )


_SPEED_WHY = "the fastest rail vehicles run at ~100 m/s; the model is not meant beyond"


def add_speed(p: argparse.ArgumentParser, *, default: float | None = None, note: str = "") -> None:
    p.add_argument(
        "--speed",
        type=float_range(0.0, limits.MAX_SPEED, unit="m/s", why=_SPEED_WHY),
        required=default is None,
        default=default,
        metavar="V",
        help=f"vehicle speed [m/s]{note}" + ("" if default is None else f" (default {default:g})"),
    )


def add_duration(p: argparse.ArgumentParser, *, default: float | None = None, what: str) -> None:
    p.add_argument(
        "--duration",
        type=float_range(0.0, unit="s"),
        required=default is None,
        default=default,
        metavar="T",
        help=f"{what} [s]" + ("" if default is None else f" (default {default:g})"),
    )


def add_frequencies(p: argparse.ArgumentParser, *, fmin: float, fmax: float, n: int) -> None:
    p.add_argument(
        "--fmin",
        type=float_range(0.0, unit="Hz"),
        default=fmin,
        metavar="HZ",
        help=f"lowest frequency [Hz] (default {fmin:g})",
    )
    p.add_argument(
        "--fmax",
        type=float_range(0.0, unit="Hz"),
        default=fmax,
        metavar="HZ",
        help=f"highest frequency [Hz] (default {fmax:g})",
    )
    p.add_argument(
        "--n",
        type=int_range(
            1, limits.MAX_FREQUENCIES, why="each is a sparse solve; 1e5 resolve any peak"
        ),
        default=n,
        metavar="N",
        help=f"number of frequencies, log-spaced (default {n})",
    )


def add_plot(p: argparse.ArgumentParser) -> None:
    add_output_option(
        p, "--plot", formats=("png", "pdf", "svg"), help="also write a figure (.png, .pdf, .svg)"
    )


def add_workers(p: argparse.ArgumentParser, *, default: int | None, what: str) -> None:
    default_text = "all cores" if default is None else str(default)
    p.add_argument(
        "--workers",
        type=int_range(1, limits.max_workers(), why="4 per core; more only add memory"),
        default=max(1, os.cpu_count() or 1) if default is None else default,
        metavar="N",
        help=f"processes {what} (default {default_text}; the result does not depend on it)",
    )


def add_scheduler(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--scheduler",
        metavar="tcp://HOST:PORT",
        help="run on this Dask distributed cluster instead of local processes (needs "
        "rrvctl[dask]; the result does not depend on it)",
    )


def add_seed(p: argparse.ArgumentParser, *, what: str) -> None:
    p.add_argument(
        "--seed",
        type=int_range(0, 2**63 - 1, why="a 64-bit seed"),
        default=0,
        metavar="S",
        help=f"seed of {what}, an integer >= 0 (default 0; the same seed gives the same result)",
    )


def add_control(p: argparse.ArgumentParser) -> None:
    """``--control``, ``--gains``, ``--sample-time``, ``--skyhook``."""
    p.add_argument(
        "--control",
        choices=("passive", "pid", "skyhook", "lqr"),
        default="passive",
        help="active suspension in the loop: none, a PID (the paper's with the gains of "
        "--gains, default its Table 2, or the engineering design of --gains), skyhook, or LQR "
        "on the rigid-track model (default passive)",
    )
    p.add_argument(
        "--gains",
        metavar="FILE.json",
        help="for --control pid: the output of `rrvctl tune --formulation paper --json` (the "
        "paper's PID gains) or of `rrvctl tune --json` (the engineering design: its discrete "
        "controller, controller_ss, on the preset's actuator)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="apply --gains tuned for another preset or other parameters (with a warning)",
    )
    p.add_argument(
        "--sample-time",
        type=float_range(
            0.0, 0.1, unit="s", why="a suspension controller samples at 10 Hz or faster"
        ),
        default=1e-3,
        metavar="S",
        help="PID sample time [s], zero-order hold (default 1e-3)",
    )
    p.add_argument(
        "--skyhook",
        type=float_range(
            0.0, limits.MAX_SKYHOOK_GAIN, unit="N s/m, N s/rad", why="beyond, the loop overflows"
        ),
        nargs=2,
        default=(3e4, 1e5),
        metavar=("C_BOUNCE", "C_PITCH"),
        help="skyhook damping gains for --control skyhook [N s/m, N s m/rad] (default 3e4 1e5)",
    )
    p.add_argument(
        "--ideal-actuator",
        action="store_true",
        help="the paper's loop with --control: an ideal force at once, no servo and no "
        "computation delay (bode and spectral comfort: the continuous loop; simulate and "
        "Monte Carlo: no bump stops either); default the preset's [actuator] servo and delay "
        "in the sampled loop that runs",
    )


# --------------------------------------------------------------------------------------------
# shared steps of the sub-commands


def _params(args: argparse.Namespace, *, dense: str | None = None) -> Parameters:
    """The parameter set of ``--preset``, ``--track-preset``, ``--sleepers``, refused at once if
    its model is too large to build or (``dense``: what the command does) to analyse densely."""
    params = load_preset(args.preset, track=getattr(args, "track_preset", None))
    if getattr(args, "sleepers", None) is not None:
        params = replace_path(params, "track.n_sleepers", args.sleepers)
    limits.check_model_size(params, track=getattr(args, "track", "elastic"), dense=dense)
    return params


def _check_frequencies(args: argparse.Namespace) -> np.ndarray:
    if args.fmin >= args.fmax:
        raise ParameterError(f"`--fmin` must be < `--fmax`; got {args.fmin:g} >= {args.fmax:g}")
    if warning := limits.frequency_range_warning(args.fmax):
        _note(args, warning, kind="warning")
    return np.geomspace(args.fmin, args.fmax, args.n)


def _note(args: argparse.Namespace, text: str, *, kind: str = "note") -> None:
    """One line on stderr that is neither an error nor progress: a note or a warning."""
    print(f"rrvctl {args.command}: {kind}: {text}", file=sys.stderr)


def _read_design(args: argparse.Namespace, params: Parameters, data: dict[str, Any]) -> Any:
    """The engineering design of a ``rrvctl tune --json`` output: its exported discrete
    controller (``controller_ss``), refused when designed for another actuator or damper than
    the preset's (which the command runs) unless ``--force`` (a warning)."""
    import dataclasses

    from ._validation import number
    from .digital import DiscreteController

    path = args.gains
    settings = data.get("settings") if isinstance(data.get("settings"), dict) else {}
    ours = dataclasses.asdict(params.actuator)
    differs = [
        f"actuator.{key} {value!r} (the preset's {ours.get(key)!r})"
        for key, value in (settings.get("actuator") or {}).items()
        if ours.get(key) != value
    ]
    if settings.get("damper_scale", 1.0) != 1.0:
        differs.append(f"damper_scale {settings['damper_scale']!r} (the preset's damper: 1)")
    if differs:
        what = (
            f"`--gains` file {path!r} was designed for another actuator or damper than the "
            f"preset's, which {args.command} runs: {', '.join(differs)}"
        )
        if not args.force:
            raise ParameterError(f"{what}; pass --force to apply it anyway")
        _note(args, f"{what}; applied anyway (--force)", kind="warning")
    force_limit = data.get("force_limit_n")
    try:
        return DiscreteController.from_dict(
            data.get("controller_ss"),
            force_limit=None if force_limit is None else number("force_limit_n", force_limit),
            description={"design": "engineering", "gains_file": path},
            what=f"`--gains` file {path!r}: controller_ss",
        )
    except ParameterError as err:
        raise ParameterError(str(err)) from None


def _read_gains(args: argparse.Namespace, params: Parameters) -> Any:
    """The ``channels`` of a ``rrvctl tune --formulation paper --json`` output (or
    ``{"u1": {...}, "u2": {...}}``) as gains per channel, or, for the output of the engineering
    formulation, its discrete controller (:func:`_read_design`); refused when tuned for other
    parameters than ``params`` unless ``--force`` (a warning)."""
    from ._io import read_json
    from ._validation import number
    from .tuning.tune import check_gains_provenance

    path = args.gains
    data = read_json(path, what="`--gains` file")
    warning = check_gains_provenance(
        data, params, source=f"`--gains` file {path!r}", force=args.force
    )
    if warning:
        _note(args, warning, kind="warning")
    if isinstance(data, dict) and data.get("formulation") == "engineering":
        return _read_design(args, params, data)
    channels = data.get("channels", data) if isinstance(data, dict) else None
    if not isinstance(channels, dict) or not set(channels) <= {"u1", "u2"} or not channels:
        raise ParameterError(
            f"`--gains` file {path!r} must hold `channels` with u1 and/or u2 gains (the output "
            "of `rrvctl tune --json`)"
        )
    out = {}
    for name, gains in channels.items():
        if not isinstance(gains, dict) or not {"kp", "ki", "kd"} <= set(gains):
            raise ParameterError(
                f"`--gains` file {path!r}: channel {name} needs numbers kp, ki, kd"
            )
        try:
            out[name] = tuple(number(f"{name}.{k}", gains[k]) for k in ("kp", "ki", "kd"))
        except ParameterError as err:
            raise ParameterError(f"`--gains` file {path!r}: {err}") from None
    return out


UNSTABLE_MARGINS_NOTE = (
    "  (the closed loop is unstable: these are the crossings of its loop gain, not margins; "
    "negative values say how far the loop is from stable)"
)


def _short_margins(margins: Any) -> str | None:
    """A note when a stable loop misses the usual robustness margins (the engineering
    formulation's constraints, 6 dB and 45 deg per channel), else None."""
    from .tuning.engineering import EngineeringSettings

    rule = EngineeringSettings()
    short = []
    for ch, m in (margins or {}).items():
        if not isinstance(m, dict):
            continue
        gm, pm = m.get("gain_margin_db"), m.get("phase_margin_deg")
        misses = [
            f"{label} {value:.3g} {unit}"
            for label, value, limit, unit in (
                ("gain margin", gm, rule.gain_margin_db, "dB"),
                ("phase margin", pm, rule.phase_margin_deg, "deg"),
            )
            if value is not None and np.isfinite(value) and value < limit
        ]
        if misses:
            short.append(f"{ch} ({', '.join(misses)})")
    if not short:
        return None
    return (
        f"  (stable, but {'; '.join(short)} below {rule.gain_margin_db:g} dB / "
        f"{rule.phase_margin_deg:g} deg: a small change of the plant, e.g. of the car-body mass, "
        "can destabilise it; not a loop to build)"
    )


TUNE_ADVICE = (
    "`rrvctl tune --json > design.json` (the engineering design, for the preset's actuator) or "
    "`rrvctl tune --formulation paper --json > gains.json` (the paper's, in its ideal loop: "
    "--ideal-actuator), then --gains FILE"
)
PAPER_GAINS_NOTE = (
    "--control pid without --gains uses the paper's Table 2 gains, tuned on the paper's own "
    f"model; for a PID tuned on this preset run {TUNE_ADVICE}"
)


def _controller(args: argparse.Namespace, params: Parameters) -> Any:
    from .controllers import PAPER_GAINS, PIDSuspension, Skyhook, lqr_suspension

    if args.gains and args.control != "pid":
        raise ParameterError("`--gains` goes with `--control pid`")
    if getattr(args, "ideal_actuator", False) and args.control == "passive":
        raise ParameterError("`--ideal-actuator` goes with `--control pid`, `skyhook` or `lqr`")
    if args.control == "passive":
        return None
    if args.control == "pid":
        if args.gains:
            gains = _read_gains(args, params)
            if not isinstance(gains, dict):  # the engineering design's discrete controller
                if getattr(args, "ideal_actuator", False):
                    raise ParameterError(
                        f"`--ideal-actuator` is the paper's loop; `--gains` file {args.gains!r} "
                        "is an engineering design, a discrete controller on the measured "
                        "signals made for the preset's actuator: drop --ideal-actuator"
                    )
                if not np.isclose(args.sample_time, gains.dt, rtol=1e-9):
                    raise ParameterError(
                        f"`--sample-time` {args.sample_time:g} s differs from the sample time "
                        f"{gains.dt:g} s of the design in `--gains` file {args.gains!r}, which "
                        "its discrete controller was made for"
                    )
                return gains
        else:
            _note(args, PAPER_GAINS_NOTE)
            gains = {k: (v.kp, v.ki, v.kd) for k, v in PAPER_GAINS.items()}
        zero = (0.0, 0.0, 0.0)
        return PIDSuspension.from_gains(
            gains.get("u1", zero), gains.get("u2", zero), sample_time=args.sample_time
        )
    if args.control == "skyhook":
        return Skyhook(c_bounce=args.skyhook[0], c_pitch=args.skyhook[1])
    from .linear import linearize
    from .model import build_model

    return lqr_suspension(linearize(build_model(params, track="rigid")))


def _paper_gains_context(args: argparse.Namespace, err: RrvctlError) -> RrvctlError:
    """``err`` with the reminder that the paper's gains ran, when they did."""
    if getattr(args, "control", None) == "pid" and not args.gains:
        return type(err)(
            f"{err}; the paper's Table 2 gains were used (no --gains): tune this preset's with "
            f"{TUNE_ADVICE}"
        )
    return err


# --------------------------------------------------------------------------------------------
# sub-commands: configure(parser) and run(args) -> (payload, text)

Result = tuple[Payload, Callable[[Payload], str]]


def configure_presets(p: argparse.ArgumentParser) -> None:
    add_json(p)


def run_presets(args: argparse.Namespace) -> Result:
    infos = list_presets()
    payload = {
        "default": DEFAULT_PRESET,
        "presets": [
            {"name": i.name, "kind": i.kind, "track": i.track, "citation": i.citation}
            for i in infos
        ],
    }

    def text(p: Payload) -> str:
        lines = []
        for item in p["presets"]:
            mark = " (default)" if item["name"] == p["default"] else ""
            track = f", on {item['track']}" if item["track"] else ""
            lines.append(f"{item['name']}{mark}  [{item['kind']}{track}]\n    {item['citation']}")
        return "\n".join(lines) + "\n"

    return payload, text


def configure_modes(p: argparse.ArgumentParser) -> None:
    add_model_options(p)
    add_json(p)
    p.add_argument("--all", action="store_true", help="list every mode, track modes included")
    p.add_argument(
        "--fmax",
        type=float_range(0.0, unit="Hz"),
        metavar="HZ",
        help="compute only the modes up to this frequency [Hz], by sparse shift-invert "
        "solves on a model above 2000 DOF (long tracks); without it every mode is computed "
        "(dense) and the text lists those up to 120 Hz",
    )


def run_modes(args: argparse.Namespace) -> Result:
    from .modal import SPARSE_ABOVE, modal_analysis
    from .model import build_model

    fmax = None if args.all else args.fmax
    # every mode is a dense analysis: refused at once if too large; --fmax is sparse
    params = _params(args, dense=None if fmax else "the dense modal analysis")
    model = build_model(params, track=args.track)
    method = "dense" if fmax is None or model.n_dof <= SPARSE_ABOVE else "sparse"
    analysis = modal_analysis(model, fmax=fmax, method=method)
    payload = {
        "preset": params.name,
        "track": args.track,
        "n_sleepers": params.track.n_sleepers if args.track == "elastic" else 0,
        "n_dof": model.n_dof,
        "fmax_hz": fmax,
        "method": method,
        "stability": analysis.stability().as_dict(),
        "modes": [m.as_dict() for m in analysis.sorted_for_display()],
    }
    listed = args.fmax if args.fmax is not None else 120.0

    def text(p: Payload) -> str:
        shown = p["modes"] if args.all else [m for m in p["modes"] if m["freq_hz"] <= listed]
        lines = [
            f"{p['preset']} on {p['track']} track: {p['n_dof']} DOF, {len(p['modes'])} modes "
            f"({len(shown)} shown{'' if args.all else f' up to {listed:g} Hz; --all for all'})",
            f"{'mode':<28}{'kind':<13}{'freq [Hz]':>10}{'damping [-]':>13}",
        ]
        lines += [
            f"{m['label']:<28}{m['kind']:<13}{m['freq_hz']:>10.3f}{m['damping_ratio']:>13.3f}"
            for m in shown
        ]
        lines.append(f"stability: {analysis.stability().summary()}")
        return "\n".join(lines) + "\n"

    return payload, text


def configure_static(p: argparse.ArgumentParser) -> None:
    add_model_options(p)
    add_json(p)


def run_static(args: argparse.Namespace) -> Result:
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

    def text(p: Payload) -> str:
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
        lines.append(f"{'displacement':<16}{'static':>14}  (z positive up, pitch nose-up)")
        for name, value in p["displacements_m"].items():
            unit = "mrad" if name.endswith("pitch") else "mm"
            lines.append(f"{name:<16}{value * 1e3:>14.4f}  {unit}")
        return "\n".join(lines) + "\n"

    return payload, text


def configure_receptance(p: argparse.ArgumentParser) -> None:
    add_preset(p, what="track (or vehicle, for the track it names)")
    add_sleepers(p)
    add_json(p)
    p.add_argument(
        "--at",
        choices=("sleeper", "midspan"),
        default="sleeper",
        help="rail-top point near the track centre: over a sleeper or midway between two "
        "(default sleeper)",
    )
    add_frequencies(p, fmin=5.0, fmax=3000.0, n=400)
    add_plot(p)


def run_receptance(args: argparse.Namespace) -> Result:
    import dataclasses
    from pathlib import Path

    from .frequency import receptance

    freq = _check_frequencies(args)
    # the track alone: a track file, or the track a vehicle preset names
    source = args.track_preset or args.preset
    track = load_track(source)
    if args.sleepers is not None:
        track = dataclasses.replace(track, n_sleepers=args.sleepers)
    limits.check_model_size(track)
    result = receptance(track, freq, at=args.at)
    if args.plot:
        from .plots import plot_receptance, save_figure

        artists = plot_receptance(result)
        save_figure(artists[0].figure, args.plot)
    payload = {"preset": Path(source).stem, **result.as_dict()}

    def text(p: Payload) -> str:
        mag = np.asarray(p["magnitude_m_per_n"])
        peak = int(np.argmax(mag))
        return (
            f"{p['preset']}: track receptance at {p['at']} (x = {p['position_m']:.2f} m)\n"
            f"static stiffness {p['static_stiffness_n_per_m'] / 1e6:.2f} MN/m; largest "
            f"receptance {mag[peak]:.3e} m/N at {p['freq_hz'][peak]:.1f} Hz\n"
        )

    return payload, text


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
    from .frequency import PROFILE_INPUT, frequency_response
    from .model import build_model
    from .signals import canonical_name, signal_unit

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
    if controller is not None:
        from .analysis import closed_loop_frequency_response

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
        curves[label] = active[:, 0] if wheel is None else active[:, 0, wheel]
    unit = _grouped(f"{signal_unit(args.output)}/{signal_unit(args.input)}")
    if args.plot:
        from .plots import plot_bode, save_figure

        artists = plot_bode(
            freq,
            curves,
            title=f"{params.name} ({args.track} track): H = {args.output} / {args.input}",
            ylabel="|H|",
            unit=unit,
        )
        save_figure(artists[0].figure, args.plot, literal=(params.name,))

    def curve(values: np.ndarray) -> Payload:
        return {
            "magnitude": np.abs(values).tolist(),
            "phase_deg": np.degrees(np.unwrap(np.angle(values))).tolist(),
        }

    payload = {
        "preset": params.name,
        "track": args.track,
        "input": args.input,
        "output": args.output,
        "unit": unit,
        "freq_hz": freq.tolist(),
        **curve(h),
    }
    if controller is not None:
        from .actuator import IDEAL_ACTUATOR
        from .analysis import sampled_loop_analysis

        ideal = args.ideal_actuator
        loop = sampled_loop_analysis(model, controller, actuator=IDEAL_ACTUATOR if ideal else None)
        payload["active"] = {
            "control": label,
            "loop": "ideal" if ideal else "sampled",
            **curve(curves[label]),
        }
        payload["loop"] = {
            "margins": loop["margins"],
            "sampled_spectral_radius": loop["sampled_spectral_radius"],
            "stability": loop["stability"],
            "actuator": loop["actuator"],
            "ideal_actuator": ideal,
        }
        if loop["stability"] == "unstable":
            _note(
                args,
                f"the {'ideal-actuator' if ideal else 'sampled'} closed loop is unstable "
                f"(spectral radius {loop['sampled_spectral_radius']:.6g}): its curve is no "
                "steady-state response",
                kind="warning",
            )

    def text(p: Payload) -> str:
        columns = {"passive": p}
        if "active" in p:
            columns[p["active"]["control"]] = p["active"]
        f = np.asarray(p["freq_hz"])
        rows: list[tuple[str, list[str]]] = [("", list(columns))]
        peaks = [int(np.argmax(c["magnitude"])) for c in columns.values()]
        mags = [c["magnitude"] for c in columns.values()]
        rows.append(
            (f"peak |H| [{p['unit']}]", [f"{m[i]:.4g}" for m, i in zip(mags, peaks, strict=True)])
        )
        rows.append(("at [Hz]", [f"{f[i]:.3f}" for i in peaks]))
        rows.append((f"|H| at {f[0]:g} Hz", [f"{c['magnitude'][0]:.4g}" for c in columns.values()]))
        rows.append(
            (f"|H| at {f[-1]:g} Hz", [f"{c['magnitude'][-1]:.4g}" for c in columns.values()])
        )
        if "active" in p:
            passive, active = np.asarray(p["magnitude"]), np.asarray(p["active"]["magnitude"])
            rows.append(
                (
                    "peak reduction [%]",
                    ["", f"{100 * (1 - active.max() / passive.max()):.1f}"],
                )
            )
        width = max(len(label) for label, _ in rows) + 2
        lines = [f"{p['preset']} ({p['track']} track): {p['input']} -> {p['output']}"]
        lines += [f"{label:<{width}}" + "".join(f"{c:>14}" for c in cells) for label, cells in rows]
        if "loop" in p:
            loop, act = p["loop"], p["loop"]["actuator"]
            if loop["ideal_actuator"]:
                lines.append(
                    f"{p['active']['control']}: the paper's continuous loop, ideal actuator (no "
                    "servo, no sampling, no computation delay)"
                )
                what = f"ideal actuator sampled at {act['sample_time']:g} s, no delay"
            else:
                lines.append(
                    f"{p['active']['control']}: the sampled loop that runs, at z = exp(j w dt) "
                    "(zero-order-hold equivalent towards the Nyquist frequency)"
                )
                what = (
                    f"{act['order']}-order servo {act['bandwidth_hz']:g} Hz, "
                    f"{act['computation_delay_samples']} sample delay at {act['sample_time']:g} s"
                )
            lines.append(
                f"sampled loop ({what}): "
                f"{loop['stability']}, spectral radius {loop['sampled_spectral_radius']:.6f}"
            )
            for ch, m in loop["margins"].items():
                lines.append(
                    f"  {ch}: gain margin {m['gain_margin_db']:.2f} dB, phase margin "
                    f"{m['phase_margin_deg']:.1f} deg, delay margin "
                    f"{1e3 * m['delay_margin_s']:.3g} ms, Ms {m['sensitivity_peak']:.3g}"
                )
            if loop["stability"] == "unstable":
                lines.append(UNSTABLE_MARGINS_NOTE)
            elif note := _short_margins(loop["margins"]):
                lines.append(note)
        return "\n".join(lines) + "\n"

    return payload, text


def _run_actuator(args: argparse.Namespace, params: Parameters, controller: Any) -> Any:
    """The actuator of a controlled time-domain run: the preset's, or with
    ``--ideal-actuator`` the paper's ideal force; None for a passive run."""
    if controller is None:
        return None
    return "ideal" if args.ideal_actuator else params.actuator


def _warn_unstable_loop(args: argparse.Namespace, model: Any, controller: Any) -> None:
    """A warning when the sampled linear loop of ``controller`` on the preset's actuator is
    unstable: a run then grows until the force saturation or the bump stops bound it."""
    from .analysis import sampled_loop_analysis

    loop = sampled_loop_analysis(model, controller)
    if loop["stability"] == "unstable":
        _note(
            args,
            f"the sampled closed loop on the preset's actuator is unstable (spectral radius "
            f"{loop['sampled_spectral_radius']:.6g}, growing at {loop['growth_rate']:.3g} 1/s "
            f"near {loop['dominant_pole_hz']:.3g} Hz): the run is bounded only by the force "
            "saturation and the bump stops",
            kind="warning",
        )


def _grouped(unit: str) -> str:
    """``m/s^2/m`` -> ``(m/s^2)/m``: a compound unit over another, unambiguous."""
    top, _, bottom = unit.rpartition("/")
    return f"({top})/{bottom}" if "/" in top else unit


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


def _law_path(path: str, law: str, both: bool) -> str:
    """``run.npz`` -> ``run.linear.npz`` when both contact laws are written."""
    if not both:
        return path
    stem, dot, suffix = path.rpartition(".")
    return f"{stem}.{law}.{suffix}" if dot else f"{path}.{law}"


def configure_simulate(p: argparse.ArgumentParser) -> None:
    add_model_options(p)
    add_json(p)
    add_irregularity(p)
    add_speed(p)
    add_duration(p, what="simulated time")
    p.add_argument(
        "--model",
        choices=("linear", "nonlinear", "both"),
        default="both",
        help="wheel-rail contact law: linearised at equilibrium, nonlinear Hertz with loss of "
        "contact, or both side by side (default both)",
    )
    p.add_argument(
        "--integrator",
        choices=INTEGRATOR_CHOICES,
        default="newmark",
        help="newmark: implicit average acceleration (default); zhai: explicit two-step, dt "
        "below its stability limit; solve_ivp: scipy's Radau, a slow reference",
    )
    p.add_argument(
        "--dt",
        type=float_range(0.0, unit="s"),
        metavar="S",
        help="time step [s] (default: chosen from the model's highest frequency, the "
        "excitation's wavelength and the controller's sample time)",
    )
    p.add_argument(
        "--frame",
        choices=("fixed", "moving", "window"),
        default="fixed",
        help="fixed: the vehicle stands and the irregularity passes under it (the paper's, "
        "default); moving: the vehicle travels along a track made long enough for the run, "
        "its contact points crossing the sleepers (nonlinear contact, newmark); window: the "
        "same on the track window that follows the vehicle (an endless track, fast)",
    )
    p.add_argument(
        "--moving",
        dest="frame",
        action="store_const",
        const="moving",
        help="the same as --frame moving",
    )
    add_output_option(
        p,
        "--out",
        formats=("npz", "csv"),
        help="also write the time histories (.npz or .csv); with --model both, "
        "FILE.linear.EXT and FILE.nonlinear.EXT",
    )
    add_plot(p)
    add_control(p)


def run_simulate(args: argparse.Namespace) -> Result:
    from ._io import check_output_path
    from .excitation import parse_spec
    from .model import build_model
    from .simulate import moving_parameters, simulate

    laws = ["linear", "nonlinear"] if args.model == "both" else [args.model]
    if args.frame != "fixed":
        if args.model == "linear":
            raise ParameterError(
                f"`--frame {args.frame}` runs the nonlinear contact (the linearisation holds at "
                "one place only); got --model linear"
            )
        laws = ["nonlinear"]
    outputs = {law: _law_path(args.out, law, len(laws) > 1) for law in laws} if args.out else {}
    for path in outputs.values():
        check_output_path(path, what="`--out`")
    params = _params(args)
    if args.frame == "moving":  # a track for the whole run, the vehicle at its start
        params = moving_parameters(params, speed=args.speed, duration=args.duration)
        limits.check_model_size(params, track=args.track)
    try:
        excitation = parse_spec(args.irregularity, wheel_radius=params.vehicle.wheel_radius)
    except ParameterError as err:
        raise ParameterError(f"`--irregularity` {args.irregularity!r}: {err}") from None
    if args.dt is not None:  # the grid checked before the model is built (again in simulate)
        shortest = float(excitation.shortest_length()) if excitation is not None else np.inf
        limits.check_time_grid(
            args.duration,
            args.dt,
            feature_time=shortest / args.speed if np.isfinite(shortest) else None,
            n_dof=limits.model_dofs(params, track=args.track),
        )
    model = build_model(params, track=args.track)
    controller = _controller(args, params)
    if controller is not None and not args.ideal_actuator:
        _warn_unstable_loop(args, model, controller)
    try:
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
                actuator=_run_actuator(args, params, controller),
                frame=args.frame,
            )
            for law in laws
        }
    except SimulationError as err:
        raise _paper_gains_context(args, err) from None
    if args.plot:
        from .plots import plot_time_histories, save_figure

        artists = plot_time_histories(results)
        artists[0].figure.suptitle(
            f"{params.name}, {args.irregularity} at {args.speed:g} m/s ({args.track} track)"
        )
        save_figure(artists[0].figure, args.plot, literal=(params.name, args.irregularity))
    for law, path in outputs.items():
        if args.formats["out"] == "csv":
            results[law].to_csv(path)
        else:
            results[law].to_npz(path)
    payload = {law: r.summary(list(SUMMARY_SIGNALS)) for law, r in results.items()}
    for law, result in results.items():
        payload[law]["dt_s"] = result.provenance["dt_s"]
        payload[law]["integrator"] = result.provenance["integrator"]
        payload[law]["actuator"] = result.provenance["actuator"]

    def text(p: Payload) -> str:
        rows = (
            ("carbody.acc_z", "m/s^2", 1.0),
            ("carbody.acc_pitch", "rad/s^2", 1.0),
            ("contact1.force", "kN", 1e-3),
        )
        lines = [f"{params.name}, {args.irregularity} at {args.speed:g} m/s, {args.duration:g} s"]
        lines.append(f"{'peak':<28}" + "".join(f"{law:>14}" for law in p))
        for name, unit, scale in rows:
            label = f"{name} [{unit}]"
            lines.append(
                f"{label:<28}" + "".join(f"{p[law]['peak'][name] * scale:>14.5g}" for law in p)
            )
        if "nonlinear" in p:
            loss = ", ".join(f"{x * 1e3:.2f}" for x in p["nonlinear"]["contact_loss_s"])
            lines.append(f"contact loss per wheel [ms]: {loss}")
        act = next(iter(p.values()))["actuator"]
        if isinstance(act, dict) and "order" in act:
            lines.append(
                f"actuator: the preset's, {act['order']}-order {act['bandwidth_hz']:g} Hz servo, "
                f"{act['computation_delay_samples']} sample delay at {act['sample_time']:g} s, "
                f"{act['force_limit'] / 1e3:g} kN, bump stops at +-{act['stroke_limit'] * 1e3:g} mm"
            )
        elif act == "ideal":
            lines.append("actuator: the paper's ideal force (no servo, no delay, no bump stops)")
        return "\n".join(lines) + "\n"

    return payload, text


def configure_tune(p: argparse.ArgumentParser) -> None:
    add_model_options(p, track=False)
    add_json(p)
    p.add_argument(
        "--formulation",
        choices=("engineering", "paper"),
        default="engineering",
        help="engineering (default): PID on the complementary-filtered car-body velocity, the "
        "preset's actuator and sensors in the exact sampled loop, Wb comfort over --speeds on "
        "--irregularity with stroke, force and margin constraints; paper: the paper's PID on "
        "the car-body displacement, ideal actuator, displacement cost on one dip",
    )
    p.add_argument(
        "--actuator-bandwidth",
        type=float_range(
            0.0,
            limits.MAX_ACTUATOR_BANDWIDTH,
            unit="Hz",
            why="half the Nyquist frequency of the 1 kHz controller",
        ),
        metavar="HZ",
        help="servo bandwidth of the actuator [Hz] (default the preset's [actuator]); with "
        "--formulation paper, a first-order lag of this bandwidth instead of the ideal force",
    )
    p.add_argument(
        "--force-limit",
        type=float_range(
            0.0,
            limits.MAX_ACTUATOR_FORCE,
            unit="N",
            why="beyond any secondary-suspension actuator",
        ),
        metavar="N",
        help="actuator force rating [N] (default the preset's [actuator] force_limit)",
    )
    p.add_argument(
        "--stroke-limit",
        type=float_range(
            0.0, limits.MAX_STROKE, unit="m", why="more than any secondary suspension travel"
        ),
        metavar="M",
        help="available secondary stroke [m], to the bump stops (default the preset's "
        "[actuator] stroke_limit)",
    )
    p.add_argument(
        "--irregularity",
        metavar="SPEC",
        default="fra:class=4",
        help=f"design random track irregularity: {RANDOM_SPECS} (default fra:class=4; only its "
        "spectrum is used)",
    )
    p.add_argument(
        "--speeds",
        type=_speed_list,
        metavar="V1,V2,...",
        default=(5.0, 10.0, 15.0, 20.0),
        help="design speeds [m/s] (default 5,10,15,20)",
    )
    p.add_argument(
        "--mass-scales",
        type=_mass_scale_list,
        metavar="F1,F2,...",
        help="car-body mass factors (pitch inertia scaled alike), each in [0.5, 2], at which "
        "the sampled loop must also meet the 6 dB / 45 deg margins and be stable, e.g. "
        "0.8,1.0,1.2 for a payload range; the preset's mass is always checked, comfort, stroke "
        "and force are judged at it (default: the preset's mass only)",
    )
    p.add_argument(
        "--channel",
        choices=("u1", "u2", "both"),
        default="both",
        help="PID to tune: u1 (car-body bounce), u2 (pitch), or both, u1 first (default both)",
    )
    p.add_argument(
        "--population",
        type=int_range(
            4, 10_000, why="the elite and the crossover need a few; 1e4 is 500 times the paper's"
        ),
        default=20,
        metavar="N",
        help="GA population size (default 20, the paper's)",
    )
    p.add_argument(
        "--generations",
        type=int_range(1, limits.MAX_EVALUATIONS, why="population x generations evaluations"),
        default=100,
        metavar="N",
        help="most GA generations; the stall test may stop earlier (default 100, the paper's)",
    )
    p.add_argument(
        "--crossover-fraction",
        type=float_range(0.0, 1.0, unit="-", low_open=False),
        metavar="F",
        help="crossover fraction of both channels, in [0, 1] (default the paper's 0.8 for u1, "
        "0.4 for u2)",
    )
    add_seed(p, what="the GA runs")
    add_workers(p, default=None, what="evaluating each generation")
    p.add_argument(
        "--checkpoint",
        metavar="BASE",
        help="GA checkpoint files BASE.u1.json and BASE.u2.json, rewritten after every generation",
    )
    p.add_argument("--resume", action="store_true", help="continue from the --checkpoint files")
    # the paper formulation's run over the dip; None until given, so that the engineering
    # formulation (whose design speeds are --speeds) can refuse them rather than ignore them
    p.add_argument(
        "--speed",
        type=float_range(0.0, limits.MAX_SPEED, unit="m/s", why=_SPEED_WHY),
        metavar="V",
        help="--formulation paper: vehicle speed over the dip [m/s] (default 7.5, the paper's; "
        "the engineering design's speeds are --speeds)",
    )
    low, high = limits.TUNE_DURATION
    p.add_argument(
        "--duration",
        type=float_range(
            low,
            high,
            unit="s",
            low_open=False,
            why="half a car-body bounce period at least, 20 times the paper's 3 s at most",
        ),
        metavar="T",
        help=f"--formulation paper: simulated time of each GA evaluation [s], in "
        f"[{low:g}, {high:g}] (default 3, the paper's)",
    )
    add_scheduler(p)


def run_tune(args: argparse.Namespace) -> Result:
    import dataclasses

    from ._io import check_output_path, read_json
    from .tuning import GASettings
    from .tuning.engineering import INFEASIBLE, EngineeringSettings
    from .tuning.tune import TuneSettings, tune

    if args.resume and not args.checkpoint:
        raise ParameterError("`--resume` needs `--checkpoint FILE`")
    engineering = args.formulation == "engineering"
    for option, value in (("--speed", args.speed), ("--duration", args.duration)):
        if engineering and value is not None:
            raise ParameterError(
                f"`{option}` sets the paper formulation's run over the dip (with `--formulation "
                f"paper`); the engineering design is judged on random track at `--speeds`; got "
                f"{option} {value:g}"
            )
    if not engineering and args.mass_scales is not None:
        raise ParameterError(
            "`--mass-scales` constrains the engineering design's margins over the car-body "
            "mass (`--formulation engineering`); the paper formulation has no margin constraint; "
            f"got --mass-scales {','.join(f'{v:g}' for v in args.mass_scales)}"
        )
    channels = ["u1", "u2"] if args.channel == "both" else [args.channel]
    if args.checkpoint:
        for channel in channels:
            path = f"{args.checkpoint}.{channel}.json"
            # readable JSON before any work (its contents are checked on resume); a later
            # channel's file exists only if the interrupted run had reached it
            if args.resume and (channel == channels[0] or os.path.lexists(path)):
                read_json(path, what="`--checkpoint` file")
            check_output_path(path, what="`--checkpoint`")
    if args.population * args.generations > limits.MAX_EVALUATIONS:
        raise ParameterError(
            f"`--population` x `--generations` = {args.population * args.generations} GA "
            f"evaluations per channel, more than {limits.MAX_EVALUATIONS:.0e} (at ~2 ms each, "
            "over half an hour on one core; the paper's GA makes 2000)"
        )
    params = _params(args, dense="the modal reduction of the GA plant")
    profile = _random_track(args.irregularity, params.vehicle.wheel_radius)
    fractions = {"u1": 0.8, "u2": 0.4}
    if args.crossover_fraction is not None:
        fractions = {"u1": args.crossover_fraction, "u2": args.crossover_fraction}
    ga = GASettings(
        population_size=args.population,
        generations=args.generations,
        mutation="adaptive_feasible",
        penalty=INFEASIBLE if engineering else GASettings().penalty,
    )
    actuator = params.actuator
    if args.actuator_bandwidth is not None and engineering:
        actuator = dataclasses.replace(actuator, bandwidth_hz=args.actuator_bandwidth)
    design = EngineeringSettings(
        speeds=args.speeds,
        profile=profile,
        actuator=actuator,
        stroke_limit=args.stroke_limit,
        force_limit=args.force_limit,
        ga=ga if engineering else dataclasses.replace(ga, penalty=INFEASIBLE),
        crossover_fractions=fractions,
        carbody_mass_scales=args.mass_scales or (1.0,),
    )
    workers = 1 if args.scheduler else args.workers
    if engineering:
        result = tune(
            params,
            formulation="engineering",
            engineering=design,
            channels=channels,
            seed=args.seed,
            workers=workers,
            scheduler=args.scheduler,
            checkpoint=args.checkpoint,
            resume=args.resume,
            progress=_on_terminal(),
        )
    else:
        lag = (
            None if args.actuator_bandwidth is None else 1.0 / (2 * np.pi * args.actuator_bandwidth)
        )
        run = {"speed": args.speed, "duration": args.duration}  # TuneSettings' defaults if None
        settings = TuneSettings(
            **{key: value for key, value in run.items() if value is not None},
            ga=ga,
            crossover_fractions=fractions,
            actuator_time_constant=lag,
            force_limit=args.force_limit,
        )
        result = tune(
            params,
            channels=channels,
            settings=settings,
            engineering=design,
            seed=args.seed,
            workers=workers,
            scheduler=args.scheduler,
            checkpoint=args.checkpoint,
            resume=args.resume,
            progress=_on_terminal(),
        )
    payload = result.as_dict()

    def design_lines(p: Payload) -> list[str]:
        lines = []
        radius = p["sampled_spectral_radius"]
        verdict = (p.get("sampled_stability") or {}).get("classification", "")
        settings = p.get("settings") or {}
        act = p.get("actuator") or settings.get("actuator") or {}
        dt = act.get("sample_time", settings.get("sample_time_s"))
        at = f" at {dt:g} s" if dt else ""
        if act.get("order") == 0:  # the paper formulation's loop
            what = f"the paper's ideal actuator, the PID sampled{at}, no computation delay"
        elif act.get("order") is not None:
            delay = act.get("computation_delay_samples", 0)
            what = (
                f"{act['order']}-order actuator {act['bandwidth_hz']:g} Hz, {delay} sample "
                f"delay{at}"
            )
        else:
            what = ""
        lines.append(
            f"sampled loop{f' ({what})' if what else ''}: {verdict + ', ' if verdict else ''}"
            f"spectral radius {radius:.6g}"
        )
        margins = p.get("margins") or {}
        for ch in ("u1", "u2"):
            m = margins.get(ch) if isinstance(margins, dict) else None
            if m:

                def num(key: str, m: dict = m) -> str:  # null in the JSON: infinite (no crossover)
                    return "inf" if m.get(key) is None else f"{m[key]:.3g}"

                lines.append(
                    f"  {ch}: gain margin {num('gain_margin_db')} dB, phase margin "
                    f"{num('phase_margin_deg')} deg, Ms {num('sensitivity_peak')}"
                )
        for scale, by in (p.get("margins_by_mass_scale") or {}).items():
            radius_f = (p.get("spectral_radius_by_mass_scale") or {}).get(scale)
            cells = []
            for ch in ("u1", "u2"):
                m = by.get(ch) if isinstance(by, dict) else None
                if m:
                    gm, pm = m.get("gain_margin_db"), m.get("phase_margin_deg")
                    gm_s = "inf" if gm is None else f"{gm:.3g}"
                    pm_s = "inf" if pm is None else f"{pm:.3g}"
                    cells.append(f"{ch} {gm_s} dB / {pm_s} deg")
            if isinstance(by, dict) and "error" in by:
                cells.append(f"margins not computed: {by['error']}")
            rad = "" if radius_f is None else f", spectral radius {radius_f:.6g}"
            lines.append(f"  car-body mass x {float(scale):g}: {', '.join(cells)}{rad}")
        verdict = p.get("sampled_stability") or {}
        if verdict.get("classification") == "unstable" and margins:
            lines.append(UNSTABLE_MARGINS_NOTE)
        elif margins and (note := _short_margins(margins)):
            lines.append(note)
        comfort = p.get("comfort") or {}
        if comfort.get("active"):
            lines.append("speed [m/s]  Wb front / rear end, active vs passive [%]  3-sigma "
                         "stroke [mm]  force peak [kN]")  # fmt: skip
            red = comfort["reduction_pct"]
            for i, v in enumerate(p["speeds_m_per_s"]):
                lines.append(
                    f"  {v:6.3g}      {-red['carbody.acc_front_end'][i]:+6.1f} / "
                    f"{-red['carbody.acc_rear_end'][i]:+6.1f}                  "
                    f"{1e3 * p['stroke_3sigma_m'][i]:6.1f}            "
                    f"{1e-3 * p['force_peak_n'][i]:6.2f}"
                )
        if p.get("gradient_stroke_unbounded"):
            lines.append(
                "gradient stroke: unbounded: the loop holds an absolute height (F(0) = -1: the "
                "stroke follows every change of track level)"
            )
        elif p.get("gradient_stroke_m"):
            qs = ", ".join(f"{1e3 * s:.3g}" for s in p["gradient_stroke_m"])
            lines.append(f"gradient stroke (quasi-static, per speed) [mm]: {qs}")
        lines.append(
            f"limits: stroke {1e3 * p['stroke_limit_m']:.3g} mm, force "
            f"{1e-3 * p['force_limit_n']:.3g} kN; feasible: {p.get('feasible')}"
        )
        return lines

    def text(p: Payload) -> str:
        lines = [
            f"{p['preset']}: PID gains tuned by the GA, {p['formulation']} formulation "
            f"(seed {p['seed']})"
        ]
        for name, ch in p["channels"].items():
            lines.append(
                f"  {name}: Kp = {ch['kp']:.4g}, Ki = {ch['ki']:.4g}, Kd = {ch['kd']:.4g}, "
                f"cost {ch['cost']:.4g} after {ch['n_evaluations']} evaluations, "
                f"{ch['penalised']} penalised"
            )
            if p["formulation"] == "engineering" and ch["cost"] >= INFEASIBLE:
                lines.append(
                    f"  {name}: no candidate met every constraint; these are the least "
                    "infeasible gains (the design's checks below judge the two channels together)"
                )
        if p["formulation"] == "paper":
            lines.append(
                "continuous closed loop (the paper's ideal actuator, full model): "
                f"{result.stability.summary()}"
            )
            for law in ("linear_check", "nonlinear_check"):
                red = p[law]["reduction_pct"]
                lines.append(
                    f"{law.split('_')[0]:>9}: peak reduction vertical "
                    f"{red['carbody.acc_z']:.1f} %, pitch {red['carbody.acc_pitch']:.1f} %"
                )
        lines.extend(design_lines(p))
        return "\n".join(lines) + "\n"

    return payload, text


_SEED_KEY = re.compile(r"[:,]\s*seed\s*=", re.IGNORECASE)


def _random_track(spec: str, wheel_radius: float) -> Any:
    """The ``--irregularity`` of ``comfort``: a random profile (fra or german) only."""
    from .excitation import parse_spec

    if spec.partition(":")[0].strip().lower() not in ("fra", "german"):  # before any file read
        raise ParameterError(
            f"`--irregularity` must be a random profile, {RANDOM_SPECS.replace(' | ', ' or ')}; "
            f"got {spec!r}"
        )
    try:
        return parse_spec(spec, wheel_radius=wheel_radius)  # a RandomProfile for fra, german
    except ParameterError as err:
        raise ParameterError(f"`--irregularity` {spec!r}: {err}") from None


def configure_comfort(p: argparse.ArgumentParser) -> None:
    add_model_options(p)
    add_json(p)
    add_irregularity(p, random_only=True)
    add_speed(p)
    p.add_argument(
        "--method",
        choices=("spectral", "montecarlo", "both"),
        default="both",
        help="spectral: output PSD of the linear model from the track PSD; montecarlo: "
        "nonlinear time-domain runs on random profiles; both side by side (default both)",
    )
    p.add_argument(
        "--seeds",
        type=int_range(1, limits.MAX_SEEDS, why="1000 give the mean to ~3 % of one run's spread"),
        default=3,
        metavar="N",
        help="number of Monte Carlo runs, seeds S, S+1, ... (default 3)",
    )
    add_duration(p, default=20.0, what="simulated time of each Monte Carlo run")
    p.add_argument(
        "--contact",
        choices=("nonlinear", "linear"),
        default="nonlinear",
        help="contact law of the Monte Carlo runs (default nonlinear)",
    )
    add_workers(p, default=1, what="running the Monte Carlo seeds")
    add_scheduler(p)
    add_control(p)


def run_comfort(args: argparse.Namespace) -> Result:
    from .model import build_model
    from .stochastic import montecarlo, spectral_response

    active = args.control != "passive"
    params = _params(args, dense="the closed-loop state-space model" if active else None)
    profile = _random_track(args.irregularity, params.vehicle.wheel_radius)
    model = build_model(params, track=args.track)
    controller = _controller(args, params)
    payload: Payload = {
        "preset": params.name,
        "irregularity": args.irregularity,
        "track": args.track,
        "speed_m_per_s": args.speed,
        "control": args.control,
        "loop": "passive" if controller is None else "ideal" if args.ideal_actuator else "sampled",
    }
    try:
        if args.method in ("spectral", "both"):
            resp = spectral_response(
                model, profile, args.speed, controller=controller, ideal=args.ideal_actuator
            )
            payload["spectral"] = resp.as_dict()
        if args.method in ("montecarlo", "both"):
            first = profile.seed if _SEED_KEY.search(args.irregularity) else 0
            runs = montecarlo(
                model,
                profile,
                args.speed,
                seeds=range(first, first + args.seeds),
                duration=args.duration,
                controller=controller,
                actuator=_run_actuator(args, params, controller),
                contact=args.contact,
                workers=1 if args.scheduler else args.workers,
                scheduler=args.scheduler,
            )
            payload["montecarlo"] = runs.as_dict()
    except RrvctlError as err:
        if str(err).startswith("`controller` ") and controller is not None:
            # the Python parameter is the command's --control (and --gains)
            given = f"--control {args.control}" + (f" --gains {args.gains}" if args.gains else "")
            err = type(err)(f"`{given}`{str(err)[len('`controller`') :]}")
        raise _paper_gains_context(args, err) from None

    def text(p: Payload) -> str:
        methods = [m for m in ("spectral", "montecarlo") if m in p]
        rows = [
            ("rms", "rms [m/s^2]"),
            ("weighted_rms", "Wk-weighted rms [m/s^2]"),
            ("weighted_rms_wb", "Wb-weighted rms [m/s^2]"),
            ("sperling_wz", "Sperling Wz [-]"),
            ("nmv", "N_MV vertical [-]"),
        ]
        loop = {
            "passive": "",
            "sampled": " (sampled loop with the preset's actuator)",
            "ideal": " (the paper's ideal actuator)",
        }[p["loop"]]
        lines = [
            f"{p['preset']} ({p['track']} track), {p['irregularity']} at {p['speed_m_per_s']:g} "
            f"m/s, {p['control']}{loop}: car-body vertical acceleration",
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

    return payload, text


def configure_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--out",
        metavar="DIR",
        default="rrvctl-report",
        help="output folder (default ./rrvctl-report); finished studies are cached in it",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="fewer GA generations, coarser sweeps (one to two minutes on 2 idle cores; the "
        "full run about 10 minutes)",
    )
    add_preset(p, track_preset=False)
    add_seed(p, what="every random choice (GA, random track)")
    add_workers(p, default=None, what="for the GA and the sweeps")
    add_scheduler(p)
    p.add_argument(
        "--force",
        action="store_true",
        help="overwrite a report.md, report.html or results.json in --out that rrvctl did not "
        "write (or that was edited since)",
    )


def run_reproduce(args: argparse.Namespace) -> Result:
    from .reproduce import reproduce  # checks --out before any study

    report = reproduce(
        args.out,
        preset=args.preset,
        quick=args.quick,
        seed=args.seed,
        workers=1 if args.scheduler else args.workers,
        scheduler=args.scheduler,
        force=args.force,
    )
    cached = sum(r.cached for r in report.studies.values())
    payload = {
        "n_studies": len(report.studies),
        "n_cached": cached,
        "run_time_s": report.run_time_s,
        "report_md": str(report.report_md),
        "report_html": str(report.report_html),
        "results_json": str(report.results_json),
    }

    def text(p: Payload) -> str:
        return (
            f"rrvctl reproduce: {p['n_studies']} studies ({p['n_cached']} from the cache) in "
            f"{p['run_time_s']:.0f} s\nreport: {p['report_md']}\n        {p['report_html']}\n"
            f"        {p['results_json']}\n"
        )

    return payload, text


def configure_bench(p: argparse.ArgumentParser) -> None:
    add_json(p)
    p.add_argument(
        "--quick",
        action="store_true",
        help="short windows and a small GA (about 30 s on 2 idle cores, longer when they are "
        "shared; the full benchmark about 4 minutes)",
    )
    add_output_option(p, "--out", formats=("json",), help="also write the result as JSON")
    add_workers(p, default=2, what="of the parallel GA case")
    add_scheduler(p)


def run_bench(args: argparse.Namespace) -> Result:
    from ._io import write_text_atomic
    from .bench import format_table, run_benchmark

    result = run_benchmark(quick=args.quick, workers=args.workers, scheduler=args.scheduler)
    if args.out:
        write_text_atomic(args.out, json.dumps(result, indent=2) + "\n")
    return result, format_table


# --------------------------------------------------------------------------------------------
# the parser


@dataclass(frozen=True)
class Command:
    """A sub-command: its name, one-line summary, description, options and body."""

    name: str
    summary: str
    description: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], Result]


COMMANDS: tuple[Command, ...] = (
    Command(
        "presets",
        "list the shipped parameter presets",
        "List the shipped vehicle and track presets with the published source of each.",
        configure_presets,
        run_presets,
    ),
    Command(
        "modes",
        "natural frequencies and damping of the coupled model",
        "Modal analysis of the vehicle on the track (or on rigid rails): natural "
        "frequencies [Hz] and damping ratios, each mode labelled by the body that dominates it.",
        configure_modes,
        run_modes,
    ),
    Command(
        "static",
        "static equilibrium under gravity (nonlinear contact)",
        "Static equilibrium under gravity with the nonlinear Hertz contact: wheel loads, "
        "contact compression and stiffness, and the displacement of each body.",
        configure_static,
        run_static,
    ),
    Command(
        "receptance",
        "direct receptance of the track alone at the rail top",
        "Direct receptance |w/F| [m/N] of the track alone (no vehicle) at the rail top near the "
        "track centre, over a sleeper or at midspan, and its static stiffness.",
        configure_receptance,
        run_receptance,
    ),
    Command(
        "bode",
        "frequency response between any named input and output",
        "Frequency response H = output / input of the linearised coupled model between any "
        "named input and output, passive and, with --control, active side by side. The active "
        "curve is the sampled loop that runs (the preset's [actuator] servo, computation delay, "
        "zero-order hold and the discrete controller) at z = exp(j w dt), up to the Nyquist "
        "frequency; above ~0.1-0.2 of the sampling frequency it is the zero-order-hold "
        "equivalent of the continuous output. --ideal-actuator draws the paper's continuous "
        "loop with an ideal actuator instead.",
        configure_bode,
        run_bode,
    ),
    Command(
        "simulate",
        "time-domain run, linear and nonlinear contact",
        "Time-domain run of the coupled model over a rail irregularity, with the linearised and "
        "the nonlinear Hertz contact side by side, passive or with an active suspension. With "
        "--control the actuators are the preset's [actuator]: servo, computation delay, force "
        "saturation and bump stops, the controller sampled at its sample time; "
        "--ideal-actuator gives the paper's ideal force without delay or bump stops.",
        configure_simulate,
        run_simulate,
    ),
    Command(
        "tune",
        "GA tuning of the PID active suspension (engineering or the paper's formulation)",
        "Tune the PID gains of the active secondary suspension with the genetic algorithm (u1 "
        "then u2). The engineering formulation (default) designs for Wb comfort on random "
        "track with the real actuator and sensors under stroke, force and margin constraints; "
        "the paper's reproduces its displacement cost on the ideal plant and checks the gains "
        "on the full linear and nonlinear models (its --json output is the --gains file of "
        "simulate, bode and comfort).",
        configure_tune,
        run_tune,
    ),
    Command(
        "comfort",
        "ride comfort on a random track: spectral, Monte Carlo",
        "Ride comfort of the car body on a random track (ISO 2631-1, EN 12299, Sperling): the "
        "spectral estimate of the linear model and Monte Carlo runs of the nonlinear simulator. "
        "With --control both run the loop that runs: the preset's [actuator] servo, computation "
        "delay and the digital controller (the spectral estimate from the exact sampled loop, "
        "refused when that loop is unstable; the Monte Carlo runs with force saturation and "
        "bump stops); --ideal-actuator gives the paper's loop with an ideal actuator.",
        configure_comfort,
        run_comfort,
    ),
    Command(
        "reproduce",
        "every study of the paper: report.md, report.html, results.json",
        "Run every study of the paper and beyond into a folder: report.md, report.html, "
        "results.json and figures/. Finished studies are cached, so a run picks up where an "
        "interrupted one stopped.",
        configure_reproduce,
        run_reproduce,
    ),
    Command(
        "bench",
        "performance benchmark: each case against its baseline",
        "Performance benchmark: each case (time step, GA evaluation, frequency response, ...) "
        "timed against its baseline, target against achieved.",
        configure_bench,
        run_bench,
    ),
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rrvctl`` (exposed for the docs and the tests)."""
    parser = _Parser(
        prog="rrvctl",
        description="Vertical dynamics and active suspension of a road-rail vehicle on an "
        "elastic track.",
    )
    parser.add_argument("--version", action="version", version=f"rrvctl {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, parser_class=_Parser, metavar="COMMAND"
    )
    for command in COMMANDS:
        p = sub.add_parser(command.name, help=command.summary, description=command.description)
        p.set_defaults(run=command.run, outputs=[])
        command.configure(p)
    return parser


# --------------------------------------------------------------------------------------------
# running


def _on_terminal() -> bool:
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


PROGRESS_LOGGERS = {"reproduce": ("rrvctl.reproduce",)}
"""Sub-command -> the loggers whose progress it shows off a terminal (default all of rrvctl's):
``reproduce`` shows one line per study, not the GA blocks of the studies inside it."""


@contextmanager
def _progress_log(command: str) -> Iterator[None]:
    """Off a terminal (a log, CI), the library's progress records as lines on stderr."""
    if _on_terminal():
        yield
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(asctime)s %(message)s", "%H:%M:%S"))
    loggers = [logging.getLogger(name) for name in PROGRESS_LOGGERS.get(command, ("rrvctl",))]
    previous = [logger.level for logger in loggers]
    for logger in loggers:
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
    try:
        yield
    finally:
        for logger, level in zip(loggers, previous, strict=True):
            logger.removeHandler(handler)
            logger.setLevel(level)


def _check_environment() -> None:
    """Environment variables rrvctl's libraries read at import, checked with a clear message."""
    text = os.environ.get("NUMBA_NUM_THREADS")
    if text is not None:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise ParameterError(
                f"environment variable NUMBA_NUM_THREADS must be an integer >= 1 (threads of "
                f"the compiled kernels); got {text!r}: unset it or give e.g. 1"
            )
    limits.memory_limit_bytes()  # RRVCTL_MEMORY_LIMIT


def _check_outputs(args: argparse.Namespace) -> None:
    from ._io import check_output_path, output_format

    args.formats = {}
    for option in args.outputs:
        path = getattr(args, option.dest)
        if path is None:
            continue
        what = f"`{option.flag}`"
        args.formats[option.dest] = output_format(path, option.formats, what=what)
        check_output_path(path, what=what)


class _StdoutError(Exception):
    """Standard output could not be written (``> /dev/full``, a closed descriptor)."""


def _write_stdout(text: str) -> None:
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as err:
        raise _StdoutError(err.strerror or str(err)) from None


def _silence_stdout() -> None:
    """After a failed write to stdout, point it at /dev/null: no second error at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # not a real file (captured in a test)
        pass


def _interrupted(args: argparse.Namespace, argv: Sequence[str] | None, code: int) -> int:
    """One line after SIGINT (code 130) or SIGTERM (143): how to resume, where one can."""
    import shlex

    words = list(sys.argv[1:] if argv is None else argv)
    again = shlex.join(["rrvctl", *words, *([] if "--resume" in words else ["--resume"])])
    if args.command == "tune" and getattr(args, "checkpoint", None):
        hint = f"; resume with: {again}"
    elif args.command == "tune":
        hint = "; nothing saved (with --checkpoint FILE a run can be resumed)"
    elif args.command == "reproduce":
        hint = f"; resume with: {shlex.join(['rrvctl', *words])} (finished studies are cached)"
    else:
        hint = ""
    print(f"rrvctl {args.command}: interrupted{hint}", file=sys.stderr)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rrvctl`` console script; returns the exit code."""
    from ._signals import EXIT_SIGINT, EXIT_SIGTERM, Terminated, handling_signals

    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
    except SystemExit as exit_:  # --help, --version, or a usage error already printed
        return int(exit_.code or 0) if not isinstance(exit_.code, str) else EXIT_USAGE
    if extra:  # in the sub-command's words, not the top-level parser's
        print(
            f"rrvctl {args.command}: error: unrecognized arguments: {' '.join(extra)} "
            f"(see rrvctl {args.command} --help)",
            file=sys.stderr,
        )
        return EXIT_USAGE
    prefix = f"rrvctl {args.command}: error:"
    try:
        with handling_signals():
            _check_environment()
            _check_outputs(args)
            with _progress_log(args.command):
                payload, text = args.run(args)
            as_json = getattr(args, "json", False)
            _write_stdout(json.dumps(payload, indent=2) + "\n" if as_json else text(payload))
    except KeyboardInterrupt:
        return _interrupted(args, argv, EXIT_SIGINT)
    except Terminated:
        return _interrupted(args, argv, EXIT_SIGTERM)
    except ParameterError as err:
        print(f"{prefix} {err}", file=sys.stderr)
        return EXIT_USAGE
    except RrvctlError as err:
        print(f"{prefix} {err}", file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:  # e.g. `rrvctl modes --json | head`
        _silence_stdout()
        return 0
    except MemoryError:
        print(f"{prefix} out of memory; try a smaller problem", file=sys.stderr)
        return EXIT_FAILURE
    except _StdoutError as err:
        _silence_stdout()
        print(f"{prefix} cannot write to standard output: {err}", file=sys.stderr)
        return EXIT_FAILURE
    except OSError as err:  # a write that failed after the checks (disk full, ...)
        where = f" {str(err.filename)!r}" if err.filename else ""
        print(f"{prefix} cannot write{where}: {err.strerror or err}", file=sys.stderr)
        return EXIT_FAILURE
    return 0


def _run() -> Any:  # pragma: no cover - python -m rrvctl
    sys.exit(main())
