"""The active suspension of ``--control`` and ``--gains`` (bode, simulate, comfort): the
controller, the gains file it reads and the notes on its loop."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..exceptions import ParameterError, RrvctlError
from ..parameters import Parameters
from ..stability import format_spectral_radius
from ._output import _note


def _read_design(args: argparse.Namespace, params: Parameters, data: dict[str, Any]) -> Any:
    """The engineering design of a ``rrvctl tune --json`` output: its exported discrete
    controller (``controller_ss``), refused when designed for another actuator or damper than
    the preset's (which the command runs) unless ``--force`` (a warning)."""
    import dataclasses

    from .._validation import number
    from ..digital import DiscreteController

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
    band = (data.get("profile") if isinstance(data.get("profile"), dict) else {}).get(
        "wavelength_min"
    )
    description = {"design": "engineering", "gains_file": path}
    if isinstance(band, int | float) and not isinstance(band, bool):
        description["design_wavelength_min_m"] = float(band)  # the track band it was tuned on
    try:
        return DiscreteController.from_dict(
            data.get("controller_ss"),
            force_limit=None if force_limit is None else number("force_limit_n", force_limit),
            description=description,
            what=f"`--gains` file {path!r}: controller_ss",
        )
    except ParameterError as err:
        raise ParameterError(str(err)) from None


def _read_gains(args: argparse.Namespace, params: Parameters) -> Any:
    """The ``channels`` of a ``rrvctl tune --formulation paper --json`` output (or
    ``{"u1": {...}, "u2": {...}}``) as gains per channel, or, for the output of the engineering
    formulation, its discrete controller (:func:`_read_design`); refused when tuned for other
    parameters than ``params`` unless ``--force`` (a warning)."""
    from .._io import read_json
    from .._validation import number
    from ..tuning.tune import check_gains_provenance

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


def _lead(margins: Any) -> str:
    """`` (lead)`` after a phase margin whose crossover lies beyond -180 deg (a phase lead of
    that size destabilises; python-control would give it a negative sign), else nothing."""
    return " (lead)" if margins.get("phase_margin_side") == "lead" else ""


def _short_margins(margins: Any) -> str | None:
    """A note when a stable loop misses the usual robustness margins (the engineering
    formulation's constraints, 6 dB and 45 deg per channel), else None."""
    from ..tuning.engineering import EngineeringSettings

    rule = EngineeringSettings()
    short = []
    for ch, m in (margins or {}).items():
        if not isinstance(m, dict):
            continue
        gm, pm = m.get("gain_margin_db"), m.get("phase_margin_deg")
        misses = [  # the requirement applies to the sizes (rrvctl.digital.margin_sizes)
            f"{label} {value:.3g} {unit}"
            for label, value, limit, unit in (
                ("gain margin", gm, rule.gain_margin_db, "dB"),
                ("phase margin", pm, rule.phase_margin_deg, "deg"),
            )
            if value is not None and np.isfinite(value) and abs(value) < limit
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


DEFAULT_SAMPLE_TIME = 1e-3
"""``--sample-time`` of a PID when not given [s]."""

DEFAULT_SKYHOOK = (3e4, 1e5)
"""``--skyhook`` gains when not given [N s/m, N s/rad]."""


def _controller(args: argparse.Namespace, params: Parameters) -> Any:
    from ..controllers import PAPER_GAINS, PIDSuspension, Skyhook, lqr_suspension

    if args.gains and args.control != "pid":
        raise ParameterError("`--gains` goes with `--control pid`")
    if args.sample_time is not None and args.control != "pid":
        raise ParameterError(
            "`--sample-time` goes with `--control pid` (the other controllers run at the "
            "preset's [actuator] sample_time)"
        )
    if args.sample_time is not None:
        from ..sensors import SensorSet

        antialias = SensorSet().antialias_hz
        if antialias is not None and antialias >= 0.5 / args.sample_time:
            raise ParameterError(
                f"`--sample-time` must be < {0.5 / antialias:g} s: the sensors' {antialias:g} Hz "
                f"anti-aliasing filters need a Nyquist frequency above them (this one "
                f"{0.5 / args.sample_time:g} Hz); got {args.sample_time:g}"
            )
    if args.skyhook is not None and args.control != "skyhook":
        raise ParameterError("`--skyhook` goes with `--control skyhook`")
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
                if args.sample_time is not None and not np.isclose(
                    args.sample_time, gains.dt, rtol=1e-9
                ):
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
            gains.get("u1", zero),
            gains.get("u2", zero),
            sample_time=DEFAULT_SAMPLE_TIME if args.sample_time is None else args.sample_time,
        )
    if args.control == "skyhook":
        c_bounce, c_pitch = DEFAULT_SKYHOOK if args.skyhook is None else args.skyhook
        return Skyhook(c_bounce=c_bounce, c_pitch=c_pitch)
    from ..linear import linearize
    from ..model import build_model

    return lqr_suspension(linearize(build_model(params, track="rigid")))


def _paper_gains_context(args: argparse.Namespace, err: RrvctlError) -> RrvctlError:
    """``err`` with the reminder that the paper's gains ran, when they did."""
    if getattr(args, "control", None) == "pid" and not args.gains:
        return type(err)(
            f"{err}; the paper's Table 2 gains were used (no --gains): tune this preset's with "
            f"{TUNE_ADVICE}"
        )
    return err


def _run_actuator(args: argparse.Namespace, params: Parameters, controller: Any) -> Any:
    """The actuator of a controlled time-domain run: the preset's, or with
    ``--ideal-actuator`` the paper's ideal force; None for a passive run."""
    if controller is None:
        return None
    return "ideal" if args.ideal_actuator else params.actuator


def _warn_unstable_loop(args: argparse.Namespace, model: Any, controller: Any) -> None:
    """A warning when the sampled linear loop of ``controller`` on the preset's actuator is
    unstable: a run then grows until the force saturation or the bump stops bound it."""
    from ..analysis import sampled_loop_analysis

    loop = sampled_loop_analysis(model, controller)
    if loop["stability"] == "unstable":
        _note(
            args,
            f"the sampled closed loop on the preset's actuator is unstable (spectral radius "
            f"{format_spectral_radius(loop['sampled_spectral_radius'])}, growing at "
            f"{loop['growth_rate']:.3g} 1/s "
            f"near {loop['dominant_pole_hz']:.3g} Hz): the run is bounded only by the force "
            "saturation and the bump stops",
            kind="warning",
        )
