"""Frequency responses computed in second-order sparse form.

For each frequency the linear Eq. (2) of :mod:`rrvctl.linear` gives
``(K_L - omega^2 M + j omega C) Q = F`` with one sparse complex LU per frequency, never forming
the dense state matrix: the same numbers as ``C (j omega I - A)^-1 B + D`` of the StateSpace,
much faster for the FE track.

Wheelbase filtering: with the vehicle at the track centre one track profile passes under all
wheels, wheel ``i`` ``tau_i = (x_1 - x_i) / V`` later than the leading one. The response to the
profile (input ``track.profile``, at the leading wheel) is ``sum_i H_i(j omega) e^(-j omega
tau_i)``, with the delays applied exactly (python-control itself only offers Pade approximants).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import control as ct
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import ArrayLike, NDArray

from .exceptions import ParameterError
from .linear import ACTUATOR_INPUTS, IRREGULARITY_INPUTS, linear_outputs
from .model.coupled import CoupledModel
from .model.track import track_matrices
from .parameters import Parameters, Track
from .signals import canonical_name, control_names

__all__ = [
    "CARBODY_BAND_HZ",
    "PROFILE_INPUT",
    "Receptance",
    "frequency_response",
    "receptance",
    "refined_peak",
    "wheel_delays",
]

CARBODY_BAND_HZ = (0.1, 4.0)
"""Frequency band of the car-body modes [Hz] (bounce and pitch near 1.1 Hz on the default
preset; the bogies are near 8.5 Hz, the wheelsets on the elastic track near 41 Hz): where a
secondary suspension acts on ride comfort, and where its peak reduction is read."""

PROFILE_INPUT = "track.profile"

PEAK_REFINE_POINTS = 11
"""Log-spaced frequencies of each zoom of :func:`refined_peak`."""

PEAK_ZOOMS = 3
"""Zooms of :func:`refined_peak`: between the two grid neighbours of a grid maximum, then
between the neighbours of the best point of the last zoom; each divides the spacing by 5
(a 12 % grid step to 0.1 %: a resonance of 5 % damping within 1e-5 of its peak)."""

PEAK_CANDIDATES = 4
"""Local maxima of the grid that :func:`refined_peak` refines (the largest first): a sharp
resonance the grid straddles can show below a broader one."""


def refined_peak(
    magnitude_at: Callable[[NDArray[np.float64]], NDArray[np.float64]],
    freq_hz: ArrayLike,
    magnitude: ArrayLike,
    band: tuple[float, float],
    *,
    candidates: int = PEAK_CANDIDATES,
) -> tuple[float, float]:
    """The peak of ``|H|`` in ``band``, refined between the grid points so that it does not
    depend on the grid.

    Parameters
    ----------
    magnitude_at : callable
        Frequencies [Hz] -> ``|H|`` there (the same response as ``magnitude``).
    freq_hz, magnitude : array_like
        The grid [Hz], increasing, and ``|H|`` on it.
    band : (float, float)
        [Hz]; the peak is sought between the grid points inside it.
    candidates : int
        How many of the grid's local maxima in the band (the largest first) are refined.

    Returns
    -------
    (float, float)
        The peak ``|H|`` and its frequency [Hz]; NaN, NaN when no grid point is in ``band``.

    Notes
    -----
    Each candidate is refined by :data:`PEAK_ZOOMS` zooms of :data:`PEAK_REFINE_POINTS` points
    between the neighbours of the best point so far, within the band's grid points. A
    resonance narrower than the grid spacing that leaves no local maximum on the grid is not
    found: refine the grid.
    """
    f = np.asarray(freq_hz, dtype=float)
    mag = np.asarray(magnitude, dtype=float)
    inside = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    if inside.size == 0:
        return float("nan"), float("nan")
    m = mag[inside]
    left = np.concatenate(([True], m[1:] >= m[:-1]))
    right = np.concatenate((m[:-1] >= m[1:], [True]))
    local = inside[left & right]
    local = local[np.argsort(mag[local])[::-1][:candidates]]
    best, at = float(mag[local[0]]), float(f[local[0]])
    for i in local:
        a, b = f[max(i - 1, inside[0])], f[min(i + 1, inside[-1])]
        for _ in range(PEAK_ZOOMS):
            if not b > a:
                break
            points = np.geomspace(a, b, PEAK_REFINE_POINTS)
            values = np.asarray(magnitude_at(points), dtype=float)
            j = int(np.argmax(values))
            if values[j] > best:
                best, at = float(values[j]), float(points[j])
            a, b = points[max(j - 1, 0)], points[min(j + 1, len(points) - 1)]
    return best, at


def wheel_delays(model: CoupledModel, speed: float) -> NDArray[np.float64]:
    """Delay of each wheel behind the leading one on a common profile [s]."""
    if not speed > 0.0:
        raise ParameterError(f"`speed` must be > 0 [m/s]; got {speed}")
    x = np.asarray(model.params.vehicle.wheel_positions)
    return (x[0] - x) / speed


def _solve_frequencies(model: CoupledModel, omega: NDArray[np.float64], forces: NDArray) -> NDArray:
    """Displacement amplitudes ``Q`` (n_freq, n_dof, n_in) for force columns ``forces``."""
    mass = sp.csc_array(model.mass, dtype=complex)
    damping = sp.csc_array(model.damping, dtype=complex)
    stiffness = sp.csc_array(model.linear_stiffness, dtype=complex)
    out = np.empty((len(omega), model.n_dof, forces.shape[1]), dtype=complex)
    for k, w in enumerate(omega):
        dynamic = stiffness - (w * w) * mass + (1j * w) * damping
        out[k] = spla.splu(sp.csc_array(dynamic)).solve(forces.astype(complex))
    return out


def frequency_response(
    model: CoupledModel,
    omega: ArrayLike,
    *,
    inputs: Sequence[str] | None = None,
    outputs: Sequence[str] | None = None,
    speed: float | None = None,
) -> ct.FrequencyResponseData:
    """Frequency response of the linearised model at ``omega`` [rad/s].

    Parameters
    ----------
    model : CoupledModel
    omega : array_like
        Angular frequencies [rad/s], > 0.
    inputs : sequence of str, optional
        Any of ``contact1.irregularity`` ... ``contact4.irregularity``, ``actuator.front``,
        ``actuator.rear`` and ``track.profile`` (needs ``speed``). Default: all but the profile.
    outputs : sequence of str, optional
        Names of :func:`rrvctl.linear.linearize`'s outputs (default all).
    speed : float, optional
        Vehicle speed [m/s] for the ``track.profile`` input.

    Returns
    -------
    control.FrequencyResponseData
        With named (underscore-spelt) inputs and outputs, as python-control's own
        ``frequency_response`` returns.
    """
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    if omega.ndim != 1 or np.any(~np.isfinite(omega)) or np.any(omega <= 0):
        raise ParameterError("`omega` must be a 1-D array of finite frequencies > 0 [rad/s]")
    valid_inputs = [*IRREGULARITY_INPUTS, *ACTUATOR_INPUTS, PROFILE_INPUT]
    chosen_in = [
        canonical_name(name, valid_inputs, what="input")
        for name in (inputs or [*IRREGULARITY_INPUTS, *ACTUATOR_INPUTS])
    ]
    out = linear_outputs(model)
    chosen_out = [canonical_name(o, out.names, what="output") for o in (outputs or out.names)]
    rows = [out.names.index(o) for o in chosen_out]
    c_q, c_v = out.c_q[rows], out.c_v[rows]
    d_all = np.hstack([out.d_eta, out.d_act])[rows]
    forces = np.hstack([model.irregularity_map, model.actuator_map])
    q = _solve_frequencies(model, omega, forces)
    # H[k] = (C_q + j w C_v) Q[k] + D, shape (n_freq, n_out, 6)
    h = np.einsum("od,kdi->koi", c_q, q) + 1j * omega[:, None, None] * np.einsum(
        "od,kdi->koi", c_v, q
    )
    h += d_all[None]
    columns = []
    for name in chosen_in:
        if name == PROFILE_INPUT:
            if speed is None:
                raise ParameterError("the `track.profile` input needs `speed` [m/s]")
            phase = np.exp(-1j * omega[:, None] * wheel_delays(model, speed)[None, :])
            columns.append(np.einsum("koi,ki->ko", h[:, :, :4], phase))
        else:
            columns.append(h[:, :, valid_inputs.index(name)])
    response = np.stack(columns, axis=-1)  # (n_freq, n_out, n_in)
    return ct.frd(
        np.transpose(response, (1, 2, 0)),
        omega,
        inputs=control_names(chosen_in),
        outputs=control_names(chosen_out),
        name=f"{model.params.name}_{model.track_kind}",
    )


@dataclass(frozen=True)
class Receptance:
    """Direct vertical receptance of the track alone at a rail-top point.

    Attributes
    ----------
    freq_hz : ndarray
        [Hz]
    receptance : ndarray of complex
        Rail displacement per unit force [m/N].
    static_stiffness : float
        Force per unit static deflection at the point [N/m].
    position : float
        Along the rail [m].
    at : str
        ``"sleeper"`` or ``"midspan"``.
    """

    freq_hz: NDArray[np.float64]
    receptance: NDArray[np.complex128]
    static_stiffness: float
    position: float
    at: str

    @property
    def magnitude(self) -> NDArray[np.float64]:
        """``|receptance|`` [m/N]."""
        return np.abs(self.receptance)

    def as_dict(self) -> dict:
        """JSON-friendly ``{"freq_hz", "magnitude_m_per_n", "static_stiffness_n_per_m", ...}``."""
        return {
            "freq_hz": self.freq_hz.tolist(),
            "magnitude_m_per_n": self.magnitude.tolist(),
            "phase_deg": np.degrees(np.angle(self.receptance)).tolist(),
            "static_stiffness_n_per_m": self.static_stiffness,
            "position_m": self.position,
            "at": self.at,
        }

    def plot(self, ax=None):
        """Magnitude plot; see :func:`rrvctl.plots.plot_receptance`."""
        from .plots import plot_receptance

        return plot_receptance(self, ax=ax)


def receptance(
    params: Parameters | Track,
    freq_hz: ArrayLike | None = None,
    *,
    at: str = "sleeper",
) -> Receptance:
    """Direct receptance of the track at the rail top near its centre.

    Parameters
    ----------
    params : Parameters or Track
        The track alone (:func:`rrvctl.presets.load_track` reads a track file), or a full
        parameter set of which only ``params.track`` is used.
    freq_hz : array_like, optional
        Frequencies [Hz]; default 400 points log-spaced over 5 Hz - 3 kHz.
    at : {"sleeper", "midspan"}
        Over the sleeper nearest the track centre, or midway between it and the next.

    Returns
    -------
    Receptance
    """
    if at not in ("sleeper", "midspan"):
        raise ParameterError(f"`at` must be 'sleeper' or 'midspan'; got {at!r}")
    freq_hz = np.geomspace(5.0, 3000.0, 400) if freq_hz is None else np.asarray(freq_hz, float)
    if freq_hz.ndim != 1 or np.any(~np.isfinite(freq_hz)) or np.any(freq_hz <= 0):
        raise ParameterError("`freq_hz` must be a 1-D array of finite frequencies > 0 [Hz]")
    track = params if isinstance(params, Track) else params.track
    matrices = track_matrices(track)
    centre = track.sleeper_positions[(track.n_sleepers - 1) // 2]
    x = centre + (0.5 * track.sleeper_spacing if at == "midspan" else 0.0)
    b = matrices.rail_interpolation(x)
    k = sp.csc_array(matrices.stiffness, dtype=complex)
    c = sp.csc_array(matrices.damping, dtype=complex)
    m = sp.csc_array(matrices.mass, dtype=complex)
    static = spla.splu(sp.csc_array(matrices.stiffness)).solve(b)
    values = np.empty(len(freq_hz), dtype=complex)
    for i, f in enumerate(freq_hz):
        w = 2 * np.pi * f
        values[i] = b @ spla.splu(sp.csc_array(k - w * w * m + 1j * w * c)).solve(b.astype(complex))
    return Receptance(freq_hz, values, float(1.0 / (b @ static)), float(x), at)
