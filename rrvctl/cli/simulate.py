"""``rrvctl simulate``: time-domain run, linear and nonlinear contact."""

from __future__ import annotations

import argparse
import functools
from typing import Any

import numpy as np

from .. import limits
from ..exceptions import ParameterError, SimulationError
from ..parameters import Parameters
from ._control import _controller, _paper_gains_context, _run_actuator, _warn_unstable_loop
from ._options import (
    INTEGRATOR_CHOICES,
    PLAUSIBILITY_OPTIONS,
    SMOOTH_SPECS,
    Payload,
    Result,
    _params,
    add_control,
    add_duration,
    add_one_or_both,
    add_output_option,
    add_plausibility,
    add_plot,
    add_ride_options,
    float_range,
    named_as_options,
    one_or_both,
    plausibility_limits,
)
from ._output import _note

_LAWS = ("linear", "nonlinear")
"""The contact laws of ``--model``."""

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


_FRAMES = ("fixed", "moving", "window")
"""The frames of ``--frame``, the default first."""


def _law_path(path: str, law: str, both: bool) -> str:
    """``run.npz`` -> ``run.linear.npz`` when both contact laws are written."""
    if not both:
        return path
    stem, dot, suffix = path.rpartition(".")
    return f"{stem}.{law}.{suffix}" if dot else f"{path}.{law}"


def configure_simulate(p: argparse.ArgumentParser) -> None:
    add_ride_options(p)
    add_duration(p, what="simulated time")
    add_one_or_both(
        p,
        "--model",
        _LAWS,
        help="wheel-rail contact law: linearised at equilibrium, nonlinear Hertz with loss of "
        "contact, or both side by side (--frame moving and window: nonlinear)",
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
        help="time step [s] (default: resolves the irregularity and what it excites, the "
        "contact resonance over a corner or after a loss of contact; see dt_rule in --json)",
    )
    p.add_argument(
        "--frame",
        choices=_FRAMES,
        help="fixed: the vehicle stands and the irregularity passes under it (the paper's, "
        "default); moving: the vehicle travels along a track made long enough for the run, "
        "its contact points crossing the sleepers (nonlinear contact, newmark); window: the "
        "same on the track window that follows the vehicle (an endless track, fast)",
    )
    p.add_argument("--moving", action="store_true", help="the same as --frame moving")
    add_plausibility(p)
    add_output_option(
        p,
        "--out",
        formats=("npz", "csv"),
        help="also write the time histories (.npz or .csv); with --model both, "
        "FILE.linear.EXT and FILE.nonlinear.EXT",
    )
    add_plot(p)
    add_control(p)


def _frame(args: argparse.Namespace) -> str:
    """The frame of ``--frame`` and ``--moving`` (its shorthand), refused if they differ."""
    if args.moving and args.frame not in (None, "moving"):
        raise ParameterError(f"`--moving` is `--frame moving`; got `--frame {args.frame}` too")
    return "moving" if args.moving else args.frame or _FRAMES[0]


def run_simulate(args: argparse.Namespace) -> Result:
    from ..excitation import spec_of
    from ..model import build_model
    from ..simulate import moving_parameters

    args.frame = _frame(args)
    laws, outputs = _laws_and_outputs(args)
    params = _params(args)
    if args.track == "elastic" and args.frame != "moving":
        params = _track_for_the_vehicle(args, params)
    if args.frame == "moving":  # a track for the whole run, the vehicle at its start
        params = moving_parameters(params, speed=args.speed, duration=args.duration)
        limits.check_model_size(params, track=args.track)
    excitation = _excitation(args, params)
    model = build_model(params, track=args.track)
    controller = _controller(args, params)
    if controller is not None and not args.ideal_actuator:
        _warn_unstable_loop(args, model, controller)
    results = _simulate(args, params, model, excitation, controller, laws)
    spec = "none" if excitation is None else spec_of(excitation)  # the defaults it took
    if args.plot:
        from ..plots import plot_time_histories, save_figure

        artists = plot_time_histories(results)
        artists[0].figure.suptitle(
            f"{params.name}, {spec} at {args.speed:g} m/s ({args.track} track, {args.frame} frame)"
        )
        save_figure(artists[0].figure, args.plot, literal=(params.name, spec))
    for law, path in outputs.items():
        if args.formats["out"] == "csv":
            results[law].to_csv(path)
        else:
            results[law].to_npz(path)
    payload = {law: r.summary(list(SUMMARY_SIGNALS)) for law, r in results.items()}
    for law, result in results.items():
        for key in _RUN_KEYS:
            payload[law][key] = result.provenance[key]
        payload[law]["irregularity"] = spec
    title = (
        f"{params.name}, {spec} at {args.speed:g} m/s, {args.duration:g} s ({args.track} track, "
        f"{args.frame} frame)"
    )
    return payload, functools.partial(_text, title=title)


_RUN_KEYS = (
    "preset", "track", "track_preset", "n_sleepers", "frame", "speed_m_per_s", "duration_s",
    "dt_s", "dt_rule", "integrator", "actuator", "plausibility",
)  # fmt: skip
"""What ``--json`` tells of each run besides its signals (its provenance)."""


def _track_for_the_vehicle(args: argparse.Namespace, params: Parameters) -> Parameters:
    """The track long enough for the vehicle (:func:`rrvctl.simulate.track_sleepers_needed`):
    the preset's lengthened, with a note, or ``--sleepers`` refused if too few."""
    from ..model.track import decay_length
    from ..parameters import replace_path
    from ..simulate import END_DECAY_LENGTHS, track_sleepers_needed

    needed = track_sleepers_needed(params, frame=args.frame)
    track = params.track
    if track.n_sleepers >= needed:
        return params
    d = track.sleeper_spacing
    gap = (track.length - params.vehicle.length_over_wheels) / 2.0 - abs(params.vehicle_offset)
    window = " plus the one sleeper spacing the window moves" if args.frame == "window" else ""
    why = (
        f"{track.n_sleepers} sleepers leave the outer wheels {gap:.2f} m from a rail end; the "
        f"vehicle (length over wheels {params.vehicle.length_over_wheels:g} m) needs at least "
        f"{needed} sleepers ({(needed - 1) * d + 2 * track.end_distance:.1f} m of track) to keep "
        f"{END_DECAY_LENGTHS:g} rail decay lengths ({END_DECAY_LENGTHS:g} x "
        f"{decay_length(track):.3f} m){window} to each end, where the end no longer changes "
        "the response"
    )
    if args.sleepers is not None:
        raise ParameterError(f"`--sleepers` = {args.sleepers} is too short a track: {why}")
    _note(args, f"the preset's {why}: running on {needed} sleepers")
    params = replace_path(params, "track.n_sleepers", needed)
    limits.check_model_size(params, track=args.track)
    return params


def _laws_and_outputs(args: argparse.Namespace) -> tuple[list[str], dict[str, str]]:
    """The contact laws to run and the ``--out`` file of each, checked writable."""
    from .._io import check_output_path

    laws = one_or_both(args.model, _LAWS)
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
    return laws, outputs


def _excitation(args: argparse.Namespace, params: Parameters) -> Any:
    """The ``--irregularity``, with ``--dt`` checked against it before the model is built
    (again in the simulation)."""
    from ..excitation import parse_spec

    kind = args.irregularity.strip().lower()
    if kind in SMOOTH_SPECS:  # a smooth rail: no excitation
        return None
    if kind.partition(":")[0].strip() in SMOOTH_SPECS:
        raise ParameterError(
            f"`--irregularity` {args.irregularity!r}: a smooth rail ({' or '.join(SMOOTH_SPECS)}) "
            "takes no parameters"
        )
    try:
        excitation = parse_spec(args.irregularity, wheel_radius=params.vehicle.wheel_radius)
    except ParameterError as err:
        raise ParameterError(f"`--irregularity` {args.irregularity!r}: {err}") from None
    if args.dt is not None:
        shortest = float(excitation.shortest_length()) if excitation is not None else np.inf
        with named_as_options({"duration": "--duration", "dt": "--dt"}):
            limits.check_time_grid(
                args.duration,
                args.dt,
                feature_time=shortest / args.speed if np.isfinite(shortest) else None,
                n_dof=limits.model_dofs(params, track=args.track),
            )
    return excitation


def _simulate(
    args: argparse.Namespace,
    params: Parameters,
    model: Any,
    excitation: Any,
    controller: Any,
    laws: list[str],
) -> dict[str, Any]:
    """One run per contact law, a divergence reported with the paper's gains where they ran,
    an implausible run naming the option that sets its limit."""
    from ..simulate import simulate

    try:
        with named_as_options(PLAUSIBILITY_OPTIONS):
            return {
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
                    **plausibility_limits(args),
                )
                for law in laws
            }
    except SimulationError as err:
        raise _paper_gains_context(args, err) from None


def _text(p: Payload, *, title: str) -> str:
    """The text of ``rrvctl simulate``: the peaks of each contact law, contact loss, actuator."""
    from ..actuator import order_words

    rows = (
        ("carbody.acc_z", "m/s^2", 1.0),
        ("carbody.acc_pitch", "rad/s^2", 1.0),
        ("contact1.force", "kN", 1e-3),
    )
    lines = [title]
    lines.append(f"{'peak':<28}" + "".join(f"{law:>14}" for law in p))
    for name, unit, scale in rows:
        label = f"{name} [{unit}]"
        lines.append(
            f"{label:<28}" + "".join(f"{p[law]['peak'][name] * scale:>14.5g}" for law in p)
        )
    if "nonlinear" in p:
        loss = ", ".join(f"{x * 1e3:.2f}" for x in p["nonlinear"]["contact_loss_s"])
        lines.append(f"contact loss per wheel [ms]: {loss}")
    steps = [f"{law} {p[law]['dt_s'] * 1e6:.3g} ({p[law]['dt_rule']})" for law in p]
    lines.append(f"time step [us]: {', '.join(steps)}")
    act = next(iter(p.values()))["actuator"]
    if isinstance(act, dict) and "order" in act:
        lines.append(
            f"actuator: the preset's, {act['bandwidth_hz']:g} Hz {order_words(act['order'])} "
            "servo, "
            f"{act['computation_delay_samples']} sample delay at {act['sample_time']:g} s, "
            f"{act['force_limit'] / 1e3:g} kN, bump stops at +-{act['stroke_limit'] * 1e3:g} mm"
        )
    elif act == "ideal":
        lines.append("actuator: the paper's ideal force (no servo, no delay, no bump stops)")
    return "\n".join(lines) + "\n"
