"""Vertical excitations: track irregularities and wheel flats, as the input under each wheel.

Every excitation gives, through :meth:`Excitation.wheel_inputs`, the irregularity ``eta`` [m]
under each of the four wheels at each time, shape ``(4, n)``.

Conventions
-----------
- ``z`` is positive **upward**. An irregularity ``eta`` is the height of the rail top under a
  wheel [m], positive upward: a dip is a negative ``eta``, a bump a positive one. The contact
  compression elsewhere in the package is ``delta = z_rail + eta - z_wheel``.
- The vehicle stands at the track centre and the profile moves under it at the speed ``V``
  [m/s] (the paper's setup). The coordinate ``s`` [m] runs along the profile: at ``t = 0`` the
  leading wheel (wheel 1) is at ``s = 0`` and wheel ``i`` at ``s = x_i - x_1``, where ``x_i`` are
  the wheel positions from the car-body centre, front first
  (:attr:`rrvctl.parameters.Vehicle.wheel_positions`, ``(l1+l2, l1-l2, -l1+l2, -l1-l2)``), so
  the trailing wheels start at negative ``s``. Wheel ``i`` sees ``eta(V t + x_i - x_1)``: the
  history of wheel 1 delayed by ``(x_1 - x_i) / V`` (:meth:`TrackProfile.exact_delays`).
- Every track profile is zero where it is not defined (before its start, ``s < 0`` for a random
  profile, outside the measured range of a file), so a simulation starts from static
  equilibrium.
- A wheel flat is represented as an equivalent irregularity under its own wheel only: the wheel
  centre drops when the flat comes round (a negative ``eta``), once every wheel revolution,
  ``2 pi R`` of rolling distance ``V t``.

Kinds (the names of :func:`parse_spec` and of :meth:`Excitation.describe`): ``dip``
(:class:`CosineDip`), ``bump`` (:class:`CosineBump`), ``joint`` (:class:`DippedJoint`),
``sine`` (:class:`HarmonicProfile`), ``fra`` and ``german`` (:class:`RandomProfile`), ``file``
(:class:`MeasuredProfile`), ``flat`` (:class:`WheelFlat`), and the track's vertical alignment:
``hump`` (:class:`VerticalHump`) and ``grade`` (:class:`GradeChange`), made of vertical curves.
"""

from __future__ import annotations

import dataclasses
import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import KW_ONLY, dataclass
from functools import cached_property
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._io import read_text
from ._validation import choice as _choice
from ._validation import float_array as _float_array
from ._validation import integer as _integer
from ._validation import non_negative as _non_negative
from ._validation import positive as _positive
from .exceptions import ParameterError

__all__ = [
    "EXCITATION_KINDS",
    "FRA_CUTOFF",
    "FRA_ROUGHNESS",
    "FRA_SCALE",
    "GERMAN_CUTOFF",
    "GERMAN_ROUGHNESS",
    "GERMAN_TRANSITION",
    "CosineBump",
    "CosineDip",
    "DippedJoint",
    "Excitation",
    "FRASpectrum",
    "GermanSpectrum",
    "GradeChange",
    "HarmonicProfile",
    "MeasuredProfile",
    "RandomProfile",
    "TrackProfile",
    "TrackSpectrum",
    "VerticalCurves",
    "VerticalHump",
    "WheelFlat",
    "parse_spec",
    "spec_of",
    "surface_irregularity",
]

EXCITATION_KINDS = (
    "bump", "dip", "file", "flat", "fra", "german", "grade", "hump", "joint", "sine"
)  # fmt: skip
"""The kinds :func:`parse_spec` understands."""

_CHUNK = 1 << 16  # points evaluated at a time (bounds the temporaries of the vectorised code)


# --------------------------------------------------------------------------------------------
# validation helpers (the checks themselves live in rrvctl._validation)


MAX_IRREGULARITY = 0.1
"""Largest depth, height or amplitude of a local irregularity [m]: three times the height of a
wheel flange (~30 mm). Track-geometry limits (EN 13848-5) act at ~10-30 mm; beyond 0.1 m a
wheel would leave the rail, which a vertical model cannot represent."""

_AMPLITUDES = ("depth", "height", "amplitude")


def _check_lengths(obj: Any, rules: Mapping[str, str]) -> None:
    """Validate the length fields of ``obj`` [m]: name -> "positive" | "non_negative"; a depth,
    height or amplitude at most :data:`MAX_IRREGULARITY`."""
    for name, kind in rules.items():
        check = _positive if kind == "positive" else _non_negative
        value = check(f"{obj.name}.{name}", getattr(obj, name), "m")
        if name in _AMPLITUDES and value > MAX_IRREGULARITY:
            raise ParameterError(
                f"`{obj.name}.{name}` must be <= {MAX_IRREGULARITY:g} [m]; got {value:g}: three "
                "flange heights; deeper, a wheel would leave the rail"
            )
        object.__setattr__(obj, name, value)


def _timepts(timepts: ArrayLike) -> NDArray[np.float64]:
    t = _float_array(timepts, "`timepts` must be an array of times [s]; got {value!r}")
    if not np.all(np.isfinite(t)):
        raise ParameterError("`timepts` must be finite [s]; got a NaN or inf")
    return t


def _wheel_positions(wheel_positions: Sequence[float]) -> NDArray[np.float64]:
    x = _float_array(wheel_positions, "`wheel_positions` must be 4 numbers [m]; got {value!r}")
    if x.shape != (4,):
        raise ParameterError(
            f"`wheel_positions` must be 4 numbers [m], one per wheelset; got shape {x.shape}"
        )
    if not np.all(np.isfinite(x)):
        raise ParameterError(f"`wheel_positions` must be finite [m]; got {tuple(x.tolist())}")
    if np.any(np.diff(x) > 0.0):
        raise ParameterError(
            "`wheel_positions` must be front first, x_1 >= x_2 >= x_3 >= x_4 [m]; "
            f"got {tuple(x.tolist())}"
        )
    return x


def _kinematics(
    timepts: ArrayLike, speed: float, wheel_positions: Sequence[float]
) -> tuple[NDArray[np.float64], float, NDArray[np.float64]]:
    return _timepts(timepts), _positive("speed", speed, "m/s"), _wheel_positions(wheel_positions)


def _raised_cosine(s: ArrayLike, start: float, length: float) -> NDArray[np.float64]:
    """``(1 - cos(2 pi (s - start) / length)) / 2`` on ``[start, start + length]``, else 0."""
    xi = (np.asarray(s, dtype=float) - start) / length
    return np.where((xi >= 0.0) & (xi <= 1.0), 0.5 * (1.0 - np.cos(2.0 * np.pi * xi)), 0.0)


def _ramp_in(s: ArrayLike, length: float) -> NDArray[np.float64]:
    """``(1 - cos(pi s / length)) / 2`` on ``[0, length]``, 1 beyond, 0 for ``s < 0``: from 0
    with zero slope to 1 with zero slope. ``length = 0``: a step at ``s = 0``."""
    s = np.asarray(s, dtype=float)
    if length == 0.0:
        return (s >= 0.0).astype(float)
    return 0.5 * (1.0 - np.cos(np.pi * np.clip(s / length, 0.0, 1.0)))


def _triangle(s: ArrayLike, start: float, length: float) -> NDArray[np.float64]:
    """Unit triangle: 0 at ``start``, 1 at mid-length, 0 at ``start + length``, 0 outside."""
    xi = (np.asarray(s, dtype=float) - start) / length
    return np.where((xi >= 0.0) & (xi <= 1.0), 1.0 - np.abs(2.0 * xi - 1.0), 0.0)


# --------------------------------------------------------------------------------------------
# base classes


class Excitation(ABC):
    """Base class of every excitation: the irregularity under each of the four wheels.

    Subclasses are frozen dataclasses validated on construction.

    Attributes
    ----------
    name : str
        Short kind string (``"dip"``, ``"fra"``, ``"flat"``, ...), as in :func:`parse_spec`.
    """

    name: ClassVar[str] = "excitation"

    @abstractmethod
    def wheel_inputs(
        self, timepts: ArrayLike, speed: float, wheel_positions: Sequence[float]
    ) -> NDArray[np.float64]:
        """Irregularity under each wheel at each time.

        Parameters
        ----------
        timepts : array_like, shape (n,)
            Times [s].
        speed : float
            Vehicle speed ``V`` > 0 [m/s].
        wheel_positions : sequence of 4 float
            Wheel positions from the car-body centre, front first [m]
            (:attr:`rrvctl.parameters.Vehicle.wheel_positions`).

        Returns
        -------
        ndarray, shape (4, n)
            ``eta`` [m] under wheels 1-4 (positive upward). A scalar ``timepts`` gives shape
            ``(4,)``.
        """

    def shortest_length(self) -> float:
        """Shortest spatial scale of the excitation [m], for choosing the time step.

        The simulator resolves ``shortest_length / V`` with enough steps; subclasses refine it.
        """
        return 1.0

    def slope_is_continuous(self) -> bool:
        """Whether the profile under every wheel has a continuous slope: no corner, no step.

        A wheel rolling at ``V`` over a corner (a sudden change of slope) is struck and rings
        at the wheel-on-rail contact resonance, near 1 kHz, which the automatic time step must
        then resolve (:func:`rrvctl.simulate.choose_time_step`); over a profile of continuous
        slope that resonance is not excited. False unless a subclass knows its shape.
        """
        return False

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description, ``{"kind": name, <parameters>}`` (result provenance)."""
        out: dict[str, Any] = {"kind": self.name}
        if dataclasses.is_dataclass(self):
            for f in dataclasses.fields(self):
                out[f.name] = getattr(self, f.name)
        return out


class TrackProfile(Excitation):
    """A vertical track profile ``eta(s)`` that passes under all four wheels in turn.

    Subclasses implement :meth:`profile`; :meth:`wheel_inputs` evaluates it at
    ``s = V t + x_i - x_1`` for wheel ``i``.
    """

    @abstractmethod
    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height ``eta`` [m] at positions ``s`` [m] along the profile.

        Vectorised: the result has the shape of ``s``; zero where the profile is not defined.
        """

    def wheel_inputs(
        self, timepts: ArrayLike, speed: float, wheel_positions: Sequence[float]
    ) -> NDArray[np.float64]:
        """``eta(V t + x_i - x_1)`` [m] for wheels ``i = 1..4``, shape (4, n).

        See :meth:`Excitation.wheel_inputs` for the parameters.
        """
        t, v, x = _kinematics(timepts, speed, wheel_positions)
        offsets = (x - x[0]).reshape((4,) + (1,) * t.ndim)
        return np.asarray(self.profile(v * t[np.newaxis, ...] + offsets), dtype=float)

    def exact_delays(self, speed: float, wheel_positions: Sequence[float]) -> NDArray[np.float64]:
        """Delay of each wheel behind the leading one, ``(x_1 - x_i) / V`` [s], shape (4,).

        Wheel ``i`` sees at time ``t`` what wheel 1 saw at ``t - tau_i`` (wheelbase filtering:
        in a frequency response the input of wheel ``i`` is ``e^(-j omega tau_i)`` times that of
        wheel 1).
        """
        v = _positive("speed", speed, "m/s")
        x = _wheel_positions(wheel_positions)
        return (x[0] - x) / v


# --------------------------------------------------------------------------------------------
# local irregularities


@dataclass(frozen=True)
class CosineDip(TrackProfile):
    """Local cosine dip: ``eta = -(depth/2) (1 - cos(2 pi (s - start) / length))``.

    Zero outside ``start <= s <= start + length``; lowest point ``-depth`` at mid-length.

    Parameters
    ----------
    length : float
        Length of the dip [m].
    depth : float
        Depth of the dip, > 0 [m].
    start : float
        Distance of the start of the dip ahead of the leading wheel at ``t = 0``, >= 0 [m].

    Notes
    -----
    The surface dip of the reference notes, ``eta(x) = (a/2)(1 - cos(2 pi x / L))`` over the
    length ``L`` with depth ``a``, negative because a dip lowers the rail top.
    """

    length: float = 1.0
    depth: float = 0.005
    start: float = 1.0

    name: ClassVar[str] = "dip"

    def shortest_length(self) -> float:
        """The irregularity's length [m]."""
        return self.length

    def __post_init__(self) -> None:
        _check_lengths(self, {"length": "positive", "depth": "positive", "start": "non_negative"})

    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height [m] at ``s`` [m]: in ``[-depth, 0]``."""
        return -self.depth * _raised_cosine(s, self.start, self.length)

    def slope_is_continuous(self) -> bool:
        """True: the raised cosine leaves and rejoins the level rail with zero slope."""
        return True


@dataclass(frozen=True)
class CosineBump(TrackProfile):
    """Local cosine bump: ``eta = +(height/2) (1 - cos(2 pi (s - start) / length))``.

    Parameters
    ----------
    length : float
        Length of the bump [m].
    height : float
        Height of the bump, > 0 [m].
    start : float
        Distance of the start of the bump ahead of the leading wheel at ``t = 0``, >= 0 [m].
    """

    length: float = 1.0
    height: float = 0.005
    start: float = 1.0

    name: ClassVar[str] = "bump"

    def shortest_length(self) -> float:
        """The irregularity's length [m]."""
        return self.length

    def __post_init__(self) -> None:
        _check_lengths(self, {"length": "positive", "height": "positive", "start": "non_negative"})

    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height [m] at ``s`` [m]: in ``[0, height]``."""
        return self.height * _raised_cosine(s, self.start, self.length)

    def slope_is_continuous(self) -> bool:
        """True: the raised cosine leaves and rejoins the level rail with zero slope."""
        return True


JOINT_SHAPES = ("cosine", "triangular")


@dataclass(frozen=True)
class DippedJoint(TrackProfile):
    """Dipped rail joint: a cosine or triangular dip of ``depth`` over ``length``.

    Parameters
    ----------
    length : float
        Length of the dip [m].
    depth : float
        Depth at mid-length, > 0 [m].
    shape : {"cosine", "triangular"}
        ``"cosine"``: as :class:`CosineDip`; ``"triangular"``: straight down to ``-depth`` at
        mid-length and straight back up (a kink at the joint).
    start : float
        Distance of the start of the dip ahead of the leading wheel at ``t = 0``, >= 0 [m].

    Notes
    -----
    Typical values: a cosine dip of about 3 mm over 1 m (Kabo 2006) or a triangular dip of
    3.5 mm over 1 m (reference notes, section 5).
    """

    length: float = 1.0
    depth: float = 0.003
    shape: str = "cosine"
    start: float = 1.0

    name: ClassVar[str] = "joint"

    def shortest_length(self) -> float:
        """The irregularity's length [m]."""
        return self.length

    def __post_init__(self) -> None:
        _check_lengths(self, {"length": "positive", "depth": "positive", "start": "non_negative"})
        _choice("joint.shape", self.shape, JOINT_SHAPES)

    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height [m] at ``s`` [m]: in ``[-depth, 0]``."""
        unit = _raised_cosine if self.shape == "cosine" else _triangle
        return -self.depth * unit(s, self.start, self.length)

    def slope_is_continuous(self) -> bool:
        """True for the cosine joint; the triangular one has three corners."""
        return self.shape == "cosine"


@dataclass(frozen=True)
class HarmonicProfile(TrackProfile):
    """Harmonic rail profile, ramped in: ``eta = amplitude w(s - start) sin(2 pi (s - start) /
    wavelength)`` for ``s >= start``, zero before.

    At the speed ``V`` each wheel sees a sine of frequency ``V / wavelength`` [Hz] once past the
    ramp: the input of a time-domain check of a frequency response.

    Parameters
    ----------
    wavelength : float
        Wavelength, > 0 [m].
    amplitude : float
        Amplitude, > 0 [m] (the profile spans ``[-amplitude, amplitude]``).
    start : float
        Distance of the start of the profile ahead of the leading wheel at ``t = 0``, >= 0 [m]
        (default 0: the leading wheel starts on it).
    ramp_length : float, optional
        The amplitude rises as ``w(x) = (1 - cos(pi x / ramp_length)) / 2`` over the first
        ``ramp_length`` metres (as :class:`RandomProfile` ramps in), so the profile starts from
        zero with zero slope and the transient is small; >= 0 [m], 0 disables the ramp (the
        profile then starts with a kink). Default: two wavelengths. After construction it is
        always a number.

    Notes
    -----
    Past the ramp the steady response of a linear model is ``|H(j omega)| amplitude`` at
    ``omega = 2 pi V / wavelength`` [rad/s], per wheel with the delays of
    :meth:`TrackProfile.exact_delays`. Wait until the trailing wheel is past the ramp
    (``(start + ramp_length + x_1 - x_4) / V``) and the transient has died out before reading
    an amplitude.
    """

    wavelength: float
    amplitude: float
    start: float = 0.0
    ramp_length: float | None = None

    name: ClassVar[str] = "sine"

    def __post_init__(self) -> None:
        _check_lengths(
            self, {"wavelength": "positive", "amplitude": "positive", "start": "non_negative"}
        )
        ramp = 2.0 * self.wavelength if self.ramp_length is None else self.ramp_length
        object.__setattr__(self, "ramp_length", _non_negative("sine.ramp_length", ramp, "m"))

    def shortest_length(self) -> float:
        """The wavelength, or twice the ramp length if shorter [m]."""
        ramp = float(self.ramp_length or 0.0)
        return min(self.wavelength, 2.0 * ramp) if ramp > 0.0 else self.wavelength

    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height [m] at ``s`` [m]: in ``[-amplitude, amplitude]``."""
        x = np.asarray(s, dtype=float) - self.start
        ramp = float(self.ramp_length or 0.0)
        out = self.amplitude * _ramp_in(x, ramp) * np.sin(2.0 * np.pi * x / self.wavelength)
        return np.where(x >= 0.0, out, 0.0)

    def slope_is_continuous(self) -> bool:
        """True when ramped in (from zero slope); without the ramp the sine starts at a
        corner."""
        return float(self.ramp_length or 0.0) > 0.0


# --------------------------------------------------------------------------------------------
# the track's vertical alignment: vertical curves


MAX_ALIGNMENT_HEIGHT = 0.5
"""Largest rise of a hump [m]: the vehicle's bodies are kept within +-0.5 m by the simulator."""
MAX_GRADE_CHANGE = 0.1
"""Largest change of gradient of a :class:`GradeChange` [-] (100 per mille: no railway is
steeper)."""


class VerticalCurves(TrackProfile):
    """A vertical alignment made of vertical curves: parabolic arcs of constant curvature.

    The height is ``eta(s) = sum_j dk_j (s - s_j)_+^2 / 2``: at ``s_j`` the curvature changes
    by ``dk_j`` [1/m] (``+1/R`` entering a sag curve of radius ``R``). A vehicle at speed ``V``
    on a curve of radius ``R`` is accelerated vertically by ``V^2 / R``; subclasses give the
    breaks (:meth:`breaks`).
    """

    @abstractmethod
    def breaks(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(s_j [m], dk_j [1/m])``: where the curvature changes, and by how much."""

    def _validate(self, amount: str, unit: str, limit: float) -> None:
        """``radius`` > 0, ``start`` >= 0 and ``amount`` in (0, ``limit``]."""
        _positive(f"{self.name}.radius", self.radius, "m")
        _non_negative(f"{self.name}.start", self.start, "m")
        value = _positive(f"{self.name}.{amount}", getattr(self, amount), unit)
        if value > limit:
            raise ParameterError(
                f"`{self.name}.{amount}` must be <= {limit:g} [{unit}]; got {value:g}"
            )

    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height [m] at ``s`` [m]: zero before the first curve."""
        s = np.asarray(s, dtype=float)
        out = np.zeros_like(s)
        for at, dk in zip(*self.breaks(), strict=True):
            out += 0.5 * dk * np.maximum(s - at, 0.0) ** 2
        return out

    def slope_is_continuous(self) -> bool:
        """True: the arcs meet with a common slope, only the curvature changes."""
        return True


@dataclass(frozen=True)
class VerticalHump(VerticalCurves):
    """A hump of vertical curves of one radius: sag, crest of twice the length, sag.

    Each sag is ``L = sqrt(height R)`` long, the crest ``2 L``; level track before and after.

    Parameters
    ----------
    radius : float
        Radius ``R`` of every curve [m] (2000 m: 0.2 m/s^2 at 20 m/s).
    height : float
        Rise of the hump, in (0, 0.5] [m].
    start : float
        Distance of the first curve ahead of the leading wheel at ``t = 0``, >= 0 [m].
    """

    radius: float = 2000.0
    height: float = 0.2
    start: float = 20.0

    name: ClassVar[str] = "hump"

    def __post_init__(self) -> None:
        self._validate("height", "m", MAX_ALIGNMENT_HEIGHT)

    @property
    def arc_length(self) -> float:
        """Length of each sag curve ``L = sqrt(height R)`` [m]."""
        return math.sqrt(self.height * self.radius)

    def shortest_length(self) -> float:
        """The sag's length [m]."""
        return self.arc_length

    def breaks(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """At ``start + (0, L, 3 L, 4 L)``: ``(+1, -2, +2, -1) / R``."""
        k, arc = 1.0 / self.radius, self.arc_length
        return (
            self.start + arc * np.array([0.0, 1.0, 3.0, 4.0]),
            np.array([k, -2.0 * k, 2.0 * k, -k]),
        )


@dataclass(frozen=True)
class GradeChange(VerticalCurves):
    """A change of gradient through a sag curve: level track, the curve, then the gradient.

    The curve is ``change R`` long: its entry and its exit. The track rises without bound
    beyond it (``change`` per metre).

    Parameters
    ----------
    radius : float
        Radius ``R`` of the curve [m].
    change : float
        Change of gradient, in (0, 0.1] [-].
    start : float
        Distance of the curve ahead of the leading wheel at ``t = 0``, >= 0 [m].
    """

    radius: float = 2000.0
    change: float = 0.025
    start: float = 20.0

    name: ClassVar[str] = "grade"

    def __post_init__(self) -> None:
        self._validate("change", "-", MAX_GRADE_CHANGE)

    def shortest_length(self) -> float:
        """The curve's length [m]."""
        return self.change * self.radius

    def breaks(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """At ``start`` and ``start + change R``: ``+1 / R`` and ``-1 / R``."""
        k = 1.0 / self.radius
        return self.start + np.array([0.0, self.change * self.radius]), np.array([k, -k])


def surface_irregularity() -> CosineDip:
    """The paper's local surface irregularity (its Fig. 4), as estimated here.

    The paper draws the shape but gives no numbers. This is an **estimate**: a cosine dip 1 m
    long and 5 mm deep starting 1 m ahead of the leading wheel, the usual local irregularity of
    such vehicle-track studies.

    Returns
    -------
    CosineDip
        ``CosineDip(length=1.0, depth=0.005, start=1.0)``.
    """
    return CosineDip(length=1.0, depth=0.005, start=1.0)


# --------------------------------------------------------------------------------------------
# random profiles

FRA_SCALE = 0.25
"""``k`` of the US FRA spectra [-]."""
FRA_CUTOFF = 0.8245
"""``Omega_c`` of the US FRA vertical spectra [rad/m]."""
FRA_ROUGHNESS: Mapping[int, float] = MappingProxyType(
    {1: 1.2107, 2: 1.0181, 3: 0.6816, 4: 0.5376, 5: 0.2095, 6: 0.0339}
)
"""``A_v`` of the US FRA vertical profile by track class [cm^2 rad/m] (class 6 is the best)."""

GERMAN_CUTOFF = 0.8246
"""``Omega_c`` of the German high-speed vertical spectra [rad/m]."""
GERMAN_TRANSITION = 0.0206
"""``Omega_r`` of the German high-speed vertical spectra [rad/m]."""
GERMAN_ROUGHNESS: Mapping[str, float] = MappingProxyType({"low": 4.032e-7, "high": 1.080e-6})
"""``A_v`` of the German high-speed vertical spectra by disturbance level [m rad]."""


class TrackSpectrum(ABC):
    """One-sided power spectral density of a vertical track profile.

    ``S(Omega)`` [m^2/(rad/m)] of the spatial angular frequency ``Omega = 2 pi / wavelength``
    [rad/m], one-sided: the variance in a band is ``integral S dOmega`` over positive
    ``Omega`` only.
    """

    name: ClassVar[str] = "spectrum"

    @abstractmethod
    def psd(self, omega: ArrayLike) -> NDArray[np.float64]:
        """``S(Omega)`` [m^2/(rad/m)] for ``Omega > 0`` [rad/m] (``inf`` at 0), vectorised."""

    @abstractmethod
    def integral(self, omega_lo: ArrayLike, omega_hi: ArrayLike) -> NDArray[np.float64]:
        """``integral S dOmega`` from ``omega_lo`` to ``omega_hi`` [m^2], in closed form."""

    def describe(self) -> dict[str, Any]:
        """Parameters of the spectrum (JSON-friendly)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}  # type: ignore[arg-type]


@dataclass(frozen=True)
class FRASpectrum(TrackSpectrum):
    """US FRA vertical track profile spectrum of a track class.

    ``S(Omega) = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2))`` in cm^2/(rad/m) with
    ``Omega`` in rad/m, ``k`` = :data:`FRA_SCALE`, ``Omega_c`` = :data:`FRA_CUTOFF` and ``A_v``
    = :data:`FRA_ROUGHNESS` [cm^2 rad/m]; :meth:`psd` returns it in m^2/(rad/m) (times 1e-4).

    Parameters
    ----------
    track_class : int
        FRA track class 1-6 (6: best track, smallest irregularities).
    """

    track_class: int

    name: ClassVar[str] = "fra"

    def __post_init__(self) -> None:
        value = _integer("fra.track_class", self.track_class)
        if value not in FRA_ROUGHNESS:
            raise ParameterError(
                f"`fra.track_class` must be one of {', '.join(map(str, FRA_ROUGHNESS))}; "
                f"got {value}"
            )
        object.__setattr__(self, "track_class", value)

    @property
    def _gain(self) -> float:
        # k A_v in m^2 rad/m: A_v [cm^2 rad/m] * 1e-4 [m^2/cm^2]
        return FRA_SCALE * FRA_ROUGHNESS[self.track_class] * 1e-4

    def psd(self, omega: ArrayLike) -> NDArray[np.float64]:
        w2 = np.square(np.asarray(omega, dtype=float))
        with np.errstate(divide="ignore"):
            return self._gain * FRA_CUTOFF**2 / (w2 * (w2 + FRA_CUTOFF**2))

    def integral(self, omega_lo: ArrayLike, omega_hi: ArrayLike) -> NDArray[np.float64]:
        # Omega_c^2 / (W^2 (W^2 + Omega_c^2)) = 1/W^2 - 1/(W^2 + Omega_c^2)
        def antiderivative(w: NDArray[np.float64]) -> NDArray[np.float64]:
            with np.errstate(divide="ignore"):
                return -1.0 / w - np.arctan(w / FRA_CUTOFF) / FRA_CUTOFF

        lo, hi = np.asarray(omega_lo, dtype=float), np.asarray(omega_hi, dtype=float)
        return self._gain * (antiderivative(hi) - antiderivative(lo))


@dataclass(frozen=True)
class GermanSpectrum(TrackSpectrum):
    """German high-speed vertical track profile spectrum.

    ``S(Omega) = A_v Omega_c^2 / ((Omega^2 + Omega_r^2) (Omega^2 + Omega_c^2))`` in
    m^2/(rad/m), ``Omega_c`` = :data:`GERMAN_CUTOFF`, ``Omega_r`` = :data:`GERMAN_TRANSITION`,
    ``A_v`` = :data:`GERMAN_ROUGHNESS` [m rad].

    Parameters
    ----------
    level : {"low", "high"}
        Low or high disturbance.
    """

    level: str

    name: ClassVar[str] = "german"

    def __post_init__(self) -> None:
        _choice("german.level", self.level, tuple(GERMAN_ROUGHNESS))

    def psd(self, omega: ArrayLike) -> NDArray[np.float64]:
        w2 = np.square(np.asarray(omega, dtype=float))
        gain = GERMAN_ROUGHNESS[self.level] * GERMAN_CUTOFF**2
        return gain / ((w2 + GERMAN_TRANSITION**2) * (w2 + GERMAN_CUTOFF**2))

    def integral(self, omega_lo: ArrayLike, omega_hi: ArrayLike) -> NDArray[np.float64]:
        # Omega_c^2/((W^2+r^2)(W^2+c^2)) = c^2/(c^2-r^2) [1/(W^2+r^2) - 1/(W^2+c^2)]
        c, r = GERMAN_CUTOFF, GERMAN_TRANSITION

        def antiderivative(w: NDArray[np.float64]) -> NDArray[np.float64]:
            return np.arctan(w / r) / r - np.arctan(w / c) / c

        lo, hi = np.asarray(omega_lo, dtype=float), np.asarray(omega_hi, dtype=float)
        gain = GERMAN_ROUGHNESS[self.level] * c**2 / (c**2 - r**2)
        return gain * (antiderivative(hi) - antiderivative(lo))


@dataclass(frozen=True)
class RandomProfile(TrackProfile):
    """Random vertical track profile synthesised from a one-sided spectrum.

    Build it with :meth:`fra` or :meth:`german`, or from any :class:`TrackSpectrum`.

    Parameters
    ----------
    spectrum : TrackSpectrum
        Target one-sided PSD ``S(Omega)`` [m^2/(rad/m)].
    seed : int, numpy.random.Generator or None
        Seed of the random phases, normalised by :func:`numpy.random.default_rng`. After
        construction it is always an int, so :meth:`describe` reproduces the profile: ``None``
        draws a fresh seed from :class:`numpy.random.SeedSequence` and a Generator gives one
        draw.
    wavelength_min, wavelength_max : float
        Wavelength band [m] (default 1.524-304.8 m, 5-1000 ft, the usual FRA band).
    n_components : int
        Number of cosines over the band, 16-65536. It sets the frequency spacing
        ``dOmega = (Omega_max - Omega_min) / n_components`` and with it the repeat length
        :attr:`period` ``= 2 pi / dOmega`` (12.5 km by default).
    ramp_length : float
        The profile is multiplied by ``(1 - cos(pi s / ramp_length)) / 2`` over
        ``0 <= s <= ramp_length`` [m] (5 m by default) so that it starts from zero with zero
        slope; 0 disables the ramp (the profile then jumps at ``s = 0``). It is 0 for ``s < 0``.

    Notes
    -----
    Sum of cosines (reference notes, section 5)::

        eta(s) = w(s) sum_n a_n cos(Omega_n s - theta_n),   a_n = sqrt(2 P_n)

    with ``theta_n`` uniform on ``[0, 2 pi)``, ``w`` the ramp, and ``Omega_n = n dOmega``
    (uniform spacing) for the bins ``[Omega_n - dOmega/2, Omega_n + dOmega/2]`` that tile the
    band ``[2 pi / wavelength_max, 2 pi / wavelength_min]`` (the two edge bins clipped to it).
    ``P_n`` is the exact integral of ``S`` over bin ``n`` (the refinement of
    ``S(Omega_n) dOmega``), so the mean square over one period equals
    :meth:`variance` exactly (Parseval) for any phases.

    The frequencies being whole multiples of ``dOmega``, the sum is evaluated once by an inverse
    real FFT on a uniform grid over one period, with at least 16 points per shortest
    wavelength, together with its exact slope; :meth:`profile` interpolates the grid with cubic
    Hermite polynomials (C1, relative error below 1e-4 of the shortest-wavelength amplitude).
    That makes 1e5 times x 4 wheels cost milliseconds. The profile repeats after
    :attr:`period`, far beyond any simulated run. :meth:`direct_profile` sums the cosines
    directly, for checks.
    """

    spectrum: TrackSpectrum
    _: KW_ONLY
    seed: int | np.random.Generator | None = None
    wavelength_min: float = 1.524
    wavelength_max: float = 304.8
    n_components: int = 8192
    ramp_length: float = 5.0

    def __post_init__(self) -> None:
        if not isinstance(self.spectrum, TrackSpectrum):
            raise ParameterError(
                f"`random.spectrum` must be a TrackSpectrum; got {self.spectrum!r}"
            )
        kind = self.name
        seed = self.seed
        if seed is None:
            seed = int(np.random.SeedSequence().entropy)  # type: ignore[arg-type]
        elif isinstance(seed, np.random.Generator):
            seed = int(seed.integers(2**63))
        else:
            seed = _integer(f"{kind}.seed", seed)
            if seed < 0:
                raise ParameterError(f"`{kind}.seed` must be >= 0; got {seed}")
        object.__setattr__(self, "seed", seed)
        lo = _positive(f"{kind}.wavelength_min", self.wavelength_min, "m")
        hi = _positive(f"{kind}.wavelength_max", self.wavelength_max, "m")
        if lo >= hi:
            raise ParameterError(
                f"`{kind}.wavelength_min` must be < `{kind}.wavelength_max` [m]; "
                f"got {lo:g} >= {hi:g}"
            )
        object.__setattr__(self, "wavelength_min", lo)
        object.__setattr__(self, "wavelength_max", hi)
        n = _integer(f"{kind}.n_components", self.n_components)
        if not 16 <= n <= 65536:
            raise ParameterError(f"`{kind}.n_components` must be in 16..65536; got {n}")
        object.__setattr__(self, "n_components", n)
        ramp = _non_negative(f"{kind}.ramp_length", self.ramp_length, "m")
        object.__setattr__(self, "ramp_length", ramp)

    # ---- constructors

    @classmethod
    def fra(cls, track_class: int, **options: Any) -> RandomProfile:
        """Random profile of US FRA track class ``track_class`` (1-6); ``options``: the
        keyword fields of the class (``seed``, ``wavelength_min``, ...)."""
        return cls(FRASpectrum(track_class), **options)

    @classmethod
    def german(cls, level: str, **options: Any) -> RandomProfile:
        """Random profile of the German high-speed spectrum, ``level`` "low" or "high";
        ``options``: the keyword fields of the class (``seed``, ``wavelength_min``, ...)."""
        return cls(GermanSpectrum(level), **options)

    # ---- description

    @property
    def name(self) -> str:  # type: ignore[override]
        """Kind of the spectrum: ``"fra"`` or ``"german"``."""
        return self.spectrum.name

    @property
    def omega_min(self) -> float:
        """Lower edge of the band, ``2 pi / wavelength_max`` [rad/m]."""
        return 2.0 * math.pi / self.wavelength_max

    @property
    def omega_max(self) -> float:
        """Upper edge of the band, ``2 pi / wavelength_min`` [rad/m]."""
        return 2.0 * math.pi / self.wavelength_min

    @property
    def omega_step(self) -> float:
        """Frequency spacing ``dOmega`` of the cosines [rad/m]."""
        return (self.omega_max - self.omega_min) / self.n_components

    @property
    def period(self) -> float:
        """Length after which the profile repeats, ``2 pi / dOmega`` [m]."""
        return 2.0 * math.pi / self.omega_step

    def describe(self) -> dict[str, Any]:
        """Kind, spectrum parameters, seed, band, ... and the resulting variance [m^2]."""
        return {
            "kind": self.name,
            **self.spectrum.describe(),
            "seed": self.seed,
            "wavelength_min": self.wavelength_min,
            "wavelength_max": self.wavelength_max,
            "n_components": self.n_components,
            "ramp_length": self.ramp_length,
            "variance": self.variance(),
        }

    # ---- spectrum

    def shortest_length(self) -> float:
        """Shortest wavelength of the band [m]."""
        return self.wavelength_min

    def psd(self, omega: ArrayLike) -> NDArray[np.float64]:
        """One-sided PSD of this profile [m^2/(rad/m)]: the spectrum's in the band, else 0.

        Parameters
        ----------
        omega : array_like
            Spatial angular frequency ``Omega`` [rad/m].
        """
        w = np.asarray(omega, dtype=float)
        inside = (w >= self.omega_min) & (w <= self.omega_max)
        out = np.zeros(w.shape)
        out[inside] = self.spectrum.psd(w[inside])
        return out

    def temporal_psd(self, omega: ArrayLike, speed: float) -> NDArray[np.float64]:
        """One-sided PSD of the input seen by one wheel at ``speed`` [m^2/(rad/s)].

        ``S_t(omega) = S(omega / V) / V`` for the time angular frequency ``omega`` [rad/s].
        """
        v = _positive("speed", speed, "m/s")
        return self.psd(np.asarray(omega, dtype=float) / v) / v

    def variance(self) -> float:
        """``integral S dOmega`` over the band [m^2] (:func:`scipy.integrate.quad`).

        The mean square of the profile (beyond the ramp) over one :attr:`period`.
        """
        from scipy.integrate import quad

        value, _ = quad(
            lambda w: float(self.spectrum.psd(w)), self.omega_min, self.omega_max, limit=200
        )
        return value

    # ---- synthesis

    @cached_property
    def _components(self) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
        """Harmonic numbers ``n`` (``Omega_n = n dOmega``), amplitudes [m], phases [rad]."""
        step, w_lo, w_hi = self.omega_step, self.omega_min, self.omega_max
        first = max(1, math.floor(w_lo / step + 0.5))
        last = math.floor(w_hi / step + 0.5)
        n = np.arange(first, last + 1)
        lo = np.maximum((n - 0.5) * step, w_lo)
        lo[0] = w_lo
        hi = np.minimum((n + 0.5) * step, w_hi)
        power = np.maximum(self.spectrum.integral(lo, hi), 0.0)  # P_n [m^2]
        amplitude = np.sqrt(2.0 * power)  # a_n = sqrt(2 P_n), one-sided S
        phase = np.random.default_rng(self.seed).uniform(0.0, 2.0 * np.pi, n.size)
        return n, amplitude, phase

    @cached_property
    def _grid(self) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
        """Grid step [m], values [m] and slopes [-] over one period (last point = first)."""
        n, amplitude, phase = self._components
        size = 1 << math.ceil(math.log2(16 * (int(n[-1]) + 1)))  # >= 16 points per wavelength
        coef = np.zeros(size // 2 + 1, dtype=complex)
        coef[n] = amplitude * np.exp(-1j * phase)
        # Re sum_n c_n e^(2 pi i n j / M) = (M/2) irfft(c)[j] for c_0 = c_(M/2) = 0
        values = 0.5 * size * np.fft.irfft(coef, n=size)
        # d/ds Re(c e^(i Omega s)) = Re(i Omega c e^(i Omega s))
        dcoef = np.zeros_like(coef)
        dcoef[n] = 1j * (n * self.omega_step) * coef[n]
        slopes = 0.5 * size * np.fft.irfft(dcoef, n=size)
        step = self.period / size
        return step, np.append(values, values[0]), np.append(slopes, slopes[0])

    def _ramp(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        return _ramp_in(s, self.ramp_length)

    def slope_is_continuous(self) -> bool:
        """True when ramped in: the grid's cubic Hermite interpolation has the exact slope, and
        the ramp starts from level; without it the profile steps at ``s = 0``."""
        return self.ramp_length > 0.0

    def _interpolate(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Cubic Hermite interpolation of the periodic grid at ``s >= 0``."""
        step, y, dy = self._grid
        size = y.size - 1
        q = s / step
        cell = np.floor(q)
        tau = q - cell
        i = cell.astype(np.int64) % size
        tau2 = tau * tau
        tau3 = tau2 * tau
        return (
            (2.0 * tau3 - 3.0 * tau2 + 1.0) * y[i]
            + (tau3 - 2.0 * tau2 + tau) * step * dy[i]
            + (3.0 * tau2 - 2.0 * tau3) * y[i + 1]
            + (tau3 - tau2) * step * dy[i + 1]
        )

    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height [m] at ``s`` [m], interpolated from the grid; 0 for ``s < 0``."""
        s = np.asarray(s, dtype=float)
        flat = s.ravel()
        out = np.empty(flat.shape)
        for k in range(0, flat.size, _CHUNK):
            part = flat[k : k + _CHUNK]
            out[k : k + _CHUNK] = self._interpolate(np.maximum(part, 0.0)) * self._ramp(part)
        return out.reshape(s.shape)

    def direct_profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """The same profile as :meth:`profile`, summing the cosines at each ``s`` (slow).

        Costs ``len(s) * n_components`` cosines; for checks of the interpolated profile.
        """
        n, amplitude, phase = self._components
        omega = n * self.omega_step
        s = np.asarray(s, dtype=float)
        flat = s.ravel()
        out = np.empty(flat.shape)
        chunk = max(1, 4_000_000 // n.size)
        for k in range(0, flat.size, chunk):
            part = flat[k : k + chunk]
            total = np.cos(np.maximum(part, 0.0)[:, None] * omega[None, :] - phase) @ amplitude
            out[k : k + chunk] = total * self._ramp(part)
        return out.reshape(s.shape)


# --------------------------------------------------------------------------------------------
# measured profile


@dataclass(frozen=True, eq=False)
class MeasuredProfile(TrackProfile):
    """Measured track profile, linearly interpolated.

    The distance of the data *is* the profile coordinate ``s``: distance 0 lies under the
    leading wheel at ``t = 0`` and a record from 100 m to 200 m reaches that wheel after
    100 m of travel. Outside the measured range the profile is 0 (if the record does not start
    and end at zero height, the wheels see a step there).

    Parameters
    ----------
    distance : array_like, shape (n,)
        Distance along the track, strictly increasing, n >= 2 [m].
    height : array_like, shape (n,)
        Rail-top height, positive upward [m].
    source : str or None
        File the data came from (provenance).

    Notes
    -----
    Compared by identity (it holds arrays).
    """

    distance: NDArray[np.float64]
    height: NDArray[np.float64]
    _: KW_ONLY
    source: str | None = None

    name: ClassVar[str] = "file"

    def __post_init__(self) -> None:
        arrays = {}
        for key in ("distance", "height"):
            value = _float_array(
                getattr(self, key),
                "`file.{key}` must be an array of numbers [m]",
                copy=True,
                key=key,
            )
            if value.ndim != 1:
                raise ParameterError(f"`file.{key}` must be 1-D [m]; got shape {value.shape}")
            if not np.all(np.isfinite(value)):
                raise ParameterError(f"`file.{key}` must be finite [m]; got a NaN or inf")
            value.setflags(write=False)
            arrays[key] = value
        distance, height = arrays["distance"], arrays["height"]
        if distance.shape != height.shape:
            raise ParameterError(
                "`file.distance` and `file.height` must have the same length; "
                f"got {distance.size} and {height.size}"
            )
        if distance.size < 2:
            raise ParameterError(f"`file.distance` needs >= 2 points; got {distance.size}")
        if np.any(np.diff(distance) <= 0.0):
            k = int(np.argmax(np.diff(distance) <= 0.0))
            raise ParameterError(
                "`file.distance` must increase strictly [m]; got "
                f"{distance[k + 1]:g} after {distance[k]:g} (points {k} and {k + 1})"
            )
        object.__setattr__(self, "distance", distance)
        object.__setattr__(self, "height", height)

    @classmethod
    def from_csv(cls, path: str | Path) -> MeasuredProfile:
        """Read a profile from a CSV file of two columns: distance [m], height [m].

        Fields are separated by commas (or by white space); an optional header line (a first
        line without numbers) and ``#`` comments (whole lines or the rest of a line) are
        allowed; blank lines are skipped.

        Raises
        ------
        ParameterError
            Naming the file and the line: file not found or unreadable, a line without two
            columns, a non-numeric, NaN or infinite value, a distance that does not increase,
            fewer than 2 data rows.
        """
        where = str(path)
        text = read_text(path, what="profile file", encoding="utf-8-sig")
        distance: list[float] = []
        height: list[float] = []
        previous_line = 0
        header_allowed = True
        for lineno, raw in enumerate(text.splitlines(), start=1):
            line = raw.split("#", 1)[0].strip()
            if not line:
                continue
            parts = [p.strip() for p in (line.split(",") if "," in line else line.split())]
            values = []
            for p in parts:
                try:
                    values.append(float(p))
                except ValueError:
                    values.append(None)
            if header_allowed and all(v is None for v in values):
                header_allowed = False  # the header line
                continue
            header_allowed = False
            if len(parts) != 2:
                raise ParameterError(
                    f"profile file {where}, line {lineno}: expected 2 columns "
                    f"(distance [m], height [m]); got {len(parts)}: {raw.strip()!r}"
                )
            for label, text_value, value in zip(("distance", "height"), parts, values, strict=True):
                if value is None:
                    raise ParameterError(
                        f"profile file {where}, line {lineno}: {label} must be a number [m]; "
                        f"got {text_value!r}"
                    )
                if not math.isfinite(value):
                    raise ParameterError(
                        f"profile file {where}, line {lineno}: {label} must be finite [m]; "
                        f"got {text_value!r}"
                    )
            d, h = values
            if distance and d <= distance[-1]:
                raise ParameterError(
                    f"profile file {where}, line {lineno}: distance must increase strictly [m]; "
                    f"got {d:g} after {distance[-1]:g} (line {previous_line})"
                )
            distance.append(d)
            height.append(h)
            previous_line = lineno
        if len(distance) < 2:
            raise ParameterError(
                f"profile file {where}: needs >= 2 data rows (distance [m], height [m]); "
                f"got {len(distance)}"
            )
        return cls(np.array(distance), np.array(height), source=where)

    def shortest_length(self) -> float:
        """Four sample spacings of the measured record [m]."""
        return 4.0 * float(np.min(np.diff(self.distance)))

    def profile(self, s: ArrayLike) -> NDArray[np.float64]:
        """Rail-top height [m] at ``s`` [m]; linear between points, 0 outside the record."""
        s = np.asarray(s, dtype=float)
        return np.interp(s, self.distance, self.height, left=0.0, right=0.0)

    def describe(self) -> dict[str, Any]:
        """Kind, source file and extent of the record."""
        return {
            "kind": self.name,
            "source": self.source,
            "n_points": int(self.distance.size),
            "distance_min": float(self.distance[0]),
            "distance_max": float(self.distance[-1]),
            "height_min": float(self.height.min()),
            "height_max": float(self.height.max()),
        }


# --------------------------------------------------------------------------------------------
# wheel flat

FLAT_SHAPES = ("rounded", "new")


@dataclass(frozen=True)
class WheelFlat(Excitation):
    """Wheel flat on one wheel, as an equivalent irregularity under that wheel only.

    Parameters
    ----------
    length : float
        Length ``L`` of the flat (its chord), 0 < L < 2 R [m].
    wheel : int
        Wheel carrying the flat, 1-4 (1 = leading); the other wheels get no input.
    shape : {"rounded", "new"}
        ``"rounded"``: worn haversine flat; ``"new"``: freshly made, sharp-edged flat.
    wheel_radius : float
        Wheel rolling radius ``R`` [m].
    start : float
        Rolling distance ``V t`` at which the flat first reaches the rail, >= 0 [m]; it
        returns every :attr:`circumference` ``2 pi R``.

    Notes
    -----
    With ``u`` the rolling distance since the flat reached the rail (``u`` modulo
    ``2 pi R``):

    - rounded: depth ``d = L^2 / (16 R)``, ``eta = -(d/2)(1 - cos(2 pi u / L))`` for
      ``0 <= u <= L`` (reference notes, section 5);
    - new: the exact chord geometry of a circle with a flat chord of length ``L``. With
      ``alpha = asin(L / (2 R))`` and ``phi = (u - R alpha) / R`` the rotation from the
      position with the flat level, the wheel pivots on the front edge of the flat, then on
      the rear one, and its centre drops by ``R (1 - cos(alpha - |phi|))`` for
      ``|phi| <= alpha``: ``eta`` is minus that, over the rolling distance ``2 R alpha``
      (slightly more than ``L``), deepest ``R (1 - cos alpha) ~ L^2 / (8 R)`` with the flat
      level. The rotation is taken as rolling distance over ``R`` (the usual kinematic
      approximation; the wheel may also leave the rail, which the contact model handles).
    """

    length: float = 0.05
    wheel: int = 1
    shape: str = "rounded"
    wheel_radius: float = 0.42
    start: float = 0.5

    name: ClassVar[str] = "flat"

    def shortest_length(self) -> float:
        """Rolling distance over which the flat acts [m]."""
        return self.span

    def __post_init__(self) -> None:
        _check_lengths(
            self, {"length": "positive", "wheel_radius": "positive", "start": "non_negative"}
        )
        wheel = _integer("flat.wheel", self.wheel)
        if not 1 <= wheel <= 4:
            raise ParameterError(f"`flat.wheel` must be one of 1, 2, 3, 4; got {wheel}")
        object.__setattr__(self, "wheel", wheel)
        _choice("flat.shape", self.shape, FLAT_SHAPES)
        if self.length >= 2.0 * self.wheel_radius:
            raise ParameterError(
                "`flat.length` must be < 2 `flat.wheel_radius` (a chord of the wheel) [m]; "
                f"got {self.length:g} >= {2.0 * self.wheel_radius:g}"
            )

    @property
    def _half_angle(self) -> float:
        return math.asin(self.length / (2.0 * self.wheel_radius))  # alpha [rad]

    @property
    def depth(self) -> float:
        """Largest drop of the wheel centre [m]: ``L^2/(16 R)`` rounded, ``R(1-cos alpha)`` new."""
        if self.shape == "rounded":
            return self.length**2 / (16.0 * self.wheel_radius)
        return self.wheel_radius * (1.0 - math.cos(self._half_angle))

    @property
    def span(self) -> float:
        """Rolling distance over which the flat acts at each pass [m]: ``L`` or ``2 R alpha``."""
        if self.shape == "rounded":
            return self.length
        return 2.0 * self.wheel_radius * self._half_angle

    @property
    def circumference(self) -> float:
        """Rolling distance between passes of the flat, ``2 pi R`` [m]."""
        return 2.0 * math.pi * self.wheel_radius

    def describe(self) -> dict[str, Any]:
        """Kind, parameters and the resulting :attr:`depth` [m]."""
        return {**super().describe(), "depth": self.depth}

    def equivalent_irregularity(self, distance: ArrayLike) -> NDArray[np.float64]:
        """``eta`` [m] under the flat wheel at rolling distances ``distance`` [m] (vectorised).

        Zero before ``start`` and between passes; in ``[-depth, 0]``.
        """
        r = np.asarray(distance, dtype=float)
        u = np.where(r >= self.start, np.mod(r - self.start, self.circumference), -1.0)
        inside = (u >= 0.0) & (u <= self.span)
        if self.shape == "rounded":
            eta = -0.5 * self.depth * (1.0 - np.cos(2.0 * np.pi * u / self.length))
        else:
            radius, alpha = self.wheel_radius, self._half_angle
            phi = np.clip(np.abs(u / radius - alpha), 0.0, alpha)
            eta = -radius * (1.0 - np.cos(alpha - phi))
        return np.where(inside, eta, 0.0)

    def wheel_inputs(
        self, timepts: ArrayLike, speed: float, wheel_positions: Sequence[float]
    ) -> NDArray[np.float64]:
        """``eta`` [m] under wheels 1-4, shape (4, n): only wheel :attr:`wheel` is non-zero.

        See :meth:`Excitation.wheel_inputs` for the parameters (the positions only validated).
        """
        t, v, _ = _kinematics(timepts, speed, wheel_positions)
        out = np.zeros((4, *t.shape))
        out[self.wheel - 1] = self.equivalent_irregularity(v * t)
        return out


# --------------------------------------------------------------------------------------------
# command-line specifications


def _spec_float(path: str, text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ParameterError(f"`{path}` must be a number; got {text!r}") from None


def _spec_int(path: str, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise ParameterError(f"`{path}` must be an integer; got {text!r}") from None


def _spec_str(path: str, text: str) -> str:
    return text.lower()


_Converter = Callable[[str, str], Any]
_RANDOM_KEYS: dict[str, tuple[str, _Converter]] = {
    "seed": ("seed", _spec_int),
    "wavelength_min": ("wavelength_min", _spec_float),
    "wavelength_max": ("wavelength_max", _spec_float),
    "n_components": ("n_components", _spec_int),
    "ramp_length": ("ramp_length", _spec_float),
}
# kind -> spec key -> (keyword argument, converter)
_SPEC_KEYS: Mapping[str, Mapping[str, tuple[str, _Converter]]] = MappingProxyType(
    {
        "dip": {k: (k, _spec_float) for k in ("length", "depth", "start")},
        "bump": {k: (k, _spec_float) for k in ("length", "height", "start")},
        "joint": {
            **{k: (k, _spec_float) for k in ("length", "depth", "start")},
            "shape": ("shape", _spec_str),
        },
        "flat": {
            "length": ("length", _spec_float),
            "start": ("start", _spec_float),
            "wheel": ("wheel", _spec_int),
            "shape": ("shape", _spec_str),
        },
        "sine": {k: (k, _spec_float) for k in ("wavelength", "amplitude", "start", "ramp_length")},
        "hump": {k: (k, _spec_float) for k in ("radius", "height", "start")},
        "grade": {k: (k, _spec_float) for k in ("radius", "change", "start")},
        "fra": {"class": ("track_class", _spec_int), **_RANDOM_KEYS},
        "german": {"level": ("level", _spec_str), **_RANDOM_KEYS},
    }
)
# kind -> the spec keys it needs, with their keyword arguments
_REQUIRED: Mapping[str, tuple[tuple[str, str], ...]] = MappingProxyType(
    {
        "fra": (("class", "track_class"),),
        "german": (("level", "level"),),
        "sine": (("wavelength", "wavelength"), ("amplitude", "amplitude")),
    }
)


def parse_spec(spec: str, *, wheel_radius: float = 0.42) -> Excitation:
    """Build an excitation from a command-line specification.

    Parameters
    ----------
    spec : str
        ``kind:key=value,...``, one of::

            dip:length=1,depth=0.005[,start=1]
            bump:length=1,height=0.005[,start=1]
            joint:length=1,depth=0.003[,shape=cosine|triangular][,start=1]
            sine:wavelength=W,amplitude=A[,start=0][,ramp_length=2W]
            flat:length=0.05[,wheel=K][,shape=rounded|new][,start=0.5]
            fra:class=K[,seed=S]
            german:low|high[,seed=S]          (or german:level=low)
            file:PATH.csv
            hump:radius=2000,height=0.2[,start=20]
            grade:radius=2000,change=0.025[,start=20]

        Lengths in metres. Omitted keys take the defaults of the classes (``sine`` needs
        ``wavelength`` and ``amplitude``, see :class:`HarmonicProfile`); ``fra`` and
        ``german`` also accept ``wavelength_min``, ``wavelength_max``, ``n_components`` and
        ``ramp_length`` (see :class:`RandomProfile`).
    wheel_radius : float
        Wheel radius ``R`` of a ``flat`` [m] (the vehicle's).

    Returns
    -------
    Excitation

    Raises
    ------
    ParameterError
        Unknown kind (the valid ones listed), unknown key (the valid keys listed), repeated
        key, missing required key, non-numeric value, or a value the class rejects.
    """
    if not isinstance(spec, str):
        raise ParameterError(f"excitation spec must be a string; got {spec!r}")
    head, _, rest = spec.strip().partition(":")
    kind = head.strip().lower()
    if kind not in EXCITATION_KINDS:
        raise ParameterError(
            f"unknown excitation kind `{kind}` in {spec!r}; "
            f"valid kinds: {', '.join(EXCITATION_KINDS)}"
        )
    if kind == "file":
        path = rest.strip()
        if not path:
            raise ParameterError(f"`file` spec needs a path, file:PATH.csv; got {spec!r}")
        return MeasuredProfile.from_csv(path)
    keys = _SPEC_KEYS[kind]
    kwargs: dict[str, Any] = {}
    items = rest.split(",") if rest.strip() else []
    for position, item in enumerate(items):
        key, has_value, value = (part.strip() for part in item.partition("="))
        if not key:
            raise ParameterError(f"empty item in `{kind}` spec {spec!r}")
        if not has_value:
            if kind != "german" or position != 0:
                raise ParameterError(
                    f"`{kind}` spec items must be key=value; got {item.strip()!r} in {spec!r}"
                )
            key, value = "level", key
        key = key.lower()
        if key not in keys:
            raise ParameterError(
                f"unknown key `{kind}.{key}`; valid keys: {', '.join(sorted(keys))}"
            )
        argument, convert = keys[key]
        if argument in kwargs:
            raise ParameterError(f"key `{kind}.{key}` given twice in {spec!r}")
        kwargs[argument] = convert(f"{kind}.{key}", value)
    for key, argument in _REQUIRED.get(kind, ()):
        if argument not in kwargs:
            raise ParameterError(f"`{kind}` spec needs `{kind}.{key}`; got {spec!r}")
    try:
        return _build(kind, kwargs, wheel_radius)
    except ParameterError as err:
        # the classes name their fields (fra.track_class), the spec its keys (fra.class)
        message = str(err)
        for key, (argument, _) in keys.items():
            message = message.replace(f"`{kind}.{argument}`", f"`{kind}.{key}`")
        if message == str(err):
            raise
        raise ParameterError(message) from None


def _build(kind: str, kwargs: dict[str, Any], wheel_radius: float) -> Excitation:
    """The excitation of a spec's ``kind`` from its keyword arguments."""
    if kind in ("fra", "german"):
        argument = _REQUIRED[kind][0][1]
        return getattr(RandomProfile, kind)(kwargs.pop(argument), **kwargs)
    if kind == "flat":
        return WheelFlat(wheel_radius=wheel_radius, **kwargs)
    builders: dict[str, type[Excitation]] = {
        "dip": CosineDip,
        "bump": CosineBump,
        "joint": DippedJoint,
        "sine": HarmonicProfile,
        "hump": VerticalHump,
        "grade": GradeChange,
    }
    return builders[kind](**kwargs)


def _spec_value(value: Any) -> str:
    """A value as a spec writes it: the shortest text that reads back to the same number."""
    if isinstance(value, float):
        text = repr(value)
        return text[:-2] if text.endswith(".0") else text
    return str(value)


def spec_of(excitation: Excitation) -> str:
    """The :func:`parse_spec` specification of ``excitation``, with every key written out.

    The keys an omitted spec left to the defaults show the values they took (a random
    profile's seed included), so that ``parse_spec(spec_of(e))`` builds ``e`` again (a wheel
    flat with the same ``wheel_radius``); a measured profile gives ``file:`` and its source.

    Parameters
    ----------
    excitation : Excitation
        One of the kinds of :data:`EXCITATION_KINDS`.

    Returns
    -------
    str
        E.g. ``"dip:length=1,depth=0.005,start=1"``.

    Raises
    ------
    ParameterError
        An excitation no spec describes.
    """
    desc = excitation.describe() if isinstance(excitation, Excitation) else {}
    kind = desc.get("kind")
    if kind == "file":
        return f"file:{desc['source']}"
    keys = _SPEC_KEYS.get(kind) if isinstance(kind, str) else None
    if keys is None:
        raise ParameterError(f"no excitation spec describes {excitation!r}")
    items = [f"{key}={_spec_value(desc[arg])}" for key, (arg, _) in keys.items() if arg in desc]
    return f"{kind}:{','.join(items)}"
