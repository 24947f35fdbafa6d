"""``rrvctl modes``: natural frequencies and damping of the coupled model."""

from __future__ import annotations

import argparse

from .._provenance import track_preset
from ._options import Payload, Result, _params, add_json, add_model_options, float_range
from ._output import _note


def configure_modes(p: argparse.ArgumentParser) -> None:
    add_model_options(p)
    add_json(p)
    p.add_argument("--all", action="store_true", help="list every mode, track modes included")
    p.add_argument(
        "--fmax",
        type=float_range(0.0, unit="Hz"),
        metavar="HZ",
        help="compute only the modes up to this frequency [Hz], by sparse shift-invert "
        "solves on a model above 2000 DOF or where the dense analysis would be slow (long "
        "tracks); without it every mode is computed (dense) and the text lists those up to "
        "120 Hz, unless the dense analysis would take over 30 s or too much memory: then the "
        "modes up to 120 Hz, sparse (it says so)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="run an analysis whose estimate (printed) exceeds the 10-minute limit, or the "
        "sparse one of more than half the spectrum (the memory limit stays: "
        "RRVCTL_MEMORY_LIMIT in GiB sets it)",
    )


def run_modes(args: argparse.Namespace) -> Result:
    from ..exceptions import ParameterError
    from ..modal import DEFAULT_SPARSE_FMAX, DENSE_SLOW_SECONDS, modal_analysis, modal_cost
    from ..model import build_model

    if args.all and args.fmax is not None:
        raise ParameterError(
            "`--all` lists every mode, `--fmax` computes those up to it: give one of them"
        )
    fmax = None if args.all else args.fmax
    params = _params(args)
    # the estimate before the work: the default leaves a slow or big dense analysis for the
    # sparse one of the modes it lists; an estimate beyond the limits is refused
    cost = modal_cost(params, fmax=fmax, track=args.track)
    if fmax is None and not args.all:
        slow = cost.seconds > DENSE_SLOW_SECONDS
        if slow or cost.over_memory:
            sparse = modal_cost(params, fmax=DEFAULT_SPARSE_FMAX, method="sparse", track=args.track)
            _note(
                args,
                f"{cost.describe()}; computing the modes up to {DEFAULT_SPARSE_FMAX:g} Hz by the "
                f"sparse path instead (--fmax to choose the range, --all for every mode)",
            )
            cost, fmax = sparse, DEFAULT_SPARSE_FMAX
    if cost.refusal is not None:
        if cost.over_memory:  # a hard limit, with its own setting
            raise ParameterError(
                f"refused: {cost.refusal}; use fewer `--sleepers` or a lower `--fmax`"
            )
        if not args.force:
            raise ParameterError(
                f"refused: {cost.refusal}; use fewer `--sleepers` or a lower `--fmax`, or "
                "--force to run it anyway"
            )
        _note(args, f"{cost.refusal}; running it anyway (--force)", kind="warning")
    model = build_model(params, track=args.track)
    method = cost.method
    analysis = modal_analysis(model, fmax=fmax, method=method)
    payload = {
        "preset": params.name,
        "track": args.track,
        "track_preset": track_preset(params, args.track),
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
