"""Performance measures of a time response: arrays in, numbers out.

Every function takes plain arrays (a time vector ``t`` [s] and a signal ``y`` in its own unit),
checks them and returns a float. Integrals use the trapezoidal rule over the given time points,
so unevenly spaced records (variable-step integrators) are weighted correctly.

The paper's active-suspension costs are built from these: the peak (maximum overshoot) and the
settling time of the car-body vertical and pitch accelerations, with absolute settling bands of
±0.02 m/s^2 and ±0.002 rad/s^2 (:data:`SETTLING_BAND_ACC_Z`, :data:`SETTLING_BAND_ACC_PITCH`).

Notes
-----
python-control's ``step_info`` is not used: it measures settling with a band relative to the
final value (2 %) and overshoot in percent of the final value, both meaningless for a signal that
returns to zero, such as an acceleration after a single track irregularity.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import float_array
from .exceptions import ParameterError

__all__ = [
    "SETTLING_BAND_ACC_PITCH",
    "SETTLING_BAND_ACC_Z",
    "iae",
    "ise",
    "itae",
    "max_overshoot",
    "peak_abs",
    "percent_reduction",
    "rms",
    "settling_time",
]

SETTLING_BAND_ACC_Z = 0.02
"""Absolute settling band of the car-body vertical acceleration ``carbody.acc_z`` [m/s^2]."""

SETTLING_BAND_ACC_PITCH = 0.002
"""Absolute settling band of the car-body pitch acceleration ``carbody.acc_pitch`` [rad/s^2]."""


# --------------------------------------------------------------------------------------------
# input checks


def _signal(name: str, values: ArrayLike) -> NDArray[np.float64]:
    """A non-empty, finite, 1-D float array, or a ParameterError naming ``name``."""
    array = float_array(values, "`{name}` must be an array of numbers; got {value!r}", name=name)
    if array.ndim != 1:
        raise ParameterError(f"`{name}` must be 1-D; got shape {array.shape}")
    if array.size == 0:
        raise ParameterError(f"`{name}` must not be empty")
    if not np.all(np.isfinite(array)):
        bad = int(np.flatnonzero(~np.isfinite(array))[0])
        raise ParameterError(f"`{name}` must be finite; got {array[bad]} at index {bad}")
    return array


def _time_and_signal(
    t: ArrayLike, y: ArrayLike, y_name: str
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Check a time vector and a signal of the same length (at least 2 points)."""
    t_arr = _signal("t", t)
    y_arr = _signal(y_name, y)
    if t_arr.size != y_arr.size:
        raise ParameterError(
            f"`t` and `{y_name}` must have the same length; got {t_arr.size} and {y_arr.size}"
        )
    if t_arr.size < 2:
        raise ParameterError(f"`t` must have at least 2 points; got {t_arr.size}")
    steps = np.diff(t_arr)
    if np.any(steps <= 0.0):
        bad = int(np.flatnonzero(steps <= 0.0)[0])
        raise ParameterError(
            f"`t` must be strictly increasing [s]; got t[{bad}] = {t_arr[bad]:g} >= "
            f"t[{bad + 1}] = {t_arr[bad + 1]:g}"
        )
    return t_arr, y_arr


def _trapezoid(f: NDArray[np.float64], t: NDArray[np.float64]) -> float:
    """Trapezoidal rule ``∫ f dt`` (``np.trapezoid`` needs numpy 2; ``np.trapz`` is deprecated)."""
    return float(0.5 * np.sum((f[1:] + f[:-1]) * np.diff(t)))


def _finite_number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError(f"`{name}` must be a number; got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"`{name}` must be finite; got {value}")
    return value


# --------------------------------------------------------------------------------------------
# peak values


def peak_abs(y: ArrayLike) -> float:
    """Largest absolute value of a signal, ``max |y|``.

    Parameters
    ----------
    y : array_like, shape (n,)
        Signal samples [unit of the signal].

    Returns
    -------
    float
        ``max_k |y_k|`` [unit of the signal].
    """
    return float(np.max(np.abs(_signal("y", y))))


def max_overshoot(y: ArrayLike, *, reference: float = 0.0) -> float:
    """Maximum overshoot of a regulation problem: the peak excursion from the reference.

    Parameters
    ----------
    y : array_like, shape (n,)
        Signal samples [unit of the signal].
    reference : float, optional
        Value the signal is regulated to [unit of the signal]; 0 by default.

    Returns
    -------
    float
        ``max_k |y_k - reference|`` [unit of the signal], an absolute value (not a percentage).

    Notes
    -----
    The paper's MO term is the overshoot of a regulation error about zero: the controllers keep
    the car-body accelerations at zero and a track irregularity drives them away and back. With
    a zero final value the textbook overshoot (peak beyond the final value, in percent of it) is
    undefined, so the overshoot is taken as the largest excursion from the reference in either
    direction. It equals :func:`peak_abs` when ``reference`` is 0.
    """
    ref = _finite_number("reference", reference)
    return float(np.max(np.abs(_signal("y", y) - ref)))


# --------------------------------------------------------------------------------------------
# settling


def settling_time(t: ArrayLike, y: ArrayLike, band: float, *, final_value: float = 0.0) -> float:
    """Settling time with an absolute band: the last time the signal leaves the band.

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time points [s].
    y : array_like, shape (n,)
        Signal samples [unit of the signal].
    band : float
        Half-width of the settling band, ``|y - final_value| <= band`` [unit of the signal],
        > 0. The paper's bands: :data:`SETTLING_BAND_ACC_Z` (0.02 m/s^2) and
        :data:`SETTLING_BAND_ACC_PITCH` (0.002 rad/s^2).
    final_value : float, optional
        Centre of the band [unit of the signal]; 0 for a regulated acceleration.

    Returns
    -------
    float
        Time [s], on the axis of ``t``, after which the signal stays inside the band:

        - ``t[0]`` if no sample is outside the band (0 when the record starts at 0);
        - otherwise the crossing of the band edge between the last sample outside the band,
          ``k``, and the next sample, by linear interpolation of ``y`` between ``t[k]`` and
          ``t[k+1]``;
        - ``t[-1]`` if the last sample is still outside the band: the signal has not settled
          within the record and the true settling time is at least ``t[-1]``. Tell this case
          apart with ``abs(y[-1] - final_value) > band``.

    Notes
    -----
    This is the "last exit" definition of python-control's ``step_info`` with an absolute band
    instead of one relative to the final value. A sample exactly on the band edge counts as
    inside. The result is always finite, so it can enter a GA cost directly; an unsettled
    response costs the whole record length.
    """
    t_arr, y_arr = _time_and_signal(t, y, "y")
    width = _finite_number("band", band)
    if width <= 0.0:
        raise ParameterError(f"`band` must be > 0 [unit of y]; got {width:g}")
    final = _finite_number("final_value", final_value)

    e = y_arr - final  # deviation from the final value
    outside = np.flatnonzero(np.abs(e) > width)
    if outside.size == 0:
        return float(t_arr[0])
    k = int(outside[-1])
    if k == t_arr.size - 1:
        return float(t_arr[-1])
    # e[k] is outside and e[k+1] inside: interpolate to the edge crossed, +band or -band.
    edge = width if e[k] > 0.0 else -width
    s = (e[k] - edge) / (e[k] - e[k + 1])  # in (0, 1]
    return float(t_arr[k] + s * (t_arr[k + 1] - t_arr[k]))


# --------------------------------------------------------------------------------------------
# integral measures


def rms(t: ArrayLike | None, y: ArrayLike) -> float:
    """Root mean square of a signal, time-weighted.

    Parameters
    ----------
    t : array_like, shape (n,), or None
        Strictly increasing time points [s]. ``None`` treats ``y`` as evenly sampled and returns
        the sample RMS ``sqrt(mean(y**2))``.
    y : array_like, shape (n,)
        Signal samples [unit of the signal].

    Returns
    -------
    float
        ``sqrt( 1/(t[-1] - t[0]) ∫ y^2 dt )`` by the trapezoidal rule [unit of the signal].
    """
    if t is None:
        return float(np.sqrt(np.mean(_signal("y", y) ** 2)))
    t_arr, y_arr = _time_and_signal(t, y, "y")
    return float(np.sqrt(_trapezoid(y_arr**2, t_arr) / (t_arr[-1] - t_arr[0])))


def iae(t: ArrayLike, e: ArrayLike) -> float:
    """Integral of the absolute error, ``∫ |e| dt`` (trapezoidal rule).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time points [s].
    e : array_like, shape (n,)
        Error samples [unit of the error].

    Returns
    -------
    float
        IAE [unit of the error × s].
    """
    t_arr, e_arr = _time_and_signal(t, e, "e")
    return float(_trapezoid(np.abs(e_arr), t_arr))


def ise(t: ArrayLike, e: ArrayLike) -> float:
    """Integral of the squared error, ``∫ e^2 dt`` (trapezoidal rule).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time points [s].
    e : array_like, shape (n,)
        Error samples [unit of the error].

    Returns
    -------
    float
        ISE [(unit of the error)^2 × s].
    """
    t_arr, e_arr = _time_and_signal(t, e, "e")
    return float(_trapezoid(e_arr**2, t_arr))


def itae(t: ArrayLike, e: ArrayLike) -> float:
    """Integral of the time-weighted absolute error, ``∫ (t - t[0]) |e| dt`` (trapezoidal rule).

    Parameters
    ----------
    t : array_like, shape (n,)
        Strictly increasing time points [s]. The weight is the time since the start of the
        record, ``t - t[0]``, so the measure does not depend on where the record starts.
    e : array_like, shape (n,)
        Error samples [unit of the error].

    Returns
    -------
    float
        ITAE [unit of the error × s^2].
    """
    t_arr, e_arr = _time_and_signal(t, e, "e")
    return float(_trapezoid((t_arr - t_arr[0]) * np.abs(e_arr), t_arr))


# --------------------------------------------------------------------------------------------
# comparison


def percent_reduction(passive: float, active: float) -> float:
    """Reduction of a magnitude by the active suspension, in percent of the passive value.

    Parameters
    ----------
    passive : float
        Measure of the passive system (a peak, an RMS, a settling time), > 0.
    active : float
        The same measure of the active system, >= 0.

    Returns
    -------
    float
        ``100 (passive - active) / passive`` [%]: positive when the active system is better,
        negative when it is worse.

    Notes
    -----
    The paper's 58 % / 73 % are such reductions of the peak car-body accelerations for one
    deterministic input.
    """
    p = _finite_number("passive", passive)
    a = _finite_number("active", active)
    if p <= 0.0:
        raise ParameterError(f"`passive` must be > 0 (a magnitude); got {p:g}")
    if a < 0.0:
        raise ParameterError(f"`active` must be >= 0 (a magnitude); got {a:g}")
    return 100.0 * (p - a) / p
