"""Stability of a linear system, classified with an explicit tolerance.

Owns the classification of poles (stable, marginal, unstable) with its tolerance, for
continuous and sampled systems. Must not: know a model, a controller or a loop (it works on
arrays of poles and imports nothing of the package but its exceptions). Neighbours: the
sampled loop's poles come from :mod:`rrvctl.digital`, their reports from
:mod:`rrvctl.analysis`.

A pole exactly on the stability boundary (an undamped mode: the pinned-pinned modes of a rail
without damping, a pure integrator) comes out of an eigenvalue solver with a real part of
round-off size and either sign, ``-1e-16`` damping or ``+1e-10`` 1/s. Testing
``max(real(poles)) < 0`` then calls a passive track unstable at random. :func:`classify_stability`
sorts the poles into three classes instead:

- **marginal**: ``|Re(s)| <= rtol |s| + atol`` (continuous) or ``||z| - 1| <= rtol + atol``
  (discrete, sample time ``dt``): on the boundary to the tolerance, i.e. a damping ratio below
  ``rtol``;
- **unstable**: beyond the boundary by more than the tolerance;
- **stable**: inside it by more than the tolerance.

The system is ``"unstable"`` if one pole is, else ``"marginal"`` if one pole is, else
``"stable"``. The result names the marginal and unstable modes (frequency, damping ratio,
label where the caller knows one), so a report can say *which* motion is undamped.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import ParameterError

__all__ = [
    "DEFAULT_RTOL",
    "UNSTABLE_RADIUS",
    "PoleInfo",
    "Stability",
    "classify_stability",
    "format_spectral_radius",
    "pole_classes",
]

DEFAULT_RTOL = 1e-8
"""Default relative tolerance: a damping ratio below ``1e-8`` is no damping. Physical damping of
a structure is at least ``1e-4`` (a steel rail's loss factor); the eigenvalue round-off of the
models here is below ``1e-12`` of the spectral radius."""

_ATOL_FACTOR = 1e-10
"""Default absolute tolerance as a fraction of the largest pole magnitude (continuous) or of 1
(discrete): a pole at the origin computes to ``~eps ||A||``, not to zero."""


UNSTABLE_RADIUS = 1.0 + DEFAULT_RTOL + _ATOL_FACTOR
"""Spectral radius [-] above which a discrete system is unstable by :func:`classify_stability`'s
default rule: the one threshold for a quick check of ``max |z|`` (a GA's penalty) where the
full classification is not needed."""


@dataclass(frozen=True)
class PoleInfo:
    """One pole (or conjugate pair, upper half plane) on or beyond the stability boundary.

    Attributes
    ----------
    pole : complex
        The pole: ``s`` [rad/s] for a continuous system, ``z`` [-] for a discrete one.
    freq_hz : float
        Natural frequency ``|s| / 2 pi`` [Hz], with ``s = ln(z) / dt`` for a discrete pole.
    damping_ratio : float
        ``-Re(s) / |s|`` [-] (1 for ``s = 0``).
    label : str or None
        Dominant motion where the caller gave labels, e.g. ``"track.rail"``.
    """

    pole: complex
    freq_hz: float
    damping_ratio: float
    label: str | None = None

    def as_dict(self) -> dict[str, Any]:
        """``{"real", "imag", "freq_hz", "damping_ratio", "label"}``."""
        return {
            "real": float(self.pole.real),
            "imag": float(self.pole.imag),
            "freq_hz": self.freq_hz,
            "damping_ratio": self.damping_ratio,
            "label": self.label,
        }


@dataclass(frozen=True)
class Stability:
    """Classification of a linear system's poles.

    Attributes
    ----------
    kind : {"stable", "marginal", "unstable"}
    figure : float
        Largest real part of the poles [1/s] (continuous) or spectral radius ``max |z|`` [-]
        (discrete), as computed, round-off included.
    figure_name : {"max_real_part", "spectral_radius"}
    damped_figure : float
        The same over the poles that are not marginal (``-inf`` or 0 if there are none): the
        slowest decay of the damped modes, the figure a loop design is judged on when a
        structure has undamped modes.
    dt : float or None
        Sample time of a discrete system [s]; None for a continuous one.
    rtol, atol : float
        Tolerances used: a pole is marginal if ``|Re s| <= rtol |s| + atol`` [1/s]
        (continuous) or ``||z| - 1| <= rtol + atol`` (discrete).
    marginal : tuple of PoleInfo
        Poles on the boundary to the tolerance (one per conjugate pair), by frequency.
    unstable : tuple of PoleInfo
        Poles beyond it (one per conjugate pair), by frequency.
    n_poles : int
        Number of poles classified.
    fmax_hz : float or None
        The verdict's scope: None if every pole of the system was classified; a frequency [Hz]
        if only the modes up to it were computed (a partial spectrum, e.g. the sparse
        :func:`rrvctl.modal.modal_analysis`), so that a mode above it may still be marginal or
        unstable.
    """

    kind: str
    figure: float
    figure_name: str
    damped_figure: float
    dt: float | None
    rtol: float
    atol: float
    marginal: tuple[PoleInfo, ...]
    unstable: tuple[PoleInfo, ...]
    n_poles: int
    fmax_hz: float | None = None

    @property
    def scope(self) -> str:
        """What the verdict covers: ``"all N poles"`` or ``"of the N modes below F Hz"``."""
        if self.fmax_hz is None:
            return f"all {self.n_poles} poles"
        return f"of the {self.n_poles} modes below {self.fmax_hz:g} Hz"

    @property
    def is_stable(self) -> bool:
        """True for ``kind == "stable"``."""
        return self.kind == "stable"

    @property
    def is_unstable(self) -> bool:
        """True for ``kind == "unstable"`` (a marginal system is not unstable)."""
        return self.kind == "unstable"

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly form: ``kind``, the figures, the tolerances, the marginal and unstable
        modes."""
        return {
            "kind": self.kind,
            "figure_name": self.figure_name,
            "figure": self.figure,
            "damped_figure": self.damped_figure,
            "domain": "continuous" if self.dt is None else "discrete",
            "dt": self.dt,
            "rtol": self.rtol,
            "atol": self.atol,
            "n_poles": self.n_poles,
            "scope": self.scope,
            "scope_fmax_hz": self.fmax_hz,
            "marginal_modes": [p.as_dict() for p in self.marginal],
            "unstable_modes": [p.as_dict() for p in self.unstable],
        }

    def summary(self) -> str:
        """One line, e.g. ``"marginal (max Re = 1.4e-10 1/s; 12 undamped modes: track.rail
        at 1030 Hz ...)"``; a partial spectrum's says so, ``"stable of the 57 modes below
        200 Hz (...)"``."""
        name = "max Re" if self.dt is None else "spectral radius"
        unit = " 1/s" if self.dt is None else ""
        scope = "" if self.fmax_hz is None else f" {self.scope}"
        text = f"{self.kind}{scope} ({name} = {self.figure:.4g}{unit}"
        for what, poles in (("undamped", self.marginal), ("unstable", self.unstable)):
            if poles:
                first = ", ".join(
                    f"{p.label + ' at ' if p.label else ''}{p.freq_hz:.4g} Hz" for p in poles[:3]
                )
                more = " ..." if len(poles) > 3 else ""
                text += f"; {len(poles)} {what} mode{'s' if len(poles) > 1 else ''}: {first}{more}"
        return text + ")"


def _poles_of(system: Any) -> tuple[NDArray[np.complex128], list[str | None] | None, Any]:
    """Poles, labels and the system's own ``dt`` (None if it has none) of the input."""
    modes = getattr(system, "modes", None)
    if modes is not None and all(hasattr(m, "eigenvalue") for m in modes):  # a ModalAnalysis
        poles = np.array([m.eigenvalue for m in modes], dtype=complex)
        return poles, [m.label for m in modes], None
    if hasattr(system, "A"):
        a = np.asarray(system.A, dtype=float)
        dt = getattr(system, "dt", None)
        return _eig(a), None, dt
    try:
        arr = np.asarray(system)
        arr = arr.astype(complex)
    except (TypeError, ValueError):
        raise ParameterError(
            "`poles_or_system` must be poles, a square state matrix, a StateSpace or a "
            f"ModalAnalysis; got {type(system).__name__}"
        ) from None
    if arr.ndim == 1:
        return arr, None, None
    if arr.ndim == 2 and arr.shape[0] == arr.shape[1]:
        return _eig(arr), None, None
    raise ParameterError(
        "`poles_or_system` must be a 1-D array of poles or a square state matrix; got shape "
        f"{arr.shape}"
    )


def _eig(a: NDArray) -> NDArray[np.complex128]:
    from threadpoolctl import threadpool_limits

    with threadpool_limits(1):  # reproducible last bits; small dense problems
        return np.linalg.eigvals(a).astype(complex)


def _continuous_of(pole: complex, dt: float | None) -> complex:
    if dt is None:
        return pole
    if pole == 0:
        return complex(-math.inf, 0.0)
    return complex(np.log(pole)) / dt


def _info(pole: complex, dt: float | None, label: str | None) -> PoleInfo:
    s = _continuous_of(pole, dt)
    mag = abs(s)
    if not math.isfinite(mag) or mag == 0.0:
        return PoleInfo(pole=pole, freq_hz=0.0, damping_ratio=1.0, label=label)
    return PoleInfo(
        pole=pole,
        freq_hz=float(mag / (2 * math.pi)),
        damping_ratio=float(-s.real / mag),
        label=label,
    )


def _classes(
    poles: NDArray[np.complex128], dt: float | None, rtol: float, atol: float | None
) -> tuple[NDArray[np.bool_], NDArray[np.bool_], float]:
    """Masks of the marginal and the unstable poles, and the absolute tolerance used."""
    n = len(poles)
    if dt is None:
        scale = float(np.max(np.abs(poles))) if n else 0.0
        atol_used = _ATOL_FACTOR * scale if atol is None else float(atol)
        excess = poles.real  # > 0 beyond the boundary
        tol = rtol * np.abs(poles) + atol_used
    else:
        atol_used = _ATOL_FACTOR if atol is None else float(atol)
        excess = np.abs(poles) - 1.0
        tol = np.full(n, rtol + atol_used)
    on = np.abs(excess) <= tol
    return on, (excess > tol) & ~on, atol_used


def pole_classes(
    poles: ArrayLike,
    *,
    dt: float | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float | None = None,
) -> NDArray[np.str_]:
    """``"stable"``, ``"marginal"`` or ``"unstable"`` for each pole, by the rule of
    :func:`classify_stability` (the same tolerances).

    Parameters
    ----------
    poles : array_like of complex, shape (n,)
        ``s`` [rad/s] (continuous) or ``z`` [-] (``dt`` given).
    dt, rtol, atol
        As in :func:`classify_stability`.

    Returns
    -------
    numpy.ndarray of str, shape (n,)
    """
    p = np.atleast_1d(np.asarray(poles, dtype=complex))
    on, out, _ = _classes(p, dt, rtol, atol)
    return np.where(on, "marginal", np.where(out, "unstable", "stable"))


def classify_stability(
    poles_or_system: Any,
    *,
    dt: float | None = None,
    rtol: float = DEFAULT_RTOL,
    atol: float | None = None,
    labels: Sequence[str | None] | None = None,
) -> Stability:
    """Classify a linear system as stable, marginal or unstable.

    Parameters
    ----------
    poles_or_system : array_like, control.StateSpace or ModalAnalysis
        The poles (1-D, complex) [rad/s or -], a square state matrix, a StateSpace (its
        ``A``; a discrete one brings its ``dt``) or a :class:`rrvctl.modal.ModalAnalysis`
        (its eigenvalues, with the mode labels).
    dt : float, optional
        Sample time [s]: the poles are ``z`` of a discrete system. Default: the system's own
        ``dt`` if it is a discrete StateSpace, else continuous.
    rtol : float, optional
        Relative tolerance: the damping ratio (continuous) or ``||z| - 1|`` (discrete) below
        which a pole is on the boundary [-]. Default :data:`DEFAULT_RTOL`.
    atol : float, optional
        Absolute tolerance for poles at the origin (continuous, [1/s]) or added to ``rtol``
        (discrete, [-]). Default ``1e-10`` times the largest pole magnitude (continuous) or
        ``1e-10`` (discrete).
    labels : sequence of str or None, optional
        One label per pole (e.g. from :func:`rrvctl.modal.label_poles`), reported with the
        marginal and unstable modes.

    Returns
    -------
    Stability

    Raises
    ------
    ParameterError
        A bad tolerance, sample time or system, a non-finite pole, or labels of another
        length than the poles.

    Examples
    --------
    >>> classify_stability([-1 + 2j, -1 - 2j, 1e-15 + 3j, 1e-15 - 3j]).kind
    'marginal'
    """
    if not (math.isfinite(rtol) and rtol >= 0):
        raise ParameterError(f"`rtol` must be finite and >= 0 [-]; got {rtol!r}")
    if atol is not None and not (math.isfinite(atol) and atol >= 0):
        raise ParameterError(f"`atol` must be finite and >= 0; got {atol!r}")
    poles, own_labels, own_dt = _poles_of(poles_or_system)
    if dt is None and own_dt is not None and own_dt is not False and own_dt != 0:
        if own_dt is True:
            raise ParameterError(
                "`dt` must be given for a discrete StateSpace of unspecified sample time (dt=True)"
            )
        dt = float(own_dt)
    if dt is not None and not (math.isfinite(dt) and dt > 0):
        raise ParameterError(f"`dt` must be > 0 [s]; got {dt!r}")
    if labels is None:
        labels = own_labels
    if labels is not None and len(labels) != len(poles):
        raise ParameterError(
            f"`labels` must have one entry per pole ({len(poles)}); got {len(labels)}"
        )
    if not np.all(np.isfinite(poles)):
        raise ParameterError("`poles_or_system` must have finite poles; got a NaN or inf")
    n = len(poles)
    on, out, atol_used = _classes(poles, dt, rtol, atol)
    if dt is None:
        figure = float(np.max(poles.real)) if n else -math.inf
        name = "max_real_part"
    else:
        figure = float(np.max(np.abs(poles))) if n else 0.0
        name = "spectral_radius"
    damped = ~on & ~out
    if dt is None:
        damped_figure = float(np.max(poles.real[damped])) if damped.any() else -math.inf
    else:
        damped_figure = float(np.max(np.abs(poles[damped]))) if damped.any() else 0.0
    upper = poles.imag >= 0  # one per conjugate pair (a real z or s counts once)

    def infos(mask: NDArray[np.bool_]) -> tuple[PoleInfo, ...]:
        found = [
            _info(complex(poles[i]), dt, None if labels is None else labels[i])
            for i in np.flatnonzero(mask & upper)
        ]
        return tuple(sorted(found, key=lambda p: (p.freq_hz, p.pole.real)))

    marginal = infos(on)
    unstable = infos(out)
    kind = "unstable" if out.any() else ("marginal" if on.any() else "stable")
    return Stability(
        kind=kind,
        figure=figure,
        figure_name=name,
        damped_figure=damped_figure,
        dt=dt,
        rtol=float(rtol),
        atol=float(atol_used),
        marginal=marginal,
        unstable=unstable,
        n_poles=n,
    )


NEAR_ONE = 1e-3
"""A spectral radius within this of 1 is printed as its distance from 1
(:func:`format_spectral_radius`)."""


def format_spectral_radius(radius: float) -> str:
    """A sampled loop's spectral radius [-] as text that does not round to the boundary.

    ``0.99999985`` printed with six decimals reads ``1.000000``, as if the loop were marginal;
    within :data:`NEAR_ONE` of 1 the radius is printed as its distance from 1 instead
    (``"1 - 1.5e-07"``, ``"1 + 0.00915"``), elsewhere with six decimals (``"0.912345"``).

    Parameters
    ----------
    radius : float
        Largest pole modulus of a discrete-time system [-].

    Returns
    -------
    str
    """
    radius = float(radius)
    gap = radius - 1.0
    if not math.isfinite(radius) or abs(gap) >= NEAR_ONE:
        return f"{radius:.6f}"
    if gap == 0.0:
        return "1 (on the unit circle)"
    return f"1 {'-' if gap < 0 else '+'} {abs(gap):.2g}"
