"""Generate the validation figures of the docs (``docs/figures/*.png``) with rrvctl's public API.

Run from the repository root::

    python docs/make_figures.py            # all figures, ~2 min
    python docs/make_figures.py receptance # only the named ones

Each figure reproduces, on the default preset, a check that a test in ``tests/`` asserts; the
numbers the docs quote are printed and written to ``docs/figures/numbers.json``. The figures are
committed with the docs (the docs build does not run this script).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import control as ct
import matplotlib
import numpy as np

matplotlib.use("Agg")
from matplotlib.figure import Figure

import rrvctl
from rrvctl.excitation import CosineDip, RandomProfile
from rrvctl.frequency import frequency_response, receptance
from rrvctl.modal import modal_analysis
from rrvctl.parameters import minimum_sleepers, replace_path, scale_track_stiffness
from rrvctl.plots import save_figure
from rrvctl.simulate import simulate_both
from rrvctl.stochastic import montecarlo, spectral_response

OUT = Path(__file__).resolve().parent / "figures"
DPI = 100
NUMBERS: dict[str, dict] = {}


def _figure(rows: int = 1, cols: int = 1, height: float = 3.2, sharex: bool = False):
    fig = Figure(figsize=(7.5, height * rows), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False)
    return fig, axes.ravel()


def _label(ax, xlabel: str, ylabel: str, *, legend_size: float) -> None:
    """Axis labels, a log-friendly grid (major and minor lines) and the legend of ``ax``."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=legend_size)


def _save(fig, name: str) -> None:
    path = save_figure(fig, OUT / f"{name}.png", dpi=DPI)
    print(f"  wrote {path.relative_to(OUT.parent.parent)} ({path.stat().st_size / 1e3:.0f} kB)")


# --------------------------------------------------------------------------------------------


def fig_receptance(params) -> None:
    """Track receptance, sleeper and midspan (tests/validation/test_track_receptance.py)."""
    freq = np.geomspace(5.0, 3000.0, 1500)
    over = receptance(params, freq, at="sleeper")
    mid = receptance(params, freq, at="midspan")
    track = params.track
    d = track.sleeper_spacing
    f_pp = np.pi / (2 * d * d) * np.sqrt(track.rail.bending_stiffness / track.rail.mass_per_length)
    high = freq > 800
    f_peak = float(freq[high][np.argmax(mid.magnitude[high])])
    low = freq < 500
    f_low = float(freq[low][np.argmax(over.magnitude[low])])
    no_shear = replace_path(params, "track.ballast_shear.stiffness", 1e-6).track
    k_support = 1 / (
        1 / no_shear.pad.stiffness
        + 1 / no_shear.ballast.stiffness
        + 1 / no_shear.subgrade.stiffness
    )
    k_f = k_support / d
    beta = (k_f / (4 * no_shear.rail.bending_stiffness)) ** 0.25
    winkler = 2 * k_f / beta
    k_no_shear = receptance(replace_path(params, "track.ballast_shear.stiffness", 1e-6), [10.0])
    fig, (ax,) = _figure(height=3.6)
    ax.loglog(freq, over.magnitude, label="over a sleeper")
    ax.loglog(freq, mid.magnitude, label="at midspan")
    ax.axvline(f_pp, color="k", ls="--", lw=0.8, label=f"pinned-pinned, closed form {f_pp:.0f} Hz")
    ax.set_title(f"Track receptance, {track_name(params)}")
    _label(ax, "frequency [Hz]", "|w / F| [m/N]", legend_size=8)
    _save(fig, "receptance")
    NUMBERS["receptance"] = {
        "pinned_pinned_closed_form_hz": f_pp,
        "midspan_peak_hz": f_peak,
        "low_peak_over_sleeper_hz": f_low,
        "static_stiffness_sleeper_n_per_m": over.static_stiffness,
        "static_stiffness_midspan_n_per_m": mid.static_stiffness,
        "static_stiffness_no_shear_n_per_m": k_no_shear.static_stiffness,
        "winkler_n_per_m": winkler,
    }


def fig_timoshenko(params) -> None:
    """Receptance, Euler-Bernoulli vs Timoshenko rail (tests/validation/test_timoshenko_rail.py)."""
    import dataclasses

    freq = np.geomspace(20.0, 3000.0, 1200)
    base = dataclasses.replace(params.track, elements_per_span=6)
    tracks = {
        "Euler-Bernoulli": base,
        "Timoshenko": dataclasses.replace(
            base, rail=dataclasses.replace(base.rail, theory="timoshenko")
        ),
    }
    fig, axes = _figure(1, 2, height=3.6)
    peaks = {}
    for (name, track), style in zip(tracks.items(), ("-", "--"), strict=True):
        for ax, at in zip(axes, ("sleeper", "midspan"), strict=True):
            result = receptance(track, freq, at=at)
            ax.loglog(freq, result.magnitude, style, label=name)
            if at == "midspan":
                high = freq > 600
                peaks[name] = float(freq[high][np.argmax(result.magnitude[high])])
            else:
                peaks[f"{name} static stiffness"] = result.static_stiffness
    for ax, at in zip(axes, ("over a sleeper", "at midspan"), strict=True):
        ax.set_xlabel("frequency [Hz]")
        ax.set_title(f"{at}", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("|w / F| [m/N]")
    for name, style in (("Euler-Bernoulli", "k:"), ("Timoshenko", "r:")):
        axes[1].axvline(peaks[name], color=style[0], ls=":", lw=0.8)
    axes[1].legend(fontsize=8, title="rail", title_fontsize=8)
    title = f"Receptance, {track_name(params)}: Euler-Bernoulli vs Timoshenko rail"
    fig.suptitle(title, fontsize=10)
    _save(fig, "timoshenko_receptance")
    NUMBERS["timoshenko"] = {
        "pinned_pinned_euler_bernoulli_hz": peaks["Euler-Bernoulli"],
        "pinned_pinned_timoshenko_hz": peaks["Timoshenko"],
        "static_stiffness_euler_bernoulli_n_per_m": peaks["Euler-Bernoulli static stiffness"],
        "static_stiffness_timoshenko_n_per_m": peaks["Timoshenko static stiffness"],
    }
    print("  ", NUMBERS["timoshenko"])


def fig_moving(params) -> None:
    """Sleeper passing of the moving vehicle (tests/validation/test_moving_vehicle.py)."""
    from rrvctl.simulate import simulate

    model = rrvctl.build_model(params)
    speed, duration = 20.0, 3.0
    d = params.track.sleeper_spacing
    run = simulate(model, None, speed=speed, duration=duration, frame="window")
    late = run.time > 0.5
    force = run.signals["contact1.force"][late]
    step = run.time[1] - run.time[0]
    spectrum = np.abs(np.fft.rfft(force - force.mean())) * 2 / force.size
    freq = np.fft.rfftfreq(force.size, step)
    fig, (ax_t, ax_f) = _figure(1, 2, height=3.4)
    ax_t.plot(run.time[late], force / 1e3, lw=0.8)
    ax_t.set_xlim(0.5, 0.8)
    ax_t.set_xlabel("time [s]")
    ax_t.set_ylabel("wheel 1 - rail force [kN]")
    ax_t.set_title("20 m/s on a perfect track", fontsize=9)
    ax_f.semilogy(freq, spectrum, lw=0.8)
    for k in (1, 2, 3):
        ax_f.axvline(k * speed / d, color="k", ls=":", lw=0.8)
    ax_f.set_xlim(0, 120)
    ax_f.set_ylim(1e-2, 3 * spectrum.max())
    ax_f.set_xlabel("frequency [Hz]")
    ax_f.set_ylabel("amplitude [N]")
    ax_f.set_title(f"spectrum; dotted: V/d = {speed / d:.1f} Hz and harmonics", fontsize=9)
    for ax in (ax_t, ax_f):
        ax.grid(True, which="both", alpha=0.3)
    _save(fig, "moving_sleeper_passing")
    band = (freq > 25) & (freq < 45)
    NUMBERS["moving"] = {
        "sleeper_passing_hz": speed / d,
        "spectrum_peak_hz": float(freq[band][np.argmax(spectrum[band])]),
        "force_peak_to_peak_n": float(np.ptp(force)),
        "static_load_n": float(model.equilibrium.wheel_loads[0]),
    }
    print("  ", NUMBERS["moving"])


def track_name(params) -> str:
    return "Zhai 2004 ballasted track"


VEHICLE_LABELS = ("carbody.bounce", "carbody.pitch", "bogie1.bounce", "bogie1.pitch")


def fig_stiff_track(params) -> None:
    """Vehicle modes against the rigid track (tests/validation/test_stiff_track_limit.py)."""
    rigid_modes = modal_analysis(rrvctl.build_model(params, track="rigid"))
    rigid = np.array([rigid_modes.find(lab).freq_hz for lab in VEHICLE_LABELS])
    factors = np.array([1.0, 1e1, 1e2, 1e3, 1e4])
    errors = []
    for factor in factors:
        modes = modal_analysis(rrvctl.build_model(scale_track_stiffness(params, factor)))
        elastic = np.array([modes.find(lab).freq_hz for lab in VEHICLE_LABELS])
        errors.append(np.abs(elastic / rigid - 1))
    errors = np.array(errors)
    fig, (ax,) = _figure(height=3.4)
    for j, label in enumerate(VEHICLE_LABELS):
        ax.loglog(factors, errors[:, j], marker="o", label=label)
    ax.set_title("Stiff-track limit: vehicle modes against the rigid-track 10-DOF model")
    _label(
        ax, "factor on every track stiffness [-]", "|f_elastic / f_rigid - 1| [-]", legend_size=8
    )
    _save(fig, "stiff_track_limit")
    NUMBERS["stiff_track_limit"] = {
        "rigid_hz": dict(zip(VEHICLE_LABELS, rigid.tolist(), strict=True)),
        "factors": factors.tolist(),
        "max_error": errors.max(axis=1).tolist(),
    }


def fig_linear_vs_nonlinear(model) -> None:
    """Linear vs nonlinear contact (tests/consistency/test_linear_vs_nonlinear.py)."""
    p0 = model.equilibrium.wheel_loads[0]
    small = simulate_both(model, CosineDip(length=1.0, depth=0.0005), speed=7.5, duration=2.0)
    large = simulate_both(model, CosineDip(length=0.3, depth=0.01), speed=20.0, duration=1.0)
    fig, axes = _figure(2, 2, height=2.7)
    for col, (runs, title) in enumerate(
        ((small, "0.5 mm x 1 m dip, 7.5 m/s"), (large, "10 mm x 0.3 m dip, 20 m/s"))
    ):
        for law, style in (("linear", "-"), ("nonlinear", "--")):
            run = runs[law]
            axes[col].plot(run.time, run["carbody.acc_z"], style, label=law)
            axes[2 + col].plot(run.time, run["contact1.force"] / 1e3, style, label=law)
        axes[col].set_title(title, fontsize=9)
        axes[col].set_ylabel("carbody.acc_z [m/s²]")
        axes[2 + col].set_ylabel("contact1.force [kN]")
        axes[2 + col].set_xlabel("time [s]")
        for ax in (axes[col], axes[2 + col]):
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
    axes[3].set_xlim(0.0, 0.25)
    _save(fig, "linear_vs_nonlinear")
    lin, non = small["linear"], small["nonlinear"]
    dyn = np.abs(lin["contact1.force"] - p0).max()
    NUMBERS["linear_vs_nonlinear"] = {
        "static_load_n": float(p0),
        "small_peak_acc_linear": lin.peak["carbody.acc_z"],
        "small_peak_acc_nonlinear": non.peak["carbody.acc_z"],
        "small_acc_max_diff_rel_peak": float(
            np.abs(non["carbody.acc_z"] - lin["carbody.acc_z"]).max() / lin.peak["carbody.acc_z"]
        ),
        "small_dynamic_force_max_n": float(dyn),
        "small_force_max_diff_rel_dyn": float(
            np.abs(non["contact1.force"] - lin["contact1.force"]).max() / dyn
        ),
        "large_contact_loss_s": list(large["nonlinear"].contact_loss_s),
        "large_linear_force_min_n": float(large["linear"]["contact1.force"].min()),
        "large_peak_force_linear_n": large["linear"].peak["contact1.force"],
        "large_peak_force_nonlinear_n": large["nonlinear"].peak["contact1.force"],
        "large_peak_acc_linear": large["linear"].peak["carbody.acc_z"],
        "large_peak_acc_nonlinear": large["nonlinear"].peak["carbody.acc_z"],
    }


def fig_sparse_frf(model) -> None:
    """Sparse second-order FRF vs the StateSpace's (tests/unit/test_linear.py)."""
    sys = rrvctl.linearize(model)
    omega = 2 * np.pi * np.geomspace(0.2, 2000.0, 120)
    names = ("carbody.acc_z", "contact1.force")
    t0 = time.perf_counter()
    fast = frequency_response(model, omega, inputs=["contact1.irregularity"], outputs=list(names))
    t_fast = time.perf_counter() - t0
    t0 = time.perf_counter()
    rows = [sys.output_labels.index(n.replace(".", "_")) for n in names]
    dense = ct.frequency_response(sys[rows, 0], omega)
    t_dense = time.perf_counter() - t0
    hf = np.asarray(fast.complex)
    hd = np.asarray(dense.complex)
    scale = np.abs(hd).max(axis=-1, keepdims=True)
    err = np.abs(hf - hd) / scale
    freq = omega / (2 * np.pi)
    fig, axes = _figure(1, 2, height=3.4)
    for j, name in enumerate(names):
        axes[j].loglog(freq, np.abs(hd[j, 0]), label="StateSpace (python-control)")
        axes[j].loglog(freq, np.abs(hf[j, 0]), "--", label="sparse second-order")
        axes[j].set_title(f"contact1.irregularity -> {name}", fontsize=9)
        axes[j].set_xlabel("frequency [Hz]")
        axes[j].grid(True, which="both", alpha=0.3)
        axes[j].legend(fontsize=7)
    axes[0].set_ylabel("|H| [1/s²]")
    axes[1].set_ylabel("|H| [N/m]")
    _save(fig, "sparse_vs_statespace")
    NUMBERS["sparse_vs_statespace"] = {
        "n_states": sys.nstates,
        "n_freq": len(omega),
        "max_error_rel_peak": float(err.max()),
        "time_sparse_s": t_fast,
        "time_dense_s": t_dense,
    }


def fig_sleepers(params) -> None:
    """Sleeper-count convergence (tests/consistency/test_sleeper_convergence.py)."""
    labels = ("carbody.bounce", "carbody.pitch", "bogie1.bounce", "wheelset1.bounce")
    omega = 2 * np.pi * np.array([1.0, 8.0, 45.0])
    smallest = minimum_sleepers(params.vehicle, params.track.sleeper_spacing)
    counts = [smallest, 20, 30, 40, 60, 80]
    freqs, resp = {}, {}
    for n in counts:
        model = rrvctl.build_model(replace_path(params, "track.n_sleepers", n))
        modes = modal_analysis(model)
        freqs[n] = np.array([modes.find(lab).freq_hz for lab in labels])
        h = frequency_response(
            model, omega, inputs=["contact1.irregularity"], outputs=["carbody.acc_z"]
        )
        resp[n] = np.abs(np.asarray(h.complex).ravel())
    fig, axes = _figure(1, 2, height=3.4)
    shown = counts[:-1]
    for j, label in enumerate(labels):
        change = [abs(freqs[n][j] / freqs[80][j] - 1) + 1e-16 for n in shown]
        axes[0].semilogy(shown, change, marker="o", label=label)
    for j, f in enumerate((1.0, 8.0, 45.0)):
        change = [abs(resp[n][j] / resp[80][j] - 1) + 1e-16 for n in shown]
        axes[1].semilogy(shown, change, marker="o", label=f"|H| at {f:g} Hz")
    axes[0].set_title("natural frequencies", fontsize=9)
    axes[1].set_title("contact1.irregularity -> carbody.acc_z", fontsize=9)
    for ax in axes:
        _label(ax, "number of sleepers N", "relative change against N = 80", legend_size=7)
    _save(fig, "sleeper_convergence")
    NUMBERS["sleeper_convergence"] = {
        "counts": counts,
        "smallest": smallest,
        "freq_change": {n: float(np.max(np.abs(freqs[n] / freqs[80] - 1))) for n in counts},
        "response_change": {n: float(np.max(np.abs(resp[n] / resp[80] - 1))) for n in counts},
        "freq_at_80_hz": dict(zip(labels, freqs[80].tolist(), strict=True)),
    }


def fig_comfort(params) -> None:
    """Spectral vs Monte Carlo ride comfort (tests/unit/test_stochastic.py)."""
    rigid = rrvctl.build_model(params, track="rigid")
    profile = RandomProfile.german("low")
    speed = 15.0
    spec = spectral_response(rigid, profile, speed)
    runs = montecarlo(rigid, profile, speed, seeds=4, duration=60.0, contact="linear")
    sm = spec.metrics()
    metrics = ("rms", "weighted_rms", "weighted_rms_wb")
    fig, axes = _figure(1, 2, height=3.4)
    f = spec.freq_hz
    axes[0].loglog(f, spec["carbody.acc_z"], label="spectral |H|² G_η")
    axes[0].set_xlim(0.1, 100)
    axes[0].set_title("German low-disturbance track, 15 m/s, rigid track", fontsize=9)
    _label(axes[0], "frequency [Hz]", "PSD of carbody.acc_z [(m/s²)²/Hz]", legend_size=7)
    x = np.arange(len(metrics))
    axes[1].bar(x - 0.2, [sm[m] for m in metrics], 0.4, label="spectral")
    axes[1].bar(
        x + 0.2,
        [runs.mean[m] for m in metrics],
        0.4,
        yerr=[runs.std[m] for m in metrics],
        label="Monte Carlo, 4 x 60 s (mean ± std)",
    )
    axes[1].set_xticks(x, ["r.m.s.", "Wk r.m.s.", "Wb r.m.s."])
    axes[1].set_ylabel("carbody.acc_z [m/s²]")
    axes[1].grid(alpha=0.3, axis="y")
    axes[1].legend(fontsize=7)
    _save(fig, "comfort_spectral_vs_montecarlo")
    NUMBERS["comfort"] = {
        "spectral": {m: sm[m] for m in (*metrics, "sperling_wz")},
        "montecarlo_mean": {m: runs.mean[m] for m in (*metrics, "sperling_wz")},
        "montecarlo_std": {m: runs.std[m] for m in (*metrics, "sperling_wz")},
        "ratio": {m: runs.mean[m] / sm[m] for m in (*metrics, "sperling_wz")},
    }


def fig_bode_wheelbase(model) -> None:
    """Wheelbase filtering of the profile input (tests/unit/test_linear.py), for the tutorial."""
    freq = np.geomspace(0.1, 100.0, 800)
    omega = 2 * np.pi * freq
    speed = 7.5
    one = frequency_response(
        model, omega, inputs=["contact1.irregularity"], outputs=["carbody.acc_z"]
    )
    profile = frequency_response(
        model, omega, inputs=["track.profile"], outputs=["carbody.acc_z"], speed=speed
    )
    l1 = model.params.vehicle.bogie_semi_spacing
    fig, (ax,) = _figure(height=3.6)
    ax.loglog(freq, np.abs(np.ravel(one.complex)) / omega**2, label="leading wheel alone")
    ax.loglog(
        freq,
        np.abs(np.ravel(profile.complex)) / omega**2,
        label=f"track profile under all four wheels, {speed:g} m/s",
    )
    for m in range(3):
        f0 = (2 * m + 1) * speed / (4 * l1)
        ax.axvline(f0, color="k", ls=":", lw=0.8, label="(2m+1) V / (4 l1)" if m == 0 else None)
    ax.set_title("Car-body displacement transmissibility, passive", fontsize=10)
    ax.set_ylim(1e-4, 10)
    _label(ax, "frequency [Hz]", "|carbody.acc_z| / (ω² η) [-]", legend_size=8)
    _save(fig, "tutorial_bode")


def static_numbers(params, model) -> None:
    """Static loads (tests/unit/test_model.py), quoted as a table."""
    v = params.vehicle
    eq = model.equilibrium
    NUMBERS["static"] = {
        "wheel_loads_n": eq.wheel_loads.tolist(),
        "determinate_n": (v.carbody.mass / 4 + v.bogie.mass / 2 + v.wheelset_mass) * params.gravity,
        "total_weight_n": float(-model.weight.sum()),
        "compression_m": eq.compression.tolist(),
        "contact_stiffness_n_per_m": eq.contact_stiffness.tolist(),
        "hertz_constant": model.hertz_constant,
        "iterations": eq.iterations,
        "residual_n": eq.residual,
    }


FIGURES = {
    "static": lambda p, m: static_numbers(p, m),
    "receptance": lambda p, m: fig_receptance(p),
    "timoshenko_receptance": lambda p, m: fig_timoshenko(p),
    "moving_sleeper_passing": lambda p, m: fig_moving(p),
    "stiff_track_limit": lambda p, m: fig_stiff_track(p),
    "linear_vs_nonlinear": lambda p, m: fig_linear_vs_nonlinear(m),
    "sparse_vs_statespace": lambda p, m: fig_sparse_frf(m),
    "sleeper_convergence": lambda p, m: fig_sleepers(p),
    "comfort": lambda p, m: fig_comfort(p),
    "tutorial_bode": lambda p, m: fig_bode_wheelbase(m),
}


def main(names: list[str]) -> None:
    params = rrvctl.load_preset()
    model = rrvctl.build_model(params)
    OUT.mkdir(exist_ok=True)
    numbers_path = OUT / "numbers.json"
    if numbers_path.exists():
        NUMBERS.update(json.loads(numbers_path.read_text()))
    for name in names or list(FIGURES):
        if name not in FIGURES:
            raise SystemExit(f"unknown figure {name!r}; valid: {', '.join(FIGURES)}")
        t0 = time.perf_counter()
        print(f"{name} ...")
        FIGURES[name](params, model)
        print(f"  {time.perf_counter() - t0:.1f} s")
    numbers_path.write_text(json.dumps(NUMBERS, indent=2, default=float) + "\n")


if __name__ == "__main__":
    main(sys.argv[1:])
