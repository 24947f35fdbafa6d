"""The LQG (discrete H2) suspension tuned with the same effort as the engineering PID.

Owns the search over the LQG's weights: the genes, their box, the problem the GA and the
refinement see, and its result. Must not: design an LQG of its own (it asks
:func:`rrvctl.baselines.lqg_suspension`), nor judge a loop another way than the PID's (it asks
:class:`~rrvctl.tuning.engineering.EngineeringProblem` and
:func:`~rrvctl.tuning.engineering.loop_report`).

The question this answers is the one a PID tuned by a GA must face: is it competitive with the
optimal linear controller on the same sensors? So the LQG gets what the PID gets: the same
sampled plant (servo, computation delay, anti-aliasing filters, sensor noise), the same cost
(worst Wb-weighted ratio of the car-body ends over the design speeds), every constraint
(margins per loop and disk margin, the tolerance set, 3-sigma and quasi-static stroke, force
peak, vertical curves, sensor bias), the same GA (population, generations, seeds) and the same
Nelder-Mead refinement portfolio (:func:`rrvctl.tuning.engineering.joint_search`).

Its genes, in log10, are the six numbers an LQG designer chooses:

* ``acceleration``: the acceptable car-body acceleration at each accelerometer [m/s^2] and
* ``stroke``: the acceptable secondary stroke [m] of Bryson's rule (weights ``1 / value^2``,
  the commands weighted by ``1 / (5 kN)^2``: only the ratios count);
* ``track_noise`` [m] and ``track_corner`` [Hz]: the filter's track model, each wheel's
  irregularity a first-order low-pass of a white sequence of that rms per sample, so that a
  slow change of level is told from a car-body motion (the part the complementary filter's
  corner plays in the PID);
* ``recovery``: the loop transfer recovery at the plant input [N] (Doyle & Stein 1979): how
  much margin the filter gives back, at the cost of noise;
* ``bias_drift``: the accelerometers' offsets in the filter's model, random walks of this rms
  step [m/s^2 per sample]: the filter learns a constant offset from the stroke sensors and
  the loop holds no steady force for it (the sensor-bias budget).

The filter knows the sensors' noise of the design (``EngineeringSettings.sensor_noise``,
floored at 1e-3 m/s^2 and 1e-5 m), and the design must keep the command that noise causes
within its budget (``noise_fraction``), as the PID must. The controller is designed on the
vehicle reduced to its modes below :data:`LQG_DESIGN_F_MAX` Hz and without the anti-aliasing
filters (as the reproduce studies' LQG: a filter that models them trusts the accelerometers
for the absolute car-body position and levels the car body on a vertical curve), and judged on
the full sampled loop: 18 states of the vehicle and actuator, 4 of the track model, 2 of the
biases. The weights are flat in frequency: a frequency-shaped H2 (the Wb filter in the design
model) is the next step a designer would try, and is not searched here.
"""

from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..baselines import lqg_suspension
from ..digital import DiscreteController, SampledPlant, sampled_plant
from ..exceptions import ParameterError, RrvctlError
from .engineering import (
    UNSTABLE,
    DesignEvaluation,
    EngineeringProblem,
    EngineeringSettings,
    Refinement,
    checked_design_settings,
    design_json,
    design_setup,
    joint_search,
)
from .result import finite_json, run_header

__all__ = [
    "LQG_BOUNDS",
    "LQG_DESIGN_F_MAX",
    "LQG_FORCE",
    "LQG_GENES",
    "LQGProblem",
    "LQGResult",
    "tune_lqg",
]

LQG_GENES = ("acceleration", "stroke", "track_noise", "track_corner", "recovery", "bias_drift")
"""The LQG's genes (module docstring), each searched as its log10."""
LQG_UNITS = {
    "acceleration": "m/s^2",
    "stroke": "m",
    "track_noise": "m",
    "track_corner": "Hz",
    "recovery": "N",
    "bias_drift": "m/s^2",
}
LQG_BOUNDS = ((3e-3, 1e-3, 1e-7, 1e-2, 1e1, 1e-10), (3.0, 1.0, 0.1, 100.0, 1e8, 1e-2))
"""Lower and upper bounds of :data:`LQG_GENES` [their units]: three to eight decades each,
around Bryson's 0.1 m/s^2 and 20 mm, the filter's 0.1 mm and the rating's 10 kN. The track
model's noise and corner trade against each other (at a high corner the low-pass is white
noise of that rms, at a low one its level is what counts), a ridge along which the cost hardly
changes: a tuned design may end on it within a decade of the corner's or the noise's bound
(``bound_distance_decades`` says how near)."""
LQG_FORCE = 5e3
"""The acceptable command of Bryson's rule [N]: the commands weigh ``1 / LQG_FORCE^2``."""
LQG_DESIGN_F_MAX = 30.0
"""The design model's highest mode [Hz]: the LQG has as many states as this model."""
_ACCELERATIONS = ("carbody.acc_front", "carbody.acc_rear")
_STROKES = ("secondary1.stroke", "secondary2.stroke")


def lqg_design_plant(model: Any, plant: SampledPlant) -> SampledPlant:
    """The LQG's design model: ``model`` (the design plant's vehicle) reduced to its modes
    below :data:`LQG_DESIGN_F_MAX` Hz, ``plant``'s actuator, its sensors without their
    anti-aliasing filters."""
    sensors = dataclasses.replace(plant.sensors, antialias_hz=None)
    return sampled_plant(model, actuator=plant.actuator, sensors=sensors, f_max=LQG_DESIGN_F_MAX)


class LQGProblem:
    """Cost of the LQG's four log10 genes (:data:`LQG_GENES`); a picklable GA callable.

    Parameters
    ----------
    problem : EngineeringProblem
        Of channel ``"u2"``, no fixed gains: its cost and constraints judge the LQG as they
        judge the PID (:meth:`EngineeringProblem.evaluate_controller`).
    design : SampledPlant
        The design model (:func:`lqg_design_plant`).
    lower, upper : sequence of float
        The genes' bounds (default :data:`LQG_BOUNDS`) [their units].
    """

    n_genes = len(LQG_GENES)

    def __init__(
        self,
        problem: EngineeringProblem,
        design: SampledPlant,
        lower: tuple[float, ...] = LQG_BOUNDS[0],
        upper: tuple[float, ...] = LQG_BOUNDS[1],
    ) -> None:
        if problem.channel != "u2" or problem.fixed is not None:
            raise ParameterError(
                "`problem` must be the EngineeringProblem of channel 'u2' with no fixed gains; "
                f"got channel {problem.channel!r}"
            )
        lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
        if lo.shape != (self.n_genes,) or hi.shape != lo.shape or not np.all((lo > 0) & (hi > lo)):
            raise ParameterError(
                f"LQG bounds need {self.n_genes} values each with 0 < lower < upper; got "
                f"{list(lower)}, {list(upper)}"
            )
        self.problem = problem
        self.design = design
        self.lower, self.upper = lo, hi

    def box(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """The search box [log10 of :data:`LQG_UNITS`]."""
        return np.log10(self.lower), np.log10(self.upper)

    def genes(self, x: NDArray[np.float64]) -> dict[str, float]:
        """The genes of a search point in their units."""
        return {k: float(10.0**v) for k, v in zip(LQG_GENES, np.asarray(x, float), strict=True)}

    def controller(self, x: NDArray[np.float64]) -> DiscreteController:
        """The LQG of a search point (:func:`rrvctl.baselines.lqg_suspension`)."""
        g = self.genes(x)
        acc, stroke = self.problem.settings.sensor_noise  # the sensors' datasheet, floored
        noise = [max(acc, 1e-3), max(acc, 1e-3), max(stroke, 1e-5), max(stroke, 1e-5)]
        weights = {name: 1.0 / g["acceleration"] ** 2 for name in _ACCELERATIONS}
        weights.update({name: 1.0 / g["stroke"] ** 2 for name in _STROKES})
        return lqg_suspension(
            self.design,
            q_weights=weights,
            r_weight=1.0 / LQG_FORCE**2,
            track_noise=g["track_noise"],
            track_corner_hz=g["track_corner"],
            recovery=g["recovery"],
            bias_drift=g["bias_drift"],
            measurement_noise=noise,
            force_limit=self.problem.force_limit,
        )

    def evaluate(self, x: NDArray[np.float64]) -> DesignEvaluation:
        """The PID's evaluation (:meth:`EngineeringProblem.evaluate_controller`) of the LQG."""
        sys = self.controller(x).system
        return self.problem.evaluate_controller(sys.A, sys.B, sys.C, sys.D)

    def __call__(self, x: NDArray[np.float64]) -> float:
        try:
            return self.evaluate(x).cost
        except RrvctlError:  # a Riccati equation with no stabilising solution
            return 2.0 * UNSTABLE


@dataclass(frozen=True, eq=False)
class LQGResult:
    """Everything :func:`tune_lqg` found.

    Attributes
    ----------
    controller : DiscreteController
        The tuned LQG (sensors -> u1, u2).
    genes : dict of str to float
        Its :data:`LQG_GENES` in their units.
    report : dict
        :func:`rrvctl.tuning.engineering.loop_report` of the design.
    bound_proximity : dict
        Per gene, the distance to the lower and upper bounds [decades].
    settings : EngineeringSettings
    seed : int
    preset : str
    track_preset : str or None
        Name of the track preset of the parameters (None for a set built in code).
    parameters_sha256 : str
    ga : GAResult
        The GA run the design came from.
    cost : float
        Its cost after the refinement [-].
    refinement : Refinement or None
    runs : list of dict
        Per GA run: its ``seed``, ``ga_cost`` and ``cost`` after the refinement.
    design_states : int
        States of the controller (the design model and its track model).
    """

    controller: DiscreteController
    genes: dict[str, float]
    report: dict[str, Any]
    bound_proximity: dict[str, dict[str, float]]
    settings: EngineeringSettings
    seed: int
    preset: str
    parameters_sha256: str
    ga: Any
    cost: float
    refinement: Refinement | None = None
    runs: list[dict[str, Any]] = field(default_factory=list)
    design_states: int = 0
    track_preset: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """The JSON of ``rrvctl tune --structure lqg`` (keys are an interface): the loop's keys
        as the PID's (:meth:`rrvctl.tuning.engineering.EngineeringResult.as_dict`), the
        weights under ``lqg`` in place of the PID's ``channels``."""
        return finite_json(
            {
                **run_header("engineering", self),
                "measured": "the car-body accelerometers and secondary stroke sensors, through "
                "a Kalman filter",
                "lqg": {
                    "genes": dict(self.genes),
                    "units": dict(LQG_UNITS),
                    "bounds": {"lower": LQG_BOUNDS[0], "upper": LQG_BOUNDS[1], "log_space": True},
                    "bound_distance_decades": self.bound_proximity,
                    "acceptable_force_N": LQG_FORCE,
                    "design_states": self.design_states,
                    "design_f_max_hz": LQG_DESIGN_F_MAX,
                    "cost": self.cost,
                    "n_evaluations": self.ga.n_evaluations,
                },
                "channels": {},
                "penalised": {"joint": self.ga.n_penalised},
                "strategy": "joint",
                **design_json(self),
            }
        )


def tune_lqg(
    params: Any,
    *,
    settings: EngineeringSettings | None = None,
    seed: int = 0,
    workers: int = 1,
    map: Any = None,
    executor: Any = None,
    scheduler: Any = None,
    progress: bool = False,
    checkpoint: str | os.PathLike[str] | None = None,
    resume: bool = False,
) -> LQGResult:
    """Tune the LQG's weights with the engineering design's GA, refinement, cost and limits.

    Parameters
    ----------
    params : Parameters
    settings : EngineeringSettings, optional
        Its ``structure`` is recorded as ``"lqg"``; its PID bounds, filter corner and
        derivative time constant do not apply.
    seed, workers, map, executor, scheduler, progress, checkpoint, resume
        As :func:`rrvctl.tuning.engineering.tune_engineering` (one checkpoint file per GA run,
        ``<checkpoint>.joint.json`` ...).

    Returns
    -------
    LQGResult
    """
    from threadpoolctl import threadpool_limits

    from .._provenance import parameters_hash, track_preset
    from ..executors import resolve_executor
    from ..model import build_model
    from .engineering import _softened
    from .result import _channel_seeds

    settings = checked_design_settings(
        settings, EngineeringSettings(structure="lqg"), resume=resume, checkpoint=checkpoint
    )
    if settings.structure != "lqg":
        settings = dataclasses.replace(settings, structure="lqg")
    setup = design_setup(params, settings)
    with threadpool_limits(1):
        vehicle = setup.model
        if settings.damper_scale != 1.0:  # the design plant's softened damper
            vehicle = build_model(_softened(params, settings), track=setup.model.track_kind)
        problem = LQGProblem(setup.problem(settings), lqg_design_plant(vehicle, setup.plant))
    pool = resolve_executor(executor, workers=workers, scheduler=scheduler, map=map)
    with pool, threadpool_limits(1):
        x, ga, refinement, runs = joint_search(
            problem, settings, seed=_channel_seeds(seed)["u1"], pool=pool, progress=progress,
            checkpoint=checkpoint, resume=resume, made_for=setup.made_for,
        )  # fmt: skip
    controller = problem.controller(x)
    report = setup.report(controller, settings, workers=workers)
    lo, hi = problem.box()
    return LQGResult(
        controller=controller,
        genes=problem.genes(x),
        report=report,
        bound_proximity={
            name: {"to_lower": float(v - a), "to_upper": float(b - v)}
            for name, v, a, b in zip(LQG_GENES, x, lo, hi, strict=True)
        },
        settings=settings,
        seed=seed,
        preset=params.name,
        track_preset=track_preset(params),
        parameters_sha256=parameters_hash(params),
        ga=ga,
        cost=min(run["cost"] for run in runs),
        refinement=refinement,
        runs=runs,
        design_states=controller.system.nstates,
    )
