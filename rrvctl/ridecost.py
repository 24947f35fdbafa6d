"""Ride cost of a sampled linear loop on a random track, without simulation.

Owns the ride cost of a sampled loop: weighted r.m.s. on a random track and the quasi-static
response to the design geometry, from the loop's matrices alone. Must not: build the loop (it
receives the discrete system from :mod:`rrvctl.digital`), tune, or simulate. Neighbours: the
weightings in :mod:`rrvctl.comfort`, the track spectra in :mod:`rrvctl.stochastic`, the loop
in :mod:`rrvctl.digital`.

For a stable discrete-time linear system (the sampled plant with its actuator, sensors and
digital controller, :mod:`rrvctl.digital`) whose first inputs are the irregularities under the
four wheels, :class:`RideCost` gives, at several speeds at once:

* the r.m.s. and the EN 12299 Wb- and ISO 2631-1 Wk-weighted r.m.s. of every output (car-body
  bounce and pitch accelerations, accelerations above the bogies, secondary strokes, actuator
  forces) for a stationary random track (:class:`~rrvctl.excitation.RandomProfile`, FRA or
  German spectrum), by frequency integration with the exact wheelbase delays;
* the quasi-static response to the track's design geometry (:class:`DesignGeometry`: a
  vertical curve, a gradient, a change of level), from the DC expansion of the same loop
  (:func:`quasi_static`).

:func:`reference_ride_cost` is the brute-force reference: one linear solve per frequency on a
grid eight times as fine in both spacings. The tests hold the fast evaluation within 1e-4
(relative) of it, and both within rounding of a discrete Lyapunov solution where the delays are
whole samples.

Notes
-----
Spectral integration. The track profile ``eta(x)`` of one-sided temporal PSD ``G_eta(f)``
[m^2/Hz] (:func:`rrvctl.stochastic.temporal_psd`) reaches wheel ``i`` delayed by
``tau_i = (x_1 - x_i) / V``. With ``H_i(z) = C (z I - A)^-1 B_i + D_i`` the response to wheel
``i`` and ``z = exp(j 2 pi f dt)``, an output's one-sided PSD is
``G_y(f) = |sum_i H_i(z) exp(-j 2 pi f tau_i)|^2 G_eta(f)`` and its weighted mean square
``integral |W(j 2 pi f)|^2 G_y(f) df`` with ``W`` the continuous weighting applied to the sampled
output (the band ends far below the Nyquist frequency). The integral is the composite Simpson
rule on the grid of :func:`rrvctl.stochastic.profile_grid` (logarithmic, with the step capped by
the wheelbase ripple ``V / L``), so the wheelbase delays are exact: no Pade approximation.

Fast evaluation. ``A = V diag(lambda) V^-1`` once per system; then
``H_i(z) = (C V) diag(1 / (z - lambda)) (V^-1 B_i) + D_i`` at every frequency of every speed
is a pair of matrix products. The modal form is checked against a direct solve at three
frequencies and replaced by direct solves if it is off by more than 1e-7 (relative), which
happens only for a nearly defective ``A``.

Quasi-static stroke. For a polynomial input ``u(t)`` a stable discrete system settles to
``y = F(0) u + F'(0) u' + F''(0) u'' / 2`` with ``F(s) = sum_i H_i(exp(s dt)) exp(-s tau_i)``
(the response to ``exp(s t)`` differentiated in ``s``; exact for sampled polynomials). A loop
that lets the car body follow the track's geometry has ``F(0) = 0`` for the stroke; one that
holds the car body at an absolute height has ``F(0) = -1``: its stroke grows with the change of
level.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .exceptions import ParameterError
from .excitation import RandomProfile

__all__ = [
    "HOLD_TOLERANCE",
    "KINDS",
    "DesignGeometry",
    "QuasiStatic",
    "RideCost",
    "RideResponse",
    "SpectralGrid",
    "quasi_static",
    "reference_ride_cost",
    "third_octaves",
]

KINDS = ("rms", "wb", "wk")
"""Metrics of every output: plain r.m.s., EN 12299 Wb-weighted, ISO 2631-1 Wk-weighted."""

_WEIGHTING_NAMES = {"wb": "wb", "wk": "wk"}
_MODAL_RTOL = 1e-7  # modal form against a direct solve, at the check frequencies
_REFERENCE_REFINEMENT = 8  # the reference grid is this many times finer in both spacings
_CHUNK = 512  # frequencies per batched solve


def third_octaves(low_hz: float, high_hz: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Base-10 third-octave bands (IEC 61260-1) whose centres lie in ``[low_hz, high_hz]``.

    Parameters
    ----------
    low_hz, high_hz : float
        Range of the band centres [Hz], ``0 < low_hz <= high_hz``.

    Returns
    -------
    centres : ndarray, shape (n,)
        Exact centres ``10^(k/10)`` [Hz] (nominal 0.5, 0.63, 0.8, 1, 1.25 ... of ISO 266).
    edges : ndarray, shape (n + 1,)
        Band edges ``10^((k -+ 1/2)/10)`` [Hz]; adjacent bands share an edge.
    """
    low, high = _positive("low_hz", low_hz, "Hz"), _positive("high_hz", high_hz, "Hz")
    if low > high:
        raise ParameterError(f"`low_hz` must not exceed `high_hz`; got {low:g} > {high:g}")
    k = np.arange(
        math.ceil(10.0 * math.log10(low) - 1e-9), math.floor(10.0 * math.log10(high) + 1e-9) + 1
    )
    if k.size == 0:
        raise ParameterError(f"no third-octave centre between {low:g} and {high:g} Hz")
    return 10.0 ** (k / 10.0), 10.0 ** ((np.append(k, k[-1] + 1) - 0.5) / 10.0)


def _positive(path: str, value: Any, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError(f"`{path}` must be a number [{unit}]; got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value <= 0.0:
        raise ParameterError(f"`{path}` must be finite and > 0 [{unit}]; got {value!r}")
    return value


def _speeds(speeds: Any) -> tuple[float, ...]:
    values = [speeds] if isinstance(speeds, int | float) else list(speeds)
    if not values:
        raise ParameterError("`speeds` must hold at least one speed [m/s]; got none")
    return tuple(_positive(f"speeds[{i}]", v, "m/s") for i, v in enumerate(values))


def _trapezoid_weights(f: NDArray[np.float64]) -> NDArray[np.float64]:
    """``sum_j w_j y_j`` is the trapezoidal integral of ``y`` on the grid ``f``."""
    df = np.diff(f)
    w = np.zeros_like(f)
    w[:-1] += 0.5 * df
    w[1:] += 0.5 * df
    return w


def _simpson_weights(f: NDArray[np.float64]) -> NDArray[np.float64]:
    """Composite Simpson weights on a non-uniform grid (``scipy.integrate.simpson``'s rule).

    Pairs of intervals get the integral of the interpolating parabola; with an odd number of
    intervals the last one takes the parabola through the last three points.
    """
    n = f.size
    if n < 3:
        return _trapezoid_weights(f)
    h = np.diff(f)
    w = np.zeros(n)
    last = n - 1 if (n - 1) % 2 == 0 else n - 2  # end of the paired part
    h0, h1 = h[0:last:2], h[1:last:2]
    span = h0 + h1
    w[0:last:2] += span / 6.0 * (2.0 - h1 / h0)
    w[1:last:2] += span**3 / (6.0 * h0 * h1)
    w[2 : last + 1 : 2] += span / 6.0 * (2.0 - h0 / h1)
    if last != n - 1:  # the odd last interval [f_-2, f_-1] on the parabola through f_-3 ...
        h0, h1 = h[-2], h[-1]
        w[-1] += (2.0 * h1**2 + 3.0 * h0 * h1) / (6.0 * (h0 + h1))
        w[-2] += (h1**2 + 3.0 * h0 * h1) / (6.0 * h0)
        w[-3] -= h1**3 / (6.0 * h0 * (h0 + h1))
    return w


_RULES = {"trapezoid": _trapezoid_weights, "simpson": _simpson_weights}


def _weighting_power(kind: str, freq_hz: NDArray[np.float64]) -> NDArray[np.float64]:
    """``|W(j 2 pi f)|^2`` of a weighting of :mod:`rrvctl.comfort` (1 for ``"rms"``)."""
    if kind == "rms":
        return np.ones_like(freq_hz)
    from .comfort import weighting

    tf = weighting(_WEIGHTING_NAMES[kind])
    return np.abs(np.asarray(tf(2j * np.pi * freq_hz), dtype=complex).ravel()) ** 2


# --------------------------------------------------------------------------------------------
# the integration grid


@dataclass(frozen=True, eq=False)
class SpectralGrid:
    """Frequencies, quadrature weights and wheelbase phases of every speed, stacked.

    Build it with :meth:`from_profile` (a random track) or :meth:`from_spectra` (any input
    PSD and weighting, e.g. for the tests).

    Parameters
    ----------
    freq_hz : ndarray, shape (m,)
        All frequencies of all speeds, speed after speed [Hz].
    speed_index : ndarray of int, shape (m,)
        The speed each frequency belongs to.
    speeds : tuple of float
        [m/s]
    weights : dict of str to ndarray, shape (m,)
        Per metric kind, ``quadrature weight x G_eta(f) x |W(f)|^2`` [m^2 x weighting^2]: the
        mean square of an output at a speed is ``sum weights |H|^2`` over that speed's points.
    phase : ndarray of complex, shape (m, n_wheels)
        ``exp(-j 2 pi f tau_i)`` at each point's speed.
    dt : float
        Sample time of the systems evaluated on it [s].
    """

    freq_hz: NDArray[np.float64]
    speed_index: NDArray[np.intp]
    speeds: tuple[float, ...]
    weights: Mapping[str, NDArray[np.float64]]
    phase: NDArray[np.complex128]
    dt: float
    description: Mapping[str, Any] = field(default_factory=dict)

    @property
    def z(self) -> NDArray[np.complex128]:
        """``exp(j 2 pi f dt)`` of every point."""
        return np.exp(2j * np.pi * self.freq_hz * self.dt)

    @property
    def n_points(self) -> int:
        """Number of frequencies over all speeds."""
        return int(self.freq_hz.size)

    def reduction_matrix(self, kinds: Sequence[str]) -> NDArray[np.float64]:
        """``(n_speeds * n_kinds, m)``: row ``s * n_kinds + k`` sums kind ``k`` at speed ``s``."""
        rows = np.zeros((len(self.speeds) * len(kinds), self.n_points))
        for s in range(len(self.speeds)):
            mask = self.speed_index == s
            for k, kind in enumerate(kinds):
                rows[s * len(kinds) + k, mask] = self.weights[kind][mask]
        return rows

    @classmethod
    def from_spectra(
        cls,
        freqs: Sequence[ArrayLike],
        input_psds: Sequence[ArrayLike],
        delays: Sequence[ArrayLike],
        *,
        speeds: Sequence[float],
        dt: float,
        weightings: Mapping[str, Callable[[NDArray[np.float64]], NDArray[np.float64]]],
        rule: str = "simpson",
    ) -> SpectralGrid:
        """A grid from explicit frequencies, input PSDs and delays per speed.

        Parameters
        ----------
        freqs : sequence of array_like
            Per speed, a strictly increasing grid [Hz] up to the Nyquist frequency.
        input_psds : sequence of array_like
            Per speed, the one-sided input PSD on it [m^2/Hz].
        delays : sequence of array_like
            Per speed, the delay of each wheel behind the leading one [s].
        speeds : sequence of float
            [m/s] (labels only).
        dt : float
            Sample time [s].
        weightings : dict of str to callable
            Per metric kind, ``f -> |W(f)|^2``.
        rule : {"simpson", "trapezoid"}
            Quadrature on each speed's grid: composite Simpson (default, error of the fourth
            order in the spacing) or the trapezoidal rule (second order; exact to rounding for
            a periodic integrand over a whole period, e.g. a discrete system up to Nyquist).
        """
        dt = _positive("dt", dt, "s")
        if rule not in _RULES:
            raise ParameterError(f"`rule` must be one of {', '.join(_RULES)}; got {rule!r}")
        if not len(freqs) == len(input_psds) == len(delays) == len(speeds):
            raise ParameterError(
                "`freqs`, `input_psds`, `delays` and `speeds` must have one entry per speed"
            )
        f_all, idx, phase = [], [], []
        weights: dict[str, list[NDArray[np.float64]]] = {k: [] for k in weightings}
        for s, (f, g, tau) in enumerate(zip(freqs, input_psds, delays, strict=True)):
            f = np.asarray(f, dtype=float)
            g = np.asarray(g, dtype=float)
            tau = np.asarray(tau, dtype=float)
            if f.ndim != 1 or f.size < 2 or np.any(np.diff(f) <= 0.0) or f[0] < 0.0:
                raise ParameterError(f"`freqs[{s}]` must be strictly increasing, >= 0 [Hz]")
            if f[-1] > 0.5 / dt * (1.0 + 1e-12):
                raise ParameterError(
                    f"`freqs[{s}]` must not exceed the Nyquist frequency {0.5 / dt:g} Hz; "
                    f"got {f[-1]:g}"
                )
            if g.shape != f.shape:
                raise ParameterError(f"`input_psds[{s}]` must have the shape of `freqs[{s}]`")
            base = _RULES[rule](f) * g
            for kind, power in weightings.items():
                weights[kind].append(base * np.asarray(power(f), dtype=float))
            f_all.append(f)
            idx.append(np.full(f.size, s, dtype=np.intp))
            phase.append(np.exp(-2j * np.pi * f[:, None] * tau[None, :]))
        return cls(
            freq_hz=np.concatenate(f_all),
            speed_index=np.concatenate(idx),
            speeds=tuple(float(v) for v in speeds),
            weights={k: np.concatenate(v) for k, v in weights.items()},
            phase=np.ascontiguousarray(np.concatenate(phase)),
            dt=dt,
        )

    @classmethod
    def from_profile(
        cls,
        profile: RandomProfile,
        speeds: float | Sequence[float],
        *,
        wheel_positions: Sequence[float],
        dt: float,
        band: tuple[float, float] | None = None,
        points_per_decade: int | None = None,
        points_per_ripple: int | None = None,
        kinds: Sequence[str] = KINDS,
        rule: str = "simpson",
    ) -> SpectralGrid:
        """The grid of a random track at ``speeds``.

        Parameters
        ----------
        profile : RandomProfile
            Only its PSD and band are used.
        speeds : float or sequence of float
            [m/s]
        wheel_positions : sequence of float
            Longitudinal wheel positions, leading wheel first [m].
        dt : float
            Sample time [s].
        band, points_per_decade, points_per_ripple
            As in :func:`rrvctl.stochastic.frequency_grid` (its defaults when None).
        kinds : sequence of str
            Metric kinds (:data:`KINDS`).
        rule : {"simpson", "trapezoid"}
            Quadrature (:meth:`from_spectra`).
        """
        from .stochastic import DEFAULT_BAND, profile_grid, temporal_psd

        if not isinstance(profile, RandomProfile):
            raise ParameterError(
                f"`profile` must be a RandomProfile (fra or german spectrum); got {profile!r}"
            )
        unknown = [k for k in kinds if k not in KINDS]
        if unknown:
            raise ParameterError(f"unknown metric kind {unknown[0]!r}; valid: {', '.join(KINDS)}")
        v_all = _speeds(speeds)
        x = np.asarray(wheel_positions, dtype=float)
        if x.ndim != 1 or x.size < 2 or np.any(np.diff(x) >= 0.0):
            raise ParameterError(
                "`wheel_positions` must be >= 2 positions, leading wheel first and decreasing "
                f"[m]; got {list(np.atleast_1d(x))}"
            )
        options: dict[str, Any] = {"band": band or DEFAULT_BAND}
        if points_per_decade is not None:
            options["points_per_decade"] = points_per_decade
        if points_per_ripple is not None:
            options["points_per_ripple"] = points_per_ripple
        freqs = [profile_grid(profile, v, wheelbase=float(x[0] - x[-1]), **options) for v in v_all]
        grid = cls.from_spectra(
            freqs,
            [temporal_psd(profile, f, v) for f, v in zip(freqs, v_all, strict=True)],
            [(x[0] - x) / v for v in v_all],
            speeds=v_all,
            dt=dt,
            weightings={k: (lambda f, k=k: _weighting_power(k, f)) for k in kinds},
            rule=rule,
        )
        description = {
            "profile": {k: val for k, val in profile.describe().items() if k != "seed"},
            "band_hz": list(options["band"]),
            "wheel_positions_m": x.tolist(),
        }
        return cls(**{**grid.__dict__, "description": description})


# --------------------------------------------------------------------------------------------
# frequency responses


def _arrays(a: Any, b: Any, c: Any, d: Any, n_wheels: int) -> tuple[NDArray, ...]:
    a = np.atleast_2d(np.asarray(a, dtype=float))
    b = np.atleast_2d(np.asarray(b, dtype=float))
    c = np.atleast_2d(np.asarray(c, dtype=float))
    d = np.atleast_2d(np.asarray(d, dtype=float))
    n = a.shape[0]
    if (
        a.shape != (n, n)
        or b.shape[0] != n
        or c.shape[1] != n
        or d.shape != (c.shape[0], b.shape[1])
    ):
        raise ParameterError(
            f"inconsistent state-space shapes: A {a.shape}, B {b.shape}, C {c.shape}, D {d.shape}"
        )
    if b.shape[1] < n_wheels:
        raise ParameterError(
            f"the system needs >= {n_wheels} inputs (the wheel irregularities first); got "
            f"{b.shape[1]}"
        )
    return a, b[:, :n_wheels], c, d[:, :n_wheels]


def _direct_response(a, b, c, d, z, phase) -> NDArray[np.complex128]:
    """``sum_i H_i(z) phase_i`` by one batched solve per chunk of frequencies: (m, p)."""
    n = a.shape[0]
    out = np.empty((z.size, c.shape[0]), dtype=complex)
    eye = np.eye(n)
    for start in range(0, z.size, _CHUNK):
        sl = slice(start, start + _CHUNK)
        rhs = b[None, :, :] @ phase[sl, :, None]  # (k, n, 1): wheelbase-combined input
        mats = z[sl, None, None] * eye[None] - a[None]
        x = np.linalg.solve(mats, rhs)[..., 0]
        out[sl] = x @ c.T + phase[sl] @ d.T
    return out


def _modal_response(a, b, c, d, z, phase, lam, vec):
    """The same by the eigendecomposition, and the modal form ``(lambda, C V, V^-1 B)``; None
    if it fails the check against direct solves."""
    try:
        q = np.linalg.solve(vec, b.astype(complex))
    except np.linalg.LinAlgError:
        return None
    r = c @ vec
    h = ((phase @ q.T) / (z[:, None] - lam[None, :])) @ r.T + phase @ d.T
    check = np.unique(np.linspace(0, z.size - 1, 3).astype(int))
    ref = _direct_response(a, b, c, d, z[check], phase[check])
    scale = np.max(np.abs(ref)) + np.finfo(float).tiny
    if not np.all(np.isfinite(h)) or np.max(np.abs(h[check] - ref)) > _MODAL_RTOL * scale:
        return None
    return h, (lam, r, q)


def _output_index(outputs: tuple[str, ...], name: str) -> int:
    """Position of the output ``name`` in ``outputs``; an unknown name lists the valid ones."""
    try:
        return outputs.index(name)
    except ValueError:
        raise ParameterError(f"unknown output {name!r}; valid: {', '.join(outputs)}") from None


@dataclass(frozen=True, eq=False)
class RideResponse:
    """Stationary r.m.s. values of every output at every speed (:meth:`RideCost.evaluate`).

    Parameters
    ----------
    speeds : tuple of float
        [m/s]
    outputs : tuple of str
        Output names.
    kinds : tuple of str
        Metric kinds (:data:`KINDS`).
    mean_square : ndarray, shape (n_speeds, n_kinds, n_outputs)
        Mean squares [unit^2].
    spectral_radius : float
        Largest ``|eigenvalue|`` of the system's ``A`` (< 1).
    method : {"modal", "direct"}
        How the frequency responses were computed.
    modal : tuple, optional
        ``(lambda, C V, V^-1 B)`` of the checked modal form (``method="modal"``), for
        :func:`quasi_static` to reuse.
    """

    speeds: tuple[float, ...]
    outputs: tuple[str, ...]
    kinds: tuple[str, ...]
    mean_square: NDArray[np.float64]
    spectral_radius: float
    method: str
    modal: tuple[NDArray, NDArray, NDArray] | None = field(default=None, repr=False)

    def _output(self, name: str) -> int:
        return _output_index(self.outputs, name)

    def rms(self, name: str, kind: str = "rms") -> NDArray[np.float64]:
        """R.m.s. of output ``name`` at every speed [unit], ``kind`` of :data:`KINDS`."""
        if kind not in self.kinds:
            raise ParameterError(f"unknown metric kind {kind!r}; valid: {', '.join(self.kinds)}")
        return np.sqrt(self.mean_square[:, self.kinds.index(kind), self._output(name)])

    def as_dict(self) -> dict[str, Any]:
        """``{"speeds_m_per_s": [...], "<kind>": {output: [per speed]}}``."""
        out: dict[str, Any] = {"speeds_m_per_s": list(self.speeds)}
        for kind in self.kinds:
            out[kind] = {name: self.rms(name, kind).tolist() for name in self.outputs}
        return out


def _stable_eig(a: NDArray) -> tuple[NDArray, NDArray, float]:
    lam, vec = np.linalg.eig(a)
    radius = float(np.max(np.abs(lam))) if lam.size else 0.0
    if not radius < 1.0:
        raise ParameterError(
            f"the loop is not asymptotically stable (spectral radius {radius:.6g} >= 1): no "
            "stationary response to a random track"
        )
    return lam, vec, radius


class RideCost:
    """Stationary response of sampled linear systems on a random track, several speeds at once.

    Parameters
    ----------
    grid : SpectralGrid
        Frequencies, weights and delays (:meth:`SpectralGrid.from_profile`).
    outputs : sequence of str
        Names of the outputs of the systems to evaluate (their rows of ``C``).

    Notes
    -----
    See the module Notes. One evaluation costs an eigendecomposition of ``A`` and two complex
    matrix products of the size (points x states x outputs): a few milliseconds for ~50 states,
    five speeds and eight outputs.
    """

    def __init__(self, grid: SpectralGrid, outputs: Sequence[str]) -> None:
        if not isinstance(grid, SpectralGrid):
            raise ParameterError(f"`grid` must be a SpectralGrid; got {grid!r}")
        self.grid = grid
        self.outputs = tuple(outputs)
        self.kinds = tuple(grid.weights)
        self._reduce = grid.reduction_matrix(self.kinds)
        self._z = grid.z
        self._n_wheels = grid.phase.shape[1]

    def evaluate(self, a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike) -> RideResponse:
        """Mean squares of every output at every speed for ``x+ = A x + B eta, y = C x + D eta``.

        Parameters
        ----------
        a, b, c, d : array_like
            The discrete system at ``grid.dt``; the first ``n_wheels`` columns of ``B`` and
            ``D`` are the wheel irregularities [m], leading wheel first (more columns are
            ignored); ``C`` has one row per name of ``outputs``.

        Raises
        ------
        ParameterError
            Inconsistent shapes, or ``A`` not asymptotically stable.
        """
        h, modal, radius = self._response(a, b, c, d)
        method = "direct" if modal is None else "modal"
        power = h.real**2 + h.imag**2
        ms = (self._reduce @ power).reshape(len(self.grid.speeds), len(self.kinds), -1)
        return RideResponse(self.grid.speeds, self.outputs, self.kinds, ms, radius, method, modal)

    def frequency_response(
        self, a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike
    ) -> NDArray[np.complex128]:
        """``sum_i H_i(z) exp(-j 2 pi f tau_i)`` at every point of the grid: (points, outputs).

        The response of each output to the profile at the leading wheel, the wheelbase delays
        exact, computed as in :meth:`evaluate` (modal form, checked against direct solves);
        times the input PSD it is the output's one-sided PSD at that point's speed
        (``grid.freq_hz``, ``grid.speed_index``) [unit/m].
        """
        return self._response(a, b, c, d)[0]

    def band_mean_square(
        self,
        a: ArrayLike,
        b: ArrayLike,
        c: ArrayLike,
        d: ArrayLike,
        edges_hz: ArrayLike,
        kind: str = "rms",
    ) -> NDArray[np.float64]:
        """Mean squares of every output in frequency bands, at every speed.

        Each point of the grid falls in the band ``edges_hz[j] <= f < edges_hz[j + 1]``
        with its quadrature weight, so bands that cover the grid sum to :meth:`evaluate`'s
        mean square.

        Parameters
        ----------
        a, b, c, d : array_like
            As in :meth:`evaluate`.
        edges_hz : array_like
            Strictly increasing band edges [Hz] (e.g. third octaves, :func:`third_octaves`).
        kind : str
            Metric kind of the grid (``"rms"``, ``"wb"`` ...).

        Returns
        -------
        ndarray, shape (n_speeds, n_bands, n_outputs)
            [unit^2]
        """
        if kind not in self.kinds:
            raise ParameterError(f"unknown metric kind {kind!r}; valid: {', '.join(self.kinds)}")
        edges = np.asarray(edges_hz, dtype=float)
        if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0.0):
            raise ParameterError("`edges_hz` must be strictly increasing, at least two [Hz]")
        h = self.frequency_response(a, b, c, d)
        weighted = self.grid.weights[kind][:, None] * (h.real**2 + h.imag**2)
        band = np.searchsorted(edges, self.grid.freq_hz, side="right") - 1
        inside = (band >= 0) & (band < edges.size - 1)
        out = np.zeros((len(self.grid.speeds), edges.size - 1, len(self.outputs)))
        np.add.at(out, (self.grid.speed_index[inside], band[inside]), weighted[inside])
        return out

    def _response(
        self, a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike
    ) -> tuple[NDArray[np.complex128], tuple[NDArray, NDArray, NDArray] | None, float]:
        """The checked system's response on the grid, as :meth:`evaluate` describes it.

        Returns
        -------
        h : ndarray, shape (points, outputs), complex
            :meth:`frequency_response` [unit/m].
        modal : tuple or None
            ``(lambda, C V, V^-1 B)`` of the checked modal form; None where the direct solves
            were used.
        radius : float
            Spectral radius of ``A`` (< 1).
        """
        a, b, c, d = _arrays(a, b, c, d, self._n_wheels)
        if c.shape[0] != len(self.outputs):
            raise ParameterError(
                f"`C` must have one row per output ({len(self.outputs)}); got {c.shape[0]}"
            )
        lam, vec, radius = _stable_eig(a)
        found = _modal_response(a, b, c, d, self._z, self.grid.phase, lam, vec)
        if found is None:
            return _direct_response(a, b, c, d, self._z, self.grid.phase), None, radius
        h, modal = found
        return h, modal, radius

    def evaluate_system(self, sys: Any) -> RideResponse:
        """:meth:`evaluate` of a discrete python-control ``StateSpace`` (its ``dt`` checked)."""
        dt = getattr(sys, "dt", None)
        if not isinstance(dt, int | float) or isinstance(dt, bool) or dt <= 0:
            raise ParameterError(f"the system must be discrete time; got dt = {dt!r}")
        if not math.isclose(float(dt), self.grid.dt, rel_tol=1e-12):
            raise ParameterError(
                f"the system's dt = {dt:g} s differs from the grid's {self.grid.dt:g} s"
            )
        return self.evaluate(sys.A, sys.B, sys.C, sys.D)


def reference_ride_cost(
    profile: RandomProfile,
    speeds: float | Sequence[float],
    a: ArrayLike,
    b: ArrayLike,
    c: ArrayLike,
    d: ArrayLike,
    *,
    outputs: Sequence[str],
    wheel_positions: Sequence[float],
    dt: float,
    band: tuple[float, float] | None = None,
    refinement: int = _REFERENCE_REFINEMENT,
    kinds: Sequence[str] = KINDS,
) -> RideResponse:
    """Brute-force reference of :meth:`RideCost.evaluate` on the default grid.

    A direct linear solve ``(z I - A) X = B`` at every frequency (no eigendecomposition) and
    the trapezoidal rule (not Simpson's, so the two share no quadrature) on a grid
    ``refinement`` times finer in both spacings (points per decade and per wheelbase ripple)
    than the default: its error, of the second order in the spacing, is ``refinement^2`` (64)
    times smaller than the trapezoidal rule's on the default grid. ``kinds`` are the metric
    kinds to compute (:data:`KINDS`).
    """
    from .stochastic import _POINTS_PER_DECADE, _POINTS_PER_RIPPLE

    if isinstance(refinement, bool) or not isinstance(refinement, int) or refinement < 1:
        raise ParameterError(f"`refinement` must be an integer >= 1; got {refinement!r}")
    grid = SpectralGrid.from_profile(
        profile,
        speeds,
        wheel_positions=wheel_positions,
        dt=dt,
        band=band,
        points_per_decade=_POINTS_PER_DECADE * refinement,
        points_per_ripple=_POINTS_PER_RIPPLE * refinement,
        rule="trapezoid",
        kinds=kinds,
    )
    a, b, c, d = _arrays(a, b, c, d, grid.phase.shape[1])
    _, _, radius = _stable_eig(a)
    h = _direct_response(a, b, c, d, grid.z, grid.phase)
    kinds = tuple(grid.weights)
    ms = (grid.reduction_matrix(kinds) @ (h.real**2 + h.imag**2)).reshape(
        len(grid.speeds), len(kinds), -1
    )
    return RideResponse(grid.speeds, tuple(outputs), kinds, ms, radius, "direct")


# --------------------------------------------------------------------------------------------
# quasi-static response to the design geometry


@dataclass(frozen=True)
class DesignGeometry:
    """The track's design geometry that the suspension must follow quasi-statically.

    Parameters
    ----------
    vertical_curve_radius : float
        Radius ``R`` of a vertical curve (crest or sag) [m]: track acceleration ``V^2 / R``.
        2000 m is the usual minimum on main lines (EN 13803 gives 2000 m as the normal limit
        for speeds up to about 160 km/h; smaller radii on sidings).
    gradient : float
        Gradient ``g`` [-]: track vertical speed ``g V``. 0.025 (25 per mille), a steep main
        line.
    level_change : float
        Change of track level over a gradient [m]: what a loop holding the car body at an
        absolute height turns into stroke (1 m: 40 m of the 25 per mille gradient).
    """

    vertical_curve_radius: float = 2000.0
    gradient: float = 0.025
    level_change: float = 1.0

    def __post_init__(self) -> None:
        _positive("vertical_curve_radius", self.vertical_curve_radius, "m")
        _positive("gradient", self.gradient, "-")
        _positive("level_change", self.level_change, "m")

    def as_dict(self) -> dict[str, float]:
        """``{"vertical_curve_radius_m", "gradient", "level_change_m"}``."""
        return {
            "vertical_curve_radius_m": self.vertical_curve_radius,
            "gradient": self.gradient,
            "level_change_m": self.level_change,
        }


HOLD_TOLERANCE = 1e-6
"""``|F(0)|`` within this of 1 means the loop holds an absolute height
(:meth:`QuasiStatic.holds_level`): integral action on the absolute height gives ``F(0) = -1``
to rounding; a loop that follows the track gives 0."""


@dataclass(frozen=True, eq=False)
class QuasiStatic:
    """DC expansion ``F(0), F'(0), F''(0)`` of the response to the track at every speed.

    Parameters
    ----------
    speeds, outputs : tuple
        As in :class:`RideResponse`.
    f0, f1, f2 : ndarray, shape (n_speeds, n_outputs)
        ``F(0)`` [unit/m], ``F'(0)`` [unit s/m], ``F''(0)`` [unit s^2/m] of
        ``F(s) = sum_i H_i(exp(s dt)) exp(-s tau_i)``.
    geometry : DesignGeometry
    """

    speeds: tuple[float, ...]
    outputs: tuple[str, ...]
    f0: NDArray[np.float64]
    f1: NDArray[np.float64]
    f2: NDArray[np.float64]
    geometry: DesignGeometry

    def _output(self, name: str) -> int:
        return _output_index(self.outputs, name)

    def level(self, name: str) -> NDArray[np.float64]:
        """Steady response to a change of level ``level_change``: ``F(0) dh`` [unit]."""
        return self.f0[:, self._output(name)] * self.geometry.level_change

    def gradient(self, name: str) -> NDArray[np.float64]:
        """Steady offset on a constant gradient beyond the level term: ``F'(0) g V`` [unit]."""
        v = np.asarray(self.speeds)
        return self.f1[:, self._output(name)] * self.geometry.gradient * v

    def curve(self, name: str) -> NDArray[np.float64]:
        """Steady offset on a vertical curve: ``F''(0) / 2 V^2 / R`` [unit]."""
        v = np.asarray(self.speeds)
        return 0.5 * self.f2[:, self._output(name)] * v**2 / self.geometry.vertical_curve_radius

    def holds_level(self, name: str, *, tol: float = HOLD_TOLERANCE) -> bool:
        """Whether the loop holds an absolute height: ``|F(0)| >= 1 - tol`` for ``name``.

        A stroke with ``F(0) = -1`` takes up every change of track level (a controller with
        integral action on the absolute car-body height): on a constant gradient it grows
        without bound, and its steady "offsets" :meth:`gradient` and :meth:`curve` are those of
        the loop's slowest poles (hundreds of metres for the paper's tuned PID), no limit the
        suspension meets. A loop that lets the car body follow the track has ``F(0) = 0``.
        """
        return bool(np.all(np.abs(self.f0[:, self._output(name)]) >= 1.0 - tol))

    def bound(self, name: str) -> NDArray[np.float64]:
        """``|level| + |gradient| + |curve|`` at every speed [unit]: the largest quasi-static
        value over a vertical curve joining level track to the gradient (the three terms
        cannot exceed their sum)."""
        return np.abs(self.level(name)) + np.abs(self.gradient(name)) + np.abs(self.curve(name))

    def as_dict(self) -> dict[str, Any]:
        """Per output, per speed: ``level``, ``gradient``, ``curve`` and ``bound``."""
        return {
            "speeds_m_per_s": list(self.speeds),
            "geometry": self.geometry.as_dict(),
            "outputs": {
                name: {
                    "level": self.level(name).tolist(),
                    "gradient": self.gradient(name).tolist(),
                    "curve": self.curve(name).tolist(),
                    "bound": self.bound(name).tolist(),
                }
                for name in self.outputs
            },
        }


def quasi_static(
    a: ArrayLike,
    b: ArrayLike,
    c: ArrayLike,
    d: ArrayLike,
    *,
    outputs: Sequence[str],
    dt: float,
    speeds: float | Sequence[float],
    wheel_positions: Sequence[float],
    geometry: DesignGeometry | None = None,
    check_stability: bool = True,
    modal: tuple[NDArray, NDArray, NDArray] | None = None,
) -> QuasiStatic:
    """Quasi-static response of a stable discrete system to the track's design geometry.

    Parameters
    ----------
    a, b, c, d : array_like
        The discrete system at ``dt`` (wheel irregularities first in ``B`` and ``D``).
    outputs : sequence of str
        Names of the rows of ``C``.
    dt : float
        [s]
    speeds : float or sequence of float
        [m/s]
    wheel_positions : sequence of float
        Leading wheel first [m].
    geometry : DesignGeometry, optional
    check_stability : bool
        Check that ``A`` is asymptotically stable first (an eigenvalue problem); only a
        caller that has checked it already should skip it.
    modal : tuple, optional
        ``(lambda, C V, V^-1 B)`` of the same system (:attr:`RideResponse.modal`): the
        expansion is then ``H^(k)(1)`` from the modal form, without a new factorisation.

    Returns
    -------
    QuasiStatic

    Notes
    -----
    With ``X_k = (I - A)^-k B``: ``H(1) = C X_1 + D``, ``H'(1) = -C X_2``,
    ``H''(1) = 2 C X_3``; ``z = exp(s dt)`` gives ``dH/ds = H'(1) dt`` and
    ``d^2H/ds^2 = (H''(1) + H'(1)) dt^2`` at ``s = 0``, and the delay ``exp(-s tau)`` adds
    ``F' = H_s' - tau H``, ``F'' = H_s'' - 2 tau H_s' + tau^2 H``.
    """
    geometry = geometry or DesignGeometry()
    dt = _positive("dt", dt, "s")
    v_all = np.asarray(_speeds(speeds))
    x = np.asarray(wheel_positions, dtype=float)
    a, b, c, d = _arrays(a, b, c, d, x.size)
    if c.shape[0] != len(outputs):
        raise ParameterError(f"`C` must have one row per output ({len(outputs)}); got {c.shape[0]}")
    if check_stability:
        _stable_eig(a)
    if modal is not None:
        lam, r, q = modal
        w = 1.0 / (1.0 - lam)  # H^(k)(1) = (-1)^k k! C V diag((1 - lambda)^-(k+1)) V^-1 B
        h0 = ((r * w) @ q).real + d
        h1 = -((r * w**2) @ q).real
        h2 = 2.0 * ((r * w**3) @ q).real
    else:
        import scipy.linalg as sla

        lu = sla.lu_factor(np.eye(a.shape[0]) - a)
        x1 = sla.lu_solve(lu, b)
        x2 = sla.lu_solve(lu, x1)
        x3 = sla.lu_solve(lu, x2)
        h0 = c @ x1 + d  # (p, w)
        h1 = -(c @ x2)
        h2 = 2.0 * (c @ x3)
    hs1 = h1 * dt
    hs2 = (h2 + h1) * dt**2
    tau = (x[0] - x)[None, :] / v_all[:, None]  # (speeds, wheels)
    f0 = np.repeat(h0.sum(axis=1)[None, :], v_all.size, axis=0)
    f1 = hs1.sum(axis=1)[None, :] - tau @ h0.T
    f2 = hs2.sum(axis=1)[None, :] - 2.0 * tau @ hs1.T + (tau**2) @ h0.T
    return QuasiStatic(tuple(v_all.tolist()), tuple(outputs), f0, f1, f2, geometry)
