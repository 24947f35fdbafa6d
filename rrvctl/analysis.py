"""LTI analysis of the active suspension: closed-loop frequency responses, loop margins, steps.

Owns the LTI views of a controller in its loop that a report or a plot asks for: frequency
responses, steps, poles and margins as results. Must not: compute a sampled margin or form the
sampled plant itself (it calls :mod:`rrvctl.digital`, which owns them), simulate, or judge a
ride cost (:mod:`rrvctl.ridecost`). Neighbours: the loop in :mod:`rrvctl.digital`, the
continuous controllers and :func:`~rrvctl.controllers.closed_loop` in
:mod:`rrvctl.controllers`.

Every active result is that of the digital loop that runs (:mod:`rrvctl.digital`): the plant
and the actuator servo (default the preset's ``[actuator]``) sampled together by a zero-order
hold, the computation delay and the discrete controller. :func:`closed_loop_frequency_response`
evaluates it at ``z = exp(j omega dt)``, :func:`sampled_loop_analysis` and
:func:`loop_margins` give its poles and margins. The paper's continuous loop with an ideal
actuator stays available by name: ``closed_loop_frequency_response(..., ideal=True)`` and
:func:`continuous_loop_margins`.

The continuous responses (passive, and the ideal loop) are computed from the sparse plant
responses and the controller's own frequency response, without forming the closed-loop
StateSpace: with measurements ``m = P_me eta + P_mu u``, outputs ``y = P_ye eta + P_yu u``
and ``u = K m``,

    y = (P_ye + P_yu (I - K P_mu)^-1 K P_me) eta

exactly, at every frequency (the same numbers as ``frequency_response`` of
:func:`rrvctl.controllers.closed_loop`, far faster on the 500-state coupled model).
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import ParameterError
from .frequency import frequency_response, wheel_delays
from .linear import IRREGULARITY_INPUTS, linear_outputs
from .metrics import settling_time
from .model.coupled import CoupledModel
from .reduction import modal_reduction

__all__ = [
    "StepAnalysis",
    "closed_loop_frequency_response",
    "continuous_loop_margins",
    "loop_margins",
    "sampled_loop_analysis",
    "step_analysis",
]


def _plant_columns(model, omega, outputs):
    """Plant responses (n_freq, n_out, 6) for the named outputs."""
    resp = frequency_response(model, omega, outputs=list(outputs))
    return np.transpose(np.asarray(resp.complex).reshape(len(outputs), 6, len(omega)), (2, 0, 1))


def _measurement_response(model, omega, names):
    """Plant responses of the measured signals; ``*_rate`` names are ``j omega`` times the base."""
    valid = linear_outputs(model).names
    base = []
    for name in names:
        root = name[: -len("_rate")] if name.endswith("_rate") and name not in valid else name
        if root not in valid:
            raise ParameterError(f"measurement {name!r} is not an output of the linear model")
        base.append(root)
    h = _plant_columns(model, omega, base)
    for i, name in enumerate(names):
        if name != base[i]:
            h[:, i, :] *= 1j * omega[:, None]
    return h


def _controller_response(controller: Any, omega: NDArray[np.float64]) -> NDArray[np.complex128]:
    """``K(j omega)`` (n_freq, 2, n_meas) of the controller's continuous system."""
    sys = controller.controller_system()
    k = np.asarray(ct.frequency_response(sys, omega).complex)
    k = k.reshape(sys.noutputs, sys.ninputs, len(omega))
    return np.transpose(k, (2, 0, 1))


def closed_loop_frequency_response(
    model: CoupledModel,
    controller: Any,
    omega: ArrayLike,
    *,
    outputs: Sequence[str] = ("carbody.acc_z",),
    speed: float | None = None,
    actuator: Any = None,
    sensors: Any = None,
    ideal: bool = False,
    f_max: float = 100.0,
) -> NDArray[np.complex128]:
    """Frequency response from the track to ``outputs`` with ``controller`` in the loop.

    By default the loop that runs: the plant and the actuator servo sampled together by a
    zero-order hold, the computation delay and the discrete controller
    (:func:`rrvctl.digital.sampled_frequency_response`), at ``z = exp(j omega dt)`` up to the
    Nyquist frequency. With ``ideal=True`` the paper's continuous loop with an ideal actuator
    (the controller's continuous system, no sampling, no delay).

    Parameters
    ----------
    model : CoupledModel
    controller : rrvctl controller, DiscreteController or None
        None gives the passive vehicle (the continuous plant, with or without ``ideal``).
    omega : array_like
        [rad/s]; for the sampled loop at most ``pi / dt``.
    outputs : sequence of str
        Outputs of :func:`rrvctl.linear.linearize` (or of the sampled plant, e.g.
        ``actuator.front``, ``carbody.acc_front``).
    speed : float, optional
        With a speed [m/s] the input is the single track profile under all wheels with the
        exact wheelbase delays (``track.profile``); without, the four wheel inputs.
    actuator : ActuatorParameters, optional
        The actuator of the sampled loop; default ``model.params.actuator`` (the preset's servo
        and computation delay). A controller's own ``actuator_time_constant`` is its first-order
        lag (:func:`rrvctl.digital.loop_actuator`). The passive vehicle has no loop: there it
        has no effect (so one call serves passive and active alike).
    sensors : SensorSet, optional
        Sensors of the sampled loop (their noise does not enter a frequency response).
    ideal : bool
        The paper's continuous ideal-actuator loop instead of the sampled one; not with
        ``actuator``.
    f_max : float
        Modal truncation of the sampled plant [Hz] (with static correction).

    Returns
    -------
    ndarray of complex, shape (n_freq, n_out) with ``speed``, else (n_freq, n_out, 4)

    Notes
    -----
    The sampled response of a continuous output is its value at the sampling instants: up to
    about 0.1-0.2 of the sampling frequency it is the continuous response behind the hold's
    half-sample delay; nearer the Nyquist frequency it is the zero-order-hold equivalent, not
    the continuous motion between samples. The continuous passive and ideal responses come
    from the sparse plant responses and the controller's own frequency response (module
    notes).
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if not isinstance(ideal, bool):
        raise ParameterError(f"`ideal` must be True or False; got {ideal!r}")
    if controller is None or ideal:
        if ideal and actuator is not None:
            raise ParameterError(
                "`ideal=True` is the paper's ideal actuator: do not give an `actuator` too"
            )
        h = _continuous_response(model, controller, omega, outputs)
    else:
        from .digital import sampled_frequency_response

        plant, controller = _sampled_loop_plant(
            model, controller, actuator, sensors, f_max, outputs
        )
        h = sampled_frequency_response(plant, controller, omega, outputs=outputs)
    if speed is None:
        return h
    phase = np.exp(-1j * omega[:, None] * wheel_delays(model, speed)[None, :])
    return np.einsum("koi,ki->ko", h, phase)


def _continuous_response(model, controller, omega, outputs):
    """The continuous passive or ideal-actuator response (n_freq, n_out, 4)."""
    plant_y = _plant_columns(model, omega, outputs)
    h = plant_y[:, :, :4].copy()
    if controller is not None:
        if not callable(getattr(controller, "controller_system", None)):
            raise ParameterError(
                "the continuous ideal-actuator loop needs a continuous controller (with "
                f"controller_system()); got {type(controller).__name__}"
            )
        names = list(controller.measurements)
        plant_m = _measurement_response(model, omega, names)
        k = _controller_response(controller, omega)
        eye = np.eye(len(names))
        for f in range(len(omega)):
            # u = K m, m = P_me eta + P_mu u  ->  u = (I - K P_mu)^-1 K P_me eta
            loop = np.linalg.solve(eye - plant_m[f, :, 4:] @ k[f], plant_m[f, :, :4])
            h[f] += plant_y[f, :, 4:] @ k[f] @ loop
    return h


@functools.lru_cache(maxsize=8)
def _cached_sampled_plant(model, actuator, sensors, f_max, outputs):
    from .digital import sampled_plant

    return sampled_plant(model, actuator=actuator, sensors=sensors, f_max=f_max, outputs=outputs)


def _sampled_loop_plant(model, controller, actuator, sensors, f_max, outputs=()):
    """The sampled plant of the loop that runs (cached: one modal reduction and one matrix
    exponential per model, actuator and output set) and the controller for it."""
    from .digital import COMMAND_INPUTS, _dotted, loop_actuator

    actuator, controller = loop_actuator(model, controller, actuator)
    names = (*outputs, *getattr(controller, "measurements", ()))
    extra = tuple(dict.fromkeys(n for n in map(_dotted, names) if n not in COMMAND_INPUTS))
    return _cached_sampled_plant(model, actuator, sensors, f_max, extra), controller


def sampled_loop_analysis(
    model: CoupledModel,
    controller: Any,
    *,
    actuator: Any = None,
    sensors: Any = None,
    f_max: float = 100.0,
) -> dict[str, Any]:
    """Stability and margins of the digital loop that runs (the one computation for all paths).

    The plant with the actuator servo sampled together exactly, the computation delay and the
    discrete controller (:mod:`rrvctl.digital`); per channel the loop is broken at its
    command with the other channel closed.

    Parameters
    ----------
    model : CoupledModel
    controller : rrvctl controller or DiscreteController
        Sampled at its ``sample_time`` if it has one, else at ``actuator.sample_time``.
    actuator : ActuatorParameters, optional
        Default ``model.params.actuator`` (the preset's servo and delay); a controller's own
        ``actuator_time_constant`` is its first-order lag without delay
        (:func:`rrvctl.digital.loop_actuator`).
    sensors : SensorSet, optional
    f_max : float
        Modal truncation of the plant [Hz].

    Returns
    -------
    dict
        ``{"margins": {"u1": {...}, "u2": {...}}, "sampled_spectral_radius", "stability",
        "dominant_pole_hz", "growth_rate", "actuator", "sample_time_s"}``: the margins of
        :func:`rrvctl.digital.sampled_margins` (``gain_margin_db``, ``phase_margin_deg``,
        ``delay_margin_s``, ``sensitivity_peak`` ...), the closed loop's spectral radius and
        its class (``"stable"``, ``"marginal"``, ``"unstable"``), the growth rate
        ``ln|z| / dt`` [1/s] of its dominant pole.
    """
    from .digital import sampled_margins, sampled_stability
    from .parameters import to_dict

    plant, controller = _sampled_loop_plant(model, controller, actuator, sensors, f_max)
    verdict = sampled_stability(plant, controller)
    return {
        "margins": sampled_margins(plant, controller),
        "sampled_spectral_radius": verdict["spectral_radius"],
        "stability": verdict["classification"],
        "dominant_pole_hz": verdict["frequency_hz"],
        "growth_rate": verdict["growth_rate"],
        "actuator": to_dict(plant.actuator),
        "sample_time_s": plant.dt,
    }


def loop_margins(
    model: CoupledModel, controller: Any, **options: Any
) -> dict[str, dict[str, float]]:
    """Stability margins per channel of the sampled loop that runs (actuator, delay, ZOH).

    The margins of :func:`sampled_loop_analysis` (:func:`rrvctl.digital.sampled_margins`:
    ``gain_margin_db``, ``phase_margin_deg``, ``delay_margin_s``, ``sensitivity_peak``,
    ``gain_crossover_hz``, ``phase_crossover_hz``), the loop broken at ``actuator.u1``
    (bounce) or ``actuator.u2`` (pitch) with the other closed. The paper's continuous,
    ideal-actuator margins are :func:`continuous_loop_margins`. Margins describe a loop that
    is stable when closed: :func:`sampled_loop_analysis` gives its verdict too.

    Parameters
    ----------
    model : CoupledModel
    controller : rrvctl controller or DiscreteController
    **options
        ``actuator``, ``sensors`` and ``f_max``, as in :func:`sampled_loop_analysis`.
    """
    return sampled_loop_analysis(model, controller, **options)["margins"]


def continuous_loop_margins(
    model: CoupledModel, controller: Any, omega: ArrayLike | None = None
) -> dict:
    """Gain and phase margins of each PID channel of the continuous loop (ideal actuator).

    The paper's view, without actuator, sampling or delay: the margins of the loop that runs
    are those of :func:`loop_margins` (:func:`sampled_loop_analysis`).

    The loop transfer of channel ``u1`` is ``L1 = -C1(j w) P_{z,u1}(j w)`` (``e1 = -z``), with
    the other channel open; likewise ``u2`` on the pitch. Margins from python-control's
    ``stability_margins`` on the frequency-response data.

    Returns
    -------
    dict
        ``{"u1": {"gain_margin", "phase_margin_deg", "crossover_hz"}, "u2": {...}}``.
    """
    omega = np.geomspace(2 * np.pi * 0.01, 2 * np.pi * 300, 3000) if omega is None else omega
    omega = np.asarray(omega, dtype=float)
    plant = _plant_columns(model, omega, ["carbody.z", "carbody.pitch"])
    out = {}
    for index, (name, pid) in enumerate((("u1", controller.bounce), ("u2", controller.pitch))):
        # u1 drives front and rear together, u2 in opposition (Eqs. 3-4)
        mix = np.array([1.0, 1.0]) if name == "u1" else np.array([1.0, -1.0])
        p = plant[:, index, 4:] @ mix
        c = np.asarray(ct.frequency_response(pid.transfer_function(), omega).complex).ravel()
        # u = C e with e = -y: negative feedback of the loop transfer L = C P
        loop = ct.frd(c * p, omega)
        gm, pm, _, wpc, wgc, _ = ct.stability_margins(loop, returnall=False)
        out[name] = {
            "gain_margin": float(gm),
            "phase_margin_deg": float(pm),
            "crossover_hz": float(wgc / (2 * np.pi)) if np.isfinite(wgc) else float("nan"),
            "phase_crossover_hz": float(wpc / (2 * np.pi)) if np.isfinite(wpc) else float("nan"),
        }
    return out


@dataclass(frozen=True)
class StepAnalysis:
    """Car-body response to a unit step of the rail level under all four wheels at once.

    Attributes
    ----------
    time : ndarray
        [s]
    response : ndarray
        ``carbody.z`` per metre of step [m/m].
    info : dict
        Peak, final value, overshoot [%] and settling time: python-control's ``step_info``
        (2 % of the final value) when the car body follows the lift (passive, skyhook); an
        absolute band of 2 % of the step when a PID on the absolute height brings it back
        towards 0, where the relative measures of ``step_info`` mean nothing.
    """

    time: NDArray[np.float64]
    response: NDArray[np.float64]
    info: dict[str, float]


@functools.lru_cache(maxsize=8)
def _reduced_model(model: CoupledModel, f_max: float) -> ct.StateSpace:
    """Modal reduction of the model with all its linear outputs (cached: one dense
    eigen-decomposition per model and cut-off, shared by every controller analysed)."""
    from .linear import linearize

    return modal_reduction(linearize(model), f_max=f_max)


def step_analysis(
    model: CoupledModel, controller: Any = None, *, duration: float = 10.0, f_max: float = 100.0
) -> StepAnalysis:
    """Step response on the reduced closed loop (modes up to ``f_max`` [Hz])."""
    from .controllers import closed_loop

    names = ["carbody.z", "carbody.pitch"]
    if controller is not None:
        valid = linear_outputs(model).names
        names += [m for m in controller.measurements if m not in names and m in valid]
    full = _reduced_model(model, f_max)
    rows = [list(full.output_labels).index(n.replace(".", "_")) for n in names]
    plant = ct.ss(
        full.A,
        full.B,
        full.C[rows],
        full.D[rows],
        inputs=full.input_labels,
        outputs=[full.output_labels[r] for r in rows],
        name=full.name,
    )
    sys = plant if controller is None else closed_loop(plant, controller)
    # all four rails lifted together; actuator inputs (passive plant) held at zero
    lift = np.zeros((sys.ninputs, 1))
    lift[[list(sys.input_labels).index(n.replace(".", "_")) for n in IRREGULARITY_INPUTS]] = 1.0
    loop = ct.ss(sys.A, sys.B @ lift, sys.C, sys.D @ lift)
    timepts = np.linspace(0.0, duration, 4001)
    resp = ct.step_response(loop, timepts)
    z = np.asarray(resp.outputs)[list(sys.output_labels).index("carbody_z")].ravel()
    final = float(z[-1])
    info = {"peak": float(np.max(np.abs(z))), "final_value": final}
    if abs(final) > 0.5:  # settles near the lift: python-control's relative measures apply
        stats = ct.step_info(z, timepts, yfinal=final)
        info.update(
            {
                "overshoot_pct": float(stats["Overshoot"]),
                "settling_time_s": float(stats["SettlingTime"]),
            }
        )
    else:
        info.update(
            {
                "overshoot_pct": float("nan"),
                "settling_time_s": settling_time(timepts, z, 0.02, final_value=final),
            }
        )
    return StepAnalysis(timepts, z, info)
