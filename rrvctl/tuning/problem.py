"""The paper's PID tuning problem: gains of one channel -> cost ``CF = MO + int |e| dt``.

Each evaluation closes the loop on a reduced, sampled linear plant (modal truncation of the
coupled model, :func:`rrvctl.reduction.modal_reduction`, discretised exactly with zero-order
hold at the controller's sample time) and steps it through the paper's irregularity in a
compiled loop: a few milliseconds, against about a second for python-control's
``forced_response`` on the full-order closed loop. The reduction order is chosen so the cost
stays within 1 % of the full-order value (checked by the tests and the benchmark).

The error of channel ``u1`` is ``e1 = -carbody.z``, of ``u2`` ``e2 = -carbody.pitch`` (zero
reference, what the sizes of the paper's gains imply); ``MO`` is the peak ``|e|`` (the paper's
"maximum overshoot" of a regulation error) and the integral is ``int |e| dt`` (IAE) by default,
or the signed ``int e dt`` of the paper's printed Eq. (11).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from ..controllers import PID, PIDGains, PIDSuspension
from ..exceptions import ParameterError
from ..linear import linearize
from ..model.coupled import CoupledModel
from ..reduction import modal_reduction

__all__ = [
    "CHANNELS",
    "INTEGRAL_FORMS",
    "ReducedPlant",
    "TuningProblem",
    "closed_loop_response",
    "reduced_plant",
]

CHANNELS = ("u1", "u2")
INTEGRAL_FORMS = ("absolute", "signed")
PLANT_OUTPUTS = ("carbody.z", "carbody.pitch", "carbody.acc_z", "carbody.acc_pitch")


@dataclass(frozen=True, eq=False)
class ReducedPlant:
    """Sampled reduced plant ``x+ = A x + B_eta eta + B_u u``, ``y = C x + D_eta eta + D_u u``.

    Outputs ``carbody.z``, ``carbody.pitch``, ``carbody.acc_z``, ``carbody.acc_pitch``; ``u`` is
    (front, rear) [N], ``eta`` the four wheel irregularities [m].
    """

    a: NDArray[np.float64]
    b_eta: NDArray[np.float64]
    b_u: NDArray[np.float64]
    c: NDArray[np.float64]
    d_eta: NDArray[np.float64]
    d_u: NDArray[np.float64]
    dt: float
    f_max: float | None


def reduced_plant(model: CoupledModel, *, dt: float, f_max: float | None = 100.0) -> ReducedPlant:
    """Reduce the linearised ``model`` to modes up to ``f_max`` [Hz] and sample it at ``dt`` [s].

    ``f_max=None`` keeps the full order (the reference the reduction is checked against).

    Built with single-threaded BLAS: the eigenvectors of a multithreaded LAPACK differ in the
    last bits with the thread count, which a GA run can amplify into different gains; one
    thread makes results the same on every machine (and is faster at this size).
    """
    with threadpool_limits(1):
        return _reduced_plant(model, dt=dt, f_max=f_max)


def _reduced_plant(model: CoupledModel, *, dt: float, f_max: float | None) -> ReducedPlant:
    sys = linearize(model, outputs=list(PLANT_OUTPUTS))
    red = sys if f_max is None else modal_reduction(sys, f_max=f_max)
    n, m = red.nstates, red.ninputs
    block = np.zeros((n + m, n + m))
    block[:n, :n] = red.A
    block[:n, n:] = red.B
    phi = sla.expm(block * dt)
    ad, bd = phi[:n, :n].copy(), phi[:n, n:]
    if f_max is not None:  # the modal A is block diagonal (2x2): so is expm(A dt)
        band = np.abs(np.subtract.outer(np.arange(n), np.arange(n))) <= 1
        ad[~band] = 0.0
    d = np.asarray(red.D)
    return ReducedPlant(
        a=np.ascontiguousarray(ad),
        b_eta=np.ascontiguousarray(bd[:, :4]),
        b_u=np.ascontiguousarray(bd[:, 4:]),
        c=np.ascontiguousarray(red.C),
        d_eta=np.ascontiguousarray(d[:, :4]),
        d_u=np.ascontiguousarray(d[:, 4:]),
        dt=dt,
        f_max=f_max,
    )


# Re-association lets the compiler vectorise the dot products of each step (otherwise chains
# of dependent adds); without the no-NaN flags, so the divergence test below still works.
@numba.njit(cache=True, nogil=True, fastmath={"reassoc", "contract"})
def _loop(
    a_lo,
    a_di,
    a_up,
    a,
    banded,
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
    lag,
    force_limit,
):
    """Closed loop on measurements y[0:2] (z, pitch); ``eta`` is (n, 4). Outputs (6, n).

    A modal plant has a tridiagonal state matrix (2x2 blocks): then only its three diagonals
    are used (``banded``); otherwise the dense ``a``. No allocation inside the loop.
    """
    n_steps = eta.shape[0]
    n, n_out, n_c = b_eta.shape[0], c.shape[0], ac.shape[0]
    x = np.zeros(n)
    x_new = np.zeros(n)
    xc = np.zeros(n_c)
    xc_new = np.zeros(n_c)
    out = np.zeros((n_out + 2, n_steps))
    y = np.zeros(n_out)
    meas = np.zeros(2)
    force = np.zeros(2)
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
        for j in range(2):  # saturation, then the first-order actuator (as the simulator)
            if force_limit > 0.0:
                command[j] = min(max(command[j], -force_limit), force_limit)
            force[j] = lag * force[j] + (1.0 - lag) * command[j]
        for i in range(n_out):
            out[i, k] = y[i] + d_u[i, 0] * force[0] + d_u[i, 1] * force[1]
        out[n_out, k] = force[0]
        out[n_out + 1, k] = force[1]
        for i in range(n):
            s = b_u[i, 0] * force[0] + b_u[i, 1] * force[1]
            for w in range(4):
                s += b_eta[i, w] * eta[k, w]
            if banded:
                s += a_di[i] * x[i]
                if i > 0:
                    s += a_lo[i] * x[i - 1]
                if i < n - 1:
                    s += a_up[i] * x[i + 1]
            else:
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
) -> tuple[NDArray[np.float64], int]:
    """Outputs of the sampled closed loop for wheel inputs ``eta`` (4, n) at ``plant.dt``.

    Returns the array ``(carbody.z, carbody.pitch, carbody.acc_z, carbody.acc_pitch,
    actuator.front, actuator.rear)`` x n and a status (0 completed, 1 diverged: ``|z|`` beyond
    ``limit`` [m]). ``controller`` is any :class:`rrvctl.simulate.Controller` measuring
    ``carbody.z`` and ``carbody.pitch``; ``discrete`` its ``discretize(plant.dt)`` when the
    caller has it already.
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
        ac, bc, cc, dc = (
            np.ascontiguousarray(np.atleast_2d(m), dtype=float)
            for m in (discrete if discrete is not None else controller.discretize(plant.dt))
        )
        ac = ac.reshape(-1, ac.shape[-1]) if ac.size else np.zeros((0, 0))
        bc = bc.reshape(ac.shape[0], 2)
        cc = cc.reshape(2, ac.shape[0])
    tau = getattr(controller, "actuator_time_constant", None) if controller is not None else None
    lag = float(np.exp(-plant.dt / tau)) if tau else 0.0
    force_limit = getattr(controller, "force_limit", None) if controller is not None else None
    a = plant.a
    n = a.shape[0]
    lower = np.concatenate([[0.0], np.diag(a, -1)])
    upper = np.concatenate([np.diag(a, 1), [0.0]])
    banded = n > 1 and not np.any(np.triu(a, 2)) and not np.any(np.tril(a, -2))
    return _loop(
        lower,
        np.ascontiguousarray(np.diag(a)),
        upper,
        a,
        banded,
        plant.b_eta,
        plant.b_u,
        plant.c,
        plant.d_eta,
        plant.d_u,
        ac,
        bc,
        cc,
        dc,
        np.ascontiguousarray(eta.T),
        limit,
        lag,
        float(force_limit or 0.0),
    )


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
        First-order actuator lag [s] (None: ideal force, the paper's assumption).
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

        States: plant ``x``, controller ``x_c`` and actuator force ``f`` (lag ``L``)::

            f+ = L f + (1 - L) (C_c x_c + D_c C_m x),  x+ = A x + B_u f+,
            x_c+ = A_c x_c + B_c C_m x
        """
        return self._spectral_radius(self.controller(gains).discretize(self.plant.dt))

    def _spectral_radius(self, discrete: tuple) -> float:
        ac, bc, cc, dc = (np.atleast_2d(m) for m in discrete)
        p = self.plant
        c_m = p.c[:2]
        tau = self.actuator_time_constant
        lag = float(np.exp(-p.dt / tau)) if tau else 0.0
        n, n_c = p.a.shape[0], ac.shape[0] if np.size(ac) else 0
        cc = cc.reshape(2, n_c)
        bc = bc.reshape(n_c, 2)
        f_x = (1 - lag) * dc @ c_m
        f_c = (1 - lag) * cc
        a_cl = np.zeros((n + n_c + 2, n + n_c + 2))
        a_cl[:n, :n] = p.a + p.b_u @ f_x
        a_cl[:n, n : n + n_c] = p.b_u @ f_c
        a_cl[:n, n + n_c :] = lag * p.b_u
        if n_c:
            a_cl[n : n + n_c, :n] = bc @ c_m
            a_cl[n : n + n_c, n : n + n_c] = ac.reshape(n_c, n_c)
        a_cl[n + n_c :, :n] = f_x
        a_cl[n + n_c :, n : n + n_c] = f_c
        a_cl[n + n_c :, n + n_c :] = lag * np.eye(2)
        return float(np.max(np.abs(np.linalg.eigvals(a_cl))))

    def cost_of(self, gains: PIDGains) -> float:
        """``CF = MO + int |e| dt`` of the channel's error (``int e dt`` if ``integral="signed"``).

        MO is in m or rad, the integral in m s or rad s.

        An unstable closed loop or a diverging response costs ``penalty``. Unstable means a
        spectral radius above ``1 + 1e-9``: the rail's undamped pinned-pinned modes sit on the
        unit circle to round-off in the full-order plant, whatever the gains.
        """
        controller = self.controller(gains)
        discrete = controller.discretize(self.plant.dt)  # once, for both uses
        if self._spectral_radius(discrete) > 1.0 + 1e-9:
            return self.penalty
        out, status = closed_loop_response(self.plant, controller, self.eta, discrete=discrete)
        if status != 0:
            return self.penalty
        e = -out[0 if self.channel == "u1" else 1]
        integral = np.abs(e) if self.integral == "absolute" else e
        value = float(np.max(np.abs(e)) + np.sum(integral) * self.plant.dt)
        return value if np.isfinite(value) else self.penalty

    def __call__(self, x: NDArray[np.float64]) -> float:
        return self.cost_of(self.gains(x))
