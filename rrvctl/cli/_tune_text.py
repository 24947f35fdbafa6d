"""The text of ``rrvctl tune``: the law and its gains or weights, the sampled loop, the
design's comfort, vertical curves and sensor budgets, drawn from the JSON payload."""

from __future__ import annotations

from typing import Any

from ..stability import format_spectral_radius
from ._control import UNSTABLE_MARGINS_NOTE, _lead, _short_margins
from ._options import Payload


def _text(p: Payload, *, result: Any) -> str:
    """The text of ``rrvctl tune``: the gains, the paper's checks, the design's."""
    from ..tuning.engineering import INFEASIBLE

    law = {
        "skyhook": "complementary skyhook gains (Kp alone)",
        "lqg": "LQG weights (Kalman filter + LQR on the sampled plant)",
    }.get((p.get("settings") or {}).get("structure"), "PID gains")
    lines = [
        f"{p['preset']}: {law} tuned by the GA, {p['formulation']} formulation (seed {p['seed']})"
    ]
    if lqg := p.get("lqg"):
        g = lqg["genes"]
        lines.append(
            f"  acceptable acceleration {g['acceleration']:.3g} m/s^2, stroke "
            f"{1e3 * g['stroke']:.3g} mm, force {1e-3 * lqg['acceptable_force_N']:.3g} kN "
            f"(Bryson); track model {1e3 * g['track_noise']:.3g} mm per sample, corner "
            f"{g['track_corner']:.3g} Hz; recovery {1e-3 * g['recovery']:.3g} kN"
        )
        lines.append(
            f"  {lqg['design_states']} states (the vehicle's modes below "
            f"{lqg['design_f_max_hz']:g} Hz and the track model), cost {lqg['cost']:.4g} after "
            f"{lqg['n_evaluations']} GA evaluations, {p['penalised']['joint']} penalised"
        )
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
    lines.extend(_loop_lines(p))
    lines.extend(_design_lines(p))
    return "\n".join(lines) + "\n"


def _margin(m: dict, key: str) -> str:
    """A margin of the JSON, null there meaning infinite (no crossover)."""
    return "inf" if m.get(key) is None else f"{m[key]:.3g}"


def _loop_lines(p: Payload) -> list[str]:
    """The sampled loop of the design: its actuator, stability and margins (per car-body mass)."""
    radius = p["sampled_spectral_radius"]
    verdict = (p.get("sampled_stability") or {}).get("classification", "")
    settings = p.get("settings") or {}
    act = p.get("actuator") or settings.get("actuator") or {}
    dt = act.get("sample_time", settings.get("sample_time_s"))
    at = f" at {dt:g} s" if dt else ""
    if act.get("order") == 0:  # the paper formulation's loop
        what = f"the paper's ideal actuator, the PID sampled{at}, no computation delay"
    elif act.get("order") is not None:
        from ..actuator import order_words

        delay = act.get("computation_delay_samples", 0)
        servo = f"{order_words(act['order'])} actuator {act['bandwidth_hz']:g} Hz"
        what = f"{servo}, {delay} sample delay{at}"
    else:
        what = ""
    lines = [
        f"sampled loop{f' ({what})' if what else ''}: {verdict + ', ' if verdict else ''}"
        f"spectral radius {format_spectral_radius(radius)}"
    ]
    margins = p.get("margins") or {}
    for ch in ("u1", "u2"):
        if m := margins.get(ch) if isinstance(margins, dict) else None:
            lines.append(
                f"  {ch}: gain margin {_margin(m, 'gain_margin_db')} dB, phase margin "
                f"{_margin(m, 'phase_margin_deg')} deg{_lead(m)}, "
                f"Ms {_margin(m, 'sensitivity_peak')}"
            )
    for scale, by in (p.get("margins_by_mass_scale") or {}).items():
        radius_f = (p.get("spectral_radius_by_mass_scale") or {}).get(scale)
        cells = [
            f"{ch} {_margin(m, 'gain_margin_db')} dB / {_margin(m, 'phase_margin_deg')} deg"
            for ch in ("u1", "u2")
            if (m := by.get(ch) if isinstance(by, dict) else None)
        ]
        if isinstance(by, dict) and "error" in by:
            cells.append(f"margins not computed: {by['error']}")
        rad = "" if radius_f is None else f", spectral radius {format_spectral_radius(radius_f)}"
        lines.append(f"  car-body mass x {float(scale):g}: {', '.join(cells)}{rad}")
    lines.extend(_robustness_lines(p))
    verdict = p.get("sampled_stability") or {}
    if verdict.get("classification") == "unstable" and margins:
        lines.append(UNSTABLE_MARGINS_NOTE)
    elif margins and (note := _short_margins(margins)):
        lines.append(note)
    return lines


def _least(w: dict, key: str, unit: str) -> str:
    """The least margin over the tolerance set and where, null meaning no crossover."""
    v = w.get(f"{key}_{unit.lower()}")
    return "inf" if v is None else f"{v:.3g} {unit} ({w.get(f'{key}_at')})"


def _robustness_lines(p: Payload) -> list[str]:
    """The engineering design's disk margin, its least margins over the tolerance set, the
    binding constraints and what to change."""
    lines = []
    disk = p.get("disk_margin") or {}
    if p.get("formulation") == "engineering" and disk.get("alpha") is not None:
        lines.append(
            f"  disk margin, both commands at once: +-{disk['gain_margin_db']:.3g} dB, "
            f"+-{disk['phase_margin_deg']:.3g} deg (at {disk['frequency_hz']:.3g} Hz)"
            + (
                f", required {r:g} dB"
                if (r := (p.get("settings") or {}).get("disk_margin_db"))
                else ""
            )
        )
    tol, worst = p.get("tolerance_set"), p.get("tolerance_worst") or {}
    if tol and worst:
        cells = [
            f"{ch} {_least(w, 'gain_margin', 'dB')} / {_least(w, 'phase_margin', 'deg')}"
            for ch, w in worst.items()
        ]
        lines.append(
            f"  tolerance set, {len(p.get('margins_by_tolerance') or {})} points (car-body "
            f"mass x {', '.join(f'{v:g}' for v in tol['carbody_mass_scales'])}; servo "
            f"bandwidth x {', '.join(f'{v:g}' for v in tol['servo_bandwidth_scales'])}; "
            f"+{', +'.join(str(v) for v in tol['extra_delay_samples'])} samples of delay), "
            f"required {tol['gain_margin_db']:g} dB / {tol['phase_margin_deg']:g} deg: "
            f"least {'; '.join(cells)}"
        )
    if p.get("formulation") == "engineering" and p.get("binding_constraints"):
        lines.append(f"binding constraints: {', '.join(p['binding_constraints'])}")
    lines.extend(f"  to change: {line}" for line in p.get("advice") or [])
    return lines


def _design_lines(p: Payload) -> list[str]:
    """Comfort, stroke and force of the design per speed, its gradient stroke and its limits."""
    lines = []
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
    lines.extend(_curve_lines(p))
    lines.extend(_sensor_lines(p))
    lines.append(
        f"limits: stroke {1e3 * p['stroke_limit_m']:.3g} mm, force "
        f"{1e-3 * p['force_limit_n']:.3g} kN; feasible: {'yes' if p.get('feasible') else 'no'}"
    )
    return lines


def _curve_lines(p: Payload) -> list[str]:
    """The vertical curves per speed: the worst case on the sampled linear loop and the hump on
    the nonlinear simulator, side by side."""
    vc = p.get("vertical_curves")
    if not vc:
        return []
    a_v = vc["cases"]["vertical_acceleration_m_per_s2"]
    lines = [
        f"vertical curves (R = V^2 / {a_v:g} m/s^2: curve, gradient change, "
        f"{vc['cases']['hump_height_m']:g} m hump), peaks: sampled linear loop, worst case | "
        "nonlinear simulator, hump"
    ]
    nonlinear = {row["speed_m_per_s"]: row for row in (vc.get("nonlinear") or {}).get("speeds", [])}
    for row in vc["speeds"]:
        cases = row["cases"].values()
        stroke = max(c["stroke_m"] for c in cases)
        force = max(c["force_n"] for c in cases)
        ratio = max(c["carbody_ratio"] for c in cases)
        cell = (
            f"  {row['speed_m_per_s']:6.3g} m/s, R {row['radius_m']:.0f} m: stroke "
            f"{1e3 * stroke:.1f} mm, force {1e-3 * force:.2f} kN, car body x{ratio:.2f} passive"
        )
        if (nl := nonlinear.get(row["speed_m_per_s"])) is not None:
            sat = " (saturated)" if nl["saturated"] else ""
            cell += (
                f" | {1e3 * nl['stroke_m']:.1f} mm, {1e-3 * nl['force_n']:.2f} kN{sat}, "
                f"x{nl['carbody_ratio']:.2f}"
            )
        lines.append(cell)
    return lines


def _sensor_lines(p: Payload) -> list[str]:
    """The sensors' bias and noise budgets of the design."""
    lines = []
    if bias := p.get("sensor_bias"):
        lines.append(
            f"accelerometer bias {bias['accelerometer_bias_m_s2'] / 9.80665e-3:.3g} mg: steady "
            f"stroke {1e3 * bias['steady_stroke_m']:.3g} mm, force "
            f"{1e-3 * bias['steady_force_n']:.3g} kN "
            f"({100 * bias['stroke_fraction_of_limit']:.3g} % / "
            f"{100 * bias['force_fraction_of_rating']:.3g} % of the limits)"
        )
    if noise := p.get("sensor_noise"):
        lines.append(
            f"sensor noise {noise['accelerometer_noise_m_s2']:.3g} m/s^2, "
            f"{1e3 * noise['stroke_noise_m']:.3g} mm rms: command rms "
            f"{', '.join(f'{1e-3 * v:.3g}' for v in noise['command_rms_n'])} kN, 3 sigma "
            f"{100 * noise['command_3sigma_fraction_of_rating']:.3g} % of the rating"
        )
    return lines
