"""Fig. 8 of the paper: the car-body response to the surface irregularity, rigid-track 10-DOF
model against the coupled model on the elastic track."""

from __future__ import annotations

__all__ = ["KEY", "STUDY", "RigidCoupledResult", "compute", "render"]

from dataclasses import dataclass
from typing import Any

import numpy as np

from ...excitation import surface_irregularity
from ...modal import modal_analysis
from ...model import build_model
from ...simulate import choose_time_step
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import bar, gap_words, save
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
    wheelset_mass : float
        Unsprung mass per wheel [kg].
    runs : dict
        ``runs[track][law]``: car-body displacement and acceleration, wheel-1 force.
    ringing : dict of str to float
        The wheel-1 force ringing of the rigid track, nonlinear contact: ``measured_hz`` (the
        largest spectral peak above 100 Hz of the force after the dip arrives), ``mode_hz`` and
        ``mode_damping`` (the rigid-track model's ``wheelset1.bounce`` mode), ``hand_hz``
        (``sqrt((k_H + K1) / m_w) / 2 pi``, the wheelset on the linearised Hertz spring and the
        primary spring), ``hand_damping`` (``C1 / (2 sqrt((k_H + K1) m_w))``), ``hertz_stiffness``
        [N/m] and ``decay_s`` (time for its envelope to fall by 1/e, ``1 / (zeta omega)``).
    """

    peak: dict[str, dict[str, dict[str, float]]]
    dt: float
    track_stiffness: float
    primary_stiffness: float
    hand_load: float
    static_load: float
    bounce: dict[str, float]
    wheelset_mass: float
    runs: dict[str, dict[str, Series]]
    ringing: dict[str, float]


def _ringing(params: Any, rigid: Any, run: Any, dt: float) -> dict[str, float]:
    """What rings in the rigid-track wheel force: measured, modal and by hand."""
    v = params.vehicle
    k_h = float(rigid.equilibrium.contact_stiffness[0])
    m_w = v.wheelset_mass
    k_1, c_1 = v.primary.stiffness, v.primary.damping
    hand_hz = float(np.sqrt((k_h + k_1) / m_w) / (2 * np.pi))
    hand_zeta = float(c_1 / (2 * np.sqrt((k_h + k_1) * m_w)))
    mode = modal_analysis(rigid).find("wheelset1.bounce")
    # the force from the dip's arrival at wheel 1, 0.5 s of it
    start = surface_irregularity().start / SPEED
    t = np.asarray(run.time)
    force = np.asarray(run["contact1.force"], dtype=float)
    seg = force[(t >= start) & (t < start + 0.5)]
    seg = (seg - seg.mean()) * np.hanning(seg.size)
    step = float(t[1] - t[0])
    n_fft = 8 * seg.size
    spectrum = np.abs(np.fft.rfft(seg, n_fft))
    freq = np.fft.rfftfreq(n_fft, step)
    above = freq > 100.0
    measured = float(freq[above][np.argmax(spectrum[above])])
    return {
        "measured_hz": measured,
        "mode_hz": float(mode.freq_hz),
        "mode_damping": float(mode.damping_ratio),
        "hand_hz": hand_hz,
        "hand_damping": hand_zeta,
        "hertz_stiffness": k_h,
        "decay_s": float(1.0 / (mode.damping_ratio * 2 * np.pi * mode.freq_hz)),
    }


def compute(context: Context) -> RigidCoupledResult:
    """Run both models on both contact laws at the same step."""
    params = context.params
    excitation = surface_irregularity()
    models = {"rigid": build_model(params, track="rigid"), "coupled": build_model(params)}
    dt = min(choose_time_step(m, excitation, SPEED) for m in models.values())
    runs = {
        track: surface_runs(model, excitation, dt)
        for track, model in bar(context, list(models.items()), KEY)
    }
    return RigidCoupledResult(
        wheelset_mass=params.vehicle.wheelset_mass,
        ringing=_ringing(params, models["rigid"], runs["rigid"]["nonlinear"], dt),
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
            (
                "wheel-force ringing, rigid track: sqrt((k_H + K1) / m_w) / 2pi [Hz]",
                f"{r.ringing['hand_hz']:.1f}",
                f"mode {r.ringing['mode_hz']:.1f}, measured {r.ringing['measured_hz']:.1f}",
            ),
            (
                "its damping ratio C1 / (2 sqrt((k_H + K1) m_w)) [-]",
                f"{r.ringing['hand_damping']:.4f}",
                f"{r.ringing['mode_damping']:.4f}",
            ),
        ),
    )
    ring = r.ringing
    comparisons.append(
        Comparison(
            "ringing of the wheel-rail force, rigid track",
            "Hz",
            None,
            ring["mode_hz"],
            ring["measured_hz"],
            "Not in the paper. Linear: the rigid-track model's wheelset bounce mode; nonlinear: "
            "the largest spectral peak above 100 Hz of the wheel 1 force. It is the wheelset "
            f"({r.wheelset_mass:.0f} kg) on the linearised Hertz spring "
            f"({ring['hertz_stiffness'] / 1e9:.2f} GN/m) and its primary spring, by hand "
            f"{ring['hand_hz']:.1f} Hz; only the primary damper damps it (damping ratio "
            f"{100 * ring['mode_damping']:.2f} %, envelope down by 1/e in "
            f"{1e3 * ring['decay_s']:.0f} ms), which is why it rings. On the elastic track the "
            "rail, pads and ballast move with the wheel and their dampers absorb it.",
        )
    )

    from ...plots import new_figure

    fig, axes = new_figure(5, 1, width=9.0, height=2.1)
    ax_z, ax_a, ax_dz, ax_f, ax_zoom = axes[:, 0]
    colors = {"rigid": "tab:blue", "coupled": "tab:orange"}
    label_of = {"rigid": "rigid track (10 DOF)", "coupled": "coupled, elastic track"}
    # the rigid track a wide pale line, the coupled one a thin line on it: both show where
    # they coincide; the linear runs sparse markers, one shape per track
    line_of = {"rigid": {"lw": 2.6, "alpha": 0.45}, "coupled": {"lw": 1.0}}
    marker_of = {"rigid": "o", "coupled": "x"}
    for track in TRACKS:
        lin, non = runs[track]["linear"], runs[track]["nonlinear"]
        for ax, name, scale in (
            (ax_z, "carbody.z", 1e3),
            (ax_a, "carbody.acc_z", 1.0),
            (ax_f, "contact1.force", 1e-3),
            (ax_zoom, "contact1.force", 1e-3),
        ):
            gap = float(np.max(np.abs(non[name] - lin[name])) / np.max(np.abs(lin[name])))
            ax.plot(
                non.time, scale * non[name], color=colors[track], ls="-",
                label=f"{label_of[track]}, nonlinear", **line_of[track],
            )  # fmt: skip
            ax.plot(
                lin.time, scale * lin[name], color=colors[track], ls="none",
                marker=marker_of[track], ms=3.5, mfc="none", mew=0.8, markevery=0.03,
                label=f"{label_of[track]}, linear ({gap_words(gap)} of the peak)",
            )  # fmt: skip
    for law, style in (
        ("nonlinear", {"ls": "-", "lw": 1.0}),
        ("linear", {"ls": "none", "marker": "o", "ms": 3.0, "mfc": "none", "markevery": 0.03}),
    ):
        gap = runs["coupled"][law]["carbody.z"] - runs["rigid"][law]["carbody.z"]
        ax_dz.plot(runs["rigid"][law].time, 1e6 * gap, color="k", label=f"{law} contact", **style)
    ax_z.set_title(
        "Fig. 8 - car-body response, rigid-track 10-DOF vs coupled model\n"
        f"{params.name}, surface irregularity, V = {SPEED:g} m/s; the two models coincide\n"
        "(third panel: their difference)",
        fontsize=9,
    )
    ax_z.set_ylabel("car-body vertical\ndisplacement [mm]")
    ax_a.set_ylabel("car-body vertical\nacceleration [m/s$^2$]")
    ax_dz.set_ylabel("car-body displacement,\ncoupled - rigid [$\\mu$m]")
    ax_f.set_ylabel("wheel-rail force,\nwheel 1 [kN]")
    ax_zoom.set_ylabel("wheel-rail force,\nwheel 1 [kN]")
    start = 0.1
    ax_zoom.set_xlim(start, start + 0.5)
    ax_zoom.set_title(
        f"zoom: the rigid track rings at {ring['measured_hz']:.0f} Hz, the wheelset on the Hertz "
        f"spring (damping ratio {100 * ring['mode_damping']:.1f} %);\nthe elastic track damps it",
        fontsize=8,
    )
    for ax in (ax_z, ax_a, ax_dz, ax_f):
        ax.set_xlim(0.0, float(runs["rigid"]["nonlinear"].time[-1]))
    for ax in axes[:, 0]:
        ax.set_xlabel("time [s]")
        ax.grid(True, alpha=0.3)
    for ax in axes[:, 0]:
        ax.legend(fontsize=6.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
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
        "suspension than this estimated vehicle's (its vehicle data are not given).\n\n"
        f"On the rigid track the wheel-rail force rings at {ring['measured_hz']:.0f} Hz after "
        "the dip's entry: the wheelset bouncing on the linearised Hertz spring "
        f"({ring['hertz_stiffness'] / 1e9:.2f} GN/m) and its primary spring, "
        f"sqrt((k_H + K1)/m_w)/2pi = {ring['hand_hz']:.0f} Hz by hand, the model's wheelset "
        f"bounce mode at {ring['mode_hz']:.0f} Hz. Nothing but the primary damper damps it "
        f"(damping ratio {100 * ring['mode_damping']:.1f} %), so it lasts about "
        f"{1e3 * ring['decay_s']:.0f} ms per 1/e. The rigid model's wheel force is therefore "
        "an upper bound with an artificial ringing; on the elastic track the rail and sleeper "
        "masses share the motion and the pad and ballast dampers remove it within a few "
        "cycles. The car body, behind two suspension stages, does not feel it."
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
            "rigid_wheel_force_ringing": r.ringing,
        },
    )


STUDY = Study(KEY, compute, render)
