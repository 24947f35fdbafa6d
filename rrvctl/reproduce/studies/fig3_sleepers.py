"""Fig. 3 of the paper: the car-body response against the number of sleepers of the track.

For each count ``N`` the coupled model passes the paper's surface irregularity at ``V`` on
both contact laws; the peak car-body displacement and acceleration and the peak wheel-rail
force are compared with those of the largest ``N``. The converged ``N`` is the smallest from
which every larger track stays within :data:`TOLERANCE` of the reference.
"""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "SleepersResult", "compute", "converged", "render", "sleeper_counts"]

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ...excitation import surface_irregularity
from ...model import build_model
from ...parameters import Parameters, minimum_sleepers, replace_path
from ...simulate import choose_time_step
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import bar, save
from ._verification import LAWS, SPEED, Series, relative, surface_runs, track_stiffness

KEY = "fig3_sleepers"

TOLERANCE = 0.01
"""Relative change within which a sleeper-count sweep counts as converged (1 %)."""

SLEEPERS_QUICK = (20, 40, 80)
SLEEPERS_FULL = (20, 25, 30, 40, 50, 60, 80, 120)
"""Sleeper counts of the Fig. 3 sweep (below the smallest track carrying the vehicle dropped,
that one added); the largest is the reference."""

NAMES = ("carbody.z", "carbody.acc_z", "contact1.force")
"""The signals whose peaks are compared."""


def converged(counts: Sequence[int], deviations: Sequence[float], tol: float) -> int:
    """Smallest count from which every deviation (this one and all larger counts) is <= tol."""
    result = counts[-1]
    for n, dev in zip(reversed(counts), reversed(deviations), strict=True):
        if dev > tol:
            break
        result = n
    return int(result)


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


@dataclass(frozen=True)
class SleepersResult:
    """The numbers of the sleeper-count sweep.

    Parameters
    ----------
    counts : list of int
        Sleeper counts N, increasing; the last is the reference.
    dofs : list of int
        Degrees of freedom of each model.
    peaks : dict
        ``peaks[law][signal][i]``: peak of ``signal`` (:data:`NAMES`, SI units) at ``counts[i]``.
    dev : dict
        ``dev[law][signal][i] = |peak / peak(reference) - 1|`` [-].
    carbody_dev : dict
        ``carbody_dev[law][i]``: the larger of the car-body displacement and acceleration
        deviations [-].
    n_car, n_force : dict of str to int
        Converged N per law, car-body peaks and wheel-rail force.
    change : dict
        ``change[law][signal]``: relative change of the peak from the smallest N to the
        reference [-].
    law_gap : float
        Largest relative difference between the contact laws over every peak [-].
    track_stiffness, primary_stiffness : float
        Static track stiffness under a wheel and one primary spring [N/m].
    shown : dict of int to Series
        Nonlinear car-body histories per N, for the figure.
    """

    counts: list[int]
    dofs: list[int]
    peaks: dict[str, dict[str, list[float]]]
    dev: dict[str, dict[str, list[float]]]
    carbody_dev: dict[str, list[float]]
    n_car: dict[str, int]
    n_force: dict[str, int]
    change: dict[str, dict[str, float]]
    law_gap: float
    track_stiffness: float
    primary_stiffness: float
    shown: dict[int, Series]


def compute(context: Context) -> SleepersResult:
    """Run the sweep of :func:`sleeper_counts` on both contact laws."""
    params = context.params
    counts = sleeper_counts(params, context.quick)
    excitation = surface_irregularity()
    names = NAMES
    peaks: dict[str, dict[str, list[float]]] = {law: {n: [] for n in names} for law in LAWS}
    dofs: list[int] = []
    shown: dict[int, Series] = {}
    for n in bar(context, counts, KEY):
        model = build_model(replace_path(params, "track.n_sleepers", n))
        dofs.append(model.n_dof)
        # the step of Figs. 5 and 8 (their rigid track sets it): the contact resonance resolved
        dt = choose_time_step(model, excitation, SPEED, contact_resonance=True)
        runs = surface_runs(model, excitation, dt)
        for law in LAWS:
            for name in names:
                peaks[law][name].append(float(runs[law].peak[name]))
        shown[n] = Series.of(runs["nonlinear"], ("carbody.z", "carbody.acc_z"))

    dev = {
        law: {
            name: [abs(relative(v, peaks[law][name][-1])) for v in peaks[law][name]]
            for name in names
        }
        for law in LAWS
    }
    carbody_dev = {
        law: [
            max(a, b) for a, b in zip(dev[law]["carbody.z"], dev[law]["carbody.acc_z"], strict=True)
        ]
        for law in LAWS
    }
    # from the smallest track to the reference: the paper expects z up, acceleration down
    change = {
        law: {name: relative(peaks[law][name][-1], peaks[law][name][0]) for name in names}
        for law in LAWS
    }
    law_gap = max(
        abs(relative(peaks["linear"][n][i], peaks["nonlinear"][n][i]))
        for n in names
        for i in range(len(counts))
    )
    return SleepersResult(
        counts=counts,
        dofs=dofs,
        peaks=peaks,
        dev=dev,
        carbody_dev=carbody_dev,
        n_car={law: converged(counts, carbody_dev[law], TOLERANCE) for law in LAWS},
        n_force={law: converged(counts, dev[law]["contact1.force"], TOLERANCE) for law in LAWS},
        change=change,
        law_gap=law_gap,
        track_stiffness=track_stiffness(params),
        primary_stiffness=params.vehicle.primary.stiffness,
        shown=shown,
    )


def render(result: SleepersResult, context: Context) -> StudyResult:
    """The comparisons, the table of peaks, the figure and the text of Fig. 3."""
    params = context.params
    r = result
    counts, dofs, peaks, dev, carbody_dev = r.counts, r.dofs, r.peaks, r.dev, r.carbody_dev
    n_car, n_force, change, law_gap, shown = r.n_car, r.n_force, r.change, r.law_gap, r.shown
    k_track, k_primary = r.track_stiffness, r.primary_stiffness
    names = NAMES
    ref = counts[-1]
    sense = {
        name: "agrees" if np.sign(change["nonlinear"][name]) == expected else "is opposite"
        for name, expected in (("carbody.z", 1.0), ("carbody.acc_z", -1.0))
    }
    largest = max(abs(change[law][n]) for law in LAWS for n in ("carbody.z", "carbody.acc_z"))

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
        *(
            Comparison(
                f"change of the peak car-body {words} from N = {counts[0]} to {ref}",
                "%",
                None,
                100 * change["linear"][name],
                100 * change["nonlinear"][name],
                f"The paper: {paper}. The direction here {sense[name]}; the size is negligible"
                + why,
            )
            for name, words, paper, why in (
                (
                    "carbody.z",
                    "displacement",
                    "'by increasing the number of sleepers ... the car-body displacement "
                    "increases' (no number)",
                    ": the rail ends are pinned one sleeper beyond the outer wheels, which "
                    "barely changes the track under them.",
                ),
                (
                    "carbody.acc_z",
                    "acceleration",
                    "the car-body acceleration decreases as N grows (no number)",
                    ".",
                ),
            )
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

    from ...plots import merge_coinciding, new_figure

    fig, axes = new_figure(3, 1, width=9.0, height=2.6)
    ax_z, ax_a, ax_d = axes[:, 0]
    for ax, name, scale in ((ax_z, "carbody.z", 1e3), (ax_a, "carbody.acc_z", 1.0)):
        curves = [(f"N = {n}", run.time, scale * run[name]) for n, run in shown.items()]
        for label, t, y in merge_coinciding(curves):
            ax.plot(t, y, lw=1.1, label=label.replace(" and ", "\nand ", 1))
        ax.set_xlabel("time [s]")
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax_z.set_ylabel("car-body vertical\ndisplacement [mm]")
    ax_a.set_ylabel("car-body vertical\nacceleration [m/s$^2$]")
    ax_z.set_title(
        "Fig. 3 - car-body response against the number of sleepers\n"
        f"{params.name}, surface irregularity, nonlinear contact, V = {SPEED:g} m/s",
        fontsize=9,
    )
    markers = {"carbody.z": "o", "carbody.acc_z": "s", "contact1.force": "^"}
    labels = {
        "carbody.z": "peak car-body displacement",
        "carbody.acc_z": "peak car-body acceleration",
        "contact1.force": "peak wheel-rail force, wheel 1",
    }
    floor = 1e-8  # [-], to show a zero deviation on the log axis
    floored = False
    for color, name in zip(("C0", "C1", "C2"), names, strict=True):
        for law, fill, line in (("nonlinear", "full", "-"), ("linear", "none", ":")):
            values = np.asarray(dev[law][name][:-1])
            ax_d.semilogy(
                counts[:-1],
                np.maximum(values, floor),
                marker=markers[name],
                ls=line,
                color=color,
                fillstyle=fill,
                ms=6 if law == "linear" else 4,
                lw=1.0,
                label=f"{labels[name]}, {law}",
            )
            low = values < floor
            if np.any(low):
                floored = True
                ax_d.plot(
                    np.asarray(counts[:-1])[low],
                    np.full(np.count_nonzero(low), floor),
                    "v",
                    color="k",
                    ms=7,
                    mfc="none",
                )
    if floored:
        ax_d.plot(
            [], [], "v", color="k", mfc="none", label=f"below {floor:.0e}: drawn at {floor:.0e}"
        )
    ax_d.axhspan(floor / 3, floor, color="0.9", zorder=0)
    ax_d.axhline(TOLERANCE, color="k", ls="--", lw=0.8, label=f"{100 * TOLERANCE:g} %")
    ax_d.axvline(40, color="0.5", ls=":", lw=0.8, label="paper: N = 40")
    ax_d.set_xlabel("number of sleepers N [-]")
    ax_d.set_ylabel(f"|peak / peak(N={ref}) - 1| [-]")
    ax_d.set_title(f"convergence of the peaks against N = {ref}", fontsize=9)
    ax_d.set_ylim(bottom=floor / 3)
    ax_d.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for ax in axes[:, 0]:
        ax.grid(True, alpha=0.3)
    figures = (save(context, fig, "fig3_sleepers.png"),)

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


STUDY = Study(KEY, compute, render)
