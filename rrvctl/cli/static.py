"""``rrvctl static``: static equilibrium under gravity."""

from __future__ import annotations

import argparse

from .._provenance import track_preset
from ._options import Payload, Result, _params, add_json, add_model_options


def configure_static(p: argparse.ArgumentParser) -> None:
    add_model_options(p)
    add_json(p)


def run_static(args: argparse.Namespace) -> Result:
    from ..model import build_model

    params = _params(args)
    model = build_model(params, track=args.track)
    eq = model.equilibrium
    payload = {
        "preset": params.name,
        "track": args.track,
        "track_preset": track_preset(params, args.track),
        "wheel_loads_n": eq.wheel_loads.tolist(),
        "total_weight_n": float(-model.weight.sum()),
        "contact_compression_m": eq.compression.tolist(),
        "contact_stiffness_n_per_m": eq.contact_stiffness.tolist(),
        "effective_stiffness_n_per_m": eq.effective_stiffness.tolist(),
        "newton_iterations": eq.iterations,
        "residual_n": eq.residual,
        "displacements_m": {name: float(eq.q[i]) for i, name in enumerate(model.dof_names[:10])},
    }

    def text(p: Payload) -> str:
        lines = [
            f"{p['preset']} on {p['track']} track, static equilibrium "
            f"(half vehicle weight {p['total_weight_n'] / 1e3:.2f} kN)",
            f"{'wheel':<8}{'load [kN]':>12}{'compression [um]':>18}{'k_H [MN/m]':>14}"
            f"{'k_eff [MN/m]':>15}",
        ]
        for i in range(4):
            lines.append(
                f"{i + 1:<8}{p['wheel_loads_n'][i] / 1e3:>12.3f}"
                f"{p['contact_compression_m'][i] * 1e6:>18.2f}"
                f"{p['contact_stiffness_n_per_m'][i] / 1e6:>14.1f}"
                f"{p['effective_stiffness_n_per_m'][i] / 1e6:>15.1f}"
            )
        lines.append(
            "k_H: linearised Hertz spring; k_eff: k_H in series with the rail under a wheel "
            "between nodes"
        )
        lines.append(f"{'displacement':<16}{'static':>14}  (z positive up, pitch nose-up)")
        for name, value in p["displacements_m"].items():
            unit = "mrad" if name.endswith("pitch") else "mm"
            shown = value * 1e3 if abs(value * 1e3) >= 5e-5 else 0.0  # no "-0.0000"
            lines.append(f"{name:<16}{shown:>14.4f}  {unit}")
        return "\n".join(lines) + "\n"

    return payload, text
