"""Time-domain simulation of the coupled model with the nonlinear Hertz contact.

The model is the problem, the integrators are behind the :data:`INTEGRATORS` table and the run
returns a :class:`~rrvctl.simulate.result.SimulationResult` (the shape of scipy's ``solve_ivp``).

The vehicle stands at the track centre and the excitation passes under it at speed ``V``
(the paper's setup): wheel ``i`` sees the irregularity ``eta_i(t)`` of
:meth:`rrvctl.excitation.Excitation.wheel_inputs`. The run starts from the static
equilibrium; ``contact="linear"`` runs the same integrator on the contact linearised there,
which is exactly the linear StateSpace of :func:`rrvctl.linear.linearize`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from scipy.sparse.csgraph import reverse_cuthill_mckee

from .._provenance import track_preset
from .._version import __version__
from ..actuator import actuator_matrices
from ..exceptions import ParameterError, SimulationError
from ..limits import check_time_grid
from ..model.contact import contact_force, contact_stiffness, series_compression
from ..model.coupled import CoupledModel, check_dense_size
from ..parameters import ActuatorParameters, to_dict
from .result import SimulationResult

__all__ = [
    "CONTACT_LAWS",
    "FRAMES",
    "INTEGRATORS",
    "Controller",
    "choose_time_step",
    "explicit_step_limit",
    "moving_parameters",
    "resolves_contact_resonance",
    "simulate",
    "simulate_both",
]

CONTACT_LAWS = ("nonlinear", "linear")
MAX_RECORDS = 200_000
MAX_LOSS_INTERVALS = 10_000
CHUNK_STEPS = 2**16
"""Steps per kernel call: the wheel inputs are made one chunk at a time (32 bytes a step, 2 MB a
chunk), so a run's memory does not grow with its duration beyond the decimated records."""
LOSS_CHECK_STEPS = 2**11
"""Steps per kernel call of a run at the smooth-profile step (:func:`choose_time_step`): after
each, a loss of contact stops the run, which is made again at the contact-resonance step."""
CONTACT_LOST = 3
"""Status of a run stopped at a loss of contact (``stop_on_loss``); the kernels' own codes are
0 to 2 (:mod:`rrvctl.simulate._kernels`)."""


@runtime_checkable
class Controller(Protocol):
    """What the simulator needs of a controller: a linear discrete system and actuator limits.

    The controller reads the named ``measurements`` (any linear signal of the result, e.g.
    ``carbody.z``, ``carbody.vel_pitch``, ``secondary1.stroke``) at each sample and commands the
    front and rear actuator forces [N] until the next one (zero-order hold):
    ``x[k+1] = A x[k] + B m[k]``, ``u[k] = C x[k] + D m[k]``. A controller with an attribute
    ``sample_time`` [s] is sampled at that interval (a multiple of the step); otherwise at every
    step.

    Attributes
    ----------
    measurements : tuple of str
    force_limit : float or None
        Saturation of each actuator command [N].
    actuator_time_constant : float or None
        First-order actuator lag [s] (None: ideal force).
    """

    measurements: tuple[str, ...]
    force_limit: float | None
    actuator_time_constant: float | None

    def discretize(self, dt: float) -> tuple[NDArray, NDArray, NDArray, NDArray]:
        """``(A, B, C, D)`` of the controller sampled at ``dt`` [s]; outputs (front, rear)."""
        ...

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description for the provenance."""
        ...


# --------------------------------------------------------------------------------------------
# signals


def _signal_rows(model: CoupledModel) -> tuple[list[str], sp.csr_array]:
    """Linear signals as rows over ``[y, v, a]`` (3 n columns), original DOF order."""
    n = model.n_dof
    names: list[str] = []
    rows: list[NDArray[np.float64]] = []

    def add(name: str, vec: NDArray[np.float64], block: int) -> None:
        row = np.zeros(3 * n)
        row[block * n : (block + 1) * n] = vec
        names.append(name)
        rows.append(row)

    def unit(i: int) -> NDArray[np.float64]:
        e = np.zeros(n)
        e[i] = 1.0
        return e

    for quantity, i in (("z", 0), ("pitch", 1)):
        add(f"carbody.{quantity}", unit(i), 0)
        add(f"carbody.vel_{quantity}", unit(i), 1)
        add(f"carbody.acc_{quantity}", unit(i), 2)
    for body, (iz, ip) in (("bogie1", (2, 3)), ("bogie2", (4, 5))):
        add(f"{body}.z", unit(iz), 0)
        add(f"{body}.pitch", unit(ip), 0)
        add(f"{body}.acc_z", unit(iz), 2)
    for w in range(4):
        add(f"wheelset{w + 1}.z", unit(6 + w), 0)
        add(f"wheelset{w + 1}.acc_z", unit(6 + w), 2)
    for name, g in model.stroke_maps.items():
        add(name, g, 0)
        add(name.replace(".stroke", ".stroke_rate"), g, 1)
    b = model.contact_map.toarray()
    for w in range(4):
        add(f"contact{w + 1}.rail_z", b[w] + unit(6 + w), 0)
    # car-body vertical acceleration above each bogie centre (x = +-l1) and at the car-body
    # ends (x = +-L/2), and the sensors of rrvctl.sensors: accelerometers above the bogies and
    # the secondary stroke transducers
    l1 = model.params.vehicle.bogie_semi_spacing
    half = model.params.vehicle.carbody_half_length
    for suffix, x in (("", l1), ("_end", half)):
        for side, sign in (("front", 1.0), ("rear", -1.0)):
            add(f"carbody.acc_{side}{suffix}", unit(0) + sign * x * unit(1), 2)
    for side, sign in (("front", 1.0), ("rear", -1.0)):
        add(f"sensor.acc_{side}", unit(0) + sign * l1 * unit(1), 2)
    for side, element in (("front", "secondary1"), ("rear", "secondary2")):
        add(f"sensor.stroke_{side}", model.stroke_maps[f"{element}.stroke"], 0)
    return names, sp.csr_array(np.array(rows))


EXTRA_SIGNALS = (
    *(f"contact{w}.force" for w in range(1, 5)),
    *(f"contact{w}.irregularity" for w in range(1, 5)),
    "actuator.front",
    "actuator.rear",
    "actuator.front_command",
    "actuator.rear_command",
    "secondary1.bump_force",
    "secondary2.bump_force",
)


def signal_names(model: CoupledModel) -> list[str]:
    """Every signal a simulation of ``model`` records, in order."""
    return _signal_rows(model)[0] + list(EXTRA_SIGNALS)


# --------------------------------------------------------------------------------------------
# preparation shared by the integrators


@dataclass(frozen=True, eq=False)
class _Prepared:
    """The model in bandwidth-reduced order, ready for the kernels."""

    model: CoupledModel
    perm: NDArray[np.int64]
    mass: sp.csr_array
    damping: sp.csr_array
    stiffness: sp.csr_array
    contact: NDArray[np.float64]
    actuators: NDArray[np.float64]
    delta0: NDArray[np.float64]
    p0: NDArray[np.float64]
    k_h: NDArray[np.float64]
    compliance: NDArray[np.float64]
    names: list[str]
    rows: sp.csr_array


def _permute_rows(rows: sp.csr_array, perm: NDArray[np.int64], n: int) -> sp.csr_array:
    cols = np.concatenate([perm, perm + n, perm + 2 * n])
    return sp.csr_array(rows[:, cols])


def _prepare(model: CoupledModel) -> _Prepared:
    pattern = sp.csr_array(abs(model.mass) + abs(model.damping) + abs(model.stiffness))
    perm = np.asarray(reverse_cuthill_mckee(pattern, symmetric_mode=True), dtype=np.int64)
    n = model.n_dof

    def permute(matrix) -> sp.csr_array:
        return sp.csr_array(sp.csr_array(matrix)[perm][:, perm])

    eq = model.equilibrium
    names, rows = _signal_rows(model)
    return _Prepared(
        model=model,
        perm=perm,
        mass=permute(model.mass),
        damping=permute(model.damping),
        stiffness=permute(model.stiffness),
        contact=np.ascontiguousarray(model.contact_map.toarray()[:, perm]),
        actuators=np.ascontiguousarray(model.actuator_map[perm]),
        delta0=eq.compression.copy(),
        p0=eq.wheel_loads.copy(),
        k_h=eq.contact_stiffness.copy(),
        compliance=np.ascontiguousarray(model.contact_compliance, dtype=float),
        names=names,
        rows=_permute_rows(rows, perm, n),
    )


def _lower_band(matrix: sp.csr_array) -> NDArray[np.float64]:
    """Lower band storage ``ab[i - j, j] = A[i, j]`` of a symmetric sparse matrix."""
    coo = sp.coo_array(matrix)
    lower = coo.row >= coo.col
    offsets = coo.row[lower] - coo.col[lower]
    bw = int(offsets.max()) if offsets.size else 0
    ab = np.zeros((bw + 1, matrix.shape[0]))
    np.add.at(ab, (offsets, coo.col[lower]), coo.data[lower])
    return ab


def _cholesky_band(matrix: sp.csr_array) -> NDArray[np.float64]:
    return np.ascontiguousarray(sla.cholesky_banded(_lower_band(matrix), lower=True))


def explicit_step_limit(model: CoupledModel) -> float:
    """Stability limit ``2 / omega_max`` [s] of Zhai's explicit method for ``model``.

    ``omega_max`` is the highest natural frequency of the undamped model with the contact
    linearised at equilibrium (Zhai, Int. J. Numer. Methods Eng. 39 (1996): stable for
    ``omega_max dt <= 2``, undamped).
    """
    k = sp.csc_array(model.linear_stiffness)
    m = sp.csc_array(model.mass)
    if model.n_dof <= 400:
        top = sla.eigh(
            k.toarray(), m.toarray(), eigvals_only=True, subset_by_index=[model.n_dof - 1] * 2
        )
        lam = float(top[0])
    else:
        lam = float(spla.eigsh(k, k=1, M=m, which="LA", return_eigenvectors=False, tol=1e-8)[0])
    return 2.0 / np.sqrt(lam)


def resolves_contact_resonance(model: CoupledModel, excitation: Any) -> bool:
    """Whether the automatic step of ``excitation`` on ``model`` must resolve the wheel-on-rail
    contact resonance (:func:`choose_time_step`).

    True on the rigid track (there the resonance is the wheelset's bounce on the Hertz spring,
    the response itself), without an excitation (on a smooth rail a moving vehicle sees only
    the sleepers passing, whose harmonics reach it) and over a profile with a corner or a step
    (:meth:`rrvctl.excitation.Excitation.slope_is_continuous` False, or an excitation without
    that method).
    """
    if model.track is None or excitation is None:
        return True
    continuous = getattr(excitation, "slope_is_continuous", None)
    return not (callable(continuous) and bool(continuous()))


def choose_time_step(
    model: CoupledModel, excitation: Any, speed: float, *, contact_resonance: bool | None = None
) -> float:
    """Automatic step [s] for Newmark: resolves the excitation and what it can excite.

    ``dt = min(1e-4, L / (50 V), 1 / (20 f_P1))`` where the contact resonance must be resolved,
    else ``dt = min(L / (50 V), 1 / (5 f_P1))``, with ``L`` the excitation's shortest length
    and ``f_P1`` the wheel-on-rail contact resonance: the wheelset mass and one sleeper bay of
    rail on the linearised Hertz spring.

    The first resolves the resonance with 20 steps a period. Over a profile of continuous slope
    on the elastic track the resonance is not excited (Newmark's average acceleration neither
    damps nor amplifies it), and the second step resolves with 20 steps a period what is: the
    band below ``f_P1 / 4`` (about 200 Hz) that holds the wheelsets on the track (P2, 40-90 Hz)
    and the sleepers on the ballast. :func:`simulate` makes a run that loses contact at the
    second step again at the first (the impact at touch-down rings at ``f_P1``). The time-step
    convergence tests show both within 0.5 % of converged peaks of the car-body accelerations
    and the contact forces, also under the paper's ideal actuator, whose force steps at each
    controller sample (the Newmark kernel restarts each step of force from the acceleration
    just after it).

    Parameters
    ----------
    model : CoupledModel
    excitation : Excitation or None
    speed : float
        ``V`` [m/s].
    contact_resonance : bool, optional
        Resolve the contact resonance whatever the excitation; default
        :func:`resolves_contact_resonance`.

    Returns
    -------
    float
        The step [s].
    """
    if contact_resonance is None:
        contact_resonance = resolves_contact_resonance(model, excitation)
    params = model.params
    k_h = float(np.max(model.equilibrium.effective_stiffness))
    inv_mass = 1.0 / params.vehicle.wheelset_mass
    if model.track is not None:
        inv_mass += 1.0 / (params.track.rail.mass_per_length * params.track.sleeper_spacing)
    f_p1 = np.sqrt(k_h * inv_mass) / (2 * np.pi)
    length = float(excitation.shortest_length()) if excitation is not None else 1.0
    if contact_resonance:
        return float(min(1e-4, length / (50.0 * speed), 1.0 / (20.0 * f_p1)))
    return float(min(length / (50.0 * speed), 1.0 / (5.0 * f_p1)))


# --------------------------------------------------------------------------------------------
# controller data


def _control_every(controller: Controller | None, dt: float) -> int:
    """Steps per controller sample: ``sample_time / dt`` (1 without a sample time)."""
    sample = getattr(controller, "sample_time", None) if controller is not None else None
    if not sample:
        return 1
    every = max(1, round(sample / dt))
    if abs(every * dt - sample) > 1e-9 * sample:
        raise ParameterError(
            f"the controller's `sample_time` = {sample:.6g} s must be a multiple of `dt` = "
            f"{dt:.6g} s"
        )
    return every


def _controller_data(prepared: _Prepared, controller: Controller | None, dt: float):
    n = prepared.model.n_dof
    if controller is None:
        empty = np.zeros((0, 0))
        return (
            empty,
            np.zeros((0, 0)),
            np.zeros((2, 0)),
            np.zeros((2, 0)),
            sp.csr_array((0, 3 * n)),
            0.0,
        )
    if not isinstance(controller, Controller):
        raise ParameterError(
            "`controller` must provide measurements, force_limit, actuator_time_constant, "
            "discretize(dt) and describe() (see rrvctl.simulate.Controller)"
        )
    index = {name: i for i, name in enumerate(prepared.names)}
    unknown = [m for m in controller.measurements if m not in index]
    if unknown:
        raise ParameterError(
            f"controller measurement {unknown[0]!r} is not a linear signal; valid: "
            f"{', '.join(prepared.names)}"
        )
    meas_rows = sp.csr_array(prepared.rows[[index[m] for m in controller.measurements]])
    a, b, c, d = (np.atleast_2d(np.asarray(x, dtype=float)) for x in controller.discretize(dt))
    n_x, n_m = a.shape[0] if a.size else 0, len(controller.measurements)
    a = a.reshape(n_x, n_x)
    b = b.reshape(n_x, n_m)
    c = c.reshape(2, n_x)
    d = d.reshape(2, n_m)
    limit = float(controller.force_limit) if controller.force_limit else 0.0
    return a, b, c, d, meas_rows, limit


IDEAL_ACTUATOR_RUN = "ideal"
"""``simulate(actuator="ideal")``: the paper's loop, an ideal force (or the controller's own
first-order ``actuator_time_constant``) without computation delay or bump stops."""


def _run_actuator(model: CoupledModel, controller: Any, actuator: Any) -> tuple[Any, Any]:
    """The actuator of a run and its controller (see :func:`simulate` ``actuator``).

    ``"ideal"``: None downstream (the paper's ideal force or the controller's lag). None:
    the preset's actuator for a controller without a lag of its own, else as ``"ideal"``.
    With an actuator, a controller without a ``sample_time`` is sampled at the actuator's,
    and the actuator of a controller with its own takes that sample time (its computation
    delay counts the controller's samples): the loop of :mod:`rrvctl.digital`.
    """
    if isinstance(actuator, str):
        if actuator != IDEAL_ACTUATOR_RUN:
            raise ParameterError(
                "`actuator` must be ActuatorParameters, 'ideal' (the paper's ideal force) or "
                f"None; got {actuator!r}"
            )
        return None, controller
    if actuator is None:
        if controller is None or getattr(controller, "actuator_time_constant", None):
            return None, controller
        actuator = model.params.actuator  # the loop that runs: the preset's servo and delay
    if not isinstance(actuator, ActuatorParameters):
        raise ParameterError(
            "`actuator` must be ActuatorParameters, 'ideal' (the paper's ideal force) or "
            f"None; got {actuator!r}"
        )
    if (
        controller is not None
        and not getattr(controller, "sample_time", None)
        and dataclasses.is_dataclass(controller)
        and "sample_time" in {f.name for f in dataclasses.fields(controller)}
    ):
        controller = dataclasses.replace(controller, sample_time=actuator.sample_time)
    sample = getattr(controller, "sample_time", None) if controller is not None else None
    if sample and sample != actuator.sample_time:  # the controller's clock runs the loop
        actuator = dataclasses.replace(actuator, sample_time=float(sample))
    return actuator, controller


def _describe_actuator(controller: Any, actuator: ActuatorParameters | None, requested: Any) -> Any:
    """The run's actuator for the provenance: its parameters, ``"ideal"`` when asked for, or
    None (the controller's own lag or an ideal force by default; passive without bump
    stops)."""
    if actuator is not None:
        return to_dict(actuator)
    return (
        IDEAL_ACTUATOR_RUN if controller is not None and requested == IDEAL_ACTUATOR_RUN else None
    )


def _actuator_of(controller: Controller | None, actuator: ActuatorParameters | None):
    """The servo the run uses: ``actuator``, else the controller's first-order lag, else ideal.

    ``actuator=None`` keeps the older meaning of a controller's ``actuator_time_constant``
    (a first-order lag without computation delay, now integrated exactly) and an ideal force
    without one; no bump stop then.
    """
    if actuator is not None:
        if not isinstance(actuator, ActuatorParameters):
            raise ParameterError(f"`actuator` must be ActuatorParameters; got {actuator!r}")
        if controller is not None and getattr(controller, "actuator_time_constant", None):
            raise ParameterError(
                "give the actuator either as `actuator` or as the controller's "
                "`actuator_time_constant`, not both"
            )
        return actuator, True
    tau = getattr(controller, "actuator_time_constant", None) if controller is not None else None
    if tau:
        lag = ActuatorParameters(
            order=1, bandwidth_hz=1.0 / (2.0 * np.pi * tau), computation_delay_samples=0
        )
        return lag, False
    return ActuatorParameters(order=0, computation_delay_samples=0), False


def _servo_data(actuator: ActuatorParameters, dt: float):
    """One servo sampled exactly at the time step ``dt``: ``(Phi, Gamma, C, D)``."""
    a1, b1, c1, d1 = actuator_matrices(actuator)
    n1 = a1.shape[0]
    if n1 == 0:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), float(d1[0, 0])
    block = np.zeros((n1 + 1, n1 + 1))
    block[:n1, :n1] = a1
    block[:n1, n1:] = b1
    phi = sla.expm(block * dt)
    return (
        np.ascontiguousarray(phi[:n1, :n1]),
        np.ascontiguousarray(phi[:n1, n1]),
        np.ascontiguousarray(c1[0]),
        0.0,
    )


# --------------------------------------------------------------------------------------------
# integrators


@dataclass(frozen=True)
class _Run:
    """Raw output of an integrator."""

    time: NDArray[np.float64]
    rows: NDArray[np.float64]
    peaks: NDArray[np.float64]
    rms: NDArray[np.float64]
    status: int
    fail_step: int
    fail_dof: int
    loss_time: NDArray[np.float64]
    intervals: list[list[tuple[float, float]]]


@dataclass(frozen=True)
class _RunSpec:
    """What an integrator of :data:`INTEGRATORS` runs: one signature for all of them."""

    prepared: _Prepared
    inputs: _WheelInputs
    dt: float
    """Time step [s]."""
    n_steps: int
    linear: bool
    """The linearised contact law instead of Hertz's."""
    controller: Controller | None
    record_every: int
    """Steps between records."""
    max_disp: float
    """Divergence limit on any displacement [m]."""
    options: dict[str, Any]
    """Options of the ``solve_ivp`` reference (method, rtol, atol, max_step)."""
    actuator: ActuatorParameters | None
    sensors: Any = None
    seed: Any = None
    """Seed of the sensor noise."""
    frame: str = "fixed"
    """One of :data:`FRAMES`."""
    stop_on_loss: bool = False
    """Stop with :data:`CONTACT_LOST` at the first loss of contact (checked every
    :data:`LOSS_CHECK_STEPS` steps)."""


class _WheelInputs:
    """The wheel inputs ``eta`` [m] of a run on its step grid ``t_k = k dt``, made on demand."""

    def __init__(self, excitation, model: CoupledModel, speed: float, dt: float, n_steps: int):
        self.excitation = excitation
        self.wheel_positions = model.params.vehicle.wheel_positions
        self.speed = speed
        self.dt = dt
        self.n_steps = n_steps

    def grid(self, k0: int, k1: int) -> NDArray[np.float64]:
        """``eta`` at steps ``k0 .. k1`` inclusive, shape ``(4, k1 - k0 + 1)``."""
        if self.excitation is None:
            return np.zeros((4, k1 - k0 + 1))
        timepts = np.arange(k0, k1 + 1) * self.dt
        eta = np.asarray(
            self.excitation.wheel_inputs(timepts, self.speed, self.wheel_positions), dtype=float
        )
        if eta.shape != (4, timepts.size) or not np.all(np.isfinite(eta)):
            raise ParameterError("the excitation must give finite wheel inputs of shape (4, n)")
        return np.ascontiguousarray(eta)


def _initial_acceleration(prepared: _Prepared, eta0, linear: bool) -> NDArray[np.float64]:
    """``a0 = M^-1 (-B^T (P - P0))`` at rest with the initial irregularity."""
    if linear:
        dp = prepared.model.equilibrium.effective_stiffness * eta0
    else:
        g = prepared.model.hertz_constant
        delta = series_compression(prepared.delta0 + eta0, g, prepared.compliance, prepared.p0)
        dp = contact_force(delta, g) - prepared.p0
    if not np.any(dp):
        return np.zeros(prepared.model.n_dof)
    return spla.splu(sp.csc_array(prepared.mass)).solve(-prepared.contact.T @ dp)


def _noise_levels(controller, sensors) -> NDArray[np.float64] | None:
    """Rms noise per measurement of the controller (``sensor.acc_*``, ``sensor.stroke_*``)."""
    if controller is None or sensors is None:
        return None
    levels = np.array(
        [
            sensors.acceleration_noise
            if m.startswith("sensor.acc")
            else sensors.stroke_noise
            if m.startswith("sensor.stroke")
            else 0.0
            for m in controller.measurements
        ]
    )
    return levels if np.any(levels > 0) else None


def _antialias_data(controller, sensors, dt: float) -> tuple[NDArray[np.float64], ...]:
    """The anti-aliasing filters of the controller's measured channels (``sensor.*``), one time
    step ``dt`` of the simulation: ``(Phi, G0, G1, C_F, pass, X0)`` (see
    :func:`rrvctl.simulate._kernels.run_newmark`).

    ``x_f+ = Phi x_f + G0 m_k + G1 m_k+1`` is exact for the measured signals ``m`` linear over
    the step (first-order hold: the block exponential of ``[[A h, B h, 0], [0, 0, I], [0, 0,
    0]]``); ``C_F x_f + pass m`` is what the converter samples (``pass = 1`` on a channel
    without filter, e.g. the paper's ideal displacement); ``X0 = -A^-1 B`` the steady state.
    Empty arrays without filters: the kernels then read the signals directly.
    """
    from ..sensors import SensorSet, antialias_filter

    names = tuple(controller.measurements) if controller is not None else ()
    n_m = len(names)
    sensors = SensorSet() if sensors is None else sensors
    a1, b1, c1 = antialias_filter(sensors)
    n1 = a1.shape[0]
    filtered = [i for i, m in enumerate(names) if m.startswith("sensor.")] if n1 else []
    n_f = n1 * len(filtered)
    passed = np.ones(n_m)
    if n_f == 0:
        empty = (np.zeros((0, 0)), np.zeros((0, n_m)), np.zeros((0, n_m)), np.zeros((n_m, 0)))
        return (*empty, passed, np.zeros((0, n_m)))
    sensors.check_sampling(dt * _control_every(controller, dt))
    a = np.kron(np.eye(len(filtered)), a1)
    sel = np.zeros((len(filtered), n_m))  # filtered channel <- measurement
    sel[np.arange(len(filtered)), filtered] = 1.0
    b = np.kron(np.eye(len(filtered)), b1) @ sel
    c = sel.T @ np.kron(np.eye(len(filtered)), c1)
    passed[filtered] = 0.0
    block = np.zeros((n_f + 2 * n_m, n_f + 2 * n_m))
    block[:n_f, :n_f] = a * dt
    block[:n_f, n_f : n_f + n_m] = b * dt
    block[n_f : n_f + n_m, n_f + n_m :] = np.eye(n_m)
    phi = sla.expm(block)
    g_a, g_b = phi[:n_f, n_f : n_f + n_m], phi[:n_f, n_f + n_m :]
    x0 = -np.linalg.solve(a, b)
    return tuple(np.ascontiguousarray(m) for m in (phi[:n_f, :n_f], g_a - g_b, g_b, c, passed, x0))


def _kernel_run(kind: str, spec: _RunSpec) -> _Run:
    """Run a compiled kernel over chunks of :data:`CHUNK_STEPS` steps, carrying its state."""
    from . import _kernels

    prepared, inputs, dt, n_steps = spec.prepared, spec.inputs, spec.dt, spec.n_steps
    controller, sensors, frame = spec.controller, spec.sensors, spec.frame
    n = prepared.model.n_dof
    every = _control_every(controller, dt)
    ctrl_a, ctrl_b, ctrl_c, ctrl_d, meas, limit = _controller_data(prepared, controller, dt * every)
    servo, bump_stops = _actuator_of(controller, spec.actuator)
    if bump_stops and controller is not None and limit == 0.0:
        limit = servo.force_limit
    bump_limit = servo.stroke_limit if bump_stops else 0.0
    bump_k = servo.bump_stop_stiffness if bump_stops else 0.0
    n_delay = servo.computation_delay_samples if controller is not None else 0
    antialias = _antialias_data(controller, sensors, dt)
    travel = kind == "newmark" and frame in ("moving", "window")
    out = _moving_rows(prepared) if travel else prepared.rows
    chunk = max(1, int(CHUNK_STEPS))
    if spec.stop_on_loss:
        chunk = min(chunk, LOSS_CHECK_STEPS)
    eta = inputs.grid(0, min(chunk, n_steps))
    y = np.zeros(n)
    v = np.zeros(n)
    a = _initial_acceleration(prepared, eta[:, 0], spec.linear)
    servo_step = _servo_data(servo, dt)
    # state carried across chunks: controller state, held command, actuator forces, and the
    # integrator's own (Newmark: compressions; Zhai: previous acceleration)
    carry = (
        np.zeros(ctrl_a.shape[0]),
        np.zeros(2),
        np.zeros(2),
        np.zeros(4) if kind == "newmark" else a.copy(),
        np.zeros((2, servo_step[0].shape[0])),
        np.zeros((n_delay, 2)),
        np.zeros(2),
        np.zeros(antialias[0].shape[0]),
        np.zeros(antialias[1].shape[1]),
    )
    intervals = np.zeros((4, MAX_LOSS_INTERVALS, 2))
    in_loss = np.zeros(4, dtype=np.bool_)
    loss_start = np.zeros(4)
    n_intervals = np.zeros(4, dtype=np.int64)
    loss_time = np.zeros(4)
    loss = (in_loss, loss_start, intervals, n_intervals, loss_time)
    n_out = out.shape[0] + len(EXTRA_SIGNALS)
    rows = np.zeros((n_out, n_steps // spec.record_every + 1))
    peaks = np.zeros(n_out)
    sumsq = np.zeros(n_out)
    state = (y, v, a, carry, loss, rows, peaks, sumsq)
    contact_data = (
        prepared.contact,
        prepared.delta0,
        prepared.p0,
        prepared.k_h,
        prepared.model.hertz_constant,
        spec.linear,
        prepared.compliance,
        _NO_INTS if travel or not np.any(prepared.compliance) else _rail_z_rows(prepared),
    )
    loop_data = (
        prepared.actuators,
        (ctrl_a, ctrl_b, ctrl_c, ctrl_d),
        _csr_triplet(meas),
        limit,
        servo_step,
        (bump_limit, bump_k),
        _csr_triplet(out),
        spec.record_every,
        spec.max_disp,
        every,
        antialias,
    )
    m, c, k = prepared.mass, prepared.damping, prepared.stiffness
    # M^-1 F_a: the acceleration of a unit step of each actuator force, for the steps of an
    # ideal force at its samples (a servo's force is continuous)
    m_inv_fa = np.zeros((n, 2))
    if controller is not None and servo_step[0].shape[0] == 0:
        m_inv_fa[:] = spla.spsolve(
            sp.csc_array(m), np.asarray(prepared.actuators, dtype=float)
        ).reshape(n, 2)
    if kind == "newmark":
        a0, a1 = 4.0 / (dt * dt), 2.0 / dt
        keff = sp.csr_array(k + a1 * c + a0 * m)
        band = _cholesky_band(keff)
        gmat = np.ascontiguousarray(
            sla.cho_solve_banded((band, True), np.ascontiguousarray(prepared.contact.T))
        )
        s_mat = prepared.contact @ gmat
        # the rail's compliance under the wheels, in series with the Hertz springs
        s_inv = np.linalg.inv(0.5 * (s_mat + s_mat.T) + np.diag(prepared.compliance))
        # Compressions converge to 1e-8 of the static one (a force error ~1e-6 of P0).
        tol = 1e-8 * float(np.max(prepared.delta0))
        kernel = _kernels.run_newmark
        m_s, c_s = sp.csr_array(m).copy(), sp.csr_array(c).copy()
        m_s.sort_indices()
        c_s.sort_indices()
        # M and C on one pattern: the kernel makes both products in one pass
        mc = _kernels.merge_ell(
            m_s.indptr.astype(np.int64),
            m_s.indices.astype(np.int64),
            m_s.data.astype(float),
            c_s.indptr.astype(np.int64),
            c_s.indices.astype(np.int64),
            c_s.data.astype(float),
        )
        matrices = (*mc, band, gmat, s_inv, tol, m_inv_fa)
        moving = _moving_data(prepared, band, inputs.speed) if travel else _FIXED_FRAME
        frame_data = (moving,)
    else:
        kernel = _kernels.run_zhai
        matrices = (
            k.indptr.astype(np.int64),
            k.indices.astype(np.int64),
            k.data,
            c.indptr.astype(np.int64),
            c.indices.astype(np.int64),
            c.data,
            _cholesky_band(m),
            m_inv_fa,
        )
        frame_data = ()
    noise_levels = _noise_levels(controller, sensors)
    rng = np.random.default_rng(spec.seed)
    shift = _WindowShift(prepared, moving, inputs.speed, dt) if frame == "window" else None
    k0 = 0
    while True:
        k1 = min(k0 + chunk, n_steps)
        if shift is not None:
            k1 = min(k1, shift.next_step)
        if k0 > 0:
            eta = inputs.grid(k0, k1)
        if noise_levels is None:
            noise = np.zeros((0, 0))
        else:  # drawn chunk by chunk in step order: the same sequence as one draw
            noise = noise_levels[:, None] * rng.standard_normal((noise_levels.size, k1 - k0))
        status, steps_done, fail_dof = kernel(
            dt, k0, k1, matrices, contact_data, eta, noise, loop_data, state, *frame_data
        )
        if status == 0 and spec.stop_on_loss and (in_loss.any() or n_intervals.any()):
            status = CONTACT_LOST
        if status != 0 or k1 >= n_steps:
            break
        if shift is not None and k1 == shift.next_step:
            shift.apply(y, v, a)
        k0 = k1
    if status == 0:
        _kernels._close_loss(in_loss, loss_start, intervals, n_intervals, n_steps * dt)
    n_taken = steps_done + 1
    n_rec = min(rows.shape[1], steps_done // spec.record_every + 1)
    time = np.arange(n_rec) * dt * spec.record_every
    loss_intervals = [
        [
            tuple(map(float, intervals[w, i]))
            for i in range(min(int(n_intervals[w]), MAX_LOSS_INTERVALS))
        ]
        for w in range(4)
    ]
    return _Run(
        time=time,
        rows=rows[:, :n_rec],
        peaks=peaks,
        rms=np.sqrt(sumsq / n_taken),
        status=int(status),
        fail_step=int(steps_done),
        fail_dof=int(prepared.perm[fail_dof]) if fail_dof >= 0 else -1,
        loss_time=loss_time,
        intervals=loss_intervals,
    )


def _csr_triplet(matrix: sp.csr_array) -> tuple[NDArray[np.int64], NDArray[np.int64], Any]:
    """``(indptr, indices, data)`` of a CSR matrix, in the kernels' dtypes."""
    return (
        matrix.indptr.astype(np.int64),
        matrix.indices.astype(np.int64),
        matrix.data.astype(float),
    )


_NO_INTS = np.zeros(0, dtype=np.int64)
_FIXED_FRAME = (
    np.zeros(0),  # q0
    np.zeros(0),  # u0
    np.zeros((4, 0)),  # colw
    np.zeros((4, 4, 0)),  # cols
    _NO_INTS,  # elem
    np.zeros(0),  # node_x: empty, the fixed frame
    np.zeros((0, 2), dtype=np.int64),  # node_dofs
    _NO_INTS,  # wheel_dofs
    np.zeros(0),  # x0
    0.0,  # speed
    0.0,  # phi_coef
    0.0,  # bending
    np.zeros(0),  # rail0
    _NO_INTS,  # rz_idx
)
"""The frame argument of :func:`rrvctl.simulate._kernels.run_newmark` in the fixed frame: the
moving frame's data (:func:`_moving_data`), every array empty."""


def _moving_data(prepared: _Prepared, band: NDArray[np.float64], speed: float):
    """The moving frame's data of :func:`rrvctl.simulate._kernels.run_newmark`, in the
    kernel's (bandwidth-reduced) order."""
    model = prepared.model
    track = model.track
    n = model.n_dof
    perm = prepared.perm
    inv = np.empty(n, dtype=np.int64)
    inv[perm] = np.arange(n)
    q0 = np.ascontiguousarray(model.equilibrium.q[perm])
    node_dofs = np.where(track.node_dofs >= 0, inv[np.maximum(track.node_dofs, 0) + 10], -1)
    wheel_dofs = np.ascontiguousarray(inv[6:10])
    f0 = prepared.contact.T @ prepared.p0  # B0^T P0: the start's static contact forces
    u0 = sla.cho_solve_banded((band, True), f0)
    units = np.zeros((n, 4))
    units[wheel_dofs, np.arange(4)] = 1.0
    colw = np.ascontiguousarray(sla.cho_solve_banded((band, True), units).T)  # wheel-major
    rail = model.params.track.rail
    shear = rail.shear_stiffness
    phi_coef = 12.0 * rail.bending_stiffness / shear if np.isfinite(shear) else 0.0
    eq = model.equilibrium
    q = eq.q
    rail0 = model.contact_map @ q + q[6:10] - model.contact_compliance * eq.wheel_loads
    return (
        q0,
        np.ascontiguousarray(u0),
        colw,
        np.zeros((4, 4, n)),
        -np.ones(4, dtype=np.int64),
        np.ascontiguousarray(track.node_x, dtype=float),
        np.ascontiguousarray(node_dofs, dtype=np.int64),
        wheel_dofs,
        np.array(model.contact_positions, dtype=float),  # a copy: the window shifts it
        float(speed),
        float(phi_coef),
        float(rail.bending_stiffness),
        np.ascontiguousarray(rail0, dtype=float),
        _rail_z_rows(prepared),
    )


class _WindowShift:
    """The track window that follows the moving vehicle: each time the vehicle has travelled
    one sleeper spacing, every track state moves one bay back (the rear bay leaves, a bay at
    rest enters at the front) and the wheels one spacing back with it. On the uniform,
    periodic track this is the vehicle running on an endless track at the cost of the window.
    """

    def __init__(self, prepared: _Prepared, moving: tuple, speed: float, dt: float):
        model = prepared.model
        track = model.params.track
        matrices = model.track
        h = track.sleeper_spacing / track.elements_per_span
        steps = np.diff(matrices.node_x)
        if not np.allclose(steps, h, rtol=1e-9, atol=0.0):
            raise ParameterError(
                "`frame` = 'window' needs a uniform rail mesh: `track.end_distance` a multiple "
                f"of the element length {h:g} m; got {track.end_distance:g} m"
            )
        n = model.n_dof
        perm = prepared.perm
        inv = np.empty(n, dtype=np.int64)
        inv[perm] = np.arange(n)
        src = np.arange(n)  # original order: new value at i is the old one at src[i]
        p = track.elements_per_span
        nodes = matrices.node_dofs + np.where(matrices.node_dofs >= 0, 10, 0)
        for j in range(nodes.shape[0]):
            for c in range(2):
                if nodes[j, c] >= 10:
                    ahead = j + p
                    src_dof = nodes[ahead, c] if ahead < nodes.shape[0] else -1
                    src[nodes[j, c]] = src_dof if src_dof >= 10 else -1
        for group in (matrices.sleeper_dofs, matrices.ballast_dofs):
            group = np.asarray(group) + 10
            src[group[:-1]] = group[1:]
            if group.size:
                src[group[-1]] = -1
        self.src = np.where(src[perm] >= 0, inv[np.maximum(src[perm], 0)], -1)
        self.q0 = moving[0]
        self.elem = moving[4]
        self.x0 = moving[8]
        self.spacing = track.sleeper_spacing
        self.steps_per_bay = track.sleeper_spacing / (speed * dt)
        self.count = 0
        self.next_step = max(1, int(np.ceil(self.steps_per_bay - 1e-9)))

    def apply(self, y, v, a) -> None:
        """Shift the states one bay back (in place) and the wheels' start positions."""
        fresh = self.src < 0
        src = np.maximum(self.src, 0)
        total = self.q0 + y
        y[:] = np.where(fresh, 0.0, total[src]) - self.q0
        v[:] = np.where(fresh, 0.0, v[src])
        a[:] = np.where(fresh, 0.0, a[src])
        self.x0 -= self.spacing
        self.elem[:] = -1
        self.count += 1
        self.next_step = int(np.ceil((self.count + 1) * self.steps_per_bay - 1e-9))


def _rail_z_rows(prepared: _Prepared) -> NDArray[np.int64]:
    return np.array([prepared.names.index(f"contact{w}.rail_z") for w in range(1, 5)], np.int64)


def _moving_rows(prepared: _Prepared) -> sp.csr_array:
    """The output rows with ``contact<w>.rail_z`` zeroed: the kernel writes them in the moving
    frame."""
    keep = np.ones(prepared.rows.shape[0])
    keep[_rail_z_rows(prepared)] = 0.0
    return sp.csr_array(sp.diags_array(keep) @ prepared.rows)


def _newmark(spec: _RunSpec) -> _Run:
    return _kernel_run("newmark", spec)


def _zhai(spec: _RunSpec) -> _Run:
    limit = explicit_step_limit(spec.prepared.model)
    dt = spec.dt
    if dt > limit:
        raise ParameterError(
            f"`dt` = {dt:.3g} s is above the stability limit of Zhai's explicit method for this "
            f"model, 2/omega_max = {limit:.3g} s; use dt <= {limit:.3g} s or the newmark "
            "integrator"
        )
    return _kernel_run("zhai", spec)


def _solve_ivp(spec: _RunSpec) -> _Run:
    """Reference path: scipy's ``solve_ivp`` (Radau by default) on the first-order system.

    Unlike the compiled kernels it makes the wheel inputs of the whole run at once (32 bytes a
    step, interpolated between steps): a reference for cross-checks on short runs.
    """
    from scipy.integrate import solve_ivp

    prepared, inputs, dt, n_steps = spec.prepared, spec.inputs, spec.dt, spec.n_steps
    linear, record_every, options = spec.linear, spec.record_every, spec.options
    if spec.controller is not None or spec.actuator is not None:
        raise ParameterError(
            "the solve_ivp reference integrator runs passive cases only (no controller, no "
            "actuator or bump stops)"
        )
    model = prepared.model
    n = model.n_dof
    check_dense_size(n, "the solve_ivp reference integrator")
    lu = spla.splu(sp.csc_array(prepared.mass))
    m_inv_k = lu.solve(prepared.stiffness.toarray())
    m_inv_c = lu.solve(prepared.damping.toarray())
    m_inv_b = lu.solve(prepared.contact.T)
    timepts = np.arange(n_steps + 1) * dt
    eta = inputs.grid(0, n_steps)
    g = model.hertz_constant
    # The Jacobian's constant part, built once; each call adds the rank-4 contact term. (The
    # consistent FE mass makes M^-1 K full: no sparse Jacobian exists in these coordinates.)
    jac_linear = np.zeros((2 * n, 2 * n))
    jac_linear[:n, n:] = np.eye(n)
    jac_linear[n:, :n] = -m_inv_k
    jac_linear[n:, n:] = -m_inv_c

    def eta_at(t: float) -> NDArray[np.float64]:
        """Linear interpolation of the wheel inputs on their uniform grid."""
        u = min(max(t / dt, 0.0), float(n_steps))
        k = min(int(u), n_steps - 1)
        w = u - k
        return (1.0 - w) * eta[:, k] + w * eta[:, k + 1]

    k_lin = model.equilibrium.effective_stiffness
    c = prepared.compliance

    def law(trial):
        """Contact force change and its tangent for the compressions ``trial`` at ``P0``."""
        if linear:
            return k_lin * (trial - prepared.delta0), k_lin
        delta = series_compression(trial, g, c, prepared.p0)
        k = contact_stiffness(delta, g)
        return contact_force(delta, g) - prepared.p0, k / (1.0 + c * k)

    def rhs(t, x):
        y, v = x[:n], x[n:]
        dp, _ = law(prepared.delta0 + prepared.contact @ y + eta_at(t))
        return np.concatenate([v, -m_inv_k @ y - m_inv_c @ v - m_inv_b @ dp])

    def jac(t, x):
        y = x[:n]
        _, k = law(prepared.delta0 + prepared.contact @ y + eta_at(t))
        out = jac_linear.copy()
        out[n:, :n] -= (m_inv_b * k) @ prepared.contact
        return out

    x0 = np.zeros(2 * n)
    x0[n:] = 0.0
    method = options.get("method", "Radau")
    sol = solve_ivp(
        rhs,
        (0.0, timepts[-1]),
        x0,
        method=method,
        t_eval=timepts[::record_every],
        jac=jac if method in ("Radau", "BDF", "LSODA") else None,
        rtol=options.get("rtol", 1e-8),
        atol=options.get("atol", 1e-12),
        max_step=options.get("max_step", 10 * dt),
    )
    n_rec = sol.t.size
    rows = np.zeros((prepared.rows.shape[0] + len(EXTRA_SIGNALS), n_rec))
    for k_t in range(n_rec):
        x = sol.y[:, k_t]
        y, v = x[:n], x[n:]
        acc = rhs(sol.t[k_t], x)[n:]
        e = eta_at(sol.t[k_t])
        dp, _ = law(prepared.delta0 + prepared.contact @ y + e)
        lin = prepared.rows @ np.concatenate([y, v, acc])
        lin[_rail_z_rows(prepared)] -= prepared.compliance * dp  # the rail under the wheel
        rows[:, k_t] = np.concatenate([lin, prepared.p0 + dp, e, np.zeros(len(EXTRA_SIGNALS) - 8)])
    status = 0 if sol.success else 1
    force = rows[prepared.rows.shape[0] : prepared.rows.shape[0] + 4]
    loss_time = np.sum(force <= 0.0, axis=1) * dt * record_every
    return _Run(
        time=sol.t,
        rows=rows,
        peaks=np.max(np.abs(rows), axis=1),
        rms=np.sqrt(np.mean(rows**2, axis=1)),
        status=status,
        fail_step=n_rec - 1,
        fail_dof=-1,
        loss_time=loss_time,
        intervals=[[] for _ in range(4)],
    )


INTEGRATORS = {
    "newmark": _newmark,
    "zhai": _zhai,
    "solve_ivp": _solve_ivp,
}
"""Integrator name -> implementation, each a function of a :class:`_RunSpec` returning the raw
:class:`_Run`: ``newmark`` (implicit, average acceleration, the default),
``zhai`` (explicit two-step, needs ``dt`` below its stability limit) and ``solve_ivp`` (scipy's
Radau, the reference for cross-checks; slow)."""


# --------------------------------------------------------------------------------------------
# the public entry point


def _positive(name: str, value: Any, unit: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"`{name}` must be a number [{unit}]; got {value!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise ParameterError(f"`{name}` must be > 0 [{unit}]; got {value!r}")
    return value


def simulate(
    model: CoupledModel,
    excitation: Any,
    *,
    speed: float,
    duration: float,
    contact: str = "nonlinear",
    integrator: str = "newmark",
    dt: float | None = None,
    controller: Controller | None = None,
    actuator: ActuatorParameters | str | None = None,
    sensors: Any = None,
    seed: Any = None,
    output_dt: float | None = None,
    max_displacement: float = 0.5,
    max_lift_time: float = 0.1,
    max_force_factor: float = 20.0,
    raise_on_failure: bool = True,
    options: dict[str, Any] | None = None,
    frame: str = "fixed",
) -> SimulationResult:
    """Simulate the coupled model passing over an excitation.

    Parameters
    ----------
    model : CoupledModel
    excitation : rrvctl.excitation.Excitation or None
        The irregularity under the wheels (None: a perfect track).
    speed : float
        Vehicle speed ``V`` [m/s].
    duration : float
        Simulated time [s].
    contact : {"nonlinear", "linear"}
        Hertz contact with loss of contact, or the contact linearised at equilibrium
        (the linear StateSpace model).
    integrator : str
        A key of :data:`INTEGRATORS`.
    dt : float, optional
        Time step [s]; default :func:`choose_time_step`: for ``newmark`` over a profile of
        continuous slope its smooth-profile step, the run made again at the contact-resonance
        step if a wheel leaves the rail (or the run fails), the contact-resonance step with an
        ideal force without a lag; below the explicit limit for ``zhai``.
        ``provenance["dt_rule"]`` says which rule set it.
    controller : Controller, optional
        Active suspension in the loop; None for the passive vehicle.
    actuator : ActuatorParameters, "ideal" or None
        The servo-actuators, computation delay, force limit and bump stops (e.g.
        ``model.params.actuator``, the loop of :mod:`rrvctl.digital`): the servo states are
        integrated exactly over each step with the applied command held, the command is
        applied ``computation_delay_samples`` controller samples after the measurement it comes
        from and saturated at ``force_limit`` (unless the controller has its own), and a
        spring of ``bump_stop_stiffness`` acts across each secondary suspension beyond
        ``+-stroke_limit`` (also on a passive run); a controller without a ``sample_time`` is
        sampled at the actuator's. ``"ideal"``: the paper's loop, an ideal force (or the
        controller's own ``actuator_time_constant`` as a first-order lag) without computation
        delay, no bump stops (the provenance says ``"ideal"``). None (default): with a
        controller, ``model.params.actuator``, the loop that runs, unless the controller has
        its own ``actuator_time_constant`` (then as ``"ideal"``); passive, no actuator and no
        bump stops.
    sensors : SensorSet, optional
        The sensors (:class:`rrvctl.sensors.SensorSet`): the controller's ``sensor.acc_*`` and
        ``sensor.stroke_*`` measurements pass its analogue anti-aliasing filters (integrated
        over every time step, exact for signals linear over the step) before they are
        sampled, and white noise of its rms levels adds at every sample. None:
        ``SensorSet()``, noiseless with the default 200 Hz filters, as
        :func:`rrvctl.digital.sampled_plant`; ``SensorSet(antialias_hz=None)`` samples the
        signals themselves. Other measurements (the paper's ideal displacement) are read
        unfiltered.
    seed : int or numpy Generator, optional
        Seed of the sensor noise. A Generator is drawn from as by one run: a run made again
        at the contact-resonance step starts from the state it had at the call.
    output_dt : float, optional
        Recording interval [s], a multiple of ``dt`` (default every step, thinned to at most
        200 000 records). Peaks and rms always use every step.
    max_displacement : float
        A displacement beyond this [m] (or a non-finite one) counts as divergence.
    max_lift_time : float
        A wheel off the rail for longer than this in one interval [s] makes the run
        implausible (a real wheel lifts for milliseconds at an impact; tenths of a second
        mean the vehicle has derailed or the model has left its domain).
    max_force_factor : float
        A wheel-rail force above this multiple of the static wheel load [-] makes the run
        implausible (the impacts of wheel flats and dipped joints reach a few times the
        static load; twenty times is beyond what the model represents).
    raise_on_failure : bool
        Raise :class:`~rrvctl.exceptions.SimulationError` on divergence or an implausible run
        (default), or return a result with ``success=False``; the message gives the time and
        the signal.
    options : dict, optional
        Integrator options (``solve_ivp``: ``method``, ``rtol``, ``atol``, ``max_step``).
    frame : {"fixed", "moving"}
        ``"fixed"`` (the paper's setup): the vehicle stands at its place on the track and the
        irregularity passes under it. ``"moving"``: the vehicle travels along the track at
        ``speed`` from where the model puts it (``vehicle_offset``; see
        :func:`moving_parameters`), the contact points move across the rail elements and the
        sleepers, and the irregularity is fixed to the rail (the same wheel inputs): the
        sleeper-passing excitation at ``V / d`` comes out by itself. Newmark and the
        nonlinear contact only; the wheels must stay a sleeper spacing from the rail ends.
        ``"window"``: the same moving vehicle on a window of the track that follows it (each
        sleeper spacing travelled, the track's states move one bay back): an endless uniform
        track at the cost of the model's own, for long runs.

    Returns
    -------
    SimulationResult
    """
    if frame not in FRAMES:
        raise ParameterError(f"`frame` must be one of {', '.join(FRAMES)}; got {frame!r}")
    speed = _positive("speed", speed, "m/s")
    duration = _positive("duration", duration, "s")
    if contact not in CONTACT_LAWS:
        raise ParameterError(f"`contact` must be one of {', '.join(CONTACT_LAWS)}; got {contact!r}")
    if integrator not in INTEGRATORS:
        raise ParameterError(
            f"`integrator` must be one of {', '.join(INTEGRATORS)}; got {integrator!r}"
        )
    max_displacement = _positive("max_displacement", max_displacement, "m")
    max_lift_time = _positive("max_lift_time", max_lift_time, "s")
    max_force_factor = _positive("max_force_factor", max_force_factor, "-")
    requested = actuator
    actuator, controller = _run_actuator(model, controller, actuator)
    given_dt = dt is not None
    step_rule = "given"
    if dt is None:
        # the smooth-profile step (Newmark only): a loss of contact stops the run, made again
        # at the contact-resonance step
        smooth = integrator == "newmark" and not resolves_contact_resonance(model, excitation)
        step_rule = "smooth profile" if smooth else "contact resonance"
        dt = choose_time_step(model, excitation, speed, contact_resonance=not smooth)
        explicit = 0.9 * explicit_step_limit(model) if integrator == "zhai" else math.inf
        if dt > explicit:
            dt, step_rule = explicit, "explicit stability limit"
        sample = getattr(controller, "sample_time", None) if controller is not None else None
        if sample:  # a whole number of steps per controller sample
            dt = sample / np.ceil(sample / dt - 1e-9)
    dt = _positive("dt", dt, "s")
    if output_dt is not None:
        output_dt = _positive("output_dt", output_dt, "s")
    shortest = float(excitation.shortest_length()) if excitation is not None else math.inf

    def run_at(dt: float, stop_on_loss: bool, prepared: _Prepared | None):
        """The run on the step ``dt`` [s], its record interval [steps] and the prepared model
        (made here unless given)."""
        n_steps = check_time_grid(  # limits on the grid, each with its reason
            duration,
            dt,
            feature_time=shortest / speed if given_dt and math.isfinite(shortest) else None,
            n_dof=model.n_dof,
        )
        if output_dt is None:
            record_every = max(1, int(np.ceil((n_steps + 1) / MAX_RECORDS)))
        else:
            record_every = max(1, round(output_dt / dt))
            if abs(record_every * dt - output_dt) > 1e-9 * output_dt:
                raise ParameterError(
                    f"`output_dt` must be a multiple of `dt` = {dt:.6g} s; got {output_dt:.6g}"
                )
        if frame in ("moving", "window"):
            travelled = n_steps * dt if frame == "moving" else 0
            _check_moving(model, contact, integrator, speed, travelled)
            _check_moving_measurements(controller)
        if prepared is None:
            prepared = _prepare(model)
        spec = _RunSpec(
            prepared=prepared,
            inputs=_WheelInputs(excitation, model, speed, dt, n_steps),
            dt=dt,
            n_steps=n_steps,
            linear=contact == "linear",
            controller=controller,
            record_every=record_every,
            max_disp=max_displacement,
            options=options or {},
            actuator=actuator,
            sensors=sensors,
            seed=seed,
            frame=frame,
            stop_on_loss=stop_on_loss,
        )
        return INTEGRATORS[integrator](spec), record_every, prepared

    stop = step_rule == "smooth profile" and contact == "nonlinear"
    # a Generator seed is put back to where it was for a second run: its noise is the one a
    # single run at the second step would draw
    start_state = seed.bit_generator.state if isinstance(seed, np.random.Generator) else None
    run, record_every, prepared = run_at(dt, stop, None)
    if step_rule == "smooth profile" and run.status != 0:  # lost contact, diverged, ...
        # a whole number of contact-resonance steps in each smooth-profile step: the controller
        # sample and output_dt stay whole numbers of steps
        fine = choose_time_step(model, excitation, speed, contact_resonance=True)
        dt = dt / np.ceil(dt / fine - 1e-9)
        why = "a loss of contact" if run.status == CONTACT_LOST else "a failed run"
        step_rule = f"contact resonance, after {why} at the smooth-profile step"
        if start_state is not None:
            seed.bit_generator.state = start_state
        run, record_every, prepared = run_at(dt, False, prepared)
    names = prepared.names + list(EXTRA_SIGNALS)
    provenance = {
        "preset": model.params.name,
        "track": model.track_kind,
        "track_preset": track_preset(model.params, model.track_kind),
        "n_sleepers": model.params.track.n_sleepers if model.track is not None else 0,
        "excitation": excitation.describe() if excitation is not None else None,
        "seed": (excitation.describe().get("seed") if excitation is not None else None),
        "speed_m_per_s": speed,
        "duration_s": duration,
        "integrator": integrator,
        "dt_s": dt,
        "dt_rule": step_rule,
        "record_every": record_every,
        "contact": contact,
        "frame": frame,
        "controller": controller.describe() if controller is not None else "passive",
        "actuator": _describe_actuator(controller, actuator, requested),
        "sensors": to_dict(sensors) if sensors is not None else None,
        "noise_seed": seed if isinstance(seed, int | None) else "generator",
        "plausibility": {
            "max_displacement_m": max_displacement,
            "max_lift_time_s": max_lift_time,
            "max_force_factor": max_force_factor,
        },
        "version": __version__,
    }
    success = run.status == 0
    if success:
        message = "completed"
        implausible = _implausible(run, prepared, dt, record_every, max_lift_time, max_force_factor)
        if implausible:
            success = False
            message = implausible
            if raise_on_failure:
                raise SimulationError(f"simulation {message} ({integrator}, dt = {dt:.3g} s)")
    else:
        t_fail = run.fail_step * dt
        what = model.dof_names[run.fail_dof] if run.fail_dof >= 0 else "the contact iteration"
        message = (
            f"diverged at t = {t_fail:.6g} s: {what} left the +-{max_displacement:g} m bound "
            "or became non-finite"
            if run.status == 1
            else f"the contact iteration did not converge at t = {t_fail:.6g} s"
        )
        if raise_on_failure:
            raise SimulationError(f"simulation {message} ({integrator}, dt = {dt:.3g} s)")
    signals = {name: run.rows[i] for i, name in enumerate(names)}
    return SimulationResult(
        time=run.time,
        signals=signals,
        peak={name: float(run.peaks[i]) for i, name in enumerate(names)},
        rms={name: float(run.rms[i]) for i, name in enumerate(names)},
        contact_loss=run.intervals,
        contact_loss_s=[float(x) for x in run.loss_time],
        success=success,
        message=message,
        provenance=provenance,
    )


def _implausible(run, prepared, dt, record_every, max_lift_time, max_force_factor) -> str | None:
    """Why a completed run is not physically plausible (None if it is), with time and signal.

    A wheel off the rail for longer than ``max_lift_time`` in one interval, or a wheel-rail
    force above ``max_force_factor`` times the static wheel load.
    """
    found = []  # (time, message) of each limit crossed; the earliest is reported
    for w, intervals in enumerate(run.intervals):
        for start, end in intervals:
            if end - start > max_lift_time:
                t = start + max_lift_time
                found.append(
                    (
                        t,
                        f"is implausible: wheel {w + 1} off the rail for more than "
                        f"`max_lift_time` = {max_lift_time:g} s at t = {t:.6g} s "
                        f"(contact{w + 1}.force = 0 from t = {start:.6g} s)",
                    )
                )
                break
    n_lin = prepared.rows.shape[0]
    for w in range(4):
        limit = max_force_factor * float(prepared.p0[w])
        peak = float(run.peaks[n_lin + w])
        if peak > limit:
            above = np.flatnonzero(run.rows[n_lin + w] > limit)
            t = float(run.time[above[0]]) if above.size else float(run.time[-1])
            found.append(
                (
                    t,
                    f"is implausible: contact{w + 1}.force reached {peak:.4g} N, more than "
                    f"`max_force_factor` = {max_force_factor:g} times the static wheel load "
                    f"{prepared.p0[w]:.4g} N, at t = {t:.6g} s",
                )
            )
    return min(found, key=lambda item: item[0])[1] if found else None


FRAMES = ("fixed", "moving", "window")


def _check_moving_measurements(controller: Any) -> None:
    """Refuse a controller that reads the rail under a moving wheel: the controller's
    measurement rows are fixed linear maps of the state, and in a moving frame the rail under
    a wheel is interpolated by the kernel at the wheel's current position (the recorded
    ``contact<w>.rail_z``), which no fixed row gives."""
    rail = [m for m in getattr(controller, "measurements", ()) if m.endswith(".rail_z")]
    if rail:
        raise ParameterError(
            f"controller measurement {rail[0]!r} is not available in a moving `frame`: the "
            "rail under a moving wheel is not a fixed linear signal; use frame='fixed' or "
            "measure the vehicle (car body, bogies, strokes, sensors)"
        )


def _check_moving(model: CoupledModel, contact: str, integrator: str, speed, t_end) -> None:
    if model.track is None:
        raise ParameterError("a moving `frame` needs the elastic track; got the rigid one")
    if contact != "nonlinear" or integrator != "newmark":
        raise ParameterError(
            "a moving `frame` runs the newmark integrator on the nonlinear contact; got "
            f"contact={contact!r}, integrator={integrator!r}"
        )
    track = model.params.track
    front_end = float(np.max(model.contact_positions)) + speed * t_end
    room = track.length - track.end_distance
    if front_end > room:
        raise ParameterError(
            f"the moving vehicle's front wheel reaches x = {front_end:.2f} m, beyond the last "
            f"sleeper at {room:.2f} m: `track.n_sleepers` = {track.n_sleepers} is too short for "
            f"{t_end:g} s at {speed:g} m/s (see rrvctl.simulate.moving_parameters)"
        )


END_DECAY_LENGTHS = 6.0
"""Rail decay lengths ``1 / beta`` (:func:`rrvctl.model.track.decay_length`) kept between every
wheel and each rail end [-]. The static deflection of a Winkler beam under a point load falls to
0.2 % of its peak at ``6 / beta`` (``exp(-6) |cos 6 + sin 6|``), so what the end reflects is
below that; measured on the Manchester benchmark vehicle over a 2 mm dip at 33.3 m/s in the
track window, the contact-force peak is within 0.3 % of a 100-sleeper window at 4.5 decay
lengths and within 0.01 % at 8; at 1.75 (its preset's 40 sleepers) it is 92 % too high."""


def track_sleepers_needed(params: Any, *, frame: str = "fixed") -> int:
    """Fewest sleepers that keep every wheel :data:`END_DECAY_LENGTHS` rail decay lengths from
    both rail ends, on the track of ``params`` with the vehicle where it stands.

    Parameters
    ----------
    params : Parameters
    frame : {"fixed", "moving", "window"}
        ``"window"`` adds one sleeper spacing: the window moves one bay back each spacing
        travelled, so the front wheels come up to ``d`` nearer its end. ``"moving"``: the
        count for the vehicle at its place (:func:`moving_parameters` sizes the whole run).

    Returns
    -------
    int
        ``N >= 2 (a + c - e) / d + 1`` with ``a`` the reach of the outer wheels from the
        track centre (half the length over wheels plus ``|vehicle_offset|``) [m], ``c`` the
        clearance [m], ``e`` the end distance [m] and ``d`` the sleeper spacing [m]; at least
        :func:`rrvctl.parameters.minimum_sleepers`.
    """
    from ..model.track import decay_length
    from ..parameters import minimum_sleepers

    if frame not in FRAMES:
        raise ParameterError(f"`frame` must be one of {', '.join(FRAMES)}; got {frame!r}")
    track = params.track
    d = track.sleeper_spacing
    clear = END_DECAY_LENGTHS * decay_length(track) + (d if frame == "window" else 0.0)
    reach = params.vehicle.length_over_wheels / 2.0 + abs(params.vehicle_offset)
    needed = math.ceil(2.0 * (reach + clear - track.end_distance) / d - 1e-9) + 1
    return max(needed, minimum_sleepers(params.vehicle, d, params.vehicle_offset))


def moving_parameters(params: Any, *, speed: float, duration: float, margin: int = 20) -> Any:
    """Parameters with a track long enough for a moving-vehicle run, the vehicle at its start.

    Parameters
    ----------
    params : Parameters
    speed : float
        [m/s]
    duration : float
        [s]
    margin : int
        Sleepers between the rear wheel and the track's start, and between the front wheel at
        the end of the run and the track's end (20: the end conditions no longer matter, see
        the track tests); raised to keep :data:`END_DECAY_LENGTHS` rail decay lengths.

    Returns
    -------
    Parameters
        ``track.n_sleepers`` for the run's ``V T`` [m] plus the vehicle and the margins, and
        ``vehicle_offset`` that puts the rear wheel ``margin`` sleepers from the first.
    """
    from ..model.track import decay_length
    from ..parameters import replace_path

    speed = _positive("speed", speed, "m/s")
    duration = _positive("duration", duration, "s")
    d = params.track.sleeper_spacing
    clear = END_DECAY_LENGTHS * decay_length(params.track) - params.track.end_distance
    margin = max(int(margin), math.ceil(clear / d - 1e-9))  # the decay lengths to each end
    run = speed * duration + params.vehicle.length_over_wheels
    n = int(np.ceil(run / d)) + 2 * margin + 1
    params = replace_path(params, "track.n_sleepers", n)
    track = params.track
    rear = track.sleeper_positions[margin]  # the rear wheel's start
    centre = track.length / 2.0
    offset = rear + params.vehicle.length_over_wheels / 2.0 - centre
    return replace_path(params, "vehicle_offset", offset)


def simulate_both(
    model: CoupledModel, excitation: Any, **kwargs: Any
) -> dict[str, SimulationResult]:
    """The same run on the linear and on the nonlinear contact: ``{"linear", "nonlinear"}``.

    Keywords as :func:`simulate` (except ``contact``).
    """
    if "contact" in kwargs:
        raise ParameterError("`simulate_both` runs both contact laws; do not pass `contact`")
    return {
        law: simulate(model, excitation, contact=law, **kwargs) for law in ("linear", "nonlinear")
    }
