"""Nonlinear Hertz wheel-rail contact (Zhai).

``P = (delta / G)^(3/2)`` for a compression ``delta > 0`` and ``P = 0`` otherwise (loss of
contact), with ``G`` the Hertz constant [m/N^(2/3)] and ``delta = z_rail + eta - z_wheel`` [m]
(``z`` upward, ``eta`` the rail-top irregularity under the wheel, positive upward).

A wheel inside a rail element also deflects the rail under it by ``c P`` beyond the element's
nodal interpolation (:func:`rrvctl.model.track.bubble_compliance`): a compliance ``c`` [m/N]
in series with the Hertz spring, :func:`series_compression`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["compression", "contact_force", "contact_stiffness", "series_compression"]


def contact_force(delta: ArrayLike, hertz_constant: float) -> NDArray[np.float64]:
    """Hertz contact force [N] for compressions ``delta`` [m]; zero where ``delta <= 0``."""
    delta = np.asarray(delta, dtype=float)
    return np.where(delta > 0.0, np.abs(delta / hertz_constant) ** 1.5, 0.0)


def contact_stiffness(delta: ArrayLike, hertz_constant: float) -> NDArray[np.float64]:
    """Tangent stiffness ``dP/d delta = 1.5 delta^(1/2) / G^(3/2)`` [N/m]; zero out of contact.

    Written with the force ``P`` it is ``1.5 P^(1/3) / G``, the linearised Hertz spring.
    """
    delta = np.asarray(delta, dtype=float)
    return np.where(delta > 0.0, 1.5 * np.sqrt(np.abs(delta)) / hertz_constant**1.5, 0.0)


def compression(force: ArrayLike, hertz_constant: float) -> NDArray[np.float64]:
    """Compression [m] that carries a contact force ``force`` [N]: ``delta = G P^(2/3)``."""
    force = np.asarray(force, dtype=float)
    return hertz_constant * np.abs(force) ** (2.0 / 3.0)


def series_compression(
    trial: ArrayLike,
    hertz_constant: float,
    compliance: ArrayLike,
    reference_force: ArrayLike = 0.0,
) -> NDArray[np.float64]:
    """Hertz compression ``delta`` [m] of a contact with a compliance in series.

    Solves ``delta = trial - c (P(delta) - P_ref)`` per contact, ``P`` the Hertz force of
    :func:`contact_force`: ``trial`` [m] is the compression the contact would have with its
    force at ``P_ref`` [N], ``c`` [m/N] the rail's compliance under the wheel beyond its nodal
    interpolation. With ``trial`` the approach ``B q + eta`` and ``P_ref = 0`` it is the
    total compression; ``P(delta)`` the contact force.

    Notes
    -----
    The residual ``delta - trial + c (P(delta) - P_ref)`` increases and is convex in
    ``delta`` (zero force at ``delta <= 0``), so Newton's method from the side of positive
    residual converges monotonically: after at most one step from any start, a few steps in
    all.
    """
    trial = np.asarray(trial, dtype=float)
    c = np.broadcast_to(np.asarray(compliance, dtype=float), trial.shape)
    p_ref = np.broadcast_to(np.asarray(reference_force, dtype=float), trial.shape)
    delta = trial.copy()
    scale = hertz_constant * np.maximum(np.abs(p_ref), 1.0) ** (2.0 / 3.0)
    for _ in range(60):
        residual = delta - trial + c * (contact_force(delta, hertz_constant) - p_ref)
        step = residual / (1.0 + c * contact_stiffness(delta, hertz_constant))
        delta = delta - step
        if np.all(np.abs(step) <= 1e-13 * (scale + np.abs(delta))):
            break
    return delta
