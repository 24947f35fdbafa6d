"""Baseline digital controllers on the measurable signals: complementary skyhook and LQG.

Owns the reference digital controllers on the measurable signals (complementary skyhook,
LQG and its limited search). Must not: compute a loop's poles or margins of its own (it asks
:mod:`rrvctl.digital`), nor hold the paper's continuous controllers. Neighbours: the sensors
and filters in :mod:`rrvctl.sensors`, the paper's PID, skyhook and LQR in
:mod:`rrvctl.controllers`, the GA-tuned design in :mod:`rrvctl.tuning.engineering`.

Both act on the sensors of :mod:`rrvctl.sensors` (car-body accelerometers above the bogies,
secondary stroke sensors), command ``actuator.u1`` (bounce) and ``actuator.u2`` (pitch), and
are :class:`~rrvctl.digital.DiscreteController` objects: a discrete state space that the
sampled-loop analysis (:mod:`rrvctl.digital`), the simulator and an export use alike. They are
the usual references for an active secondary suspension (Fu et al., "Active suspension in
railway vehicles: a literature survey", Railway Engineering Science 28, 2020): a design must
beat them on the same actuator and sensors.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import control as ct
import numpy as np
import scipy.linalg as sla

from ._validation import non_negative as _non_negative
from ._validation import positive as _positive
from .digital import COMMAND_INPUTS, DiscreteController, SampledPlant
from .exceptions import ParameterError, RrvctlError
from .sensors import MEASUREMENTS, SensorSet, bounce_pitch_controller, complementary_velocity
from .signals import control_names

__all__ = [
    "DEFAULT_LQG_WEIGHTS",
    "FORCE_SCALES",
    "HARD_CHECKS",
    "STROKE_SCALES",
    "LimitedLQG",
    "complementary_skyhook",
    "lqg_suspension",
    "lqg_within_limits",
]


def complementary_skyhook(
    c_bounce: float,
    c_pitch: float,
    *,
    l1: float,
    dt: float,
    sensors: SensorSet | None = None,
    force_limit: float | None = None,
) -> DiscreteController:
    """Skyhook damping on the complementary-filtered car-body velocity (Li & Goodall 1999).

    ``u1 = -c_bounce v_z``, ``u2 = -c_pitch v_pitch`` with ``v`` from
    :func:`rrvctl.sensors.complementary_velocity`: absolute velocity (integrated
    accelerometers) above the filter corner ``sensors.highpass_hz``, stroke rate below it, so
    the car body follows the track geometry at low frequency.

    Parameters
    ----------
    c_bounce : float
        Bounce gain, >= 0 [N s/m] (each actuator's force per m/s).
    c_pitch : float
        Pitch gain, >= 0 [N s/rad] (the pair ``u2`` per rad/s).
    l1 : float
        Half the bogie spacing [m] (``params.vehicle.bogie_semi_spacing``).
    dt : float
        Sample time [s].
    sensors : SensorSet, optional
    force_limit : float, optional
        Command saturation in the simulator [N] (default: the actuator's).
    """
    c_bounce = _non_negative("c_bounce", c_bounce, "N s/m")
    c_pitch = _non_negative("c_pitch", c_pitch, "N s/rad")
    sensors = SensorSet() if sensors is None else sensors
    est = complementary_velocity(sensors, l1=l1, dt=dt)
    sys = bounce_pitch_controller(est, -c_bounce, -c_pitch, name="skyhook")
    return DiscreteController(
        sys,
        force_limit=force_limit,
        description={
            "design": "complementary skyhook",
            "c_bounce_N_s_per_m": c_bounce,
            "c_pitch_N_s_per_rad": c_pitch,
            "highpass_hz": sensors.highpass_hz,
        },
    )


DEFAULT_LQG_WEIGHTS: Mapping[str, float] = MappingProxyType(
    {
        "carbody.acc_front": 1.0 / 0.1**2,
        "carbody.acc_rear": 1.0 / 0.1**2,
        "secondary1.stroke": 1.0 / 0.02**2,
        "secondary2.stroke": 1.0 / 0.02**2,
    }
)
"""Default LQG output weights (Bryson's rule, 1 / acceptable value^2): 0.1 m/s^2 of car-body
acceleration at each end, 20 mm of secondary stroke."""


def lqg_suspension(
    plant: SampledPlant,
    *,
    q_weights: Mapping[str, float] | None = None,
    r_weight: float = 1.0 / 5e3**2,
    track_noise: float = 1e-4,
    recovery: float = 1.0e4,
    measurements: Sequence[str] = MEASUREMENTS,
    measurement_noise: Sequence[float] | None = None,
    force_limit: float | None = None,
    track_corner_hz: float | None = None,
    bias_drift: float | None = None,
) -> DiscreteController:
    """LQG (discrete H2) controller: Kalman filter on the sensors + LQR on the sampled plant.

    Designed on the exact sampled plant (vehicle-track modes, actuator servo, computation
    delay) so that the design and the loop that runs are the same system.

    - LQR: ``min sum y^T Q_y y + u^T R u`` over the commands ``u = (u1, u2)``, with ``y`` the
      weighted outputs ``y = C x + D u`` of the plant: ``ct.dlqr(A, B, C^T Q C, R + D^T Q D,
      C^T Q D)``, ``u = -K x_hat``.
    - Kalman filter (current estimator, so the command of sample ``k`` uses the measurements
      of sample ``k``): the four wheel irregularities enter as white sequences of rms
      ``track_noise`` per sample through ``B_eta``; the sensors have the rms noise of
      ``measurement_noise``. ``P`` from the discrete Riccati equation, ``M = P C^T (C P C^T +
      V)^-1``.

    The controller realises ``x_hat-[k+1] = (A - B K)(I - M C) x_hat-[k] + (A - B K) M y[k]``,
    ``u[k] = -K (I - M C) x_hat-[k] - K M y[k]``: as many states as the design plant (design
    on a plant reduced to the modes that matter, e.g. ``sampled_plant(model, f_max=30)``).

    Parameters
    ----------
    plant : SampledPlant
        Design plant (:func:`rrvctl.digital.sampled_plant`).
    q_weights : mapping of str to float, optional
        Output name -> weight [1/unit^2]; default :data:`DEFAULT_LQG_WEIGHTS`.
    r_weight : float
        Weight of each command, > 0 [1/N^2] (default 5 kN acceptable).
    track_noise : float
        Rms of each wheel irregularity per sample in the filter's model, > 0 [m].
    recovery : float
        Loop transfer recovery at the plant input (Doyle & Stein 1979): rms of a fictitious
        process noise entering with the commands [N per sample], >= 0. LQG by itself has no
        guaranteed margins (Doyle 1978); as ``recovery`` grows the loop broken at the commands
        tends to the LQR loop and its margins. The default 10 kN (the force rating) gives
        the preset's vehicle about 11 dB and 55 deg per channel; without it the loop is
        stable but has almost none (0.2 dB).
    measurements : sequence of str
        Sensors used (default all four, :data:`rrvctl.sensors.MEASUREMENTS`).
    measurement_noise : sequence of float, optional
        Rms noise per measurement [m/s^2 or m]; default the plant's sensor noise, floored at
        1e-3 m/s^2 and 1e-5 m (a filter needs some measurement noise).
    force_limit : float, optional
        Command saturation in the simulator [N].
    track_corner_hz : float, optional
        The track model of the design, > 0 [Hz]: each wheel's irregularity a first-order
        low-pass (corner ``track_corner_hz``) of a white sequence of rms ``track_noise`` per
        sample, four more states of the design model and of the controller. A track's level
        wanders slowly (its spectrum falls as ``Omega^-2`` and steeper), so with this model
        the filter tells a slow change of level from a car-body motion and the LQR does not
        fight the track's geometry. The four wheels' irregularities are independent in this
        model (the delay between wheels, which a preview design would use, is left out).
        None (default): white irregularities, the plant as it is.
    bias_drift : float, optional
        The accelerometers' offsets in the filter's model, > 0 [m/s^2 per sample]: each
        accelerometer reads a bias that wanders as a random walk of this rms step, one more
        state per accelerometer in the filter (the LQR does not act on it). The stroke sensors
        make a constant bias observable (a car body cannot accelerate for ever with a bounded
        stroke), so the filter learns it and the loop holds no steady force for it. None
        (default): the accelerometers have no offset in the model.

    Returns
    -------
    DiscreteController
        Inputs the measurements, outputs ``actuator.u1``, ``actuator.u2``; ``description``
        holds the weights and the closed-loop spectral radius of the design.
    """
    if not isinstance(plant, SampledPlant):
        raise ParameterError("`plant` must be a SampledPlant (rrvctl.digital.sampled_plant)")
    r_weight = _positive("r_weight", r_weight, "1/N^2")
    track_noise = _positive("track_noise", track_noise, "m")
    recovery = _non_negative("recovery", recovery, "N")
    weights = dict(DEFAULT_LQG_WEIGHTS if q_weights is None else q_weights)
    if not weights:
        raise ParameterError("`q_weights` must weight at least one output")
    a, b_all, c_all, d_all = plant.a, plant.b, plant.c, plant.d
    com, irr = plant.input_slice("command"), plant.input_slice("irregularity")
    if track_corner_hz is not None:
        a, b_all, c_all, d_all = _with_track_model(
            plant, _positive("track_corner_hz", track_corner_hz, "Hz")
        )
    b = b_all[:, com]
    rows = [plant.output_index(k) for k in weights]
    w = np.array([_non_negative(f"q_weights[{k!r}]", v, "1/unit^2") for k, v in weights.items()])
    c_y, d_y = c_all[rows], d_all[rows][:, com]
    q = c_y.T @ (w[:, None] * c_y)
    n_cross = c_y.T @ (w[:, None] * d_y)
    r = r_weight * np.eye(2) + d_y.T @ (w[:, None] * d_y)
    q, r = 0.5 * (q + q.T), 0.5 * (r + r.T)
    meas = [plant.output_index(m) for m in measurements]
    c_m, d_mu = c_all[meas], d_all[meas][:, com]
    if np.any(d_mu):
        raise ParameterError(
            "a measurement responds at once to the command (ideal actuator, no delay): the "
            "LQG design needs the servo or a computation delay in the plant"
        )
    if measurement_noise is None:
        levels = dict(zip(MEASUREMENTS, plant.sensors.noise_levels, strict=True))
        floor = {m: (1e-3 if "acc" in m else 1e-5) for m in MEASUREMENTS}
        noise = np.array([max(levels.get(m, 0.0), floor.get(m, 1e-5)) for m in measurements])
    else:
        noise = np.array(
            [_positive("measurement_noise", v, "unit") for v in measurement_noise], dtype=float
        )
        if noise.size != len(meas):
            raise ParameterError(
                f"`measurement_noise` needs one value per measurement ({len(meas)}); got "
                f"{noise.size}"
            )
    g = b_all[:, irr]
    d_me = d_all[meas][:, irr]
    w_noise = track_noise**2 * np.eye(4)
    # the feedthrough of the irregularities into the accelerometers (static correction of the
    # truncated modes) counts as measurement noise; its correlation with the process noise
    # is neglected
    v_noise = np.diag(noise**2) + d_me @ w_noise @ d_me.T
    try:
        k, _, _ = ct.dlqr(a, b, q, r, n_cross)
        # loop transfer recovery at the plant input (Doyle & Stein 1979): fictitious process
        # noise entering with the commands, of rms `recovery` per sample
        q_filter = g @ w_noise @ g.T + recovery**2 * (b @ b.T)
        if bias_drift is not None:
            acc = [i for i, m in enumerate(measurements) if "acc" in m]
            a, b, c_m, k, q_filter = _with_bias_states(
                a, b, c_m, k, q_filter, acc, _positive("bias_drift", bias_drift, "m/s^2")
            )
        p = sla.solve_discrete_are(a.T, c_m.T, q_filter, v_noise)
    except (ValueError, np.linalg.LinAlgError, ct.ControlArgument) as err:
        raise RrvctlError(
            f"the LQG design failed on the {plant.n_states}-state plant ({err}); design on a "
            "plant reduced to fewer modes (sampled_plant(..., f_max=30))"
        ) from err
    k = np.asarray(k, dtype=float)
    # current-estimator gain (the a-priori covariance P of the filter's Riccati equation)
    m_gain = p @ c_m.T @ np.linalg.inv(c_m @ p @ c_m.T + v_noise)
    n = a.shape[0]  # the plant's states (and the track model's and the biases')
    a_bk = a - b @ k
    i_mc = np.eye(n) - m_gain @ c_m
    a_c, b_c = a_bk @ i_mc, a_bk @ m_gain
    c_c, d_c = -k @ i_mc, -k @ m_gain
    sys = ct.ss(
        a_c,
        b_c,
        c_c,
        d_c,
        plant.dt,
        inputs=control_names(measurements),
        outputs=control_names(COMMAND_INPUTS),
        states=[f"estimate[{i}]" for i in range(n)],
        name="lqg",
    )
    return DiscreteController(
        sys,
        force_limit=force_limit,
        description={
            "design": "LQG (Kalman filter + LQR on the sampled plant)",
            "q_weights": {key: float(v) for key, v in zip(weights, w, strict=True)},
            "r_weight": r_weight,
            "track_noise_m": track_noise,
            "recovery_N": recovery,
            "measurement_noise": noise.tolist(),
            "design_states": n,
            "track_corner_hz": track_corner_hz,
            "bias_drift_m_per_s2": bias_drift,
        },
    )


def _with_bias_states(
    a: np.ndarray,
    b: np.ndarray,
    c_m: np.ndarray,
    k: np.ndarray,
    q_filter: np.ndarray,
    accelerometers: Sequence[int],
    drift: float,
) -> tuple[np.ndarray, ...]:
    """The filter's model with one random-walk bias state per accelerometer: ``A``, ``B``,
    the measurement rows, the LQR gain (zero on the biases) and the process noise (``drift^2``
    on each bias), augmented."""
    n, n_b = a.shape[0], len(accelerometers)
    a_f = np.eye(n + n_b)
    a_f[:n, :n] = a
    b_f = np.vstack([b, np.zeros((n_b, b.shape[1]))])
    reads = np.zeros((c_m.shape[0], n_b))
    reads[list(accelerometers), range(n_b)] = 1.0
    q_f = np.zeros((n + n_b, n + n_b))
    q_f[:n, :n] = q_filter
    q_f[n:, n:] = drift**2 * np.eye(n_b)
    return a_f, b_f, np.hstack([c_m, reads]), np.hstack([k, np.zeros((k.shape[0], n_b))]), q_f


def _with_track_model(
    plant: SampledPlant, corner_hz: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C, D)`` of ``plant`` with each irregularity the state of a first-order
    low-pass driven by the irregularity input: ``eta[k+1] = phi eta[k] + (1 - phi) w[k]``,
    ``phi = exp(-2 pi corner dt)`` (unit gain at DC), the plant's irregularity columns then
    acting from ``eta``."""
    a, b, c, d = plant.a, plant.b, plant.c, plant.d
    irr = plant.input_slice("irregularity")
    n, n_t = a.shape[0], irr.stop - irr.start
    phi = math.exp(-2.0 * math.pi * corner_hz * plant.dt)
    a_t = np.zeros((n + n_t, n + n_t))
    a_t[:n, :n], a_t[:n, n:], a_t[n:, n:] = a, b[:, irr], phi * np.eye(n_t)
    b_t = np.zeros((n + n_t, b.shape[1]))
    b_t[:n] = b
    b_t[:n, irr] = 0.0
    b_t[n:, irr] = (1.0 - phi) * np.eye(n_t)
    c_t = np.hstack([c, d[:, irr]])
    d_t = d.copy()
    d_t[:, irr] = 0.0
    return a_t, b_t, c_t, d_t


FORCE_SCALES = (1.0, 0.7, 0.5, 0.35, 0.25)
"""Factors on the acceptable force of Bryson's rule searched by :func:`lqg_within_limits`
(the default 5 kN down to 1.25 kN, steps of sqrt(2))."""

STROKE_SCALES = (1.0, 0.84, 0.71, 0.59, 0.5, 0.42, 0.35, 0.3, 0.25)
"""Factors on the acceptable secondary stroke searched by :func:`lqg_within_limits` (the
default 20 mm down to 5 mm, steps of 2^(1/4))."""

HARD_CHECKS = ("stable", "stroke_3sigma", "gradient_stroke", "force_peak")
"""Checks a design must pass before any other counts (the hardware's limits and stability);
the margin checks come next (:func:`lqg_within_limits`)."""

_STROKE_OUTPUTS = ("secondary1.stroke", "secondary2.stroke")


@dataclass(frozen=True, eq=False)
class LimitedLQG:
    """The LQG design :func:`lqg_within_limits` chose, and the search that found it.

    Attributes
    ----------
    controller : DiscreteController
        The chosen design.
    force_scale, stroke_scale : float
        Its factors on the acceptable force and stroke of the default weights [-].
    r_weight : float
        Its command weight [1/N^2].
    q_weights : dict of str to float
        Its output weights [1/unit^2].
    meets : bool
        True if it passes every check of the judge; False if no design of the grid did (it
        then passes the :data:`HARD_CHECKS` if any design did).
    failed : tuple of str
        The checks the chosen design fails (empty when ``meets``).
    score : float
        The judge's score of the chosen design (higher is better).
    trials : tuple of dict
        Every design of the grid: ``force_scale``, ``stroke_scale``, ``score``, ``failed``.
    """

    controller: DiscreteController
    force_scale: float
    stroke_scale: float
    r_weight: float
    q_weights: dict[str, float]
    meets: bool
    failed: tuple[str, ...]
    score: float
    trials: tuple[dict[str, Any], ...]

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly summary (without the controller)."""
        return {
            "force_scale": self.force_scale,
            "stroke_scale": self.stroke_scale,
            "acceptable_force_N": 1.0 / math.sqrt(self.r_weight),
            "r_weight": self.r_weight,
            "q_weights": dict(self.q_weights),
            "meets": self.meets,
            "failed": list(self.failed),
            "score": self.score,
            "trials": len(self.trials),
        }


def lqg_within_limits(
    plant: SampledPlant,
    judge: Callable[[DiscreteController], tuple[Mapping[str, bool], float]],
    *,
    force_scales: Sequence[float] = FORCE_SCALES,
    stroke_scales: Sequence[float] = STROKE_SCALES,
    q_weights: Mapping[str, float] | None = None,
    r_weight: float = 1.0 / 5e3**2,
    hard: Sequence[str] = HARD_CHECKS,
    **options: Any,
) -> LimitedLQG:
    """The LQG of :func:`lqg_suspension` with its weights chosen to meet the hardware's limits.

    The default Bryson weights (0.1 m/s^2, 20 mm, 5 kN) ask for more force than a 10 kN
    servo has: on a vertical curve the LQR, weighing the car-body acceleration, holds the car
    body partly at its height and the quasi-static force adds to the random one. This small
    search tightens the two weights that cost force: for every pair of ``force_scales`` (factor
    on the acceptable force, i.e. ``r_weight / s_F^2``) and ``stroke_scales`` (factor on the
    acceptable stroke, the stroke weights divided by ``s_s^2``) it designs the LQG and asks
    ``judge`` for its checks and score. The choice, in this order of preference: the best score
    among the designs that pass every check; else the best among those that pass the ``hard``
    checks (stroke, force, stability: the margins not achievable); else the best score of all.

    Parameters
    ----------
    plant : SampledPlant
        Design plant (as for :func:`lqg_suspension`).
    judge : callable
        ``judge(controller) -> (checks, score)``: a mapping of check name -> passed and a
        score, higher is better (e.g. the worst comfort gain [%]); in the reproduce studies the
        ``checks`` of :func:`rrvctl.tuning.engineering.loop_report` on the full sampled loop
        (3-sigma and quasi-static stroke, force peak, margins, stability).
    force_scales, stroke_scales : sequence of float
        The grid, each factor > 0 (:data:`FORCE_SCALES`, :data:`STROKE_SCALES`).
    q_weights : mapping, optional
        Output weights before scaling (default :data:`DEFAULT_LQG_WEIGHTS`).
    r_weight : float
        Command weight before scaling [1/N^2].
    hard : sequence of str
        Names of the checks that come first (:data:`HARD_CHECKS`).
    **options
        Further keywords of :func:`lqg_suspension` (``recovery``, ``track_noise`` ...).

    Returns
    -------
    LimitedLQG
    """
    if not callable(judge):
        raise ParameterError(
            f"`judge` must be a callable controller -> (checks, score); got {judge!r}"
        )
    f_scales = [_positive(f"force_scales[{i}]", v, "-") for i, v in enumerate(force_scales)]
    s_scales = [_positive(f"stroke_scales[{i}]", v, "-") for i, v in enumerate(stroke_scales)]
    if not f_scales or not s_scales:
        raise ParameterError("`force_scales` and `stroke_scales` must hold at least one factor")
    r_weight = _positive("r_weight", r_weight, "1/N^2")
    base = dict(DEFAULT_LQG_WEIGHTS if q_weights is None else q_weights)
    found = []
    for s_s in s_scales:
        weights = {k: (v / s_s**2 if k in _STROKE_OUTPUTS else v) for k, v in base.items()}
        for s_f in f_scales:
            r = r_weight / s_f**2
            ctrl = lqg_suspension(plant, q_weights=weights, r_weight=r, **options)
            checks, score = judge(ctrl)
            failed = tuple(k for k, ok in checks.items() if not ok)
            found.append((ctrl, s_f, s_s, r, weights, failed, float(score)))

    def rank(entry):
        failed, score = entry[5], entry[6]
        hard_ok = not any(k in hard for k in failed)
        score = score if math.isfinite(score) else -math.inf
        return (not failed, hard_ok, score)

    best = max(found, key=rank)
    ctrl, s_f, s_s, r, weights, failed, score = best
    return LimitedLQG(
        controller=ctrl,
        force_scale=s_f,
        stroke_scale=s_s,
        r_weight=r,
        q_weights={k: float(v) for k, v in weights.items()},
        meets=not failed,
        failed=failed,
        score=score,
        trials=tuple(
            {"force_scale": e[1], "stroke_scale": e[2], "score": e[6], "failed": list(e[5])}
            for e in found
        ),
    )
