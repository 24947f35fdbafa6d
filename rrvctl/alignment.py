"""Time-domain response of a sampled linear loop to the track's vertical alignment.

Owns the deterministic track-geometry cases of the design (:class:`AlignmentCases`: entry into
and exit from a vertical curve, a change of gradient, a short hump, all of curves of the
smallest radius the speed allows) and their exact response on a stable discrete-time linear
system (:func:`alignment_response`), from the system's modal form. Must not: build the loop
(:mod:`rrvctl.digital`), simulate the nonlinear model (:mod:`rrvctl.simulate`) or tune.

Notes
-----
Every case is a sum of curvature steps: at ``s_j`` the curvature changes by ``dk_j`` and the
rail under wheel ``i`` rises by ``dk_j (V t - s_j - x_1 + x_i)_+^2 / 2``
(:class:`rrvctl.excitation.VerticalCurves`). On the sampled loop the step reaches wheel ``i``
at the sample ``k_0`` nearest its arrival (within half a sample, 0.5 ms: nothing the loop can
tell apart) and its input is ``dk_j V^2 dt^2 j^2 / 2``, ``j = k - k_0 >= 0``. For a mode
``z+ = lambda z + u`` the response to ``u_j = j^2`` from rest is exactly
``p(j) - gamma lambda^j`` with ``p(j) = alpha j^2 + beta j + gamma``,
``alpha = 1 / (1 - lambda)``, ``beta = -2 alpha / (1 - lambda)``,
``gamma = -(alpha + beta) / (1 - lambda)``: a polynomial (the quasi-static part) plus a
transient. The transients of all the steps are carried from one arrival to the next as one
vector of modal amplitudes, so a case costs (outputs x modes x samples evaluated), with no time
stepping. The response is evaluated every ``stride`` samples and at every arrival; beyond the
window (``settle`` after the last arrival) the peak is bounded by the final value plus the
largest the remaining transient can reach, so the peaks are never below the exact ones by
more than the sampling of the window.

The radius scales with the speed, ``R = V^2 / a_v``: the vertical acceleration a curve imposes
on the vehicle is the comfort limit ``a_v`` of the track design standards (EN 13803, UIC Code
703: about 0.2 m/s^2 for the normal limit). At 20 m/s, ``a_v = 0.2 m/s^2`` gives
R = 2000 m, the usual minimum on main lines. The hump's height stays the same at every speed
(its curves get shorter with the radius: ``L = sqrt(h R)``), so every speed sees the same
vertical acceleration for the same time.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validation import positive as _positive
from .exceptions import ParameterError
from .excitation import GradeChange, VerticalCurves, VerticalHump

__all__ = [
    "ALIGNMENT_CASES",
    "AlignmentCases",
    "AlignmentGrid",
    "AlignmentResponse",
    "alignment_response",
    "simulate_alignment",
]

ALIGNMENT_CASES = ("curve", "grade", "hump")
"""The cases of :class:`AlignmentCases`: a vertical curve (its entry, and its exit
``curve_time`` later), a change of gradient (entry and exit ``g R`` apart) and a hump."""


@dataclass(frozen=True)
class AlignmentCases:
    """The deterministic track-geometry cases the design must pass at each speed.

    Parameters
    ----------
    vertical_acceleration : float
        ``a_v = V^2 / R`` of the smallest radius the speed allows [m/s^2] (0.2: R = 2000 m at
        20 m/s; EN 13803, UIC Code 703).
    gradient : float
        Change of gradient of the ``"grade"`` case [-] (0.025).
    hump_height : float
        Rise of the ``"hump"`` case [m] (0.2: sag, crest, sag of 20, 40, 20 m at 20 m/s).
    curve_time : float
        Time on the curve of the ``"curve"`` case, from its entry to its exit [s] (4 s: the
        entry's transient has mostly settled when the exit comes).
    settle : float
        Time evaluated after the last curvature change [s] (4 s; the peak beyond it is
        bounded).
    """

    vertical_acceleration: float = 0.2
    gradient: float = 0.025
    hump_height: float = 0.2
    curve_time: float = 4.0
    settle: float = 4.0

    def __post_init__(self) -> None:
        for name, unit in (
            ("vertical_acceleration", "m/s^2"),
            ("gradient", "-"),
            ("hump_height", "m"),
            ("curve_time", "s"),
            ("settle", "s"),
        ):
            object.__setattr__(
                self, name, _positive(f"alignment.{name}", getattr(self, name), unit)
            )
        # the same limits as the track kinds
        GradeChange(change=self.gradient)
        VerticalHump(height=self.hump_height)

    def radius(self, speed: float) -> float:
        """The smallest vertical-curve radius at ``speed``, ``V^2 / a_v`` [m]."""
        return float(speed) ** 2 / self.vertical_acceleration

    def profiles(self, speed: float) -> dict[str, VerticalCurves]:
        """The cases at ``speed`` as track profiles (the first curve at ``s = 0``)."""
        r = self.radius(speed)
        return {
            "curve": _Curve(radius=r, length=self.curve_time * speed),
            "grade": GradeChange(radius=r, change=self.gradient, start=0.0),
            "hump": VerticalHump(radius=r, height=self.hump_height, start=0.0),
        }

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly, with the radius per case kind's rule."""
        return {
            "vertical_acceleration_m_per_s2": self.vertical_acceleration,
            "radius_rule": "R = V^2 / vertical_acceleration",
            "gradient": self.gradient,
            "hump_height_m": self.hump_height,
            "curve_time_s": self.curve_time,
            "settle_s": self.settle,
        }


@dataclass(frozen=True)
class _Curve(VerticalCurves):
    """A sag curve of ``radius`` [m] entered at ``s = 0`` and left ``length`` [m] later."""

    radius: float
    length: float

    name = "curve"

    def breaks(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        k = 1.0 / self.radius
        return np.array([0.0, self.length]), np.array([k, -k])


@dataclass(frozen=True, eq=False)
class AlignmentResponse:
    """Peak of every output in every case at every speed (:func:`alignment_response`).

    Parameters
    ----------
    speeds : tuple of float
        [m/s]
    cases : tuple of str
    outputs : tuple of str
    peaks : ndarray, shape (n_cases, n_speeds, n_outputs)
        Largest ``|y|`` [unit].
    """

    speeds: tuple[float, ...]
    cases: tuple[str, ...]
    outputs: tuple[str, ...]
    peaks: NDArray[np.float64]

    def peak(self, name: str) -> NDArray[np.float64]:
        """Peaks of output ``name``, shape (n_cases, n_speeds)."""
        if name not in self.outputs:
            raise ParameterError(f"unknown output {name!r}; valid: {', '.join(self.outputs)}")
        return self.peaks[:, :, self.outputs.index(name)]


class AlignmentGrid:
    """The cases' arrivals and evaluation points at every speed, made once for many systems.

    Parameters
    ----------
    cases : AlignmentCases
    speeds : sequence of float
        [m/s]
    wheel_positions : sequence of float
        Leading wheel first [m].
    dt : float
        [s]
    stride : int
        Samples between evaluations (10: 10 ms at 1 kHz).

    Notes
    -----
    All windows (one per case and speed) are laid end to end: ``steps`` are every curvature
    step at every wheel, ``segments`` the stretches between arrivals, ``pairs`` each step
    arrived at the start of a segment, with its age ``delta`` [samples]; the points are every
    ``stride`` samples of each segment.
    """

    def __init__(
        self,
        cases: AlignmentCases,
        speeds: Sequence[float],
        *,
        wheel_positions: Sequence[float],
        dt: float,
        stride: int = 10,
    ) -> None:
        self.cases = cases
        self.speeds = tuple(_positive(f"speeds[{i}]", v, "m/s") for i, v in enumerate(speeds))
        self.dt = _positive("dt", dt, "s")
        if isinstance(stride, bool) or not isinstance(stride, int) or stride < 1:
            raise ParameterError(f"`stride` must be an integer >= 1 [samples]; got {stride!r}")
        self.stride = stride
        x = np.asarray(wheel_positions, dtype=float)
        self.n_wheels = x.size
        lag = x[0] - x  # wheel i meets s at t = (s + lag_i) / V
        settle = math.ceil(cases.settle / self.dt)
        wheel, scale, step_window = [], [], []
        pair_seg, pair_step, pair_delta = [], [], []
        seg_of_point, n_of_point, window_of_seg = [], [], []
        self.windows: list[tuple[int, str]] = []  # (speed index, case name)
        last_seg, last_gap, first_point = [], [], []
        n_steps = n_segs = n_points = 0
        for s_i, v in enumerate(self.speeds):
            for name, profile in cases.profiles(v).items():
                wi = len(self.windows)
                self.windows.append((s_i, name))
                at, dk = profile.breaks()
                k0 = np.rint((at[:, None] + lag[None, :]) / (v * self.dt)).astype(np.int64)
                k0 = k0.ravel()
                order = np.argsort(k0, kind="stable")
                k0 = k0[order]
                wheel.append(np.tile(np.arange(x.size), at.size)[order])
                scale.append(np.repeat(dk * v**2 * self.dt**2 / 2.0, x.size)[order])
                step_window.append(np.full(k0.size, wi))
                starts = np.unique(k0)
                end = int(starts[-1]) + settle
                delta = starts[:, None] - k0[None, :]
                e_idx, f_idx = np.nonzero(delta >= 0)
                pair_seg.append(n_segs + e_idx)
                pair_step.append(n_steps + f_idx)
                pair_delta.append(delta[e_idx, f_idx])
                counts = -(-np.diff(np.append(starts, end + 1)) // stride)
                seg = np.repeat(np.arange(starts.size), counts)
                seg_of_point.append(n_segs + seg)
                n_of_point.append(
                    np.arange(seg.size) - np.repeat(np.cumsum(counts) - counts, counts)
                )
                window_of_seg.append(np.full(starts.size, wi))
                first_point.append(n_points)
                last_seg.append(n_segs + starts.size - 1)
                last_gap.append(end - int(starts[-1]))
                n_steps += k0.size
                n_segs += starts.size
                n_points += seg.size
        self.wheel = np.concatenate(wheel)
        self.scale = np.concatenate(scale)
        self.step_window = np.concatenate(step_window)
        self.pair_seg = np.concatenate(pair_seg)
        self.pair_step = np.concatenate(pair_step)
        self.pair_delta = np.concatenate(pair_delta).astype(float)
        self.point_seg = np.concatenate(seg_of_point)
        self.point_n = np.concatenate(n_of_point)
        self.point_t = (self.point_n * stride).astype(float)
        self.first_point = np.array(first_point)
        self.last_point = np.append(self.first_point[1:], n_points) - 1
        self.last_seg = np.array(last_seg)
        self.last_gap = np.array(last_gap, dtype=float)
        self.n_segments = n_segs
        self.n_max = int(self.point_n.max())


def alignment_response(
    modal: tuple[NDArray, NDArray, NDArray],
    d: ArrayLike,
    *,
    outputs: Sequence[str],
    grid: AlignmentGrid,
    fast_decay: float = 1e-3,
) -> AlignmentResponse:
    """Peak response of a stable discrete system to :class:`AlignmentCases` (module Notes).

    Parameters
    ----------
    modal : tuple
        ``(lambda, C V, V^-1 B)`` of the system at ``grid.dt``, the wheel inputs first in
        ``B`` (:attr:`rrvctl.ridecost.RideResponse.modal`).
    d : array_like, shape (n_outputs, >= n_wheels)
        Feedthrough (wheel columns first).
    outputs : sequence of str
        Names of the rows of ``C``.
    grid : AlignmentGrid
        The cases, speeds, wheels and sampling.
    fast_decay : float
        A mode whose transient falls below this fraction within ``grid.stride`` samples is
        not evaluated: its largest value, ``|C V| |V^-1 B gamma|``, is added to the peak
        instead.

    Returns
    -------
    AlignmentResponse
    """
    lam, r, q = (np.asarray(m) for m in modal)
    q = q[:, : grid.n_wheels]
    d = np.asarray(d, dtype=float)[:, : grid.n_wheels]
    if r.shape[0] != len(outputs):
        raise ParameterError(
            f"`C V` must have one row per output ({len(outputs)}); got {r.shape[0]}"
        )
    if lam.size and not np.max(np.abs(lam)) < 1.0:
        raise ParameterError("the system must be asymptotically stable for a peak response")
    one = 1.0 - lam
    alpha = 1.0 / one
    beta = -2.0 * alpha / one
    gamma = -(alpha + beta) / one
    # per wheel: the polynomial (j^2, j, 1) of each output (the quasi-static part)
    poly = np.stack(
        [(r @ (q * alpha[:, None])).real + d, (r @ (q * beta[:, None])).real,
         (r @ (q * gamma[:, None])).real],
    )  # fmt: skip  # (3, outputs, wheels)
    # the transients -Re(r @ (w lambda^j)): the modes that outlast a stride are carried, the
    # others (gone within a few samples) bounded by their largest value, |r| |w|
    weight = q * gamma[:, None]  # (modes, wheels)
    slow = np.abs(lam) ** grid.stride > fast_decay
    fast_bound = np.abs(r[:, ~slow]) @ np.abs(weight[~slow])  # (outputs, wheels)
    slow &= lam.imag >= 0.0  # of a complex pair, one mode counted twice
    lam_s, w_s = lam[slow], weight[slow]
    r_s = r[:, slow] * np.where(lam_s.imag > 0.0, 2.0, 1.0)
    log_lam = np.log(lam_s.astype(complex))
    table = np.exp(np.arange(grid.n_max + 1)[:, None] * (grid.stride * log_lam)[None, :])
    # per segment: the polynomial in t = k - start of the steps arrived, and the transients'
    # modal amplitudes at its start
    f, e, dl = grid.pair_step, grid.pair_seg, grid.pair_delta
    sc = grid.scale[f]
    p = poly[:, :, grid.wheel[f]] * sc  # (3, outputs, pairs)
    coef = np.zeros((3, grid.n_segments, len(outputs)))
    np.add.at(coef[0], e, p[0].T)
    np.add.at(coef[1], e, (p[1] + 2.0 * p[0] * dl).T)
    np.add.at(coef[2], e, (p[2] + p[1] * dl + p[0] * dl**2).T)
    amp = np.zeros((grid.n_segments, lam_s.size), dtype=complex)
    np.add.at(amp, e, (w_s[:, grid.wheel[f]] * sc).T * np.exp(dl[:, None] * log_lam[None, :]))
    seg, t = grid.point_seg, grid.point_t
    y = coef[0, seg] * (t**2)[:, None] + coef[1, seg] * t[:, None] + coef[2, seg]
    y -= ((amp[seg] * table[grid.point_n]) @ r_s.T).real
    ay = np.abs(y)
    peak = np.maximum.reduceat(ay, grid.first_point, axis=0)  # (windows, outputs)
    final = y[grid.last_point]
    # beyond the window: the final value plus the largest the transient can still reach
    left = (
        np.abs(amp[grid.last_seg] * np.exp(grid.last_gap[:, None] * log_lam.real)) @ np.abs(r_s).T
    )
    peak = np.maximum(peak, np.abs(final) + left)
    bound = np.zeros((len(grid.windows), len(outputs)))
    np.add.at(bound, grid.step_window, (fast_bound[:, grid.wheel] * np.abs(grid.scale)).T)
    peak += bound
    peaks = np.zeros((len(ALIGNMENT_CASES), len(grid.speeds), len(outputs)))
    for wi, (s_i, name) in enumerate(grid.windows):
        peaks[ALIGNMENT_CASES.index(name), s_i] = peak[wi]
    return AlignmentResponse(grid.speeds, ALIGNMENT_CASES, tuple(outputs), peaks)


def simulate_alignment(
    a: ArrayLike,
    b: ArrayLike,
    c: ArrayLike,
    d: ArrayLike,
    *,
    profile: VerticalCurves,
    speed: float,
    dt: float,
    wheel_positions: Sequence[float],
    duration: float,
) -> NDArray[np.float64]:
    """Time-step the discrete system over a track profile: the brute-force reference.

    The wheel inputs are the profile at the samples, each wheel's curvature changes moved to
    the nearest sample as :func:`alignment_response` does. Returns ``y``, shape
    (n_outputs, n_samples).
    """
    a, b, c, d = (np.asarray(m, dtype=float) for m in (a, b, c, d))
    x = np.asarray(wheel_positions, dtype=float)
    n = round(duration / dt) + 1
    k = np.arange(n)
    u = np.zeros((x.size, n))
    at, dk = profile.breaks()
    for s_j, dk_j in zip(at, dk, strict=True):
        for i in range(x.size):
            k0 = int(np.rint((s_j + x[0] - x[i]) / (speed * dt)))
            u[i] += dk_j * speed**2 * dt**2 / 2.0 * np.maximum(k - k0, 0) ** 2
    state = np.zeros(a.shape[0])
    y = np.empty((c.shape[0], n))
    bw, dw = b[:, : x.size], d[:, : x.size]
    for i in range(n):
        y[:, i] = c @ state + dw @ u[:, i]
        state = a @ state + bw @ u[:, i]
    return y
