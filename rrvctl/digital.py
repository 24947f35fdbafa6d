"""The digital loop exactly as it runs: sampled plant, actuator, delay and discrete controller.

Owns the sampled loop itself: the plant and servo sampled together, the delay chain, the
discrete controller and the loop's poles and margins (the one place margins are computed).
Must not: hold a controller design (that is :mod:`rrvctl.controllers`, :mod:`rrvctl.baselines`),
a ride cost (:mod:`rrvctl.ridecost`) or a report wrapper (:mod:`rrvctl.analysis`), nor import
any of them. Neighbours: the servo's matrices in :mod:`rrvctl.actuator`, the measured signals
and their filters in :mod:`rrvctl.sensors`, the pole classes in :mod:`rrvctl.stability`.

One computation of the sampled-data loop serves every path (tuning, analysis, Bode, comfort,
the simulator's check): the continuous vehicle-track plant (modal reduction of
:func:`rrvctl.linear.linearize`) in series with the actuator servo
(:func:`rrvctl.actuator.actuator_matrices`) is sampled **together** with a zero-order hold on
the command; the computation delay is a chain of held commands; the controller is a discrete
state space. A first-order lag applied to the command and then treated as a held force is not
the same system (it drops the force's evolution within the sample) and can hide instability.

API
---
- :func:`sampled_plant` -> :class:`SampledPlant`: ``system`` is a discrete python-control
  ``StateSpace`` (``dt`` = the controller's sample time) with inputs
  ``contact1.irregularity`` ... ``contact4.irregularity`` [m] (held over each sample),
  ``noise.acc_front`` ... ``noise.stroke_rear`` (unit-variance sensor noise,
  :data:`rrvctl.sensors.NOISE_INPUTS`) and the commands ``actuator.u1``, ``actuator.u2`` [N]
  (bounce and pitch: front = u1 + u2, rear = u1 - u2); outputs the measurements
  ``sensor.acc_front``, ``sensor.acc_rear`` [m/s^2], ``sensor.stroke_front``,
  ``sensor.stroke_rear`` [m], then :data:`PERFORMANCE_OUTPUTS`.
- :func:`discrete_controller`: any rrvctl controller, or a discrete ``StateSpace``, as a
  discrete ``StateSpace`` from its measurements to ``actuator.u1``, ``actuator.u2``.
- :func:`sampled_closed_loop`: the closed loop from the irregularities (optionally the noise)
  to the performance outputs and the commands.
- :func:`sampled_frequency_response`: the closed loop's frequency response at
  ``z = exp(j omega dt)`` (the curves of ``rrvctl bode --control`` and of the spectral comfort).
- :func:`loop_actuator`: the actuator and controller of the loop that runs (the preset's
  servo by default; a controller's own first-order lag becomes the plant's actuator).
- :func:`sampled_stability`, :func:`sampled_spectral_radius`: the closed loop's poles.
- :func:`sampled_margins`: per channel (``u1``, ``u2``) gain, phase and delay margins and the
  sensitivity peak of the loop broken at that command with the other channel closed.

(python-control spells every name with an underscore: ``actuator_u1``, ``sensor_acc_front``.)
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import control as ct
import numpy as np
import scipy.linalg as sla
import scipy.optimize as so
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from ._validation import positive as _positive
from .actuator import actuator_matrices
from .exceptions import ParameterError
from .linear import IRREGULARITY_INPUTS, MIXING, linearize
from .parameters import ActuatorParameters
from .reduction import modal_reduction
from .sensors import ACCELEROMETERS, MEASUREMENTS, NOISE_INPUTS, SensorSet, antialias_filter
from .signals import control_name, control_names
from .stability import DEFAULT_RTOL, classify_stability

__all__ = [
    "CHANNELS",
    "COMMAND_INPUTS",
    "PERFORMANCE_OUTPUTS",
    "DiscreteController",
    "SampledPlant",
    "closed_loop_matrices",
    "discrete_controller",
    "loop_actuator",
    "loop_transfer",
    "margin_sizes",
    "measurement_bias_response",
    "measurement_noise_rms",
    "sampled_closed_loop",
    "sampled_disk_margin",
    "sampled_frequency_response",
    "sampled_margins",
    "sampled_plant",
    "sampled_spectral_radius",
    "sampled_stability",
    "stationary_covariance",
]

CHANNELS = ("u1", "u2")
COMMAND_INPUTS = ("actuator.u1", "actuator.u2")
FORCE_COMMANDS = ("actuator.front", "actuator.rear")
PERFORMANCE_OUTPUTS = (
    "carbody.acc_z",
    "carbody.acc_pitch",
    "carbody.acc_front",
    "carbody.acc_rear",
    "secondary1.stroke",
    "secondary2.stroke",
    "actuator.front",
    "actuator.rear",
    "carbody.z",
    "carbody.pitch",
    "carbody.vel_z",
    "carbody.vel_pitch",
    "contact1.force",
    "contact2.force",
    "contact3.force",
    "contact4.force",
    "carbody.acc_front_end",
    "carbody.acc_rear_end",
)
"""Performance outputs of the sampled plant after the measurements: car-body bounce and pitch
acceleration [m/s^2, rad/s^2], the car-body vertical acceleration above the front and rear
bogie [m/s^2], the secondary strokes [m], the actuator forces [N], the car-body displacement
and velocity (true values, for the paper's formulation) [m, rad, m/s, rad/s], the dynamic
wheel-rail forces [N] and the car-body vertical acceleration at its front and rear ends
(``x = +-L/2``) [m/s^2]."""

_LINEAR_OUTPUTS = (
    "carbody.z",
    "carbody.pitch",
    "carbody.vel_z",
    "carbody.vel_pitch",
    "carbody.acc_z",
    "carbody.acc_pitch",
    "carbody.acc_front",
    "carbody.acc_rear",
    "carbody.acc_front_end",
    "carbody.acc_rear_end",
    "secondary1.stroke",
    "secondary2.stroke",
    "contact1.force",
    "contact2.force",
    "contact3.force",
    "contact4.force",
)


def _system_matrix(name: str, what: str) -> property:
    """A read-only property returning ``system.<name>``, the StateSpace's own array."""
    return property(
        lambda self: getattr(self.system, name), doc=f"{what} matrix of :attr:`system`."
    )


@dataclass(frozen=True, eq=False)
class SampledPlant:
    """The exact sampled plant ``s+ = A s + B w``, ``y = C s + D w`` (see the module notes).

    Attributes
    ----------
    system : control.StateSpace
        Discrete, ``dt`` [s]; inputs :attr:`inputs`, outputs :attr:`outputs` (python-control
        spelling).
    a, b, c, d : ndarray
        ``system``'s matrices (contiguous float64), for fast loops.
    dt : float
        Sample time [s].
    actuator : ActuatorParameters
    sensors : SensorSet
    f_max : float or None
        Modal truncation frequency [Hz] (None: full order).
    n_plant, n_actuator, n_delay : int
        State counts of the vehicle-track modes, the actuator servos and the delay chain; the
        state is ``(plant modes, actuator states, anti-aliasing filter states, delayed
        commands)``.
    inputs, outputs : tuple of str
        Dotted names.
    """

    system: ct.StateSpace
    dt: float
    actuator: ActuatorParameters
    sensors: SensorSet
    f_max: float | None
    n_plant: int
    n_actuator: int
    n_delay: int
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    l1: float
    n_antialias: int = 0
    """States of the anti-aliasing filters (2 per measured channel; 0 without filters)."""
    _index: dict[str, int] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        self._index.update({name: i for i, name in enumerate(self.outputs)})
        self._index.update({control_name(name): i for i, name in enumerate(self.outputs)})

    a = _system_matrix("A", "State")
    b = _system_matrix("B", "Input")
    c = _system_matrix("C", "Output")
    d = _system_matrix("D", "Feedthrough")

    @property
    def n_states(self) -> int:
        """Number of states."""
        return self.a.shape[0]

    def output_index(self, name: str) -> int:
        """Row of the output ``name`` (either spelling)."""
        try:
            return self._index[name]
        except KeyError:
            raise ParameterError(
                f"{name!r} is not an output of the sampled plant; outputs: "
                f"{', '.join(self.outputs)}"
            ) from None

    def input_slice(self, kind: str) -> slice:
        """Columns of ``"irregularity"`` (4), ``"noise"`` (4) or ``"command"`` (2) inputs."""
        return {"irregularity": slice(0, 4), "noise": slice(4, 8), "command": slice(8, 10)}[kind]


def sampled_plant(
    model: Any,
    *,
    actuator: ActuatorParameters | None = None,
    sensors: SensorSet | None = None,
    dt: float | None = None,
    f_max: float | None = 100.0,
    outputs: Sequence[str] = (),
) -> SampledPlant:
    """Plant and actuator sampled together exactly (zero-order hold on the command).

    Parameters
    ----------
    model : CoupledModel
        From :func:`rrvctl.model.build_model`.
    actuator : ActuatorParameters, optional
        Default ``model.params.actuator`` (the preset's ``[actuator]``).
    sensors : SensorSet, optional
        Default :class:`~rrvctl.sensors.SensorSet` ``()`` (no noise, the 200 Hz
        anti-aliasing filters).
    dt : float, optional
        Sample time [s]; default ``actuator.sample_time``.
    f_max : float or None
        Keep the plant modes up to ``f_max`` [Hz] (modal truncation with static correction,
        :func:`rrvctl.reduction.modal_reduction`); None keeps the full order.
    outputs : sequence of str, optional
        More outputs, after :data:`PERFORMANCE_OUTPUTS`: any output of
        :func:`rrvctl.linear.linearize` (``bogie1.z``, ``wheelset2.z``, ``primary1.stroke``
        ...), or ``<signal>_rate`` of one of its displacements (``secondary1.stroke_rate``:
        the row ``C A`` of the full model, exact); names already present are not repeated.

    Returns
    -------
    SampledPlant

    Notes
    -----
    With ``x`` the plant state, ``x_a`` the actuator states and ``c = MIXING (u1, u2)`` the
    applied (front, rear) commands, the continuous augmented system is::

        [x; x_a]' = [[A, B_f C_a], [0, A_a]] [x; x_a] + [B_eta; 0] eta + [B_f D_a; B_a] c

    and, with the sensors' anti-aliasing filter (:func:`rrvctl.sensors.antialias_filter`,
    ``sensors.antialias_hz``), its states ``x_f`` driven by the continuous measured signals
    ``m = C_m [x; x_a] + D_m,eta eta + D_m,c c``: ``x_f' = A_F x_f + B_F m``; the measurement
    outputs are then the filter outputs ``C_F x_f`` (no feedthrough). The whole is
    sampled as one with ``exp([[A_aug, B_aug], [0, 0]] dt)``; the irregularities are held over
    the sample like the command (at 1 kHz the hold of a track input is well resolved). With
    ``computation_delay_samples = d`` the command ``u[k]`` computed from the measurements of
    sample ``k`` is applied over ``[t_{k+d}, t_{k+d+1})``: the states ``w_1 .. w_d`` hold the
    ``d`` previous commands. Built with single-threaded BLAS (deterministic eigenvectors).
    """
    actuator = model.params.actuator if actuator is None else actuator
    if not isinstance(actuator, ActuatorParameters):
        raise ParameterError(f"`actuator` must be ActuatorParameters; got {actuator!r}")
    sensors = SensorSet() if sensors is None else sensors
    if not isinstance(sensors, SensorSet):
        raise ParameterError(f"`sensors` must be a SensorSet; got {sensors!r}")
    dt = actuator.sample_time if dt is None else _positive("dt", dt, "s")
    present = set(MEASUREMENTS) | set(PERFORMANCE_OUTPUTS)
    extra = tuple(dict.fromkeys(_dotted(str(o)) for o in outputs if _dotted(str(o)) not in present))
    with threadpool_limits(1):
        return _sampled_plant(model, actuator, sensors, dt, f_max, extra)


def _linear_rows(model: Any, extra: Sequence[str]) -> ct.StateSpace:
    """:func:`linearize` with :data:`_LINEAR_OUTPUTS`, ``extra`` outputs and their rates."""
    from .linear import linear_outputs

    valid = linear_outputs(model).names
    base = list(_LINEAR_OUTPUTS)
    for name in extra:
        root = name.removesuffix("_rate") if name not in valid else name
        if root not in valid:
            raise ParameterError(
                f"output {name!r} is not an output of the linear model (or the `_rate` of "
                f"one); outputs: {', '.join(valid)}"
            )
        if root not in base:
            base.append(root)
    sys = linearize(model, outputs=base)
    rates = [name for name in extra if name not in valid]
    if not rates:
        return sys
    a, b = np.asarray(sys.A), np.asarray(sys.B)
    c, d = np.asarray(sys.C), np.asarray(sys.D)
    rows_c, rows_d = [c], [d]
    for name in rates:
        r = base.index(name.removesuffix("_rate"))
        if np.any(d[r]) or np.any(c[r] @ b):
            raise ParameterError(
                f"output {name!r}: only the rate of a displacement (no feedthrough) is defined"
            )
        rows_c.append((c[r] @ a)[None])  # d/dt (C x) = C A x: exact for C B = 0, D = 0
        rows_d.append(np.zeros((1, d.shape[1])))
    return ct.ss(
        a,
        b,
        np.vstack(rows_c),
        np.vstack(rows_d),
        inputs=sys.input_labels,
        outputs=[*sys.output_labels, *control_names(rates)],
        states=sys.state_labels,
        name=sys.name,
    )


def _reduced_rows(model: Any, f_max: float | None, extra: Sequence[str] = ()) -> ct.StateSpace:
    """:func:`_linear_rows` reduced to the modes below ``f_max`` [Hz] (None: full order): the
    part of :func:`sampled_plant` that does not depend on the actuator, sensors or step."""
    sys = _linear_rows(model, extra)
    return sys if f_max is None else modal_reduction(sys, f_max=f_max)


def _sampled_plant(model, actuator, sensors, dt, f_max, extra=(), red=None) -> SampledPlant:
    """:func:`sampled_plant` (``red``: :func:`_reduced_rows` of the same model, ``f_max`` and
    ``extra`` when already made)."""
    if red is None:
        red = _reduced_rows(model, f_max, extra)
    a_p = np.asarray(red.A, dtype=float)
    b_p = np.asarray(red.B, dtype=float)
    c_p = np.asarray(red.C, dtype=float)
    d_p = np.asarray(red.D, dtype=float)
    l1 = float(model.params.vehicle.bogie_semi_spacing)
    names = [_dotted(o) for o in red.output_labels]
    row = {n: c_p[names.index(n)] for n in names}
    drow = {n: d_p[names.index(n)] for n in names}
    sensor_of = {
        "sensor.acc_front": "carbody.acc_front",
        "sensor.acc_rear": "carbody.acc_rear",
        "sensor.stroke_front": "secondary1.stroke",
        "sensor.stroke_rear": "secondary2.stroke",
    }
    n_p = a_p.shape[0]
    a1, b1, c1, d1 = actuator_matrices(actuator)
    n1 = a1.shape[0]
    a_a, b_a = np.kron(np.eye(2), a1), np.kron(np.eye(2), b1)
    c_a, d_a = np.kron(np.eye(2), c1), np.kron(np.eye(2), d1)
    n_a = 2 * n1
    n_x = n_p + n_a
    b_eta, b_f = b_p[:, :4], b_p[:, 4:]
    a_aug = np.zeros((n_x, n_x))
    a_aug[:n_p, :n_p] = a_p
    a_aug[:n_p, n_p:] = b_f @ c_a
    a_aug[n_p:, n_p:] = a_a
    b_aug = np.zeros((n_x, 6))
    b_aug[:n_p, :4] = b_eta
    b_aug[:n_p, 4:] = b_f @ d_a
    b_aug[n_p:, 4:] = b_a

    out_names = list(MEASUREMENTS) + list(PERFORMANCE_OUTPUTS) + list(extra)
    n_y = len(out_names)
    c_x = np.zeros((n_y, n_x))
    d_eta = np.zeros((n_y, 4))
    d_fr = np.zeros((n_y, 2))  # from the applied (front, rear) command
    d_noise = np.zeros((n_y, 4))
    for r, name in enumerate(out_names):
        if name in ("actuator.front", "actuator.rear"):
            j = 0 if name == "actuator.front" else 1
            c_x[r, n_p:] = c_a[j]
            d_fr[r] = d_a[j]
            continue
        src = sensor_of.get(name, name)
        dr = drow[src]
        c_x[r, :n_p] = row[src]
        c_x[r, n_p:] = dr[4:] @ c_a
        d_eta[r] = dr[:4]
        d_fr[r] = dr[4:] @ d_a
    d_noise[:4] = np.diag(sensors.noise_levels)
    # the analogue anti-aliasing filter of each measured channel, driven by the continuous
    # signal (feedthrough included), is part of the continuous plant; the converter samples
    # its output (no feedthrough), the noise adds at the converter
    sensors.check_sampling(dt)
    a_f1, b_f1, c_f1 = antialias_filter(sensors)
    n_m = len(MEASUREMENTS)
    n_f1 = a_f1.shape[0]
    n_f = n_m * n_f1
    if n_f:
        a_f, b_f_in = np.kron(np.eye(n_m), a_f1), np.kron(np.eye(n_m), b_f1)
        grown = np.zeros((n_x + n_f, n_x + n_f))
        grown[:n_x, :n_x] = a_aug
        grown[n_x:, :n_x] = b_f_in @ c_x[:n_m]
        grown[n_x:, n_x:] = a_f
        a_aug = grown
        b_aug = np.vstack([b_aug, b_f_in @ np.hstack([d_eta[:n_m], d_fr[:n_m]])])
        c_x = np.hstack([c_x, np.zeros((n_y, n_f))])
        c_x[:n_m] = 0.0
        c_x[:n_m, n_x:] = np.kron(np.eye(n_m), c_f1)
        d_eta[:n_m] = 0.0
        d_fr[:n_m] = 0.0
        n_x += n_f
    d_c = d_fr @ MIXING  # from the applied command (u1, u2)
    block = np.zeros((n_x + 6, n_x + 6))
    block[:n_x, :n_x] = a_aug
    block[:n_x, n_x:] = b_aug
    phi = sla.expm(block * dt)
    ad, bd = phi[:n_x, :n_x], phi[:n_x, n_x:]
    g_eta, g_c = bd[:, :4], bd[:, 4:] @ MIXING  # command columns in (u1, u2)

    n_d = 2 * actuator.computation_delay_samples
    n = n_x + n_d
    a = np.zeros((n, n))
    b = np.zeros((n, 10))
    c = np.zeros((n_y, n))
    d = np.zeros((n_y, 10))
    a[:n_x, :n_x] = ad
    b[:n_x, :4] = g_eta
    c[:, :n_x] = c_x
    d[:, :4] = d_eta
    d[:, 4:8] = d_noise
    if n_d:
        last = slice(n - 2, n)
        a[:n_x, last] = g_c
        c[:, last] = d_c
        b[n_x : n_x + 2, 8:] = np.eye(2)
        for k in range(1, n_d // 2):
            a[n_x + 2 * k : n_x + 2 * k + 2, n_x + 2 * k - 2 : n_x + 2 * k] = np.eye(2)
    else:
        b[:n_x, 8:] = g_c
        d[:, 8:] = d_c
    inputs = tuple(IRREGULARITY_INPUTS) + NOISE_INPUTS + COMMAND_INPUTS
    states = (
        [f"mode[{k}]" for k in range(n_p)]
        + [f"actuator.{side}[{k}]" for side in ("front", "rear") for k in range(n1)]
        + [f"antialias.{m.partition('.')[2]}[{k}]" for m in MEASUREMENTS for k in range(n_f1)]
        + [f"delay.{u}[{k}]" for k in range(1, n_d // 2 + 1) for u in ("u1", "u2")]
    )
    system = ct.ss(
        a,
        b,
        c,
        d,
        dt,
        inputs=control_names(inputs),
        outputs=control_names(out_names),
        states=control_names(states),
        name=f"{model.params.name}_sampled",
    )
    return SampledPlant(
        system=system,
        dt=float(dt),
        actuator=actuator,
        sensors=sensors,
        f_max=f_max,
        n_plant=n_p,
        n_actuator=n_a,
        n_delay=n_d,
        n_antialias=n_f,
        inputs=inputs,
        outputs=tuple(out_names),
        l1=l1,
    )


# --------------------------------------------------------------------------------------------
# controllers as discrete systems


def _dotted(name: str) -> str:
    """``sensor_acc_front`` -> ``sensor.acc_front`` (the first underscore is the separator)."""
    if "." in name or "_" not in name:
        return name
    body, _, quantity = name.partition("_")
    return f"{body}.{quantity}"


@dataclass(frozen=True, eq=False)
class DiscreteController:
    """A digital controller given as a discrete state space (the exportable form).

    It also implements the simulator's :class:`rrvctl.simulate.Controller` protocol, so the
    same design runs in the nonlinear simulator (sampled at ``system.dt``).

    Parameters
    ----------
    system : control.StateSpace
        Discrete (``dt`` > 0 [s]); inputs the measured signals (names of sampled-plant or
        simulator signals, either spelling, e.g. ``sensor_acc_front``), outputs
        ``actuator_u1``, ``actuator_u2`` (bounce and pitch commands [N]) or
        ``actuator_front``, ``actuator_rear``.
    force_limit : float, optional
        Saturation of each actuator command in the simulator [N] (default: the actuator's).
    description : mapping, optional
        Extra JSON-friendly fields for :meth:`describe` (e.g. the design's gains).
    """

    system: ct.StateSpace
    force_limit: float | None = None
    description: Mapping[str, Any] = field(default_factory=dict)

    actuator_time_constant = None

    def __post_init__(self) -> None:
        sys = self.system
        if not isinstance(sys, ct.StateSpace) or sys.dt in (0, None, True):
            raise ParameterError(
                "`DiscreteController.system` must be a discrete control.StateSpace with dt > 0"
            )
        outs = [_dotted(o) for o in sys.output_labels]
        if outs not in (list(COMMAND_INPUTS), list(FORCE_COMMANDS)):
            raise ParameterError(
                "`DiscreteController.system` outputs must be actuator_u1, actuator_u2 (or "
                f"actuator_front, actuator_rear); got {', '.join(sys.output_labels)}"
            )

    @property
    def dt(self) -> float:
        """Sample time [s]."""
        return float(self.system.dt)

    @property
    def sample_time(self) -> float:
        """Sample time [s] (the simulator samples the controller at this interval)."""
        return self.dt

    @property
    def measurements(self) -> tuple[str, ...]:
        """The measured signals (dotted names)."""
        return tuple(_dotted(i) for i in self.system.input_labels)

    def _bounce_pitch(self) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        sys = self.system
        a, b, c, d = (np.asarray(m, dtype=float) for m in (sys.A, sys.B, sys.C, sys.D))
        if _dotted(sys.output_labels[0]) == "actuator.front":
            inv = np.linalg.inv(MIXING)
            c, d = inv @ c, inv @ d
        return a, b, c, d

    def discretize(self, dt: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """``(A, B, C, D)`` to the (front, rear) commands; ``dt`` must be :attr:`dt` [s]."""
        dt = _positive("dt", dt, "s")
        if not np.isclose(dt, self.dt, rtol=1e-9):
            raise ParameterError(
                f"`dt` = {dt:g} s differs from the controller's sample time {self.dt:g} s"
            )
        a, b, c, d = self._bounce_pitch()
        return a, b, MIXING @ c, MIXING @ d

    def as_dict(self) -> dict[str, Any]:
        """``{"A", "B", "C", "D", "dt", "inputs", "outputs"}`` (outputs u1, u2; JSON lists)."""
        a, b, c, d = self._bounce_pitch()
        return {
            "A": a.tolist(),
            "B": b.tolist(),
            "C": c.tolist(),
            "D": d.tolist(),
            "dt": self.dt,
            "inputs": list(self.measurements),
            "outputs": list(COMMAND_INPUTS),
        }

    @classmethod
    def from_dict(
        cls,
        data: Any,
        *,
        force_limit: float | None = None,
        description: Mapping[str, Any] | None = None,
        what: str = "controller_ss",
    ) -> DiscreteController:
        """The controller of an :meth:`as_dict` record (``controller_ss`` of ``rrvctl tune
        --json``): ``A``, ``B``, ``C``, ``D`` (lists of rows), ``dt`` [s], ``inputs``, ``outputs``.

        Raises
        ------
        ParameterError
            Naming ``what`` and the key: a missing key, a non-numeric or non-finite matrix,
            shapes that do not fit, ``dt`` <= 0, an input that is no measured signal.
        """
        if not isinstance(data, Mapping):
            raise ParameterError(f"`{what}` must be an object with A, B, C, D, dt, inputs, outputs")
        missing = [k for k in ("A", "B", "C", "D", "dt", "inputs", "outputs") if k not in data]
        if missing:
            raise ParameterError(f"`{what}` lacks {', '.join(missing)}")
        mats = {}
        for key in "ABCD":
            try:
                m = np.array(data[key], dtype=float, ndmin=2)
            except (TypeError, ValueError):
                raise ParameterError(f"`{what}.{key}` must be a matrix of numbers") from None
            if m.ndim != 2 or not np.all(np.isfinite(m)):
                raise ParameterError(f"`{what}.{key}` must be a 2-D matrix of finite numbers")
            mats[key] = m
        inputs, outputs = data["inputs"], data["outputs"]
        if not all(isinstance(x, list) and all(isinstance(n, str) for n in x) for x in (
            inputs, outputs
        )):  # fmt: skip
            raise ParameterError(f"`{what}.inputs` and `.outputs` must be lists of signal names")
        unknown = [n for n in inputs if _dotted(n) not in MEASUREMENTS]
        if unknown:
            raise ParameterError(
                f"`{what}.inputs` must be measured signals ({', '.join(MEASUREMENTS)}); got "
                f"{', '.join(map(repr, unknown))}"
            )
        n = mats["A"].shape[0] if mats["A"].size else 0  # a static gain has no states
        shapes = {
            "A": (n, n), "B": (n, len(inputs)), "C": (len(outputs), n),
            "D": (len(outputs), len(inputs)),
        }  # fmt: skip
        for key, shape in shapes.items():
            m = mats[key]
            if m.size == 0 and 0 in shape:
                mats[key] = np.zeros(shape)
            elif m.shape != shape:
                raise ParameterError(
                    f"`{what}.{key}` must be {shape[0]} x {shape[1]} ({n} states, "
                    f"{len(inputs)} inputs, {len(outputs)} outputs); got "
                    f"{m.shape[0]} x {m.shape[1]}"
                )
        dt = _positive(f"{what}.dt", data["dt"], "s")
        system = ct.ss(
            *(mats[key] for key in "ABCD"), dt,
            inputs=control_names(inputs), outputs=control_names(outputs),
        )  # fmt: skip
        return cls(system, force_limit=force_limit, description=dict(description or {}))

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description (simulation provenance): the state space and extras."""
        return {
            "kind": "discrete",
            **dict(self.description),
            "force_limit_N": self.force_limit,
            "sample_time_s": self.dt,
            "state_space": self.as_dict(),
        }


def discrete_controller(controller: Any, dt: float) -> ct.StateSpace:
    """A controller as a discrete ``StateSpace``: measurements -> ``actuator.u1``, ``u2``.

    Parameters
    ----------
    controller : DiscreteController, control.StateSpace or rrvctl controller
        A discrete ``StateSpace`` (outputs u1/u2 or front/rear), or anything with
        ``measurements`` and ``discretize(dt)`` (:class:`~rrvctl.controllers.PIDSuspension`,
        :class:`~rrvctl.controllers.Skyhook`, :class:`~rrvctl.controllers.LQRSuspension`),
        whose outputs are the (front, rear) commands.
    dt : float
        Sample time [s].

    Raises
    ------
    ParameterError
        If the controller carries its own ``actuator_time_constant`` (the actuator belongs to
        the plant: :func:`sampled_plant` ``actuator=``) or its sample time differs from ``dt``.
    """
    dt = _positive("dt", dt, "s")
    if isinstance(controller, ct.StateSpace):
        controller = DiscreteController(controller)
    if isinstance(controller, DiscreteController):
        a, b, c, d = controller._bounce_pitch()
        if not np.isclose(controller.dt, dt, rtol=1e-9):
            raise ParameterError(
                f"the controller's dt = {controller.dt:g} s differs from the plant's {dt:g} s"
            )
        names = controller.measurements
    else:
        if getattr(controller, "actuator_time_constant", None):
            raise ParameterError(
                "the controller has its own `actuator_time_constant`: in the sampled loop the "
                "actuator is part of the plant; build it with sampled_plant(actuator=...)"
            )
        sample = getattr(controller, "sample_time", None)
        if sample and not np.isclose(sample, dt, rtol=1e-9):
            raise ParameterError(
                f"the controller's `sample_time` = {sample:g} s differs from the plant's "
                f"dt = {dt:g} s"
            )
        if not callable(getattr(controller, "discretize", None)):
            raise ParameterError(
                "`controller` must be a discrete StateSpace or provide measurements and "
                f"discretize(dt); got {type(controller).__name__}"
            )
        a, b, c, d = (np.atleast_2d(np.asarray(m, dtype=float)) for m in controller.discretize(dt))
        names = tuple(controller.measurements)
        n_c, n_m = (a.shape[0] if a.size else 0), len(names)
        a, b = a.reshape(n_c, n_c), b.reshape(n_c, n_m)
        inv = np.linalg.inv(MIXING)
        c, d = inv @ c.reshape(2, n_c), inv @ d.reshape(2, n_m)
    return ct.ss(
        a,
        b,
        c,
        d,
        dt,
        inputs=control_names(names),
        outputs=control_names(COMMAND_INPUTS),
        name="controller",
    )


# --------------------------------------------------------------------------------------------
# the closed loop


def _controller_arrays(plant: SampledPlant, controller: Any):
    """Controller matrices (outputs u1, u2) and the plant rows of its measurements."""
    ctrl = discrete_controller(controller, plant.dt)
    rows = [plant.output_index(_dotted(m)) for m in ctrl.input_labels]
    a, b, c, d = (np.asarray(m, dtype=float) for m in (ctrl.A, ctrl.B, ctrl.C, ctrl.D))
    n_c, n_m = a.shape[0], len(rows)
    return a.reshape(n_c, n_c), b.reshape(n_c, n_m), c.reshape(2, n_c), d.reshape(2, n_m), rows


def closed_loop_matrices(
    plant: SampledPlant,
    controller: Any,
    *,
    inputs: Sequence[int] | None = None,
    outputs: Sequence[int] | None = None,
) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    """``(A, B, C, D)`` of the sampled closed loop (the fast path of :func:`sampled_closed_loop`).

    State ``(plant, controller)``; ``inputs`` are columns of the plant's external inputs (0-7:
    irregularities then noise; default 0-3), ``outputs`` rows of the plant's outputs, plus
    ``n_outputs`` and ``n_outputs + 1`` for the commands u1, u2 (default: the performance
    outputs and the commands).
    """
    ac, bc, cc, dc, rows = _controller_arrays(plant, controller)
    cm, dm = plant.c[rows], plant.d[rows]
    com = plant.input_slice("command")
    dmu = dm[:, com]
    if np.any(dc @ dmu):
        raise ParameterError(
            "algebraic loop: a measurement responds at once to the command it produces (an "
            "ideal actuator with no computation delay); model the actuator or the delay"
        )
    inputs = list(range(4)) if inputs is None else list(inputs)
    n_y = plant.c.shape[0]
    outputs = list(range(4, n_y + 2)) if outputs is None else list(outputs)
    dme = dm[:, inputs]
    bu = plant.b[:, com]
    n, n_c = plant.n_states, ac.shape[0]
    # u = Dc Cm s + Cc xc + Dc Dme e   (Dc Dmu = 0)
    ku_s, ku_c, ku_e = dc @ cm, cc, dc @ dme
    a = np.empty((n + n_c, n + n_c))
    a[:n, :n] = plant.a + bu @ ku_s
    a[:n, n:] = bu @ ku_c
    a[n:, :n] = bc @ (cm + dmu @ ku_s)
    a[n:, n:] = ac + bc @ dmu @ ku_c
    b = np.vstack([plant.b[:, inputs] + bu @ ku_e, bc @ (dme + dmu @ ku_e)])
    c_rows, d_rows = [], []
    for r in outputs:
        if r >= n_y:
            j = r - n_y
            c_rows.append(np.concatenate([ku_s[j], ku_c[j]]))
            d_rows.append(ku_e[j])
        else:
            du = plant.d[r, com]
            c_rows.append(np.concatenate([plant.c[r] + du @ ku_s, du @ ku_c]))
            d_rows.append(plant.d[r, inputs] + du @ ku_e)
    return (
        a,
        b,
        np.array(c_rows).reshape(len(outputs), n + n_c),
        np.array(d_rows).reshape(len(outputs), len(inputs)),
    )


def sampled_closed_loop(
    plant: SampledPlant,
    controller: Any,
    *,
    noise: bool = False,
    outputs: Sequence[str] | None = None,
    name: str = "sampled_loop",
) -> ct.StateSpace:
    """The sampled closed loop as a discrete ``StateSpace``.

    Parameters
    ----------
    plant : SampledPlant
    controller : DiscreteController, control.StateSpace or rrvctl controller
        See :func:`discrete_controller`.
    noise : bool
        Add the sensor-noise inputs after the four irregularities.
    outputs : sequence of str, optional
        Default :data:`PERFORMANCE_OUTPUTS` then the commands ``actuator.u1``, ``actuator.u2``.
    name : str

    Returns
    -------
    control.StateSpace
        Discrete (``plant.dt``); inputs ``contact1_irregularity`` ... (then ``noise_*``).
    """
    inputs = list(range(8 if noise else 4))
    n_y = len(plant.outputs)
    if outputs is None:
        rows = list(range(4, n_y + 2))
    else:
        rows = [
            n_y + COMMAND_INPUTS.index(_dotted(o))
            if _dotted(o) in COMMAND_INPUTS
            else plant.output_index(o)
            for o in outputs
        ]
    a, b, c, d = closed_loop_matrices(plant, controller, inputs=inputs, outputs=rows)
    names = [(list(plant.outputs) + list(COMMAND_INPUTS))[r] for r in rows]
    return ct.ss(
        a,
        b,
        c,
        d,
        plant.dt,
        inputs=control_names([plant.inputs[i] for i in inputs]),
        outputs=control_names(names),
        name=name,
    )


def loop_actuator(
    model: Any, controller: Any, actuator: ActuatorParameters | None = None
) -> tuple[ActuatorParameters, Any]:
    """The actuator and the controller of the digital loop that runs.

    Parameters
    ----------
    model : CoupledModel
    controller : rrvctl controller or DiscreteController
    actuator : ActuatorParameters, optional
        Default ``model.params.actuator`` (the preset's servo and computation delay).

    Returns
    -------
    (ActuatorParameters, controller)
        The actuator at the controller's ``sample_time`` (if it has one, else the actuator's),
        and the controller. A controller that carries its own first-order
        ``actuator_time_constant`` (the paper's lag) gets it as the plant's actuator instead:
        a first-order servo of that time constant without computation delay, as the
        simulator runs it; the controller is returned without it.

    Raises
    ------
    ParameterError
        ``actuator`` given for a controller that carries its own lag.
    """
    tau = getattr(controller, "actuator_time_constant", None)
    if tau:
        if actuator is not None:
            raise ParameterError(
                "give the actuator either as `actuator` or as the controller's "
                "`actuator_time_constant`, not both"
            )
        from dataclasses import replace

        dt = getattr(controller, "sample_time", None) or model.params.actuator.sample_time
        lag = replace(
            model.params.actuator,
            order=1,
            bandwidth_hz=1.0 / (2.0 * np.pi * float(tau)),
            computation_delay_samples=0,
            sample_time=dt,
        )
        return lag, replace(controller, actuator_time_constant=None)
    actuator = model.params.actuator if actuator is None else actuator
    if not isinstance(actuator, ActuatorParameters):
        raise ParameterError(f"`actuator` must be ActuatorParameters; got {actuator!r}")
    dt = getattr(controller, "sample_time", None) or actuator.sample_time
    if dt != actuator.sample_time:
        from dataclasses import replace

        actuator = replace(actuator, sample_time=dt)
    return actuator, controller


def sampled_frequency_response(
    plant: SampledPlant,
    controller: Any,
    omega: Any,
    *,
    outputs: Sequence[str] = ("carbody.acc_z",),
) -> NDArray[np.complex128]:
    """Closed-loop response of the sampled loop from the four wheel irregularities.

    ``H(z) = C (z I - A)^-1 B + D`` of :func:`closed_loop_matrices` at ``z = exp(j omega dt)``:
    the sampled plant with its actuator, computation delay, zero-order hold and the discrete
    controller, as it runs.

    Parameters
    ----------
    plant : SampledPlant
    controller : rrvctl controller or DiscreteController
    omega : array_like
        [rad/s], in ``(0, pi / dt]`` (up to the Nyquist frequency).
    outputs : sequence of str
        Outputs of ``plant`` (either spelling) or the commands ``actuator.u1``, ``actuator.u2``.

    Returns
    -------
    ndarray of complex, shape (n_freq, n_out, 4)

    Notes
    -----
    The outputs are sampled values of continuous signals under a held input: well below the
    sampling frequency (up to ~0.1-0.2 fs) they equal the continuous response with the hold's
    half-sample delay; towards the Nyquist frequency they are the zero-order-hold equivalent,
    not the continuous response between the samples.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    nyquist = np.pi / plant.dt
    if omega.ndim != 1 or not np.all(np.isfinite(omega)) or np.any(omega <= 0.0):
        raise ParameterError("`omega` must be a 1-D array of finite frequencies > 0 [rad/s]")
    if np.any(omega > nyquist * (1.0 + 1e-12)):
        raise ParameterError(
            f"`omega` must not exceed the Nyquist frequency of the sampled loop, "
            f"{nyquist / (2 * np.pi):g} Hz (sample time {plant.dt:g} s); got "
            f"{float(np.max(omega)) / (2 * np.pi):g} Hz"
        )
    n_y = len(plant.outputs)
    rows = [
        n_y + COMMAND_INPUTS.index(_dotted(o))
        if _dotted(o) in COMMAND_INPUTS
        else plant.output_index(_dotted(o))
        for o in outputs
    ]
    a, b, c, d = closed_loop_matrices(plant, controller, inputs=range(4), outputs=rows)
    z = np.exp(1j * omega * plant.dt)
    with threadpool_limits(1):
        x = _Resolvent(a, b)(z)  # (n_freq, n, 4)
    return c[None] @ x + d[None]


def sampled_spectral_radius(plant: SampledPlant, controller: Any) -> float:
    """Largest ``|z|`` of the sampled closed-loop poles (stable below 1)."""
    a, _, _, _ = closed_loop_matrices(plant, controller, inputs=[], outputs=[])
    return float(np.max(np.abs(_eigvals(a)))) if a.size else 0.0


def _eigvals(a: NDArray) -> NDArray:
    """Eigenvalues with single-threaded LAPACK: at these sizes threads only contend (a
    500-state closed loop takes seconds instead of tens of seconds on a busy machine)."""
    with threadpool_limits(1):
        return np.linalg.eigvals(a)


STABILITY_TOLERANCE = DEFAULT_RTOL
"""Relative band around the unit circle within which a pole counts as marginal
(:func:`rrvctl.stability.classify_stability`)."""


def sampled_stability(
    plant: SampledPlant, controller: Any, *, rtol: float = STABILITY_TOLERANCE
) -> dict[str, Any]:
    """Poles of the sampled closed loop and their verdict.

    Returns
    -------
    dict
        ``spectral_radius`` [-], ``classification`` (``"stable"``, ``"marginal"`` or
        ``"unstable"``: a pole outside ``1 + rtol`` is unstable, one within ``rtol`` of the
        unit circle marginal), ``dominant_pole`` (the z of largest modulus, as
        ``[real, imag]``), ``growth_rate`` ``ln|z| / dt`` [1/s] and ``frequency_hz``
        ``|arg z| / (2 pi dt)`` of that pole.
    """
    a, _, _, _ = closed_loop_matrices(plant, controller, inputs=[], outputs=[])
    poles = _eigvals(a)
    k = int(np.argmax(np.abs(poles)))
    z = complex(poles[k])
    rho = abs(z)
    verdict = _classify(poles, plant.dt, rtol)
    return {
        "spectral_radius": float(rho),
        "classification": verdict,
        "dominant_pole": [z.real, z.imag],
        "growth_rate": float(np.log(rho) / plant.dt) if rho > 0 else float("-inf"),
        "frequency_hz": float(abs(np.angle(z)) / (2 * np.pi * plant.dt)),
    }


def _classify(poles: NDArray, dt: float, rtol: float) -> str:
    return classify_stability(poles, dt=dt, rtol=rtol).kind


# --------------------------------------------------------------------------------------------
# margins


class _Resolvent:
    """``z -> (z I - A)^-1 B`` for arrays of ``z``: shape ``(n_z, n, m)``.

    Diagonalised once (after balancing: the states differ in scale by decades) when the
    eigenvectors are well conditioned; otherwise batched solves in chunks (a defective matrix,
    e.g. a repeated filter pole).
    """

    def __init__(self, a: NDArray, b: NDArray):
        self.a, self.b = a, b
        self.n, self.m = b.shape
        self.w = None
        if self.n:
            a_bal, (scale, _) = sla.matrix_balance(a, permute=False, separate=True)
            w, v = np.linalg.eig(a_bal)
            if np.linalg.cond(v) < 1e8:
                self.w = w
                self.v = v * scale[:, None]
                self.wb = np.linalg.solve(v, b / scale[:, None])

    def __call__(self, z: NDArray, chunk: int = 256) -> NDArray:
        if self.n == 0:
            return np.zeros((z.size, 0, self.m), dtype=complex)
        if self.w is not None:
            x = self.wb[None, :, :] / (z[:, None, None] - self.w[None, :, None])
            return self.v @ x
        out = np.empty((z.size, self.n, self.m), dtype=complex)
        eye = np.eye(self.n)
        for k0 in range(0, z.size, chunk):
            zk = z[k0 : k0 + chunk]
            out[k0 : k0 + chunk] = np.linalg.solve(
                zk[:, None, None] * eye - self.a[None], self.b[None]
            )
        return out


class _LoopResponse:
    """Frequency response of the sampled plant's measurements and of the controller.

    ``T(z) = K(z) P(z)`` (2 x 2, command -> controller output) from which each channel's
    broken loop follows. The plant's modes are 2x2 blocks (rotation-like, well conditioned):
    their response is written in closed form, so no large solve is needed per frequency; the
    actuator (<= 4 states), the anti-aliasing filters (driven by modes and actuator, 8 states)
    and the controller are solved directly.
    """

    def __init__(self, plant: SampledPlant, controller: Any):
        ac, bc, cc, dc, rows = _controller_arrays(plant, controller)
        cm, dm = plant.c[rows], plant.d[rows]
        com = plant.input_slice("command")
        if np.any(dc @ dm[:, com]):
            raise ParameterError(
                "algebraic loop: a measurement responds at once to the command it produces (an "
                "ideal actuator with no computation delay); model the actuator or the delay"
            )
        self.dt = plant.dt
        self.ctrl = (ac, bc, cc, dc)
        n, n_p, n_a, n_d = plant.n_states, plant.n_plant, plant.n_actuator, plant.n_delay
        n_r = n_p + n_a  # the states the anti-aliasing filters, if any, are driven by
        n_x = n_r + plant.n_antialias
        self.n_r = n_r
        self.delay = n_d // 2
        if n_d:
            gam, d_c = plant.a[:n_x, n - 2 :], cm[:, n - 2 :]
        else:
            gam, d_c = plant.b[:n_x, com], dm[:, com]
        self.gam, self.d_c = gam, d_c
        self.c_x = cm[:, :n_x]
        self.n_p = n_p
        phi = plant.a[:n_x, :n_x]
        self.phi = phi
        self.blocks = _mode_blocks(phi[:n_p, :n_p]) if plant.f_max is not None else None
        if self.blocks is None:
            self.full = _Resolvent(phi, gam)
        else:
            self.servo = _Resolvent(phi[n_p:n_r, n_p:n_r], gam[n_p:n_r])
            # the filters: driven by modes and servo, feeding nothing back
            self.filters = _Resolvent(phi[n_r:, n_r:], np.eye(n_x - n_r))
        self.controller = _Resolvent(ac, bc)

    def plant_response(self, z: NDArray) -> NDArray:
        """``P(z)``: measurements x commands, shape ``(n_z, n_m, 2)``."""
        n_p = self.n_p
        c_app = z ** (-self.delay)  # the applied command is the delayed one
        if self.blocks is None:
            x = self.full(z)
        else:
            phi = self.phi
            n_r = self.n_r
            x_a = self.servo(z)  # (n_z, n_a, 2)
            r = self.gam[None, :n_p, :] + phi[:n_p, n_p:n_r] @ x_a
            x_p = np.empty_like(r)
            i1, i2, a, b, c, d, singles, s_val = self.blocks
            zz = z[:, None, None]
            det = (zz - a[None, :, None]) * (zz - d[None, :, None]) - (b * c)[None, :, None]
            r1, r2 = r[:, i1, :], r[:, i2, :]
            x_p[:, i1, :] = ((zz - d[None, :, None]) * r1 + b[None, :, None] * r2) / det
            x_p[:, i2, :] = (c[None, :, None] * r1 + (zz - a[None, :, None]) * r2) / det
            x_p[:, singles, :] = r[:, singles, :] / (zz - s_val[None, :, None])
            x = np.concatenate([x_p, x_a], axis=1)
            if phi.shape[0] > n_r:  # x_f = (z I - Phi_ff)^-1 (Phi_fr x_r + Gamma_f)
                drive = phi[n_r:, :n_r] @ x + self.gam[None, n_r:, :]
                x = np.concatenate([x, self.filters(z) @ drive], axis=1)
        y = self.c_x @ x + self.d_c[None]
        return y * c_app[:, None, None]

    def controller_response(self, z: NDArray) -> NDArray:
        """``K(z)``: commands x measurements, shape ``(n_z, 2, n_m)``."""
        _, _, cc, dc = self.ctrl
        xc = self.controller(z)
        return cc @ xc + dc[None]

    def loop_matrix(self, omega: NDArray) -> NDArray:
        """``T = K P`` at ``omega`` [rad/s], shape ``(n, 2, 2)``."""
        z = np.exp(1j * np.atleast_1d(np.asarray(omega, dtype=float)) * self.dt)
        return self.controller_response(z) @ self.plant_response(z)


def _mode_blocks(phi: NDArray):
    """Index and entries of the 1x1 and 2x2 diagonal blocks of a block-diagonal ``phi``."""
    n = phi.shape[0]
    tol = 1e-12 * max(float(np.max(np.abs(phi))), 1e-300)
    big = np.abs(phi) > tol
    band = np.abs(np.subtract.outer(np.arange(n), np.arange(n))) <= 1
    if np.any(big & ~band):
        return None
    i1, i2, singles = [], [], []
    i = 0
    while i < n:
        if i + 1 < n and (big[i, i + 1] or big[i + 1, i]):
            if i + 2 < n and (big[i + 1, i + 2] or big[i + 2, i + 1]):
                return None
            i1.append(i)
            i2.append(i + 1)
            i += 2
        else:
            singles.append(i)
            i += 1
    i1, i2, singles = np.array(i1, int), np.array(i2, int), np.array(singles, int)
    return (
        i1,
        i2,
        phi[i1, i1],
        phi[i1, i2],
        phi[i2, i1],
        phi[i2, i2],
        singles,
        phi[singles, singles],
    )


class _Loop:
    """``L(e^{j omega dt})`` of one channel broken at its command, the other closed."""

    def __init__(self, response: _LoopResponse, channel: int, grid=None):
        self.response = response
        self.j = channel
        self.dt = response.dt
        self.grid = grid  # (omega, T) computed once for both channels

    def __call__(self, omega: NDArray) -> NDArray:
        """``L = -G`` (negative-feedback convention) at ``omega`` [rad/s]."""
        if self.grid is not None and omega is self.grid[0]:
            t = self.grid[1]
        else:
            t = self.response.loop_matrix(omega)
        j, o = self.j, 1 - self.j
        g = t[:, j, j] + t[:, j, o] * t[:, o, j] / (1.0 - t[:, o, o])
        return -g


def loop_transfer(plant: SampledPlant, controller: Any, channel: str) -> _Loop:
    """The loop transfer ``L(z)`` of one channel, broken at its command (others closed).

    ``channel`` is ``"u1"`` (bounce) or ``"u2"`` (pitch). The returned callable gives
    ``L(e^{j omega dt})`` at ``omega`` [rad/s] in the negative-feedback convention (the loop
    closes as ``1 + L``): with ``T(z) = K(z) P(z)`` the 2 x 2 transfer from the commands to
    the controller's outputs, ``L_j = -(T_jj + T_jo T_oj / (1 - T_oo))``.
    """
    if channel not in CHANNELS:
        raise ParameterError(f"`channel` must be one of u1, u2; got {channel!r}")
    return _Loop(_LoopResponse(plant, controller), CHANNELS.index(channel))


N_GRID = 800


def _grid(dt: float, n_grid: int = N_GRID) -> NDArray:
    nyquist = np.pi / dt
    return np.concatenate([np.geomspace(2 * np.pi * 1e-2, nyquist * 0.999, n_grid), [nyquist]])


def _margins_of(loop: _Loop) -> dict[str, float]:
    omega = loop.grid[0] if loop.grid is not None else _grid(loop.dt)
    resp = loop(omega)
    mag = np.abs(resp)

    def f_mag(w):
        return float(np.abs(loop(np.array([w]))[0]) - 1.0)

    def f_im(w):
        return float(loop(np.array([w]))[0].imag)

    # phase crossovers: L real and negative
    gms, w180 = [], []
    im = resp.imag
    for i in np.flatnonzero(np.sign(im[:-1]) != np.sign(im[1:])):
        w = so.brentq(f_im, omega[i], omega[i + 1], xtol=1e-9 * omega[i])
        lw = loop(np.array([w]))[0]
        if lw.real < 0:
            gms.append(1.0 / abs(lw))
            w180.append(w)
    # real-axis endpoints (Nyquist) with negative real response
    if resp[-1].real < 0 and abs(resp[-1].imag) <= 1e-9 * max(abs(resp[-1]), 1e-300):
        gms.append(1.0 / abs(resp[-1]))
        w180.append(omega[-1])
    pms, wcs = [], []
    for i in np.flatnonzero(np.sign(mag[:-1] - 1) != np.sign(mag[1:] - 1)):
        w = so.brentq(f_mag, omega[i], omega[i + 1], xtol=1e-9 * omega[i])
        lw = loop(np.array([w]))[0]
        pms.append(float(np.remainder(np.angle(lw, deg=True), 360.0) - 180.0))
        wcs.append(w)
    # sensitivity peak: max |1/(1+L)|, refined around the grid maximum
    dist = np.abs(resp + 1.0)
    k = int(np.argmin(dist))
    lo, hi = omega[max(k - 1, 0)], omega[min(k + 1, omega.size - 1)]
    if hi > lo:
        r = so.minimize_scalar(
            lambda w: float(np.abs(loop(np.array([w]))[0] + 1.0)),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": 1e-7 * hi},
        )
        d_min = min(float(r.fun), float(dist[k]))
    else:
        d_min = float(dist[k])
    if gms:
        gm_arr = np.array(gms)
        i = int(np.argmin(np.abs(np.log(gm_arr))))
        gm_db, w_gm = float(20 * np.log10(gm_arr[i])), float(w180[i])
    else:
        gm_db, w_gm = float("inf"), float("nan")
    if pms:
        pm_arr = np.array(pms)  # python-control's signs: negative on the lead side of -180 deg
        i = int(np.argmin(np.abs(pm_arr)))
        pm, w_pm = abs(float(pm_arr[i])), float(wcs[i])
        side = "lag" if pm_arr[i] >= 0.0 else "lead"
        # the extra lag omega tau that brings the phase at a crossover to -180 deg (mod 360)
        delay_margin = float(
            min(np.deg2rad(np.remainder(p, 360.0)) / w for p, w in zip(pms, wcs, strict=True))
        )
    else:
        pm, w_pm, delay_margin, side = float("inf"), float("nan"), float("inf"), None
    return {
        "gain_margin_db": gm_db,
        "phase_margin_deg": pm,
        "phase_margin_side": side,
        "delay_margin_s": delay_margin,
        "sensitivity_peak": float(1.0 / d_min) if d_min > 0 else float("inf"),
        "gain_crossover_hz": w_pm / (2 * np.pi),
        "phase_crossover_hz": w_gm / (2 * np.pi),
    }


def sampled_margins(
    plant: SampledPlant, controller: Any, *, channels: Sequence[str] = CHANNELS
) -> dict[str, dict[str, float]]:
    """Stability margins of the sampled loop, per channel.

    For each channel the loop is broken at its command (``actuator.u1`` bounce or
    ``actuator.u2`` pitch) with the other channel closed, and ``L(z)`` (plant ZOH + actuator
    + delay + discrete controller, negative-feedback convention) is evaluated on the unit
    circle ``z = e^{j omega dt}``, ``0 < omega <= pi / dt``.

    Returns
    -------
    dict
        ``{"u1": {...}, "u2": {...}}`` with ``gain_margin_db`` (at the -180 deg crossing whose
        margin is nearest 0 dB, as :func:`control.stability_margins`; negative when the loop
        tolerates only a gain reduction; ``inf`` without a crossing), ``phase_margin_deg``
        (the smallest phase change, lag or lead, that puts a gain crossover on -1: >= 0),
        ``phase_margin_side`` (``"lag"``: the crossover's phase lies between -180 and 0 deg,
        the usual case; ``"lead"``: beyond, where python-control's ``stability_margins``
        gives the margin a negative sign; None without a crossover), ``delay_margin_s`` (the
        smallest extra delay that destabilises, ``PM / omega_c`` over every crossover with
        the lag to -180 deg taken in ``[0, 360)`` deg), ``sensitivity_peak``
        ``Ms = max |1 / (1 + L)|``, ``gain_crossover_hz`` and ``phase_crossover_hz``. Margins
        describe a loop that is stable when closed (check :func:`sampled_stability` too); the
        requirements apply to their sizes (:func:`margin_sizes`). The grid runs from 0.01 Hz
        to the Nyquist frequency (800 points, log spaced), crossings refined by Brent's
        method.
    """
    for ch in channels:
        if ch not in CHANNELS:
            raise ParameterError(f"`channels` must be among u1, u2; got {ch!r}")
    response = _LoopResponse(plant, controller)
    omega = _grid(plant.dt)
    grid = (omega, response.loop_matrix(omega))
    return {ch: _margins_of(_Loop(response, CHANNELS.index(ch), grid)) for ch in channels}


def margin_sizes(margins: Mapping[str, float]) -> tuple[float, float]:
    """The sizes ``(|GM| [dB], |PM| [deg])`` of one channel's margins, what a requirement such
    as 6 dB / 45 deg is checked on.

    For a loop that is stable when closed, the smallest gain change (up or down) or phase
    change (lead or lag) that puts a crossing on -1 destabilises it, whichever side of -1 the
    crossing lies (Skogestad & Postlethwaite, Multivariable Feedback Control, 2nd ed., 2005,
    ch. 2). A loop that crosses 0 dB with its phase beyond -180 deg (an observer-based LQG,
    or a PID whose derivative leads at a low crossover: ``phase_margin_side == "lead"``, a
    negative phase margin in python-control's signs) is as robust as its size says, and a
    gain margin below 0 dB says how much gain reduction the loop takes. A loop that is
    unstable when closed has no margins to speak of: its stability check fails first.

    Parameters
    ----------
    margins : mapping
        One channel of :func:`sampled_margins` (``gain_margin_db``, ``phase_margin_deg``).

    Returns
    -------
    tuple of float
        ``(abs(gain_margin_db), abs(phase_margin_deg))``; ``inf`` without a crossing.
    """
    return abs(float(margins["gain_margin_db"])), abs(float(margins["phase_margin_deg"]))


def _structured_peak(m: NDArray[np.complex128]) -> tuple[NDArray, NDArray]:
    """``mu`` of each 2 x 2 ``m`` for a diagonal complex perturbation, and its D-scaling.

    ``min_d sigma_max(D m D^-1)`` with ``D = diag(d, 1)``, ``d > 0``: the upper bound of the
    structured singular value, exact for two complex scalar blocks (Packard & Doyle 1993).
    In closed form: ``sigma_max^2 = (F + sqrt(F^2 - 4 |det m|^2)) / 2`` grows with the
    Frobenius norm ``F = |m11|^2 + |m22|^2 + d^2 |m12|^2 + |m21|^2 / d^2`` at a fixed
    ``det m``, which the scaling leaves alone, so the best ``d^2 = |m21| / |m12|`` and
    ``F = |m11|^2 + |m22|^2 + 2 |m12| |m21|``. ``m`` has shape ``(n, 2, 2)``; the scalings
    are returned as ``log d``, within +-20 where an off-diagonal term is zero.
    """
    a, b, c, e = m[:, 0, 0], m[:, 0, 1], m[:, 1, 0], m[:, 1, 1]
    fro = np.abs(a) ** 2 + np.abs(e) ** 2 + 2.0 * np.abs(b) * np.abs(c)
    det = np.abs(a * e - b * c) ** 2
    mu = np.sqrt(0.5 * (fro + np.sqrt(np.maximum(fro**2 - 4.0 * det, 0.0))))
    with np.errstate(divide="ignore"):
        logd = 0.5 * (np.log(np.abs(c)) - np.log(np.abs(b)))
    return mu, np.clip(np.nan_to_num(logd, nan=0.0), -20.0, 20.0)


def measurement_bias_response(
    plant: SampledPlant,
    controller: Any,
    outputs: Sequence[str],
    *,
    measurements: Sequence[str] = ACCELEROMETERS,
) -> NDArray[np.float64]:
    """Steady change of ``outputs`` per unit constant error on each of ``measurements``.

    A constant offset ``e`` on a measurement (an accelerometer's bias [m/s^2], a stroke
    sensor's zero error [m]) enters the controller as ``u = D_c (C_m s + e) + C_c x_c``; the
    stable sampled loop settles at ``y = C (I - A)^-1 B_e e + D_e e`` with ``B_e = [B_u D_c;
    B_c] E`` and ``D_e = D_u D_c E`` (``E`` selects the measurements). A measurement the
    controller does not read has a zero column.

    Parameters
    ----------
    plant : SampledPlant
    controller : controller or discrete StateSpace
        As :func:`closed_loop_matrices` takes it.
    outputs : sequence of str
        Plant outputs (``secondary1.stroke``, ``actuator.front`` ...).
    measurements : sequence of str
        Measurement names (default the two accelerometers).

    Returns
    -------
    ndarray, shape (len(outputs), len(measurements))
        [output unit per measurement unit]; with biases ``b_j`` of unknown sign the worst
        steady output ``i`` is ``sum_j |G_ij| b_j``.

    Raises
    ------
    ParameterError
        A loop that is not asymptotically stable (no steady state).
    """
    _, bc, _, dc, rows = _controller_arrays(plant, controller)
    out_rows = [plant.output_index(o) for o in outputs]
    a, _, c, _ = closed_loop_matrices(plant, controller, outputs=out_rows)
    radius = float(np.max(np.abs(np.linalg.eigvals(a)))) if a.size else 0.0
    if not radius < 1.0:
        raise ParameterError(
            f"the loop is not asymptotically stable (spectral radius {radius:.6g}): no steady "
            "response to a measurement bias"
        )
    select = np.zeros((len(rows), len(measurements)))
    for j, name in enumerate(measurements):
        row = plant.output_index(name)
        if row in rows:
            select[rows.index(row), j] = 1.0
    com = plant.input_slice("command")
    b_e = np.vstack([plant.b[:, com] @ dc @ select, bc @ select])
    d_e = plant.d[out_rows][:, com] @ dc @ select
    return c @ np.linalg.solve(np.eye(a.shape[0]) - a, b_e) + d_e


def stationary_covariance(a: NDArray, q: NDArray, *, max_doublings: int = 64) -> NDArray:
    """The solution ``X = A X A^T + Q`` of a stable discrete Lyapunov equation, by doubling.

    ``X = sum_k A^k Q (A^k)^T`` summed ``2^j`` terms at a time (Smith 1968): ``X <- X + A X
    A^T``, ``A <- A^2``, until ``A^(2^j)`` vanishes. Exact to round-off for a spectral radius
    however near one (a slow pole at ``1 - 4e-5`` needs about 25 doublings), where the
    bilinear transform of :func:`scipy.linalg.solve_discrete_lyapunov` loses its accuracy.

    Parameters
    ----------
    a : ndarray, shape (n, n)
        Spectral radius < 1.
    q : ndarray, shape (n, n)
        Symmetric.
    max_doublings : int
        Most doublings (2^64 terms).

    Raises
    ------
    ParameterError
        ``a`` not asymptotically stable (the powers do not vanish).
    """
    x, ak = np.array(q, dtype=float), np.array(a, dtype=float)
    for _ in range(max_doublings):
        x = x + ak @ x @ ak.T
        ak = ak @ ak
        peak = np.max(np.abs(ak))
        if peak < 1e-18:
            return 0.5 * (x + x.T)
        if not peak < 1e30:  # growing powers: unstable (stop before they overflow)
            break
    raise ParameterError(
        "the loop is not asymptotically stable (its state matrix's powers do not vanish): no "
        "stationary response to noise"
    )


def measurement_noise_rms(
    plant: SampledPlant,
    controller: Any,
    outputs: Sequence[str],
    levels: Sequence[float],
    *,
    measurements: Sequence[str] = MEASUREMENTS,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stationary rms of ``outputs`` and of the commands for white noise on the measurements.

    Each of ``measurements`` carries a white sequence of rms ``levels[j]`` per sample, added
    where the controller reads it (as the sensors' noise of :class:`rrvctl.sensors.SensorSet`,
    at the converter): ``u = D_c (C_m s + n) + C_c x_c``. The loop's covariance from
    :func:`stationary_covariance`; ``y = C x + D n``.

    Parameters
    ----------
    plant : SampledPlant
    controller : controller or discrete StateSpace
        As :func:`closed_loop_matrices` takes it.
    outputs : sequence of str
        Plant outputs (``actuator.front``, ``carbody.acc_front_end`` ...).
    levels : sequence of float
        Rms per sample of each measurement's noise, >= 0 [m/s^2 or m].
    measurements : sequence of str
        Their names (default the four sensors).

    Returns
    -------
    outputs_rms : ndarray, shape (len(outputs),)
        [output unit].
    commands_rms : ndarray, shape (2,)
        Of ``u1``, ``u2`` [N].

    Raises
    ------
    ParameterError
        A loop that is not asymptotically stable, or one level per measurement missing.
    """
    levels = np.asarray(levels, dtype=float)
    if (
        levels.shape != (len(measurements),)
        or np.any(levels < 0)
        or not np.all(np.isfinite(levels))
    ):
        raise ParameterError(
            f"`levels` must be {len(measurements)} numbers >= 0, one per measurement; got "
            f"{levels.tolist()}"
        )
    _, bc, _, dc, rows = _controller_arrays(plant, controller)
    n_y = plant.c.shape[0]
    out_rows = [plant.output_index(o) for o in outputs]
    a, _, c, _ = closed_loop_matrices(plant, controller, outputs=[*out_rows, n_y, n_y + 1])
    select = np.zeros((len(rows), len(measurements)))
    for j, name in enumerate(measurements):
        row = plant.output_index(name)
        if row in rows:
            select[rows.index(row), j] = levels[j]
    com = plant.input_slice("command")
    b_n = np.vstack([plant.b[:, com] @ dc @ select, bc @ select])
    d_u = np.vstack([plant.d[out_rows][:, com], np.eye(2)])
    d_n = d_u @ dc @ select
    x = stationary_covariance(a, b_n @ b_n.T)
    var = np.einsum("ij,jk,ik->i", c, x, c) + np.sum(d_n**2, axis=1)
    rms = np.sqrt(np.maximum(var, 0.0))
    return rms[: len(out_rows)], rms[len(out_rows) :]


def sampled_disk_margin(plant: SampledPlant, controller: Any) -> dict[str, float]:
    """The simultaneous (balanced, ``sigma = 0``) disk margin of the loop at the plant input.

    Both commands ``u1``, ``u2`` perturbed at once, each by its own complex factor
    ``f_i = (2 + delta_i) / (2 - delta_i)``, ``|delta_i| < alpha`` (gain and phase changes
    together, Seiler, Packard & Gahinet 2020); the loop stays stable for every such pair while
    ``alpha < alpha_max = 1 / max_omega mu((S - T) / 2)``, ``S = (I + L)^-1`` the input
    sensitivity and ``T = I - S`` of the two-channel loop ``L = -K P`` at the plant input, ``mu``
    for a diagonal perturbation (:func:`_structured_peak`), on the unit circle (0.01 Hz to the
    Nyquist frequency, 4 000 log-spaced points). Meaningful for a loop that is stable when
    closed (check :func:`sampled_stability`).

    Returns
    -------
    dict
        ``alpha``, ``gain_margin_db`` (``20 log10((2 + alpha) / (2 - alpha))``: each command
        may be scaled by that factor up or down), ``phase_margin_deg``
        (``2 atan(alpha / 2)``), both for the two channels at once, and ``frequency_hz``
        where ``mu`` peaks.
    """
    response = _LoopResponse(plant, controller)
    omega = _grid(plant.dt, 4 * N_GRID)
    g = response.loop_matrix(omega)  # u = K P u: L = -g
    eye = np.eye(2)[None]
    s = np.linalg.inv(eye + (-g))
    m = 0.5 * (s - (eye - s))  # (S - T) / 2 with T = I - S
    mu, _ = _structured_peak(m)
    k = int(np.argmax(mu))
    alpha = 1.0 / float(mu[k])
    gain_db = 20.0 * math.log10((2.0 + alpha) / (2.0 - alpha)) if alpha < 2.0 else math.inf
    return {
        "alpha": alpha,
        "gain_margin_db": gain_db,
        "phase_margin_deg": math.degrees(2.0 * math.atan(alpha / 2.0)),
        "frequency_hz": float(omega[k] / (2.0 * math.pi)),
    }
