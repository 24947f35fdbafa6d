"""Ride-comfort frequency weightings and metrics (ISO 2631-1, EN 12299, Sperling).

Three layers, each usable on its own:

* **Weightings** as python-control :class:`~control.TransferFunction` objects with named signals
  (``inputs="acc"``, ``outputs="acc_weighted"`` unless told otherwise), ready for
  ``ct.interconnect``: :func:`iso2631_wk`, :func:`iso2631_wd`, :func:`en12299_wb`,
  :func:`sperling_weighting`, and the lookup :func:`weighting` by name (:data:`WEIGHTINGS`).
* **Time-domain metrics** of an evenly sampled acceleration record [m/s^2]:
  :func:`weight_signal`, :func:`weighted_rms`, :func:`vdv`, :func:`sperling_wz`,
  :func:`nmv_vertical`, with the comfort scales :func:`sperling_class` and :func:`nmv_class`, and
  the bundle :func:`comfort_metrics` returning a :class:`ComfortMetrics`.
* **Spectral metrics** of a one-sided acceleration PSD [(m/s^2)^2/Hz], for the stochastic
  analysis of the linear model: :func:`spectral_rms`, :func:`spectral_sperling_wz` and the bundle
  :func:`spectral_metrics` returning a :class:`SpectralMetrics`.

The module works on arrays; it imports python-control (and with it matplotlib), so
``rrvctl/__init__.py`` does not import it eagerly.

Notes
-----
Every ISO-type weighting is the product of the analog sections of ISO 2631-1:1997 Annex A
(Table A.1; also ISO 8041-1:2017 clause 5), with ``s = j 2 pi f`` and ``omega_i = 2 pi f_i``:

* band-limiting high pass ``H_h = s^2 / (s^2 + omega_1 s / Q_1 + omega_1^2)`` and low pass
  ``H_l = omega_2^2 / (s^2 + omega_2 s / Q_2 + omega_2^2)``, ``Q_1 = Q_2 = 1/sqrt(2)``;
* acceleration-velocity transition
  ``H_t = (1 + s / omega_3) / (1 + s / (omega_4 Q_4) + s^2 / omega_4^2)``;
* upward step ``H_s = (1 + s / (omega_5 Q_5) + s^2 / omega_5^2)
  / (1 + s / (omega_6 Q_6) + s^2 / omega_6^2) * omega_5^2 / omega_6^2``;
* ``H = K H_h H_l H_t H_s``; a frequency given as infinite drops its section (``H_t = 1`` or
  ``H_s = 1``).

The parameters are in :data:`WK_PARAMETERS`, :data:`WD_PARAMETERS`,
:data:`WB_EN12299_PARAMETERS` and :data:`WB_ISO2631_4_PARAMETERS`, each citing its source.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import control as ct
import numpy as np
import scipy.fft
import scipy.signal
from numpy.typing import ArrayLike

from .exceptions import ParameterError

__all__ = [
    "FILTER_METHODS",
    "NMV_SCALE",
    "SPERLING_AMPLITUDES",
    "SPERLING_SCALE",
    "WB_EN12299_PARAMETERS",
    "WB_ISO2631_4_PARAMETERS",
    "WB_Q_SETS",
    "WD_PARAMETERS",
    "WEIGHTINGS",
    "WK_PARAMETERS",
    "ComfortClasses",
    "ComfortMetrics",
    "SpectralMetrics",
    "WeightingParameters",
    "comfort_metrics",
    "en12299_wb",
    "iso2631_wd",
    "iso2631_wk",
    "nmv_class",
    "nmv_vertical",
    "spectral_metrics",
    "spectral_rms",
    "spectral_sperling_wz",
    "sperling_class",
    "sperling_weighting",
    "sperling_wz",
    "vdv",
    "weight_signal",
    "weighted_rms",
    "weighting",
]

_TWO_PI = 2.0 * math.pi
_BUTTERWORTH_Q = 1.0 / math.sqrt(2.0)


# --------------------------------------------------------------------------------------------
# ISO-type weighting parameters


@dataclass(frozen=True)
class WeightingParameters:
    """Parameters of an ISO 2631-1 Annex A frequency weighting.

    Parameters
    ----------
    f1 : float
        Band-limiting high-pass corner [Hz].
    f2 : float
        Band-limiting low-pass corner [Hz].
    f3 : float
        Acceleration-velocity transition zero [Hz]; ``math.inf`` drops ``H_t``.
    f4 : float
        Acceleration-velocity transition pole pair [Hz]; ``math.inf`` drops ``H_t``.
    q4 : float
        Quality factor of the transition pole pair [-].
    f5 : float
        Upward-step zero pair [Hz]; ``math.inf`` drops ``H_s``.
    q5 : float
        Quality factor of the upward-step zero pair [-].
    f6 : float
        Upward-step pole pair [Hz]; ``math.inf`` drops ``H_s``.
    q6 : float
        Quality factor of the upward-step pole pair [-].
    k : float
        Overall gain factor ``K`` [-].
    source : str
        Where the numbers come from.
    """

    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float
    q5: float
    f6: float
    q6: float
    k: float
    source: str

    def __post_init__(self) -> None:
        for name in ("f1", "f2", "f3", "f4", "q4", "f5", "q5", "f6", "q6", "k"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise ParameterError(f"`{name}` must be a number; got {value!r}")
            if math.isnan(value) or value <= 0.0:
                raise ParameterError(f"`{name}` must be > 0; got {value!r}")
        for name in ("f1", "f2", "q4", "q5", "q6", "k"):
            if math.isinf(getattr(self, name)):
                raise ParameterError(f"`{name}` must be finite; got {getattr(self, name)}")
        if math.isinf(self.f3) != math.isinf(self.f4):
            raise ParameterError(
                f"`f3` and `f4` must be both finite or both infinite [Hz]; got {self.f3}, {self.f4}"
            )
        if math.isinf(self.f5) != math.isinf(self.f6):
            raise ParameterError(
                f"`f5` and `f6` must be both finite or both infinite [Hz]; got {self.f5}, {self.f6}"
            )
        if self.f1 >= self.f2:
            raise ParameterError(f"`f1` must be < `f2` [Hz]; got {self.f1:g} >= {self.f2:g}")


WK_PARAMETERS = WeightingParameters(
    f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35, q6=0.91, k=1.0,
    source="ISO 2631-1:1997 Table A.2 (Wk, vertical, seated/standing/recumbent); identical in "
    "ISO 8041-1:2017 Table 3",
)  # fmt: skip
"""Wk, vertical whole-body weighting of ISO 2631-1:1997 (Table A.2)."""

WD_PARAMETERS = WeightingParameters(
    f1=0.4, f2=100.0, f3=2.0, f4=2.0, q4=0.63, f5=math.inf, q5=1.0, f6=math.inf, q6=1.0, k=1.0,
    source="ISO 2631-1:1997 Table A.2 (Wd, horizontal); identical in ISO 8041-1:2017 Table 3 "
    "and used by EN 12299:2009 for the lateral and longitudinal directions",
)  # fmt: skip
"""Wd, horizontal whole-body weighting of ISO 2631-1:1997 (Table A.2)."""

WB_EN12299_PARAMETERS = WeightingParameters(
    f1=0.4, f2=100.0, f3=16.0, f4=16.0, q4=0.63, f5=2.5, q5=0.8, f6=4.0, q6=0.8, k=1.024,
    source="EN 12299:2009 (and ENV 12299:1999) Wb as quoted in the open implementations "
    "ifs-rwth-aachen/PyRidy pyridy/processing/comfort.py and tobias-bettinger/comfpy "
    "comfpy/filters.py: Q4 = 0.63, Q5 = Q6 = 0.8 and K = 0.4 on the un-normalised upward "
    "step, i.e. K = 0.4 (f6/f5)^2 = 1.024 on the ISO-normalised step used here",
)  # fmt: skip
"""Wb, vertical railway weighting with the Q set of EN 12299:2009 (the default of
:func:`en12299_wb`)."""

WB_ISO2631_4_PARAMETERS = WeightingParameters(
    f1=0.4, f2=100.0, f3=16.0, f4=16.0, q4=0.55, f5=2.5, q5=0.9, f6=4.0, q6=0.95, k=1.024,
    source="ISO 2631-4:2001 Table A.1 and ISO 8041-1:2017 Table 3 (Wb), from BS 6841:1987; "
    "quoted in the Larson Davis HVM200 manual, Table 3.1 (source ISO 8041)",
)  # fmt: skip
"""Wb with the Q set of ISO 2631-4:2001 / ISO 8041-1:2017 / BS 6841:1987."""

WB_Q_SETS = {"en12299": WB_EN12299_PARAMETERS, "iso2631-4": WB_ISO2631_4_PARAMETERS}
"""The two Wb parameter sets in circulation, by the name :func:`en12299_wb` takes."""


def _iso_polynomials(p: WeightingParameters) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator of ``K H_h H_l H_t H_s`` in descending powers of s [rad/s]."""
    w1, w2 = _TWO_PI * p.f1, _TWO_PI * p.f2
    sections = [
        ([1.0, 0.0, 0.0], [1.0, w1 / _BUTTERWORTH_Q, w1**2]),  # H_h, band-limiting high pass
        ([w2**2], [1.0, w2 / _BUTTERWORTH_Q, w2**2]),  # H_l, band-limiting low pass
    ]
    if math.isfinite(p.f3):
        w3, w4 = _TWO_PI * p.f3, _TWO_PI * p.f4
        # H_t = (1 + s/w3) / (1 + s/(w4 q4) + s^2/w4^2), numerator and denominator times w4^2
        sections.append(([w4**2 / w3, w4**2], [1.0, w4 / p.q4, w4**2]))
    if math.isfinite(p.f5):
        w5, w6 = _TWO_PI * p.f5, _TWO_PI * p.f6
        # H_s = (s^2 + w5 s/q5 + w5^2) / (s^2 + w6 s/q6 + w6^2): equal to the ISO form times
        # (w5/w6)^2, so its gain is (w5/w6)^2 at 0 Hz and 1 at high frequency
        sections.append(([1.0, w5 / p.q5, w5**2], [1.0, w6 / p.q6, w6**2]))
    num, den = np.array([p.k]), np.array([1.0])
    for n, d in sections:
        num, den = np.polymul(num, n), np.polymul(den, d)
    return num, den


def _named_tf(
    num: np.ndarray, den: np.ndarray, inputs: str, outputs: str, name: str | None
) -> ct.TransferFunction:
    for label, value in (("inputs", inputs), ("outputs", outputs)):
        if not isinstance(value, str) or not value:
            raise ParameterError(f"`{label}` must be a non-empty signal name; got {value!r}")
        if "." in value:  # python-control 0.10 reserves "sys.signal" for interconnect
            raise ParameterError(
                f"`{label}` must not contain '.' (python-control reserves it for "
                f"'system.signal'); got {value!r}"
            )
    return ct.tf(num, den, inputs=inputs, outputs=outputs, name=name)


# --------------------------------------------------------------------------------------------
# weightings as transfer functions


def iso2631_wk(
    *, inputs: str = "acc", outputs: str = "acc_weighted", name: str | None = None
) -> ct.TransferFunction:
    """ISO 2631-1 frequency weighting Wk (vertical whole-body vibration) as a transfer function.

    Parameters
    ----------
    inputs : str, optional
        Name of the input signal, an acceleration [m/s^2].
    outputs : str, optional
        Name of the output signal, the weighted acceleration [m/s^2].
    name : str, optional
        System name; python-control's generic ``sys[k]`` if omitted.

    Returns
    -------
    control.TransferFunction
        SISO, continuous time, 8 poles: ``W_k(s)`` with s in rad/s, dimensionless gain.

    Notes
    -----
    ISO 2631-1:1997 Annex A, Tables A.1 and A.2 (:data:`WK_PARAMETERS`): f1 = 0.4 Hz,
    f2 = 100 Hz, Q1 = Q2 = 1/sqrt(2); f3 = f4 = 12.5 Hz, Q4 = 0.63; f5 = 2.37 Hz, Q5 = 0.91,
    f6 = 3.35 Hz, Q6 = 0.91; K = 1. Its magnitude reproduces the design-goal factors of
    ISO 8041-1:2017 Annex B, Table B.8 (e.g. 0.4825 at 1 Hz, 1.054 at 6.31 Hz, 0.1339 at
    79.4 Hz) to their four printed figures, and ISO 2631-1 Table 3 (482, 1054, 132 per
    thousand at 1, 6.3, 80 Hz) to one unit of its last digit.
    """
    return _named_tf(*_iso_polynomials(WK_PARAMETERS), inputs, outputs, name)


def iso2631_wd(
    *, inputs: str = "acc", outputs: str = "acc_weighted", name: str | None = None
) -> ct.TransferFunction:
    """ISO 2631-1 frequency weighting Wd (horizontal whole-body vibration) as a transfer function.

    Parameters
    ----------
    inputs, outputs, name : str, optional
        Signal and system names, as in :func:`iso2631_wk`.

    Returns
    -------
    control.TransferFunction
        SISO, continuous time, 6 poles, dimensionless gain.

    Notes
    -----
    ISO 2631-1:1997 Annex A, Table A.2 (:data:`WD_PARAMETERS`): f1 = 0.4 Hz, f2 = 100 Hz,
    f3 = f4 = 2 Hz, Q4 = 0.63, no upward step, K = 1; the same Wd is the lateral and
    longitudinal weighting of EN 12299:2009. Checked against ISO 8041-1:2017 Annex B, Table B.3
    (1.011 at 1 Hz).
    """
    return _named_tf(*_iso_polynomials(WD_PARAMETERS), inputs, outputs, name)


def en12299_wb(
    *,
    q_set: str = "en12299",
    inputs: str = "acc",
    outputs: str = "acc_weighted",
    name: str | None = None,
) -> ct.TransferFunction:
    """EN 12299 frequency weighting Wb (vertical, railway passengers) as a transfer function.

    Parameters
    ----------
    q_set : {"en12299", "iso2631-4"}, optional
        Which of the two published Q sets to use (see Notes).
    inputs, outputs, name : str, optional
        Signal and system names, as in :func:`iso2631_wk`.

    Returns
    -------
    control.TransferFunction
        SISO, continuous time, 8 poles, dimensionless gain.

    Notes
    -----
    Both sets share f1 = 0.4 Hz, f2 = 100 Hz, Q1 = Q2 = 1/sqrt(2), f3 = f4 = 16 Hz,
    f5 = 2.5 Hz, f6 = 4 Hz and the gain K = 1.024 on the ISO-normalised upward step (the
    un-normalised step with K = 0.4 of BS 6841 and EN 12299 is the same function, since
    0.4 (4/2.5)^2 = 1.024). They differ in the quality factors:

    * ``"en12299"`` (default, :data:`WB_EN12299_PARAMETERS`): Q4 = 0.63, Q5 = Q6 = 0.8, the set
      of EN 12299:2009 (and ENV 12299:1999) as quoted by the open EN 12299 implementations
      PyRidy (RWTH Aachen, ``pyridy/processing/comfort.py``) and comfpy
      (``comfpy/filters.py``). The EN text itself was not at hand.
    * ``"iso2631-4"`` (:data:`WB_ISO2631_4_PARAMETERS`): Q4 = 0.55, Q5 = 0.9, Q6 = 0.95, the set
      of BS 6841:1987, ISO 2631-4:2001 Table A.1 and ISO 8041-1:2017 Table 3. Its magnitude
      reproduces ISO 8041-1:2017 Annex B, Table B.1 (0.3853 at 1 Hz, 1.054 at 6.31 Hz).

    The two agree within 1.5 % up to 1 Hz and 5 % up to 2.5 Hz, and differ by up to 13 % near
    16 Hz (the EN set is the higher one there).
    """
    try:
        params = WB_Q_SETS[q_set]
    except (KeyError, TypeError):
        raise ParameterError(
            f"`q_set` must be one of {', '.join(repr(k) for k in WB_Q_SETS)}; got {q_set!r}"
        ) from None
    return _named_tf(*_iso_polynomials(params), inputs, outputs, name)


# Sperling's vertical weighting B(f) as Garg & Dukkipati (1984) give it (the "DB" form, also
# comfpy's Bz):
#   B(f)^2 = 0.588^2 (1.911 f^2 + (0.25 f^2)^2) / ((1 - 0.277 f^2)^2 + (1.563 f - 0.0368 f^3)^2)
# With p = j f (f in Hz) this is |N(p) / D(p)|^2 for
#   N(p) = 0.588 (sqrt(1.911) p + 0.25 p^2),  D(p) = 1 + 1.563 p + 0.277 p^2 + 0.0368 p^3:
#   N(jf) = 0.588 (j sqrt(1.911) f - 0.25 f^2)        -> |N|^2 = 0.588^2 (1.911 f^2 + 0.0625 f^4)
#   D(jf) = (1 - 0.277 f^2) + j (1.563 f - 0.0368 f^3) -> |D|^2 = the denominator above.
# A constant term c in N would add c^2 - 0.5 c f^2 to |N|^2, so N has none. D is Hurwitz
# (all coefficients > 0 and 0.277 * 1.563 > 0.0368 * 1) and N has its zeros at 0 and
# -sqrt(1.911)/0.25 (minimum phase); then p = s / (2 pi).
_SPERLING_GAIN = 0.588
_SPERLING_NUM_P = (0.25, math.sqrt(1.911), 0.0)  # N(p) / 0.588, descending powers of p
_SPERLING_DEN_P = (0.0368, 0.277, 1.563, 1.0)  # D(p), descending powers of p
_SPERLING_EXPONENT = 1.0 / 6.67  # Garg & Dukkipati; 0.15 in some sources (< 0.1 % in Wz)
_CM_PER_M = 100.0


def sperling_weighting(
    *, inputs: str = "acc", outputs: str = "acc_weighted", name: str | None = None
) -> ct.TransferFunction:
    """Sperling's vertical ride-index weighting B(f) as a rational transfer function.

    Parameters
    ----------
    inputs : str, optional
        Name of the input signal, an acceleration [m/s^2 or cm/s^2: the gain is dimensionless].
    outputs : str, optional
        Name of the output signal, the B-weighted acceleration.
    name : str, optional
        System name; python-control's generic ``sys[k]`` if omitted.

    Returns
    -------
    control.TransferFunction
        SISO, continuous time, 2 zeros (one at s = 0) and 3 poles, with
        ``|B(j 2 pi f)| = B(f)`` exactly (to rounding).

    Notes
    -----
    Garg & Dukkipati (Dynamics of Railway Vehicle Systems, 1984) give the vertical weighting as
    a magnitude,
    ``B(f) = 0.588 sqrt((1.911 f^2 + (0.25 f^2)^2) / ((1 - 0.277 f^2)^2
    + (1.563 f - 0.0368 f^3)^2))`` with f in Hz. With ``p = j f`` it is ``|N(p) / D(p)|`` for
    ``N(p) = 0.588 (sqrt(1.911) p + 0.25 p^2)`` and
    ``D(p) = 1 + 1.563 p + 0.277 p^2 + 0.0368 p^3``; substituting ``p = s / (2 pi)`` gives the
    transfer function in s. Among the factorisations with this magnitude it is the stable,
    minimum-phase one. The lateral weighting of the same method is ``1.25 B(f)``.
    """
    scale = np.array([_TWO_PI ** -(len(_SPERLING_NUM_P) - 1 - i) for i in range(3)])
    num = _SPERLING_GAIN * np.array(_SPERLING_NUM_P) * scale
    scale_den = np.array([_TWO_PI ** -(len(_SPERLING_DEN_P) - 1 - i) for i in range(4)])
    den = np.array(_SPERLING_DEN_P) * scale_den
    num, den = num / den[0], den / den[0]
    return _named_tf(num, den, inputs, outputs, name)


WEIGHTINGS: dict[str, Callable[..., ct.TransferFunction]] = {
    "wk": iso2631_wk,
    "wd": iso2631_wd,
    "wb": en12299_wb,
    "sperling": sperling_weighting,
}
"""Weighting constructors by name, as :func:`weighting` and the metrics take them."""


def weighting(name: str, /, **kwargs: Any) -> ct.TransferFunction:
    """Look up a frequency weighting by name.

    Parameters
    ----------
    name : {"wk", "wd", "wb", "sperling"}
        Weighting name (case-insensitive; positional only).
    **kwargs
        Passed to the constructor: ``inputs``, ``outputs``, ``name`` (the system name) for all,
        ``q_set`` for ``"wb"``.

    Returns
    -------
    control.TransferFunction
        The weighting (see :func:`iso2631_wk`, :func:`iso2631_wd`, :func:`en12299_wb`,
        :func:`sperling_weighting`).

    Raises
    ------
    ParameterError
        If the name is unknown; the message lists the valid names.
    """
    key = name.lower() if isinstance(name, str) else name
    if key not in WEIGHTINGS:
        raise ParameterError(
            f"`weighting` must be one of {', '.join(repr(k) for k in WEIGHTINGS)}; got {name!r}"
        )
    return WEIGHTINGS[key](**kwargs)


# --------------------------------------------------------------------------------------------
# input validation


def _resolve_weighting(weighting_: str | ct.TransferFunction | None) -> ct.TransferFunction | None:
    if weighting_ is None:
        return None
    if isinstance(weighting_, ct.TransferFunction):
        sys = weighting_
        if sys.ninputs != 1 or sys.noutputs != 1:
            raise ParameterError(
                f"`weighting` must be SISO; got {sys.noutputs} outputs x {sys.ninputs} inputs"
            )
        if not ct.isctime(sys, strict=True):
            raise ParameterError(f"`weighting` must be continuous time; got dt = {sys.dt}")
        poles = ct.poles(sys)
        if poles.size and np.max(poles.real) >= 0.0:
            raise ParameterError(
                "`weighting` must be stable (all poles in the open left half plane); got a pole "
                f"at {poles[np.argmax(poles.real)]:.6g} [rad/s]"
            )
        num, den = _num_den(sys)
        if np.trim_zeros(num, "f").size > np.trim_zeros(den, "f").size:
            raise ParameterError("`weighting` must be proper (numerator degree <= denominator)")
        return sys
    return weighting(weighting_)


def _num_den(sys: ct.TransferFunction) -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator coefficients of a SISO TF, descending powers of s."""
    return np.asarray(sys.num_list[0][0], float), np.asarray(sys.den_list[0][0], float)


def _response(sys: ct.TransferFunction, freq_hz: np.ndarray) -> np.ndarray:
    """Complex frequency response of a SISO TF at ``freq_hz`` [Hz]."""
    num, den = _num_den(sys)
    s = 1j * _TWO_PI * freq_hz
    return np.polyval(num, s) / np.polyval(den, s)


def _signal(timepts: ArrayLike | float, acc: ArrayLike) -> tuple[float, np.ndarray]:
    """Validate an evenly sampled record; return (dt [s], acc as a float array)."""
    a = np.asarray(acc, dtype=float)
    if a.ndim != 1:
        raise ParameterError(f"`acc` must be a 1-D array; got shape {a.shape}")
    if a.size < 2:
        raise ParameterError(f"`acc` must have at least 2 samples; got {a.size}")
    bad = np.flatnonzero(~np.isfinite(a))
    if bad.size:
        raise ParameterError(f"`acc` must be finite; got {a[bad[0]]} at index {bad[0]}")
    t = np.asarray(timepts, dtype=float)
    if t.ndim == 0:
        dt = float(t)
        if not math.isfinite(dt) or dt <= 0.0:
            raise ParameterError(f"`timepts` as a sampling interval must be > 0 [s]; got {dt}")
        return dt, a
    if t.ndim != 1:
        raise ParameterError(f"`timepts` must be a 1-D array or a scalar dt; got shape {t.shape}")
    if t.size != a.size:
        raise ParameterError(
            f"`acc` must have the same length as `timepts` ({t.size}); got {a.size}"
        )
    if not np.all(np.isfinite(t)):
        raise ParameterError("`timepts` must be finite")
    steps = np.diff(t)
    dt = (t[-1] - t[0]) / (t.size - 1)
    if dt <= 0.0 or np.min(steps) <= 0.0:
        raise ParameterError("`timepts` must be strictly increasing")
    spread = float(np.max(np.abs(steps - dt)))
    if spread > 1e-6 * dt:
        raise ParameterError(
            f"`timepts` must be evenly spaced (steps within 1e-6 of dt = {dt:g} s); steps vary "
            f"by {spread:.3g} s"
        )
    return float(dt), a


def _spectrum(freq_hz: ArrayLike, psd: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    f = np.asarray(freq_hz, dtype=float)
    g = np.asarray(psd, dtype=float)
    if f.ndim != 1 or f.size < 2:
        raise ParameterError(f"`freq_hz` must be a 1-D array of >= 2 points; got shape {f.shape}")
    if g.shape != f.shape:
        raise ParameterError(f"`psd` must have the shape of `freq_hz` {f.shape}; got {g.shape}")
    if not np.all(np.isfinite(f)) or f[0] < 0.0 or np.any(np.diff(f) <= 0.0):
        raise ParameterError("`freq_hz` must be finite, >= 0 and strictly increasing [Hz]")
    bad = np.flatnonzero(~np.isfinite(g) | (g < 0.0))
    if bad.size:
        raise ParameterError(
            f"`psd` must be finite and >= 0 [(m/s^2)^2/Hz]; got {g[bad[0]]} at index {bad[0]}"
        )
    return f, g


# --------------------------------------------------------------------------------------------
# weighting a time history

_SETTLE_DECADES = 9.0  # zero padding lets the slowest pole decay by 1e-9 before wrapping


def _filter_fft(sys: ct.TransferFunction, a: np.ndarray, dt: float) -> np.ndarray:
    n = a.size
    poles = ct.poles(sys)
    sigma = float(np.min(-poles.real)) if poles.size else math.inf
    n_settle = math.ceil(_SETTLE_DECADES * math.log(10.0) / (sigma * dt)) if sigma > 0 else n
    nfft = scipy.fft.next_fast_len(n + min(n_settle, 10 * n), real=True)
    freq = np.fft.rfftfreq(nfft, dt)
    spec = np.fft.rfft(a, nfft) * _response(sys, freq)
    return np.fft.irfft(spec, nfft)[:n]


def _filter_bilinear(sys: ct.TransferFunction, a: np.ndarray, dt: float) -> np.ndarray:
    z, p, k = scipy.signal.tf2zpk(*_num_den(sys))
    zd, pd, kd = scipy.signal.bilinear_zpk(z, p, k, fs=1.0 / dt)
    return scipy.signal.sosfilt(scipy.signal.zpk2sos(zd, pd, kd), a)


FILTER_METHODS: dict[str, Callable[[ct.TransferFunction, np.ndarray, float], np.ndarray]] = {
    "fft": _filter_fft,
    "bilinear": _filter_bilinear,
}
"""Ways of applying an analog weighting to a sampled record (see :func:`weight_signal`)."""


def weight_signal(
    timepts: ArrayLike | float,
    acc: ArrayLike,
    weighting: str | ct.TransferFunction | None = "wk",
    *,
    method: str = "fft",
) -> np.ndarray:
    """Apply a frequency weighting to an evenly sampled acceleration record.

    Parameters
    ----------
    timepts : array_like, shape (n,), or float
        Sample times [s], evenly spaced, or the sampling interval ``dt`` [s].
    acc : array_like, shape (n,)
        Acceleration [m/s^2].
    weighting : {"wk", "wd", "wb", "sperling"}, control.TransferFunction or None, optional
        The weighting by name (:data:`WEIGHTINGS`), a stable, proper, continuous-time SISO
        transfer function, or None for no weighting (``acc`` is returned as a float array).
    method : {"fft", "bilinear"}, optional
        ``"fft"`` (default) multiplies the record's spectrum by the exact analog response
        ``H(j 2 pi f)`` at every DFT bin up to the Nyquist frequency; ``"bilinear"`` runs the
        causal Tustin-discretised filter (second-order sections), whose frequency axis is
        warped by ``tan(pi f dt) / (pi f dt)``: 0.1 % at f = fs/60, 3.3 % at f = fs/10.

    Returns
    -------
    numpy.ndarray, shape (n,)
        Weighted acceleration [m/s^2].

    Notes
    -----
    Both methods start the filter at rest before the first sample, like an instrument switched
    on at ``timepts[0]`` or ``forced_response`` from zero state: the output holds the start-up
    transient. For ``"fft"`` the record is zero-padded until the slowest pole of the weighting
    has decayed by 1e-9 (about 11.7 s for Wk, whose slowest poles are the 0.4 Hz high pass),
    so the response does not wrap around; above 100 Hz the band-limited response is slightly
    non-causal, a negligible effect since the weightings fall off as ``f^-3`` there.

    Every named weighting has zero gain at 0 Hz, so for them the record's mean is removed
    first: the output is the same up to the start-up transient of a step, which this removes
    (a record that carries gravity would otherwise ring for seconds).
    """
    dt, a = _signal(timepts, acc)
    sys = _resolve_weighting(weighting)
    if method not in FILTER_METHODS:
        raise ParameterError(
            f"`method` must be one of {', '.join(repr(k) for k in FILTER_METHODS)}; got {method!r}"
        )
    if sys is None:
        return a.copy()
    if _num_den(sys)[0][-1] == 0.0:  # zero gain at 0 Hz: the mean only feeds a start-up transient
        a = a - np.mean(a)
    return FILTER_METHODS[method](sys, a, dt)


# --------------------------------------------------------------------------------------------
# time-domain metrics


def weighted_rms(
    timepts: ArrayLike | float,
    acc: ArrayLike,
    weighting: str | ct.TransferFunction | None = "wk",
    *,
    method: str = "fft",
) -> float:
    """Frequency-weighted r.m.s. acceleration over the whole record.

    Parameters
    ----------
    timepts, acc : array_like or float
        The record, as in :func:`weight_signal`.
    weighting : str, control.TransferFunction or None, optional
        See :func:`weight_signal`; default Wk. None gives the unweighted r.m.s.
    method : {"fft", "bilinear"}, optional
        See :func:`weight_signal`.

    Returns
    -------
    float
        ``a_w = sqrt(mean(a_w(t)^2))`` [m/s^2].

    Notes
    -----
    ISO 2631-1:1997 clause 6.1, Formula (1), with the record length as the measurement time.
    """
    a_w = weight_signal(timepts, acc, weighting, method=method)
    return float(np.sqrt(np.mean(a_w**2)))


def vdv(
    timepts: ArrayLike | float,
    acc: ArrayLike,
    weighting: str | ct.TransferFunction | None = "wk",
    *,
    method: str = "fft",
) -> float:
    """Fourth-power vibration dose value over the whole record.

    Parameters
    ----------
    timepts, acc : array_like or float
        The record, as in :func:`weight_signal`.
    weighting : str, control.TransferFunction or None, optional
        See :func:`weight_signal`; default Wk.
    method : {"fft", "bilinear"}, optional
        See :func:`weight_signal`.

    Returns
    -------
    float
        ``VDV = (integral a_w(t)^4 dt)^(1/4)`` [m/s^1.75], the integral as the sum over the
        samples times ``dt``.

    Notes
    -----
    ISO 2631-1:1997 clause 6.3.2, Formula (5). For a sine of amplitude ``A`` over a whole
    number of periods, ``VDV = A (3 T / 8)^(1/4)``.
    """
    dt, _ = _signal(timepts, acc)
    a_w = weight_signal(timepts, acc, weighting, method=method)
    return float((np.sum(a_w**4) * dt) ** 0.25)


SPERLING_AMPLITUDES = ("rms", "peak")
"""Amplitude conventions of :func:`sperling_wz` and :func:`spectral_sperling_wz`."""


def _wz_from_mean_square(mean_square: float, amplitude: str) -> float:
    """Wz from the B-weighted mean square [(m/s^2)^2]."""
    if amplitude not in SPERLING_AMPLITUDES:
        raise ParameterError(
            f"`amplitude` must be one of {', '.join(repr(k) for k in SPERLING_AMPLITUDES)}; "
            f"got {amplitude!r}"
        )
    factor = 2.0 if amplitude == "peak" else 1.0
    return float((factor * _CM_PER_M**2 * mean_square) ** _SPERLING_EXPONENT)


def sperling_wz(
    timepts: ArrayLike | float,
    acc: ArrayLike,
    *,
    amplitude: str = "rms",
    method: str = "fft",
) -> float:
    """Sperling's ride index Wz (vertical) of an acceleration record.

    Parameters
    ----------
    timepts : array_like, shape (n,), or float
        Sample times [s], evenly spaced, or the sampling interval ``dt`` [s].
    acc : array_like, shape (n,)
        Vertical acceleration [m/s^2] (converted to cm/s^2 inside).
    amplitude : {"rms", "peak"}, optional
        ``"rms"`` (default) is the spectral definition (Garg & Dukkipati 1984); ``"peak"``
        doubles the integral so that a sine gives Sperling's classic single-frequency value
        (see Notes).
    method : {"fft", "bilinear"}, optional
        How the B weighting is applied (see :func:`weight_signal`).

    Returns
    -------
    float
        Wz [-].

    Notes
    -----
    Garg & Dukkipati (1984): ``Wz = (integral B(f)^2 G_a(f) df)^(1/6.67)`` with ``G_a`` the
    one-sided PSD of the acceleration in (cm/s^2)^2/Hz. By Parseval's theorem the integral is
    the mean square of the B-weighted acceleration, which is what is computed here (the
    B weighting of :func:`sperling_weighting`, filter at rest before the first sample); it
    matches :func:`spectral_sperling_wz` on the record's PSD.

    For a sine of amplitude ``A`` [cm/s^2] at ``f`` the definition gives
    ``Wz = (A^2 B(f)^2 / 2)^(1/6.67)``, whereas Sperling's single-frequency index
    ``Wz = 0.896 (A^3 F(f) / f)^(1/10)`` (peak amplitude; ``B(f)^3`` is a fit of
    ``0.896^10 F(f) / f``) is ``(A^2 B(f)^2)^(1/6.67)``: 2^-0.15 = 0.90 of it. Some
    implementations (comfpy, for one) double the integral to close that gap; ``amplitude="peak"``
    does so. The Wz scale words (:func:`sperling_class`) were set on the classic index.

    The integral runs over the whole band up to the Nyquist frequency; B(f) falls off only as
    ``1/f`` above 30 Hz, where Sperling's method is not defined, so sample the record no finer
    than the content of interest or weight the PSD explicitly with
    :func:`spectral_sperling_wz`.
    """
    a_b = weight_signal(timepts, acc, "sperling", method=method)
    return _wz_from_mean_square(float(np.mean(a_b**2)), amplitude)


def nmv_vertical(
    timepts: ArrayLike | float,
    acc: ArrayLike,
    *,
    window: float = 5.0,
    q_set: str = "en12299",
    method: str = "fft",
) -> float:
    """Vertical part of the EN 12299 mean comfort index, ``N_MV = 6 a_ZP95^Wb``.

    Parameters
    ----------
    timepts : array_like, shape (n,), or float
        Sample times [s], evenly spaced, or the sampling interval ``dt`` [s].
    acc : array_like, shape (n,)
        Vertical car-body floor acceleration [m/s^2].
    window : float, optional
        Length of the consecutive r.m.s. blocks [s]; EN 12299 uses 5 s.
    q_set : {"en12299", "iso2631-4"}, optional
        Wb parameter set (see :func:`en12299_wb`).
    method : {"fft", "bilinear"}, optional
        How the Wb weighting is applied (see :func:`weight_signal`).

    Returns
    -------
    float
        ``N_MV`` [-] computed from the vertical acceleration alone.

    Raises
    ------
    ParameterError
        If the record is shorter than one window.

    Notes
    -----
    EN 12299:2009 clause 6.7.2 (standard method): ``N_MV = 6 sqrt((a_XP95^Wd)^2
    + (a_YP95^Wd)^2 + (a_ZP95^Wb)^2)``, each term the 95th percentile of the r.m.s. values of
    the weighted acceleration over consecutive 5-s blocks (60 blocks in a 5-min test zone).
    A pitch-plane model has no lateral or longitudinal car-body acceleration, so only the
    vertical term is kept: the result is the full N_MV only if the other two are negligible.

    Rules here: the record is cut into ``floor(n / m)`` consecutive blocks of
    ``m = round(window / dt)`` samples, a trailing part shorter than a block is dropped, every
    complete block counts (the record need not be 5 min), and the percentile is numpy's
    linear interpolation. With a single block ``a_ZP95`` is that block's r.m.s. A record shorter
    than one block is an error: there is no 5-s r.m.s. value to take a percentile of.
    """
    dt, a = _signal(timepts, acc)
    if isinstance(window, bool) or not isinstance(window, int | float) or not window > 0.0:
        raise ParameterError(f"`window` must be > 0 [s]; got {window!r}")
    m = round(window / dt)
    if m < 1 or a.size < m:
        raise ParameterError(
            f"`acc` must span at least `window` = {window:g} s for N_MV; got {a.size} samples "
            f"= {a.size * dt:g} s"
        )
    a_w = weight_signal(dt, a, en12299_wb(q_set=q_set), method=method)
    blocks = a_w[: (a.size // m) * m].reshape(-1, m)
    rms_blocks = np.sqrt(np.mean(blocks**2, axis=1))
    return float(6.0 * np.percentile(rms_blocks, 95.0))


# --------------------------------------------------------------------------------------------
# comfort scales

SPERLING_SCALE = (
    (1.0, "very good"),
    (2.0, "good"),
    (3.0, "satisfactory"),
    (4.0, "acceptable for running"),
    (4.5, "not acceptable for running"),
    (5.0, "dangerous"),
)
"""Sperling's ride-quality scale of the index Wz: (scale mark, word), from "1 very good" to
"4.5 not acceptable", as railway-dynamics texts tabulate it
(e.g. Garg & Dukkipati, Dynamics of Railway Vehicle Systems, 1984). Sperling's separate
ride-comfort (vibration sensitivity) scale, 1 "just noticeable" ... 4 "extremely unpleasant",
is not used here."""

NMV_SCALE = (
    (1.0, "very comfortable"),
    (2.0, "comfortable"),
    (4.0, "medium"),
    (5.0, "uncomfortable"),
    (math.inf, "very uncomfortable"),
)
"""EN 12299:2009 mean comfort scale: (upper bound, exclusive; word)."""


def _index_value(label: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating | np.integer):
        raise ParameterError(f"`{label}` must be a number; got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value < 0.0:
        raise ParameterError(f"`{label}` must be finite and >= 0; got {value}")
    return value


def sperling_class(wz: float) -> str:
    """Word of Sperling's ride-index scale for a Wz value.

    Parameters
    ----------
    wz : float
        Sperling ride index [-], >= 0.

    Returns
    -------
    str
        The word of the smallest scale mark of :data:`SPERLING_SCALE` not below ``wz``
        (rounding up, the safe side): <= 1 "very good", <= 2 "good", <= 3 "satisfactory",
        <= 4 "acceptable for running", <= 4.5 "not acceptable for running", above that
        "dangerous".

    Notes
    -----
    Sperling's scale marks (1 very good, 2 good, 3 satisfactory, 4 acceptable for running,
    4.5 not acceptable for running, 5 dangerous) are points, not bands; reading each value as
    its next mark up is this module's rule.
    """
    value = _index_value("wz", wz)
    for mark, word in SPERLING_SCALE[:-1]:
        if value <= mark:
            return word
    return SPERLING_SCALE[-1][1]


def nmv_class(nmv: float) -> str:
    """Word of the EN 12299 mean comfort scale for an N_MV value.

    Parameters
    ----------
    nmv : float
        Mean comfort index N_MV [-], >= 0.

    Returns
    -------
    str
        N < 1 "very comfortable", 1 <= N < 2 "comfortable", 2 <= N < 4 "medium",
        4 <= N < 5 "uncomfortable", N >= 5 "very uncomfortable" (:data:`NMV_SCALE`).

    Notes
    -----
    EN 12299:2009 clause 6.7.2, comfort scale of the mean comfort index.
    """
    value = _index_value("nmv", nmv)
    for bound, word in NMV_SCALE:
        if value < bound:
            return word
    return NMV_SCALE[-1][1]  # pragma: no cover - the last bound is infinite


# --------------------------------------------------------------------------------------------
# bundles


@dataclass(frozen=True)
class ComfortClasses:
    """Comfort-scale words of a record.

    Parameters
    ----------
    sperling : str
        :func:`sperling_class` of the Sperling index.
    nmv : str or None
        :func:`nmv_class` of N_MV, or None when N_MV could not be computed.
    """

    sperling: str
    nmv: str | None

    def as_dict(self) -> dict[str, str | None]:
        """The words as a JSON-friendly dict with keys ``sperling`` and ``nmv``."""
        return {"sperling": self.sperling, "nmv": self.nmv}


@dataclass(frozen=True)
class ComfortMetrics:
    """Ride-comfort metrics of one vertical acceleration record.

    Parameters
    ----------
    rms : float
        Unweighted r.m.s. acceleration [m/s^2].
    weighted_rms : float
        ISO 2631-1 Wk-weighted r.m.s. acceleration [m/s^2].
    vdv : float
        Wk-weighted vibration dose value [m/s^1.75].
    sperling_wz : float
        Sperling ride index Wz [-] (spectral definition, ``amplitude="rms"``).
    nmv : float or None
        Vertical EN 12299 mean comfort index ``6 a_ZP95^Wb`` [-]; None if the record is
        shorter than the 5-s r.m.s. window.
    classes : ComfortClasses
        Scale words of ``sperling_wz`` and ``nmv``.
    """

    rms: float
    weighted_rms: float
    vdv: float
    sperling_wz: float
    nmv: float | None
    classes: ComfortClasses

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly dict: ``rms``, ``weighted_rms``, ``sperling_wz``, ``nmv``, ``vdv``
        (floats, ``nmv`` may be None) and ``classes`` (dict of words)."""
        return {
            "rms": self.rms,
            "weighted_rms": self.weighted_rms,
            "sperling_wz": self.sperling_wz,
            "nmv": self.nmv,
            "vdv": self.vdv,
            "classes": self.classes.as_dict(),
        }


_NMV_WINDOW = 5.0  # EN 12299:2009 r.m.s. block length [s]


def comfort_metrics(
    timepts: ArrayLike | float, acc: ArrayLike, *, method: str = "fft"
) -> ComfortMetrics:
    """All ride-comfort metrics of a vertical acceleration record.

    Parameters
    ----------
    timepts : array_like, shape (n,), or float
        Sample times [s], evenly spaced, or the sampling interval ``dt`` [s].
    acc : array_like, shape (n,)
        Vertical car-body acceleration [m/s^2], gravity excluded.
    method : {"fft", "bilinear"}, optional
        How the weightings are applied (see :func:`weight_signal`).

    Returns
    -------
    ComfortMetrics
        Unweighted and Wk-weighted r.m.s., Wk VDV, Sperling Wz, vertical N_MV (None for a record
        shorter than 5 s) and their scale words.
    """
    dt, a = _signal(timepts, acc)
    wz = sperling_wz(dt, a, method=method)
    duration_ok = a.size >= round(_NMV_WINDOW / dt)
    nmv = nmv_vertical(dt, a, window=_NMV_WINDOW, method=method) if duration_ok else None
    a_wk = weight_signal(dt, a, "wk", method=method)
    return ComfortMetrics(
        rms=float(np.sqrt(np.mean(a**2))),
        weighted_rms=float(np.sqrt(np.mean(a_wk**2))),
        vdv=float((np.sum(a_wk**4) * dt) ** 0.25),
        sperling_wz=wz,
        nmv=nmv,
        classes=ComfortClasses(
            sperling=sperling_class(wz), nmv=None if nmv is None else nmv_class(nmv)
        ),
    )


# --------------------------------------------------------------------------------------------
# spectral (frequency-domain) metrics


def _integrate(f: np.ndarray, y: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(f)))


def spectral_rms(
    freq_hz: ArrayLike, psd: ArrayLike, weighting: str | ct.TransferFunction | None = None
) -> float:
    """R.m.s. value of an acceleration from its one-sided PSD, optionally weighted.

    Parameters
    ----------
    freq_hz : array_like, shape (m,)
        Frequency grid [Hz], strictly increasing, >= 0.
    psd : array_like, shape (m,)
        One-sided acceleration PSD on the grid [(m/s^2)^2/Hz].
    weighting : str, control.TransferFunction or None, optional
        Weighting by name (:data:`WEIGHTINGS`) or as a stable SISO transfer function; None
        (default) for the plain r.m.s.

    Returns
    -------
    float
        ``sqrt(integral |W(j 2 pi f)|^2 G(f) df)`` [m/s^2], trapezoidal rule on the grid.

    Notes
    -----
    The spectral counterpart of :func:`weighted_rms` (ISO 2631-1 clause 6.1 with Parseval's
    theorem); for a linear model ``G(f) = |H_acc(j 2 pi f)|^2 G_input(f)``. The grid must
    cover the band where ``|W|^2 G`` matters; nothing outside it is counted.
    """
    f, g = _spectrum(freq_hz, psd)
    sys = _resolve_weighting(weighting)
    w2 = 1.0 if sys is None else np.abs(_response(sys, f)) ** 2
    return math.sqrt(_integrate(f, w2 * g))


def spectral_sperling_wz(freq_hz: ArrayLike, psd: ArrayLike, *, amplitude: str = "rms") -> float:
    """Sperling's ride index Wz (vertical) from a one-sided acceleration PSD.

    Parameters
    ----------
    freq_hz : array_like, shape (m,)
        Frequency grid [Hz], strictly increasing, >= 0.
    psd : array_like, shape (m,)
        One-sided vertical acceleration PSD [(m/s^2)^2/Hz] (converted to (cm/s^2)^2/Hz inside).
    amplitude : {"rms", "peak"}, optional
        Amplitude convention, as in :func:`sperling_wz`.

    Returns
    -------
    float
        ``Wz = (integral B(f)^2 G_a(f) df)^(1/6.67)`` [-], trapezoidal rule on the grid
        (doubled integral for ``amplitude="peak"``).

    Notes
    -----
    Garg & Dukkipati (1984), with B(f) from :func:`sperling_weighting`; see :func:`sperling_wz`
    for the amplitude convention and the band.
    """
    rms_b = spectral_rms(freq_hz, psd, "sperling")
    return _wz_from_mean_square(rms_b**2, amplitude)


@dataclass(frozen=True)
class SpectralMetrics:
    """Ride-comfort metrics of a stationary acceleration given by its PSD.

    Parameters
    ----------
    rms : float
        Unweighted r.m.s. acceleration [m/s^2].
    weighted_rms : float
        ISO 2631-1 Wk-weighted r.m.s. acceleration [m/s^2].
    weighted_rms_wb : float
        EN 12299 Wb-weighted r.m.s. acceleration [m/s^2] (``en12299`` Q set).
    sperling_wz : float
        Sperling ride index Wz [-] (spectral definition).
    """

    rms: float
    weighted_rms: float
    weighted_rms_wb: float
    sperling_wz: float

    def as_dict(self) -> dict[str, float]:
        """JSON-friendly dict with the field names as keys."""
        return dataclasses.asdict(self)


def spectral_metrics(freq_hz: ArrayLike, psd_acc: ArrayLike) -> SpectralMetrics:
    """Ride-comfort metrics of a stationary vertical acceleration from its one-sided PSD.

    Parameters
    ----------
    freq_hz : array_like, shape (m,)
        Frequency grid [Hz], strictly increasing, >= 0.
    psd_acc : array_like, shape (m,)
        One-sided vertical acceleration PSD [(m/s^2)^2/Hz].

    Returns
    -------
    SpectralMetrics
        Unweighted, Wk- and Wb-weighted r.m.s. and Sperling Wz.

    Notes
    -----
    ``6 * weighted_rms_wb`` is the N_MV of a record whose 5-s r.m.s. values do not scatter; a
    real Gaussian record's 95th percentile lies above its overall r.m.s., so the spectral value
    is a lower estimate of :func:`nmv_vertical`.
    """
    f, g = _spectrum(freq_hz, psd_acc)
    return SpectralMetrics(
        rms=spectral_rms(f, g),
        weighted_rms=spectral_rms(f, g, "wk"),
        weighted_rms_wb=spectral_rms(f, g, "wb"),
        sperling_wz=spectral_sperling_wz(f, g),
    )
