"""Finite-element model of one rail on discrete supports (Zhai's five-parameter ballasted track).

Layers, top down: the rail, Euler-Bernoulli (Hermite cubic elements) or Timoshenko (the
interdependent-interpolation element), with consistent mass; a rail
pad (spring-damper) at each sleeper; the half sleeper (mass); the ballast spring-damper; the
ballast mass, coupled to its neighbours by a shear spring-damper (optional); the subgrade
spring-damper to ground. A two-layer track (no ballast mass) stops at the ballast spring, which
then carries the sleeper to the ground. Sleeper ``k`` (1..N) lies at ``x = e + (k - 1) d``
with ``e`` the end distance; the rail spans ``(N - 1) d + 2 e``, its ends pinned (``w = 0``),
clamped (also ``w' = 0``) or free. The bays have ``elements_per_span`` elements of length
``h = d / elements_per_span``; each end segment the fewest equal elements no longer than ``h``.

Track degrees of freedom, after the vehicle's: the free rail nodal values
``rail.w[j]`` [m] (upward) and ``rail.rot[j]`` [rad] (the cross-section rotation; ``dw/dx``
for the Euler-Bernoulli rail), then ``sleeper.z[k]`` and
(on the ballasted track) ``ballast.z[k]`` [m], k = 1..N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..exceptions import ParameterError
from ..parameters import Track

__all__ = [
    "TrackMatrices",
    "beam_element",
    "bubble_compliance",
    "decay_length",
    "foundation_stiffness",
    "hermite_shape",
    "rail_mesh",
    "shear_parameter",
    "timoshenko_rotation_shape",
    "timoshenko_shape",
    "track_matrices",
]


def foundation_stiffness(track: Track) -> float:
    """Static stiffness of the rail's support smeared along the track, ``k`` [N/m^2].

    The pad, the ballast and (with a ballast mass) the subgrade of one support in series,
    per sleeper spacing: ``k = (1/k_p + 1/k_b + 1/k_f)^-1 / d``; the ballast shear coupling,
    which only spreads the load between neighbouring supports, is left out.
    """
    springs = [track.pad.stiffness, track.ballast.stiffness]
    if track.subgrade is not None:
        springs.append(track.subgrade.stiffness)
    return 1.0 / sum(1.0 / k for k in springs) / track.sleeper_spacing


def decay_length(track: Track) -> float:
    """Decay length ``1 / beta`` [m] of the rail on its support as a Winkler beam.

    ``beta = (k / 4 E I)^(1/4)`` with ``k`` the :func:`foundation_stiffness` and ``E I`` the
    rail's bending stiffness: the static deflection under a point load falls as
    ``exp(-beta x) (cos beta x + sin beta x)`` (Hetenyi, *Beams on Elastic Foundation*, 1946,
    ch. 2; Esveld, *Modern Railway Track*, 2001, sec. 6.3), to 4 % of its peak at ``pi / beta``.
    """
    bending = track.rail.youngs_modulus * track.rail.second_moment
    return (4.0 * bending / foundation_stiffness(track)) ** 0.25


def shear_parameter(bending_stiffness: float, shear_stiffness: float, length: float) -> float:
    """``phi = 12 EI / (kappa G A h^2)`` [-] of an element of length ``h`` [m]; 0 without
    shear deformation (``shear_stiffness`` infinite)."""
    if not math.isfinite(shear_stiffness):
        return 0.0
    return 12.0 * bending_stiffness / (shear_stiffness * length * length)


def beam_element(
    bending_stiffness: float,
    mass_per_length: float,
    length: float,
    *,
    shear_stiffness: float = math.inf,
    rotary_inertia: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stiffness and consistent mass of a two-node beam element, nodal order
    ``(w_i, theta_i, w_j, theta_j)``.

    Parameters
    ----------
    bending_stiffness : float
        EI [N m^2].
    mass_per_length : float
        rho A [kg/m].
    length : float
        h [m].
    shear_stiffness : float
        kappa G A [N]; infinite (default): the Euler-Bernoulli element, ``theta = w'``.
    rotary_inertia : float
        rho I [kg m] (0: none, the Euler-Bernoulli rail).

    Notes
    -----
    Euler-Bernoulli: the Hermite cubic element, Przemieniecki, *Theory of Matrix Structural
    Analysis* (1968), Eqs. (5.116) and (11.20). Timoshenko: the interdependent interpolation
    element (IIE) of Friedman & Kosmatka, *Computers & Structures* 47 (1993) 473-481, whose
    cubic ``w`` and quadratic ``theta`` (:func:`timoshenko_shape`) solve the static
    homogeneous Timoshenko equations exactly: the stiffness is exact, free of shear locking
    at any element length, and tends to the Hermite one as ``kappa G A`` grows. Its
    consistent mass ``int rho A N_w^T N_w + rho I N_theta^T N_theta dx`` is integrated
    here by 5-point Gauss quadrature (exact for these degree-6 integrands).
    """
    h = length
    phi = shear_parameter(bending_stiffness, shear_stiffness, h)
    if phi == 0.0 and rotary_inertia == 0.0:
        k = (bending_stiffness / h**3) * np.array(
            [
                [12.0, 6 * h, -12.0, 6 * h],
                [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                [-12.0, -6 * h, 12.0, -6 * h],
                [6 * h, 2 * h * h, -6 * h, 4 * h * h],
            ]
        )
        m = (mass_per_length * h / 420.0) * np.array(
            [
                [156.0, 22 * h, 54.0, -13 * h],
                [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                [54.0, 13 * h, 156.0, -22 * h],
                [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
            ]
        )
        return k, m
    # Friedman & Kosmatka (1993), Eq. (22): the exact Timoshenko stiffness
    k = (bending_stiffness / ((1.0 + phi) * h**3)) * np.array(
        [
            [12.0, 6 * h, -12.0, 6 * h],
            [6 * h, (4 + phi) * h * h, -6 * h, (2 - phi) * h * h],
            [-12.0, -6 * h, 12.0, -6 * h],
            [6 * h, (2 - phi) * h * h, -6 * h, (4 + phi) * h * h],
        ]
    )
    points, weights = np.polynomial.legendre.leggauss(5)
    m = np.zeros((4, 4))
    for point, weight in zip(points, weights, strict=True):
        xi = 0.5 * (point + 1.0)
        n_w = timoshenko_shape(xi, h, phi)
        n_theta = timoshenko_rotation_shape(xi, h, phi)
        m += (0.5 * h * weight) * (
            mass_per_length * np.outer(n_w, n_w) + rotary_inertia * np.outer(n_theta, n_theta)
        )
    return k, 0.5 * (m + m.T)


def hermite_shape(xi: float, length: float) -> NDArray[np.float64]:
    """Hermite cubic shape functions at local coordinate ``xi`` in [0, 1] of an element."""
    h = length
    return np.array(
        [
            1 - 3 * xi**2 + 2 * xi**3,
            h * (xi - 2 * xi**2 + xi**3),
            3 * xi**2 - 2 * xi**3,
            h * (-(xi**2) + xi**3),
        ]
    )


def timoshenko_shape(xi: float, length: float, phi: float) -> NDArray[np.float64]:
    """Deflection shape functions ``N_w`` of the IIE Timoshenko element at ``xi`` in [0, 1].

    Friedman & Kosmatka (1993), Eq. (15), with ``phi`` of :func:`shear_parameter`; at
    ``phi = 0`` they are the Hermite cubics of :func:`hermite_shape`.
    """
    h, c = length, 1.0 / (1.0 + phi)
    return np.array(
        [
            c * (2 * xi**3 - 3 * xi**2 - phi * xi + 1 + phi),
            c * h * (xi**3 - (2 + phi / 2) * xi**2 + (1 + phi / 2) * xi),
            -c * (2 * xi**3 - 3 * xi**2 - phi * xi),
            c * h * (xi**3 - (1 - phi / 2) * xi**2 - (phi / 2) * xi),
        ]
    )


def timoshenko_rotation_shape(xi: float, length: float, phi: float) -> NDArray[np.float64]:
    """Rotation shape functions ``N_theta`` of the IIE Timoshenko element at ``xi`` in [0, 1]
    (Friedman & Kosmatka 1993, Eq. (16)); at ``phi = 0`` the derivatives of the Hermite
    cubics."""
    h, c = length, 1.0 / (1.0 + phi)
    return np.array(
        [
            c * 6.0 / h * (xi**2 - xi),
            c * (3 * xi**2 - (4 + phi) * xi + 1 + phi),
            -c * 6.0 / h * (xi**2 - xi),
            c * (3 * xi**2 - (2 - phi) * xi),
        ]
    )


def bubble_compliance(xi: float, length: float, bending_stiffness: float, phi: float) -> float:
    """Deflection per unit load [m/N] under a point load at ``xi`` in [0, 1] of an element
    clamped at both ends: what the rail adds to its nodal interpolation under a load inside
    an element.

    Parameters
    ----------
    xi : float
        Local position of the load, ``a / h`` [-].
    length : float
        Element length ``h`` [m].
    bending_stiffness : float
        EI [N m^2].
    phi : float
        Shear parameter ``12 EI / (kappa G A h^2)`` [-] (:func:`shear_parameter`; 0: the
        Euler-Bernoulli element).

    Returns
    -------
    float
        ``g = h^3 xi eta (4 xi^2 eta^2 + phi (1 + phi + xi eta)) / (12 EI (1 + phi))``,
        ``eta = 1 - xi`` [m/N]; zero at the nodes.

    Notes
    -----
    The rail between two nodes carries no foundation, so its deflection under a load ``F`` at
    ``a = xi h`` is the deflection of the element's end displacements, which the element's
    shape functions give exactly (:func:`timoshenko_shape`, :func:`hermite_shape`: the
    homogeneous static solutions), plus the deflection of the element clamped at both ends
    under ``F``: ``g F``. With the clamped ends' reaction and moment from ``theta(h) = 0`` and
    ``w(h) = 0`` of ``EI theta' = M`` and ``w' = theta - V / (kappa G A)`` (Timoshenko beam
    theory), ``g`` is the bending part ``a^3 b^3 / (3 EI h^3)`` of the fixed-fixed
    Euler-Bernoulli beam (``phi = 0``; Young & Budynas, *Roark's Formulas for Stress and
    Strain*, 7th ed., 2002, table 8.1) with the shear part and the shear-bending coupling; it
    tends to ``a b / (kappa G A h)`` of a shear beam as ``EI`` grows. The
    Hertz spring sees ``g`` in series.
    """
    p = xi * (1.0 - xi)  # xi eta
    scale = length**3 / (12.0 * bending_stiffness * (1.0 + phi))
    return scale * p * (4.0 * p * p + phi * (1.0 + phi + p))


@dataclass(frozen=True)
class TrackMatrices:
    """Sparse matrices of the track alone and the maps to its physical points.

    Attributes
    ----------
    mass, damping, stiffness : scipy.sparse.csr_array, shape (n, n)
    dof_names : tuple of str
    node_x : ndarray
        Positions of all rail nodes, constrained ones included [m], increasing.
    node_dofs : ndarray of int, shape (n_nodes, 2)
        DOF index of each node's ``w`` and ``w'``; -1 where constrained.
    element_length : float
        Length of the elements in the sleeper bays [m] (the end segments may differ).
    sleeper_dofs, ballast_dofs : ndarray of int
        DOF index of each sleeper's and each ballast block's displacement, in sleeper order
        (``ballast_dofs`` empty on a two-layer track).
    sleeper_nodes : ndarray of int
        Rail node above each sleeper.
    bending_stiffness, shear_stiffness : float
        EI [N m^2] and kappa G A [N] of the rail (infinite: Euler-Bernoulli), for the shape
        functions of :meth:`rail_interpolation`.
    """

    mass: sp.csr_array
    damping: sp.csr_array
    stiffness: sp.csr_array
    dof_names: tuple[str, ...]
    node_x: NDArray[np.float64]
    node_dofs: NDArray[np.int64]
    element_length: float
    sleeper_dofs: NDArray[np.int64]
    ballast_dofs: NDArray[np.int64]
    sleeper_nodes: NDArray[np.int64]
    bending_stiffness: float = 0.0
    shear_stiffness: float = math.inf

    @property
    def n_dof(self) -> int:
        """Number of track degrees of freedom."""
        return len(self.dof_names)

    def _element_at(self, x: float) -> tuple[int, float, float, float]:
        """The element holding rail position ``x`` [m]: its index, length ``h`` [m], the local
        coordinate ``xi`` and the shear parameter ``phi``."""
        length = self.node_x[-1]
        if not 0.0 < x < length:
            raise ParameterError(f"rail position must lie in (0, {length:g}) [m]; got {x:g}")
        element = int(np.searchsorted(self.node_x, x, side="right")) - 1
        element = min(max(element, 0), len(self.node_x) - 2)
        h = float(self.node_x[element + 1] - self.node_x[element])
        xi = (x - self.node_x[element]) / h
        return element, h, xi, shear_parameter(self.bending_stiffness, self.shear_stiffness, h)

    def rail_interpolation(self, x: float) -> NDArray[np.float64]:
        """Row vector ``b`` with ``b @ q_track`` = rail displacement at position ``x`` [m].

        Uses the deflection shape functions of the element holding ``x`` (the Hermite cubics;
        the IIE ones of :func:`timoshenko_shape` for a Timoshenko rail), so a contact point
        need not be a node and the interpolation is the element's own: the contact force
        does the same virtual work as in the element matrices. A load at ``x`` deflects the
        rail there by :meth:`rail_compliance` more.
        """
        element, h, xi, phi = self._element_at(x)
        shape = hermite_shape(xi, h) if phi == 0.0 else timoshenko_shape(xi, h, phi)
        row = np.zeros(self.n_dof)
        local = self.node_dofs[element : element + 2].ravel()
        for dof, value in zip(local, shape, strict=True):
            if dof >= 0:
                row[dof] += value
        return row

    def rail_compliance(self, x: float) -> float:
        """Deflection [m/N] of the rail at ``x`` [m] under a unit load there, beyond the
        nodal interpolation of :meth:`rail_interpolation`: the :func:`bubble_compliance` of
        the element holding ``x`` (zero at a node, and within round-off of one: ``1e-9 h``)."""
        _, h, xi, phi = self._element_at(x)
        if min(xi, 1.0 - xi) < 1e-9:
            return 0.0
        return bubble_compliance(xi, h, self.bending_stiffness, phi)


def rail_mesh(track: Track) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Node positions [m] of the rail mesh and the node above each sleeper.

    See the module docstring: ``elements_per_span`` elements per bay, each end segment the
    fewest equal elements no longer than the bay elements.
    """
    d, per_span = track.sleeper_spacing, track.elements_per_span
    h = d / per_span
    e = float(track.end_distance)
    n_end = int(np.ceil(e / h - 1e-9)) if e > 0.0 else 0
    bays = e + np.arange((track.n_sleepers - 1) * per_span + 1) * h
    left = np.linspace(0.0, e, n_end + 1)[:-1]
    right = bays[-1] + np.linspace(0.0, e, n_end + 1)[1:]
    node_x = np.concatenate([left, bays, right])
    sleeper_nodes = n_end + per_span * np.arange(track.n_sleepers, dtype=np.int64)
    return node_x, sleeper_nodes


def track_matrices(track: Track) -> TrackMatrices:
    """Assemble the track of ``track`` parameters (see the module docstring for the layout)."""
    n_sleepers = track.n_sleepers
    node_x, sleeper_nodes = rail_mesh(track)
    n_nodes = node_x.size

    constrained: set[tuple[int, int]] = set()
    if track.boundary in ("pinned", "clamped"):
        constrained |= {(0, 0), (n_nodes - 1, 0)}
    if track.boundary == "clamped":
        constrained |= {(0, 1), (n_nodes - 1, 1)}
    node_dofs = -np.ones((n_nodes, 2), dtype=np.int64)
    names = []
    for j in range(n_nodes):
        for a, label in enumerate(("w", "rot")):
            if (j, a) not in constrained:
                node_dofs[j, a] = len(names)
                names.append(f"rail.{label}[{j}]")
    sleeper_dofs = np.arange(n_sleepers) + len(names)
    names += [f"sleeper.z[{k}]" for k in range(1, n_sleepers + 1)]
    if track.two_layer:
        ballast_dofs = np.zeros(0, dtype=np.int64)
    else:
        ballast_dofs = np.arange(n_sleepers) + len(names)
        names += [f"ballast.z[{k}]" for k in range(1, n_sleepers + 1)]
    n = len(names)

    rows: dict[str, list] = {"K": [], "C": [], "M": []}

    def add(kind: str, dofs, block) -> None:
        for a, da in enumerate(dofs):
            if da < 0:
                continue
            for b, db in enumerate(dofs):
                if db >= 0 and block[a][b] != 0.0:
                    rows[kind].append((da, db, block[a][b]))

    beta = track.rail.rayleigh_beta  # stiffness-proportional rail damping [s]
    elements: dict[float, tuple[NDArray[np.float64], NDArray[np.float64]]] = {}
    for e in range(n_nodes - 1):
        h_e = round(float(node_x[e + 1] - node_x[e]), 12)
        if h_e not in elements:
            elements[h_e] = beam_element(
                track.rail.bending_stiffness,
                track.rail.mass_per_length,
                h_e,
                shear_stiffness=track.rail.shear_stiffness,
                rotary_inertia=track.rail.rotary_inertia,
            )
        k_e, m_e = elements[h_e]
        dofs = node_dofs[e : e + 2].ravel()
        add("K", dofs, k_e)
        add("M", dofs, m_e)
        add("C", dofs, beta * k_e)

    def link(dof_a: int, dof_b: int | None, stiffness: float, damping: float) -> None:
        """Spring-damper between two DOFs (``dof_b`` None: to ground)."""
        if dof_b is None:
            add("K", [dof_a], [[stiffness]])
            add("C", [dof_a], [[damping]])
            return
        pair = [dof_a, dof_b]
        add("K", pair, [[stiffness, -stiffness], [-stiffness, stiffness]])
        add("C", pair, [[damping, -damping], [-damping, damping]])

    for k in range(n_sleepers):
        rail_w = int(node_dofs[sleeper_nodes[k], 0])
        sleeper = int(sleeper_dofs[k])
        link(rail_w, sleeper, track.pad.stiffness, track.pad.damping)
        add("M", [sleeper], [[track.sleeper_mass]])
        if track.two_layer:
            link(sleeper, None, track.ballast.stiffness, track.ballast.damping)
            continue
        ballast = int(ballast_dofs[k])
        link(sleeper, ballast, track.ballast.stiffness, track.ballast.damping)
        link(ballast, None, *_pair(track.subgrade))
        if k + 1 < n_sleepers and track.ballast_shear is not None:
            link(ballast, int(ballast_dofs[k + 1]), *_pair(track.ballast_shear))
        add("M", [ballast], [[track.ballast_mass]])

    def build(kind: str) -> sp.csr_array:
        if not rows[kind]:
            return sp.csr_array((n, n))
        i, j, v = zip(*rows[kind], strict=True)
        return sp.csr_array(sp.coo_array((v, (i, j)), shape=(n, n)))

    return TrackMatrices(
        mass=build("M"),
        damping=build("C"),
        stiffness=build("K"),
        dof_names=tuple(names),
        node_x=node_x,
        node_dofs=node_dofs,
        element_length=track.sleeper_spacing / track.elements_per_span,
        sleeper_dofs=sleeper_dofs,
        ballast_dofs=ballast_dofs,
        sleeper_nodes=sleeper_nodes,
        bending_stiffness=track.rail.bending_stiffness,
        shear_stiffness=track.rail.shear_stiffness,
    )


def _pair(element) -> tuple[float, float]:
    return element.stiffness, element.damping
