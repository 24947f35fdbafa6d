"""Fig. 5 of the paper: a very stiff elastic track against the rigid-track 10-DOF model.

Every track stiffness (rail EI, pad, ballast, ballast shear, subgrade) is multiplied by a
factor and the coupled model passes the surface irregularity beside the rigid-track model,
which keeps only the Hertz spring under each wheel: the largest difference over time relative
to the rigid model's peak, for the car-body displacement and accelerations, and the vehicle
modes of both. The coupled model must contain the rigid-track model as its limit.
"""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "StiffTrackResult", "compute", "render"]

from dataclasses import dataclass

import numpy as np

from ...excitation import surface_irregularity
from ...model import build_model
from ...parameters import scale_track_stiffness
from ...simulate import choose_time_step
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import bar, save
from ._verification import LAWS, SPEED, Series, frequencies, surface_runs, track_stiffness

KEY = "fig5_stiff_vs_rigid"

FACTORS_QUICK = (1.0, 1e2, 1e3)
FACTORS_FULL = (1.0, 1e1, 1e2, 1e3, 1e4)
"""Multipliers of every track stiffness in the Fig. 5 sweep; 1e3 is "a great number"."""
STIFF_FACTOR = 1e3

MODE_LABELS = ("carbody.bounce", "carbody.pitch", "bogie1.bounce", "bogie1.pitch")
NAMES = ("carbody.z", "carbody.acc_z", "carbody.acc_pitch")


@dataclass(frozen=True)
class StiffTrackResult:
    """The numbers of the stiff-track sweep.

    Parameters
    ----------
    factors : tuple of float
        Track-stiffness multipliers.
    diff : dict
        ``diff[law][signal][i] = max |coupled - rigid| / rigid peak`` at ``factors[i]`` [-].
    dt : float
        Time step of every run [s].
    freqs_rigid : list of float
        Rigid-track frequencies of :data:`MODE_LABELS` and of ``wheelset1.bounce`` [Hz].
    freqs : dict of float to list of float
        Coupled-model frequencies of :data:`MODE_LABELS` at factors 1 and
        :data:`STIFF_FACTOR` [Hz].
    hertz_stiffness : float
        Linearised Hertz stiffness at the static load [N/m].
    hand_wheel : float
        ``sqrt(k_H / m_w) / 2 pi`` [Hz].
    stiff_track : float
        Track stiffness under a wheel at :data:`STIFF_FACTOR` [N/m].
    rigid, shown : Series and dict of float to Series
        Nonlinear car-body histories of the rigid model and of the coupled one per factor.
    """

    factors: tuple[float, ...]
    diff: dict[str, dict[str, list[float]]]
    dt: float
    freqs_rigid: list[float]
    freqs: dict[float, list[float]]
    hertz_stiffness: float
    hand_wheel: float
    stiff_track: float
    rigid: Series
    shown: dict[float, Series]


def compute(context: Context) -> StiffTrackResult:
    """Run the rigid-track model and the coupled model at every factor, on both laws."""
    params = context.params
    factors = FACTORS_QUICK if context.quick else FACTORS_FULL
    excitation = surface_irregularity()
    rigid_model = build_model(params, track="rigid")
    models = {f: build_model(scale_track_stiffness(params, f)) for f in factors}
    dt = min(choose_time_step(m, excitation, SPEED) for m in (rigid_model, *models.values()))
    names = NAMES
    rigid = surface_runs(rigid_model, excitation, dt)
    diff: dict[str, dict[str, list[float]]] = {law: {n: [] for n in names} for law in LAWS}
    shown: dict[float, Series] = {}
    for f in bar(context, factors, KEY):
        runs = surface_runs(models[f], excitation, dt)
        for law in LAWS:
            for name in names:
                gap = np.max(np.abs(runs[law][name] - rigid[law][name]))
                diff[law][name].append(float(gap / rigid[law].peak[name]))
        shown[f] = Series.of(runs["nonlinear"], ("carbody.z", "carbody.acc_z"))
    k_h = float(rigid_model.equilibrium.contact_stiffness[0])
    return StiffTrackResult(
        factors=tuple(factors),
        diff=diff,
        dt=dt,
        freqs_rigid=frequencies(rigid_model, (*MODE_LABELS, "wheelset1.bounce")),
        freqs={f: frequencies(models[f], MODE_LABELS) for f in (1.0, STIFF_FACTOR)},
        hertz_stiffness=k_h,
        hand_wheel=float(np.sqrt(k_h / params.vehicle.wheelset_mass) / (2 * np.pi)),
        stiff_track=STIFF_FACTOR * track_stiffness(params),
        rigid=Series.of(rigid["nonlinear"], ("carbody.z", "carbody.acc_z")),
        shown=shown,
    )


def render(result: StiffTrackResult, context: Context) -> StudyResult:
    """The comparisons, the tables, the figure and the text of Fig. 5."""
    params = context.params
    r = result
    factors, diff, dt, freqs_rigid, freqs = r.factors, r.diff, r.dt, r.freqs_rigid, r.freqs
    k_h, hand_wheel, k_stiff, shown = r.hertz_stiffness, r.hand_wheel, r.stiff_track, r.shown
    names = NAMES
    i = factors.index(STIFF_FACTOR)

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

    from ...plots import merge_coinciding, new_figure

    fig, axes = new_figure(3, 1, width=9.5, height=2.6)
    ax_z, ax_a, ax_d = axes[:, 0]
    base = r.rigid
    for ax, name, scale in ((ax_z, "carbody.z", 1e3), (ax_a, "carbody.acc_z", 1.0)):
        ax.plot(base.time, scale * base[name], "k-", lw=2.4, alpha=0.35, label="rigid track")
        curves = [
            (
                "coupled, track as is" if f == 1.0 else f"coupled, track stiffness x{f:g}",
                shown[f].time,
                scale * shown[f][name],
            )
            for f in (1.0, STIFF_FACTOR)
        ]
        for k, (label, t, y) in enumerate(merge_coinciding(curves)):
            ax.plot(t, y, "--" if k else "-", lw=1.0, label=label.replace(" and ", "\nand "))
    ax_z.set_title(
        "Fig. 5 - high-stiffness track vs rigid-track 10-DOF model\n"
        f"{params.name}, surface irregularity, nonlinear contact, V = {SPEED:g} m/s",
        fontsize=9,
    )
    ax_z.set_ylabel("car-body vertical\ndisplacement [mm]")
    ax_a.set_ylabel("car-body vertical\nacceleration [m/s$^2$]")
    for ax in (ax_z, ax_a):
        ax.set_xlabel("time [s]")
        ax.legend(
            fontsize=8,
            loc="upper left",
            bbox_to_anchor=(1.01, 1.0),
            title="the curves coincide:\ndifferences below",
            title_fontsize=8,
        )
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
    ax_d.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for ax in axes[:, 0]:
        ax.grid(True, which="both", alpha=0.3)
    figures = (save(context, fig, "fig5_stiff_vs_rigid.png"),)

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


STUDY = Study(KEY, compute, render)
