"""Helpers of the control studies (the paper's Section 6 and the analyses it lacks).

``fig10_11_ga`` runs the paper's GA (Table 1) and keeps the tuned gains in its ``data``; every
other control study rebuilds the same :class:`~rrvctl.controllers.PIDSuspension` from them
(:func:`tuned_controller`) and evaluates it on the linearised contact and on the nonlinear
Hertz contact (the same Newmark integrator), side by side with the paper's numbers where the
paper gives any.

The paper's vehicle data are unknown: the preset is an estimate, the surface irregularity of its
Fig. 4 is estimated too (a 1 m, 5 mm cosine dip), so the numbers are to be compared in trend
and size, not digit by digit. Nothing here is tuned to match the paper.

The studies beyond the paper judge every controller they compare in the loop that runs
(:class:`RealLoop`: the preset's actuator servo, its computation delay, the accelerometers and
stroke sensors, the exact sampled loop of :mod:`rrvctl.digital`): the engineering design of
``engineering_design``, complementary skyhook and an LQG whose weights meet the same limits
(:func:`real_controllers`). The paper's PID appears beside them only in its own formulation,
an ideal force on the true absolute displacement (:data:`PAPER_LABEL`,
:func:`paper_formulation`): a reference, not the comfort of a system that can be built.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from ...baselines import LimitedLQG, complementary_skyhook, lqg_within_limits
from ...controllers import PID, PIDGains, PIDSuspension
from ...digital import DiscreteController, SampledPlant, sampled_plant
from ...metrics import iae, max_overshoot
from ...simulate import SimulationResult
from ...tuning.engineering import COMFORT_SIGNALS
from .._study import Context, StudyResult

__all__ = [
    "ACC",
    "ACC_UNITS",
    "ACC_WORDS",
    "COMFORT_ENDS",
    "ENGINEERING_KEY",
    "GA_KEY",
    "LAWS",
    "PAPER_LABEL",
    "PAPER_SETTLING_S",
    "PAPER_TABLE3",
    "QUICK_ENGINEERING_GENERATIONS",
    "REAL_LABELS",
    "SIDE_EFFECT_AMPLIFICATION",
    "SKYHOOK_GAINS",
    "TUNED_FROM",
    "TUNED_LABELS",
    "ZOH_CAPTION",
    "RealLoop",
    "channel_cost",
    "curve_gap",
    "design_controller",
    "eigen",
    "engineering_settings",
    "failed_checks",
    "finite",
    "fmt",
    "law_styles",
    "limited_lqg",
    "lost_time",
    "paper_formulation",
    "peak_force",
    "peak_stroke",
    "pole_data",
    "random_track_side_effects",
    "real_controllers",
    "real_loop",
    "run_conditions",
    "sampled_spectra",
    "settling_note",
    "surface_evaluations",
    "tuned_baselines",
    "tuned_controller",
    "unstable_pole",
    "wheelbase",
    "worst_reduction",
]

GA_KEY = "fig10_11_ga"
ENGINEERING_KEY = "engineering_design"
PAPER_LABEL = "paper formulation (ideal actuator, absolute displacement feedback)"
"""The only label under which the paper's tuned PID appears beside built systems: its own
formulation, an ideal force acting at once on the true absolute car-body displacement (no
actuator servo, no computation delay, no sensor that measures it)."""
REAL_LABELS = ("engineering design", "complementary skyhook", "LQG")
"""The controllers on the preset's real actuator and sensors (:func:`real_controllers`): the
skyhook with fixed gains, the LQG with its limits chosen by a small grid search."""
TUNED_LABELS = {"skyhook": "complementary skyhook, GA-tuned", "lqg": "LQG, GA-tuned"}
"""The baselines tuned by the engineering design's own GA, refinement, cost and limits
(``rrvctl tune --structure skyhook`` and ``--structure lqg``), by structure: the comparison
with the PID at the same effort."""
TUNED_FROM = {TUNED_LABELS["skyhook"]: REAL_LABELS[1], TUNED_LABELS["lqg"]: REAL_LABELS[2]}
"""The label of each GA-tuned baseline's structure as :data:`REAL_LABELS` builds it (a figure
draws the two in one colour)."""
COMFORT_ENDS = COMFORT_SIGNALS
"""The accelerations that judge comfort: the car-body ends (``x = +-L/2``)."""
QUICK_ENGINEERING_GENERATIONS = 12
QUICK_REFINE_EVALUATIONS = 300
"""GA generations per channel of the engineering design in quick mode (100 in full)."""
LAWS = ("linear", "nonlinear")
ACC = ("carbody.acc_z", "carbody.acc_pitch")
ACC_UNITS = {"carbody.acc_z": "m/s^2", "carbody.acc_pitch": "rad/s^2"}
ACC_WORDS = {"carbody.acc_z": "vertical", "carbody.acc_pitch": "pitch"}
CHANNEL_SIGNALS = {"u1": "carbody.z", "u2": "carbody.pitch"}
COST_UNITS = {"u1": "m + m s", "u2": "rad + rad s"}

PAPER_TABLE3 = {0.8: (65.0, 78.0), 1.0: (58.0, 73.0), 1.2: (53.0, 71.0)}
"""Table 3: peak reduction [%] (vertical, pitch) at 0.8V, V, 1.2V, with the column headers
corrected (58 % vertical and 73 % pitch at V, as the text says)."""

PAPER_SETTLING_S = {
    "passive": {"carbody.acc_z": 1.3, "carbody.acc_pitch": 2.9},
    "active": {"carbody.acc_z": 0.053, "carbody.acc_pitch": 0.051},
}
"""Section 6.2: settling into +-0.02 m/s^2 and +-0.002 rad/s^2 at V [s]."""

SKYHOOK_GAINS = (3e4, 1e5)
"""Skyhook gains (bounce [N s/m], pitch [N s/rad]) of the baseline: the ``--skyhook`` default of
the CLI and example 02, about 0.4 of critical damping added to bounce and pitch of the car body
of the default preset on its secondary springs."""


# --------------------------------------------------------------------------------------------
# helpers


def tuned_controller(ga: StudyResult) -> PIDSuspension:
    """The PID suspension of a ``fig10_11_ga`` result, as :func:`rrvctl.tuning.tune.tune` built it.

    Parameters
    ----------
    ga : StudyResult
        With ``data["gains"] = {"u1": {"kp", "ki", "kd"}, "u2": {...}}`` and
        ``data["controller"]`` (derivative filter, sample time, actuator lag and limit).
    """
    gains, c = ga.data["gains"], ga.data["controller"]
    tau = c["derivative_time_constant_s"]
    return PIDSuspension(
        bounce=PID(PIDGains(**gains["u1"]), derivative_time_constant=tau),
        pitch=PID(PIDGains(**gains["u2"]), derivative_time_constant=tau),
        measured=c["measured"],
        sample_time=c["sample_time_s"],
        actuator_time_constant=c["actuator_time_constant_s"],
        force_limit=c["force_limit_n"],
    )


def run_conditions(ga: StudyResult) -> tuple[float, float]:
    """Speed V [m/s] and duration [s] of the tuning runs."""
    s = ga.data["settings"]
    return float(s["speed"]), float(s["duration"])


def surface_evaluations(
    context: Context, factors: Sequence[float] = (1.0,)
) -> tuple[float, float, dict[float, Any]]:
    """The vehicle passive and with the tuned PID of ``fig10_11_ga`` over the surface
    irregularity at ``factor`` x V, on both contact laws.

    Returns
    -------
    speed, duration : float
        V [m/s] and the duration of every run [s] (those of the tuning runs).
    evaluations : dict of float to dict
        Per factor, :func:`rrvctl.tuning.tune.evaluate_controller` (``[law].passive``,
        ``[law].active``).
    """
    from ...excitation import surface_irregularity
    from ...model import build_model
    from ...tuning.tune import evaluate_controller

    ga = context.upstream[GA_KEY]
    controller = tuned_controller(ga)
    speed, duration = run_conditions(ga)
    model = build_model(context.params)
    evaluations = {
        factor: evaluate_controller(
            model, controller, excitation=surface_irregularity(), speed=factor * speed,
            duration=duration,
        )
        for factor in factors
    }  # fmt: skip
    return speed, duration, evaluations


def finite(value: float | None) -> float | None:
    """``value`` as a float, None when missing or not finite (JSON has no inf)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def fmt(value: float | None, digits: int = 4) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def peak_force(result: SimulationResult) -> float:
    """Largest actuator force of the run, front or rear [N]."""
    return max(result.peak["actuator.front"], result.peak["actuator.rear"])


def peak_stroke(result: SimulationResult) -> float:
    """Largest secondary-suspension stroke of the run, front or rear [m]."""
    return max(result.peak["secondary1.stroke"], result.peak["secondary2.stroke"])


def channel_cost(result: SimulationResult, channel: str, integral: str) -> float:
    """The paper's Eq. (11) on a full-model run: ``max |e| + int |e| dt`` with ``e = -y``."""
    y = result[CHANNEL_SIGNALS[channel]]
    if integral == "absolute":
        return max_overshoot(y) + iae(result.time, y)
    return max_overshoot(y) - float(np.trapezoid(y, result.time))


def eigen(a: NDArray[np.float64]) -> NDArray[np.complex128]:
    """Eigenvalues of a dense state matrix, single-threaded BLAS (reproducible)."""
    with threadpool_limits(1):
        return np.linalg.eigvals(a)


def pole_data(p: complex) -> dict[str, float]:
    magnitude = abs(p)
    return {
        "real": float(p.real),
        "imag": float(p.imag),
        "freq_hz": float(magnitude / (2 * np.pi)),
        "damping_ratio": float(-p.real / magnitude) if magnitude > 0 else 1.0,
    }


def unstable_pole(poles: NDArray[np.complex128]) -> complex:
    """The pole of largest real part (upper half plane)."""
    upper = poles[poles.imag >= 0.0]
    return complex(upper[int(np.argmax(upper.real))])


def wheelbase(context: Context) -> float:
    """Distance from the leading to the trailing wheel [m]."""
    x = context.params.vehicle.wheel_positions
    return float(x[0] - x[-1])


def settling_note(arrival: float, passage: float) -> str:
    """How a settling time (last exit from the paper's band) is counted, in words."""
    return (
        "last exit from the paper's band (0.02 m/s^2, 0.002 rad/s^2), counted from the start of "
        f"the run; the dip reaches the leading wheel at {arrival:.3f} s and the trailing one "
        f"{passage:.2f} s later; the paper does not say from when it counts"
    )


def lost_time(result: SimulationResult) -> float:
    """Time out of contact summed over the wheels [s] (0 on the linear contact)."""
    return float(sum(result.contact_loss_s)) if result.provenance["contact"] == "nonlinear" else 0.0


def law_styles(labels: Mapping[str, int], *, markers: int = 60) -> dict[str, dict[str, Any]]:
    """Line styles: colour by group index (grey for index 7), a solid line for the linear
    contact, about ``markers`` open circles spread in time for the nonlinear one (which would
    hide under the linear line where the two coincide)."""
    styles = {}
    for label, index in labels.items():
        color = "0.45" if index == 7 else f"C{index}"
        if "nonlinear" in label:
            styles[label] = {
                "color": color,
                "ls": "none",
                "marker": "o",
                "ms": 3.5,
                "mfc": "none",
                "mew": 0.8,
                "marker_count": markers,
            }
        else:
            styles[label] = {"color": color, "ls": "-", "lw": 1.3}
    return styles


def curve_gap(linear: SimulationResult, nonlinear: SimulationResult, names: Sequence[str]) -> float:
    """Largest ``max |nonlinear - linear| / max |linear|`` over the signals ``names`` of two runs
    of the same input (the nonlinear run interpolated on the linear run's times) [-]."""
    gaps = []
    for name in names:
        lin = np.asarray(linear[name], dtype=float)
        non = np.interp(linear.time, nonlinear.time, np.asarray(nonlinear[name], dtype=float))
        scale = float(np.max(np.abs(lin)))
        gaps.append(float(np.max(np.abs(non - lin))) / scale if scale > 0 else 0.0)
    return max(gaps)


ZOH_CAPTION = (
    "The active traces carry a fine staircase: the digital PID updates its force every 1 ms "
    "and holds it in between (zero-order hold), and each step of the force jolts the car body; "
    "it is part of the response, not noise."
)
"""Caption text for time histories of the digital PID."""


def engineering_settings(quick: bool):
    """The engineering formulation's settings of the studies (the defaults; in quick mode fewer
    generations and refinement evaluations, and one refinement member)."""
    from ...tuning.engineering import EngineeringSettings

    default = EngineeringSettings()
    if not quick:
        return default
    return dataclasses.replace(
        default,
        ga=dataclasses.replace(default.ga, generations=QUICK_ENGINEERING_GENERATIONS),
        refine_evaluations=QUICK_REFINE_EVALUATIONS,
        refine_run_lengths=default.refine_run_lengths[:1],
    )


@dataclass(frozen=True, eq=False)
class RealLoop:
    """The preset's vehicle behind its real actuator and sensors, as the engineering GA sees it.

    Attributes
    ----------
    model : CoupledModel
    settings : EngineeringSettings
        Design speeds, random track, limits and margins every controller is judged by.
    plant, passive : SampledPlant
        The active and the passive sampled plants (:func:`rrvctl.tuning.engineering.design_plant`).
    wheel_positions : tuple of float
        [m], leading wheel first.
    """

    model: Any
    settings: Any
    plant: SampledPlant
    passive: SampledPlant
    wheel_positions: tuple[float, ...]

    def report(self, controller: Any, plant: SampledPlant | None = None) -> dict[str, Any]:
        """:func:`rrvctl.tuning.engineering.loop_report` of ``controller`` in this loop (or on
        another ``plant`` of the same vehicle, against the same passive reference)."""
        from ...tuning.engineering import loop_report

        return loop_report(
            self.plant if plant is None else plant,
            controller,
            settings=self.settings,
            wheel_positions=self.wheel_positions,
            passive=self.passive,
        )


def real_loop(params: Any, settings: Any, *, model: Any = None) -> RealLoop:
    """The :class:`RealLoop` of ``params`` (``model``: an already built model of them)."""
    from ...model import build_model
    from ...tuning.engineering import design_plant

    model = build_model(params) if model is None else model
    plant, passive = design_plant(model, settings)
    wheels = tuple(float(x) for x in params.vehicle.wheel_positions)
    return RealLoop(model, settings, plant, passive, wheels)


SIDE_EFFECT_AMPLIFICATION = 1.05
"""A third-octave band amplifies when a car-body end's Wb r.m.s. in it exceeds passive by more
than this factor (5 %, well above the spectral quadrature's error)."""

_BAND_SHARE = 0.01  # bands holding less of the passive end's Wb mean square: not listed
_BOGIES = ("bogie1.acc_z", "bogie2.acc_z")


def random_track_side_effects(
    loop: RealLoop, controllers: Mapping[str, Any]
) -> dict[str, dict[str, Any]]:
    """What each controller does, on the random track, to what its cost does not weigh.

    On the loop's random track and speeds, in the exact sampled loop: the r.m.s. vertical
    acceleration of the bogies (unweighted, the worse bogie) against passive, and the
    third-octave bands (0.5-80 Hz, :func:`rrvctl.ridecost.third_octaves`) in which a car-body
    end's Wb-weighted r.m.s. exceeds passive by more than :data:`SIDE_EFFECT_AMPLIFICATION`
    (a band holding under 1 % of the passive end's Wb mean square at that speed is not
    listed): the band near the crossover where the loop amplifies (the waterbed effect).

    Parameters
    ----------
    loop : RealLoop
    controllers : dict of str to controller
        Controllers the loop's plant takes, by label (stable loops only).

    Returns
    -------
    dict of str to dict
        Per label: ``bogie_rms_m_s2`` (per speed, the worse bogie), ``bogie_change_pct``
        (per speed, against passive's worse bogie; > 0 worse), and ``amplified_bands``: per
        band that amplifies, ``centre_hz``, ``ratio`` (active / passive band r.m.s., the
        largest over the ends and speeds), ``speed_m_per_s`` and ``end`` where it is largest.
        ``passive`` holds the reference's ``bogie_rms_m_s2``.
    """
    from ...digital import closed_loop_matrices
    from ...ridecost import RideCost, SpectralGrid, third_octaves
    from ...tuning.engineering import design_plant

    settings = loop.settings
    plant, passive = design_plant(loop.model, settings, outputs=_BOGIES)
    names = (*COMFORT_ENDS, *_BOGIES)
    grid = SpectralGrid.from_profile(
        settings.profile, settings.speeds, wheel_positions=loop.wheel_positions, dt=plant.dt,
        kinds=("rms", "wb"),
    )  # fmt: skip
    ride = RideCost(grid, names)
    centres, edges = third_octaves(0.5, 80.0)
    ends = slice(0, len(COMFORT_ENDS))
    bogies = slice(len(COMFORT_ENDS), len(names))

    def evaluate(a, b, c, d):
        bogie = np.max(np.sqrt(ride.evaluate(a, b, c, d).mean_square[:, 0, bogies]), axis=1)
        return bogie, ride.band_mean_square(a, b, c, d, edges, "wb")[:, :, ends]

    rows = [passive.output_index(n) for n in names]
    ref_bogie, ref_bands = evaluate(
        passive.a, passive.b[:, :4], passive.c[rows], passive.d[rows][:, :4]
    )
    out: dict[str, dict[str, Any]] = {"passive": {"bogie_rms_m_s2": ref_bogie.tolist()}}
    listed = ref_bands >= _BAND_SHARE * ref_bands.sum(axis=1, keepdims=True)
    for label, controller in controllers.items():
        a, b, c, d = closed_loop_matrices(
            plant, controller, outputs=[plant.output_index(n) for n in names]
        )
        bogie, bands = evaluate(a, b, c, d)
        ratio = np.where(listed, np.sqrt(bands / np.where(listed, ref_bands, 1.0)), 0.0)
        amplified = []
        for j, centre in enumerate(centres):
            s, e = np.unravel_index(np.argmax(ratio[:, j, :]), ratio[:, j, :].shape)
            if ratio[s, j, e] > SIDE_EFFECT_AMPLIFICATION:
                amplified.append(
                    {
                        "centre_hz": float(centre),
                        "ratio": float(ratio[s, j, e]),
                        "speed_m_per_s": float(settings.speeds[s]),
                        "end": COMFORT_ENDS[e],
                    }
                )
        out[label] = {
            "bogie_rms_m_s2": bogie.tolist(),
            "bogie_change_pct": (100.0 * (bogie / ref_bogie - 1.0)).tolist(),
            "amplified_bands": amplified,
        }
    return out


def worst_reduction(report: Mapping[str, Any]) -> float | None:
    """Worst Wb reduction [%] of a :func:`loop_report` over the car-body ends and the speeds
    (None for a loop that is not stable)."""
    red = (report.get("comfort") or {}).get("reduction_pct")
    if not red:
        return None
    return min(min(red[n]) for n in COMFORT_ENDS)


def failed_checks(report: Mapping[str, Any]) -> list[str]:
    """The constraints a :func:`loop_report` violates, in words (empty: it meets them all)."""
    checks = report.get("checks") or {}
    words = {
        "stable": "unstable",
        "stroke_3sigma": "3-sigma stroke",
        "gradient_stroke": "quasi-static stroke",
        "force_peak": "force",
        "bias_stroke": "sensor-bias stroke",
        "bias_force": "sensor-bias force",
    }
    out = []
    for name, ok in checks.items():
        if ok:
            continue
        if name in words:
            out.append(words[name])
        elif "." in name:  # "u1.phase_margin"
            ch, kind = name.split(".", 1)
            out.append(f"{ch} {kind.replace('_', ' ')}")
        else:  # "curve_force", "disk_margin"
            out.append(name.replace("curve_", "vertical-curve ").replace("_", " "))
    return out


LQG_RECOVERY = 1.0e3
"""Loop transfer recovery of the studies' LQG [N] (:func:`rrvctl.baselines.lqg_suspension`)."""


def limited_lqg(loop: RealLoop) -> LimitedLQG:
    """The LQG on the real actuator and sensors with weights that meet the loop's limits.

    Designed on the same vehicle reduced to its modes below 30 Hz (18 states), its sensors
    without their anti-aliasing filters (see the comment below); judged by the
    full sampled loop's :meth:`RealLoop.report` (:func:`rrvctl.baselines.lqg_within_limits`:
    the best worst-end Wb reduction among the weights that keep the 3-sigma and quasi-static
    stroke within the stroke limit, the force peak within the rating and the margins). Its
    weights and noise levels tuned by the engineering design's GA are
    :func:`rrvctl.tuning.lqg.tune_lqg` (``rrvctl tune --structure lqg``).
    """
    # The design model leaves out the sensors' 200 Hz anti-aliasing filters as it leaves out
    # the modes above 30 Hz (the judge runs the loop with both): a Kalman filter that models
    # them trusts the filtered accelerometers for the absolute car-body position and, with
    # the white track model, levels the car body on a vertical curve (0.2 m of quasi-static
    # stroke at 20 m/s): no weight of the grid then meets the limits.
    sensors = dataclasses.replace(loop.plant.sensors, antialias_hz=None)
    design = sampled_plant(loop.model, actuator=loop.plant.actuator, sensors=sensors, f_max=30.0)
    _, force_limit = loop.settings.limits(loop.plant.actuator)
    # the filter knows the sensors' noise of the design's noise budget, and recovers 1 kN at
    # the plant input: with 10 kN the accelerometers' noise reaches the commands at 3 sigma
    # well above the budget (a tenth of the rating) for every weight of the grid
    acc, stroke = loop.settings.sensor_noise
    noise = [max(acc, 1e-3), max(acc, 1e-3), max(stroke, 1e-5), max(stroke, 1e-5)]

    def judge(controller: DiscreteController) -> tuple[dict[str, bool], float]:
        report = loop.report(controller)
        worst = worst_reduction(report)
        return report["checks"], -math.inf if worst is None else worst

    return lqg_within_limits(
        design, judge, force_limit=force_limit, recovery=LQG_RECOVERY, measurement_noise=noise
    )


def real_controllers(
    loop: RealLoop, design: DiscreteController
) -> tuple[dict[str, DiscreteController], LimitedLQG]:
    """The engineering ``design``, complementary skyhook and the limited LQG
    (:data:`REAL_LABELS`), all on the real actuator and sensors; and the LQG's search.

    Skyhook has the gains :data:`SKYHOOK_GAINS`, on the complementary-filtered velocity.
    """
    _, force_limit = loop.settings.limits(loop.plant.actuator)
    lqg = limited_lqg(loop)
    sky = complementary_skyhook(
        *SKYHOOK_GAINS,
        l1=loop.model.params.vehicle.bogie_semi_spacing,
        dt=loop.plant.dt,
        sensors=loop.plant.sensors,
        force_limit=force_limit,
    )
    controllers = dict(zip(REAL_LABELS, (design, sky, lqg.controller), strict=True))
    return controllers, lqg


def tuned_baselines(engineering: StudyResult) -> dict[str, DiscreteController]:
    """The baselines tuned with the PID's effort in an ``engineering_design`` result
    (complementary skyhook and the LQG by the same GA), by label; empty for a result without
    them."""
    return {
        label: DiscreteController.from_dict(
            entry["controller_ss"], force_limit=entry["force_limit_N"], what=label
        )
        for label, entry in (engineering.data.get("tuned_baselines") or {}).items()
    }


def design_controller(engineering: StudyResult, loop: RealLoop) -> DiscreteController:
    """The engineering design of an ``engineering_design`` result, rebuilt on ``loop``."""
    from ...tuning.engineering import engineering_controller

    design = engineering.data["design"]
    gains = {
        ch: PIDGains(*(float(design["channels"][ch][k]) for k in ("kp", "ki", "kd")))
        for ch in ("u1", "u2")
    }
    _, force_limit = loop.settings.limits(loop.plant.actuator)
    sensors = loop.plant.sensors
    if design.get("highpass_hz") is not None:  # the design's complementary-filter corner
        sensors = dataclasses.replace(sensors, highpass_hz=float(design["highpass_hz"]))
    return engineering_controller(
        gains["u1"],
        gains["u2"],
        sensors=sensors,
        l1=loop.plant.l1,
        dt=loop.plant.dt,
        derivative_time_constant=float(design["settings"]["derivative_time_constant_s"]),
        force_limit=force_limit,
    )


def paper_formulation(loop: RealLoop, ga: StudyResult) -> tuple[SampledPlant, PIDSuspension, Any]:
    """The paper's tuned PID in its own formulation, for the sampled-loop analysis.

    Returns ``(plant, controller, settings)``: the vehicle sampled with an ideal force (no
    servo, no delay), the PID on the true absolute displacement, and the loop's settings with
    the real actuator's stroke and force limits (to show how far outside them it lies).
    """
    from ...tuning.problem import lag_actuator

    paper = dataclasses.replace(tuned_controller(ga), actuator_time_constant=None, sample_time=None)
    ideal = sampled_plant(
        loop.model, actuator=lag_actuator(None, loop.plant.dt), f_max=loop.settings.f_max
    )
    limits = dataclasses.replace(
        loop.settings,
        stroke_limit=loop.plant.actuator.stroke_limit,
        force_limit=loop.plant.actuator.force_limit,
    )
    return ideal, paper, limits


def sampled_spectra(
    loop: RealLoop,
    systems: Mapping[str, tuple[SampledPlant, Any]],
    profile: Any,
    speeds: Sequence[float],
    outputs: Sequence[str],
) -> dict[str, list[Any]]:
    """Output PSDs of sampled loops on a random track, one per speed.

    Per label, ``systems[label] = (plant, controller)`` (controller None: the plant open, the
    passive vehicle), a :class:`rrvctl.stochastic.SpectralResponse` per speed with
    ``G_y = |sum_i H_i(z) e^{-j 2 pi f tau_i}|^2 G_eta`` of the exact sampled loop
    (:meth:`rrvctl.ridecost.RideCost.frequency_response`, the wheelbase delays exact) on the
    grid of :meth:`rrvctl.ridecost.SpectralGrid.from_profile`; so every metric of
    :mod:`rrvctl.stochastic` (Wk, Wb, Sperling, N_MV and its percentile, the scatter of a
    record) applies to the loop that runs.
    """
    from ...digital import closed_loop_matrices
    from ...ridecost import RideCost, SpectralGrid
    from ...stochastic import SpectralResponse, temporal_psd

    grid = SpectralGrid.from_profile(
        profile, speeds, wheel_positions=loop.wheel_positions, dt=loop.plant.dt, kinds=("rms",)
    )
    ride = RideCost(grid, outputs)
    out: dict[str, list[Any]] = {}
    for label, (plant, controller) in systems.items():
        rows = [plant.output_index(o) for o in outputs]
        if controller is None:
            a, b, c, d = plant.a, plant.b, plant.c[rows], plant.d[rows]
        else:
            a, b, c, d = closed_loop_matrices(plant, controller, outputs=rows)
        with threadpool_limits(1):
            h = ride.frequency_response(a, b, c, d)
        responses = []
        for k, v in enumerate(grid.speeds):
            mask = grid.speed_index == k
            f = grid.freq_hz[mask]
            g_eta = temporal_psd(profile, f, v)
            hk = h[mask]
            responses.append(
                SpectralResponse(
                    freq_hz=f,
                    input_psd=g_eta,
                    outputs=tuple(outputs),
                    response=hk,
                    psd={o: np.abs(hk[:, j]) ** 2 * g_eta for j, o in enumerate(outputs)},
                    speed=float(v),
                    provenance={
                        "loop": "exact sampled loop (plant ZOH, actuator, delay, controller)",
                        "dt_s": plant.dt,
                    },
                )
            )
        out[label] = responses
    return out
