"""Finite-element model of one rail on discrete supports (Zhai's five-parameter ballasted track).

Layers, top down: an Euler-Bernoulli rail of Hermite cubic elements with consistent mass; a rail
pad (spring-damper) at each sleeper; the half sleeper (mass); the ballast spring-damper; the
ballast mass, coupled to its neighbours by a shear spring-damper (optional); the subgrade
spring-damper to ground. A two-layer track (no ballast mass) stops at the ballast spring, which
then carries the sleeper to the ground. Sleeper ``k`` (1..N) lies at ``x = e + (k - 1) d``
with ``e`` the end distance; the rail spans ``(N - 1) d + 2 e``, its ends pinned (``w = 0``),
clamped (also ``w' = 0``) or free. The bays have ``elements_per_span`` elements of length
``h = d / elements_per_span``; each end segment the fewest equal elements no longer than ``h``.

Track degrees of freedom, after the vehicle's: the free rail nodal values
``rail.w[j]`` [m] (upward) and ``rail.rot[j]`` [rad] (``dw/dx``), then ``sleeper.z[k]`` and
(on the ballasted track) ``ballast.z[k]`` [m], k = 1..N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..exceptions import ParameterError
from ..parameters import Track

__all__ = ["TrackMatrices", "beam_element", "hermite_shape", "rail_mesh", "track_matrices"]


def beam_element(
    bending_stiffness: float, mass_per_length: float, length: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Stiffness and consistent mass of a Hermite cubic Euler-Bernoulli element.

    Nodal order ``(w_i, w'_i, w_j, w'_j)``. Przemieniecki, *Theory of Matrix Structural
    Analysis* (1968), Eqs. (5.116) and (11.20).
    """
    h = length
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

    @property
    def n_dof(self) -> int:
        """Number of track degrees of freedom."""
        return len(self.dof_names)

    def rail_interpolation(self, x: float) -> NDArray[np.float64]:
        """Row vector ``b`` with ``b @ q_track`` = rail displacement at position ``x`` [m].

        Uses the cubic Hermite shape functions of the element holding ``x``, so a contact
        point need not be a node (the remedy of the reference for short elements).
        """
        length = self.node_x[-1]
        if not 0.0 < x < length:
            raise ParameterError(f"rail position must lie in (0, {length:g}) [m]; got {x:g}")
        element = int(np.searchsorted(self.node_x, x, side="right")) - 1
        element = min(max(element, 0), len(self.node_x) - 2)
        h = float(self.node_x[element + 1] - self.node_x[element])
        xi = (x - self.node_x[element]) / h
        shape = hermite_shape(xi, h)
        row = np.zeros(self.n_dof)
        local = self.node_dofs[element : element + 2].ravel()
        for dof, value in zip(local, shape, strict=True):
            if dof >= 0:
                row[dof] += value
        return row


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
                track.rail.bending_stiffness, track.rail.mass_per_length, h_e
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
    )


def _pair(element) -> tuple[float, float]:
    return element.stiffness, element.damping
