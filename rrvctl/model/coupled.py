"""The vehicle-track coupled model: assembly, static equilibrium and linearisation.

Equations of motion (``z`` upward, ``q`` displacements from the unloaded, undeformed state)::

    M q'' + C q' + K q = f_g + F_a u - B^T P(B q + eta)           (1)

with ``f_g`` the vehicle's weight, ``F_a`` the actuator map (front, rear), ``B`` (4 x n) the map
from ``q`` to ``z_rail(x_i) - z_wheel,i`` at the four contacts (the rail's nodal interpolation)
and ``P`` the Hertz forces of the compressions ``delta = B q + eta - c P``. A wheel inside a
rail element deflects the rail under it by ``c_i P_i`` beyond the nodal interpolation
(:func:`rrvctl.model.track.bubble_compliance`; zero at a node): a compliance in series with
the Hertz spring. The contact force acts upward on the wheel and downward on the rail
(``-B^T P``), which is ``-dU/dq`` of the contact energy ``U = sum int P d delta + c P^2 / 2``.

On a rigid track there are no track DOFs and ``B q = -z_wheel``: the "traditional" 10-DOF
model of the paper, keeping the Hertz spring under each wheel.

The track's own weight is carried before the vehicle arrives and is left out: displacements are
measured from the track's position under its self-weight.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from ..exceptions import ParameterError, RrvctlError
from ..parameters import Parameters
from .contact import compression, contact_force, contact_stiffness, series_compression
from .track import TrackMatrices, track_matrices
from .vehicle import VEHICLE_DOFS, static_wheel_loads, vehicle_matrices

__all__ = ["TRACK_KINDS", "CoupledModel", "StaticEquilibrium", "build_model", "check_dense_size"]

TRACK_KINDS = ("elastic", "rigid")
N_VEHICLE_DOF = len(VEHICLE_DOFS)
WHEELSET_DOFS = np.arange(6, 10)


@dataclass(frozen=True)
class StaticEquilibrium:
    """Static equilibrium under gravity with the nonlinear Hertz contact.

    Attributes
    ----------
    q : ndarray, shape (n_dof,)
        Displacements [m | rad].
    wheel_loads : ndarray, shape (4,)
        Contact forces [N].
    compression : ndarray, shape (4,)
        Hertz compressions [m].
    contact_stiffness : ndarray, shape (4,)
        Linearised Hertz stiffness ``k_H = 1.5 P^(1/3) / G`` [N/m].
    effective_stiffness : ndarray, shape (4,)
        The linearised contact: ``k_H`` in series with the rail's compliance under the wheel,
        ``1 / (1 / k_H + c)`` [N/m] (``k_H`` at a rail node or on a rigid track).
    iterations : int
        Newton iterations taken.
    residual : float
        Largest force imbalance left [N].
    """

    q: NDArray[np.float64]
    wheel_loads: NDArray[np.float64]
    compression: NDArray[np.float64]
    contact_stiffness: NDArray[np.float64]
    effective_stiffness: NDArray[np.float64]
    iterations: int
    residual: float


@dataclass(frozen=True, eq=False)
class CoupledModel:
    """Sparse second-order model of the vehicle on its track, Eq. (1) of the module.

    Build it with :func:`build_model`.

    Attributes
    ----------
    params : Parameters
    track_kind : {"elastic", "rigid"}
    mass, damping, stiffness : scipy.sparse.csr_array, shape (n_dof, n_dof)
        ``M`` [kg | kg m^2], ``C`` [N s/m], ``K`` [N/m] without the contact springs.
    contact_map : scipy.sparse.csr_array, shape (4, n_dof)
        ``B``: ``B @ q`` is rail minus wheel displacement at each contact [m].
    weight : ndarray, shape (n_dof,)
        Gravity force on the vehicle ``f_g`` [N].
    actuator_map : ndarray, shape (n_dof, 2)
        ``F_a``: generalised force of unit front and rear actuator forces.
    stroke_maps : dict of str to ndarray
        ``secondary1.stroke`` ... ``primary4.stroke``: extension [m] ``= g @ q``.
    dof_names : tuple of str
    contact_positions : ndarray, shape (4,)
        Wheel positions along the rail [m] (empty track: along the vehicle).
    hertz_constant : float
        ``G`` [m/N^(2/3)].
    track : TrackMatrices or None
        The track part (None on a rigid track).
    contact_compliance : ndarray, shape (4,)
        ``c``: the rail's deflection under each wheel per unit contact force beyond the nodal
        interpolation of ``B`` [m/N] (:meth:`rrvctl.model.track.TrackMatrices.rail_compliance`;
        zeros on a rigid track).
    """

    params: Parameters
    track_kind: str
    mass: sp.csr_array
    damping: sp.csr_array
    stiffness: sp.csr_array
    contact_map: sp.csr_array
    weight: NDArray[np.float64]
    actuator_map: NDArray[np.float64]
    stroke_maps: dict[str, NDArray[np.float64]]
    dof_names: tuple[str, ...]
    contact_positions: NDArray[np.float64]
    hertz_constant: float
    track: TrackMatrices | None
    contact_compliance: NDArray[np.float64]

    @property
    def n_dof(self) -> int:
        """Number of degrees of freedom (10 on a rigid track)."""
        return len(self.dof_names)

    def dof_index(self, name: str) -> int:
        """Index of a named degree of freedom, e.g. ``"carbody.z"``."""
        try:
            return self.dof_names.index(name)
        except ValueError:
            raise ParameterError(f"unknown degree of freedom {name!r}") from None

    def contact_forces(self, q: NDArray[np.float64], eta: NDArray[np.float64] | float = 0.0):
        """Hertz forces [N] at the contacts for displacements ``q`` and irregularity ``eta``."""
        return contact_force(self.compressions(q, eta), self.hertz_constant)

    def compressions(self, q: NDArray[np.float64], eta: NDArray[np.float64] | float = 0.0):
        """Hertz compressions [m] at the contacts: ``delta = B q + eta - c P(delta)``
        (:func:`rrvctl.model.contact.series_compression`)."""
        approach = self.contact_map @ q + eta
        return series_compression(approach, self.hertz_constant, self.contact_compliance)

    @cached_property
    def equilibrium(self) -> StaticEquilibrium:
        """The static equilibrium under gravity (computed once, see :meth:`solve_static`)."""
        return self.solve_static()

    def solve_static(self, *, tol: float = 1e-9, max_iterations: int = 50) -> StaticEquilibrium:
        """Static equilibrium ``K q + B^T P = f_g`` by Newton's method, ``P`` the Hertz forces
        of ``delta = B q - c P``.

        The start is the exact solution for the statically determinate wheel loads
        ``(M_c/4 + M_b/2 + M_w) g``, so Newton confirms it in one step; the iteration still
        carries the full nonlinear contact, as a check of the assembly.

        Parameters
        ----------
        tol : float
            Convergence on the force residual, relative to the wheel load.
        max_iterations : int

        Raises
        ------
        RrvctlError
            If Newton does not converge.
        """
        g = self.hertz_constant
        b = self.contact_map
        c = self.contact_compliance
        p0 = static_wheel_loads(self.params.vehicle, self.params.gravity)
        approach0 = compression(p0, g) + c * p0
        k0 = _in_series(contact_stiffness(compression(p0, g), g), c)
        # Linear start: P ~ P0 + k0 (B q - approach0), exact at B q = approach0.
        jac = self.stiffness + b.T @ sp.diags_array(k0) @ b
        q = spla.spsolve(sp.csc_array(jac), self.weight - b.T @ (p0 - k0 * approach0))
        scale = float(np.max(p0))
        iteration = 0
        for iteration in range(max_iterations + 1):  # noqa: B007 - reported below
            delta = self.compressions(q)
            force = contact_force(delta, g)
            residual = self.stiffness @ q + b.T @ force - self.weight
            worst = float(np.max(np.abs(residual)))
            if worst <= tol * scale:
                break
            k = _in_series(contact_stiffness(delta, g), c)
            jac = self.stiffness + b.T @ sp.diags_array(k) @ b
            q = q - spla.spsolve(sp.csc_array(jac), residual)
        else:
            raise RrvctlError(
                f"static equilibrium did not converge in {max_iterations} Newton iterations "
                f"(residual {worst:.3g} N)"
            )
        delta = self.compressions(q)
        k_h = contact_stiffness(delta, g)
        return StaticEquilibrium(
            q=q,
            wheel_loads=contact_force(delta, g),
            compression=delta,
            contact_stiffness=k_h,
            effective_stiffness=_in_series(k_h, c),
            iterations=iteration,
            residual=worst,
        )

    @cached_property
    def linear_stiffness(self) -> sp.csr_array:
        """``K + B^T diag(k) B``: the stiffness with the contact linearised at equilibrium,
        ``k`` the :attr:`StaticEquilibrium.effective_stiffness`."""
        k_h = self.equilibrium.effective_stiffness
        b = self.contact_map
        return sp.csr_array(self.stiffness + b.T @ sp.diags_array(k_h) @ b)

    @cached_property
    def irregularity_map(self) -> NDArray[np.float64]:
        """Generalised force of unit irregularities under the linearised contact, (n_dof, 4).

        From ``-B^T (P0 + k (B q + eta))``: the ``eta`` part is ``-B^T diag(k)``, ``k`` the
        :attr:`StaticEquilibrium.effective_stiffness`.
        """
        k_h = self.equilibrium.effective_stiffness
        return -(self.contact_map.T @ sp.diags_array(k_h)).toarray()


def _in_series(k_h: NDArray[np.float64], compliance: NDArray[np.float64]):
    """Stiffness [N/m] of springs ``k_h`` in series with compliances [m/N]: ``1/(1/k + c)``."""
    return k_h / (1.0 + compliance * k_h)


def check_dense_size(n_dof: int, what: str) -> None:
    """Refuse a dense ``(2 n)^2`` computation on a model of ``n_dof`` DOFs whose memory
    estimate exceeds :func:`rrvctl.limits.memory_limit_bytes`, before anything is allocated.

    Raises
    ------
    ParameterError
        Naming ``what``, the size, the memory and the limit.
    """
    from ..limits import dense_bytes, memory_limit_bytes

    need, limit = dense_bytes(n_dof), memory_limit_bytes()
    if need > limit:
        raise ParameterError(
            f"{what} needs a dense (2 n_dof)^2 state matrix; `n_dof` = {n_dof} needs about "
            f"{need / 2**30:.3g} GiB, more than the {limit / 2**30:.3g} GiB limit "
            "(RRVCTL_MEMORY_LIMIT in GiB sets it): use fewer sleepers, or a sparse path (the "
            "modes below `fmax`, frequency responses, simulations)"
        )


def build_model(params: Parameters, *, track: str = "elastic") -> CoupledModel:
    """Assemble the coupled model of ``params``.

    Parameters
    ----------
    params : Parameters
    track : {"elastic", "rigid"}
        ``"elastic"``: the FE track of ``params.track``; ``"rigid"``: the traditional 10-DOF
        vehicle on rigid rails (Hertz springs kept).

    Returns
    -------
    CoupledModel
    """
    if track not in TRACK_KINDS:
        raise ParameterError(f"`track` must be one of {', '.join(TRACK_KINDS)}; got {track!r}")
    vehicle = vehicle_matrices(params.vehicle, params.gravity)
    x_wheels = np.array(params.vehicle.wheel_positions) + params.vehicle_offset
    if track == "rigid":
        n = N_VEHICLE_DOF
        blocks_m, blocks_c, blocks_k = [vehicle.mass], [vehicle.damping], [vehicle.stiffness]
        contact = np.zeros((4, n))
        track_part = None
        names = VEHICLE_DOFS
        positions = x_wheels
        compliance = np.zeros(4)
    else:
        track_part = track_matrices(params.track)
        blocks_m = [vehicle.mass, track_part.mass]
        blocks_c = [vehicle.damping, track_part.damping]
        blocks_k = [vehicle.stiffness, track_part.stiffness]
        n = N_VEHICLE_DOF + track_part.n_dof
        positions = params.track.length / 2.0 + x_wheels
        contact = np.zeros((4, n))
        for i, x in enumerate(positions):
            contact[i, N_VEHICLE_DOF:] = track_part.rail_interpolation(float(x))
        compliance = np.array([track_part.rail_compliance(float(x)) for x in positions])
        names = VEHICLE_DOFS + track_part.dof_names
    contact[np.arange(4), WHEELSET_DOFS] -= 1.0

    def pad(vector: NDArray[np.float64]) -> NDArray[np.float64]:
        out = np.zeros(n if vector.ndim == 1 else (n, vector.shape[1]))
        out[:N_VEHICLE_DOF] = vector
        return out

    return CoupledModel(
        params=params,
        track_kind=track,
        mass=sp.csr_array(sp.block_diag(blocks_m)),
        damping=sp.csr_array(sp.block_diag(blocks_c)),
        stiffness=sp.csr_array(sp.block_diag(blocks_k)),
        contact_map=sp.csr_array(contact),
        weight=pad(vehicle.weight),
        actuator_map=pad(vehicle.actuators),
        stroke_maps={name: pad(g) for name, g in vehicle.strokes.items()},
        dof_names=tuple(names),
        contact_positions=np.asarray(positions, dtype=float),
        hertz_constant=params.hertz_constant,
        track=track_part,
        contact_compliance=compliance,
    )
