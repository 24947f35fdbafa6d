"""Finite-element model of one rail on discrete supports (Zhai's five-parameter ballasted track).

Layers, top down: an Euler-Bernoulli rail of Hermite cubic elements with consistent mass; a rail
pad (spring-damper) at each sleeper; the half sleeper (mass); the ballast spring-damper; the
ballast mass, coupled to its neighbours by a shear spring-damper; the subgrade spring-damper to
ground. The rail spans ``(N + 1) d`` between fixed ends (pinned: ``w = 0``; clamped: also
``w' = 0``), sleeper ``k`` at ``x = k d``.

Track degrees of freedom, after the vehicle's: the free rail nodal values
``rail.w[j]`` [m] (upward) and ``rail.rot[j]`` [rad] (``dw/dx``), then ``sleeper.z[k]`` and
``ballast.z[k]`` [m], k = 1..N.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from ..exceptions import ParameterError
from ..parameters import Track

__all__ = ["TrackMatrices", "beam_element", "hermite_shape", "track_matrices"]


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
        Positions of all rail nodes, constrained ones included [m].
    node_dofs : ndarray of int, shape (n_nodes, 2)
        DOF index of each node's ``w`` and ``w'``; -1 where constrained.
    element_length : float
        [m]
    sleeper_dofs, ballast_dofs : ndarray of int
        DOF index of each sleeper's and each ballast block's displacement, in sleeper order.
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
        h = self.element_length
        element = min(int(x // h), len(self.node_x) - 2)
        xi = (x - self.node_x[element]) / h
        shape = hermite_shape(xi, h)
        row = np.zeros(self.n_dof)
        local = self.node_dofs[element : element + 2].ravel()
        for dof, value in zip(local, shape, strict=True):
            if dof >= 0:
                row[dof] += value
        return row


def track_matrices(track: Track) -> TrackMatrices:
    """Assemble the track of ``track`` parameters (see the module docstring for the layout)."""
    n_sleepers = track.n_sleepers
    per_span = track.elements_per_span
    h = track.sleeper_spacing / per_span
    n_elements = (n_sleepers + 1) * per_span
    n_nodes = n_elements + 1
    node_x = np.arange(n_nodes) * h

    constrained = {(0, 0), (n_nodes - 1, 0)}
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

    k_e, m_e = beam_element(track.rail.bending_stiffness, track.rail.mass_per_length, h)
    for e in range(n_elements):
        dofs = node_dofs[e : e + 2].ravel()
        add("K", dofs, k_e)
        add("M", dofs, m_e)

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
        rail_w = int(node_dofs[(k + 1) * per_span, 0])
        sleeper, ballast = int(sleeper_dofs[k]), int(ballast_dofs[k])
        link(rail_w, sleeper, track.pad.stiffness, track.pad.damping)
        link(sleeper, ballast, track.ballast.stiffness, track.ballast.damping)
        link(ballast, None, track.subgrade.stiffness, track.subgrade.damping)
        if k + 1 < n_sleepers:
            link(ballast, int(ballast_dofs[k + 1]), *_pair(track.ballast_shear))
        add("M", [sleeper], [[track.sleeper_mass]])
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
        element_length=h,
        sleeper_dofs=sleeper_dofs,
        ballast_dofs=ballast_dofs,
    )


def _pair(element) -> tuple[float, float]:
    return element.stiffness, element.damping
