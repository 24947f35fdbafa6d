"""``rrvctl tune``: GA tuning of the PID active suspension."""

from __future__ import annotations

import argparse
import functools
import os
from typing import Any

import numpy as np

from .. import limits
from ..exceptions import ParameterError
from ..parameters import Parameters
from ._options import (
    _SPEED_WHY,
    RANDOM_SPECS,
    Result,
    _mass_scale_list,
    _params,
    _random_track,
    _sensor_noise_pair,
    _speed_list,
    add_json,
    add_model_options,
    add_one_or_both,
    add_scheduler,
    add_seed,
    add_workers,
    float_range,
    int_range,
    one_or_both,
)
from ._output import _on_terminal
from ._tune_text import _text

_CHANNELS = ("u1", "u2")
"""The channels of ``--channel``."""


def configure_tune(p: argparse.ArgumentParser) -> None:
    add_model_options(p, track=False)
    add_json(p)
    _add_actuator_options(p)
    _add_design_options(p)
    _add_ga_options(p)
    _add_paper_run_options(p)
    add_scheduler(p)


def _add_actuator_options(p: argparse.ArgumentParser) -> None:
    """``--formulation`` and the actuator's limits."""
    p.add_argument(
        "--formulation",
        choices=("engineering", "paper"),
        default="engineering",
        help="engineering (default): PID on the complementary-filtered car-body velocity, the "
        "preset's actuator and sensors in the exact sampled loop, Wb comfort over --speeds on "
        "--irregularity with stroke, force and margin constraints; paper: the paper's PID on "
        "the car-body displacement, ideal actuator, displacement cost on one dip (the "
        "Python API's rrvctl.tune() defaults to paper: pass formulation='engineering' there)",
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


def _add_design_options(p: argparse.ArgumentParser) -> None:
    """What the engineering design is judged on, and the channels to tune."""
    p.add_argument(
        "--irregularity",
        metavar="SPEC",
        default="fra:class=4",
        help=f"design random track irregularity: {RANDOM_SPECS} (default fra:class=4; only its "
        "spectrum is used, down to a 0.5 m wavelength unless the spec sets wavelength_min)",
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
        "--accelerometer-bias",
        type=float_range(0.0, 1.0, unit="m/s^2", low_open=False, why="0 to about 100 mg"),
        metavar="A",
        help="constant bias of each accelerometer, either sign, of the sensor-bias budget "
        "[m/s^2] (default 0.049, 5 mg; 0: not checked)",
    )
    p.add_argument(
        "--sensor-noise",
        type=_sensor_noise_pair,
        metavar="A,S",
        help="rms white noise per sample of each accelerometer [m/s^2] and each stroke sensor "
        "[m] of the sensor-noise budget (default 0.01,5e-5: about 1 mg and 0.05 mm)",
    )
    p.add_argument(
        "--noise-fraction",
        type=float_range(0.0, 1.0, unit="-", why="a fraction of the rating"),
        metavar="F",
        help="the three-sigma command of each channel from that noise alone within this "
        "fraction of the force rating (default 0.1)",
    )
    p.add_argument(
        "--bias-fraction",
        type=float_range(0.0, 1.0, unit="-", why="a fraction of the limits"),
        metavar="F",
        help="the steady stroke and force of that bias at the worst signs within this fraction "
        "of the stroke limit and of the force rating (default 0.1)",
    )
    add_one_or_both(
        p,
        "--channel",
        _CHANNELS,
        help="PID to tune: u1 (car-body bounce), u2 (pitch), or both: the engineering design "
        "searches both at once, the paper's formulation u1 first, then u2 with u1 in the loop",
    )


def _add_ga_options(p: argparse.ArgumentParser) -> None:
    """The GA's size, seed, workers and checkpoint files."""
    # the sizes of the search: counts N, each in its own range
    for flag, kind, text in (
        (
            "--population",
            int_range(
                4,
                10_000,
                why="the elite and the crossover need a few; 1e4 is 500 times the paper's",
            ),
            "GA population size (default: the engineering design's 60, seven genes; the paper's "
            "20 with --formulation paper)",
        ),
        (
            "--generations",
            int_range(1, limits.MAX_EVALUATIONS, why="population x generations evaluations"),
            "most GA generations; the stall test may stop earlier (default: the engineering "
            "design's 25; the paper's 100 with --formulation paper)",
        ),
        (
            "--ga-runs",
            int_range(1, 20, why="each run costs a whole GA"),
            "engineering design: independent GA runs (both channels together), each refined, "
            "the best kept "
            "(default 1)",
        ),
        (
            "--refine-evaluations",
            int_range(0, limits.MAX_EVALUATIONS, why="as many as a GA"),
            "engineering design: most evaluations of each member of the Nelder-Mead refinement "
            "of each GA run's best (two members, side by side on two workers), all genes "
            "together inside the constraints; 0: none (default 1500)",
        ),
    ):
        p.add_argument(flag, type=kind, metavar="N", help=text)
    p.add_argument(
        "--structure",
        choices=("pid", "skyhook", "lqg"),
        help="engineering design: the law it searches, pid (k_p, k_i, k_d per channel; "
        "default), skyhook (k_p alone: the complementary skyhook) or lqg (the LQG's weights, "
        "track model and recovery), each tuned by the same GA and refinement on the same cost "
        "and constraints",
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
        help="GA checkpoint files, rewritten after every generation: BASE.joint.json, "
        "BASE.joint1.json, ... (the engineering design: both channels together, one file per "
        "GA run), else BASE.u1.json and BASE.u2.json",
    )
    p.add_argument("--resume", action="store_true", help="continue from the --checkpoint files")


def _add_paper_run_options(p: argparse.ArgumentParser) -> None:
    """The paper formulation's run over the dip; None until given, so that the engineering
    formulation (whose design speeds are --speeds) can refuse them rather than ignore them."""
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


def run_tune(args: argparse.Namespace) -> Result:
    channels = _check_run(args)
    params = _params(args, dense="the modal reduction of the GA plant")
    result = _tune(args, params, channels)
    return result.as_dict(), functools.partial(_text, result=result)


def _check_run(args: argparse.Namespace) -> list[str]:
    """The channels to tune, once the options that do not go together are refused and the
    checkpoint files checked, before any work."""
    from .._io import check_output_path, read_json
    from ..tuning import GASettings
    from ..tuning.engineering import EngineeringSettings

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
    for option, value in (
        ("--ga-runs", args.ga_runs),
        ("--refine-evaluations", args.refine_evaluations),
        ("--accelerometer-bias", args.accelerometer_bias),
        ("--bias-fraction", args.bias_fraction),
        ("--sensor-noise", args.sensor_noise),
        ("--noise-fraction", args.noise_fraction),
        ("--structure", args.structure),
    ):
        if not engineering and value is not None:
            raise ParameterError(
                f"`{option}` sets the engineering design (`--formulation engineering`); the "
                f"paper formulation keeps its GA alone; got {option} {value}"
            )
    if not engineering and args.mass_scales is not None:
        raise ParameterError(
            "`--mass-scales` constrains the engineering design's margins over the car-body "
            "mass (`--formulation engineering`); the paper formulation has no margin constraint; "
            f"got --mass-scales {','.join(f'{v:g}' for v in args.mass_scales)}"
        )
    channels = one_or_both(args.channel, _CHANNELS)
    if args.structure in ("skyhook", "lqg") and args.channel != "both":
        raise ParameterError(
            f"`--structure {args.structure}` tunes both channels in one search (`--channel "
            f"both`); got --channel {args.channel}"
        )
    if args.checkpoint:
        # the engineering design tunes both channels in one run: one file per GA run
        runs = args.ga_runs or EngineeringSettings().ga_runs
        joint = ["joint", *(f"joint{k}" for k in range(1, runs))]
        files = joint if engineering and args.channel == "both" else channels
        for channel in files:
            path = f"{args.checkpoint}.{channel}.json"
            # readable JSON before any work (its contents are checked on resume); a later
            # channel's file exists only if the interrupted run had reached it
            if args.resume and (channel == files[0] or os.path.lexists(path)):
                read_json(path, what="`--checkpoint` file")
            check_output_path(path, what="`--checkpoint`")
    ga_default = EngineeringSettings().ga if engineering else GASettings()
    args.population = args.population or ga_default.population_size
    args.generations = args.generations or ga_default.generations
    if args.population * args.generations > limits.MAX_EVALUATIONS:
        raise ParameterError(
            f"`--population` x `--generations` = {args.population * args.generations} GA "
            f"evaluations per channel, more than {limits.MAX_EVALUATIONS:.0e} (at ~2 ms each, "
            "over half an hour on one core; the paper's GA makes 2000)"
        )
    return channels


def _ga(args: argparse.Namespace, *, penalty: float | None = None) -> Any:
    """The GA of ``--population`` and ``--generations``; ``penalty`` the cost of an infeasible
    candidate (default the GA's)."""
    from ..tuning import GASettings

    return GASettings(
        population_size=args.population,
        generations=args.generations,
        mutation="adaptive_feasible",
        penalty=GASettings().penalty if penalty is None else penalty,
    )


def _design(args: argparse.Namespace, params: Parameters) -> Any:
    """The :class:`~rrvctl.tuning.engineering.EngineeringSettings` of the options: the
    engineering design, or with ``--formulation paper`` the check of its gains in the loop that
    runs."""
    import dataclasses

    from ..tuning.engineering import DESIGN_WAVELENGTH_MIN, INFEASIBLE, EngineeringSettings

    profile = _random_track(args.irregularity, params.vehicle.wheel_radius)
    if "wavelength_min" not in args.irregularity:  # the design band, not the fit's
        profile = dataclasses.replace(profile, wavelength_min=DESIGN_WAVELENGTH_MIN)
    fractions = {"u1": 0.8, "u2": 0.4, "joint": 0.8}
    if args.crossover_fraction is not None:
        fractions = dict.fromkeys(fractions, args.crossover_fraction)
    actuator = params.actuator
    if args.actuator_bandwidth is not None and args.formulation == "engineering":
        actuator = dataclasses.replace(actuator, bandwidth_hz=args.actuator_bandwidth)
    return EngineeringSettings(
        speeds=args.speeds,
        profile=profile,
        actuator=actuator,
        stroke_limit=args.stroke_limit,
        force_limit=args.force_limit,
        ga=_ga(args, penalty=INFEASIBLE),
        crossover_fractions=fractions,
        carbody_mass_scales=args.mass_scales or (1.0,),
        **{
            key: value
            for key, value in (
                ("ga_runs", args.ga_runs),
                ("refine_evaluations", args.refine_evaluations),
                ("accelerometer_bias", args.accelerometer_bias),
                ("bias_fraction", args.bias_fraction),
                ("sensor_noise", args.sensor_noise),
                ("noise_fraction", args.noise_fraction),
                ("structure", args.structure),
            )
            if value is not None
        },
    )


def _paper_settings(args: argparse.Namespace, design: Any) -> Any:
    """The :class:`~rrvctl.tuning.tune.TuneSettings` of ``--formulation paper``: its run over
    the dip (the defaults where not given), the GA with its own penalty and the crossover
    fractions of ``design``."""
    from ..tuning.tune import TuneSettings

    lag = None if args.actuator_bandwidth is None else 1.0 / (2 * np.pi * args.actuator_bandwidth)
    run = {"speed": args.speed, "duration": args.duration}  # TuneSettings' defaults if None
    return TuneSettings(
        **{key: value for key, value in run.items() if value is not None},
        ga=_ga(args),
        crossover_fractions={ch: design.crossover_fractions[ch] for ch in ("u1", "u2")},
        actuator_time_constant=lag,
        force_limit=args.force_limit,
    )


def _tune(args: argparse.Namespace, params: Parameters, channels: list[str]) -> Any:
    """The GA run of the options' formulation, on local processes or the Dask cluster."""
    from ..tuning.tune import tune

    design = _design(args, params)
    if args.formulation == "engineering":
        formulation: dict[str, Any] = {"formulation": "engineering"}
    else:
        formulation = {"settings": _paper_settings(args, design)}
    return tune(
        params,
        **formulation,
        engineering=design,
        channels=channels,
        seed=args.seed,
        workers=1 if args.scheduler else args.workers,
        scheduler=args.scheduler,
        checkpoint=args.checkpoint,
        resume=args.resume,
        progress=_on_terminal(),
    )
