"""The engineering formulation of the PID tuning: comfort on random track, with constraints.

Beside the paper's formulation (:mod:`rrvctl.tuning.problem`: PID on the absolute car-body
displacement, an ideal force, a displacement cost on one dip), this one tunes a PID that can be
built:

* **Plant**: the exact sampled plant with the preset's actuator (servo bandwidth, one sample of
  computation delay) and the car-body accelerometers and stroke sensors
  (:func:`rrvctl.digital.sampled_plant`).
* **Measured signal**: each channel's PID acts on the complementary-filtered absolute velocity
  (as :func:`rrvctl.sensors.complementary_velocity`: the integrated accelerations above
  ``highpass_hz``, the stroke rate below, Li & Goodall 1999; here with a Butterworth pair
  ``s^2 + sqrt(2) w s + w^2`` instead of the double pole, whose Jordan block would make the
  loop's state matrix defective) of the car-body bounce (``u1``) or pitch (``u2``)::

      u = -(k_p v + k_i integral v + k_d s / (tau_d s + 1) v)

  so ``k_p`` is a skyhook damping [N s/m], ``k_i`` a sky spring on the band-limited absolute
  displacement [N/m] and ``k_d`` an inertance (acceleration feedback) [N s^2/m]; per rad for
  ``u2``. Why the velocity and not a displacement estimate: an integral on any displacement
  signal whose DC part is the stroke becomes a levelling loop that drives the filtered
  displacement to zero, and on a vertical curve that costs ``V^2 / (R omega_c^2)`` of stroke
  (0.13 m at 20 m/s on R = 2000 m): an integral that cannot be used. On the velocity the same
  three gains give damping, a spring and a mass, each with a meaning, and the car body follows
  the track's design geometry (no term has DC gain to the stroke).
* **Cost**: the worst ratio over the design speeds of the EN 12299 Wb-weighted r.m.s.
  acceleration, active over passive, on the design random track
  (:class:`rrvctl.ridecost.RideCost`, no simulation): of the car-body bounce for ``u1``
  (tuned first), of the two car-body ends (``x = +-L/2``, beyond the bogie centres by the
  overhang) for ``u2`` (tuned with ``u1`` in the loop; :data:`CHANNEL_SIGNALS`).
* **Constraints**: 3-sigma secondary stroke and quasi-static stroke on the design geometry
  (:class:`rrvctl.ridecost.DesignGeometry`) within the stroke limit; actuator force
  ``3 sigma + quasi-static`` within the force rating; sampled-loop gain margin >= 6 dB and phase
  margin >= 45 deg per channel (plant ZOH + actuator + delay + discrete controller, the other
  channel closed); the simultaneous disk margin of both channels at the plant input
  (``disk_margin_db``); closed loop asymptotically stable; the vertical curves of
  :class:`rrvctl.alignment.AlignmentCases` in the time domain on the same sampled loop (peak
  stroke, peak force, car-body peak against passive, at every design speed; checked last,
  they cost the most). The complementary-filter corner is a seventh gene of the joint design
  (``highpass_bounds``). With ``carbody_mass_scales`` the
  margin and stability constraints hold on the sampled plant of every scaled car body too
  (mass and pitch inertia scaled together, :func:`rrvctl.parameters.scale_carbody_mass`: a
  change of payload); the comfort cost and the stroke and force constraints stay at the
  preset's mass, the design point (a lighter body rides a little differently, but what can
  make a built loop unsafe is the loss of margin, and the comfort a payload changes is not
  the designer's to choose).
* **Constraint handling**: a penalty method with a constant offset, i.e. Deb's feasibility
  rule (Deb 2000, as MATLAB ``ga``'s ``NonlinearConstraintAlgorithm = "penalty"``) with the
  worst feasible cost bounded: a feasible candidate costs its comfort ratio (< ``INFEASIBLE``),
  an infeasible one ``INFEASIBLE`` plus one per check it never reached plus the sum of its
  normalised violations mapped into [0, 1) (:func:`infeasible_cost`), an unstable one
  ``UNSTABLE`` plus its spectral-radius excess. The margins are checked first (they cost a
  fraction of the ride integration): a stable candidate short of margin is not integrated
  further, and its cost counts its margin violations only. Every infeasible candidate is worse
  than every feasible one; infeasible ones are ranked first by how many of the staged checks
  they pass (a bare miss of a margin must not outrank a candidate that meets every margin and
  fails only the vertical curves, the last check), then by how far they are from feasibility; the GA
  counts both as penalised (``GASettings.penalty = INFEASIBLE``). The augmented Lagrangian of
  MATLAB's default needs a sub-problem solve per multiplier update: for a 20 x 100 run of a
  3-gene problem the penalty rule is the one that fits.
* **Search**: one GA on the seven genes of both channels (the log10 gains and the filter
  corner), then a local refinement of its best on the same penalised cost (MATLAB ``ga``'s
  ``HybridFcn``): restarted Nelder-Mead (:func:`refine`), as a portfolio of members that differ
  in how many evaluations a run makes before it restarts (:func:`refine_portfolio`,
  ``refine_run_lengths``). On this cost (a worst case over speeds and ends, with force
  constraints active at the optimum) a simplex settles on a kink, and which kink depends on
  when it restarts: from the same GA best, runs of 300 and of 600 evaluations ended 2 points
  apart, either one the better depending on the seed. The members run side by side on the
  workers, so the portfolio costs the wall time of one refinement on two cores.
* **Passive damper**: the preset's secondary damper stays in parallel with the actuator (the
  passive reference is the preset's vehicle): a failed actuator leaves the passive suspension,
  and the comparison isolates what the active part adds. ``damper_scale`` < 1 softens it.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import os
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import control as ct
import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from .._validation import non_negative as _non_negative
from .._validation import positive as _positive
from ..alignment import AlignmentCases, AlignmentGrid, AlignmentResponse, alignment_response
from ..controllers import PIDGains
from ..digital import (
    COMMAND_INPUTS,
    PERFORMANCE_OUTPUTS,
    DiscreteController,
    SampledPlant,
    margin_sizes,
    sampled_plant,
    stationary_covariance,
)
from ..exceptions import ParameterError
from ..excitation import RandomProfile
from ..parameters import ActuatorParameters
from ..ridecost import DesignGeometry, RideCost, SpectralGrid, quasi_static
from ..sensors import MEASUREMENTS, SensorSet, zoh
from ..signals import control_names
from .ga import GASettings
from .result import ChannelResult, _channel_seeds, _check_gain_bounds, finite_json, run_header

_log = logging.getLogger("rrvctl.tuning.tune")

__all__ = [
    "CHANNEL_SIGNALS",
    "CHECK_STAGES",
    "COMFORT_SIGNALS",
    "ENGINEERING_BOUNDS",
    "INFEASIBLE",
    "STRATEGIES",
    "STRUCTURES",
    "UNSTABLE",
    "ControllerBasis",
    "DesignEvaluation",
    "EngineeringProblem",
    "EngineeringResult",
    "EngineeringSettings",
    "JointProblem",
    "Refinement",
    "bound_proximity",
    "confirm_nonlinear",
    "design_plant",
    "engineering_controller",
    "finite_json",
    "infeasible_cost",
    "loop_report",
    "refine",
    "refine_portfolio",
    "scaled_plants",
    "tolerance_key",
    "tolerance_plants",
    "tune_engineering",
]

ENGINEERING_BOUNDS = ((1e1, 1e1, 1e0), (1e9, 1e10, 1e8))
"""Search box of ``(k_p, k_i, k_d)`` [N s/m, N/m, N s^2/m; per rad for u2], searched in log10.
It brackets every gain of the paper's Table 2 (3.3e4-1.3e7 for k_p and k_d, 1.4e7-6.8e7 for
k_i) by more than a decade each way, and the physical ranges of a skyhook damping
(1e4-1e5 N s/m on a 10 t half car body), a sky spring (below the 2.8e5 N/m secondary spring)
and an inertance (below the 1e4 kg car body) by several."""

INFEASIBLE = 10.0
"""Cost offset of a candidate that violates a constraint (feasible costs, comfort ratios, are
far below it)."""

UNSTABLE = 1.0e3
"""Cost offset of a candidate whose sampled closed loop is not asymptotically stable."""

CHECK_STAGES = (
    "margins",
    "stroke and force",
    "tolerance stability",
    "vertical curves",
    "sensor bias and noise",
)
"""The constraint checks in the order :meth:`EngineeringProblem.evaluate` makes them
(cheapest first, the sensor bias last so that a design within its budget ranks exactly as
without it); a candidate that fails one is not checked further."""


def infeasible_cost(excess: float, failed_stage: int) -> float:
    """The cost of a stable candidate that violates a constraint.

    ``INFEASIBLE`` plus one per check it never reached plus its normalised violations mapped
    into ``[0, 1)``: a candidate that passes more of :data:`CHECK_STAGES` ranks better than
    one that fails an earlier check, however small that miss (the checks are staged, so the
    violations of the unreached checks are not known), and among those that fail the same
    check the one nearer feasibility ranks better.

    Parameters
    ----------
    excess : float
        Sum of the positive normalised violations, > 0 [-].
    failed_stage : int
        Index in :data:`CHECK_STAGES` of the first check it fails.

    Returns
    -------
    float
        In ``[INFEASIBLE, INFEASIBLE + len(CHECK_STAGES))`` [-].
    """
    unreached = len(CHECK_STAGES) - 1 - failed_stage
    return INFEASIBLE + unreached + excess / (1.0 + excess)


COMFORT_SIGNALS = ("carbody.acc_front_end", "carbody.acc_rear_end")
"""The accelerations that judge the design: the two car-body ends (``x = +-L/2``,
:attr:`rrvctl.parameters.Vehicle.carbody_half_length`), where bounce and pitch add up and
ride comfort is worst."""

CHANNEL_SIGNALS = {"u1": ("carbody.acc_z",), "u2": COMFORT_SIGNALS}
"""Accelerations whose worst Wb-weighted r.m.s. ratio over the speeds is each channel's cost:
the bounce for ``u1`` (tuned first, with ``u2`` off, as the paper), the two car-body ends for
``u2`` (tuned with the tuned ``u1`` in the loop), so the final cost is the design's worst
end at its worst speed."""

REPORTED_SIGNALS = (
    "carbody.acc_z",
    "carbody.acc_pitch",
    "carbody.acc_front",
    "carbody.acc_rear",
    *COMFORT_SIGNALS,
)
"""Wb r.m.s. reported per speed: bounce, pitch, the car body above each bogie and its ends."""
STROKES = ("secondary1.stroke", "secondary2.stroke")
FORCES = ("actuator.front", "actuator.rear")
_OUTPUTS = (*PERFORMANCE_OUTPUTS[:8], *COMFORT_SIGNALS)  # accelerations, strokes, forces
CARBODY_PEAK_SIGNALS = ("carbody.acc_z", *COMFORT_SIGNALS)
"""The car-body accelerations whose peaks on the vertical curves are held near the passive
vehicle's: the bounce and the two ends."""
_ALIGNMENT_OUTPUTS = (*STROKES, *FORCES, *CARBODY_PEAK_SIGNALS)
HIGHPASS_BOUNDS = (0.05, 2.0)
"""Search range of the complementary-filter corner [Hz] (a gene of the joint design, log10):
from well below the car-body modes (a corner near 1 Hz would filter the skyhook's own band
out of the integrated acceleration) to a corner that forgets a curve's velocity within a
second."""
TOLERANCE_STABILITY_CHECKS = 4
"""Tolerance points whose closed-loop stability the GA's cost checks: those nearest to their
margin requirements (the points with least margin are the ones a loop loses first); the loop
report checks every point, so a design unstable at another is reported infeasible."""

STRATEGIES = ("joint", "sequential")
"""How both channels are tuned (:class:`EngineeringSettings` ``strategy``)."""
STRUCTURES = ("pid", "skyhook", "lqg")
"""The law the design searches (:class:`EngineeringSettings` ``structure``): the PID of each
channel (all three gains), ``k_p`` alone (complementary skyhook: ``k_i = k_d = 0``), or the
LQG's weights and noise levels (:mod:`rrvctl.tuning.lqg`)."""
_MARGIN_GRID = 500  # log-spaced points of the fast margin estimate, 0.02 Hz to Nyquist


DESIGN_WAVELENGTH_MIN = 0.5
"""Shortest wavelength of the design track spectrum [m]: the FRA formula (Hamid & Yang 1981)
is fitted over 1.524-304.8 m, which at 5 m/s ends at 3.3 Hz, below the car body's bending and
the band where a feedback loop amplifies (the waterbed above its bandwidth, Wb weighs up to
80 Hz). Continued to 0.5 m (10 Hz at 5 m/s, 40 Hz at 20 m/s) with the same formula's
``Omega^-4`` tail, the cost sees the loop's amplification at every design speed; the
extension is an extrapolation of the fit, not a measurement (a profile of your own, with its
own band, is used as given)."""
DESIGN_WB_Q_SET = "en12299"
"""The Wb parameter set of the comfort cost (:data:`rrvctl.comfort.WB_Q_SETS`): EN 12299's
Q4 = 0.63, Q5 = Q6 = 0.8, named in every report."""


def _default_profile() -> RandomProfile:
    return RandomProfile.fra(4, seed=0, wavelength_min=DESIGN_WAVELENGTH_MIN)


@dataclass(frozen=True)
class EngineeringSettings:
    """What the engineering formulation designs for.

    Parameters
    ----------
    speeds : tuple of float
        Design speeds [m/s] (default 5-20 m/s, 18-72 km/h, the rail speeds of a road-rail
        vehicle; the paper's 7.5 m/s inside).
    profile : RandomProfile
        Design random track (default FRA class 4 down to a 0.5 m wavelength,
        :data:`DESIGN_WAVELENGTH_MIN`; only its PSD is used).
    geometry : DesignGeometry
        Vertical curve, gradient and level change of the quasi-static check.
    actuator : ActuatorParameters, optional
        Default: the preset's ``[actuator]``.
    stroke_limit, force_limit : float, optional
        [m], [N]; default the actuator's.
    sensors : SensorSet
        Accelerometer integration / complementary-filter corner, noise and the analogue
        anti-aliasing filters (200 Hz second-order Butterworth by default), all part of the
        sampled plant the design is judged on.
    gain_margin_db, phase_margin_deg : float
        Required sampled-loop margins per channel [dB, deg] (6 dB, 45 deg).
    derivative_time_constant : float
        ``tau_d`` of the inertance term [s] (5 ms: 32 Hz, above the 10 Hz actuator).
    damper_scale : float
        Factor on the preset's secondary damping in the active vehicle, in (0, 1] (1: the
        passive damper stays as it is).
    lower, upper : tuple of float
        Search box of ``(k_p, k_i, k_d)`` (:data:`ENGINEERING_BOUNDS`).
    f_max : float
        Modes kept in the sampled plant [Hz].
    ga : GASettings
        60 x 25 on the seven genes (the paper's 20 x 100 is per channel), MATLAB's
        adaptive-feasible mutation, penalty :data:`INFEASIBLE`. Chosen by measurement over
        seeds 0-9 at the same 1 500 evaluations: 60 x 25 ends every seed within 40.1-42.4 %
        at the worst end (40.8-42.4 % with the refinement portfolio), 30 x 50 within
        33.4-42.3 % (a wider first generation finds the
        basin; the refinement does the rest).
    crossover_fractions : dict
        Per channel (the paper's 0.8 / 0.4) and for the joint run, ``"joint"`` (0.8).
    margin_guard_db, margin_guard_deg : float
        The GA requires this much more than the margins above (its fast margin estimate is
        within a fraction of it of the exact :func:`rrvctl.digital.sampled_margins`, which
        checks the result).
    carbody_mass_scales : tuple of float
        Factors on the car-body mass (and pitch inertia, scaled alike:
        :func:`rrvctl.parameters.scale_carbody_mass`), each in [0.5, 2.0], at which the
        sampled loop must also meet ``gain_margin_db``, ``phase_margin_deg`` and be
        asymptotically stable: the payload range the controller must be safe over. The
        preset's mass (1.0) is always checked, whether listed or not; the comfort cost and the
        stroke and force constraints are judged at it only (the design point). Default
        ``(1.0,)``: the preset's mass only. Stored sorted, without repeats.
    tolerance_mass_scales, tolerance_servo_scales : tuple of float
        The tolerance set: car-body mass factors (default 0.8, 1.0, 1.2: a payload range,
        :func:`rrvctl.parameters.scale_carbody_mass`) and servo-bandwidth factors (default 0.7,
        1.0, 1.3: a servo 30 % slower or faster than designed for).
    tolerance_extra_delays : tuple of int
        Extra samples of computation delay (default 0 and 1).
    tolerance_gain_margin_db, tolerance_phase_margin_deg : float
        Margins required per channel at every point of the tolerance grid but the nominal
        (:attr:`tolerance_points`, its corners included), with stability [dB, deg] (4 dB,
        30 deg; the nominal loop keeps ``gain_margin_db`` / ``phase_margin_deg``). Empty
        factors other than 1.0 and delays other than 0 switch the set off.
    strategy : {"joint", "sequential"}
        ``"joint"`` (default): one GA on the six log10 gains of both channels, costed by the
        worst car-body end at the worst speed (:data:`CHANNEL_SIGNALS` ``"u2"``), with
        ``crossover_fractions["joint"]`` (default MATLAB's 0.8). ``"sequential"``: ``u1``
        on the bounce then ``u2`` on the ends with ``u1`` held, as the paper's order; each
        channel's GA may take the whole force rating, and the second then finds the budget
        spent (kept to measure the difference, module Notes).
    structure : {"pid", "skyhook"}
        ``"pid"`` (default): each channel's ``k_p, k_i, k_d``. ``"skyhook"``: ``k_p`` alone
        (``k_i = k_d = 0``: skyhook damping on the complementary-filtered velocity, Li &
        Goodall 1999), searched by the same GA and refinement on the same cost, constraints
        and budget: the baseline tuned with the same effort (joint strategy only).
    refine_evaluations : int
        Most cost evaluations of the local refinement of the GA's best, all six gains
        together (:func:`refine`, Nelder-Mead in log10-gain space inside the box, on the
        same penalised cost: MATLAB ``ga``'s ``HybridFcn``); 0 keeps the GA's best as it is.
    refine_run_lengths : tuple of int
        The refinement as a portfolio: per member, the most evaluations of one Nelder-Mead run
        before it restarts (``run_evaluations`` of :func:`refine`), each member from the GA's
        best with ``refine_evaluations`` of its own; the members run side by side on the
        workers (two on two cores cost the wall time of one) and the best is the design.
        Default ``(300, 600)``: on the cost's kinks (a worst case over speeds and ends, active
        force constraints) where a restarted simplex settles depends on when it restarts, and
        the better of the two is kept (the module's **Search**).
    ga_runs : int
        ``"joint"``: independent GA runs (the first with the run's seed, the others with seeds
        drawn from it), each refined; the best is the design (default 1: one run and its
        refinement portfolio reach the same design within 2 points from every seed of 0-9;
        each further run adds a GA and a refinement's time).
    alignment : AlignmentCases or None
        The deterministic track-geometry cases run on the sampled linear loop at every design
        speed (:mod:`rrvctl.alignment`: the entry into and exit from a vertical curve of the
        smallest radius the speed allows, ``R = V^2 / a_v``, a change of gradient, a hump);
        None: not checked. On them the peak stroke must stay within
        ``alignment_stroke_fraction`` of the stroke limit, the peak force within the rating (no
        saturation), and each car-body peak acceleration (:data:`CARBODY_PEAK_SIGNALS`)
        within ``alignment_carbody_ratio`` times the passive vehicle's in the same case.
    alignment_stroke_fraction : float
        In (0, 1] (0.8: a fifth of the stroke kept to the bump stops).
    alignment_force_fraction : float
        In (0, 1]: the linear loop's peak force within this fraction of the rating (0.95: a
        design at the rating on the linear loop touches it on the nonlinear model, whose
        Hertz contact and track add a few newtons).
    alignment_carbody_ratio : float
        >= 1 (1.1: not more than 10 % worse than passive).
    highpass_bounds : (float, float) or None
        Range of the complementary-filter corner [Hz], a seventh gene of the ``"joint"``
        design (log10; :data:`HIGHPASS_BOUNDS`); None keeps ``sensors.highpass_hz``.
    disk_margin_db : float or None
        Required simultaneous disk margin of the two-channel loop at the plant input, nominal
        point [dB] (:func:`rrvctl.digital.sampled_disk_margin`; 4 dB, which is 25.5 deg: both
        commands may change at once by a factor in [0.63, 1.58] and a phase of +-25 deg, the
        loop-at-a-time 6 dB / 45 deg shrunk as two loops at once must be, and the tolerance
        set's 4 dB kept for the simultaneous perturbation); None: reported, not required.
    accelerometer_bias : float
        Constant bias of each accelerometer, either sign, of the sensor-bias budget [m/s^2]
        (default 5 mg = 0.049 m/s^2: the zero-g offset over temperature of an industrial MEMS
        accelerometer); 0 or ``bias_fraction`` None: not checked.
    sensor_noise : pair of float
        Rms per sample of each accelerometer's [m/s^2] and each stroke sensor's [m] white noise
        at the converter (default 0.01 m/s^2, about 1 mg: a noise density of 45 ug/sqrt(Hz)
        over the 500 Hz band of 1 kHz sampling, an industrial MEMS accelerometer's; 0.05 mm,
        a stroke transducer's resolution), for the noise budget.
    noise_fraction : float or None
        In (0, 1]: the three-sigma command of each channel that ``sensor_noise`` alone causes
        (:func:`rrvctl.digital.measurement_noise_rms`) within this fraction of the force
        rating (0.1: a command that the noise keeps in the servo's saturation, or that wears
        the valve, is not a design); None: reported, not required.
    bias_fraction : float or None
        In (0, 1]: the steady stroke and force the two biases cause at the worst signs
        (:func:`rrvctl.digital.measurement_bias_response`) within this fraction of the stroke
        limit and of the force rating (0.1: a tenth of each left to an offset that never
        decays); None: reported, not required.
    confirm_nonlinear : bool
        Run the final design, when the linear checks pass, over the hump at every design speed
        with the nonlinear simulator (Hertz contact, force saturation, bump stops:
        :func:`confirm_nonlinear`), beside the passive vehicle, and report both models (the
        curve and gradient cases climb beyond the simulator's +-0.5 m bound).
    """

    speeds: tuple[float, ...] = (5.0, 10.0, 15.0, 20.0)
    profile: RandomProfile = field(default_factory=_default_profile)
    geometry: DesignGeometry = field(default_factory=DesignGeometry)
    actuator: ActuatorParameters | None = None
    stroke_limit: float | None = None
    force_limit: float | None = None
    sensors: SensorSet = field(default_factory=SensorSet)
    gain_margin_db: float = 6.0
    phase_margin_deg: float = 45.0
    derivative_time_constant: float = 5e-3
    damper_scale: float = 1.0
    lower: tuple[float, float, float] = ENGINEERING_BOUNDS[0]
    upper: tuple[float, float, float] = ENGINEERING_BOUNDS[1]
    f_max: float = 100.0
    ga: GASettings = field(
        default_factory=lambda: GASettings(
            population_size=60, generations=25, mutation="adaptive_feasible", penalty=INFEASIBLE
        )
    )
    crossover_fractions: dict[str, float] = field(
        default_factory=lambda: {"u1": 0.8, "u2": 0.4, "joint": 0.8}
    )
    margin_guard_db: float = 0.2
    margin_guard_deg: float = 1.0
    carbody_mass_scales: tuple[float, ...] = (1.0,)
    strategy: str = "joint"
    structure: str = "pid"
    refine_evaluations: int = 1500
    refine_run_lengths: tuple[int, ...] = (300, 600)
    ga_runs: int = 1
    tolerance_mass_scales: tuple[float, ...] = (0.8, 1.0, 1.2)
    tolerance_servo_scales: tuple[float, ...] = (0.7, 1.0, 1.3)
    tolerance_extra_delays: tuple[int, ...] = (0, 1)
    tolerance_gain_margin_db: float = 4.0
    tolerance_phase_margin_deg: float = 30.0
    alignment: AlignmentCases | None = field(default_factory=AlignmentCases)
    alignment_stroke_fraction: float = 0.8
    alignment_force_fraction: float = 0.95
    alignment_carbody_ratio: float = 1.1
    highpass_bounds: tuple[float, float] | None = HIGHPASS_BOUNDS
    confirm_nonlinear: bool = True
    disk_margin_db: float | None = 4.0
    accelerometer_bias: float = 5.0 * 9.80665e-3
    bias_fraction: float | None = 0.1
    sensor_noise: tuple[float, float] = (0.01, 5e-5)
    noise_fraction: float | None = 0.1

    def __post_init__(self) -> None:
        if self.structure not in STRUCTURES:
            raise ParameterError(
                f"`structure` must be one of {', '.join(STRUCTURES)}; got {self.structure!r}"
            )
        if self.structure != "pid" and self.strategy != "joint":
            raise ParameterError(
                f"`structure` {self.structure!r} needs the joint strategy (both channels in "
                f"one search); got strategy {self.strategy!r}"
            )
        if self.strategy not in STRATEGIES:
            raise ParameterError(
                f"`strategy` must be one of {', '.join(STRATEGIES)}; got {self.strategy!r}"
            )
        if (
            isinstance(self.refine_evaluations, bool)
            or not isinstance(self.refine_evaluations, int | np.integer)
            or self.refine_evaluations < 0
        ):
            raise ParameterError(
                "`refine_evaluations` must be an integer >= 0 (0: no local refinement); got "
                f"{self.refine_evaluations!r}"
            )
        object.__setattr__(self, "refine_evaluations", int(self.refine_evaluations))
        lengths = tuple(self.refine_run_lengths)
        if not lengths or any(
            isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1 for n in lengths
        ):
            raise ParameterError(
                "`refine_run_lengths` must be a non-empty tuple of integers >= 1 (evaluations "
                f"of a Nelder-Mead run before it restarts); got {self.refine_run_lengths!r}"
            )
        object.__setattr__(self, "refine_run_lengths", tuple(int(n) for n in lengths))
        if (
            isinstance(self.ga_runs, bool)
            or not isinstance(self.ga_runs, int | np.integer)
            or self.ga_runs < 1
        ):
            raise ParameterError(
                f"`ga_runs` must be an integer >= 1 (independent joint GA runs); got "
                f"{self.ga_runs!r}"
            )
        object.__setattr__(self, "ga_runs", int(self.ga_runs))
        if self.alignment is not None and not isinstance(self.alignment, AlignmentCases):
            raise ParameterError(
                f"`alignment` must be AlignmentCases or None; got {self.alignment!r}"
            )
        for name in ("alignment_stroke_fraction", "alignment_force_fraction"):
            frac = _positive(name, getattr(self, name), "-")
            if frac > 1.0:
                raise ParameterError(f"`{name}` must be in (0, 1]; got {frac:g}")
        ratio = _positive("alignment_carbody_ratio", self.alignment_carbody_ratio, "-")
        if ratio < 1.0:
            raise ParameterError(f"`alignment_carbody_ratio` must be >= 1; got {ratio:g}")
        if self.disk_margin_db is not None:
            _positive("disk_margin_db", self.disk_margin_db, "dB")
        bias = self.accelerometer_bias
        if isinstance(bias, bool) or not isinstance(bias, int | float | np.integer | np.floating):
            raise ParameterError(f"`accelerometer_bias` must be a number [m/s^2]; got {bias!r}")
        if not (math.isfinite(bias) and bias >= 0.0):
            raise ParameterError(f"`accelerometer_bias` must be >= 0 [m/s^2]; got {bias!r}")
        object.__setattr__(self, "accelerometer_bias", float(bias))
        for name in ("bias_fraction", "noise_fraction"):
            if getattr(self, name) is not None:
                frac = _positive(name, getattr(self, name), "-")
                if frac > 1.0:
                    raise ParameterError(f"`{name}` must be in (0, 1]; got {frac:g}")
                object.__setattr__(self, name, frac)
        noise = tuple(self.sensor_noise)
        if len(noise) != 2:
            raise ParameterError(
                "`sensor_noise` must be two rms levels (accelerometer [m/s^2], stroke sensor "
                f"[m]); got {self.sensor_noise!r}"
            )
        object.__setattr__(
            self,
            "sensor_noise",
            (
                _non_negative("sensor_noise[0]", noise[0], "m/s^2"),
                _non_negative("sensor_noise[1]", noise[1], "m"),
            ),
        )
        if self.highpass_bounds is not None:
            try:
                lo, hi = (float(v) for v in self.highpass_bounds)
            except (TypeError, ValueError):
                lo = hi = math.nan
            top = math.inf if self.sensors.antialias_hz is None else self.sensors.antialias_hz / 10
            if not 0.0 < lo < hi <= top:
                raise ParameterError(
                    "`highpass_bounds` must be (low, high) corners [Hz] with 0 < low < high <= "
                    f"antialias_hz / 10 = {top:g}; got {self.highpass_bounds!r}"
                )
            object.__setattr__(self, "highpass_bounds", (lo, hi))
        for name, low, high, what in (
            ("tolerance_mass_scales", 0.5, 2.0, "factors on the car-body mass"),
            ("tolerance_servo_scales", 0.25, 4.0, "factors on the servo bandwidth"),
        ):
            try:
                values = [float(v) for v in np.atleast_1d(np.asarray(getattr(self, name)))]
            except (TypeError, ValueError):
                values = [math.nan]
            if not values or not all(low <= v <= high for v in values):
                raise ParameterError(
                    f"`{name}` must be {what}, each in [{low:g}, {high:g}]; got "
                    f"{getattr(self, name)!r}"
                )
            object.__setattr__(self, name, tuple(sorted(set(values))))
        delays = list(np.atleast_1d(np.asarray(self.tolerance_extra_delays)))
        if not delays or not all(
            isinstance(v, int | np.integer) and not isinstance(v, bool) and 0 <= v <= 10
            for v in delays
        ):
            raise ParameterError(
                "`tolerance_extra_delays` must be whole samples of extra computation delay, "
                f"each in [0, 10]; got {self.tolerance_extra_delays!r}"
            )
        object.__setattr__(self, "tolerance_extra_delays", tuple(sorted({int(v) for v in delays})))
        _positive("tolerance_gain_margin_db", self.tolerance_gain_margin_db, "dB")
        _positive("tolerance_phase_margin_deg", self.tolerance_phase_margin_deg, "deg")
        speeds = tuple(
            _positive(f"speeds[{i}]", v, "m/s") for i, v in enumerate(np.atleast_1d(self.speeds))
        )
        if not speeds:
            raise ParameterError("`speeds` must hold at least one speed [m/s]; got none")
        object.__setattr__(self, "speeds", speeds)
        if not isinstance(self.profile, RandomProfile):
            raise ParameterError(
                f"`profile` must be a RandomProfile (fra or german); got {self.profile!r}"
            )
        for name, unit in (("stroke_limit", "m"), ("force_limit", "N")):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, _positive(name, getattr(self, name), unit))
        _positive("derivative_time_constant", self.derivative_time_constant, "s")
        if not 0.0 < float(self.damper_scale) <= 1.0:
            raise ParameterError(f"`damper_scale` must be in (0, 1]; got {self.damper_scale!r}")
        _check_gain_bounds(self.lower, self.upper)
        try:
            scales = [float(v) for v in np.atleast_1d(np.asarray(self.carbody_mass_scales))]
        except (TypeError, ValueError):
            raise ParameterError(
                "`carbody_mass_scales` must be factors on the car-body mass in [0.5, 2.0]; got "
                f"{self.carbody_mass_scales!r}"
            ) from None
        if not scales:
            raise ParameterError(
                "`carbody_mass_scales` must hold at least one factor in [0.5, 2.0]; got none"
            )
        for i, v in enumerate(scales):
            if not 0.5 <= v <= 2.0:  # also refuses nan
                raise ParameterError(
                    f"`carbody_mass_scales[{i}]` must be in [0.5, 2.0] (a car body half to "
                    f"twice the preset's mass); got {v!r}"
                )
        object.__setattr__(self, "carbody_mass_scales", tuple(sorted(set(scales))))
        if self.ga.penalty != INFEASIBLE:
            raise ParameterError(
                f"`ga.penalty` must be INFEASIBLE = {INFEASIBLE:g} (every infeasible candidate "
                f"is counted as penalised); got {self.ga.penalty:g}"
            )

    @property
    def tolerance_points(self) -> tuple[tuple[float, float, int], ...]:
        """Every ``(mass factor, servo-bandwidth factor, extra delay samples)`` of the
        tolerance grid but the nominal ``(1, 1, 0)``, at which the sampled loop must be stable
        with ``tolerance_gain_margin_db`` / ``tolerance_phase_margin_deg``."""
        return tuple(
            (m, w, d)
            for m in self.tolerance_mass_scales
            for w in self.tolerance_servo_scales
            for d in self.tolerance_extra_delays
            if (m, w, d) != (1.0, 1.0, 0)
        )

    @property
    def off_nominal_scales(self) -> tuple[float, ...]:
        """The factors of ``carbody_mass_scales`` other than the preset's 1.0."""
        return tuple(v for v in self.carbody_mass_scales if v != 1.0)

    def bounds(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Search-space bounds, log10 of the gains."""
        return np.log10(np.asarray(self.lower, float)), np.log10(np.asarray(self.upper, float))

    def limits(self, actuator: ActuatorParameters) -> tuple[float, float]:
        """``(stroke_limit [m], force_limit [N])`` with the actuator's as defaults."""
        return (
            self.stroke_limit if self.stroke_limit is not None else actuator.stroke_limit,
            self.force_limit if self.force_limit is not None else actuator.force_limit,
        )


def _estimator_matrices(omega_c: float, tau: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Continuous filter of one channel, inputs ``(acc, stroke)``, state ``(x1, x2, q)``.

    ``z_hat = (acc + (sqrt(2) w s + w^2) stroke) / (s^2 + sqrt(2) w s + w^2)``: the
    complementary displacement (``H z_abs + (1 - H) stroke`` with the Butterworth high pass
    ``H = s^2 / (s^2 + sqrt(2) w s + w^2)``), in observable form ``x1 = z_hat``; its rate
    ``v = x1' = c_v x + d_v (acc, stroke)`` is the complementary velocity; ``q`` follows ``v``
    through ``1 / (tau s + 1)`` for the inertance term. Returns ``(A, B, c_v, d_v)``.
    """
    w, r2 = omega_c, math.sqrt(2.0)
    a = np.array([[-r2 * w, 1.0, 0.0], [-(w**2), 0.0, 0.0], [0.0, 0.0, 0.0]])
    b = np.array([[0.0, r2 * w], [1.0, w**2], [0.0, 0.0]])
    cv, dv = a[0].copy(), b[0].copy()
    a[2] = cv / tau  # q' = (v - q) / tau
    a[2, 2] -= 1.0 / tau
    b[2] = dv / tau
    return a, b, cv, dv


@dataclass(frozen=True, eq=False)
class ControllerBasis:
    """The gain-independent part of the engineering controller, sampled once.

    Per channel the filter of :func:`_estimator_matrices` is sampled with a zero-order hold
    on the measurements; the law ``u = -(k_p v + k_i z_hat + k_d (v - q) / tau)`` only sets
    the output rows, which are linear in the gains, so a candidate costs no matrix exponential.

    Parameters
    ----------
    a, b : ndarray
        Sampled filter of both channels, ``(6, 6)`` and ``(6, 4)`` (inputs the four sensors).
    c_terms, d_terms : ndarray, shape (2, 3, 6) and (2, 3, 4)
        Per channel and gain (k_p, k_i, k_d), the output row and feedthrough of a unit gain.
    dt, tau, highpass_hz, l1 : float
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    c_terms: NDArray[np.float64]
    d_terms: NDArray[np.float64]
    dt: float
    tau: float
    highpass_hz: float
    l1: float

    @classmethod
    def make(cls, *, sensors: SensorSet, l1: float, dt: float, tau: float) -> ControllerBasis:
        """Sample the filters of both channels (see the class notes)."""
        omega_c = 2.0 * math.pi * sensors.highpass_hz
        tau = _positive("derivative_time_constant", tau, "s")
        l1 = _positive("l1", l1, "m")
        a1, b1, cv, dv = _estimator_matrices(omega_c, tau)
        mix = np.array([[0.5, 0.5], [0.5 / l1, -0.5 / l1]])  # (front, rear) -> (bounce, pitch)
        sel = np.zeros((4, 4))  # sensors (acc_f, acc_r, stroke_f, stroke_r) -> channel inputs
        sel[0, 0:2], sel[1, 2:4] = mix[0], mix[0]  # bounce (acc, stroke)
        sel[2, 0:2], sel[3, 2:4] = mix[1], mix[1]  # pitch (acc, stroke)
        a = sla.block_diag(a1, a1)
        b = sla.block_diag(b1, b1) @ sel
        ad, bd, _, _ = zoh(a, b, np.zeros((0, 6)), np.zeros((0, 4)), dt)
        e1, eq = np.eye(3)[0], np.eye(3)[2]
        rows = np.array([-cv, -e1, -(cv - eq) / tau])  # per gain, on the channel's state
        feed = np.array([-dv, np.zeros(2), -dv / tau])  # per gain, on (acc, stroke)
        c_terms = np.zeros((2, 3, 6))
        d_terms = np.zeros((2, 3, 4))
        for j in range(2):
            c_terms[j, :, 3 * j : 3 * j + 3] = rows
            d_terms[j] = feed @ sel[2 * j : 2 * j + 2]
        return cls(ad, bd, c_terms, d_terms, float(dt), tau, sensors.highpass_hz, l1)

    def matrices(self, u1: PIDGains, u2: PIDGains) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """``(A, B, C, D)``: the four sensors -> ``(u1, u2)`` [N]."""
        k = np.array([[u1.kp, u1.ki, u1.kd], [u2.kp, u2.ki, u2.kd]])
        c = np.einsum("jg,jgn->jn", k, self.c_terms)
        d = np.einsum("jg,jgm->jm", k, self.d_terms)
        return self.a, self.b, c, d


def engineering_controller(
    u1: PIDGains,
    u2: PIDGains,
    *,
    sensors: SensorSet,
    l1: float,
    dt: float,
    derivative_time_constant: float = 5e-3,
    force_limit: float | None = None,
) -> DiscreteController:
    """The engineering design as a discrete controller from the four sensors to u1, u2.

    Per channel, the complementary velocity ``v`` of the car-body bounce (``u1``) or pitch
    (``u2``) from the accelerometers above the bogies and the stroke sensors, and
    ``u = -(k_p v + k_i integral v + k_d s / (tau_d s + 1) v)`` (:class:`ControllerBasis`),
    the filters sampled with a zero-order hold on the measurements. ``k_i integral v`` is
    ``k_i z_hat``, realised without a free integrator (the filter's zero at s = 0 cancels it),
    so the loop keeps no pole at z = 1.

    Parameters
    ----------
    u1, u2 : PIDGains
        Bounce [N s/m, N/m, N s^2/m] and pitch [N s/rad, N/rad, N s^2/rad] gains.
    sensors : SensorSet
        Its ``highpass_hz`` is the complementary-filter corner.
    l1 : float
        Half bogie spacing [m]: bounce ``(f + r) / 2``, pitch ``(f - r) / (2 l1)``.
    dt : float
        Sample time [s].
    derivative_time_constant : float
        ``tau_d`` [s].
    force_limit : float, optional
        Saturation in the simulator [N].

    Returns
    -------
    DiscreteController
        Inputs ``sensor.acc_front``, ``sensor.acc_rear``, ``sensor.stroke_front``,
        ``sensor.stroke_rear``; outputs ``actuator.u1``, ``actuator.u2``.
    """
    basis = ControllerBasis.make(sensors=sensors, l1=l1, dt=dt, tau=derivative_time_constant)
    ad, bd, cd, dd = basis.matrices(u1, u2)
    system = ct.ss(
        ad,
        bd,
        cd,
        dd,
        dt,
        inputs=control_names(MEASUREMENTS),
        outputs=control_names(COMMAND_INPUTS),
        states=[f"{ch}_{k}" for ch in ("u1", "u2") for k in ("zhat", "zhat_rate", "inertance")],
        name="engineering_pid",
    )
    return DiscreteController(
        system,
        force_limit=force_limit,
        description={
            "design": "engineering",
            "measured": "complementary-filtered absolute velocity (bounce, pitch)",
            "u1": u1.as_dict(),
            "u2": u2.as_dict(),
            "derivative_time_constant_s": basis.tau,
            "highpass_hz": sensors.highpass_hz,
        },
    )


# --------------------------------------------------------------------------------------------
# fast margins for the GA (the exact ones: rrvctl.digital.sampled_margins)


def _fast_margins(resp: NDArray[np.complex128]) -> tuple[float, float]:
    """Sizes of the gain margin [dB] and phase margin [deg] of ``L`` on a grid, crossings
    interpolated.

    The same definitions as :func:`rrvctl.digital.sampled_margins` (the gain margin at the
    -180 deg crossing nearest 0 dB, the phase margin smallest in size over the gain
    crossovers), without the root refinement, as the sizes the requirements are checked on
    (:func:`rrvctl.digital.margin_sizes`). ``resp`` is ``L`` on an increasing grid that
    ends at the Nyquist frequency.
    """
    gm, pm = _fast_margins_rows(np.asarray(resp)[None])
    return float(gm[0]), float(pm[0])


def _fast_margins_rows(resp: NDArray[np.complex128]) -> tuple[NDArray, NDArray]:
    """:func:`_fast_margins` of every row of ``resp``, shape (r, m): ``(gm, pm)``, each (r,).

    All the loops of a candidate at once (the nominal plant's, the tolerance grid's): the
    crossings of every row are found together and each row keeps its smallest size.
    """
    im, mag = resp.imag, np.abs(resp)
    gm = np.full(resp.shape[0], np.inf)
    pm = np.full(resp.shape[0], np.inf)
    # phase crossings (-180 deg: the imaginary part changes sign on the negative real axis)
    row, i = np.nonzero(np.sign(im[:, :-1]) != np.sign(im[:, 1:]))
    t = im[row, i] / (im[row, i] - im[row, i + 1])
    re = resp[row, i].real + t * (resp[row, i + 1].real - resp[row, i].real)
    left = re < 0
    np.minimum.at(gm, row[left], np.abs(-20.0 * np.log10(-re[left])))
    last = resp[:, -1]  # a crossing at the Nyquist frequency itself
    at_nyquist = (last.real < 0) & (np.abs(im[:, -1]) <= 1e-9 * np.maximum(mag[:, -1], 1e-300))
    nyquist_gm = np.abs(-20.0 * np.log10(np.where(at_nyquist, mag[:, -1], 1.0)))
    gm = np.where(at_nyquist, np.minimum(gm, nyquist_gm), gm)
    # gain crossovers (0 dB), the phase interpolated over the unwrapped step
    row, i = np.nonzero(np.sign(mag[:, :-1] - 1.0) != np.sign(mag[:, 1:] - 1.0))
    t = (mag[row, i] - 1.0) / (mag[row, i] - mag[row, i + 1])
    ph0, ph1 = np.angle(resp[row, i], deg=True), np.angle(resp[row, i + 1], deg=True)
    ph1 = ph0 + ((ph1 - ph0 + 180.0) % 360.0 - 180.0)
    ph = ph0 + t * (ph1 - ph0)
    # the sizes the requirements apply to (:func:`rrvctl.digital.margin_sizes`)
    np.minimum.at(pm, row, np.abs(np.remainder(ph, 360.0) - 180.0))
    return gm, pm


def _fast_disk_margin_db(g: NDArray[np.complex128]) -> float:
    """The simultaneous input disk margin [dB] of the loop ``L = -g`` on the margin grid.

    As :func:`rrvctl.digital.sampled_disk_margin` (``alpha = 1 / max mu((S - T) / 2)``, ``mu``
    with D-scaling), on the GA's coarser grid; ``g`` is ``K(z) P(z)``, shape (m, 2, 2).
    """
    from ..digital import _structured_peak

    eye = np.eye(2)[None]
    sens = np.linalg.inv(eye - g)
    mu, _ = _structured_peak(0.5 * (2.0 * sens - eye))  # (S - T) / 2, T = I - S
    alpha = 1.0 / float(np.max(mu))
    return 20.0 * math.log10((2.0 + alpha) / (2.0 - alpha)) if alpha < 2.0 else math.inf


# --------------------------------------------------------------------------------------------
# evaluation of a design


@dataclass(frozen=True, eq=False)
class DesignEvaluation:
    """Everything the formulation computes for one pair of channel gains.

    Attributes
    ----------
    speeds : tuple of float
        [m/s]
    passive_wb, active_wb : dict of str to ndarray
        Wb-weighted r.m.s. per speed of ``carbody.acc_z`` [m/s^2], ``carbody.acc_pitch``
        [rad/s^2], the accelerations above the bogies and at the car-body ends [m/s^2]
        (:data:`REPORTED_SIGNALS`; active: None if unstable).
    ratio : ndarray, shape (n_speeds,)
        Worst ratio of the channel's signals (:data:`CHANNEL_SIGNALS`), active over
        passive, per speed.
    stroke_3sigma, stroke_quasi_static : ndarray, shape (n_speeds,)
        Worst of the two secondary strokes [m].
    force_rms, force_peak : ndarray, shape (n_speeds,)
        Worst of the two actuators [N]; the peak is ``3 sigma`` plus the quasi-static force.
    margins : dict
        Per channel ``(gain_margin_db, phase_margin_deg)`` of the fast estimate.
    spectral_radius : float
    violations : dict of str to float
        Normalised violation of each constraint (> 0 violated); ``<channel>.gain_margin@0.8``
        and ``stability@0.8`` at an off-nominal car-body mass factor.
    cost : float
    scaled_margins : dict of float to dict
        Per off-nominal car-body mass factor, the fast margins as ``margins``.
    scaled_radius : dict of float to float
        Per off-nominal car-body mass factor, the closed loop's spectral radius.
    alignment : AlignmentResponse or None
        Peaks on the vertical curves (None: not reached, the cheaper checks failed first).
    """

    speeds: tuple[float, ...]
    passive_wb: dict[str, NDArray[np.float64]]
    active_wb: dict[str, NDArray[np.float64]] | None
    ratio: NDArray[np.float64] | None
    stroke_3sigma: NDArray[np.float64] | None
    stroke_quasi_static: NDArray[np.float64] | None
    force_rms: NDArray[np.float64] | None
    force_peak: NDArray[np.float64] | None
    margins: dict[str, tuple[float, float]]
    spectral_radius: float
    violations: dict[str, float]
    cost: float
    scaled_margins: dict[float, dict[str, tuple[float, float]]] = field(default_factory=dict)
    scaled_radius: dict[float, float] = field(default_factory=dict)
    alignment: AlignmentResponse | None = None

    @property
    def feasible(self) -> bool:
        """Stable and every constraint met."""
        return self.cost < INFEASIBLE


def _alignment_peaks(
    resp: Any, a: NDArray, b: NDArray, c: NDArray, d: NDArray, grid: AlignmentGrid
) -> AlignmentResponse:
    """Peaks of :data:`_ALIGNMENT_OUTPUTS` on the vertical curves of the system whose ride
    response is ``resp`` (its modal form reused; ``C``, ``D`` rows :data:`_OUTPUTS`)."""
    rows = [_OUTPUTS.index(o) for o in _ALIGNMENT_OUTPUTS]
    modal = resp.modal
    if modal is None:  # the ride used direct solves: a modal form of its own
        lam, vec = np.linalg.eig(a)
        modal = (lam, c @ vec, np.linalg.solve(vec, b[:, :4].astype(complex)))
    lam, r, q = modal
    return alignment_response(
        (lam, r[rows], q), np.asarray(d)[rows], outputs=_ALIGNMENT_OUTPUTS, grid=grid
    )


def _alignment_violations(
    peaks: AlignmentResponse,
    passive: AlignmentResponse,
    settings: EngineeringSettings,
    stroke_limit: float,
    force_limit: float,
) -> dict[str, float]:
    """``curve_stroke``, ``curve_force``, ``curve_carbody``: normalised violations (> 0
    violated) of the vertical-curve constraints, worst case at the worst speed."""
    stroke = max(float(np.max(peaks.peak(n))) for n in STROKES)
    force = max(float(np.max(peaks.peak(n))) for n in FORCES)
    ratio = max(float(np.max(peaks.peak(n) / passive.peak(n))) for n in CARBODY_PEAK_SIGNALS)
    return {
        "curve_stroke": stroke / (settings.alignment_stroke_fraction * stroke_limit) - 1.0,
        "curve_force": force / (settings.alignment_force_fraction * force_limit) - 1.0,
        "curve_carbody": ratio / settings.alignment_carbody_ratio - 1.0,
    }


def _alignment_json(
    peaks: AlignmentResponse, passive: AlignmentResponse, settings: EngineeringSettings
) -> list[dict[str, Any]]:
    """Per speed, per case: peak stroke, force and car-body acceleration, active and passive."""
    out = []
    for j, v in enumerate(peaks.speeds):
        cases = {}
        for i, name in enumerate(peaks.cases):

            def worst(resp: AlignmentResponse, names: Sequence[str]) -> float:
                return max(float(resp.peak(n)[i, j]) for n in names)  # noqa: B023

            cases[name] = {
                "stroke_m": worst(peaks, STROKES),
                "force_n": worst(peaks, FORCES),
                "carbody_acc_m_per_s2": worst(peaks, CARBODY_PEAK_SIGNALS),
                "carbody_ratio": max(
                    float(peaks.peak(n)[i, j] / passive.peak(n)[i, j]) for n in CARBODY_PEAK_SIGNALS
                ),
                "passive_stroke_m": worst(passive, STROKES),
                "passive_carbody_acc_m_per_s2": worst(passive, CARBODY_PEAK_SIGNALS),
            }
        out.append({"speed_m_per_s": v, "radius_m": settings.alignment.radius(v), "cases": cases})
    return out


class EngineeringProblem:
    """Cost of one channel's gains in the engineering formulation; a picklable GA callable.

    Parameters
    ----------
    plant : SampledPlant
        With the design's actuator and sensors (and softened damper if any).
    settings : EngineeringSettings
    wheel_positions : sequence of float
        Leading wheel first [m] (``params.vehicle.wheel_positions``).
    channel : {"u1", "u2"}
    fixed : PIDGains or None
        Gains of the other channel (None: that channel off).
    passive : SampledPlant, optional
        The passive reference (the preset's vehicle); default ``plant`` (same damper).
    scaled : dict of float to SampledPlant, optional
        Per off-nominal car-body mass factor, the active plant of the scaled car body
        (:func:`scaled_plants`), on which the margin and stability constraints are checked too.
    tolerance : dict of str to SampledPlant, optional
        Per point of the tolerance grid (:func:`tolerance_plants`), the active plant, on which
        the tolerance margins and stability are required (checked after every other margin:
        a candidate short of one is not integrated further).
    """

    def __init__(
        self,
        plant: SampledPlant,
        settings: EngineeringSettings,
        *,
        wheel_positions: Sequence[float],
        channel: str = "u1",
        fixed: PIDGains | None = None,
        passive: SampledPlant | None = None,
        scaled: dict[float, SampledPlant] | None = None,
        tolerance: dict[str, SampledPlant] | None = None,
    ) -> None:
        if channel not in ("u1", "u2"):
            raise ParameterError(f"`channel` must be one of u1, u2; got {channel!r}")
        self.plant = plant
        self.settings = settings
        self.channel = channel
        self.fixed = fixed
        self.stroke_limit, self.force_limit = settings.limits(plant.actuator)
        self.wheel_positions = tuple(float(x) for x in wheel_positions)
        grid = SpectralGrid.from_profile(
            settings.profile,
            settings.speeds,
            wheel_positions=self.wheel_positions,
            dt=plant.dt,
            kinds=("rms", "wb"),
        )
        self.ride = RideCost(grid, _OUTPUTS)
        self._rows = [plant.output_index(o) for o in _OUTPUTS]
        ref = passive or plant
        rows = [ref.output_index(o) for o in _OUTPUTS]
        resp = self.ride.evaluate(ref.a, ref.b[:, :4], ref.c[rows], ref.d[rows][:, :4])
        self.passive_wb = {name: resp.rms(name, "wb") for name in REPORTED_SIGNALS}
        omega = np.concatenate(
            [
                np.geomspace(2 * np.pi * 0.02, np.pi / plant.dt * 0.999, _MARGIN_GRID),
                [np.pi / plant.dt],
            ]
        )
        self._z_margin = np.exp(1j * omega * plant.dt)
        # the trapezoid rule on the unit circle, (1 / pi) int_0^pi |H|^2 dtheta: the variance
        # of a response to unit white noise (the grid's first point stands for 0 up to it)
        theta = omega * plant.dt
        weights = np.zeros(theta.size)
        weights[1:] += 0.5 * np.diff(theta)
        weights[:-1] += 0.5 * np.diff(theta)
        weights[0] += theta[0]
        self._noise_weights = weights / np.pi
        acc_noise, stroke_noise = settings.sensor_noise
        self._noise_levels = np.array([acc_noise, acc_noise, stroke_noise, stroke_noise])
        meas = [plant.output_index(name) for name in MEASUREMENTS]
        self._plant_margin = self._command_response(plant)
        self.scaled = dict(sorted((scaled or {}).items()))
        self._scaled_margin = {f: self._command_response(p) for f, p in self.scaled.items()}
        self.tolerance = dict(tolerance or {})
        self._tolerance_margin = {k: self._command_response(p) for k, p in self.tolerance.items()}
        self._tolerance_stack = (
            np.stack(list(self._tolerance_margin.values())) if self.tolerance else None
        )
        self._zero = PIDGains(0.0, 0.0, 0.0)
        self.basis = ControllerBasis.make(
            sensors=plant.sensors, l1=plant.l1, dt=plant.dt, tau=settings.derivative_time_constant
        )
        self._bases = {plant.sensors.highpass_hz: self.basis}
        self._meas = meas
        self._align_rows = [_OUTPUTS.index(o) for o in _ALIGNMENT_OUTPUTS]
        self.alignment_grid = None
        self.passive_alignment = None
        if settings.alignment is not None:
            self.alignment_grid = AlignmentGrid(
                settings.alignment, settings.speeds, wheel_positions=self.wheel_positions,
                dt=plant.dt,
            )  # fmt: skip
            self.passive_alignment = self.alignment_of(
                resp, ref.a, ref.b[:, :4], ref.c[rows], ref.d[rows][:, :4]
            )

    def alignment_of(self, resp: Any, a: NDArray, b: NDArray, c: NDArray, d: NDArray):
        """Peaks of :data:`_ALIGNMENT_OUTPUTS` on the vertical curves (:func:`_alignment_peaks`)."""
        return _alignment_peaks(resp, a, b, c, d, self.alignment_grid)

    def alignment_violations(self, peaks: AlignmentResponse) -> dict[str, float]:
        """Normalised violations of the vertical-curve constraints (> 0 violated)."""
        return _alignment_violations(
            peaks, self.passive_alignment, self.settings, self.stroke_limit, self.force_limit
        )

    def basis_for(self, highpass_hz: float | None) -> ControllerBasis:
        """The controller basis with the complementary-filter corner ``highpass_hz`` [Hz]
        (None: the sensors'), cached."""
        if highpass_hz is None:
            return self.basis
        key = float(highpass_hz)
        if key not in self._bases:
            if len(self._bases) > 64:
                self._bases.clear()
                self._bases[self.plant.sensors.highpass_hz] = self.basis
            self._bases[key] = ControllerBasis.make(
                sensors=dataclasses.replace(self.plant.sensors, highpass_hz=key),
                l1=self.plant.l1, dt=self.plant.dt, tau=self.settings.derivative_time_constant,
            )  # fmt: skip
        return self._bases[key]

    def _command_response(self, plant: SampledPlant) -> NDArray[np.complex128]:
        """``P(z)`` from the commands to the measurements on the margin grid, ``(m, 4, 2)``."""
        meas = [plant.output_index(name) for name in MEASUREMENTS]
        com = plant.input_slice("command")
        eye = np.eye(plant.n_states)
        x = np.linalg.solve(
            self._z_margin[:, None, None] * eye[None] - plant.a[None],
            np.broadcast_to(plant.b[:, com], (self._z_margin.size, plant.n_states, 2)),
        )
        return plant.c[meas][None] @ x + plant.d[meas][:, com][None]

    def gains(self, x: NDArray[np.float64]) -> PIDGains:
        """PID gains of a search point (``10**x``)."""
        return PIDGains(*(float(v) for v in np.power(10.0, np.asarray(x, dtype=float))))

    def pair(self, gains: PIDGains) -> tuple[PIDGains, PIDGains]:
        """``(u1, u2)``: ``gains`` on this channel, the fixed ones (or zero) on the other."""
        other = self.fixed or self._zero
        return (gains, other) if self.channel == "u1" else (other, gains)

    def controller(
        self, u1: PIDGains, u2: PIDGains, highpass_hz: float | None = None
    ) -> DiscreteController:
        """The discrete controller of a pair of gains (and filter corner [Hz])."""
        sensors = self.plant.sensors
        if highpass_hz is not None:
            sensors = dataclasses.replace(sensors, highpass_hz=float(highpass_hz))
        return engineering_controller(
            u1,
            u2,
            sensors=sensors,
            l1=self.plant.l1,
            dt=self.plant.dt,
            derivative_time_constant=self.settings.derivative_time_constant,
            force_limit=self.force_limit,
        )

    def evaluate(
        self, u1: PIDGains, u2: PIDGains, highpass_hz: float | None = None
    ) -> DesignEvaluation:
        """Comfort, stroke, force, margins and the cost of the pair ``(u1, u2)``, with the
        complementary-filter corner ``highpass_hz`` [Hz] (None: the sensors')."""
        ctrl = self.basis_for(highpass_hz).matrices(u1, u2)
        return self.evaluate_controller(*ctrl, on=(_relevant_gains(u1), _relevant_gains(u2)))

    def evaluate_controller(
        self,
        ac: NDArray,
        bc: NDArray,
        cc: NDArray,
        dc: NDArray,
        *,
        on: Sequence[bool] = (True, True),
    ) -> DesignEvaluation:
        """:meth:`evaluate` of any discrete controller on the measurements.

        Parameters
        ----------
        ac, bc, cc, dc : ndarray
            The controller's state space, inputs :data:`rrvctl.sensors.MEASUREMENTS`, outputs
            ``actuator.u1``, ``actuator.u2``, on the plant's sample time.
        on : pair of bool
            Which of ``u1``, ``u2`` the controller drives (the margins of a channel that is
            off are not required).
        """
        s = self.settings
        ctrl = (ac, bc, cc, dc)
        a, b, c, d = self.closed_loop(*ctrl)
        gm_req = s.gain_margin_db + s.margin_guard_db
        pm_req = s.phase_margin_deg + s.margin_guard_deg
        k = self._controller_response(*ctrl)
        margins = self._loop_margins(k, self._plant_margin, on)
        violations: dict[str, float] = {}
        for ch, (gm, pm) in margins.items():
            violations[f"{ch}.gain_margin"] = (gm_req - gm) / gm_req
            violations[f"{ch}.phase_margin"] = (pm_req - pm) / pm_req
        if s.disk_margin_db is not None and len(margins) == 2:
            # both channels perturbed at once: the disk margin at the plant input
            disk_req = s.disk_margin_db + s.margin_guard_db
            disk = _fast_disk_margin_db(k @ self._plant_margin)
            violations["disk_margin"] = (disk_req - disk) / disk_req
        # the same margins on every off-nominal car body, and its closed loop's stability
        scaled_margins: dict[float, dict[str, tuple[float, float]]] = {}
        scaled_radius: dict[float, float] = {}
        for f, response in self._scaled_margin.items():
            scaled_margins[f] = self._loop_margins(k, response, on)
            for ch, (gm, pm) in scaled_margins[f].items():
                violations[f"{ch}.gain_margin@{f:g}"] = (gm_req - gm) / gm_req
                violations[f"{ch}.phase_margin@{f:g}"] = (pm_req - pm) / pm_req
            a_f = self._state_matrix(self.scaled[f], *ctrl)
            scaled_radius[f] = float(np.max(np.abs(np.linalg.eigvals(a_f))))
        worst_scaled = max(scaled_radius.values(), default=0.0)
        closest: list[str] = []  # tolerance points by their smallest margin, nearest first
        if self.tolerance and not any(v > 0.0 for v in violations.values()):
            # the tolerance grid: its margins here (cheap: the plants' responses are stored),
            # the stability of its nearest points once the rest is feasible (below)
            gm_tol = s.tolerance_gain_margin_db + s.margin_guard_db
            pm_tol = s.tolerance_phase_margin_deg + s.margin_guard_deg
            nearest = {}
            stacked = self._stacked_margins(k, self._tolerance_stack, on)
            for key, found in zip(self._tolerance_margin, stacked, strict=True):
                for ch, (gm, pm) in found.items():
                    violations[f"{ch}.gain_margin@{key}"] = (gm_tol - gm) / gm_tol
                    violations[f"{ch}.phase_margin@{key}"] = (pm_tol - pm) / pm_tol
                    worst = max(violations[f"{ch}.gain_margin@{key}"],
                                violations[f"{ch}.phase_margin@{key}"])  # fmt: skip
                    nearest[key] = max(nearest.get(key, -math.inf), worst)
            closest = sorted(nearest, key=nearest.__getitem__, reverse=True)
        short = sum(max(v, 0.0) for v in violations.values())
        resp = None
        if short == 0.0 and worst_scaled < 1.0:
            try:
                resp = self.ride.evaluate(a, b, c, d)
            except ParameterError:  # not asymptotically stable: no stationary response
                pass
        if resp is None:
            radius = float(np.max(np.abs(np.linalg.eigvals(a))))
            worst = max(radius, worst_scaled)
            if worst >= 1.0:
                unstable = {"stability": radius - 1.0}
                unstable.update({f"stability@{f:g}": r - 1.0 for f, r in scaled_radius.items()})
                return DesignEvaluation(
                    s.speeds, self.passive_wb, None, None, None, None, None, None, margins,
                    radius, unstable, UNSTABLE + 1e3 * (worst - 1.0), scaled_margins,
                    scaled_radius,
                )  # fmt: skip
            # stable but short of margin: infeasible, the ride not evaluated
            return DesignEvaluation(
                s.speeds, self.passive_wb, None, None, None, None, None, None, margins, radius,
                violations, infeasible_cost(short, 0), scaled_margins, scaled_radius,
            )  # fmt: skip
        radius = resp.spectral_radius
        qs = quasi_static(
            a, b, c, d, outputs=_OUTPUTS, dt=self.plant.dt, speeds=s.speeds,
            wheel_positions=self.wheel_positions, geometry=s.geometry, check_stability=False,
            modal=resp.modal,
        )  # fmt: skip
        active = {name: resp.rms(name, "wb") for name in REPORTED_SIGNALS}
        ratio = np.max(
            [active[n] / self.passive_wb[n] for n in CHANNEL_SIGNALS[self.channel]], axis=0
        )
        stroke3 = np.max([3.0 * resp.rms(n) for n in STROKES], axis=0)
        stroke_qs = np.max([qs.bound(n) for n in STROKES], axis=0)
        force_rms = np.max([resp.rms(n) for n in FORCES], axis=0)
        force_peak = np.max([3.0 * resp.rms(n) + qs.bound(n) for n in FORCES], axis=0)
        violations.update(
            stroke_3sigma=float(np.max(stroke3)) / self.stroke_limit - 1.0,
            stroke_quasi_static=float(np.max(stroke_qs)) / self.stroke_limit - 1.0,
            force_peak=float(np.max(force_peak)) / self.force_limit - 1.0,
        )
        failed_stage = 1
        if not any(v > 0.0 for v in violations.values()):
            # stability on the tolerance points nearest to their margins (an eigenvalue
            # problem each: the costliest check, made last; the report checks every point)
            failed_stage = 2
            for key in closest[:TOLERANCE_STABILITY_CHECKS]:
                a_t = self._state_matrix(self.tolerance[key], *ctrl)
                violations[f"stability@{key}"] = float(np.max(np.abs(np.linalg.eigvals(a_t)))) - 1.0
        peaks = None
        if self.alignment_grid is not None and not any(v > 0.0 for v in violations.values()):
            # the vertical curves in the time domain: the costliest check, made last
            failed_stage = 3
            peaks = self.alignment_of(resp, a, b, c, d)
            violations.update(self.alignment_violations(peaks))
        bias_on = s.bias_fraction is not None and s.accelerometer_bias > 0.0
        noise_on = s.noise_fraction is not None and any(s.sensor_noise)
        if (bias_on or noise_on) and not any(v > 0.0 for v in violations.values()):
            # the sensors' bias and noise last: a design within its budgets ranks as without
            # the checks
            failed_stage = 4
        if bias_on and failed_stage == 4:
            stroke_b, force_b = self.bias_steady(a, c, ctrl[1], ctrl[3])
            violations.update(
                bias_stroke=stroke_b / (s.bias_fraction * self.stroke_limit) - 1.0,
                bias_force=force_b / (s.bias_fraction * self.force_limit) - 1.0,
            )
        if noise_on and failed_stage == 4:
            budget = s.noise_fraction * self.force_limit
            command = 3.0 * float(np.max(self.noise_command_estimate(k)))
            if command > 0.5 * budget:  # the estimate's screen passed: the exact value
                command = 3.0 * float(np.max(self.noise_command_rms(a, *ctrl)))
            violations["noise_command"] = command / budget - 1.0
        excess = sum(max(v, 0.0) for v in violations.values())
        cost = infeasible_cost(excess, failed_stage) if excess > 0.0 else float(np.max(ratio))
        return DesignEvaluation(
            s.speeds, self.passive_wb, active, ratio, stroke3, stroke_qs, force_rms, force_peak,
            margins, radius, violations, cost, scaled_margins, scaled_radius, peaks,
        )  # fmt: skip

    def noise_command_estimate(self, k: NDArray[np.complex128]) -> NDArray[np.float64]:
        """Rms of the two commands for the settings' sensor noise, estimated on the margin grid.

        ``u = (I - K P)^-1 K n`` integrated over the unit circle by the trapezoid rule on the
        grid (:attr:`_noise_weights`): within 0.1 % of :meth:`noise_command_rms` for a loop
        whose command rolls off, a few per cent above it for one whose command is flat to the
        Nyquist frequency (the grid is log-spaced); the cost uses it as a screen.
        """
        g = k @ self._plant_margin
        u = np.linalg.solve(np.eye(2)[None] - g, k) * self._noise_levels[None, None, :]
        return np.sqrt(np.einsum("m,mij->i", self._noise_weights, np.abs(u) ** 2))

    def noise_command_rms(
        self, a: NDArray, ac: NDArray, bc: NDArray, cc: NDArray, dc: NDArray
    ) -> NDArray[np.float64]:
        """Rms of the two commands for the settings' sensor noise, exact: the loop's stationary
        covariance (:func:`rrvctl.digital.stationary_covariance`; ``a`` of
        :meth:`closed_loop`), as :func:`rrvctl.digital.measurement_noise_rms`."""
        p = self.plant
        cm = p.c[self._meas]
        bu = p.b[:, p.input_slice("command")]
        scale = self._noise_levels[None, :]
        b_n = np.vstack([bu @ (dc * scale), bc * scale])
        c_u = np.hstack([dc @ cm, cc])
        x = stationary_covariance(a, b_n @ b_n.T)
        var = np.einsum("ij,jk,ik->i", c_u, x, c_u) + np.sum((dc * scale) ** 2, axis=1)
        return np.sqrt(np.maximum(var, 0.0))

    def bias_steady(self, a: NDArray, c: NDArray, bc: NDArray, dc: NDArray) -> tuple[float, float]:
        """The steady stroke [m] and force [N] of the worse side for the settings'
        accelerometer bias at the worst signs: :func:`rrvctl.digital.measurement_bias_response`
        on arrays (``a``, ``c`` of :meth:`closed_loop`; the tests hold the two equal)."""
        p = self.plant
        com = p.input_slice("command")
        select = np.zeros((len(self._meas), 2))
        select[[0, 1], [0, 1]] = 1.0  # MEASUREMENTS: the accelerometers first
        b_e = np.vstack([p.b[:, com] @ dc @ select, bc @ select])
        d_e = p.d[self._rows][:, com] @ dc @ select
        gain = c @ np.linalg.solve(np.eye(a.shape[0]) - a, b_e) + d_e
        worst = np.abs(gain).sum(axis=1) * self.settings.accelerometer_bias
        return (
            float(max(worst[_OUTPUTS.index(n)] for n in STROKES)),
            float(max(worst[_OUTPUTS.index(n)] for n in FORCES)),
        )

    def _state_matrix(
        self, p: SampledPlant, ac: NDArray, bc: NDArray, cc: NDArray, dc: NDArray
    ) -> NDArray:
        """The state matrix of the sampled closed loop on the plant ``p`` (as
        :meth:`closed_loop`'s ``A``)."""
        meas = [p.output_index(name) for name in MEASUREMENTS]
        cm, bu = p.c[meas], p.b[:, p.input_slice("command")]
        n = p.n_states
        a = np.empty((n + ac.shape[0],) * 2)
        a[:n, :n] = p.a + bu @ (dc @ cm)
        a[:n, n:] = bu @ cc
        a[n:, :n] = bc @ cm
        a[n:, n:] = ac
        return a

    def closed_loop(
        self, ac: NDArray, bc: NDArray, cc: NDArray, dc: NDArray
    ) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """The sampled closed loop from the irregularities to the performance outputs.

        The formula of :func:`rrvctl.digital.closed_loop_matrices` on arrays (no
        python-control objects: this runs for every candidate); the tests hold the two equal.
        """
        p = self.plant
        cm, dm = p.c[self._meas], p.d[self._meas]
        com = p.input_slice("command")
        dme, bu = dm[:, :4], p.b[:, com]
        if np.any(dc @ dm[:, com]):
            raise ParameterError("algebraic loop: a measurement responds at once to the command")
        n, n_c = p.n_states, ac.shape[0]
        ku_s, ku_e = dc @ cm, dc @ dme  # u = Dc Cm s + Cc xc + Dc Dme eta
        a = np.empty((n + n_c, n + n_c))
        a[:n, :n] = p.a + bu @ ku_s
        a[:n, n:] = bu @ cc
        a[n:, :n] = bc @ cm
        a[n:, n:] = ac
        b = np.vstack([p.b[:, :4] + bu @ ku_e, bc @ dme])
        du = p.d[self._rows][:, com]
        c = np.hstack([p.c[self._rows] + du @ ku_s, du @ cc])
        d = p.d[self._rows][:, :4] + du @ ku_e
        return a, b, c, d

    def fast_margins(
        self, ac: NDArray, bc: NDArray, cc: NDArray, dc: NDArray, *, active: Sequence[PIDGains]
    ) -> dict[str, tuple[float, float]]:
        """Per channel with non-zero gains, ``(gain_margin_db, phase_margin_deg)`` on a grid.

        ``L_j = -(G_jj + G_ji G_ij / (1 - G_ii))`` with ``G = K(z) P(z)`` the controller times
        the plant from the commands to the measurements: the loop broken at command ``j`` with
        the other channel closed, as :func:`rrvctl.digital.loop_transfer`; the plant's response
        is computed once, the controller's (six states) per candidate.
        """
        k = self._controller_response(ac, bc, cc, dc)
        return self._loop_margins(k, self._plant_margin, [_relevant_gains(g) for g in active])

    def _controller_response(
        self, ac: NDArray, bc: NDArray, cc: NDArray, dc: NDArray
    ) -> NDArray[np.complex128]:
        """``K(z)`` from the measurements to the commands on the margin grid, ``(m, 2, 4)``."""
        n = ac.shape[0]
        mats = self._z_margin[:, None, None] * np.eye(n)[None] - ac[None]
        k = cc[None] @ np.linalg.solve(mats, np.broadcast_to(bc, (self._z_margin.size, *bc.shape)))
        return k + dc[None]

    @staticmethod
    def _loop_margins(
        k: NDArray[np.complex128],
        plant_response: NDArray[np.complex128],
        on: Sequence[bool],
    ) -> dict[str, tuple[float, float]]:
        """Per channel that is ``on``, the fast margins of ``K(z) P(z)`` (:meth:`fast_margins`)."""
        return EngineeringProblem._stacked_margins(k, plant_response[None], on)[0]

    @staticmethod
    def _stacked_margins(
        k: NDArray[np.complex128],
        plant_responses: NDArray[np.complex128],
        on: Sequence[bool],
    ) -> list[dict[str, tuple[float, float]]]:
        """:meth:`_loop_margins` on each of a stack of plant responses ``(n, m, 4, 2)``."""
        g = k[None] @ plant_responses  # (n, m, 2, 2): command -> controller output
        channels = [j for j in range(2) if on[j]]
        loops = []
        for j in channels:
            i = 1 - j
            loops.append(-(g[..., j, j] + g[..., j, i] * g[..., i, j] / (1.0 - g[..., i, i])))
        if not channels:
            return [{} for _ in range(plant_responses.shape[0])]
        gm, pm = _fast_margins_rows(np.concatenate(loops))
        n = plant_responses.shape[0]
        return [
            {
                ("u1", "u2")[j]: (float(gm[c * n + p]), float(pm[c * n + p]))
                for c, j in enumerate(channels)
            }
            for p in range(n)
        ]

    def cost_of(self, gains: PIDGains) -> float:
        """The GA's cost of this channel's gains (module Notes)."""
        return self.evaluate(*self.pair(gains)).cost

    def __call__(self, x: NDArray[np.float64]) -> float:
        return self.cost_of(self.gains(x))


class JointProblem:
    """Cost of both channels' gains together, six log10 genes ``(u1 k_p, k_i, k_d, u2 ...)``.

    The worst Wb ratio of the car-body ends at the worst design speed with every constraint of
    :class:`EngineeringProblem` on the two-channel loop; a picklable GA callable. With the
    settings' ``highpass_bounds``, a further gene: log10 of the complementary-filter corner
    [Hz]. With ``structure="skyhook"`` each channel has one gene, ``k_p`` (``k_i = k_d = 0``).

    Parameters
    ----------
    problem : EngineeringProblem
        Of channel ``"u2"`` (its cost signals are the car-body ends), ``fixed`` None.
    """

    def __init__(self, problem: EngineeringProblem) -> None:
        if problem.channel != "u2" or problem.fixed is not None:
            raise ParameterError(
                "`problem` must be the EngineeringProblem of channel 'u2' with no fixed gains "
                f"(its cost is the car-body ends'); got channel {problem.channel!r}"
            )
        self.problem = problem
        self.per_channel = 1 if problem.settings.structure == "skyhook" else 3
        corner = problem.settings.highpass_bounds is not None
        self.n_genes = 2 * self.per_channel + corner

    def gains(self, x: NDArray[np.float64]) -> tuple[PIDGains, PIDGains]:
        """``(u1, u2)`` of a search point."""
        x = np.asarray(x, dtype=float)
        n = self.per_channel
        if n == 1:
            return PIDGains(float(10.0 ** x[0]), 0.0, 0.0), PIDGains(float(10.0 ** x[1]), 0.0, 0.0)
        return self.problem.gains(x[:n]), self.problem.gains(x[n : 2 * n])

    def highpass(self, x: NDArray[np.float64]) -> float | None:
        """The complementary-filter corner of a search point [Hz] (None: not a gene)."""
        if self.n_genes == 2 * self.per_channel:
            return None
        return float(10.0 ** np.asarray(x, dtype=float)[2 * self.per_channel])

    def box(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The search box [log10 gains, log10 Hz]."""
        lower, upper = self.problem.settings.bounds()
        n = self.per_channel
        lo, hi = np.tile(lower[:n], 2), np.tile(upper[:n], 2)
        if self.n_genes > 2 * n:
            f_lo, f_hi = self.problem.settings.highpass_bounds
            lo, hi = np.append(lo, math.log10(f_lo)), np.append(hi, math.log10(f_hi))
        return lo, hi

    def evaluate(self, x: NDArray[np.float64]) -> DesignEvaluation:
        """:meth:`EngineeringProblem.evaluate` of the pair (and corner)."""
        return self.problem.evaluate(*self.gains(x), self.highpass(x))

    def __call__(self, x: NDArray[np.float64]) -> float:
        return self.evaluate(x).cost


@dataclass(frozen=True, eq=False)
class Refinement:
    """Outcome of :func:`refine`.

    Attributes
    ----------
    x : ndarray
        Best point [log10 gains].
    cost : float
        Its cost (never above ``start_cost``).
    start, start_cost
        The point it started from (the GA's best) and its cost.
    n_evaluations : int
        Cost evaluations made.
    n_restarts : int
        Nelder-Mead runs after the first (each from the best so far, a fresh simplex).
    run_evaluations : int
        Most evaluations of one run before a restart.
    members : tuple of Refinement
        Of a portfolio (:func:`refine_portfolio`), every member's outcome, this one's among
        them; empty for a single refinement.
    """

    x: NDArray[np.float64]
    cost: float
    start: NDArray[np.float64]
    start_cost: float
    n_evaluations: int
    n_restarts: int
    run_evaluations: int = 300
    members: tuple[Refinement, ...] = ()

    @property
    def total_evaluations(self) -> int:
        """Cost evaluations of every member of a portfolio (:func:`refine_portfolio`)."""
        return sum(m.n_evaluations for m in self.members) if self.members else self.n_evaluations

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly."""
        out = {
            "method": "nelder-mead (adaptive), log10 gains inside the box, restarted",
            "start_cost": self.start_cost,
            "cost": self.cost,
            "n_evaluations": self.n_evaluations,
            "n_restarts": self.n_restarts,
            "run_evaluations": self.run_evaluations,
        }
        if self.members:
            out["total_evaluations"] = self.total_evaluations
            out["members"] = [
                {
                    "run_evaluations": m.run_evaluations,
                    "cost": m.cost,
                    "n_evaluations": m.n_evaluations,
                    "n_restarts": m.n_restarts,
                }
                for m in self.members
            ]
        return out


def refine(
    cost: Any,
    x0: Sequence[float],
    lower: Sequence[float],
    upper: Sequence[float],
    *,
    max_evaluations: int = 1500,
    step: float = 1.0,
    run_evaluations: int = 300,
    start_cost: float | None = None,
) -> Refinement:
    """Local refinement of a GA's best on the same penalised cost (MATLAB ``ga``'s ``HybridFcn``).

    Nelder-Mead (the adaptive coefficients of Gao & Han 2012, for more than a few dimensions)
    in the search space (log10 gains: a step is a factor), inside the box, from ``x0`` with a
    simplex of ``step`` decades along each axis; each run makes at most ``run_evaluations``
    evaluations and the next restarts from the best point with a fresh simplex (a restart
    undoes a collapsed simplex, Kelley 1999), of the same size after a run that improved the
    cost by more than 1e-4 of it, of half the size otherwise, until the size falls below 0.01
    decade or the evaluations run out. A penalised point costs more than any feasible one
    (Deb's rule), so from a feasible start the refinement stays feasible.

    Parameters
    ----------
    cost : callable
        ``cost(x) -> float``, deterministic.
    x0 : sequence of float
        Start [search units].
    lower, upper : sequence of float
        The box.
    max_evaluations : int
        Most cost evaluations, >= 0.
    step : float
        First simplex size [search units], > 0.
    run_evaluations : int
        Most evaluations of one Nelder-Mead run before a restart.
    start_cost : float, optional
        ``cost(x0)`` if known (saves one evaluation).

    Returns
    -------
    Refinement

    References
    ----------
    Gao, F., Han, L. (2012). Implementing the Nelder-Mead simplex algorithm with adaptive
    parameters. Computational Optimization and Applications 51, 259-277.
    Kelley, C. T. (1999). Detection and remediation of stagnation in the Nelder-Mead algorithm
    using a sufficient decrease condition. SIAM J. Optimization 10(1), 43-55.
    """
    from scipy.optimize import minimize

    lo, up = np.asarray(lower, float), np.asarray(upper, float)
    start = np.clip(np.asarray(x0, dtype=float), lo, up)
    count = [0]
    best = [start.copy(), float(cost(start)) if start_cost is None else float(start_cost)]
    if start_cost is None:
        count[0] += 1
    first = best[1]

    class _Budget(Exception):
        pass

    def counted(x: NDArray[np.float64]) -> float:
        if count[0] >= max_evaluations:
            raise _Budget
        count[0] += 1
        x = np.clip(x, lo, up)
        value = float(cost(x))
        if not math.isfinite(value):
            value = math.inf
        if value < best[1]:
            best[0], best[1] = x.copy(), value
        return value

    restarts, size = -1, float(step)
    while count[0] < max_evaluations and size > 1e-2:
        restarts += 1
        before = best[1]
        x = best[0]
        simplex = [x.copy()]
        for i in range(x.size):
            y = x.copy()
            y[i] = y[i] + size if y[i] + size <= up[i] else y[i] - size
            simplex.append(y)
        try:
            minimize(
                counted, x, method="Nelder-Mead", bounds=list(zip(lo, up, strict=True)),
                options={
                    "initial_simplex": np.array(simplex), "adaptive": True,
                    "xatol": 1e-3, "fatol": 1e-6,
                    "maxfev": min(max_evaluations - count[0], run_evaluations),
                },
            )  # fmt: skip
        except _Budget:
            break
        if before - best[1] <= 1e-4 * max(abs(before), 1e-12):
            size *= 0.5  # no progress at this size: a finer simplex
    return Refinement(
        best[0], best[1], start, first, count[0], max(restarts, 0), int(run_evaluations)
    )


@dataclass(frozen=True, eq=False)
class _RefineFrom:
    """:func:`refine` of ``cost`` from one start, the run length its argument: a picklable
    task for an executor (:func:`refine_portfolio`)."""

    cost: Any
    start: NDArray[np.float64]
    lower: NDArray[np.float64]
    upper: NDArray[np.float64]
    max_evaluations: int
    start_cost: float | None

    def __call__(self, run_evaluations: int) -> Refinement:
        return refine(
            self.cost, self.start, self.lower, self.upper, max_evaluations=self.max_evaluations,
            run_evaluations=run_evaluations, start_cost=self.start_cost,
        )  # fmt: skip


def refine_portfolio(
    cost: Any,
    x0: Sequence[float],
    lower: Sequence[float],
    upper: Sequence[float],
    *,
    run_lengths: Sequence[int] = (300, 600),
    max_evaluations: int = 1500,
    start_cost: float | None = None,
    pool: Any = None,
) -> Refinement:
    """:func:`refine` from ``x0`` once per run length, side by side; the best outcome.

    Each member restarts its Nelder-Mead after ``run_lengths[i]`` evaluations and has
    ``max_evaluations`` of its own. The members are independent and deterministic, so the
    outcome does not depend on where they run; on a tie the first listed wins.

    Parameters
    ----------
    cost, x0, lower, upper, max_evaluations, start_cost
        As :func:`refine`.
    run_lengths : sequence of int
        One member per entry, each >= 1.
    pool : Executor, optional
        Where the members run (:mod:`rrvctl.executors`; default: one after the other here).

    Returns
    -------
    Refinement
        The best member's, with every member in ``members``.
    """
    from ..executors import SerialExecutor

    task = _RefineFrom(
        cost, np.asarray(x0, dtype=float), np.asarray(lower, dtype=float),
        np.asarray(upper, dtype=float), int(max_evaluations), start_cost,
    )  # fmt: skip
    with (pool or SerialExecutor()).bind(task) as (handle, mapper):
        members = list(mapper(handle, [int(n) for n in run_lengths]))
    best = min(members, key=lambda m: m.cost)  # on a tie, the first
    return dataclasses.replace(best, members=tuple(members))


def design_plant(
    model: Any, settings: EngineeringSettings, *, outputs: Sequence[str] = ()
) -> tuple[SampledPlant, SampledPlant]:
    """``(active, passive)`` sampled plants: with the design's actuator, and the preset's.

    The active plant's secondary damping is scaled by ``damper_scale``; the passive one is the
    preset's vehicle (same actuator states, no command). ``outputs``: more outputs of both
    (:func:`rrvctl.digital.sampled_plant`).
    """
    from ..model import build_model

    actuator = settings.actuator or model.params.actuator
    passive = sampled_plant(
        model, actuator=actuator, sensors=settings.sensors, f_max=settings.f_max, outputs=outputs
    )
    if settings.damper_scale == 1.0:
        return passive, passive
    active = sampled_plant(
        build_model(_softened(model.params, settings), track=model.track_kind),
        actuator=actuator,
        sensors=settings.sensors,
        f_max=settings.f_max,
        outputs=outputs,
    )
    return active, passive


def _softened(params: Any, settings: EngineeringSettings) -> Any:
    """``params`` with the secondary damping times ``damper_scale``."""
    secondary = params.vehicle.secondary
    return dataclasses.replace(
        params,
        vehicle=dataclasses.replace(
            params.vehicle,
            secondary=dataclasses.replace(
                secondary, damping=secondary.damping * settings.damper_scale
            ),
        ),
    )


def scaled_plants(model: Any, settings: EngineeringSettings) -> dict[float, SampledPlant]:
    """Per off-nominal factor of ``carbody_mass_scales``, the active sampled plant of that car body.

    The car-body mass and pitch inertia times the factor
    (:func:`rrvctl.parameters.scale_carbody_mass`), the design's actuator, sensors and damper
    as :func:`design_plant`'s active plant. Empty for the default ``(1.0,)``.
    """
    from ..model import build_model
    from ..parameters import scale_carbody_mass

    actuator = settings.actuator or model.params.actuator
    params = model.params if settings.damper_scale == 1.0 else _softened(model.params, settings)
    return {
        f: sampled_plant(
            build_model(scale_carbody_mass(params, f), track=model.track_kind),
            actuator=actuator,
            sensors=settings.sensors,
            f_max=settings.f_max,
        )
        for f in settings.off_nominal_scales
    }


def tolerance_key(mass: float, servo: float, delay: int) -> str:
    """The name of a tolerance point: ``"mass0.8,servo0.7,delay+1"``."""
    return f"mass{mass:g},servo{servo:g},delay+{delay:d}"


def tolerance_plants(model: Any, settings: EngineeringSettings) -> dict[str, SampledPlant]:
    """Per point of :attr:`EngineeringSettings.tolerance_points`, the active sampled plant.

    The car-body mass and pitch inertia times the mass factor, the design's servo with its
    bandwidth times the servo factor and its computation delay plus the extra samples, the
    design's sensors and damper as :func:`design_plant`'s active plant.
    """
    from threadpoolctl import threadpool_limits

    from ..digital import _reduced_rows, _sampled_plant
    from ..model import build_model
    from ..parameters import scale_carbody_mass

    actuator = settings.actuator or model.params.actuator
    params = model.params if settings.damper_scale == 1.0 else _softened(model.params, settings)
    models: dict[float, Any] = {}
    reduced: dict[float, ct.StateSpace] = {}  # one modal reduction per car-body mass
    out = {}
    with threadpool_limits(1):
        for m, w, d in settings.tolerance_points:
            if m not in models:
                models[m] = (
                    model
                    if m == 1.0 and settings.damper_scale == 1.0
                    else build_model(scale_carbody_mass(params, m), track=model.track_kind)
                )
                reduced[m] = _reduced_rows(models[m], settings.f_max)
            act = dataclasses.replace(
                actuator,
                bandwidth_hz=actuator.bandwidth_hz * w,
                computation_delay_samples=actuator.computation_delay_samples + d,
            )
            out[tolerance_key(m, w, d)] = _sampled_plant(
                models[m], act, settings.sensors, act.sample_time, settings.f_max, red=reduced[m]
            )
    return out


# --------------------------------------------------------------------------------------------
# the report of a loop and the engineering GA


def _gains_list(gains: PIDGains) -> list[float]:
    return [gains.kp, gains.ki, gains.kd]


def _channel_ss(controller: DiscreteController, channel: str) -> dict[str, Any]:
    """The part of a two-channel controller that computes ``channel``, as JSON lists.

    The states feeding that output (a block-diagonal controller splits exactly; otherwise the
    whole state is kept).
    """
    a, b, c, d = (np.atleast_2d(np.asarray(m, dtype=float)) for m in controller._bounce_pitch())
    j = ("u1", "u2").index(channel)
    n = a.shape[0] if a.size else 0
    keep = np.ones(n, dtype=bool)
    if n:
        used = np.abs(c[j]) > 0
        # the states reachable backwards from the output row through A
        reach = used.copy()
        for _ in range(n):
            grown = reach | np.any(np.abs(a[reach]) > 0, axis=0)
            if np.array_equal(grown, reach):
                break
            reach = grown
        keep = reach
    idx = np.flatnonzero(keep)
    return {
        "A": a[np.ix_(idx, idx)].tolist(),
        "B": b[idx].tolist(),
        "C": c[[j]][:, idx].tolist(),
        "D": d[[j]].tolist(),
        "dt": controller.dt,
        "inputs": list(controller.measurements),
        "outputs": [f"actuator.{channel}"],
    }


def _bias_budget(
    plant: SampledPlant,
    controller: Any,
    settings: EngineeringSettings,
    stroke_limit: float,
    force_limit: float,
) -> dict[str, Any]:
    """The sensor-bias budget of a stable loop: the steady stroke and force of the worse side
    for ``settings.accelerometer_bias`` on both accelerometers at the worst signs."""
    from ..digital import measurement_bias_response

    gain = measurement_bias_response(plant, controller, (*STROKES, *FORCES))
    worst = np.abs(gain).sum(axis=1) * settings.accelerometer_bias
    stroke, force = float(np.max(worst[: len(STROKES)])), float(np.max(worst[len(STROKES) :]))
    return {
        "accelerometer_bias_m_s2": settings.accelerometer_bias,
        "steady_stroke_m": stroke,
        "steady_force_n": force,
        "stroke_fraction_of_limit": stroke / stroke_limit,
        "force_fraction_of_rating": force / force_limit,
        "budget_fraction": settings.bias_fraction,
        "required": settings.bias_fraction is not None and settings.accelerometer_bias > 0.0,
    }


def _noise_budget(
    plant: SampledPlant, controller: Any, settings: EngineeringSettings, force_limit: float
) -> dict[str, Any]:
    """The sensor-noise budget of a stable loop: the commands, actuator forces and car-body
    ends' rms for ``settings.sensor_noise`` alone (:func:`rrvctl.digital.measurement_noise_rms`)."""
    from ..digital import measurement_noise_rms

    acc, stroke = settings.sensor_noise
    outputs, commands = measurement_noise_rms(
        plant, controller, (*FORCES, *COMFORT_SIGNALS), [acc, acc, stroke, stroke]
    )
    return {
        "accelerometer_noise_m_s2": acc,
        "stroke_noise_m": stroke,
        "command_rms_n": commands.tolist(),
        "command_3sigma_fraction_of_rating": 3.0 * float(np.max(commands)) / force_limit,
        "force_rms_n": outputs[: len(FORCES)].tolist(),
        "carbody_end_rms_m_s2": outputs[len(FORCES) :].tolist(),
        "budget_fraction": settings.noise_fraction,
        "required": settings.noise_fraction is not None and any(settings.sensor_noise),
    }


def loop_report(
    plant: SampledPlant,
    controller: Any,
    *,
    settings: EngineeringSettings,
    wheel_positions: Sequence[float],
    passive: SampledPlant | None = None,
    scaled: dict[float, SampledPlant] | None = None,
    tolerance: dict[str, SampledPlant] | None = None,
) -> dict[str, Any]:
    """Margins, stability, comfort, stroke and force of a digital loop, as in the JSON.

    Computed with the generic path of :mod:`rrvctl.digital` (``closed_loop_matrices``,
    ``sampled_margins``, ``sampled_stability``) and :class:`rrvctl.ridecost.RideCost`, for any
    controller the sampled plant takes.

    Returns
    -------
    dict
        ``margins`` per channel, ``sampled_spectral_radius``, ``sampled_stability``,
        ``comfort`` (``passive`` / ``active`` Wb r.m.s. per speed and ``reduction_pct``),
        ``stroke_3sigma_m``, ``gradient_stroke_m``, ``force_rms_n``, ``force_peak_n`` (per
        speed, the worst side), ``stroke_limit_m``, ``force_limit_n``, ``speeds_m_per_s``,
        ``feasible`` and the ``checks`` that decide it; ``disk_margin`` (a stable loop): the
        simultaneous input disk margin of both channels
        (:func:`rrvctl.digital.sampled_disk_margin`), checked as ``disk_margin`` against the
        settings' ``disk_margin_db``; ``sensor_bias`` (a stable loop): the steady stroke and
        force of ``accelerometer_bias`` (:func:`_bias_budget`), checked as ``bias_stroke`` and
        ``bias_force`` against ``bias_fraction`` of the limits; ``sensor_noise``: the
        commands' rms for ``sensor_noise`` alone (:func:`_noise_budget`), checked as
        ``noise_command`` against ``noise_fraction`` of the rating. With ``alignment``,
        ``vertical_curves``: per speed and
        case the peak stroke, force and car-body acceleration, active and passive, on the
        sampled linear loop, and the checks ``curve_stroke``, ``curve_force``,
        ``curve_carbody``.
        ``gradient_stroke_m`` is None and ``gradient_stroke_unbounded`` True when the loop
        holds an absolute height (``F(0) = -1`` of a stroke,
        :meth:`rrvctl.ridecost.QuasiStatic.holds_level`): the stroke then follows every
        change of track level, unbounded on a gradient.
        With ``scaled`` (per off-nominal car-body mass factor, the plant of
        :func:`scaled_plants`), also ``margins_by_mass_scale`` (``{"0.8": {"u1": {...},
        "u2": {...}}, "1.0": ...}``, the preset's mass included) and
        ``spectral_radius_by_mass_scale``, and the checks ``u1.gain_margin@0.8`` ...
        and ``stable@0.8`` decide ``feasible`` too.
        With ``tolerance`` (per point of the tolerance grid, :func:`tolerance_plants`), also
        ``margins_by_tolerance`` (``{"mass0.8,servo0.7,delay+1": {"u1": {...}, ...}}``),
        ``spectral_radius_by_tolerance``, ``tolerance_worst`` (per channel the smallest
        margins over the grid and where) and the checks ``u1.gain_margin@mass0.8,...``
        (against ``tolerance_gain_margin_db`` / ``tolerance_phase_margin_deg``) and
        ``stable@mass0.8,...``.
    """
    from ..digital import closed_loop_matrices, sampled_margins, sampled_stability

    def margins_of(p: SampledPlant) -> dict[str, Any]:
        try:
            return sampled_margins(p, controller)
        except (ParameterError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
            return {"error": str(err)}

    stroke_limit, force_limit = settings.limits(plant.actuator)
    grid = SpectralGrid.from_profile(
        settings.profile, settings.speeds, wheel_positions=wheel_positions, dt=plant.dt,
        kinds=("rms", "wb"),
    )  # fmt: skip
    ride = RideCost(grid, _OUTPUTS)
    ref = passive or plant
    rows_p = [ref.output_index(o) for o in _OUTPUTS]
    pas = ride.evaluate(ref.a, ref.b[:, :4], ref.c[rows_p], ref.d[rows_p][:, :4])
    passive_wb = {n: pas.rms(n, "wb").tolist() for n in REPORTED_SIGNALS}
    named = {"weighting": "wb", "wb_q_set": DESIGN_WB_Q_SET}  # the weighting the cost uses
    stability = sampled_stability(plant, controller)
    report: dict[str, Any] = {
        "speeds_m_per_s": list(settings.speeds),
        "sampled_spectral_radius": stability["spectral_radius"],
        "sampled_stability": stability,
        "stroke_limit_m": stroke_limit,
        "force_limit_n": force_limit,
        "profile": {k: v for k, v in settings.profile.describe().items() if k != "seed"},
        "geometry": settings.geometry.as_dict(),
    }
    margins = margins_of(plant)
    report["margins"] = margins
    if stability["classification"] == "stable":
        from ..digital import sampled_disk_margin

        try:
            report["disk_margin"] = sampled_disk_margin(plant, controller)
        except (ParameterError, ValueError, ArithmeticError, np.linalg.LinAlgError) as err:
            report["disk_margin"] = {"error": str(err)}
    scaled_checks: dict[str, bool] = {}
    if scaled:
        by_scale = {1.0: margins} | {f: margins_of(p) for f, p in scaled.items()}
        radii = {1.0: stability["spectral_radius"]}
        for f, p in scaled.items():
            verdict = sampled_stability(p, controller)
            radii[f] = verdict["spectral_radius"]
            scaled_checks[f"stable@{f:g}"] = verdict["classification"] == "stable"
            if "error" not in by_scale[f]:
                for ch, m in by_scale[f].items():
                    gm, pm = margin_sizes(m)
                    gm_ok = gm >= settings.gain_margin_db
                    pm_ok = pm >= settings.phase_margin_deg
                    scaled_checks[f"{ch}.gain_margin@{f:g}"] = bool(gm_ok)
                    scaled_checks[f"{ch}.phase_margin@{f:g}"] = bool(pm_ok)
        report["margins_by_mass_scale"] = {str(f): by_scale[f] for f in sorted(by_scale)}
        report["spectral_radius_by_mass_scale"] = {str(f): radii[f] for f in sorted(radii)}
    tol_slack: dict[str, float] = {}
    if tolerance:
        by_point = {key: margins_of(p) for key, p in tolerance.items()}
        radii_t = {}
        worst: dict[str, dict[str, Any]] = {}
        for key, p in tolerance.items():
            verdict = sampled_stability(p, controller)
            radii_t[key] = verdict["spectral_radius"]
            scaled_checks[f"stable@{key}"] = verdict["classification"] == "stable"
            if "error" in by_point[key]:
                continue
            for ch, m in by_point[key].items():
                gm, pm = margin_sizes(m)
                sizes = {"gain_margin_db": gm, "phase_margin_deg": pm}
                for name, req in (
                    ("gain_margin_db", settings.tolerance_gain_margin_db),
                    ("phase_margin_deg", settings.tolerance_phase_margin_deg),
                ):
                    check = f"{ch}.{name.rsplit('_', 1)[0]}@{key}"
                    scaled_checks[check] = bool(sizes[name] >= req)
                    tol_slack[check] = sizes[name] / req - 1.0
                    w = worst.setdefault(ch, {})
                    if name not in w or sizes[name] < abs(w[name]):
                        w[name], w[f"{name.rsplit('_', 1)[0]}_at"] = m[name], key
        report["margins_by_tolerance"] = by_point
        report["spectral_radius_by_tolerance"] = radii_t
        report["tolerance_worst"] = worst
        report["tolerance_set"] = {
            "carbody_mass_scales": list(settings.tolerance_mass_scales),
            "servo_bandwidth_scales": list(settings.tolerance_servo_scales),
            "extra_delay_samples": list(settings.tolerance_extra_delays),
            "gain_margin_db": settings.tolerance_gain_margin_db,
            "phase_margin_deg": settings.tolerance_phase_margin_deg,
        }
    rows = [plant.output_index(o) for o in _OUTPUTS]
    a, b, c, d = closed_loop_matrices(plant, controller, outputs=rows)
    if stability["classification"] != "stable":
        report.update(
            comfort={"passive": passive_wb, "active": None, "reduction_pct": None, **named},
            stroke_3sigma_m=None, gradient_stroke_m=None, gradient_stroke_unbounded=None,
            force_rms_n=None, force_peak_n=None,
            feasible=False, checks={"stable": False}, binding_constraints=["stable"],
            advice=advice({"stable": False}),
        )  # fmt: skip
        return report
    resp = ride.evaluate(a, b, c, d)
    qs = quasi_static(
        a, b, c, d, outputs=_OUTPUTS, dt=plant.dt, speeds=settings.speeds,
        wheel_positions=wheel_positions, geometry=settings.geometry, check_stability=False,
    )  # fmt: skip
    active_wb = {n: resp.rms(n, "wb").tolist() for n in REPORTED_SIGNALS}
    reduction = {
        n: (100.0 * (1.0 - np.asarray(active_wb[n]) / np.asarray(passive_wb[n]))).tolist()
        for n in REPORTED_SIGNALS
    }
    stroke3 = np.max([3.0 * resp.rms(n) for n in STROKES], axis=0)
    stroke_qs = np.max([qs.bound(n) for n in STROKES], axis=0)
    # F(0) = -1: the loop holds an absolute height, the stroke follows every change of level
    holds_level = any(qs.holds_level(n) for n in STROKES)
    force_rms = np.max([resp.rms(n) for n in FORCES], axis=0)
    force_peak = np.max([3.0 * resp.rms(n) + qs.bound(n) for n in FORCES], axis=0)
    checks = {
        "stable": True,
        "stroke_3sigma": bool(np.all(stroke3 <= stroke_limit)),
        "gradient_stroke": not holds_level and bool(np.all(stroke_qs <= stroke_limit)),
        "force_peak": bool(np.all(force_peak <= force_limit)),
    }
    bias = _bias_budget(plant, controller, settings, stroke_limit, force_limit)
    report["sensor_bias"] = bias
    if bias["required"]:
        checks["bias_stroke"] = bias["stroke_fraction_of_limit"] <= settings.bias_fraction
        checks["bias_force"] = bias["force_fraction_of_rating"] <= settings.bias_fraction
    noise = _noise_budget(plant, controller, settings, force_limit)
    report["sensor_noise"] = noise
    if noise["required"]:
        checks["noise_command"] = (
            noise["command_3sigma_fraction_of_rating"] <= settings.noise_fraction
        )
    if "error" not in margins:
        for ch, m in margins.items():
            gm, pm = margin_sizes(m)
            checks[f"{ch}.gain_margin"] = bool(gm >= settings.gain_margin_db)
            checks[f"{ch}.phase_margin"] = bool(pm >= settings.phase_margin_deg)
    disk = report.get("disk_margin") or {}
    disk_ok = settings.disk_margin_db is not None and disk.get("gain_margin_db") is not None
    if disk_ok:
        checks["disk_margin"] = bool(disk["gain_margin_db"] >= settings.disk_margin_db)
    if settings.alignment is not None:
        grid = AlignmentGrid(
            settings.alignment, settings.speeds, wheel_positions=wheel_positions, dt=plant.dt
        )
        peaks = _alignment_peaks(resp, a, b, c, d, grid)
        passive_peaks = _alignment_peaks(
            pas, ref.a, ref.b[:, :4], ref.c[rows_p], ref.d[rows_p][:, :4], grid
        )
        curve = _alignment_violations(peaks, passive_peaks, settings, stroke_limit, force_limit)
        checks.update({k: bool(v <= 0.0) for k, v in curve.items()})
        report["vertical_curves"] = {
            "model": "sampled linear loop",
            "cases": settings.alignment.as_dict(),
            "stroke_fraction_limit": settings.alignment_stroke_fraction,
            "force_fraction_limit": settings.alignment_force_fraction,
            "carbody_ratio_limit": settings.alignment_carbody_ratio,
            "speeds": _alignment_json(peaks, passive_peaks, settings),
            "worst": {
                "stroke_fraction_of_limit": (1.0 + curve["curve_stroke"])
                * settings.alignment_stroke_fraction,
                "force_fraction_of_rating": (1.0 + curve["curve_force"])
                * settings.alignment_force_fraction,
                "carbody_ratio": (1.0 + curve["curve_carbody"]) * settings.alignment_carbody_ratio,
            },
        }
    checks.update(scaled_checks)
    # how much of each limit is left, a fraction of it (< 0: violated)
    slack = {
        "stroke_3sigma": 1.0 - float(np.max(stroke3)) / stroke_limit,
        "gradient_stroke": -math.inf
        if holds_level
        else 1.0 - float(np.max(stroke_qs)) / stroke_limit,
        "force_peak": 1.0 - float(np.max(force_peak)) / force_limit,
    }
    for f, by in (
        {1.0: margins} | {f: by_scale[f] for f in scaled} if scaled else {1.0: margins}
    ).items():
        if "error" in by:
            continue
        at = "" if f == 1.0 else f"@{f:g}"
        for ch, m in by.items():
            gm, pm = margin_sizes(m)
            slack[f"{ch}.gain_margin{at}"] = gm / settings.gain_margin_db - 1.0
            slack[f"{ch}.phase_margin{at}"] = pm / settings.phase_margin_deg - 1.0
    slack.update(tol_slack)
    if bias["required"]:
        slack["bias_stroke"] = 1.0 - bias["stroke_fraction_of_limit"] / settings.bias_fraction
        slack["bias_force"] = 1.0 - bias["force_fraction_of_rating"] / settings.bias_fraction
    if noise["required"]:
        slack["noise_command"] = (
            1.0 - noise["command_3sigma_fraction_of_rating"] / settings.noise_fraction
        )
    if disk_ok:
        slack["disk_margin"] = disk["gain_margin_db"] / settings.disk_margin_db - 1.0
    if settings.alignment is not None:
        slack.update({k: -v for k, v in curve.items()})
    feasible = all(checks.values())
    report.update(
        comfort={"passive": passive_wb, "active": active_wb, "reduction_pct": reduction, **named},
        stroke_3sigma_m=stroke3.tolist(),
        gradient_stroke_m=None if holds_level else stroke_qs.tolist(),
        gradient_stroke_unbounded=holds_level,
        force_rms_n=force_rms.tolist(),
        force_peak_n=force_peak.tolist(),
        feasible=feasible,
        checks=checks,
        constraint_slack=slack,
        binding_constraints=binding_constraints(checks, slack),
        advice=[] if feasible else advice(checks),
    )
    return report


BINDING_SLACK = 0.03
"""A constraint within this fraction of its limit is reported as binding."""

_ADVICE = (
    ("stable", "the sampled loop is not stable: a faster servo (--actuator-bandwidth)"),
    ("bias", "an accelerometer bias drives a steady stroke and force: accelerometers of "
             "smaller bias (--accelerometer-bias) or a larger budget (--bias-fraction)"),
    ("noise", "sensor noise drives the commands: quieter sensors (--sensor-noise) or a "
              "larger budget (--noise-fraction)"),
    ("stroke", "more stroke to the bump stops (--stroke-limit) or lower design speeds (--speeds)"),
    ("force", "a larger actuator force rating (--force-limit) or lower design speeds (--speeds)"),
    ("carbody", "the car body is driven harder than passive on vertical curves: lower design "
                "speeds (--speeds) or a faster servo (--actuator-bandwidth)"),
    ("margin@", "a narrower car-body mass range (--mass-scales) or a faster servo "
                "(--actuator-bandwidth)"),
    ("margin", "a faster servo (--actuator-bandwidth) or a larger GA (--population, "
               "--generations)"),
)  # fmt: skip


def binding_constraints(checks: dict[str, bool], slack: dict[str, float]) -> list[str]:
    """The failed checks, then the met ones within :data:`BINDING_SLACK` of their limit."""
    failed = [name for name, ok in checks.items() if not ok]
    close = sorted(
        (name for name, v in slack.items() if 0.0 <= v < BINDING_SLACK and name not in failed),
        key=lambda name: slack[name],
    )
    return failed + close


def advice(checks: dict[str, bool]) -> list[str]:
    """What to change for each kind of failed check (:data:`_ADVICE`), once each."""
    out: list[str] = []
    for name, ok in checks.items():
        if ok:
            continue
        for key, text in _ADVICE:
            if key in name:
                line = f"{name}: {text}"
                if text not in " ".join(out):
                    out.append(line)
                break
    return out


def confirm_nonlinear(
    model: Any, controller: DiscreteController, settings: EngineeringSettings, *, workers: int = 1
) -> dict[str, Any]:
    """The hump of :class:`rrvctl.alignment.AlignmentCases` at every design speed, simulated
    with the nonlinear model: the design (behind the preset's actuator: saturation, bump
    stops) and the passive vehicle.

    ``workers`` threads run the simulations side by side (the compiled time-step kernel
    releases the GIL); the result does not depend on it.

    Returns
    -------
    dict
        ``model``, ``case`` and, per speed, ``stroke_m``, ``force_n``, ``saturated`` (the
        force reached the rating), ``carbody_acc_m_per_s2`` / ``passive_carbody_acc_m_per_s2``
        (worst of :data:`CARBODY_PEAK_SIGNALS`), ``carbody_ratio`` (worst per signal) and
        ``passive_stroke_m``.
    """
    from ..simulate import simulate

    cases = settings.alignment or AlignmentCases()
    stroke_limit, force_limit = settings.limits(settings.actuator or model.params.actuator)
    wheels = model.params.vehicle.wheel_positions

    def job(v: float, active: bool):
        hump = cases.profiles(v)["hump"]
        span = float(hump.breaks()[0][-1]) + wheels[0] - wheels[-1]
        run = {"speed": v, "duration": span / v + cases.settle, "contact": "nonlinear"}
        return simulate(model, hump, controller=controller if active else None, **run)

    jobs = [(v, active) for v in settings.speeds for active in (True, False)]
    if workers > 1:
        with ThreadPoolExecutor(max_workers=workers) as pool:
            runs = list(pool.map(lambda j: job(*j), jobs))
    else:
        runs = [job(*j) for j in jobs]
    rows = []
    for k, v in enumerate(settings.speeds):
        act, pas = runs[2 * k], runs[2 * k + 1]
        force = max(act.peak[n] for n in FORCES)
        rows.append(
            {
                "speed_m_per_s": v,
                "radius_m": cases.radius(v),
                "stroke_m": max(act.peak[n] for n in STROKES),
                "stroke_fraction_of_limit": max(act.peak[n] for n in STROKES) / stroke_limit,
                "force_n": force,
                "saturated": bool(force >= force_limit * (1.0 - 1e-6)),
                "carbody_acc_m_per_s2": max(act.peak[n] for n in CARBODY_PEAK_SIGNALS),
                "passive_carbody_acc_m_per_s2": max(pas.peak[n] for n in CARBODY_PEAK_SIGNALS),
                "carbody_ratio": max(act.peak[n] / pas.peak[n] for n in CARBODY_PEAK_SIGNALS),
                "passive_stroke_m": max(pas.peak[n] for n in STROKES),
            }
        )
    return {
        "model": "nonlinear simulator (Hertz contact, force saturation, bump stops)",
        "case": "hump",
        "speeds": rows,
    }


def _relevant_gains(gains: PIDGains) -> bool:
    return any((gains.kp, gains.ki, gains.kd))


@dataclass(frozen=True, eq=False)
class EngineeringResult:
    """Everything :func:`tune_engineering` found.

    Attributes
    ----------
    channels : dict of str to ChannelResult
    controller : DiscreteController
        The tuned design (sensors -> u1, u2).
    report : dict
        :func:`loop_report` of the design.
    bound_proximity : dict
        Per channel and gain, the distance to the lower and upper bounds [decades].
    settings : EngineeringSettings
    seed : int
    preset : str
    track_preset : str or None
        Name of the track preset of the parameters (None for a set built in code).
    parameters_sha256 : str
    refinement : Refinement or None
        The local refinement of the best GA run's best (None: none ran).
    runs : list of dict
        Per joint GA run: its ``seed``, ``ga_cost`` and ``cost`` after the refinement.
    """

    channels: dict[str, Any]
    controller: DiscreteController
    report: dict[str, Any]
    bound_proximity: dict[str, dict[str, dict[str, float]]]
    settings: EngineeringSettings
    seed: int
    preset: str
    parameters_sha256: str = ""
    refinement: Refinement | None = None
    runs: list[dict[str, Any]] = field(default_factory=list)
    track_preset: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """The JSON of ``rrvctl tune --formulation engineering`` (keys are an interface).

        Non-finite numbers are null (an infinite margin: no crossover)."""
        s = self.settings
        channels = {}
        for name, result in self.channels.items():
            entry = result.as_dict()
            entry["controller_ss"] = _channel_ss(self.controller, name)
            entry["bound_distance_decades"] = self.bound_proximity[name]
            channels[name] = entry
        return finite_json(
            {
                **run_header("engineering", self),
                "measured": "complementary-filtered absolute velocity, bounce (u1) and pitch (u2)",
                "highpass_hz": self.controller.description.get("highpass_hz"),
                "gain_units": {
                    "u1": {"kp": "N s/m", "ki": "N/m", "kd": "N s^2/m"},
                    "u2": {"kp": "N s/rad", "ki": "N/rad", "kd": "N s^2/rad"},
                },
                "bounds": {"lower": list(s.lower), "upper": list(s.upper), "log_space": True},
                "channels": channels,
                "penalised": {name: r.ga.n_penalised for name, r in self.channels.items()},
                "strategy": s.strategy
                if set(self.channels) == {"u1", "u2"}
                else f"channel {next(iter(self.channels))} only",
                **design_json(self),
            }
        )


def design_json(result: Any) -> dict[str, Any]:
    """The keys every engineering design's JSON ends with, whatever its structure: the
    controller's state space, its loop report (margins per channel) and how the search went
    (``result`` has ``controller``, ``report``, ``refinement``, ``runs`` and ``settings``)."""
    margins = result.report["margins"]
    return {
        "controller_ss": result.controller.as_dict(),
        "margins": {ch: margins.get(ch) for ch in ("u1", "u2")}
        if "error" not in margins
        else margins,
        "refinement": None if result.refinement is None else result.refinement.as_dict(),
        "ga_runs": list(result.runs),
        **{k: v for k, v in result.report.items() if k != "margins"},
        "settings": settings_json(result.settings),
    }


def settings_json(s: EngineeringSettings) -> dict[str, Any]:
    """The ``settings`` of an engineering design's JSON (keys are an interface)."""
    return {
        "speeds_m_per_s": list(s.speeds),
        "gain_margin_db": s.gain_margin_db,
        "phase_margin_deg": s.phase_margin_deg,
        "derivative_time_constant_s": s.derivative_time_constant,
        "damper_scale": s.damper_scale,
        "carbody_mass_scales": list(s.carbody_mass_scales),
        "tolerance_mass_scales": list(s.tolerance_mass_scales),
        "tolerance_servo_scales": list(s.tolerance_servo_scales),
        "tolerance_extra_delays": list(s.tolerance_extra_delays),
        "tolerance_gain_margin_db": s.tolerance_gain_margin_db,
        "tolerance_phase_margin_deg": s.tolerance_phase_margin_deg,
        "disk_margin_db": s.disk_margin_db,
        "highpass_hz": s.sensors.highpass_hz,
        "highpass_bounds_hz": None if s.highpass_bounds is None else list(s.highpass_bounds),
        "antialias_hz": s.sensors.antialias_hz,
        "actuator": dataclasses.asdict(s.actuator) if s.actuator else None,
        "population_size": s.ga.population_size,
        "generations": s.ga.generations,
        "crossover_fractions": dict(s.crossover_fractions),
        "refine_evaluations": s.refine_evaluations,
        "refine_run_lengths": list(s.refine_run_lengths),
        "ga_runs": s.ga_runs,
        "structure": s.structure,
        "mutation": s.ga.mutation,
        "constraint_handling": "penalty (Deb's feasibility rule, offset "
        f"{INFEASIBLE:g} + checks not reached + normalised violations in [0, 1); "
        f"unstable {UNSTABLE:g})",
    }


def _run_seed(seed: int, k: int) -> int:
    """The seed of joint GA run ``k`` (run 0 keeps the channel seed)."""
    if k == 0:
        return int(seed)
    return int(np.random.SeedSequence([int(seed), k]).generate_state(1)[0])


def bound_proximity(
    gains: PIDGains,
    lower: Sequence[float],
    upper: Sequence[float],
    *,
    searched: Sequence[str] = ("kp", "ki", "kd"),
) -> dict[str, dict[str, float]]:
    """Per searched gain, ``{"to_lower": decades, "to_upper": decades}`` inside the search box
    (``searched``: the gains that were genes, e.g. ``("kp",)`` for a skyhook)."""
    out = {}
    for k, (g, lo, hi) in enumerate(zip(_gains_list(gains), lower, upper, strict=True)):
        name = ("kp", "ki", "kd")[k]
        if name not in searched:
            continue
        lg = math.log10(g) if g > 0 else -math.inf
        out[name] = {"to_lower": lg - math.log10(lo), "to_upper": math.log10(hi) - lg}
    return out


def checked_design_settings(
    settings: Any, default: EngineeringSettings, *, resume: bool, checkpoint: Any
) -> EngineeringSettings:
    """``settings`` (``default`` when None) checked, and ``resume`` checked against
    ``checkpoint``: the opening checks of every engineering search."""
    settings = settings or default
    if not isinstance(settings, EngineeringSettings):
        raise ParameterError(f"`settings` must be EngineeringSettings; got {settings!r}")
    if resume and checkpoint is None:
        raise ParameterError("`resume=True` needs a `checkpoint` base name to resume from")
    return settings


@dataclass(frozen=True, eq=False)
class DesignSetup:
    """What every engineering search starts from (:func:`design_setup`).

    Attributes
    ----------
    made_for : dict
        What a checkpoint of the run is made for (formulation, preset, parameters and settings
        and their hashes).
    model : VehicleTrackModel
    plant, passive : SampledPlant
        :func:`design_plant`.
    scaled : dict
        :func:`scaled_plants`.
    tolerance : dict
        :func:`tolerance_plants`.
    wheel_positions : tuple of float
        Of the vehicle [m].
    """

    made_for: dict[str, Any]
    model: Any
    plant: SampledPlant
    passive: SampledPlant
    scaled: dict[str, Any]
    tolerance: dict[str, Any]
    wheel_positions: tuple[float, ...]

    def problem(
        self,
        settings: EngineeringSettings,
        channel: str = "u2",
        fixed: PIDGains | None = None,
    ) -> EngineeringProblem:
        """The search's judge on this setup's plants (``channel="u2"`` with no ``fixed``
        gains: both channels, as the joint searches use it)."""
        return EngineeringProblem(
            self.plant, settings, wheel_positions=self.wheel_positions, channel=channel,
            fixed=fixed, passive=self.passive, scaled=self.scaled, tolerance=self.tolerance,
        )  # fmt: skip

    def report(
        self, controller: Any, settings: EngineeringSettings, *, workers: int = 1
    ) -> dict[str, Any]:
        """:func:`loop_report` of the design, and over the vertical curves with the nonlinear
        simulator too when the design is feasible and ``settings.confirm_nonlinear``."""
        from threadpoolctl import threadpool_limits

        with threadpool_limits(1):
            report = loop_report(
                self.plant, controller, settings=settings, wheel_positions=self.wheel_positions,
                passive=self.passive, scaled=self.scaled, tolerance=self.tolerance,
            )  # fmt: skip
            if settings.confirm_nonlinear and settings.alignment is not None and report["feasible"]:
                _log.info("tune: the design over the hump with the nonlinear simulator")
                report["vertical_curves"]["nonlinear"] = confirm_nonlinear(
                    self.model, controller, settings, workers=workers
                )
        return report


def design_setup(params: Any, settings: EngineeringSettings) -> DesignSetup:
    """The design's plants and checkpoint record for ``params`` and ``settings``."""
    from threadpoolctl import threadpool_limits

    from .._provenance import canonical, content_hash, parameters_hash
    from ..model import build_model

    # the design uses the random track's spectrum only: its seed (drawn afresh when the spec
    # gives none) does not make another run, so a checkpoint holds the settings without it
    key = dataclasses.replace(settings, profile=dataclasses.replace(settings.profile, seed=0))
    made_for = {
        "formulation": "engineering",
        "preset": params.name,
        "parameters_sha256": parameters_hash(params),
        "settings": canonical(key),  # a difference is named by its setting
        "settings_sha256": content_hash(key),
    }
    model = build_model(params)
    with threadpool_limits(1):
        plant, passive = design_plant(model, settings)
        scaled = scaled_plants(model, settings)
        tolerance = tolerance_plants(model, settings)
    return DesignSetup(
        made_for, model, plant, passive, scaled, tolerance, params.vehicle.wheel_positions
    )


def joint_search(
    problem: Any,
    settings: EngineeringSettings,
    *,
    seed: int,
    pool: Any,
    progress: bool = False,
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
    made_for: dict[str, Any] | None = None,
) -> tuple[NDArray[np.float64], Any, Refinement | None, list[dict[str, Any]]]:
    """The GA runs of ``settings.ga_runs`` on ``problem``'s box, each best refined.

    Parameters
    ----------
    problem : callable
        A picklable cost of a search point with ``n_genes`` and ``box()`` (:class:`JointProblem`,
        :class:`rrvctl.tuning.lqg.LQGProblem`).
    settings : EngineeringSettings
        Its GA (with the ``"joint"`` crossover fraction), ``ga_runs`` and refinement.
    seed : int
        Seed of the first run (the others' from :func:`_run_seed`).
    pool : Executor
        Where the evaluations run (:func:`rrvctl.executors.resolve_executor`), open.
    progress : bool
    checkpoint : path, optional
        Base name of the checkpoint files, ``<name>.joint.json``, ``<name>.joint1.json`` ...
    resume : bool
        Continue from them (the first must exist).
    made_for : dict, optional
        What the checkpoints are made for (:func:`tune_engineering`).

    Returns
    -------
    x : ndarray
        The best search point over the runs.
    ga : GAResult
        The GA run it came from.
    refinement : Refinement or None
        Its refinement (None: ``refine_evaluations`` is 0).
    runs : list of dict
        Per run: its ``seed``, ``ga_cost`` and ``cost`` after the refinement.
    """
    from .ga import run_ga

    ga_settings = dataclasses.replace(
        settings.ga, crossover_fraction=settings.crossover_fractions.get("joint", 0.8)
    )
    _log.info(
        "tune: u1 and u2 together (%d genes), population %d, at most %d generations",
        problem.n_genes, ga_settings.population_size, ga_settings.generations,
    )  # fmt: skip
    box = problem.box()
    best = None
    runs: list[dict[str, Any]] = []
    for k in range(settings.ga_runs):
        name = "joint" if k == 0 else f"joint{k}"
        path = None if checkpoint is None else Path(f"{checkpoint}.{name}.json")
        with pool.bind(problem) as (cost, mapper):
            ga = run_ga(
                cost, *box, ga_settings, seed=_run_seed(seed, k), map=mapper,
                progress=progress, checkpoint=path, resume=resume and (k == 0 or path.exists()),
                context={**(made_for or {}), "channel": name, "held_gains": None},
            )  # fmt: skip
        run = {"seed": ga.seed, "ga_cost": float(ga.cost)}
        x_k, cost_k, refined = np.asarray(ga.x, float), float(ga.cost), None
        if settings.refine_evaluations:
            _log.info("tune: refining GA run %d's best (Nelder-Mead, %d members of at most %d "
                      "evaluations)", k + 1, len(settings.refine_run_lengths),
                      settings.refine_evaluations)  # fmt: skip
            refined = refine_portfolio(
                problem, x_k, *box, run_lengths=settings.refine_run_lengths,
                max_evaluations=settings.refine_evaluations, start_cost=cost_k, pool=pool,
            )  # fmt: skip
            x_k, cost_k = refined.x, refined.cost
        run["cost"] = cost_k
        runs.append(run)
        if best is None or cost_k < best[1]:
            best = (x_k, cost_k, ga, refined)
    x_best, _, ga, refinement = best
    return x_best, ga, refinement, runs


def tune_engineering(
    params: Any,
    *,
    settings: EngineeringSettings | None = None,
    channels: Sequence[str] = ("u1", "u2"),
    seed: int = 0,
    workers: int = 1,
    map: Any = None,
    executor: Any = None,
    scheduler: Any = None,
    progress: bool = False,
    fixed: dict[str, PIDGains] | None = None,
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
) -> EngineeringResult:
    """Tune the engineering design with the GA: both channels in one search, or one by one.

    With both ``channels`` and ``settings.strategy = "joint"`` (the default) one GA searches
    the gains of both channels at once; otherwise ``u1`` then ``u2`` with ``u1`` in the loop,
    each channel its own GA, and the refinement then tunes both together.

    Parameters
    ----------
    params : Parameters
    settings : EngineeringSettings, optional
    channels : sequence of {"u1", "u2"}
    seed : int
        Seeds both runs (``numpy.random.SeedSequence``, as :func:`rrvctl.tuning.tune.tune`).
    workers, map, executor, scheduler
        Where the evaluations run (:func:`rrvctl.executors.resolve_executor`).
    progress : bool
    fixed : dict, optional
        Gains of a channel that is not tuned.
    checkpoint : path, optional
        Base name of the per-channel GA checkpoint files (``<name>.u1.json`` ...), as
        :func:`rrvctl.tuning.tune.tune`: each records what its run is made for (formulation,
        preset, parameters hash, settings hash, channel, the gains held on the other channel)
        next to the GA's settings, seed and bounds, and is rewritten atomically after every
        generation.
    resume : bool
        Continue from the checkpoints (the result is the uninterrupted run's, bit for bit): the
        first tuned channel's must exist, a later one's may be missing (the interrupted run had
        not reached it), and a checkpoint made for another run (the paper's formulation, other
        parameters or settings, another seed) is refused, naming what differs.

    Returns
    -------
    EngineeringResult
    """
    from threadpoolctl import threadpool_limits

    from .._provenance import parameters_hash, track_preset
    from ..executors import resolve_executor
    from .ga import run_ga

    settings = checked_design_settings(
        settings, EngineeringSettings(), resume=resume, checkpoint=checkpoint
    )
    unknown = [c for c in channels if c not in ("u1", "u2")]
    if unknown or not channels:
        raise ParameterError(f"`channels` must be among u1, u2; got {list(channels)}")
    if settings.structure == "lqg":
        raise ParameterError(
            "`structure` 'lqg' searches the LQG's weights, not gains: tune it with "
            "rrvctl.tuning.lqg.tune_lqg (or rrvctl.tuning.tune(..., formulation='engineering'))"
        )
    setup = design_setup(params, settings)
    plant = setup.plant
    first = next(c for c in ("u1", "u2") if c in channels)
    lower, upper = settings.bounds()
    seeds = _channel_seeds(seed)
    found: dict[str, PIDGains] = dict(fixed or {})
    results: dict[str, Any] = {}
    joint = settings.strategy == "joint" and set(channels) == {"u1", "u2"}
    if settings.structure != "pid" and not joint:
        raise ParameterError(
            f"`structure` {settings.structure!r} tunes both channels in one search: `channels` "
            f"must be u1 and u2; got {list(channels)}"
        )
    refinement = None
    highpass = None
    runs: list[dict[str, Any]] = []
    pool = resolve_executor(executor, workers=workers, scheduler=scheduler, map=map)
    with pool, threadpool_limits(1):
        if joint:
            problem = JointProblem(setup.problem(settings))
            x_best, ga, refinement, runs = joint_search(
                problem, settings, seed=seeds["u1"], pool=pool, progress=progress,
                checkpoint=checkpoint, resume=resume, made_for=setup.made_for,
            )  # fmt: skip
            found["u1"], found["u2"] = problem.gains(x_best)
            highpass = problem.highpass(x_best)
            cost_best = min(run["cost"] for run in runs)
            for channel in ("u1", "u2"):
                results[channel] = ChannelResult(gains=found[channel], cost=cost_best, ga=ga)
        else:
            for channel in ("u1", "u2"):
                if channel not in channels:
                    continue
                other = "u2" if channel == "u1" else "u1"
                problem = setup.problem(settings, channel, fixed=found.get(other))
                ga_settings = dataclasses.replace(
                    settings.ga, crossover_fraction=settings.crossover_fractions[channel]
                )
                _log.info(
                    "tune: channel %s, population %d, at most %d generations",
                    channel,
                    ga_settings.population_size,
                    ga_settings.generations,
                )
                path = None if checkpoint is None else Path(f"{checkpoint}.{channel}.json")
                held = found.get(other)
                with pool.bind(problem) as (cost, mapper):
                    ga = run_ga(
                        cost, lower, upper, ga_settings, seed=seeds[channel], map=mapper,
                        progress=progress, checkpoint=path,
                        resume=resume and (channel == first or path.exists()),
                        context={
                            **setup.made_for,
                            "channel": channel,
                            "held_gains": None if held is None else _gains_list(held),
                        },
                    )  # fmt: skip
                gains = problem.gains(ga.x)
                found[channel] = gains
                results[channel] = ChannelResult(gains=gains, cost=float(ga.cost), ga=ga)
            if settings.refine_evaluations and set(channels) == {"u1", "u2"}:
                both = JointProblem(
                    setup.problem(dataclasses.replace(settings, highpass_bounds=None))
                )
                x0 = np.log10([*_gains_list(found["u1"]), *_gains_list(found["u2"])])
                refinement = refine_portfolio(
                    both, x0, *both.box(), run_lengths=settings.refine_run_lengths,
                    max_evaluations=settings.refine_evaluations, pool=pool,
                )  # fmt: skip
                found["u1"], found["u2"] = both.gains(refinement.x)
                for channel in ("u1", "u2"):
                    results[channel] = ChannelResult(
                        gains=found[channel], cost=refinement.cost, ga=results[channel].ga
                    )
    zero = PIDGains(0.0, 0.0, 0.0)
    _, force_limit = settings.limits(plant.actuator)
    sensors = plant.sensors
    if highpass is not None:
        sensors = dataclasses.replace(sensors, highpass_hz=highpass)
    controller = engineering_controller(
        found.get("u1", zero), found.get("u2", zero), sensors=sensors, l1=plant.l1,
        dt=plant.dt, derivative_time_constant=settings.derivative_time_constant,
        force_limit=force_limit,
    )  # fmt: skip
    report = setup.report(controller, settings, workers=workers)
    searched = ("kp",) if settings.structure == "skyhook" else ("kp", "ki", "kd")
    return EngineeringResult(
        channels=results,
        controller=controller,
        report=report,
        bound_proximity={
            ch: bound_proximity(g, settings.lower, settings.upper, searched=searched)
            for ch, g in found.items()
            if _relevant_gains(g)
        },
        settings=settings,
        seed=seed,
        preset=params.name,
        track_preset=track_preset(params),
        parameters_sha256=parameters_hash(params),
        refinement=refinement,
        runs=runs,
    )
