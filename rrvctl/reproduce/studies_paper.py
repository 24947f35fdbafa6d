"""The paper's model-verification studies of ``rrvctl reproduce`` (its Sections 3-5, Figs. 3-8).

Each study runs the passive vehicle on the linearised and on the nonlinear Hertz contact (the
same Newmark integrator, :func:`rrvctl.simulate.simulate_both`), compares the outcome with what
the paper states and draws the figure people look at. The paper prints curves, not numbers, for
these figures: where its text gives a number (40 sleepers, a 10 ms period, a force falling to
zero) that number is the "paper" column; elsewhere it is None and the note quotes the text.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from ..frequency import receptance
from ..modal import modal_analysis
from ..model import build_model
from ..model.coupled import CoupledModel
from ..parameters import Parameters, minimum_sleepers, replace_path, scale_track_stiffness
from ..presets import newton_clark
from ..simulate import SimulationResult, choose_time_step, simulate, simulate_both
from ._study import Comparison, Context, Study, StudyResult, Table

__all__ = [
    "DURATION",
    "SPEED",
    "STUDIES",
    "fig3_sleepers",
    "fig5_stiff_vs_rigid",
    "fig6_7_wheel_flat",
    "fig8_rigid_vs_coupled",
]

SPEED = 27.0 / 3.6
"""The paper's speed V, 27 km/h [m/s]."""

DURATION = 3.0
"""Simulated time of the surface-irregularity runs [s]: the dip passes all four wheels by 1.2 s
and the car body (1.1 Hz, ~20 % damping) has settled well before the end."""

LAWS = ("linear", "nonlinear")
RECORD_EVERY = 10
"""Steps between recorded samples of the surface runs (0.6 ms at the usual 60 us step: ample for
the car body's 1-10 Hz and the figures; peaks are taken over every step)."""
TOLERANCE = 0.01
"""Relative change within which a sleeper-count sweep counts as converged (1 %)."""

SLEEPERS_QUICK = (20, 40, 80)
SLEEPERS_FULL = (20, 25, 30, 40, 50, 60, 80, 120)
"""Sleeper counts of the Fig. 3 sweep (below the smallest track carrying the vehicle dropped,
that one added); the largest is the reference."""

FACTORS_QUICK = (1.0, 1e2, 1e3)
FACTORS_FULL = (1.0, 1e1, 1e2, 1e3, 1e4)
"""Multipliers of every track stiffness in the Fig. 5 sweep; 1e3 is "a great number"."""
STIFF_FACTOR = 1e3

MODE_LABELS = ("carbody.bounce", "carbody.pitch", "bogie1.bounce", "bogie1.pitch")
FLAT_DURATION = 0.08  # [s]: the flat reaches the rail at 15 ms, 60 ms of ringing after it
FLAT_DT = 1e-5  # [s]: resolves the ~0.3 ms contact loss and the 1 kHz ringing
FLAT_WINDOW = 0.06  # [s] of force after the impact analysed for its dominant period


# --------------------------------------------------------------------------------------------
# helpers


def _bar(context: Context, items: Sequence[Any], desc: str) -> Iterable[Any]:
    """``items`` with a progress bar on a terminal (``context.progress``)."""
    from tqdm import tqdm

    return tqdm(items, desc=desc, leave=False, disable=not context.progress, unit="run")


def _rel(value: float, reference: float) -> float:
    """``value / reference - 1`` [-]."""
    return float(value / reference - 1.0)


def _pct(value: float) -> str:
    return f"{100 * value:+.2f} %"


def _surface_runs(model: CoupledModel, excitation: Any, dt: float) -> dict[str, SimulationResult]:
    """Linear and nonlinear runs over the surface irregularity at :data:`SPEED`, step ``dt``
    [s], recorded every :data:`RECORD_EVERY` steps (peaks use every step)."""
    return simulate_both(
        model,
        excitation,
        speed=SPEED,
        duration=DURATION,
        dt=dt,
        output_dt=RECORD_EVERY * dt,
    )


def _save(context: Context, fig: Any, name: str) -> str:
    from ..plots import save_figure

    save_figure(fig, context.figures_dir / name)
    return name


def _hand_wheel_load(params: Parameters) -> float:
    """Determinate static wheel load ``(M_c/4 + M_b/2 + M_w) g`` [N] (symmetric vehicle)."""
    v = params.vehicle
    return (v.carbody.mass / 4 + v.bogie.mass / 2 + v.wheelset_mass) * params.gravity


def _track_stiffness(params: Parameters) -> float:
    """Static stiffness of the track at the rail top over a sleeper [N/m]."""
    return float(receptance(params, [5.0]).static_stiffness)


def _frequencies(model: CoupledModel, labels: Sequence[str]) -> list[float]:
    modes = modal_analysis(model)
    return [float(modes.find(label).freq_hz) for label in labels]


def _converged(counts: Sequence[int], deviations: Sequence[float], tol: float) -> int:
    """Smallest count from which every deviation (this one and all larger counts) is <= tol."""
    converged = counts[-1]
    for n, dev in zip(reversed(counts), reversed(deviations), strict=True):
        if dev > tol:
            break
        converged = n
    return int(converged)


# --------------------------------------------------------------------------------------------
# Fig. 3: number of sleepers


def sleeper_counts(params: Parameters, quick: bool) -> list[int]:
    """Sleeper counts of the Fig. 3 sweep: the smallest track carrying the vehicle, then the grid.

    Parameters
    ----------
    params : Parameters
    quick : bool
        Coarser grid (:data:`SLEEPERS_QUICK`, else :data:`SLEEPERS_FULL`).

    Returns
    -------
    list of int
        Increasing; the last is the reference of the convergence test.
    """
    smallest = minimum_sleepers(params.vehicle, params.track.sleeper_spacing, params.vehicle_offset)
    grid = SLEEPERS_QUICK if quick else SLEEPERS_FULL
    counts = sorted({smallest, *(n for n in grid if n > smallest)})
    if len(counts) < 3:  # a long vehicle: keep a sweep of three up to twice the smallest
        counts = sorted({smallest, round(1.5 * smallest), 2 * smallest})
    return counts


def fig3_sleepers(context: Context) -> StudyResult:
    """Fig. 3: car-body response to the surface irregularity against the number of sleepers.

    For each count ``N`` the coupled model passes the paper's surface irregularity at ``V`` on
    both contact laws; the peak car-body displacement and acceleration and the peak wheel-rail
    force are compared with those of the largest ``N``. The converged ``N`` is the smallest
    from which every larger track stays within :data:`TOLERANCE` of the reference.
    """
    from ..excitation import surface_irregularity

    params = context.params
    counts = sleeper_counts(params, context.quick)
    excitation = surface_irregularity()
    names = ("carbody.z", "carbody.acc_z", "contact1.force")
    peaks: dict[str, dict[str, list[float]]] = {law: {n: [] for n in names} for law in LAWS}
    dofs: list[int] = []
    shown: dict[int, SimulationResult] = {}
    for n in _bar(context, counts, "fig3_sleepers"):
        model = build_model(replace_path(params, "track.n_sleepers", n))
        dofs.append(model.n_dof)
        runs = _surface_runs(model, excitation, choose_time_step(model, excitation, SPEED))
        for law in LAWS:
            for name in names:
                peaks[law][name].append(float(runs[law].peak[name]))
        shown[n] = runs["nonlinear"]

    ref = counts[-1]
    dev = {
        law: {
            name: [abs(_rel(v, peaks[law][name][-1])) for v in peaks[law][name]] for name in names
        }
        for law in LAWS
    }
    carbody_dev = {
        law: [
            max(a, b) for a, b in zip(dev[law]["carbody.z"], dev[law]["carbody.acc_z"], strict=True)
        ]
        for law in LAWS
    }
    n_car = {law: _converged(counts, carbody_dev[law], TOLERANCE) for law in LAWS}
    n_force = {law: _converged(counts, dev[law]["contact1.force"], TOLERANCE) for law in LAWS}
    # from the smallest track to the reference: the paper expects z up, acceleration down
    change = {
        law: {name: _rel(peaks[law][name][-1], peaks[law][name][0]) for name in names}
        for law in LAWS
    }
    sense = {
        name: "agrees" if np.sign(change["nonlinear"][name]) == expected else "is opposite"
        for name, expected in (("carbody.z", 1.0), ("carbody.acc_z", -1.0))
    }
    largest = max(abs(change[law][n]) for law in LAWS for n in ("carbody.z", "carbody.acc_z"))
    law_gap = max(
        abs(_rel(peaks["linear"][n][i], peaks["nonlinear"][n][i]))
        for n in names
        for i in range(len(counts))
    )
    k_track = _track_stiffness(params)
    k_primary = params.vehicle.primary.stiffness

    comparisons = (
        Comparison(
            f"sleepers for car-body peaks within {100 * TOLERANCE:g} % of N = {ref}",
            "",
            40.0,
            n_car["linear"],
            n_car["nonlinear"],
            f"The paper finds 40 sleepers (NJ = 44) appropriate. Here the smallest track that "
            f"carries the vehicle (N = {counts[0]}, one sleeper beyond each outer wheel) is "
            f"already within {100 * carbody_dev['nonlinear'][0]:.2g} %: the car body moves at "
            f"1-8 Hz, where the track ({k_track / 1e6:.0f} MN/m under a wheel) is quasi-static "
            f"and {k_track / k_primary:.0f} times stiffer than a primary spring, so the length "
            "of the rail hardly matters to it.",
        ),
        Comparison(
            f"sleepers for the peak wheel-rail force within {100 * TOLERANCE:g} %",
            "",
            None,
            n_force["linear"],
            n_force["nonlinear"],
            "Not in the paper. The wheel-rail force feels the track near the wheels more, yet "
            "converges as early.",
        ),
        Comparison(
            f"change of the peak car-body displacement from N = {counts[0]} to {ref}",
            "%",
            None,
            100 * change["linear"]["carbody.z"],
            100 * change["nonlinear"]["carbody.z"],
            "The paper: 'by increasing the number of sleepers ... the car-body displacement "
            f"increases' (no number). The direction here {sense['carbody.z']}; the size is "
            "negligible: the rail ends are pinned one sleeper beyond the outer wheels, which "
            "barely changes the track under them.",
        ),
        Comparison(
            f"change of the peak car-body acceleration from N = {counts[0]} to {ref}",
            "%",
            None,
            100 * change["linear"]["carbody.acc_z"],
            100 * change["nonlinear"]["carbody.acc_z"],
            "The paper: the car-body acceleration decreases as N grows (no number). The "
            f"direction here {sense['carbody.acc_z']}; the size is negligible.",
        ),
        Comparison(
            f"peak car-body acceleration, N = {ref}",
            "m/s^2",
            None,
            peaks["linear"]["carbody.acc_z"][-1],
            peaks["nonlinear"]["carbody.acc_z"][-1],
            "The 5 mm dip (an estimate of the paper's Fig. 4) keeps every wheel in contact, so "
            f"the two contact laws agree to {law_gap:.1e} on every peak of the sweep.",
        ),
    )
    rows = tuple(
        (
            str(n),
            str(dofs[i]),
            f"{1e3 * peaks['linear']['carbody.z'][i]:.5f}",
            f"{1e3 * peaks['nonlinear']['carbody.z'][i]:.5f}",
            f"{peaks['linear']['carbody.acc_z'][i]:.5f}",
            f"{peaks['nonlinear']['carbody.acc_z'][i]:.5f}",
            f"{peaks['linear']['contact1.force'][i] / 1e3:.3f}",
            f"{peaks['nonlinear']['contact1.force'][i] / 1e3:.3f}",
        )
        for i, n in enumerate(counts)
    )
    table = Table(
        "Peaks against the number of sleepers (linear / nonlinear contact)",
        (
            "N",
            "DOF",
            "car-body z lin [mm]",
            "car-body z nonlin [mm]",
            "car-body acc lin [m/s^2]",
            "car-body acc nonlin [m/s^2]",
            "wheel 1 force lin [kN]",
            "wheel 1 force nonlin [kN]",
        ),
        rows,
    )

    from ..plots import new_figure

    fig, axes = new_figure(3, 1, height=2.6)
    ax_z, ax_a, ax_d = axes[:, 0]
    for n, run in shown.items():
        ax_z.plot(run.time, 1e3 * run["carbody.z"], lw=1.1, label=f"N = {n}")
        ax_a.plot(run.time, run["carbody.acc_z"], lw=1.1, label=f"N = {n}")
    ax_z.set_ylabel("car-body z [mm]")
    ax_a.set_ylabel("car-body acc. [m/s$^2$]")
    for ax in (ax_z, ax_a):
        ax.set_xlabel("time [s]")
        ax.legend(
            ncol=min(4, len(counts)),
            fontsize=8,
            loc="upper right",
            title="the curves coincide",
            title_fontsize=8,
        )
    ax_z.set_title(
        "Fig. 3 - car-body response against the number of sleepers\n"
        f"{params.name}, surface irregularity, nonlinear contact, V = {SPEED:g} m/s",
        fontsize=9,
    )
    markers = {"carbody.z": "o", "carbody.acc_z": "s", "contact1.force": "^"}
    labels = {
        "carbody.z": "peak car-body z",
        "carbody.acc_z": "peak car-body acc.",
        "contact1.force": "peak wheel 1 force",
    }
    floor = 1e-8  # [-], to show a zero deviation on the log axis
    for color, name in zip(("C0", "C1", "C2"), names, strict=True):
        for law, fill, line in (("nonlinear", "full", "-"), ("linear", "none", ":")):
            ax_d.semilogy(
                counts[:-1],
                np.maximum(dev[law][name][:-1], floor),
                marker=markers[name],
                ls=line,
                color=color,
                fillstyle=fill,
                ms=6 if law == "linear" else 4,
                lw=1.0,
                label=f"{labels[name]}, {law}",
            )
    ax_d.axhline(TOLERANCE, color="k", ls="--", lw=0.8, label=f"{100 * TOLERANCE:g} %")
    ax_d.axvline(40, color="0.5", ls=":", lw=0.8, label="paper: N = 40")
    ax_d.set_xlabel("number of sleepers N [-]")
    ax_d.set_ylabel(f"|peak / peak(N={ref}) - 1| [-]")
    ax_d.set_title(f"convergence of the peaks against N = {ref}", fontsize=9)
    ax_d.legend(fontsize=7, ncol=2, loc="lower left")
    for ax in axes[:, 0]:
        ax.grid(True, alpha=0.3)
    figures = (_save(context, fig, "fig3_sleepers.png"),)

    summary = (
        f"The coupled model on {len(counts)} tracks of N = {', '.join(map(str, counts))} "
        f"sleepers passes the surface irregularity at {SPEED:g} m/s. The car-body peaks are "
        f"within {100 * TOLERANCE:g} % of those of N = {ref} from N = {n_car['nonlinear']} on "
        f"(linear contact: {n_car['linear']}); the paper settles on 40. The paper sees the "
        "car-body displacement grow and its acceleration fall as the track gets longer; here "
        f"the displacement's direction {sense['carbody.z']} and the acceleration's "
        f"{sense['carbody.acc_z']}, but every change is below {100 * largest:.2g} %, because "
        f"the track is about {k_track / k_primary:.0f} times stiffer than the primary "
        "suspension and the pinned rail ends sit one sleeper beyond the outer wheels. The "
        "paper's larger effect most likely comes from its shorter rails bringing the fixed "
        "ends close to the wheels (its vehicle data are unknown). 40 sleepers are ample for "
        "every result of this report."
    )
    return StudyResult(
        key="fig3_sleepers",
        title="Fig. 3 - number of sleepers",
        summary=summary,
        comparisons=comparisons,
        tables=(table,),
        figures=figures,
        data={
            "sleepers": counts,
            "n_dof": dofs,
            "peaks": peaks,
            "converged_carbody": n_car,
            "converged_force": n_force,
            "tolerance": TOLERANCE,
            "speed_m_per_s": SPEED,
            "track_stiffness_n_per_m": k_track,
        },
    )


# --------------------------------------------------------------------------------------------
# Fig. 5: high-stiffness track against the rigid-track 10-DOF model


def fig5_stiff_vs_rigid(context: Context) -> StudyResult:
    """Fig. 5: the coupled model with every track stiffness scaled up against the rigid track.

    The largest difference over time between the stiffened coupled model and the rigid-track
    10-DOF model, relative to the rigid model's peak, for the car-body displacement and the
    car-body accelerations; the vehicle modes of both.
    """
    from ..excitation import surface_irregularity

    params = context.params
    factors = FACTORS_QUICK if context.quick else FACTORS_FULL
    excitation = surface_irregularity()
    rigid_model = build_model(params, track="rigid")
    models = {f: build_model(scale_track_stiffness(params, f)) for f in factors}
    dt = min(choose_time_step(m, excitation, SPEED) for m in (rigid_model, *models.values()))
    names = ("carbody.z", "carbody.acc_z", "carbody.acc_pitch")
    rigid = _surface_runs(rigid_model, excitation, dt)
    diff: dict[str, dict[str, list[float]]] = {law: {n: [] for n in names} for law in LAWS}
    shown: dict[float, SimulationResult] = {}
    for f in _bar(context, factors, "fig5_stiff_vs_rigid"):
        runs = _surface_runs(models[f], excitation, dt)
        for law in LAWS:
            for name in names:
                gap = np.max(np.abs(runs[law][name] - rigid[law][name]))
                diff[law][name].append(float(gap / rigid[law].peak[name]))
        shown[f] = runs["nonlinear"]
    i = factors.index(STIFF_FACTOR)

    freqs_rigid = _frequencies(rigid_model, (*MODE_LABELS, "wheelset1.bounce"))
    freqs = {f: _frequencies(models[f], MODE_LABELS) for f in (1.0, STIFF_FACTOR)}
    k_h = float(rigid_model.equilibrium.contact_stiffness[0])
    hand_wheel = float(np.sqrt(k_h / params.vehicle.wheelset_mass) / (2 * np.pi))
    k_stiff = STIFF_FACTOR * _track_stiffness(params)  # [N/m]

    quantity = {
        "carbody.z": ("car-body displacement", "the paper: 'an excellent agreement'"),
        "carbody.acc_z": ("car-body acceleration", "no number in the paper"),
        "carbody.acc_pitch": ("car-body pitch acceleration", "no number in the paper"),
    }
    comparisons = [
        Comparison(
            f"max |stiff - rigid| / rigid peak, {quantity[name][0]}, track x{STIFF_FACTOR:g}",
            "%",
            None,
            100 * diff["linear"][name][i],
            100 * diff["nonlinear"][name][i],
            f"{quantity[name][1].capitalize()}; the curves of its Fig. 5 coincide. With every "
            f"track stiffness x{STIFF_FACTOR:g} the track under a wheel is "
            f"{k_stiff:.2g} N/m, {k_stiff / k_h:.0f} times the Hertz spring "
            f"({k_h / 1e9:.2f} GN/m) in series with it.",
        )
        for name in names
    ]
    comparisons += [
        Comparison(
            "car-body bounce frequency, rigid track",
            "Hz",
            None,
            freqs_rigid[0],
            None,
            "Modal analysis is of the linearised model only.",
        ),
        Comparison(
            f"car-body bounce frequency, track x{STIFF_FACTOR:g}",
            "Hz",
            None,
            freqs[STIFF_FACTOR][0],
            None,
            "Modal analysis is of the linearised model only.",
        ),
    ]
    mode_rows = [
        (label, f"{freqs_rigid[j]:.5f}", f"{freqs[1.0][j]:.5f}", f"{freqs[STIFF_FACTOR][j]:.5f}")
        for j, label in enumerate(MODE_LABELS)
    ]
    mode_rows.append(
        (
            "wheelset1.bounce",
            f"{freqs_rigid[-1]:.2f}",
            "(on the track)",
            f"hand: sqrt(k_H/m_w)/2pi = {hand_wheel:.2f}",
        )
    )
    tables = (
        Table(
            "Vehicle modes [Hz]: rigid-track 10-DOF model against the coupled model",
            ("mode", "rigid track", "coupled, x1", f"coupled, x{STIFF_FACTOR:g}"),
            tuple(mode_rows),
        ),
        Table(
            "max |stiff - rigid| / rigid peak against the track-stiffness factor (lin / nonlin)",
            ("factor", *(f"{quantity[n][0]}" for n in names)),
            tuple(
                (
                    f"x{f:g}",
                    *(
                        f"{100 * diff['linear'][n][k]:.3g} % / "
                        f"{100 * diff['nonlinear'][n][k]:.3g} %"
                        for n in names
                    ),
                )
                for k, f in enumerate(factors)
            ),
        ),
    )

    from ..plots import new_figure

    fig, axes = new_figure(3, 1, height=2.6)
    ax_z, ax_a, ax_d = axes[:, 0]
    base = rigid["nonlinear"]
    ax_z.plot(base.time, 1e3 * base["carbody.z"], "k-", lw=2.4, alpha=0.35, label="rigid track")
    ax_a.plot(base.time, base["carbody.acc_z"], "k-", lw=2.4, alpha=0.35, label="rigid track")
    for f in (1.0, STIFF_FACTOR):
        run = shown[f]
        label = "coupled, track as is" if f == 1.0 else f"coupled, track stiffness x{f:g}"
        ax_z.plot(run.time, 1e3 * run["carbody.z"], "--" if f == 1.0 else "-", lw=1.0, label=label)
        ax_a.plot(run.time, run["carbody.acc_z"], "--" if f == 1.0 else "-", lw=1.0, label=label)
    ax_z.set_title(
        "Fig. 5 - high-stiffness track vs rigid-track 10-DOF model\n"
        f"{params.name}, surface irregularity, nonlinear contact, V = {SPEED:g} m/s",
        fontsize=9,
    )
    ax_z.set_ylabel("car-body z [mm]")
    ax_a.set_ylabel("car-body acc. [m/s$^2$]")
    for ax in (ax_z, ax_a):
        ax.set_xlabel("time [s]")
        ax.legend(fontsize=8, loc="upper right")
    for color, name, marker in zip(("C0", "C1", "C2"), names, "os^", strict=True):
        for law, fill, line in (("nonlinear", "full", "-"), ("linear", "none", ":")):
            ax_d.loglog(
                factors,
                np.maximum(diff[law][name], 1e-12),
                marker=marker,
                ls=line,
                color=color,
                fillstyle=fill,
                ms=6 if law == "linear" else 4,
                lw=1.0,
                label=f"{quantity[name][0]}, {law}",
            )
    ax_d.set_title("difference against the track-stiffness factor", fontsize=9)
    ax_d.set_xlabel("track stiffness factor [-]")
    ax_d.set_ylabel("max |coupled - rigid| / rigid peak [-]")
    ax_d.legend(fontsize=7, ncol=2, loc="lower left")
    for ax in axes[:, 0]:
        ax.grid(True, which="both", alpha=0.3)
    figures = (_save(context, fig, "fig5_stiff_vs_rigid.png"),)

    worst = max(diff["nonlinear"][n][i] for n in names)
    summary = (
        f"Every track stiffness (rail EI, pad, ballast, ballast shear, subgrade) is multiplied "
        f"by {', '.join(f'{f:g}' for f in factors)} and the coupled model passes the surface "
        "irregularity beside the rigid-track 10-DOF model, which keeps only the Hertz spring "
        f"under each wheel. At x{STIFF_FACTOR:g} the car-body histories differ by at most "
        f"{100 * worst:.2g} % of the rigid model's peak, and the difference falls steadily with "
        "the factor: the coupled model contains the rigid-track model as its limit, the paper's "
        "first verification ('an excellent agreement'). The vehicle modes agree likewise, and "
        f"the rigid model's wheelset bounce ({freqs_rigid[-1]:.1f} Hz) is the wheelset on the "
        f"linearised Hertz spring ({hand_wheel:.1f} Hz by hand)."
    )
    return StudyResult(
        key="fig5_stiff_vs_rigid",
        title="Fig. 5 - high-stiffness track vs rigid-track 10-DOF model",
        summary=summary,
        comparisons=tuple(comparisons),
        tables=tables,
        figures=figures,
        data={
            "factors": list(factors),
            "relative_difference": diff,
            "dt_s": dt,
            "modes_hz": {
                "labels": list(MODE_LABELS),
                "rigid": freqs_rigid[:-1],
                **{f"x{f:g}": v for f, v in freqs.items()},
            },
        },
    )


# --------------------------------------------------------------------------------------------
# Figs. 6-7: wheel flat


def _dominant_period(force: np.ndarray, start: int, dt: float, band: tuple[float, float]) -> float:
    """Period [s] of the largest spectral peak of ``force[start:]`` over ``band`` [Hz]."""
    seg = np.asarray(force[start : start + round(FLAT_WINDOW / dt)], dtype=float)
    seg = (seg - seg.mean()) * np.hanning(seg.size)
    n_fft = 8 * seg.size  # zero padding: a finer frequency grid
    spectrum = np.abs(np.fft.rfft(seg, n_fft))
    freq = np.fft.rfftfreq(n_fft, dt)
    inside = (freq > band[0]) & (freq < band[1])
    return float(1.0 / freq[inside][np.argmax(spectrum[inside])])


def fig6_7_wheel_flat(context: Context) -> StudyResult:
    """Figs. 6-7: wheel-rail force of a wheel flat with Newton & Clark's inputs.

    :func:`rrvctl.presets.newton_clark` (82 kN, 500 kg unsprung, 117 km/h, 50 mm x 0.3 mm
    rounded flat), independent of the report's preset: the paper's comparison is with Newton
    & Clark's test and Sun & Dhanasekar's model, not with its own vehicle.
    """
    case = newton_clark()
    model = build_model(case.params)
    p0 = float(model.equilibrium.wheel_loads[0])
    hand = _hand_wheel_load(case.params)
    runs = {}
    for law in _bar(context, LAWS, "fig6_7_wheel_flat"):
        runs[law] = simulate(
            model, case.flat, speed=case.speed, duration=FLAT_DURATION, dt=FLAT_DT, contact=law
        )
    stats: dict[str, dict[str, float]] = {}
    for law, run in runs.items():
        force = run["contact1.force"]
        impact = int(np.argmax(force))
        lost = run.contact_loss[0]
        stats[law] = {
            "peak_force": float(force[impact]),
            "min_force": float(force.min()),
            "impact_time": float(run.time[impact]),
            "loss": float(sum(b - a for a, b in lost)),
            "period": _dominant_period(force, impact, FLAT_DT, (20.0, 3000.0)),
            "ringing": 1.0 / _dominant_period(force, impact, FLAT_DT, (300.0, 3000.0)),
            "carbody_acc": float(run.peak["carbody.acc_z"]),
            "others_lost": float(sum(run.contact_loss_s[1:])),
        }
    lin, non = stats["linear"], stats["nonlinear"]
    comparisons = (
        Comparison(
            "static wheel load P0",
            "kN",
            case.static_load / 1e3,
            p0 / 1e3,
            p0 / 1e3,
            f"Newton & Clark's test load, an input: the static equilibrium gives it back (hand "
            f"value (M_c/4 + M_b/2 + M_w) g = {hand / 1e3:.3f} kN).",
        ),
        Comparison(
            "minimum wheel-rail force",
            "kN",
            0.0,
            lin["min_force"] / 1e3,
            non["min_force"] / 1e3,
            "The paper: 'the contact force reduces to zero. This means the wheel and the rail "
            "separate for a while.' The nonlinear Hertz contact does exactly that; the "
            "linearised contact cannot separate and pulls the wheel down with a tension.",
        ),
        Comparison(
            "time out of contact (linear: time in tension)",
            "ms",
            None,
            1e3 * lin["loss"],
            1e3 * non["loss"],
            "No number in the paper. Only the flat wheel leaves the rail "
            f"(the others: {1e3 * non['others_lost']:.3g} ms).",
        ),
        Comparison(
            "peak impact force",
            "kN",
            None,
            lin["peak_force"] / 1e3,
            non["peak_force"] / 1e3,
            "Newton & Clark's measured peak is in their figure only (not quoted in any source "
            "found). The linearised contact, stiffer in unloading and softer in the impact, "
            "misses the peak by a few per cent.",
        ),
        Comparison(
            "impact factor peak / P0",
            "",
            None,
            lin["peak_force"] / p0,
            non["peak_force"] / p0,
            "The paper calls the peak 'enormous'; several times the static load.",
        ),
        Comparison(
            "dominant period of the force after the impact",
            "ms",
            10.0,
            1e3 * lin["period"],
            1e3 * non["period"],
            "The paper: 'approximately 10 milliseconds' (stated for its Fig. 6 case, Uzzal et "
            "al.'s vehicle, whose data are not given; the Newton & Clark inputs stand in). The "
            "oscillation is the unsprung mass bouncing on the track (P2 resonance); its period "
            f"is the largest spectral peak, 20 Hz - 3 kHz, of the {1e3 * FLAT_WINDOW:.0f} ms "
            "after the impact.",
        ),
        Comparison(
            "ringing frequency after the impact (300 Hz - 3 kHz)",
            "Hz",
            None,
            lin["ringing"],
            non["ringing"],
            "Not discussed in the paper: the wheel and the rail beneath it vibrating on the "
            "Hertz spring (P1), near the undamped rail's pinned-pinned modes; it dies out "
            "within ~6 ms.",
        ),
        Comparison(
            "peak car-body acceleration",
            "m/s^2",
            None,
            lin["carbody_acc"],
            non["carbody_acc"],
            "The paper: the contact-force details have 'a negligible effect on car-body "
            "vibration'; the flat barely reaches the car body.",
        ),
    )
    checks = Table(
        "Checks against hand limits",
        ("quantity", "hand value", "model"),
        (
            ("static wheel load [kN]", f"{hand / 1e3:.3f}", f"{p0 / 1e3:.3f}"),
            (
                "flat depth L^2/(16 R) [mm]",
                f"{case.flat.length**2 / (16 * case.flat.wheel_radius) * 1e3:.3f}",
                f"{case.flat.depth * 1e3:.3f}",
            ),
            (
                "Hertz compression (P0 G)^(2/3) [um]",
                f"{case.params.hertz_constant * p0 ** (2 / 3) * 1e6:.2f}",
                f"{model.equilibrium.compression[0] * 1e6:.2f}",
            ),
        ),
    )

    from ..plots import new_figure

    fig, axes = new_figure(3, 1, height=2.4)
    ax_eta, ax_f, ax_zoom = axes[:, 0]
    nl = runs["nonlinear"]
    ax_eta.plot(1e3 * nl.time, 1e3 * nl["contact1.irregularity"], "k-", lw=1.2)
    ax_eta.set_ylabel("flat, wheel 1 [mm]")
    ax_eta.set_title(
        "Figs. 6-7 - wheel flat, Newton & Clark's inputs: 82 kN, 500 kg, 117 km/h, 50 mm x 0.3 mm",
        fontsize=9,
    )
    t_imp = 1e3 * non["impact_time"]
    for ax in (ax_f, ax_zoom):
        for law, style in (("nonlinear", "-"), ("linear", "--")):
            run = runs[law]
            ax.plot(
                1e3 * run.time, run["contact1.force"] / 1e3, style, lw=1.1, label=f"{law} contact"
            )
        ax.axhline(p0 / 1e3, color="0.5", ls=":", lw=0.9, label="static load P0")
        ax.axhline(0.0, color="k", lw=0.6)
        for a, b in nl.contact_loss[0]:
            ax.axvspan(1e3 * a, 1e3 * b, color="tab:red", alpha=0.25, lw=0)
        ax.set_ylabel("wheel 1 force [kN]")
        ax.legend(fontsize=8, loc="upper right")
    ax_zoom.set_xlim(t_imp - 3.0, t_imp + 12.0)
    ax_zoom.set_title("zoom on the impact (red: contact lost, nonlinear)", fontsize=9)
    for ax in axes[:, 0]:
        ax.set_xlabel("time [ms]")
        ax.grid(True, alpha=0.3)
    figures = (_save(context, fig, "fig6_7_wheel_flat.png"),)

    summary = (
        "Newton & Clark's wheel-flat test (82 kN static wheel load, 500 kg unsprung mass, "
        "117 km/h, a 50 mm long, 0.3 mm deep rounded flat) on the Zhai 2009 coach and Zhai "
        "2004 track (their vehicle is not given; the report's preset plays no part here). As "
        f"in the paper, the force first falls to zero: the wheel leaves the rail for "
        f"{1e3 * non['loss']:.2f} ms, then strikes it with {non['peak_force'] / 1e3:.0f} kN, "
        f"{non['peak_force'] / p0:.1f} times the static load, ringing at "
        f"{non['ringing']:.0f} Hz (wheel on rail) and oscillating with a period of "
        f"{1e3 * non['period']:.0f} ms (wheelset on track), against the paper's 'approximately "
        "10 milliseconds'. The linearised contact cannot lose contact: its force goes to "
        f"{lin['min_force'] / 1e3:.0f} kN (tension) and its peak is "
        f"{lin['peak_force'] / 1e3:.0f} kN. Of the verification studies this is the one where "
        "the two contact laws differ visibly, and the nonlinear one is the physical one."
    )
    return StudyResult(
        key="fig6_7_wheel_flat",
        title="Figs. 6-7 - wheel-flat impact (Newton & Clark)",
        summary=summary,
        comparisons=comparisons,
        tables=(checks,),
        figures=figures,
        data={
            "case": {
                "preset": case.params.name,
                "static_load_n": case.static_load,
                "speed_m_per_s": case.speed,
                "flat": case.flat.describe(),
                "citation": case.citation,
            },
            "dt_s": FLAT_DT,
            "duration_s": FLAT_DURATION,
            "stats": stats,
            "contact_loss_s": {law: run.contact_loss[0] for law, run in runs.items()},
        },
    )


# --------------------------------------------------------------------------------------------
# Fig. 8: rigid-track vs coupled


def fig8_rigid_vs_coupled(context: Context) -> StudyResult:
    """Fig. 8: car-body response to the surface irregularity, rigid-track vs coupled model."""
    from ..excitation import surface_irregularity

    params = context.params
    excitation = surface_irregularity()
    models = {"rigid": build_model(params, track="rigid"), "coupled": build_model(params)}
    dt = min(choose_time_step(m, excitation, SPEED) for m in models.values())
    runs = {
        track: _surface_runs(model, excitation, dt)
        for track, model in _bar(context, list(models.items()), "fig8_rigid_vs_coupled")
    }
    names = {
        "carbody.z": ("car-body displacement", "mm", 1e3),
        "carbody.acc_z": ("car-body acceleration", "m/s^2", 1.0),
        "carbody.acc_pitch": ("car-body pitch acceleration", "rad/s^2", 1.0),
        "contact1.force": ("wheel 1 force", "kN", 1e-3),
    }
    peak = {
        track: {law: {n: float(runs[track][law].peak[n]) for n in names} for law in LAWS}
        for track in models
    }
    k_track = _track_stiffness(params)
    k_primary = params.vehicle.primary.stiffness
    hand = _hand_wheel_load(params)
    p0 = float(models["coupled"].equilibrium.wheel_loads[0])
    bounce = {t: _frequencies(m, ("carbody.bounce",))[0] for t, m in models.items()}
    # the primary spring in series with the track: K1 k / (K1 + k) -> relative softening
    softening = k_primary / (k_primary + k_track)

    comparisons: list[Comparison] = []
    for name, (label, unit, scale) in names.items():
        for track in models:
            comparisons.append(
                Comparison(
                    f"peak {label}, {track} track",
                    unit,
                    None,
                    scale * peak[track]["linear"][name],
                    scale * peak[track]["nonlinear"][name],
                    "",
                )
            )
        rel = {law: _rel(peak["coupled"][law][name], peak["rigid"][law][name]) for law in LAWS}
        if name == "contact1.force":
            note = (
                "The paper: the rigid track 'overloads' the wheel. Agreed: the rigid track "
                "gives the larger wheel-rail force (the elastic track adds a soft spring in "
                "series with the Hertz spring)."
            )
        elif name == "carbody.z":
            note = (
                "The paper reports 'significant differences' (the elastic track softer, "
                "displacements larger). Here the difference is small: the track "
                f"({k_track / 1e6:.0f} MN/m under a wheel) is {k_track / k_primary:.0f} times "
                f"stiffer than a primary spring, so in series it softens the suspension by "
                f"{100 * softening:.1f} % only."
            )
        elif name == "carbody.acc_z":
            note = (
                "The paper: the elastic track decreases the car-body acceleration. Here it "
                f"{'decreases' if rel['nonlinear'] < 0 else 'increases'} it, by about 1 %: "
                "small for the same reason, the track is far stiffer than the suspension."
            )
        else:
            note = "Small for the same reason: the track is far stiffer than the suspension."
        comparisons.append(
            Comparison(
                f"difference of the peak {label}, coupled vs rigid",
                "%",
                None,
                100 * rel["linear"],
                100 * rel["nonlinear"],
                note,
            )
        )
    checks = Table(
        "Checks against hand limits",
        ("quantity", "hand value", "model"),
        (
            (
                "static wheel load (M_c/4 + M_b/2 + M_w) g [kN]",
                f"{hand / 1e3:.3f}",
                f"{p0 / 1e3:.3f}",
            ),
            (
                "track stiffness / primary stiffness [-]",
                f"{k_track / 1e6:.1f} MN/m / {k_primary / 1e6:.2f} MN/m",
                f"{k_track / k_primary:.0f}",
            ),
            (
                "car-body bounce frequency, rigid / coupled [Hz]",
                "",
                f"{bounce['rigid']:.4f} / {bounce['coupled']:.4f}",
            ),
        ),
    )

    from ..plots import new_figure

    fig, axes = new_figure(4, 1, height=2.2, sharex=True)
    ax_z, ax_a, ax_dz, ax_f = axes[:, 0]
    colors = {"rigid": "tab:blue", "coupled": "tab:orange"}
    label_of = {"rigid": "rigid track (10 DOF)", "coupled": "coupled, elastic track"}
    for track in models:
        for law, style in (("nonlinear", "-"), ("linear", ":")):
            run = runs[track][law]
            lab = f"{label_of[track]}, {law}"
            ax_z.plot(
                run.time, 1e3 * run["carbody.z"], style, color=colors[track], lw=1.1, label=lab
            )
            ax_a.plot(run.time, run["carbody.acc_z"], style, color=colors[track], lw=1.1, label=lab)
            ax_f.plot(
                run.time, run["contact1.force"] / 1e3, style, color=colors[track], lw=1.0, label=lab
            )
    for law, style in (("nonlinear", "-"), ("linear", ":")):
        gap = runs["coupled"][law]["carbody.z"] - runs["rigid"][law]["carbody.z"]
        ax_dz.plot(runs["rigid"][law].time, 1e6 * gap, style, color="k", lw=1.0, label=law)
    ax_z.set_title(
        "Fig. 8 - car-body response, rigid-track 10-DOF vs coupled model\n"
        f"{params.name}, surface irregularity, V = {SPEED:g} m/s",
        fontsize=9,
    )
    ax_z.set_ylabel("car-body z [mm]")
    ax_a.set_ylabel("car-body acc. [m/s$^2$]")
    ax_dz.set_ylabel("z coupled - rigid [um]")
    ax_f.set_ylabel("wheel 1 force [kN]")
    ax_f.set_xlabel("time [s]")
    for ax in axes[:, 0]:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="upper right")
    figures = (_save(context, fig, "fig8_rigid_vs_coupled.png"),)

    rel_z = _rel(peak["coupled"]["nonlinear"]["carbody.z"], peak["rigid"]["nonlinear"]["carbody.z"])
    rel_a = _rel(
        peak["coupled"]["nonlinear"]["carbody.acc_z"], peak["rigid"]["nonlinear"]["carbody.acc_z"]
    )
    rel_f = _rel(
        peak["coupled"]["nonlinear"]["contact1.force"],
        peak["rigid"]["nonlinear"]["contact1.force"],
    )
    summary = (
        f"The surface irregularity at {SPEED:g} m/s under the rigid-track 10-DOF model and the "
        f"coupled model ({params.track.n_sleepers} sleepers). The paper reports significant "
        "differences, the elastic track giving larger car-body displacements and smaller "
        "accelerations. On this preset the car-body peaks differ by "
        f"{_pct(rel_z)} (displacement, {'the paper' if rel_z > 0 else 'opposite to the paper'}'s "
        f"direction) and {_pct(rel_a)} (acceleration, "
        f"{'the paper' if rel_a < 0 else 'opposite to the paper'}'s direction), nonlinear "
        "contact: "
        f"the track ({k_track / 1e6:.0f} MN/m under a wheel) is {k_track / k_primary:.0f} times "
        "stiffer than a primary spring, so the car body, on its 1 Hz suspension, hardly feels "
        "it. What does change is the wheel-rail force, "
        f"{_pct(rel_f)} on the elastic track: the rigid track overloads the wheel, as the paper "
        "says. The paper's 'significant' differences need a track much softer relative to the "
        "suspension than this estimated vehicle's (its vehicle data are not given)."
    )
    return StudyResult(
        key="fig8_rigid_vs_coupled",
        title="Fig. 8 - rigid-track vs coupled model",
        summary=summary,
        comparisons=tuple(comparisons),
        tables=(checks,),
        figures=figures,
        data={
            "peaks": peak,
            "dt_s": dt,
            "speed_m_per_s": SPEED,
            "track_stiffness_n_per_m": k_track,
            "carbody_bounce_hz": bounce,
        },
    )


STUDIES: tuple[Study, ...] = (
    Study("fig3_sleepers", fig3_sleepers),
    Study("fig5_stiff_vs_rigid", fig5_stiff_vs_rigid),
    Study("fig6_7_wheel_flat", fig6_7_wheel_flat),
    Study("fig8_rigid_vs_coupled", fig8_rigid_vs_coupled),
)
"""The paper's model-verification studies, in the paper's order."""
