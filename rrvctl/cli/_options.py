"""The shared options of the sub-commands, their argument types and what they give: one name,
one meaning, in every sub-command."""

from __future__ import annotations

import argparse
import os
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import limits
from ..exceptions import ParameterError, RrvctlError
from ..parameters import Parameters, replace_path
from ..presets import DEFAULT_PRESET, load_preset, track_file
from ._output import EXIT_USAGE, _note

INTEGRATOR_CHOICES = ("newmark", "zhai", "solve_ivp")
"""Keys of :data:`rrvctl.simulate.INTEGRATORS` (spelt out: ``--help`` imports no solver)."""

# --------------------------------------------------------------------------------------------
# a sub-command: its options, its run, the text of its result

Payload = dict[str, Any]
"""The JSON-able result of a sub-command (``--json`` prints it)."""
Result = tuple[Payload, Callable[[Payload], str]]
"""What a sub-command's ``run(args)`` returns: its payload and the function rendering it as text."""


@dataclass(frozen=True)
class Command:
    """A sub-command: its name, one-line summary, description, options and body."""

    name: str
    summary: str
    description: str
    configure: Callable[[argparse.ArgumentParser], None]
    run: Callable[[argparse.Namespace], Result]


_NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(?i:inf|infinity|nan)$")
"""What a command line's negative number looks like (argparse's own misses ``-1e-4``)."""


class _Parser(argparse.ArgumentParser):
    """argparse with rrvctl's one-line errors: ``rrvctl <command>: error: ...``, exit 2.

    A negative number in exponent form (``--dt -1e-4``), or ``-inf``, is read as the option's
    value, so that its range check explains the refusal: argparse before Python 3.13 takes it
    for an option and says only "expected one argument".
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_NUMBER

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
    in ``unit``; ``why`` explains the upper limit (the lower one where there is no upper)."""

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
            low_reason = reason if high is None else ""
            raise argparse.ArgumentTypeError(
                f"must be {rule} {low:g} [{unit}]{low_reason}; got {text}"
            )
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


def _sensor_noise_pair(text: str) -> tuple[float, float]:
    """An argparse type: ``A,S``, the accelerometers' [m/s^2] and the stroke sensors' [m] rms
    noise per sample, each >= 0."""
    items = [item.strip() for item in text.split(",")]
    if len(items) != 2 or not all(items):
        raise argparse.ArgumentTypeError(
            f"must be two rms levels A,S (accelerometer [m/s^2], stroke sensor [m]); got {text!r}"
        )
    acc = float_range(0.0, 1.0, unit="m/s^2", low_open=False, why="0 to about 100 mg")(items[0])
    stroke = float_range(0.0, 0.01, unit="m", low_open=False, why="0 to 10 mm")(items[1])
    return acc, stroke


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


SMOOTH_SPECS = ("none", "smooth")
"""``--irregularity`` names of a perfectly smooth rail: no excitation but the track's own (the
sleeper passing of ``--frame moving`` and ``window``)."""

IRREGULARITY_SPECS = (
    "none (alias smooth: a smooth rail) | dip:length=1,depth=0.005 | bump:length=1,"
    "height=0.005 | joint:length=1,depth=0.003[,shape=cosine|triangular] | "
    "sine:wavelength=W,amplitude=A[,start=0][,ramp_length=2W] | flat:length=0.05[,wheel=1]"
    "[,shape=rounded|new] | hump:radius=2000,height=0.2 | grade:radius=2000,change=0.025 | "
    "fra:class=K[,seed=S] | german:low|high[,seed=S] | file:PATH.csv (distance [m], height "
    "[m]); lengths in m, a key left out takes the value shown (the run prints them all)"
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


def add_ride_options(p: argparse.ArgumentParser, *, random_only: bool = False) -> None:
    """What every command that runs the vehicle over a track takes: the model's options,
    ``--json``, ``--irregularity`` (random profiles only with ``random_only``) and ``--speed``."""
    add_model_options(p)
    add_json(p)
    add_irregularity(p, random_only=random_only)
    add_speed(p)


def add_duration(p: argparse.ArgumentParser, *, default: float | None = None, what: str) -> None:
    p.add_argument(
        "--duration",
        type=float_range(0.0, unit="s"),
        required=default is None,
        default=default,
        metavar="T",
        help=f"{what} [s]" + ("" if default is None else f" (default {default:g})"),
    )


def add_plausibility(p: argparse.ArgumentParser) -> None:
    """``--max-force-factor`` and ``--max-lift-time``: the limits past which the simulator
    stops a run as implausible (:data:`PLAUSIBILITY_OPTIONS`, :func:`plausibility_limits`)."""
    p.add_argument(
        "--max-force-factor",
        type=float_range(1.0, unit="-", why="a multiple of the static wheel load"),
        metavar="X",
        help="a wheel-rail force above X times the static wheel load stops the run as "
        "implausible (default 20: wheel-flat and joint impacts reach a few times it)",
    )
    p.add_argument(
        "--max-lift-time",
        type=float_range(0.0, unit="s"),
        metavar="S",
        help="a wheel off the rail for longer than S in one interval stops the run as "
        "implausible (default 0.1 s: a wheel lifts for milliseconds at an impact)",
    )


def add_frequencies(p: argparse.ArgumentParser, *, fmin: float, fmax: float, n: int) -> None:
    """``--fmin`` and ``--fmax`` [Hz], ``--n``: log-spaced frequencies, see `_check_frequencies`."""
    for flag, which, default in (("--fmin", "lowest", fmin), ("--fmax", "highest", fmax)):
        p.add_argument(
            flag,
            type=float_range(0.0, unit="Hz"),
            default=default,
            metavar="HZ",
            help=f"{which} frequency [Hz] (default {default:g})",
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


def add_one_or_both(
    p: argparse.ArgumentParser, flag: str, pair: tuple[str, str], *, help: str
) -> None:
    """``flag``: one of the two ``pair`` names or ``both`` (the default), read back with
    :func:`one_or_both`; ``help`` ends with "(default both)" added."""
    p.add_argument(flag, choices=(*pair, "both"), default="both", help=f"{help} (default both)")


def one_or_both(value: str, pair: tuple[str, str]) -> list[str]:
    """The names an :func:`add_one_or_both` option's ``value`` selects, in ``pair``'s order."""
    return list(pair) if value == "both" else [value]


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
        metavar="S",
        help="for --control pid: its sample time [s], zero-order hold (default 1e-3; with the "
        "engineering design of --gains, the design's)",
    )
    p.add_argument(
        "--skyhook",
        type=float_range(
            0.0, limits.MAX_SKYHOOK_GAIN, unit="N s/m, N s/rad", why="beyond, the loop overflows"
        ),
        nargs=2,
        metavar=("C_BOUNCE", "C_PITCH"),
        help="for --control skyhook: its damping gains [N s/m, N s/rad] (default 3e4 1e5)",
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
# what the shared options give


def _params(args: argparse.Namespace, *, dense: str | None = None) -> Parameters:
    """The parameter set of ``--preset``, ``--track-preset``, ``--sleepers``, refused at once if
    its model is too large to build or (``dense``: what the command does) to analyse densely."""
    if getattr(args, "track", None) == "rigid":
        given = [
            f"`--{flag}`"
            for flag, key in (("sleepers", "sleepers"), ("track-preset", "track_preset"))
            if getattr(args, key, None) is not None
        ]
        if given:
            raise ParameterError(
                f"{' and '.join(given)} {'sets' if len(given) == 1 else 'set'} "
                "the finite-element track; `--track rigid` has none"
            )
    with named_as_options({"preset": "--preset", "track": "--track-preset"}):
        params = load_preset(args.preset, track=getattr(args, "track_preset", None))
    sleepers = getattr(args, "sleepers", None)
    with named_as_options({"track.n_sleepers": "--sleepers"} if sleepers is not None else {}):
        if sleepers is not None:
            params = replace_path(params, "track.n_sleepers", sleepers)
        try:
            limits.check_model_size(params, track=getattr(args, "track", "elastic"), dense=dense)
        except ParameterError as err:  # a count from a file: name the file, as its checks do
            if sleepers is not None or not str(err).startswith("`track.n_sleepers`"):
                raise
            source = track_file(args.preset, track=getattr(args, "track_preset", None))
            raise ParameterError(f"{source.name}: {err}") from None
    return params


@contextmanager
def named_as_options(options: dict[str, str]) -> Iterator[None]:
    """Refusals inside, and runs stopped at a limit, name the command's options, not the
    library's parameters.

    Parameters
    ----------
    options : dict of str to str
        Library parameter (as a :class:`~rrvctl.exceptions.RrvctlError` names it, e.g.
        ``"track.n_sleepers"``) to the option that sets it (``"--sleepers"``). Give only the
        options the command line sets: a value from a preset file keeps the file's name.
    """
    try:
        yield
    except RrvctlError as err:  # a refusal, or a run stopped at a limit the options set
        message = str(err)
        for name, option in options.items():
            message = message.replace(f"`{name}`", f"`{option}`")
        if message == str(err):
            raise
        raise type(err)(message) from None


PLAUSIBILITY_OPTIONS = {
    "max_force_factor": "--max-force-factor",
    "max_lift_time": "--max-lift-time",
}
"""The simulator's plausibility limits (arguments of :func:`rrvctl.simulate.simulate`) and the
options of :func:`add_plausibility` that set them: give it to :func:`named_as_options`."""


def plausibility_limits(args: argparse.Namespace) -> dict[str, float]:
    """The limits of :func:`add_plausibility` that were given, as the simulator's keywords."""
    return {
        name: getattr(args, name)
        for name in PLAUSIBILITY_OPTIONS
        if getattr(args, name) is not None
    }


def _check_frequencies(args: argparse.Namespace) -> np.ndarray:
    if args.fmin >= args.fmax:
        raise ParameterError(f"`--fmin` must be < `--fmax`; got {args.fmin:g} >= {args.fmax:g}")
    if warning := limits.frequency_range_warning(args.fmax):
        _note(args, warning, kind="warning")
    return np.geomspace(args.fmin, args.fmax, args.n)


def _random_track(spec: str, wheel_radius: float) -> Any:
    """The ``--irregularity`` of ``comfort``: a random profile (fra or german) only."""
    from ..excitation import parse_spec

    if spec.partition(":")[0].strip().lower() not in ("fra", "german"):  # before any file read
        raise ParameterError(
            f"`--irregularity` must be a random profile, {RANDOM_SPECS.replace(' | ', ' or ')}; "
            f"got {spec!r}"
        )
    try:
        return parse_spec(spec, wheel_radius=wheel_radius)  # a RandomProfile for fra, german
    except ParameterError as err:
        raise ParameterError(f"`--irregularity` {spec!r}: {err}") from None
