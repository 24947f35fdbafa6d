"""What an active secondary suspension can measure, and the digital filters that use it.

Owns what can be measured and the filters on the measurements: the sensor set, its noise
and anti-aliasing filters, the velocity estimators and the bounce/pitch wiring of channel
controllers. Must not: form or sample the plant (:mod:`rrvctl.digital` does), design gains
(:mod:`rrvctl.baselines`, :mod:`rrvctl.controllers`), or import the loop. Neighbours: the
servo in :mod:`rrvctl.actuator`, the sampled plant whose outputs these signals are in
:mod:`rrvctl.digital`.

Measured signals (outputs of :func:`rrvctl.digital.sampled_plant`, inputs of the controllers):

- ``sensor.acc_front``, ``sensor.acc_rear``: car-body accelerometers above the front and rear
  bogie centres (``x = +l1, -l1``) [m/s^2], ``carbody.acc_z +- l1 carbody.acc_pitch``;
- ``sensor.stroke_front``, ``sensor.stroke_rear``: displacement transducers across the front
  and rear secondary suspensions (``secondary1.stroke``, ``secondary2.stroke``, extension
  positive) [m].

Each measured channel passes an analogue anti-aliasing filter before the converter samples it
(:attr:`SensorSet.antialias_hz`, :func:`antialias_filter`: second-order Butterworth, 200 Hz by
default for the 1 kHz sampling); it is part of the continuous plant that
:func:`rrvctl.digital.sampled_plant` samples, and the simulator integrates it on the
measurements it hands to the controller.

No sensor gives the absolute car-body displacement or velocity. The absolute velocity comes
from a band-limited integration of the acceleration, ``s / (s + omega_c)^2`` (an integrator
behind a second-order high-pass, so neither an accelerometer offset nor a steady
acceleration, e.g. on a vertical curve, leaves a velocity: the car body follows the track's
design geometry). :func:`complementary_velocity` blends it with the stroke rate below
``omega_c`` (Li & Goodall, "Linear and non-linear skyhook damping control laws for active
railway suspensions", Control Engineering Practice 7 (1999) 843-850).

Every filter is exact zero-order-hold sampled (the measurements are sampled and held by the
converter) and is a discrete python-control ``StateSpace`` with named signals, so it can be
put in series with any channel controller (:func:`bounce_pitch_controller`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ._validation import non_negative as _non_negative
from ._validation import positive as _positive
from .exceptions import ParameterError
from .signals import control_names

__all__ = [
    "ACCELEROMETERS",
    "ESTIMATES",
    "MEASUREMENTS",
    "NOISE_INPUTS",
    "STROKE_SENSORS",
    "SensorSet",
    "absolute_velocity_estimator",
    "antialias_filter",
    "bounce_pitch_controller",
    "complementary_velocity",
    "stroke_estimator",
    "zoh",
]

ACCELEROMETERS = ("sensor.acc_front", "sensor.acc_rear")
STROKE_SENSORS = ("sensor.stroke_front", "sensor.stroke_rear")
MEASUREMENTS = ACCELEROMETERS + STROKE_SENSORS
"""The measured signals, in the order of the sampled plant's measurement outputs."""
NOISE_INPUTS = ("noise.acc_front", "noise.acc_rear", "noise.stroke_front", "noise.stroke_rear")
"""Sensor-noise inputs of the sampled plant: unit-variance white sequences, one per sample,
scaled by the :class:`SensorSet` noise levels."""
ESTIMATES = {
    "velocity": ("estimate.vel_z", "estimate.vel_pitch"),
    "stroke": ("estimate.stroke_z", "estimate.stroke_pitch"),
}
"""Output names of the estimators: bounce and pitch components of each kind."""
COMMANDS = ("actuator.u1", "actuator.u2")


@dataclass(frozen=True)
class SensorSet:
    """Car-body accelerometers above each bogie and secondary stroke sensors.

    Parameters
    ----------
    highpass_hz : float
        Corner ``f_c`` of the band-limited integration ``s / (s + omega_c)^2`` that makes the
        absolute velocity from the acceleration, and of the complementary filter, > 0 [Hz].
        Below it the car body follows the track geometry; keep it well below the car-body
        modes (1-2 Hz).
    acceleration_noise : float
        Rms noise of each accelerometer sample, >= 0 [m/s^2].
    stroke_noise : float
        Rms noise of each stroke sample, >= 0 [m].
    antialias_hz : float or None
        Cutoff of the analogue anti-aliasing filter on every measured channel, a second-order
        Butterworth low pass ``w^2 / (s^2 + sqrt(2) w s + w^2)`` [Hz], below the Nyquist
        frequency of the sampling; None: no filter (an ideal sampler). Default 200 Hz, a fifth
        of the 1 kHz sampling rate (see Notes).

    Notes
    -----
    Noise is white from sample to sample (a converter's quantisation and electronic noise),
    uncorrelated between sensors; the sampled plant has one unit-variance input per sensor
    (:data:`NOISE_INPUTS`) scaled by these levels. It enters at the converter, after the
    anti-aliasing filter.

    The anti-aliasing cutoff is a compromise: at 200 Hz the filter attenuates by 16 dB at the
    500 Hz Nyquist frequency and by 28 dB at 1 kHz (what would alias to DC): the wheel-rail
    and rail-mode content of the accelerometer signals, hundreds of Hz and above, reaches the
    controller 6-25 times smaller; below the 10 Hz servo its phase lag is ``sqrt(2) f /
    f_c`` rad (4 deg at 10 Hz), about a 1.1 ms delay, of the order of the one-sample
    computation delay already in the loop. A cutoff of 100 Hz would halve the aliased
    amplitude again but double the lag; 250 Hz and above leaves the Nyquist band
    barely attenuated by a second-order filter.
    """

    highpass_hz: float = 0.2
    acceleration_noise: float = 0.0
    stroke_noise: float = 0.0
    antialias_hz: float | None = 200.0

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "highpass_hz", _positive("sensors.highpass_hz", self.highpass_hz, "Hz")
        )
        for name, unit in (("acceleration_noise", "m/s^2"), ("stroke_noise", "m")):
            value = _non_negative(f"sensors.{name}", getattr(self, name), unit)
            object.__setattr__(self, name, value)
        if self.antialias_hz is not None:
            value = _positive("sensors.antialias_hz", self.antialias_hz, "Hz")
            if value <= 10.0 * self.highpass_hz:
                raise ParameterError(
                    "`sensors.antialias_hz` must be > 10 `sensors.highpass_hz` = "
                    f"{10.0 * self.highpass_hz:g} Hz (the measured band lies between them); "
                    f"got {value:g}"
                )
            object.__setattr__(self, "antialias_hz", value)

    def check_sampling(self, dt: float) -> None:
        """Refuse an anti-aliasing cutoff at or above the Nyquist frequency ``1 / (2 dt)``.

        Raises
        ------
        ParameterError
            Naming ``sensors.antialias_hz``, the Nyquist frequency and the value.
        """
        if self.antialias_hz is not None and self.antialias_hz >= 0.5 / dt:
            raise ParameterError(
                f"`sensors.antialias_hz` must be below the Nyquist frequency 1/(2 dt) = "
                f"{0.5 / dt:g} Hz of the {dt:g} s sampling (a filter above it does not stop "
                f"aliasing); got {self.antialias_hz:g}"
            )

    @property
    def noise_levels(self) -> NDArray[np.float64]:
        """Rms noise of :data:`MEASUREMENTS`, in order [m/s^2, m/s^2, m, m]."""
        a, s = self.acceleration_noise, self.stroke_noise
        return np.array([a, a, s, s])


def antialias_filter(
    sensors: SensorSet,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The anti-aliasing filter of one measured channel, ``(A, B, C)`` (no feedthrough).

    ``H(s) = w^2 / (s^2 + sqrt(2) w s + w^2)``, ``w = 2 pi antialias_hz``, with the states
    ``(y, y' / w)`` (both of the signal's size: well conditioned); unit DC gain. Empty
    matrices (shapes ``(0, 0)``, ``(0, 1)``, ``(1, 0)``) when ``antialias_hz`` is None.
    """
    if sensors.antialias_hz is None:
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0))
    w, r2 = 2.0 * np.pi * sensors.antialias_hz, np.sqrt(2.0)
    a = np.array([[0.0, w], [-w, -r2 * w]])
    b = np.array([[0.0], [w]])
    c = np.array([[1.0, 0.0]])
    return a, b, c


def zoh(
    a: NDArray, b: NDArray, c: NDArray, d: NDArray, dt: float
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Exact zero-order-hold sampling ``exp([[A, B], [0, 0]] dt)`` of ``(A, B, C, D)``."""
    dt = _positive("dt", dt, "s")
    a, b = np.atleast_2d(np.asarray(a, dtype=float)), np.asarray(b, dtype=float)
    n = a.shape[0] if a.size else 0
    b = b.reshape(n, -1) if n else b.reshape(0, -1)
    m = b.shape[1]
    if n == 0:
        return np.zeros((0, 0)), b, np.asarray(c, dtype=float), np.asarray(d, dtype=float)
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a
    block[:n, n:] = b
    phi = sla.expm(block * dt)
    return phi[:n, :n].copy(), phi[:n, n:].copy(), np.asarray(c, float), np.asarray(d, float)


def _bounce_pitch(l1: float) -> NDArray[np.float64]:
    """(front, rear) -> (bounce, pitch) of a pair at ``x = +-l1``: mean and difference/2 l1."""
    return np.array([[0.5, 0.5], [0.5 / l1, -0.5 / l1]])


def _filter_ss(
    num: Sequence[float], den: Sequence[float], mix: NDArray, dt: float, inputs, outputs, name
) -> ct.StateSpace:
    """``num/den`` on each of the two mixed signals, sampled with ZOH, as a discrete system."""
    one = ct.ss(ct.tf(num, den))
    return _component_pair_ss(_arrays(one), mix, dt, inputs, outputs, name)


def _arrays(sys: ct.StateSpace) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """``(A, B, C, D)`` of ``sys`` as float arrays."""
    return tuple(np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))


def _component_pair_ss(
    component: tuple[NDArray, NDArray, NDArray, NDArray],
    mix: NDArray,
    dt: float,
    inputs: Sequence[str],
    outputs: Sequence[str],
    name: str,
) -> ct.StateSpace:
    """Two copies of one component's realisation, fed by ``mix @ inputs``, sampled with ZOH.

    Parameters
    ----------
    component : tuple of ndarray
        ``(A, B, C, D)`` of the continuous realisation of one component (bounce or pitch).
    mix : ndarray, shape (2 m, n_inputs)
        The inputs of the first copy (rows ``:m``) and of the second (rows ``m:``) from the
        system's inputs, ``m`` being the component's number of inputs.
    dt : float
        Sample time [s].
    inputs, outputs : sequence of str
        Dotted signal names; ``name`` is also the prefix of the state names.
    """
    a1, b1, c1, d1 = component
    a = sla.block_diag(a1, a1)
    b = sla.block_diag(b1, b1) @ mix
    c = sla.block_diag(c1, c1)
    d = sla.block_diag(d1, d1) @ mix
    ad, bd, cd, dd = zoh(a, b, c, d, dt)
    return ct.ss(
        ad,
        bd,
        cd,
        dd,
        dt,
        inputs=control_names(inputs),
        outputs=control_names(outputs),
        states=[f"{name}{k}" for k in range(ad.shape[0])],
        name=name,
    )


def absolute_velocity_estimator(
    sensors: SensorSet, *, l1: float, dt: float, name: str = "velocity_estimator"
) -> ct.StateSpace:
    """Car-body absolute bounce and pitch velocity from the two accelerometers.

    ``estimate.vel_z = F(s) (acc_front + acc_rear) / 2``,
    ``estimate.vel_pitch = F(s) (acc_front - acc_rear) / (2 l1)``, with the band-limited
    integrator ``F(s) = s / (s + omega_c)^2`` (``omega_c = 2 pi highpass_hz``), ZOH sampled.

    Parameters
    ----------
    sensors : SensorSet
    l1 : float
        Half the bogie spacing (the accelerometers' distance from the car-body centre) [m].
    dt : float
        Sample time [s].
    name : str
    """
    l1 = _positive("l1", l1, "m")
    w = 2.0 * np.pi * sensors.highpass_hz
    return _filter_ss(
        [1.0, 0.0],
        [1.0, 2.0 * w, w * w],
        _bounce_pitch(l1),
        dt,
        ACCELEROMETERS,
        ESTIMATES["velocity"],
        name,
    )


def stroke_estimator(*, l1: float, dt: float, name: str = "stroke_estimator") -> ct.StateSpace:
    """Bounce and pitch components of the secondary stroke (static, no state).

    ``estimate.stroke_z = (stroke_front + stroke_rear) / 2`` [m],
    ``estimate.stroke_pitch = (stroke_front - stroke_rear) / (2 l1)`` [rad].
    """
    l1 = _positive("l1", l1, "m")
    _positive("dt", dt, "s")
    return ct.ss(
        np.zeros((0, 0)),
        np.zeros((0, 2)),
        np.zeros((2, 0)),
        _bounce_pitch(l1),
        dt,
        inputs=control_names(STROKE_SENSORS),
        outputs=control_names(ESTIMATES["stroke"]),
        name=name,
    )


def complementary_velocity(
    sensors: SensorSet, *, l1: float, dt: float, name: str = "complementary_velocity"
) -> ct.StateSpace:
    """Complementary-filtered car-body velocity: absolute above ``f_c``, relative below.

    ``v = H(s) v_abs + (1 - H(s)) v_rel`` with ``H(s) = s^2 / (s + omega_c)^2``, ``v_abs``
    the integrated acceleration and ``v_rel`` the stroke rate, i.e. from the sensors::

        v = s / (s + omega_c)^2 * a  +  s (2 omega_c s + omega_c^2) / (s + omega_c)^2 * stroke

    for the bounce and pitch components (Li & Goodall 1999). Both terms vanish at DC: a steady
    acceleration or stroke (a vertical curve, a gradient, a load change) asks no force, so a
    skyhook on ``v`` lets the car body follow the track geometry, while above ``f_c`` it damps
    the absolute motion. Inputs: the four :data:`MEASUREMENTS`; outputs
    ``estimate.vel_z``, ``estimate.vel_pitch`` [m/s, rad/s].
    """
    l1 = _positive("l1", l1, "m")
    w = 2.0 * np.pi * sensors.highpass_hz
    den = [1.0, 2.0 * w, w * w]
    mix = _bounce_pitch(l1)
    acc = ct.ss(ct.tf([1.0, 0.0], den))
    rel = ct.ss(ct.tf([2.0 * w, w * w, 0.0], den))
    # one realisation per component: [a; stroke] -> v, a 4-state system per component
    (aa, ba, ca, da), (ar, br, cr, dr) = _arrays(acc), _arrays(rel)
    a1 = sla.block_diag(aa, ar)
    b1 = sla.block_diag(ba, br)  # inputs (a, stroke)
    c1 = np.hstack([ca, cr])
    d1 = np.hstack([da, dr])
    # components: bounce uses (a_b, s_b), pitch (a_p, s_p); inputs (af, ar, sf, sr)
    sel = np.zeros((4, 4))
    sel[0:1, 0:2] = mix[0]  # a_b
    sel[1:2, 2:4] = mix[0]  # s_b
    sel[2:3, 0:2] = mix[1]  # a_p
    sel[3:4, 2:4] = mix[1]  # s_p
    return _component_pair_ss((a1, b1, c1, d1), sel, dt, MEASUREMENTS, ESTIMATES["velocity"], name)


def bounce_pitch_controller(
    estimator: ct.StateSpace,
    bounce: ct.StateSpace | float,
    pitch: ct.StateSpace | float,
    *,
    name: str = "controller",
) -> ct.StateSpace:
    """Series connection: an estimator's two outputs, then one SISO law per channel.

    ``actuator.u1 = bounce(z) * estimator output 0``, ``actuator.u2 = pitch(z) * output 1``
    (front = u1 + u2, rear = u1 - u2). Signs are the caller's: for negative feedback of a
    velocity ``v`` the bounce law is ``-c`` (skyhook) or ``-C_PID(z)``.

    Parameters
    ----------
    estimator : control.StateSpace
        Discrete, two outputs (e.g. :func:`complementary_velocity`).
    bounce, pitch : control.StateSpace or float
        Discrete SISO laws with the estimator's ``dt``, or static gains [N per unit].
    name : str

    Returns
    -------
    control.StateSpace
        Discrete; the estimator's inputs, outputs ``actuator_u1``, ``actuator_u2`` [N].
    """
    if not isinstance(estimator, ct.StateSpace) or estimator.dt in (0, None, True):
        raise ParameterError("`estimator` must be a discrete control.StateSpace with a dt")
    if estimator.noutputs != 2:
        raise ParameterError(f"`estimator` must have 2 outputs; got {estimator.noutputs}")
    dt = float(estimator.dt)
    laws = []
    for label, law in (("bounce", bounce), ("pitch", pitch)):
        if isinstance(law, ct.StateSpace):
            if law.ninputs != 1 or law.noutputs != 1:
                raise ParameterError(f"`{label}` must be SISO")
            if not np.isclose(float(law.dt or 0.0), dt, rtol=1e-9):
                raise ParameterError(f"`{label}.dt` must be {dt:g} s; got {law.dt}")
            laws.append(tuple(np.asarray(m, dtype=float) for m in (law.A, law.B, law.C, law.D)))
        else:
            gain = float(law)
            laws.append((np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[gain]])))
    (a1, b1, c1, d1), (a2, b2, c2, d2) = laws
    nl = a1.shape[0] + a2.shape[0]
    al = np.zeros((nl, nl))
    al[: a1.shape[0], : a1.shape[0]] = a1
    al[a1.shape[0] :, a1.shape[0] :] = a2
    bl = np.zeros((nl, 2))
    bl[: a1.shape[0], 0:1] = b1
    bl[a1.shape[0] :, 1:2] = b2
    cl = np.zeros((2, nl))
    cl[0:1, : a1.shape[0]] = c1
    cl[1:2, a1.shape[0] :] = c2
    dl = sla.block_diag(d1, d2)
    ae, be, ce, de = (
        np.asarray(m, dtype=float) for m in (estimator.A, estimator.B, estimator.C, estimator.D)
    )
    ne = ae.shape[0]
    a = np.zeros((ne + nl, ne + nl))
    a[:ne, :ne] = ae
    a[ne:, :ne] = bl @ ce
    a[ne:, ne:] = al
    b = np.vstack([be, bl @ de])
    c = np.hstack([dl @ ce, cl])
    d = dl @ de
    states = list(estimator.state_labels) + [f"{name}_law{k}" for k in range(nl)]
    return ct.ss(
        a,
        b,
        c,
        d,
        dt,
        inputs=list(estimator.input_labels),
        outputs=control_names(COMMANDS),
        states=states,
        name=name,
    )
