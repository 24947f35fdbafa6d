"""Active secondary suspension controllers: the paper's PID, skyhook and LQR.

Owns the paper's continuous controllers and their closed loop with the continuous plant.
Must not: sample a loop or compute its margins (:mod:`rrvctl.digital`), know the sensors'
filters (:mod:`rrvctl.sensors`) or the GA (:mod:`rrvctl.tuning`). Neighbours: the digital
baselines in :mod:`rrvctl.baselines`, the sampled loop that discretises these controllers in
:mod:`rrvctl.digital`, their LTI reports in :mod:`rrvctl.analysis`.

Every controller here is a frozen dataclass that implements the simulator's
:class:`rrvctl.simulate.Controller` protocol (``measurements``, ``force_limit``,
``actuator_time_constant``, ``discretize(dt)``, ``describe()``) and also gives its continuous
python-control ``StateSpace`` (``controller_system()``) for :func:`closed_loop` with the plant of
:func:`rrvctl.linear.linearize`.

Conventions (paper Eqs. (3)-(4)): the actuator pair in secondary suspension ``i`` pushes the car
body up and the bogie down; the paper's bounce force ``u1`` and pitch force ``u2`` give::

    front = u1 + u2,   rear = u1 - u2

so the car body receives ``2 u1`` vertically and the moment ``2 u2 l1`` (nose up). The
regulation error is ``e = 0 - y`` (zero reference), so positive gains are negative feedback.

Python-control cannot represent ``Kp + Ki/s + Kd s`` as a ``StateSpace`` (it is improper) and has
no ``pid()``: :class:`PID` uses the filtered derivative ``Kd s / (tau s + 1)``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

import control as ct
import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ._validation import non_negative as _non_negative
from ._validation import optional_positive as _optional_positive
from ._validation import positive as _positive
from .exceptions import ParameterError, RrvctlError
from .linear import ACTUATOR_INPUTS, MIXING
from .signals import control_name, control_names

__all__ = [
    "DEFAULT_LQR_WEIGHTS",
    "DEFAULT_R_WEIGHT",
    "LQR_MEASUREMENTS",
    "MEASURED_SIGNALS",
    "PAPER_GAINS",
    "PID",
    "LQRDesign",
    "LQRSuspension",
    "PIDGains",
    "PIDSuspension",
    "Skyhook",
    "closed_loop",
    "lqr_suspension",
]

ACTUATOR_OUTPUTS = tuple(control_names(ACTUATOR_INPUTS))  # ("actuator_front", "actuator_rear")

MEASURED_SIGNALS: Mapping[str, tuple[str, str]] = MappingProxyType(
    {
        "displacement": ("carbody.z", "carbody.pitch"),
        "velocity": ("carbody.vel_z", "carbody.vel_pitch"),
        "acceleration": ("carbody.acc_z", "carbody.acc_pitch"),
    }
)
"""What :class:`PIDSuspension` feeds back: ``measured`` -> (bounce signal, pitch signal)."""


# --------------------------------------------------------------------------------------------
# validation helpers (the checks themselves live in rrvctl._validation)


def _check_actuator(obj: Any, prefix: str) -> None:
    """Validate ``force_limit``, ``actuator_time_constant`` and ``sample_time`` of ``obj``."""
    object.__setattr__(
        obj, "sample_time", _optional_positive(f"{prefix}.sample_time", obj.sample_time, "s")
    )
    object.__setattr__(
        obj, "force_limit", _optional_positive(f"{prefix}.force_limit", obj.force_limit, "N")
    )
    object.__setattr__(
        obj,
        "actuator_time_constant",
        _optional_positive(f"{prefix}.actuator_time_constant", obj.actuator_time_constant, "s"),
    )


def _dotted(name: str) -> str:
    """The rrvctl spelling of a signal name: ``carbody_vel_z`` -> ``carbody.vel_z``.

    Every rrvctl signal is ``<body>.<quantity>`` with no underscore in ``<body>``, so the first
    underscore of the python-control spelling is the separator.
    """
    if "." in name or "_" not in name:
        return name
    body, _, quantity = name.partition("_")
    return f"{body}.{quantity}"


# --------------------------------------------------------------------------------------------
# linear-system helpers


def _zoh(
    a: NDArray, b: NDArray, c: NDArray, d: NDArray, dt: float
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Exact zero-order-hold discretisation: ``exp([[A, B], [0, 0]] dt)``."""
    dt = _positive("dt", dt, "s")
    n, m = b.shape
    if n == 0:
        return np.zeros((0, 0)), np.zeros((0, m)), np.ascontiguousarray(c), np.ascontiguousarray(d)
    block = np.zeros((n + m, n + m))
    block[:n, :n] = a
    block[:n, n:] = b
    phi = sla.expm(block * dt)
    # contiguous copies: the simulator's compiled kernels are specialised on the layout
    return (
        np.ascontiguousarray(phi[:n, :n]),
        np.ascontiguousarray(phi[:n, n:]),
        np.ascontiguousarray(c),
        np.ascontiguousarray(d),
    )


def _with_lag(
    a: NDArray, b: NDArray, c: NDArray, d: NDArray, tau: float | None
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Series connection with the actuator lag ``1 / (tau s + 1)`` on each output."""
    if tau is None:
        return a, b, c, d
    n, p = a.shape[0], c.shape[0]
    a_out = np.zeros((n + p, n + p))
    a_out[:n, :n] = a
    a_out[n:, :n] = c / tau
    a_out[n:, n:] = -np.eye(p) / tau
    b_out = np.vstack([b, d / tau])
    c_out = np.hstack([np.zeros((p, n)), np.eye(p)])
    return a_out, b_out, c_out, np.zeros_like(d)


def _controller_ss(
    matrices: tuple[NDArray, NDArray, NDArray, NDArray],
    *,
    measurements: Sequence[str],
    states: Sequence[str],
    tau: float | None,
    name: str,
) -> ct.StateSpace:
    """Continuous controller from the measurements to ``actuator_front``/``actuator_rear``."""
    a, b, c, d = _with_lag(*matrices, tau)
    states = list(states) + (["lag_front", "lag_rear"] if tau is not None else [])
    return ct.ss(
        a,
        b,
        c,
        d,
        inputs=control_names(measurements),
        outputs=list(ACTUATOR_OUTPUTS),
        states=states,
        name=name,
    )


def _static(gain: NDArray) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """``(A, B, C, D)`` of a static gain (no state)."""
    p, m = gain.shape
    return (
        np.zeros((0, 0)),
        np.zeros((0, m)),
        np.zeros((p, 0)),
        np.array(gain, dtype=float, order="C"),
    )


def _measurement_rows(plant: ct.StateSpace, names: Sequence[str]) -> tuple[NDArray, NDArray]:
    """Rows ``(C_m, D_m)`` of named measurements on the plant's state and inputs.

    A name that is a plant output takes its row. A name ``<signal>_rate`` (e.g.
    ``secondary1.stroke_rate``, which the simulator records but :func:`~rrvctl.linear.linearize`
    does not output) is the time derivative of the output ``<signal>``: ``C A x + C B u``, exact
    when ``<signal>`` has no feedthrough.
    """
    labels = list(plant.output_labels)
    c_rows, d_rows = [], []
    for name in names:
        cn = control_name(name)
        if cn in labels:
            i = labels.index(cn)
            c_rows.append(plant.C[i])
            d_rows.append(plant.D[i])
            continue
        base = cn.removesuffix("_rate")
        if base != cn and base in labels:
            i = labels.index(base)
            if np.any(plant.D[i]):
                raise ParameterError(
                    f"measurement {name!r}: the rate of {base!r} is defined only for an output "
                    "without feedthrough"
                )
            c_rows.append(plant.C[i] @ plant.A)
            d_rows.append(plant.C[i] @ plant.B)
            continue
        raise ParameterError(
            f"measurement {name!r} is neither an output of the plant nor the rate of one; "
            f"outputs: {', '.join(labels)}"
        )
    n, m = plant.nstates, plant.ninputs
    return (
        np.array(c_rows, dtype=float).reshape(len(names), n),
        np.array(d_rows, dtype=float).reshape(len(names), m),
    )


def _actuator_columns(plant: ct.StateSpace) -> list[int]:
    labels = list(plant.input_labels)
    missing = [a for a in ACTUATOR_OUTPUTS if a not in labels]
    if missing:
        raise ParameterError(
            f"the plant must have the actuator inputs {', '.join(ACTUATOR_OUTPUTS)} "
            "(linearize(model, actuators='front_rear')); got inputs "
            f"{', '.join(labels)}"
        )
    return [labels.index(a) for a in ACTUATOR_OUTPUTS]


# --------------------------------------------------------------------------------------------
# PID


@dataclass(frozen=True)
class PIDGains:
    """Gains of one PID channel.

    Parameters
    ----------
    kp : float
        Proportional gain, >= 0 [N per unit of the measured signal, e.g. N/m, N/rad].
    ki : float
        Integral gain, >= 0 [N per (unit s)].
    kd : float
        Derivative gain, >= 0 [N s per unit].
    """

    kp: float
    ki: float
    kd: float

    def __post_init__(self) -> None:
        for name, unit in (("kp", "N/unit"), ("ki", "N/(unit s)"), ("kd", "N s/unit")):
            value = _non_negative(f"PIDGains.{name}", getattr(self, name), unit)
            object.__setattr__(self, name, value)

    def as_dict(self) -> dict[str, float]:
        """``{"kp": ..., "ki": ..., "kd": ...}``."""
        return {"kp": self.kp, "ki": self.ki, "kd": self.kd}


def _gains(value: Any, path: str) -> PIDGains:
    if isinstance(value, PIDGains):
        return value
    if isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 3:
        return PIDGains(*value)
    raise ParameterError(f"`{path}` must be PIDGains or a (kp, ki, kd) triple; got {value!r}")


PAPER_GAINS: Mapping[str, PIDGains] = MappingProxyType(
    {
        "u1": PIDGains(kp=3535659.0, ki=68314788.0, kd=32983.0),
        "u2": PIDGains(kp=13313522.0, ki=14352104.0, kd=258263.0),
    }
)
"""Table 2 of Talebitooti & Bayat (2017): GA-optimised gains of the bounce (``u1``) and pitch
(``u2``) PIDs, on the car-body displacement [m] and pitch [rad]. Use
``PIDSuspension.from_gains(**PAPER_GAINS)``."""


@dataclass(frozen=True)
class PID:
    """One PID channel with a filtered derivative, ``u = C(s) e``.

    ``C(s) = kp + ki / s + kd s / (tau s + 1)``  (paper Eq. (10) with the derivative filtered).

    Parameters
    ----------
    gains : PIDGains or (kp, ki, kd)
        See :class:`PIDGains`.
    derivative_time_constant : float
        ``tau`` of the derivative filter, > 0 [s]. The default 1e-3 s is a 160 Hz filter, well
        above the loop bandwidth of a secondary suspension (a few Hz).

    Notes
    -----
    The filter is needed, not cosmetic: a pure derivative ``kd s`` is improper (its gain grows
    without bound), python-control cannot turn it into a ``StateSpace``, and neither a
    simulator nor a real controller can implement it. Python-control's own
    ``rootlocus_pid_designer`` uses the same form. (Simulink's PID block, with which the paper
    was presumably built, filters by default with ``N = 100``, i.e. ``tau = 0.01`` s.)

    Realisation (:meth:`state_space`): the integral of the error and the error low-pass
    filtered by ``1 / (tau s + 1)``, so the derivative term is ``kd (e - e_f) / tau``::

        x_i' = e,   x_f' = (e - x_f) / tau,   u = ki x_i - (kd/tau) x_f + (kp + kd/tau) e

    A state whose gain is zero (``ki = 0`` or ``kd = 0``) is left out: kept, it would be an
    uncontrollable pole at 0 or ``-1/tau`` in every closed loop.
    """

    gains: PIDGains
    derivative_time_constant: float = 1e-3

    def __post_init__(self) -> None:
        object.__setattr__(self, "gains", _gains(self.gains, "PID.gains"))
        object.__setattr__(
            self,
            "derivative_time_constant",
            _positive("PID.derivative_time_constant", self.derivative_time_constant, "s"),
        )

    def _matrices(self) -> tuple[NDArray, NDArray, NDArray, NDArray, list[str]]:
        kp, ki, kd = self.gains.kp, self.gains.ki, self.gains.kd
        tau = self.derivative_time_constant
        a, b, c, states = [], [], [], []
        if ki > 0:
            a.append(0.0)
            b.append(1.0)
            c.append(ki)
            states.append("integral")
        if kd > 0:
            a.append(-1.0 / tau)
            b.append(1.0 / tau)
            c.append(-kd / tau)
            states.append("filter")
        n = len(a)
        return (
            np.diag(a).reshape(n, n),
            np.array(b).reshape(n, 1),
            np.array(c).reshape(1, n),
            np.array([[kp + kd / tau]]),
            states,
        )

    def transfer_function(
        self, *, inputs: str = "e", outputs: str = "u", name: str | None = None
    ) -> ct.TransferFunction:
        """``kp + ki/s + kd s/(tau s + 1)`` as a python-control ``TransferFunction``.

        Parameters
        ----------
        inputs, outputs : str
            Signal names (python-control spelling, no dots).
        name : str, optional
            System name.
        """
        kp, ki, kd = self.gains.kp, self.gains.ki, self.gains.kd
        tau = self.derivative_time_constant
        # Common denominator of the terms present: s (tau s + 1), s, (tau s + 1) or 1.
        den = np.array([1.0])
        if ki > 0:
            den = np.polymul(den, [1.0, 0.0])
        if kd > 0:
            den = np.polymul(den, [tau, 1.0])
        num = kp * den
        if ki > 0:
            num = np.polyadd(num, ki * np.polydiv(den, [1.0, 0.0])[0])
        if kd > 0:
            num = np.polyadd(num, kd * np.polymul([1.0, 0.0], np.polydiv(den, [tau, 1.0])[0]))
        return ct.tf(num, den, inputs=inputs, outputs=outputs, name=name)

    def state_space(
        self, *, inputs: str = "e", outputs: str = "u", name: str | None = None
    ) -> ct.StateSpace:
        """The realisation of the class Notes (up to 2 states) as a ``StateSpace``.

        Parameters
        ----------
        inputs, outputs, name : str
            As in :meth:`transfer_function` (``name`` optional).
        """
        a, b, c, d, states = self._matrices()
        return ct.ss(a, b, c, d, inputs=inputs, outputs=outputs, states=states, name=name)

    def discretize(self, dt: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Exact zero-order-hold discretisation ``(A, B, C, D)`` of :meth:`state_space`.

        Parameters
        ----------
        dt : float
            Sample time [s].
        """
        a, b, c, d, _ = self._matrices()
        return _zoh(a, b, c, d, dt)


# --------------------------------------------------------------------------------------------
# the paper's PID suspension


@dataclass(frozen=True)
class PIDSuspension:
    """The paper's active secondary suspension: bounce and pitch PIDs and the mixer.

    ``u1 = C_1(s) e1``, ``u2 = C_2(s) e2`` with ``e1 = -carbody.z``, ``e2 = -carbody.pitch``
    (or their velocities or accelerations, see ``measured``), then ``front = u1 + u2``,
    ``rear = u1 - u2`` (paper Eqs. (3), (4), (10)).

    Parameters
    ----------
    bounce : PID
        The ``u1`` channel [N per m, m/s or m/s^2 of the car-body bounce signal].
    pitch : PID
        The ``u2`` channel [N per rad, rad/s or rad/s^2 of the car-body pitch signal].
    measured : {"displacement", "velocity", "acceleration"}
        Fed-back signals (:data:`MEASURED_SIGNALS`). The default is what the paper's Table 2
        gains imply: the regulation error of Eq. (11) is the car-body displacement.
    force_limit : float, optional
        Saturation of each actuator command [N] (time-domain simulation only; the linear
        :meth:`controller_system` is unsaturated).
    actuator_time_constant : float, optional
        First-order actuator lag ``1 / (tau_a s + 1)`` [s]; None for an ideal force.
    sample_time : float, optional
        Sample time of the digital controller in the time-domain simulator [s] (a multiple of
        the simulation step); None samples at every step.

    Notes
    -----
    Acceleration feedback: the car-body acceleration of the linear plant has direct
    feedthrough from the actuator force, so closing that loop in python-control is an
    algebraic loop (``interconnect`` fails). :func:`closed_loop` therefore requires
    ``actuator_time_constant`` for ``measured="acceleration"`` (the lag is physical anyway).
    The time-domain simulator samples the measurement and holds the command for one step, so it
    runs acceleration feedback with or without a lag.
    """

    bounce: PID
    pitch: PID
    measured: str = "displacement"
    force_limit: float | None = None
    actuator_time_constant: float | None = None
    sample_time: float | None = None

    def __post_init__(self) -> None:
        for label in ("bounce", "pitch"):
            if not isinstance(getattr(self, label), PID):
                raise ParameterError(
                    f"`PIDSuspension.{label}` must be a PID; got {getattr(self, label)!r}"
                )
        if self.measured not in MEASURED_SIGNALS:
            raise ParameterError(
                f"`PIDSuspension.measured` must be one of {', '.join(MEASURED_SIGNALS)}; "
                f"got {self.measured!r}"
            )
        _check_actuator(self, "PIDSuspension")

    @classmethod
    def from_gains(
        cls,
        u1: PIDGains | Sequence[float],
        u2: PIDGains | Sequence[float],
        *,
        derivative_time_constant: float = 1e-3,
        **kwargs: Any,
    ) -> PIDSuspension:
        """Build from ``(kp, ki, kd)`` of ``u1`` (bounce) and ``u2`` (pitch).

        ``PIDSuspension.from_gains(**PAPER_GAINS)`` is the paper's controller. Other keywords
        (``measured``, ``force_limit``, ``actuator_time_constant``) go to the constructor.
        """
        tau = derivative_time_constant
        return cls(bounce=PID(_gains(u1, "u1"), tau), pitch=PID(_gains(u2, "u2"), tau), **kwargs)

    @property
    def measurements(self) -> tuple[str, ...]:
        """The fed-back signals, e.g. ``("carbody.z", "carbody.pitch")``."""
        return MEASURED_SIGNALS[self.measured]

    def _matrices(self) -> tuple[tuple[NDArray, NDArray, NDArray, NDArray], list[str]]:
        """Continuous ``(A, B, C, D)`` from the measurements to (front, rear), and states."""
        a1, b1, c1, d1, s1 = self.bounce._matrices()
        a2, b2, c2, d2, s2 = self.pitch._matrices()
        states = [f"bounce_{s}" for s in s1] + [f"pitch_{s}" for s in s2]
        return _mix(a1, b1, c1, d1, a2, b2, c2, d2), states

    def discretize(self, dt: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """Exact ZOH discretisation ``(A, B, C, D)``: measurements -> (front, rear) commands.

        The two PIDs block-diagonally, the error sign ``e = -y`` and the mixing matrix
        ``[[1, 1], [1, -1]]``. Actuator lag and saturation are applied by the simulator.

        Parameters
        ----------
        dt : float
            Sample time [s].
        """
        (a, b, c, d), _ = self._matrices()
        return _zoh(a, b, c, d, dt)

    def controller_system(self, name: str = "pid") -> ct.StateSpace:
        """Continuous ``StateSpace`` from the measurements to the actuator forces.

        Inputs are the python-control names of :attr:`measurements` (``carbody_z``,
        ``carbody_pitch``), outputs ``actuator_front`` and ``actuator_rear`` [N], after the
        actuator lag when ``actuator_time_constant`` is set. Saturation is time-domain only.
        """
        matrices, states = self._matrices()
        return _controller_ss(
            matrices,
            measurements=self.measurements,
            states=states,
            tau=self.actuator_time_constant,
            name=name,
        )

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description (for the simulation provenance)."""
        return {
            "kind": "pid",
            "measured": self.measured,
            "measurements": list(self.measurements),
            "u1": self.bounce.gains.as_dict(),
            "u2": self.pitch.gains.as_dict(),
            "derivative_time_constant_s": [
                self.bounce.derivative_time_constant,
                self.pitch.derivative_time_constant,
            ],
            "force_limit_N": self.force_limit,
            "actuator_time_constant_s": self.actuator_time_constant,
            "sample_time_s": self.sample_time,
        }


def _block_diag(m1: NDArray, m2: NDArray) -> NDArray:
    """``scipy.linalg.block_diag(m1, m2)`` of two matrices (a tenth of its time: GA loops)."""
    m1, m2 = np.atleast_2d(m1), np.atleast_2d(m2)
    (r1, c1), (r2, c2) = m1.shape, m2.shape
    out = np.zeros((r1 + r2, c1 + c2), dtype=np.result_type(m1, m2))
    out[:r1, :c1] = m1
    out[r1:, c1:] = m2
    return out


def _mix(a1, b1, c1, d1, a2, b2, c2, d2) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """Two SISO channels on ``e = -y``, then ``(front, rear) = MIXING @ (u1, u2)``."""
    a = _block_diag(a1, a2)
    b = -_block_diag(b1, b2)  # e = 0 - y
    c = MIXING @ _block_diag(c1, c2)
    d = -MIXING @ _block_diag(d1, d2)
    n = a1.shape[0] + a2.shape[0]
    return a.reshape(n, n), b.reshape(n, 2), c.reshape(2, n), d


# --------------------------------------------------------------------------------------------
# skyhook


@dataclass(frozen=True)
class Skyhook:
    """Skyhook damping of the car body (Karnopp, Crosby & Harwood 1974).

    ``u1 = -c_bounce carbody.vel_z``, ``u2 = -c_pitch carbody.vel_pitch``, then
    ``front = u1 + u2``, ``rear = u1 - u2``: the car body feels a damper to the inertial
    frame of ``2 c_bounce`` [N s/m] in bounce and ``2 l1 c_pitch`` [N m s/rad] in pitch. A
    static gain, no controller state.

    Parameters
    ----------
    c_bounce : float
        Bounce gain, from 0 to 1e12 [N s/m] (force of each actuator per m/s of car-body velocity;
        :data:`rrvctl.limits.MAX_SKYHOOK_GAIN`).
    c_pitch : float
        Pitch gain, from 0 to 1e12 [N s/rad] (force pair ``u2`` per rad/s of car-body pitch rate).
    force_limit : float, optional
        Saturation of each actuator command [N] (time-domain only).
    actuator_time_constant : float, optional
        First-order actuator lag [s].
    """

    c_bounce: float
    c_pitch: float
    force_limit: float | None = None
    actuator_time_constant: float | None = None
    sample_time: float | None = None

    measurements = MEASURED_SIGNALS["velocity"]

    def __post_init__(self) -> None:
        from .limits import MAX_SKYHOOK_GAIN

        for name, unit in (("c_bounce", "N s/m"), ("c_pitch", "N s/rad")):
            value = _non_negative(f"Skyhook.{name}", getattr(self, name), unit)
            if value > MAX_SKYHOOK_GAIN:
                raise ParameterError(
                    f"`Skyhook.{name}` must be <= {MAX_SKYHOOK_GAIN:g} [{unit}] (beyond, the "
                    f"loop's response overflows); got {value:g}"
                )
            object.__setattr__(self, name, value)
        _check_actuator(self, "Skyhook")

    @property
    def gain(self) -> NDArray[np.float64]:
        """``D`` (2 x 2) from (vel_z, vel_pitch) to (front, rear) [N s/m, N s/rad]."""
        return -MIXING @ np.diag([self.c_bounce, self.c_pitch])

    def discretize(self, dt: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """``(A, B, C, D)`` of the static gain (no state); ``dt`` [s] is only checked."""
        _positive("dt", dt, "s")
        return _static(self.gain)

    def controller_system(self, name: str = "skyhook") -> ct.StateSpace:
        """Continuous ``StateSpace``: ``carbody_vel_z``, ``carbody_vel_pitch`` ->
        ``actuator_front``, ``actuator_rear`` [N] (with the actuator lag if set)."""
        return _controller_ss(
            _static(self.gain),
            measurements=self.measurements,
            states=[],
            tau=self.actuator_time_constant,
            name=name,
        )

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description (for the simulation provenance)."""
        return {
            "kind": "skyhook",
            "measurements": list(self.measurements),
            "c_bounce_N_s_per_m": self.c_bounce,
            "c_pitch_N_s_per_rad": self.c_pitch,
            "force_limit_N": self.force_limit,
            "actuator_time_constant_s": self.actuator_time_constant,
            "sample_time_s": self.sample_time,
        }


# --------------------------------------------------------------------------------------------
# LQR

LQR_MEASUREMENTS = (
    "carbody.z",
    "carbody.pitch",
    "carbody.vel_z",
    "carbody.vel_pitch",
    "secondary1.stroke",
    "secondary2.stroke",
    "secondary1.stroke_rate",
    "secondary2.stroke_rate",
)
"""Default measurements of :func:`lqr_suspension`: car-body motion (inertial sensors) and the
secondary strokes and stroke rates (displacement transducers across the actuators). Together
they give the car body's and the two bogie frames' vertical displacements and velocities."""

DEFAULT_LQR_WEIGHTS: Mapping[str, float] = MappingProxyType(
    {
        "carbody.acc_z": 1.0 / 0.05**2,
        "carbody.acc_pitch": 1.0 / 0.05**2,
        "secondary1.stroke": 1.0 / 0.01**2,
        "secondary2.stroke": 1.0 / 0.01**2,
    }
)
"""Default output weights of :func:`lqr_suspension` (Bryson's rule, 1 / acceptable value^2):
0.05 m/s^2 and 0.05 rad/s^2 of car-body acceleration, 10 mm of secondary stroke."""

DEFAULT_R_WEIGHT = 1.0 / 5e3**2
"""Default weight on each actuator force [1/N^2]: 5 kN acceptable (Bryson's rule)."""


@dataclass(frozen=True, eq=False)
class LQRDesign:
    """What :func:`lqr_suspension` computed on its design plant.

    Attributes
    ----------
    state_gain : ndarray, shape (2, n_states)
        Full-state LQR gain ``K`` from ``ct.lqr``, ``u = -K x`` (front, rear) [N per state unit].
    states : tuple of str
        The design plant's state names (python-control spelling).
    poles : ndarray of complex, shape (n_states,)
        Closed-loop poles with full-state feedback [rad/s].
    output_feedback_poles : ndarray of complex, shape (n_states,)
        Closed-loop poles of the design plant with the projected output feedback actually used
        [rad/s].
    projection_residual : float
        ``||K - K_m C_m||_F / ||K||_F``: the part of the state gain the measurements cannot
        reproduce (0 when they determine the state).
    q_weights : dict of str to float
        Output weights used [1 / unit^2].
    r_weight : float
        Actuator-force weight [1/N^2].
    """

    state_gain: NDArray[np.float64]
    states: tuple[str, ...]
    poles: NDArray[np.complex128]
    output_feedback_poles: NDArray[np.complex128]
    projection_residual: float
    q_weights: dict[str, float]
    r_weight: float


@dataclass(frozen=True, eq=False)
class LQRSuspension:
    """Static output feedback ``(front, rear) = -gain @ m`` from an LQR design.

    Made by :func:`lqr_suspension`; a static gain, no controller state.

    Parameters
    ----------
    gain : array_like, shape (2, n_measurements)
        [N per unit of each measurement].
    measurements : sequence of str
        rrvctl names of the fed-back signals (either spelling accepted); every one must be a
        linear signal the simulator records (:func:`rrvctl.simulate.signal_names`).
    force_limit : float, optional
        Saturation of each actuator command [N] (time-domain only).
    actuator_time_constant : float, optional
        First-order actuator lag [s] (the design assumes an ideal force).
    design : LQRDesign, optional
        The design record (full-state gain, poles).
    """

    gain: NDArray[np.float64]
    measurements: tuple[str, ...]
    force_limit: float | None = None
    actuator_time_constant: float | None = None
    sample_time: float | None = None
    design: LQRDesign | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        names = tuple(_dotted(str(m)) for m in self.measurements)
        if not names:
            raise ParameterError("`LQRSuspension.measurements` must not be empty")
        gain = np.array(self.gain, dtype=float)
        if gain.shape != (2, len(names)) or not np.all(np.isfinite(gain)):
            raise ParameterError(
                f"`LQRSuspension.gain` must be a finite (2, {len(names)}) array [N/unit]; got "
                f"shape {gain.shape}"
            )
        gain.setflags(write=False)
        object.__setattr__(self, "measurements", names)
        object.__setattr__(self, "gain", gain)
        _check_actuator(self, "LQRSuspension")

    def discretize(self, dt: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """``(A, B, C, D)`` of the static gain ``D = -gain``; ``dt`` [s] is only checked."""
        _positive("dt", dt, "s")
        return _static(-self.gain)

    def controller_system(self, name: str = "lqr") -> ct.StateSpace:
        """Continuous ``StateSpace`` from the measurements to ``actuator_front`` and
        ``actuator_rear`` [N] (with the actuator lag if set)."""
        return _controller_ss(
            _static(-self.gain),
            measurements=self.measurements,
            states=[],
            tau=self.actuator_time_constant,
            name=name,
        )

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description (for the simulation provenance)."""
        out: dict[str, Any] = {
            "kind": "lqr",
            "measurements": list(self.measurements),
            "gain": self.gain.tolist(),
            "force_limit_N": self.force_limit,
            "actuator_time_constant_s": self.actuator_time_constant,
            "sample_time_s": self.sample_time,
        }
        if self.design is not None:
            out["q_weights"] = dict(self.design.q_weights)
            out["r_weight"] = self.design.r_weight
            out["projection_residual"] = self.design.projection_residual
        return out


def lqr_suspension(
    plant: ct.StateSpace,
    *,
    q_weights: Mapping[str, float] | None = None,
    r_weight: float = DEFAULT_R_WEIGHT,
    measurements: Sequence[str] = LQR_MEASUREMENTS,
    force_limit: float | None = None,
    actuator_time_constant: float | None = None,
) -> LQRSuspension:
    """LQR active suspension designed on a small plant, applied as static output feedback.

    Minimises ``J = int (y^T Q_y y + u^T R u) dt`` with ``u = (front, rear)`` [N] and ``y``
    the weighted outputs (default car-body accelerations and secondary strokes). ``y = C x +
    D u`` (the accelerations feel the actuator force directly), so in the state::

        Q = C^T Q_y C,   N = C^T Q_y D,   R = r I + D^T Q_y D

    and ``K`` comes from ``ct.lqr(A, B, Q, R, N)``, ``u = -K x``.

    Parameters
    ----------
    plant : control.StateSpace
        A small design plant with inputs ``actuator_front``, ``actuator_rear`` and the
        weighted outputs, e.g. the rigid-track 10-DOF vehicle
        ``linearize(build_model(params, track="rigid"))`` (20 states). Full-state design on
        the ~500-state coupled model is neither practical nor measurable.
    q_weights : mapping of str to float, optional
        Output name (either spelling) -> weight [1/unit^2]; default
        :data:`DEFAULT_LQR_WEIGHTS`.
    r_weight : float
        Weight on each actuator force, > 0 [1/N^2]; default :data:`DEFAULT_R_WEIGHT`.
    measurements : sequence of str
        Fed-back signals; default :data:`LQR_MEASUREMENTS`. Each must be a plant output or the
        ``_rate`` of one (see Notes), without feedthrough from the actuators.
    force_limit, actuator_time_constant : float, optional
        Passed to :class:`LQRSuspension` [N], [s]; the design assumes an ideal actuator.

    Returns
    -------
    LQRSuspension
        With ``design`` holding the full-state gain and both sets of closed-loop poles.

    Notes
    -----
    What is measured: the simulator records car-body displacements, velocities and
    accelerations, bogie and wheelset displacements and suspension strokes and stroke rates,
    but no bogie pitch rate or wheelset velocity, so full-state feedback of the 20 vehicle
    states is not available. The controller therefore uses static output feedback on the
    measurements ``m = C_m x``, with the gain projected from the LQR state gain by least
    squares: ``K_m = K C_m^+`` (``K_m C_m`` is the closest reproduction of ``K``;
    ``design.projection_residual`` says how close). With the default measurements the car body
    and the bogie bounce are fully measured, and what is lost is the small LQR gain on bogie
    pitch and the wheelsets; the optimality of LQR does not carry over, so check
    ``design.output_feedback_poles`` (and :func:`closed_loop` on the coupled plant).

    A measurement ``<signal>_rate`` that is not a plant output is the time derivative of the
    output ``<signal>``: a row ``C A`` (the stroke rates of the simulator).

    The design feeds back the absolute car-body displacement (like the paper's PID): in effect
    a "skyhook" spring and damper with the secondary spring largely cancelled. On a real line
    gradients and vertical curves make that an absolute reference that drifts (a high-pass
    filter on the measurement is the usual remedy); the local excitations used here do not
    show it. On the ~500-state coupled plant ``ct.lqr`` fails to find a solution (the lightly
    damped rail modes), which is raised as :class:`~rrvctl.exceptions.RrvctlError`.
    """
    if not isinstance(plant, ct.StateSpace) or not plant.isctime():
        raise ParameterError("`plant` must be a continuous-time control.StateSpace")
    act = _actuator_columns(plant)
    r_weight = _positive("r_weight", r_weight, "1/N^2")
    weights = dict(DEFAULT_LQR_WEIGHTS if q_weights is None else q_weights)
    if not weights:
        raise ParameterError("`q_weights` must weight at least one output")
    labels = list(plant.output_labels)
    rows, w = [], []
    for key, value in weights.items():
        cn = control_name(key)
        if cn not in labels:
            raise ParameterError(
                f"`q_weights` key {key!r} is not an output of the plant; outputs: "
                f"{', '.join(labels)}"
            )
        rows.append(labels.index(cn))
        w.append(_non_negative(f"q_weights[{key!r}]", value, "1/unit^2"))
    a, b = plant.A, plant.B[:, act]
    c_y, d_y, q_y = plant.C[rows], plant.D[rows][:, act], np.diag(w)
    q = c_y.T @ q_y @ c_y
    n_cross = c_y.T @ q_y @ d_y
    r = r_weight * np.eye(2) + d_y.T @ q_y @ d_y
    q, r = 0.5 * (q + q.T), 0.5 * (r + r.T)  # exactly symmetric for ct.lqr
    try:
        k, _, poles = ct.lqr(a, b, q, r, n_cross)
    except (ValueError, np.linalg.LinAlgError, ct.ControlArgument) as err:
        raise RrvctlError(
            f"the LQR design failed on the {plant.nstates}-state plant ({err}); design on a "
            "small, stabilisable plant such as the rigid-track vehicle"
        ) from err
    names = tuple(_dotted(m) for m in measurements)
    c_m, d_m = _measurement_rows(plant, names)
    if np.any(d_m[:, act]):
        bad = names[int(np.flatnonzero(np.any(d_m[:, act] != 0, axis=1))[0])]
        raise ParameterError(
            f"measurement {bad!r} has feedthrough from the actuator force: static feedback of "
            "it is an algebraic loop; measure displacements, velocities or strokes"
        )
    k_m = k @ np.linalg.pinv(c_m)
    residual = float(np.linalg.norm(k - k_m @ c_m) / np.linalg.norm(k))
    design = LQRDesign(
        state_gain=k,
        states=tuple(plant.state_labels),
        poles=np.asarray(poles, dtype=complex),
        output_feedback_poles=np.linalg.eigvals(a - b @ k_m @ c_m),
        projection_residual=residual,
        q_weights={_dotted(key): float(v) for key, v in zip(weights, w, strict=True)},
        r_weight=r_weight,
    )
    return LQRSuspension(
        gain=k_m,
        measurements=names,
        force_limit=force_limit,
        actuator_time_constant=actuator_time_constant,
        design=design,
    )


# --------------------------------------------------------------------------------------------
# closed loop


def closed_loop(
    plant: ct.StateSpace,
    controller: Any,
    *,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    name: str | None = None,
) -> ct.StateSpace:
    """The plant with the controller in the loop, by ``ct.interconnect``.

    The controller reads its measurements from the plant's outputs and drives the plant's
    ``actuator_front`` and ``actuator_rear`` inputs; saturation is left out (linear).

    Parameters
    ----------
    plant : control.StateSpace
        ``linearize(model)`` (front/rear actuator inputs) or any plant with those inputs and
        the controller's measurements as outputs (a ``<signal>_rate`` measurement may be the
        derivative of an output, see :func:`lqr_suspension`).
    controller : PIDSuspension, Skyhook or LQRSuspension
        Anything with ``measurements`` and ``controller_system()``.
    inputs : sequence of str, optional
        External inputs of the closed loop (either spelling); default every plant input but
        the actuators (the irregularities).
    outputs : sequence of str, optional
        Outputs (either spelling); default every plant output followed by the actuator forces
        ``actuator_front``, ``actuator_rear`` [N].
    name : str, optional
        Default ``"<plant>_<controller>"``.

    Returns
    -------
    control.StateSpace
        States: the plant's, then the controller's.

    Raises
    ------
    ParameterError
        If a measurement is missing, or the loop is algebraic (a measurement with feedthrough
        from the actuators fed back through a controller with feedthrough: set the
        controller's ``actuator_time_constant``).
    """
    if not isinstance(plant, ct.StateSpace) or not plant.isctime():
        raise ParameterError("`plant` must be a continuous-time control.StateSpace")
    if not callable(getattr(controller, "controller_system", None)):
        raise ParameterError(
            "`controller` must provide controller_system() (PIDSuspension, Skyhook, "
            f"LQRSuspension); got {type(controller).__name__}"
        )
    act = _actuator_columns(plant)
    measurements = [control_name(m) for m in controller.measurements]
    ctrl = controller.controller_system()
    if ctrl.name == plant.name:
        raise ParameterError(f"the plant and the controller have the same name {plant.name!r}")
    c_m, d_m = _measurement_rows(plant, measurements)
    loop = ctrl.D @ d_m[:, act]
    if np.any(loop):
        raise ParameterError(
            "algebraic loop: the measurements "
            f"{', '.join(controller.measurements)} respond instantly to the actuator force and "
            "the controller has direct feedthrough; model the actuator "
            "(`actuator_time_constant`)"
        )
    labels = list(plant.output_labels)
    extra = [m for m in measurements if m not in labels]
    if extra:  # derived outputs (rates) appended to the plant
        rows = [measurements.index(m) for m in extra]
        plant = ct.ss(
            plant.A,
            plant.B,
            np.vstack([plant.C, c_m[rows]]),
            np.vstack([plant.D, d_m[rows]]),
            states=list(plant.state_labels),
            inputs=list(plant.input_labels),
            outputs=labels + extra,
            name=plant.name,
        )
    out_labels = list(plant.output_labels)
    in_labels = list(plant.input_labels)

    def resolve(names: Sequence[str], valid: Sequence[str], what: str) -> list[str]:
        chosen = []
        for n in names:
            cn = control_name(n)
            if cn not in valid:
                raise ParameterError(f"unknown {what} {n!r}; valid: {', '.join(valid)}")
            chosen.append(cn)
        return chosen

    external = [lab for i, lab in enumerate(in_labels) if i not in act]
    inputs = external if inputs is None else resolve(inputs, external, "input")
    outputs = labels + list(ACTUATOR_OUTPUTS) if outputs is None else outputs
    outputs = resolve(outputs, out_labels + list(ACTUATOR_OUTPUTS), "output")

    # Index-tuple signal specs: no parsing of names (a name like rail_w[12] reads as a slice).
    connections = [[(0, act[j]), (1, j)] for j in range(2)]
    connections += [[(1, j), (0, out_labels.index(m))] for j, m in enumerate(measurements)]
    outlist = [
        (1, ACTUATOR_OUTPUTS.index(o)) if o in ACTUATOR_OUTPUTS else (0, out_labels.index(o))
        for o in outputs
    ]
    return ct.interconnect(
        [plant, ctrl],
        connections=connections,
        inplist=[(0, in_labels.index(i)) for i in inputs],
        outlist=outlist,
        inputs=inputs,
        outputs=outputs,
        name=name or f"{plant.name}_{ctrl.name}",
        check_unused=False,
    )
