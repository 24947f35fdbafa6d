"""Fig. 8 of the paper: the car-body response to the surface irregularity, rigid-track 10-DOF
model against the coupled model on the elastic track."""

from __future__ import annotations

from dataclasses import dataclass

from ...model import build_model
from ...simulate import choose_time_step
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import bar, save
from ._verification import (
    LAWS,
    SPEED,
    Series,
    frequencies,
    hand_wheel_load,
    pct,
    relative,
    surface_runs,
    track_stiffness,
)

__all__ = ["KEY", "STUDY", "RigidCoupledResult", "compute", "render"]

KEY = "fig8_rigid_vs_coupled"
TRACKS = ("rigid", "coupled")
NAMES = {
    "carbody.z": ("car-body displacement", "mm", 1e3),
    "carbody.acc_z": ("car-body acceleration", "m/s^2", 1.0),
    "carbody.acc_pitch": ("car-body pitch acceleration", "rad/s^2", 1.0),
    "contact1.force": ("wheel 1 force", "kN", 1e-3),
}
"""Compared signals: words, unit of the table, scale from SI."""


@dataclass(frozen=True)
class RigidCoupledResult:
    """The numbers of the rigid-against-coupled runs.

    Parameters
    ----------
    peak : dict
        ``peak[track][law][signal]`` (SI units), track ``"rigid"`` or ``"coupled"``.
    dt : float
        Time step of every run [s].
    track_stiffness, primary_stiffness : float
        Static track stiffness under a wheel and one primary spring [N/m].
    hand_load, static_load : float
        Static wheel load by hand and of the coupled model [N].
    bounce : dict of str to float
        Car-body bounce frequency per track [Hz].
    runs : dict
        ``runs[track][law]``: car-body displacement and acceleration, wheel-1 force.
    """

    peak: dict[str, dict[str, dict[str, float]]]
    dt: float
    track_stiffness: float
    primary_stiffness: float
    hand_load: float
    static_load: float
    bounce: dict[str, float]
    runs: dict[str, dict[str, Series]]


def compute(context: Context) -> RigidCoupledResult:
    """Run both models on both contact laws at the same step."""
    from ...excitation import surface_irregularity

    params = context.params
    excitation = surface_irregularity()
    models = {"rigid": build_model(params, track="rigid"), "coupled": build_model(params)}
    dt = min(choose_time_step(m, excitation, SPEED) for m in models.values())
    runs = {
        track: surface_runs(model, excitation, dt)
        for track, model in bar(context, list(models.items()), KEY)
    }
    return RigidCoupledResult(
        peak={
            track: {law: {n: float(runs[track][law].peak[n]) for n in NAMES} for law in LAWS}
            for track in TRACKS
        },
        dt=dt,
        track_stiffness=track_stiffness(params),
        primary_stiffness=params.vehicle.primary.stiffness,
        hand_load=hand_wheel_load(params),
        static_load=float(models["coupled"].equilibrium.wheel_loads[0]),
        bounce={t: frequencies(m, ("carbody.bounce",))[0] for t, m in models.items()},
        runs={
            track: {
                law: Series.of(runs[track][law], ("carbody.z", "carbody.acc_z", "contact1.force"))
                for law in LAWS
            }
            for track in TRACKS
        },
    )


def render(result: RigidCoupledResult, context: Context) -> StudyResult:
    """The comparisons, the hand checks, the figure and the text of Fig. 8."""
    params = context.params
    r = result
    names, peak, dt, runs, bounce = NAMES, r.peak, r.dt, r.runs, r.bounce
    k_track, k_primary = r.track_stiffness, r.primary_stiffness
    hand, p0 = r.hand_load, r.static_load
    # the primary spring in series with the track: K1 k / (K1 + k) -> relative softening
    softening = k_primary / (k_primary + k_track)

    comparisons: list[Comparison] = []
    for name, (label, unit, scale) in names.items():
        for track in TRACKS:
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
        rel = {law: relative(peak["coupled"][law][name], peak["rigid"][law][name]) for law in LAWS}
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

    from ...plots import new_figure

    fig, axes = new_figure(4, 1, height=2.2, sharex=True)
    ax_z, ax_a, ax_dz, ax_f = axes[:, 0]
    colors = {"rigid": "tab:blue", "coupled": "tab:orange"}
    label_of = {"rigid": "rigid track (10 DOF)", "coupled": "coupled, elastic track"}
    for track in TRACKS:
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
    figures = (save(context, fig, "fig8_rigid_vs_coupled.png"),)

    rel_z = relative(
        peak["coupled"]["nonlinear"]["carbody.z"], peak["rigid"]["nonlinear"]["carbody.z"]
    )
    rel_a = relative(
        peak["coupled"]["nonlinear"]["carbody.acc_z"], peak["rigid"]["nonlinear"]["carbody.acc_z"]
    )
    rel_f = relative(
        peak["coupled"]["nonlinear"]["contact1.force"],
        peak["rigid"]["nonlinear"]["contact1.force"],
    )
    summary = (
        f"The surface irregularity at {SPEED:g} m/s under the rigid-track 10-DOF model and the "
        f"coupled model ({params.track.n_sleepers} sleepers). The paper reports significant "
        "differences, the elastic track giving larger car-body displacements and smaller "
        "accelerations. On this preset the car-body peaks differ by "
        f"{pct(rel_z)} (displacement, {'the paper' if rel_z > 0 else 'opposite to the paper'}'s "
        f"direction) and {pct(rel_a)} (acceleration, "
        f"{'the paper' if rel_a < 0 else 'opposite to the paper'}'s direction), nonlinear "
        "contact: "
        f"the track ({k_track / 1e6:.0f} MN/m under a wheel) is {k_track / k_primary:.0f} times "
        "stiffer than a primary spring, so the car body, on its 1 Hz suspension, hardly feels "
        "it. What does change is the wheel-rail force, "
        f"{pct(rel_f)} on the elastic track: the rigid track overloads the wheel, as the paper "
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


STUDY = Study(KEY, compute, render)
