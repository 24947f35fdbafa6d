"""The paper's PID tuning problem: gains of one channel -> cost ``CF = MO + int |e| dt``.

Each evaluation closes the loop on a reduced, sampled linear plant (modal truncation of the
coupled model, :func:`rrvctl.reduction.modal_reduction`, in series with the actuator servo and
its computation delay, sampled together exactly with zero-order hold at the controller's sample
time: :func:`rrvctl.digital.sampled_plant`) and steps it through the paper's irregularity in a
compiled loop: a few milliseconds, against about a second for python-control's
``forced_response`` on the full-order closed loop. The reduction order is chosen so the cost
stays within 1 % of the full-order value (checked by the tests and the benchmark).

The error of channel ``u1`` is ``e1 = -carbody.z``, of ``u2`` ``e2 = -carbody.pitch`` (zero
reference, what the sizes of the paper's gains imply); ``MO`` is the peak ``|e|`` (the paper's
"maximum overshoot" of a regulation error) and the integral is ``int |e| dt`` (IAE) by default,
or the signed ``int e dt`` of the paper's printed Eq. (11).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numba
import numpy as np
from numpy.typing import NDArray

from .._jit import jit_cache
from ..actuator import IDEAL_ACTUATOR
from ..controllers import PID, PIDGains, PIDSuspension
from ..digital import sampled_plant
from ..exceptions import ParameterError
from ..linear import MIXING
from ..model.coupled import CoupledModel
from ..parameters import ActuatorParameters
from ..sensors import SensorSet
from ..stability import UNSTABLE_RADIUS

__all__ = [
    "CHANNELS",
    "INTEGRAL_FORMS",
    "ReducedPlant",
    "TuningProblem",
    "closed_loop_response",
    "lag_actuator",
    "reduced_plant",
]

CHANNELS = ("u1", "u2")
INTEGRAL_FORMS = ("absolute", "signed")
PLANT_OUTPUTS = (
    "carbody.z",
    "carbody.pitch",
    "carbody.acc_z",
    "carbody.acc_pitch",
    "actuator.front",
    "actuator.rear",
)


@dataclass(frozen=True, eq=False)
class ReducedPlant:
    """Sampled reduced plant ``x+ = A x + B_eta eta + B_u u``, ``y = C x + D_eta eta + D_u u``.

    The exact sampled plant of :func:`rrvctl.digital.sampled_plant` (vehicle-track modes,
    actuator servo states, delayed commands) with the rows the paper's loop uses. Outputs
    ``carbody.z``, ``carbody.pitch``, ``carbody.acc_z``, ``carbody.acc_pitch``,
    ``actuator.front``, ``actuator.rear`` (the forces); ``u`` is the (front, rear) command
    [N], ``eta`` the four wheel irregularities [m]. The first ``n_modal`` states are the modes
    (``A`` tridiagonal there: 2x2 blocks); the others (actuator, delay) couple through dense
    columns.
    """

    a: NDArray[np.float64]
    b_eta: NDArray[np.float64]
    b_u: NDArray[np.float64]
    c: NDArray[np.float64]
    d_eta: NDArray[np.float64]
    d_u: NDArray[np.float64]
    dt: float
    f_max: float | None
    actuator: ActuatorParameters = IDEAL_ACTUATOR
    n_modal: int = 0


def lag_actuator(time_constant: float | None, dt: float) -> ActuatorParameters:
    """The actuator of the paper's formulation: ideal (``None``) or a first-order lag.

    ``time_constant`` [s] is the lag ``tau`` of ``1 / (tau s + 1)``; no computation delay (the
    paper's loop), sample time ``dt`` [s].
    """
    if time_constant is None:
        return replace(IDEAL_ACTUATOR, sample_time=dt)
    return ActuatorParameters(
        order=1,
        bandwidth_hz=1.0 / (2.0 * np.pi * time_constant),
        computation_delay_samples=0,
        sample_time=dt,
    )


def reduced_plant(
    model: CoupledModel,
    *,
    dt: float,
    f_max: float | None = 100.0,
    actuator: ActuatorParameters | None = None,
) -> ReducedPlant:
    """Reduce the linearised ``model`` to modes up to ``f_max`` [Hz] and sample it at ``dt`` [s].

    ``f_max=None`` keeps the full order (the reference the reduction is checked against).
    ``actuator`` (default :data:`rrvctl.actuator.IDEAL_ACTUATOR`, the paper's ideal force
    without computation delay) is sampled together with the plant.

    Built with single-threaded BLAS: the eigenvectors of a multithreaded LAPACK differ in the
    last bits with the thread count, which a GA run can amplify into different gains; one
    thread makes results the same on every machine (and is faster at this size).
    """
    actuator = IDEAL_ACTUATOR if actuator is None else actuator
    # the paper's PID reads the true car-body displacement: no sensors, no anti-aliasing filter
    sensors = SensorSet(antialias_hz=None)
    sampled = sampled_plant(model, actuator=actuator, sensors=sensors, dt=dt, f_max=f_max)
    rows = [sampled.output_index(name) for name in PLANT_OUTPUTS]
    com = sampled.input_slice("command")
    to_u = np.linalg.inv(MIXING)  # (u1, u2) = MIXING^-1 (front, rear)
    a = sampled.a.copy()
    n_p = sampled.n_plant
    if f_max is not None:  # the modal A is block diagonal (2x2): so is expm(A dt)
        band = np.abs(np.subtract.outer(np.arange(n_p), np.arange(n_p))) <= 1
        a[:n_p, :n_p][~band] = 0.0
    return ReducedPlant(
        a=np.ascontiguousarray(a),
        b_eta=np.ascontiguousarray(sampled.b[:, :4]),
        b_u=np.ascontiguousarray(sampled.b[:, com] @ to_u),
        c=np.ascontiguousarray(sampled.c[rows]),
        d_eta=np.ascontiguousarray(sampled.d[rows, :4]),
        d_u=np.ascontiguousarray(sampled.d[rows][:, com] @ to_u),
        dt=dt,
        f_max=f_max,
        actuator=actuator,
        n_modal=n_p if f_max is not None else 0,
    )


# Re-association lets the compiler vectorise the dot products of each step (otherwise chains
# of dependent adds); without the no-NaN flags, so the divergence test below still works.
@numba.njit(cache=jit_cache(__file__), nogil=True, fastmath={"reassoc", "contract"})
def _loop(
    a_lo,
    a_di,
    a_up,
    a,
    n_band,
    a_ext,
    b_eta,
    b_u,
    c,
    d_eta,
    d_u,
    ac,
    bc,
    cc,
    dc,
    eta,
    limit,
    force_limit,
):
    """Closed loop on measurements y[0:2] (z, pitch); ``eta`` is (n, 4). Outputs (6, n).

    The first ``n_band`` states (the modes) have a tridiagonal state matrix (2x2 blocks):
    only its three diagonals are used there, and the columns of the other states (actuator,
    delayed commands) come from ``a_ext``; with ``n_band = 0`` the dense ``a``. The command
    is saturated, then drives the exactly sampled plant (servo and delay are plant states).
    No allocation inside the loop.
    """
    n_steps = eta.shape[0]
    n, n_out, n_c = b_eta.shape[0], c.shape[0], ac.shape[0]
    b_u_t = np.ascontiguousarray(b_u.T)  # inputs by row: each input's column read in order
    b_eta_t = np.ascontiguousarray(b_eta.T)
    n_e = n - n_band
    x_pad = np.zeros(n + 2)  # x with a zero either side: the band's end terms need no branch
    x = x_pad[1 : n + 1]
    x_new = np.zeros(n)
    xc = np.zeros(n_c)
    xc_new = np.zeros(n_c)
    out = np.zeros((n_out, n_steps))
    y = np.zeros(n_out)
    meas = np.zeros(2)
    command = np.zeros(2)
    for k in range(n_steps):
        for i in range(n_out):
            s = 0.0
            for j in range(n):
                s += c[i, j] * x[j]
            for w in range(4):
                s += d_eta[i, w] * eta[k, w]
            y[i] = s
        meas[0] = y[0]
        meas[1] = y[1]
        for j in range(2):
            s = dc[j, 0] * meas[0] + dc[j, 1] * meas[1]
            for i in range(n_c):
                s += cc[j, i] * xc[i]
            command[j] = s
        for i in range(n_c):
            s = bc[i, 0] * meas[0] + bc[i, 1] * meas[1]
            for j in range(n_c):
                s += ac[i, j] * xc[j]
            xc_new[i] = s
        for i in range(n_c):
            xc[i] = xc_new[i]
        if force_limit > 0.0:
            for j in range(2):
                command[j] = min(max(command[j], -force_limit), force_limit)
        for i in range(n_out):
            out[i, k] = y[i] + d_u[i, 0] * command[0] + d_u[i, 1] * command[1]
        u0, u1 = command[0], command[1]
        e0, e1, e2, e3 = eta[k, 0], eta[k, 1], eta[k, 2], eta[k, 3]
        for i in range(n):
            s = b_u_t[0, i] * u0 + b_u_t[1, i] * u1
            s += b_eta_t[0, i] * e0
            s += b_eta_t[1, i] * e1
            s += b_eta_t[2, i] * e2
            s += b_eta_t[3, i] * e3
            x_new[i] = s
        if n_band > 0:
            for i in range(n_band):  # a_lo[0] = a_up[n_band - 1] = 0
                x_new[i] += a_di[i] * x_pad[i + 1]
                x_new[i] += a_lo[i] * x_pad[i]
                x_new[i] += a_up[i] * x_pad[i + 2]
            if n_e > 0:
                for i in range(n):
                    s = x_new[i]
                    for j in range(n_e):
                        s += a_ext[i, j] * x[n_band + j]
                    x_new[i] = s
        else:
            for i in range(n):
                s = x_new[i]
                for j in range(n):
                    s += a[i, j] * x[j]
                x_new[i] = s
        for i in range(n):
            x[i] = x_new[i]
        if not np.isfinite(x[0]) or abs(y[0]) > limit:
            return out, 1
    return out, 0


def closed_loop_response(
    plant: ReducedPlant,
    controller: Any,
    eta: NDArray[np.float64],
    *,
    limit: float = 1.0,
    discrete: tuple | None = None,
    measured_only: bool = False,
) -> tuple[NDArray[np.float64], int]:
    """Outputs of the sampled closed loop for wheel inputs ``eta`` (4, n) at ``plant.dt``.

    Returns the array ``(carbody.z, carbody.pitch, carbody.acc_z, carbody.acc_pitch,
    actuator.front, actuator.rear)`` x n and a status (0 completed, 1 diverged: ``|z|`` beyond
    ``limit`` [m]). ``controller`` is any :class:`rrvctl.simulate.Controller` measuring
    ``carbody.z`` and ``carbody.pitch``; ``discrete`` its ``discretize(plant.dt)`` when the
    caller has it already. The actuator is the plant's (``plant.actuator``); the command is
    saturated at the controller's ``force_limit``. ``measured_only``: the two measured rows
    alone, ``(2, n)`` (the GA's cost needs no more; the same values, four output rows fewer).
    """
    if controller is None:
        ac, bc = np.zeros((0, 0)), np.zeros((0, 2))
        cc, dc = np.zeros((2, 0)), np.zeros((2, 2))
    else:
        if tuple(controller.measurements) != ("carbody.z", "carbody.pitch"):
            raise ParameterError(
                "the reduced closed loop measures ('carbody.z', 'carbody.pitch'); the controller "
                f"measures {controller.measurements}"
            )
        ac, bc, cc, dc = _controller_matrices(
            discrete if discrete is not None else controller.discretize(plant.dt)
        )
    force_limit = getattr(controller, "force_limit", None) if controller is not None else None
    a = plant.a
    n = a.shape[0]
    n_band = plant.n_modal
    rows = 2 if measured_only else plant.c.shape[0]
    lower = np.concatenate([[0.0], np.diag(a, -1)])
    upper = np.concatenate([np.diag(a, 1), [0.0]])
    if n_band:
        upper[n_band - 1] = 0.0  # the band's last row: its next column is a_ext's
    return _loop(
        lower,
        np.ascontiguousarray(np.diag(a)),
        upper,
        a,
        n_band,
        np.ascontiguousarray(a[:, n_band:]) if n_band else np.zeros((n, 0)),
        plant.b_eta,
        plant.b_u,
        plant.c[:rows],
        plant.d_eta[:rows],
        plant.d_u[:rows],
        ac,
        bc,
        cc,
        dc,
        np.ascontiguousarray(eta.T),
        limit,
        float(force_limit or 0.0),
    )


def _controller_matrices(discrete: tuple) -> tuple[NDArray, NDArray, NDArray, NDArray]:
    ac, bc, cc, dc = (np.ascontiguousarray(np.atleast_2d(m), dtype=float) for m in discrete)
    ac = ac.reshape(-1, ac.shape[-1]) if ac.size else np.zeros((0, 0))
    n_c = ac.shape[0]
    return ac, bc.reshape(n_c, 2), cc.reshape(2, n_c), dc.reshape(2, 2)


@dataclass(frozen=True, eq=False)
class TuningProblem:
    """Cost of one channel's PID gains; a picklable callable for the GA.

    Parameters
    ----------
    plant : ReducedPlant
    eta : ndarray, shape (4, n)
        Wheel irregularities at the mid-points of the samples [m] (the zero-order hold of a
        smooth input is then second-order accurate).
    channel : {"u1", "u2"}
    fixed : PIDGains or None
        Gains of the other channel, held during the search (None: that channel passive).
    log_space : bool
        The GA searches ``log10`` of the gains (default) or the gains themselves.
    integral : {"absolute", "signed"}
        ``int |e| dt`` (IAE) or the printed ``int e dt``.
    derivative_time_constant : float
        PID derivative filter [s].
    actuator_time_constant : float, optional
        First-order actuator lag [s] (None: ideal force, the paper's assumption). The lag is
        part of the sampled plant (``reduced_plant(..., actuator=lag_actuator(tau, dt))``);
        this field must agree with it and goes to the controller for the simulator.
    force_limit : float, optional
        Actuator saturation [N].
    penalty : float
        Cost of an unstable or diverging closed loop.
    """

    plant: ReducedPlant
    eta: NDArray[np.float64]
    channel: str = "u1"
    fixed: PIDGains | None = None
    log_space: bool = True
    integral: str = "absolute"
    derivative_time_constant: float = 1e-3
    actuator_time_constant: float | None = None
    force_limit: float | None = None
    penalty: float = 1e10

    def __post_init__(self) -> None:
        if self.channel not in CHANNELS:
            raise ParameterError(f"`channel` must be one of u1, u2; got {self.channel!r}")
        if self.integral not in INTEGRAL_FORMS:
            raise ParameterError(
                f"`integral` must be one of absolute, signed; got {self.integral!r}"
            )
        act, tau = self.plant.actuator, self.actuator_time_constant
        if tau is not None and not (
            act.order == 1 and np.isclose(act.time_constant, tau, rtol=1e-9)
        ):
            raise ParameterError(
                f"`actuator_time_constant` = {tau:g} s but the plant's actuator is "
                f"order {act.order}, {act.bandwidth_hz:g} Hz; build the plant with "
                "reduced_plant(..., actuator=lag_actuator(tau, dt))"
            )

    def gains(self, x: NDArray[np.float64]) -> PIDGains:
        """PID gains of a search point (``10**x`` in log space)."""
        values = np.power(10.0, x) if self.log_space else np.asarray(x, dtype=float)
        return PIDGains(*(float(v) for v in values))

    def controller(self, gains: PIDGains) -> PIDSuspension:
        """Both channels: ``gains`` on this one, ``fixed`` (or nothing) on the other."""
        tau = self.derivative_time_constant
        other = PID(self.fixed or PIDGains(0.0, 0.0, 0.0), derivative_time_constant=tau)
        this = PID(gains, derivative_time_constant=tau)
        bounce, pitch = (this, other) if self.channel == "u1" else (other, this)
        return PIDSuspension(
            bounce=bounce,
            pitch=pitch,
            sample_time=self.plant.dt,
            actuator_time_constant=self.actuator_time_constant,
            force_limit=self.force_limit,
        )

    def response(self, gains: PIDGains) -> tuple[NDArray[np.float64], int]:
        """Closed-loop outputs for these gains (see :func:`closed_loop_response`)."""
        return closed_loop_response(self.plant, self.controller(gains), self.eta)

    def spectral_radius(self, gains: PIDGains) -> float:
        """Largest ``|eigenvalue|`` of the sampled closed loop (stable below 1).

        States: the sampled plant ``x`` (modes, actuator, delayed commands) and the controller
        ``x_c``, with the measurements ``m = C_m x`` (no feedthrough from the command)::

            x+ = (A + B_u D_c C_m) x + B_u C_c x_c,   x_c+ = A_c x_c + B_c C_m x
        """
        return self._spectral_radius(self.controller(gains).discretize(self.plant.dt))

    def _spectral_radius(self, discrete: tuple) -> float:
        ac, bc, cc, dc = _controller_matrices(discrete)
        p = self.plant
        c_m = p.c[:2]
        n, n_c = p.a.shape[0], ac.shape[0]
        a_cl = np.empty((n + n_c, n + n_c))
        a_cl[:n, :n] = p.a + p.b_u @ dc @ c_m
        a_cl[:n, n:] = p.b_u @ cc
        a_cl[n:, :n] = bc @ c_m
        a_cl[n:, n:] = ac
        return float(np.max(np.abs(np.linalg.eigvals(a_cl))))

    def cost_of(self, gains: PIDGains) -> float:
        """``CF = MO + int |e| dt`` of the channel's error (``int e dt`` if ``integral="signed"``).

        MO is in m or rad, the integral in m s or rad s.

        An unstable closed loop or a diverging response costs ``penalty``. Unstable means a
        spectral radius above :data:`rrvctl.stability.UNSTABLE_RADIUS` (the classifier's rule):
        the rail's undamped pinned-pinned modes sit on the unit circle to round-off in the
        full-order plant, whatever the gains.
        """
        controller = self.controller(gains)
        discrete = controller.discretize(self.plant.dt)  # once, for both uses
        if self._spectral_radius(discrete) > UNSTABLE_RADIUS:
            return self.penalty
        out, status = closed_loop_response(
            self.plant, controller, self.eta, discrete=discrete, measured_only=True
        )
        if status != 0:
            return self.penalty
        e = -out[0 if self.channel == "u1" else 1]
        integral = np.abs(e) if self.integral == "absolute" else e
        value = float(np.max(np.abs(e)) + np.sum(integral) * self.plant.dt)
        return value if np.isfinite(value) else self.penalty

    def __call__(self, x: NDArray[np.float64]) -> float:
        return self.cost_of(self.gains(x))
