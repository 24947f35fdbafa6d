"""``rrvctl modes``: natural frequencies and damping of the coupled model."""

from __future__ import annotations

import argparse

from ._options import Payload, Result, _params, add_json, add_model_options, float_range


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
    from ..modal import SPARSE_ABOVE, modal_analysis
    from ..model import build_model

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
