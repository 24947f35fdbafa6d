"""``rrvctl comfort``: ride comfort on a random track."""

from __future__ import annotations

import argparse
import math
import re
from typing import Any

from .. import limits
from .._provenance import track_preset
from ..exceptions import ParameterError, RrvctlError
from ..parameters import Parameters
from ._control import _controller, _paper_gains_context, _run_actuator
from ._options import (
    PLAUSIBILITY_OPTIONS,
    Payload,
    Result,
    _params,
    _random_track,
    add_control,
    add_duration,
    add_one_or_both,
    add_plausibility,
    add_ride_options,
    add_scheduler,
    add_workers,
    int_range,
    named_as_options,
    one_or_both,
    plausibility_limits,
)
from ._output import _note

_METHODS = ("spectral", "montecarlo")
"""The estimates of ``--method``."""

_DEFAULT_SEEDS = 3
"""``--seeds`` when not given."""

_DEFAULT_DURATION = 20.0
"""``--duration`` of each Monte Carlo run when not given [s]."""

_SEED_KEY = re.compile(r"[:,]\s*seed\s*=", re.IGNORECASE)
_BAND_KEY = re.compile(r"[:,]\s*wavelength_min\s*=", re.IGNORECASE)


def configure_comfort(p: argparse.ArgumentParser) -> None:
    add_ride_options(p, random_only=True)
    add_one_or_both(
        p,
        "--method",
        _METHODS,
        help="spectral: output PSD of the linear model from the track PSD; montecarlo: "
        "nonlinear time-domain runs on random profiles; both side by side",
    )
    p.add_argument(
        "--seeds",
        type=int_range(1, limits.MAX_SEEDS, why="1000 give the mean to ~3 % of one run's spread"),
        metavar="N",
        help="number of Monte Carlo runs, seeds S, S+1, ... (default 3)",
    )
    add_duration(p, default=_DEFAULT_DURATION, what="simulated time of each Monte Carlo run")
    p.set_defaults(duration=None)  # given or not: `--method spectral` refuses it
    p.add_argument(
        "--contact",
        choices=("nonlinear", "linear"),
        help="contact law of the Monte Carlo runs (default nonlinear)",
    )
    add_plausibility(p)
    add_workers(p, default=1, what="running the Monte Carlo seeds")
    add_scheduler(p)
    add_control(p)


def run_comfort(args: argparse.Namespace) -> Result:
    from ..model import build_model

    if args.method == "spectral":
        monte_carlo_only = ("seeds", "duration", "contact", *PLAUSIBILITY_OPTIONS)
        given = [
            f"`--{k.replace('_', '-')}`" for k in monte_carlo_only if getattr(args, k) is not None
        ]
        if given:
            raise ParameterError(
                f"{' and '.join(given)} {'sets' if len(given) == 1 else 'set'} "
                "the Monte Carlo runs; `--method spectral` has none"
            )
    active = args.control != "passive"
    params = _params(args, dense="the closed-loop state-space model" if active else None)
    profile = _random_track(args.irregularity, params.vehicle.wheel_radius)
    model = build_model(params, track=args.track)
    _check_duration(args, model, profile)
    controller = _controller(args, params)
    _note_design_band(args, profile, controller)
    payload: Payload = {
        "preset": params.name,
        "irregularity": args.irregularity,
        "track": args.track,
        "track_preset": track_preset(params, args.track),
        "speed_m_per_s": args.speed,
        "control": args.control,
        "loop": "passive" if controller is None else "ideal" if args.ideal_actuator else "sampled",
    }
    try:
        with named_as_options(PLAUSIBILITY_OPTIONS):  # a run stopped at a limit names its option
            payload.update(_estimates(args, params, model, profile, controller))
    except RrvctlError as err:
        if str(err).startswith("`controller` ") and controller is not None:
            # the Python parameter is the command's --control (and --gains)
            given = f"--control {args.control}" + (f" --gains {args.gains}" if args.gains else "")
            err = type(err)(f"`{given}`{str(err)[len('`controller`') :]}")
        raise _paper_gains_context(args, err) from None
    return payload, _text


def _check_duration(args: argparse.Namespace, model: Any, profile: Any) -> None:
    """``--duration`` refused at once when the Monte Carlo runs would keep nothing of it: each
    run drops its start-up (:func:`rrvctl.stochastic.default_discard`)."""
    from ..stochastic import default_discard

    if "montecarlo" not in one_or_both(args.method, _METHODS):
        return
    duration = _DEFAULT_DURATION if args.duration is None else args.duration
    start_up = default_discard(model, profile, args.speed)
    if duration <= start_up:
        raise ParameterError(
            f"`--duration` must be > {start_up:.2f} s, the start-up each Monte Carlo run drops "
            f"(the profile's {profile.ramp_length:g} m ramp and the wheelbase at --speed "
            f"{args.speed:g} m/s, then settling); got {duration:g}"
        )


def _note_design_band(args: argparse.Namespace, profile: Any, controller: Any) -> None:
    """A note when the engineering design of ``--gains`` was tuned on another band of the track
    spectrum (its ``wavelength_min``) than this run's ``--irregularity``, which does not set
    one: the comfort printed is then not on the design's own band."""
    description = getattr(controller, "description", None) or {}
    if description.get("design") != "engineering" or _BAND_KEY.search(args.irregularity):
        return
    band = description.get("design_wavelength_min_m")
    if band is not None and not math.isclose(band, profile.wavelength_min):
        _note(
            args,
            f"the design of --gains was tuned on the track spectrum down to a {band:g} m "
            f"wavelength, this --irregularity stops at {profile.wavelength_min:g} m: add "
            f"wavelength_min={band:g} to it to judge the design on its own band",
        )


def _estimates(
    args: argparse.Namespace, params: Parameters, model: Any, profile: Any, controller: Any
) -> Payload:
    """The ``--method`` estimates: the spectral one and the Monte Carlo runs."""
    from ..stochastic import montecarlo, spectral_response

    out: Payload = {}
    methods = one_or_both(args.method, _METHODS)
    if "spectral" in methods:
        resp = spectral_response(
            model, profile, args.speed, controller=controller, ideal=args.ideal_actuator
        )
        out["spectral"] = resp.as_dict()
    if "montecarlo" in methods:
        first = profile.seed if _SEED_KEY.search(args.irregularity) else 0
        runs = montecarlo(
            model,
            profile,
            args.speed,
            seeds=range(first, first + (_DEFAULT_SEEDS if args.seeds is None else args.seeds)),
            duration=_DEFAULT_DURATION if args.duration is None else args.duration,
            controller=controller,
            actuator=_run_actuator(args, params, controller),
            contact=args.contact or "nonlinear",
            workers=1 if args.scheduler else args.workers,
            scheduler=args.scheduler,
            **plausibility_limits(args),
        )
        out["montecarlo"] = runs.as_dict()
    return out


def _text(p: Payload) -> str:
    """The text of ``rrvctl comfort``: each estimate's comfort indices and stroke."""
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
            spread = p[m]["std"][key] if m == "montecarlo" and value is not None else None
            if spread is not None and p[m]["n_seeds"] > 1:  # one run has no spread
                cell += f" +-{spread:.2g}"
            cells.append(f"{cell:>20}")
        lines.append(f"{label:<26}" + "".join(cells))
    for name in ("secondary1.stroke", "secondary2.stroke"):
        cells = "".join(f"{p[m]['output_rms'][name] * 1e3:>20.4g}" for m in methods)
        lines.append(f"{'rms ' + name + ' [mm]':<26}{cells}")
    if "montecarlo" in p:
        mc = p["montecarlo"]
        runs = f"{mc['n_seeds']} seed{'s' if mc['n_seeds'] > 1 else ''}"
        kept = mc["duration_s"] - mc["discard_s"]
        lines.append(
            f"Monte Carlo: {runs} x {mc['duration_s']:g} s ({mc['contact']} contact, first "
            f"{mc['discard_s']:.2f} s dropped, {kept:.2f} s kept); contact loss "
            f"{mc['contact_loss_total_s'] * 1e3:.2f} ms in all"
            + ("" if mc["n_seeds"] > 1 else "; one seed: no spread (--seeds N for it)")
        )
    if "spectral" in p:
        lines.append(
            "spectral N_MV = 6 a_Wb,rms (Gaussian stationary estimate); with the scatter "
            f"of the 5-s blocks, P95: {p['spectral']['nmv_p95']:.4g}"
        )
    return "\n".join(lines) + "\n"
