"""Stochastic ride analysis on a random track: spectral (linear model) and Monte Carlo.

Two ways to the ride comfort of the vehicle running at a constant speed over a stationary random
track profile (:class:`~rrvctl.excitation.RandomProfile`, FRA or German spectrum):

* :func:`spectral_response`: the linear model's exact frequency response from the track profile
  to the outputs, with the wheelbase delays
  (:func:`rrvctl.analysis.closed_loop_frequency_response`: with a controller, the sampled loop
  that runs, actuator servo, computation delay and zero-order hold included; ``ideal=True``
  the paper's continuous ideal-actuator loop), times the profile's temporal PSD,
  ``G_y(f) = |H(j 2 pi f)|^2 G_eta(f)``. R.m.s. values, the ISO 2631 Wk- and EN 12299
  Wb-weighted r.m.s. and Sperling's Wz follow from integrals of ``G_y``
  (:func:`rrvctl.comfort.spectral_metrics`), without any simulation.
* :func:`montecarlo`: time-domain runs of :func:`rrvctl.simulate.simulate` over several
  realisations (seeds) of the profile, with the linear or the nonlinear (Hertz, loss of contact)
  contact, the start-up transient discarded, the metrics of
  :func:`rrvctl.comfort.comfort_metrics` averaged over the seeds.

:func:`speed_sweep` tabulates either against speed for several controllers
(:class:`SpeedSweep`, plotted by :func:`rrvctl.plots.plot_speed_sweep`).

Both give a :class:`StochasticMetrics`, so the two methods compare key by key.

Notes
-----
Temporal PSD (:func:`temporal_psd`). A profile of one-sided spatial PSD ``S(Omega)``
[m^2/(rad/m)] passed at speed ``V`` is seen by a wheel as the time signal ``eta(V t)``, of
one-sided PSD ``G(f) = S(2 pi f / V) 2 pi / V`` [m^2/Hz]: with ``Omega = 2 pi f / V``,
``G(f) df = S(Omega) dOmega``, so the variance over the mapped band is the same (the variance
check in the tests). It is ``2 pi`` times :meth:`RandomProfile.temporal_psd
<rrvctl.excitation.RandomProfile.temporal_psd>`, which is per rad/s.

N_MV. The EN 12299 index is ``6 a_ZP95^Wb``, the 95th percentile of 5-s r.m.s. values. A PSD
gives no percentile; :class:`StochasticMetrics` from :func:`spectral_response` reports
``nmv = 6 a_Wb,rms``, the Gaussian stationary estimate: the value for 5-s r.m.s. values that do
not scatter, hence below the 95th percentile of a real record's blocks. With ``B_e`` the
statistical bandwidth of the Wb-weighted acceleration the block values scatter by
``1 / (2 sqrt(5 s B_e))`` (10-20 % for the default preset), and
:meth:`SpectralResponse.nmv_percentile` (``nmv_p95`` in the JSON) accounts for it.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._provenance import track_preset
from ._validation import entry
from ._version import __version__
from .actuator import order_words
from .analysis import closed_loop_frequency_response
from .comfort import comfort_metrics, spectral_metrics, spectral_rms, weighted_rms
from .comfort import weighting as weighting_tf
from .exceptions import ParameterError
from .excitation import RandomProfile
from .executors import Executor, resolve_executor
from .model.coupled import CoupledModel
from .stability import classify_stability

__all__ = [
    "COMFORT_OUTPUT",
    "DEFAULT_BAND",
    "DEFAULT_OUTPUTS",
    "DEFAULT_SETTLE_TIME",
    "METRICS",
    "MonteCarloResult",
    "SpectralResponse",
    "SpeedSweep",
    "StochasticMetrics",
    "check_closed_loop_stable",
    "default_discard",
    "frequency_grid",
    "montecarlo",
    "profile_grid",
    "spectral_response",
    "speed_sweep",
    "temporal_psd",
]

COMFORT_OUTPUT = "carbody.acc_z"
"""The output whose comfort metrics are computed (car-body vertical acceleration [m/s^2])."""

DEFAULT_OUTPUTS = ("carbody.acc_z", "carbody.acc_pitch", "secondary1.stroke", "secondary2.stroke")
"""Outputs of :func:`spectral_response` and :func:`montecarlo` unless told otherwise."""

DEFAULT_BAND = (0.01, 100.0)
"""Frequency band [Hz] the spectral grid is clipped to (with the profile's band at the speed).

The profile's own band, ``V / 304.8 m`` to ``V / 1.524 m`` by default, lies inside it from
3 m/s to 150 m/s, so the spectral input is the one the Monte Carlo runs see. The comfort
metrics alone would allow 0.1 Hz (below it the passive car-body acceleration PSD falls as
``f^2`` and the weightings cut off at 0.4 Hz), but a controller that holds the car body at an
absolute height (PID on ``carbody.z``, LQR) makes the strokes follow the track down to the
longest wavelengths: for the GA-tuned PID at 15 m/s on the German spectrum, 0.1 Hz would miss
a quarter of the stroke r.m.s. Above 100 Hz the weightings fall as ``f^-3`` (Wk, Wb) and
Sperling's B(f) is not defined."""

DEFAULT_SETTLE_TIME = 3.0
"""Time [s] allowed, after the profile's ramp and the wheelbase have passed, for the start-up
transient to decay before a Monte Carlo record is analysed: 3.6 time constants of the
car-body bounce of the default preset (1.12 Hz, damping ratio 0.17, ``1 / (zeta omega)`` =
0.84 s), so about 3 % of a start-up amplitude that the 5-m ramp already keeps small."""

_EDGE_RTOL = 1e-12  # rounding of 2 pi (V / wavelength) / V against 2 pi / wavelength
_POINTS_PER_DECADE = 200  # log spacing 1.2 %: >= 5 points per half-power band for zeta >= 0.03
_POINTS_PER_RIPPLE = 8  # points per period 1 / tau_max of the wheelbase-filter ripple in f

METRICS = ("rms", "weighted_rms", "weighted_rms_wb", "sperling_wz", "nmv")
"""The comfort metrics of :class:`StochasticMetrics` (car-body vertical acceleration)."""


# --------------------------------------------------------------------------------------------
# helpers


def _positive(path: str, value: Any, unit: str, *, allow_zero: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        raise ParameterError(f"`{path}` must be a number [{unit}]; got {value!r}")
    value = float(value)
    if not math.isfinite(value) or value < 0.0 or (value == 0.0 and not allow_zero):
        rule = ">= 0" if allow_zero else "> 0"
        raise ParameterError(f"`{path}` must be finite and {rule} [{unit}]; got {value!r}")
    return value


def _profile(profile: Any, what: str = "profile") -> RandomProfile:
    if not isinstance(profile, RandomProfile):
        raise ParameterError(
            f"`{what}` must be a RandomProfile (fra or german spectrum); got {profile!r}"
        )
    return profile


ProfileFactory = Callable[[int], RandomProfile]


def _factory(profile_factory: RandomProfile | ProfileFactory) -> ProfileFactory:
    """A seed -> profile callable: a RandomProfile is re-seeded with ``dataclasses.replace``."""
    if isinstance(profile_factory, RandomProfile):
        template = profile_factory
        return lambda seed: dataclasses.replace(template, seed=seed)
    if not callable(profile_factory):
        raise ParameterError(
            "`profile_factory` must be a RandomProfile or a callable seed -> RandomProfile; "
            f"got {profile_factory!r}"
        )
    return profile_factory


def _seeds(seeds: int | Iterable[int]) -> tuple[int, ...]:
    if isinstance(seeds, bool):
        raise ParameterError(f"`seeds` must be a count or a sequence of ints; got {seeds!r}")
    if isinstance(seeds, int | np.integer):
        if seeds < 1:
            raise ParameterError(f"`seeds` must be >= 1 when a count; got {seeds}")
        return tuple(range(int(seeds)))
    try:
        out = tuple(seeds)
    except TypeError:
        raise ParameterError(
            f"`seeds` must be a count or a sequence of ints; got {seeds!r}"
        ) from None
    if not out or not all(
        isinstance(s, int | np.integer) and not isinstance(s, bool) and s >= 0 for s in out
    ):
        raise ParameterError(f"`seeds` must be a non-empty sequence of ints >= 0; got {seeds!r}")
    if len(set(out)) != len(out):
        raise ParameterError(f"`seeds` must not repeat (the same realisation twice); got {out}")
    return tuple(int(s) for s in out)


def _outputs(outputs: Sequence[str]) -> tuple[str, ...]:
    if isinstance(outputs, str) or not all(isinstance(o, str) for o in outputs) or not outputs:
        raise ParameterError(f"`outputs` must be a non-empty sequence of names; got {outputs!r}")
    out = tuple(outputs)
    if len(set(out)) != len(out):
        raise ParameterError(f"`outputs` must not repeat a name; got {out}")
    return out


def _wheelbase(model: CoupledModel) -> float:
    """Distance from the leading to the trailing wheel [m]."""
    x = model.params.vehicle.wheel_positions
    return float(x[0] - x[-1])


# --------------------------------------------------------------------------------------------
# metrics


@dataclass(frozen=True)
class StochasticMetrics:
    """Ride-comfort and r.m.s. metrics of a stationary response (spectral or Monte Carlo).

    Parameters
    ----------
    rms : float or None
        R.m.s. car-body vertical acceleration [m/s^2].
    weighted_rms : float or None
        ISO 2631-1 Wk-weighted r.m.s. of it [m/s^2].
    weighted_rms_wb : float or None
        EN 12299 Wb-weighted r.m.s. of it [m/s^2].
    sperling_wz : float or None
        Sperling's ride index Wz [-] (``amplitude="rms"``, as in :mod:`rrvctl.comfort`).
    nmv : float or None
        Vertical EN 12299 mean comfort index [-]: ``6 a_Wb,rms`` from a spectrum (Gaussian
        stationary estimate, see the module Notes), ``6 a_ZP95^Wb`` from a record (None if the
        analysed record is shorter than 5 s).
    output_rms : mapping of str to float
        R.m.s. of each output, by signal name (``carbody.acc_z`` [m/s^2],
        ``carbody.acc_pitch`` [rad/s^2], ``secondary1.stroke`` [m], ...).

    Notes
    -----
    The comfort fields are None when ``carbody.acc_z`` is not among the outputs. The same class
    holds the standard deviations over the seeds of a Monte Carlo run
    (:attr:`MonteCarloResult.std`), field by field.
    """

    rms: float | None
    weighted_rms: float | None
    weighted_rms_wb: float | None
    sperling_wz: float | None
    nmv: float | None
    output_rms: Mapping[str, float] = field(default_factory=dict)

    def __getitem__(self, key: str) -> float | None:
        """A metric of :data:`METRICS` or the r.m.s. of an output, by name."""
        if key in METRICS:
            return getattr(self, key)
        if key in self.output_rms:
            return self.output_rms[key]
        raise ParameterError(
            f"unknown metric {key!r}; valid: {', '.join((*METRICS, *self.output_rms))}"
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly ``{"rms", "weighted_rms", "weighted_rms_wb", "sperling_wz", "nmv",
        "output_rms": {name: value}}``."""
        return {
            **{name: getattr(self, name) for name in METRICS},
            "output_rms": dict(self.output_rms),
        }


# --------------------------------------------------------------------------------------------
# spectral analysis


def temporal_psd(profile: RandomProfile, freq_hz: ArrayLike, speed: float) -> NDArray[np.float64]:
    """One-sided PSD of the profile seen by a wheel at ``speed``, per Hz [m^2/Hz].

    Parameters
    ----------
    profile : RandomProfile
    freq_hz : array_like
        Frequencies [Hz], >= 0.
    speed : float
        Vehicle speed ``V`` [m/s].

    Returns
    -------
    ndarray
        ``G(f) = S(2 pi f / V) 2 pi / V`` [m^2/Hz], 0 outside the profile's band
        ``[V / wavelength_max, V / wavelength_min]``.

    Notes
    -----
    ``G(f) df = S(Omega) dOmega`` for ``Omega = 2 pi f / V``; equal to
    ``2 pi profile.temporal_psd(2 pi f, V)`` (that one is per rad/s). A frequency within
    rounding (1e-12 relative) of a band edge counts as on it, so that a grid from
    ``V / wavelength_max`` to ``V / wavelength_min`` gets the PSD at both ends.
    """
    profile = _profile(profile)
    v = _positive("speed", speed, "m/s")
    omega = 2.0 * np.pi * np.asarray(freq_hz, dtype=float) / v
    lo, hi = profile.omega_min, profile.omega_max
    omega = np.where((omega < lo) & (omega >= lo * (1.0 - _EDGE_RTOL)), lo, omega)
    omega = np.where((omega > hi) & (omega <= hi * (1.0 + _EDGE_RTOL)), hi, omega)
    return profile.psd(omega) * (2.0 * np.pi / v)


def frequency_grid(
    model: CoupledModel,
    profile: RandomProfile,
    speed: float,
    *,
    band: tuple[float, float] = DEFAULT_BAND,
    points_per_decade: int = _POINTS_PER_DECADE,
    points_per_ripple: int = _POINTS_PER_RIPPLE,
) -> NDArray[np.float64]:
    """Frequency grid [Hz] for :func:`spectral_response`.

    From ``max(V / wavelength_max, band[0])`` to ``min(V / wavelength_min, band[1])``: the
    profile's band at the speed, where its PSD is non-zero, within ``band``. Logarithmic
    (``points_per_decade``), with the step also capped at ``V / (L points_per_ripple)`` for
    the wheelbase ``L`` (leading to trailing wheel): the wheelbase filter
    ``sum_i H_i e^(-j omega tau_i)`` ripples in ``f`` with period ``V / L`` and more.

    Parameters
    ----------
    model : CoupledModel
        For the wheelbase.
    profile : RandomProfile
    speed : float
        [m/s]
    band : (float, float)
        Clipping band [Hz] (:data:`DEFAULT_BAND`).
    points_per_decade, points_per_ripple : int
        Densities of the two spacings. The trapezoidal integrals converge as the square of
        the spacing; the defaults give ~1e-5 relative error on the default preset, passive
        or with a controller (the tests check the convergence).

    Returns
    -------
    ndarray, shape (m,)
        Strictly increasing, both ends included.

    Raises
    ------
    ParameterError
        If the profile's band at this speed misses ``band``.
    """
    return profile_grid(
        profile,
        speed,
        wheelbase=_wheelbase(model),
        band=band,
        points_per_decade=points_per_decade,
        points_per_ripple=points_per_ripple,
    )


def profile_grid(
    profile: RandomProfile,
    speed: float,
    *,
    wheelbase: float,
    band: tuple[float, float] = DEFAULT_BAND,
    points_per_decade: int = _POINTS_PER_DECADE,
    points_per_ripple: int = _POINTS_PER_RIPPLE,
) -> NDArray[np.float64]:
    """The grid of :func:`frequency_grid` for a wheelbase given directly [Hz].

    Parameters
    ----------
    profile : RandomProfile
    speed : float
        [m/s]
    wheelbase : float
        Leading to trailing wheel [m], > 0.
    band, points_per_decade, points_per_ripple
        As in :func:`frequency_grid`.
    """
    profile = _profile(profile)
    v = _positive("speed", speed, "m/s")
    base = _positive("wheelbase", wheelbase, "m")
    lo_band, hi_band = (_positive(f"band[{i}]", b, "Hz") for i, b in enumerate(band))
    for name, n in (
        ("points_per_decade", points_per_decade),
        ("points_per_ripple", points_per_ripple),
    ):
        if isinstance(n, bool) or not isinstance(n, int) or n < 4:
            raise ParameterError(f"`{name}` must be an integer >= 4; got {n!r}")
    f_lo = max(v / profile.wavelength_max, lo_band)
    f_hi = min(v / profile.wavelength_min, hi_band)
    if not f_lo < f_hi:
        raise ParameterError(
            f"the profile's band at {v:g} m/s, {v / profile.wavelength_max:.4g}-"
            f"{v / profile.wavelength_min:.4g} Hz, misses `band` = {lo_band:g}-{hi_band:g} Hz"
        )
    ratio = 10.0 ** (1.0 / points_per_decade) - 1.0
    step_max = v / (base * points_per_ripple)
    # f_{k+1} = f_k + min(ratio f_k, step_max): geometric up to f* = step_max / ratio, then linear
    f_star = step_max / ratio
    parts = []
    if f_lo < f_star:
        top = min(f_star, f_hi)
        n_log = max(2, math.ceil(points_per_decade * math.log10(top / f_lo)) + 1)
        parts.append(np.geomspace(f_lo, top, n_log))
    if f_hi > f_star:
        start = max(f_star, f_lo)
        n_lin = max(2, math.ceil((f_hi - start) / step_max) + 1)
        parts.append(np.linspace(start, f_hi, n_lin))
    grid = np.unique(np.concatenate(parts))
    return grid


@dataclass(frozen=True, eq=False)
class SpectralResponse:
    """Output PSDs of the linear model on a random track: ``G_y = |H|^2 G_eta``.

    Attributes
    ----------
    freq_hz : ndarray, shape (m,)
        Frequency grid [Hz].
    input_psd : ndarray, shape (m,)
        One-sided temporal PSD of the profile at the leading wheel [m^2/Hz]
        (:func:`temporal_psd`).
    outputs : tuple of str
        Output names.
    response : ndarray of complex, shape (m, n_out)
        Frequency response from the profile (wheelbase-filtered) to each output [unit/m].
    psd : dict of str to ndarray
        One-sided PSD of each output [unit^2/Hz]: (m/s^2)^2/Hz, (rad/s^2)^2/Hz, m^2/Hz.
    speed : float
        [m/s]
    provenance : dict
        Preset, track kind, profile, controller, version.
    """

    freq_hz: NDArray[np.float64]
    input_psd: NDArray[np.float64]
    outputs: tuple[str, ...]
    response: NDArray[np.complex128]
    psd: dict[str, NDArray[np.float64]]
    speed: float
    provenance: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> NDArray[np.float64]:
        """The PSD of output ``name`` [unit^2/Hz]."""
        return entry(self.psd, name, "output", valid=self.outputs)

    def rms(self, name: str, weighting: Any = None) -> float:
        """R.m.s. of output ``name`` [unit], optionally weighted (see
        :func:`rrvctl.comfort.spectral_rms`)."""
        return spectral_rms(self.freq_hz, self[name], weighting)

    def rms_relative_std(self, name: str, duration: float, weighting: Any = None) -> float:
        """Relative standard deviation of the r.m.s. of a record of length ``duration`` [s].

        For a stationary Gaussian signal of one-sided PSD ``G`` the mean square of a record of
        length ``T`` (long against the correlation time) has variance ``(1/T) integral G^2 df``
        (Bendat & Piersol, Random Data, 4th ed., section 8.2.1), i.e. relative standard
        deviation ``1 / sqrt(B_e T)`` with the statistical bandwidth
        ``B_e = (integral G df)^2 / integral G^2 df``; the r.m.s. has half of it,
        ``1 / (2 sqrt(B_e T))`` [-]. The mean over ``n`` independent records has that divided
        by ``sqrt(n)``: the tolerance to set on a Monte Carlo comparison.

        Parameters
        ----------
        name : str
            Output.
        duration : float
            Record length ``T`` [s].
        weighting : str or control.TransferFunction, optional
            Weighting applied to the output first (e.g. ``"wk"``).
        """
        t = _positive("duration", duration, "s")
        bandwidth = self.statistical_bandwidth(name, weighting)
        return 0.0 if bandwidth == math.inf else 0.5 / math.sqrt(bandwidth * t)

    def statistical_bandwidth(self, name: str, weighting: Any = None) -> float:
        """``B_e = (integral G df)^2 / integral G^2 df`` of output ``name`` [Hz], optionally
        weighted first (``inf`` for a zero PSD); see :meth:`rms_relative_std`."""
        g = self[name]
        if weighting is not None:
            sys = weighting_tf(weighting) if isinstance(weighting, str) else weighting
            g = g * np.abs(sys(2j * np.pi * self.freq_hz)) ** 2
        df = np.diff(self.freq_hz)
        total = float(np.sum(0.5 * (g[1:] + g[:-1]) * df))
        squares = float(np.sum(0.5 * (g[1:] ** 2 + g[:-1] ** 2) * df))
        return math.inf if squares <= 0.0 else total**2 / squares

    def nmv_percentile(self, *, percentile: float = 95.0, window: float = 5.0) -> float:
        """N_MV with the percentile of the block r.m.s. values, for a Gaussian response [-].

        ``6 a_Wb,rms sqrt(q / nu)`` with ``q`` the ``percentile`` of the chi-square
        distribution of ``nu = 2 B_e T`` degrees of freedom: the mean square of a
        ``window``-long block (``T``, 5 s in EN 12299) of a Gaussian signal of statistical
        bandwidth ``B_e`` (Wb-weighted) is distributed as ``a^2 chi^2_nu / nu`` (Bendat &
        Piersol, Random Data, section 8.2.1). The stationary estimate ``nmv = 6 a_Wb,rms``
        of :meth:`metrics` ignores that scatter, so this one is the closer to
        :func:`rrvctl.comfort.nmv_vertical` of a long record.
        """
        from scipy.stats import chi2

        if not 0.0 < percentile < 100.0:
            raise ParameterError(f"`percentile` must be in (0, 100); got {percentile!r}")
        t = _positive("window", window, "s")
        a_wb = self.rms(COMFORT_OUTPUT, "wb")
        nu = 2.0 * self.statistical_bandwidth(COMFORT_OUTPUT, "wb") * t
        if not math.isfinite(nu):
            return 6.0 * a_wb
        return 6.0 * a_wb * math.sqrt(float(chi2.ppf(percentile / 100.0, nu)) / nu)

    def metrics(self) -> StochasticMetrics:
        """R.m.s. of every output and the comfort metrics of ``carbody.acc_z``.

        ``nmv`` is ``6 a_Wb,rms``, the Gaussian stationary estimate (module Notes).
        """
        output_rms = {name: self.rms(name) for name in self.outputs}
        if COMFORT_OUTPUT not in self.psd:
            return StochasticMetrics(None, None, None, None, None, output_rms)
        comfort = spectral_metrics(self.freq_hz, self.psd[COMFORT_OUTPUT])
        return StochasticMetrics(
            rms=comfort.rms,
            weighted_rms=comfort.weighted_rms,
            weighted_rms_wb=comfort.weighted_rms_wb,
            sperling_wz=comfort.sperling_wz,
            nmv=6.0 * comfort.weighted_rms_wb,
            output_rms=output_rms,
        )

    def as_dict(self, *, spectra: bool = False) -> dict[str, Any]:
        """JSON-friendly metrics (:meth:`StochasticMetrics.as_dict`), ``nmv_p95``
        (:meth:`nmv_percentile`), the speed, the band and the provenance; with ``spectra``
        also ``freq_hz``, ``input_psd`` and ``psd``."""
        out: dict[str, Any] = {
            **self.metrics().as_dict(),
            "nmv_p95": self.nmv_percentile() if COMFORT_OUTPUT in self.psd else None,
            "speed_m_per_s": self.speed,
            "freq_range_hz": [float(self.freq_hz[0]), float(self.freq_hz[-1])],
            "n_freq": int(self.freq_hz.size),
            "provenance": self.provenance,
        }
        if spectra:
            out["freq_hz"] = self.freq_hz.tolist()
            out["input_psd"] = self.input_psd.tolist()
            out["psd"] = {name: value.tolist() for name, value in self.psd.items()}
        return out


def _describe(controller: Any) -> Any:
    return "passive" if controller is None else controller.describe()


def check_closed_loop_stable(
    model: CoupledModel,
    controller: Any,
    *,
    label: str = "",
    actuator: Any = None,
    sensors: Any = None,
    ideal: bool = False,
) -> float:
    """Raise unless the closed loop of ``model`` and ``controller`` is stable.

    A stationary response to a random track exists only for a stable loop; the frequency
    response of an unstable one is finite but meaningless. By default the loop is the one that
    runs: the sampled plant with the actuator servo, computation delay, zero-order hold and
    the discrete controller (:func:`rrvctl.digital.sampled_stability`, the computation of
    :func:`rrvctl.analysis.sampled_loop_analysis`). With ``ideal=True`` it is the paper's
    continuous loop with an ideal actuator: the poles of :func:`rrvctl.controllers.closed_loop`
    on the full :func:`rrvctl.linear.linearize` plant (a dense eigenvalue problem of ~500
    states on the elastic track).

    Parameters
    ----------
    model : CoupledModel
    controller : rrvctl controller, DiscreteController or None
        None (passive) returns at once.
    label : str, optional
        Name of the controller for the message.
    actuator : ActuatorParameters, optional
        The sampled loop's actuator; default ``model.params.actuator`` (a controller's own
        ``actuator_time_constant`` is its first-order lag, :func:`rrvctl.digital.loop_actuator`).
    sensors : SensorSet, optional
    ideal : bool
        The paper's continuous ideal-actuator loop instead (not with ``actuator``).

    Returns
    -------
    float
        The growth rate of the dominant pole [1/s]: ``ln|z| / dt`` of the sampled loop, the
        largest real part of the continuous one (``-inf`` for None).

    Raises
    ------
    ParameterError
        If :func:`rrvctl.stability.classify_stability` finds the loop unstable (a marginal
        loop, the rail's undamped modes on the unit circle or the imaginary axis, passes); the
        message gives the pole.
    """
    if controller is None:
        return -math.inf
    if not isinstance(ideal, bool):
        raise ParameterError(f"`ideal` must be True or False; got {ideal!r}")
    name = f" {label!r}" if label else ""
    if not ideal:
        from .analysis import _sampled_loop_plant
        from .digital import sampled_stability

        plant, ctrl = _sampled_loop_plant(model, controller, actuator, sensors, 100.0)
        verdict = sampled_stability(plant, ctrl)
        if verdict["classification"] == "unstable":
            re, im = verdict["dominant_pole"]
            act = plant.actuator
            servo = (
                "ideal force"
                if act.order == 0
                else f"{order_words(act.order)} {act.bandwidth_hz:.3g} Hz servo"
            )
            raise ParameterError(
                f"`controller`{name} gives an unstable sampled closed loop (pole at z = "
                f"{re:.6g} {'+' if im >= 0 else '-'} {abs(im):.4g}j, |z| = "
                f"{verdict['spectral_radius']:.6g}, growing at {verdict['growth_rate']:.3g} 1/s "
                f"near {verdict['frequency_hz']:.3g} Hz; {servo}, "
                f"{act.computation_delay_samples} sample delay at {plant.dt:g} s): no "
                "stationary response to a random track"
            )
        return float(verdict["growth_rate"])
    if actuator is not None:
        raise ParameterError(
            "`ideal=True` is the paper's ideal actuator: do not give an `actuator` too"
        )
    from threadpoolctl import threadpool_limits

    from .controllers import closed_loop
    from .linear import linearize

    loop = closed_loop(linearize(model), controller)
    with threadpool_limits(1):  # a ~500-state dense problem: BLAS threads only contend
        poles = np.linalg.eigvals(loop.A)
    stability = classify_stability(poles)
    if stability.is_unstable:
        worst = max(stability.unstable, key=lambda p: p.pole.real).pole
        raise ParameterError(
            f"`controller`{name} gives an unstable closed loop with an ideal actuator (pole at "
            f"{worst.real:.4g} {'+' if worst.imag >= 0 else '-'} {abs(worst.imag):.4g}j 1/s): "
            "no stationary response to a random track"
        )
    return stability.figure


def spectral_response(
    model: CoupledModel,
    profile: RandomProfile,
    speed: float,
    *,
    controller: Any = None,
    outputs: Sequence[str] = DEFAULT_OUTPUTS,
    freq_hz: ArrayLike | None = None,
    check_stability: bool = True,
    actuator: Any = None,
    sensors: Any = None,
    ideal: bool = False,
) -> SpectralResponse:
    """Stationary response of the linear model to a random track, in the frequency domain.

    Parameters
    ----------
    model : CoupledModel
    profile : RandomProfile
        Only its PSD and band are used (not its seed).
    speed : float
        Vehicle speed ``V`` [m/s].
    controller : rrvctl controller or DiscreteController, optional
        Active suspension (:mod:`rrvctl.controllers`, :mod:`rrvctl.baselines`); None for the
        passive vehicle (the continuous plant). The response is that of the sampled loop that
        runs (:func:`rrvctl.analysis.closed_loop_frequency_response`: the plant and the
        actuator servo sampled together by a zero-order hold, the computation delay and the
        discrete controller, at ``z = exp(j 2 pi f dt)``), the loop the simulator runs.
    outputs : sequence of str
        Outputs of :func:`rrvctl.linear.linearize` (:data:`DEFAULT_OUTPUTS`).
    freq_hz : array_like, optional
        Frequency grid [Hz], strictly increasing, > 0; default :func:`frequency_grid`. Only
        what lies inside it is counted; with a controller, at most the Nyquist frequency of
        the sampled loop.
    check_stability : bool
        Check the closed loop first (:func:`check_closed_loop_stable`; default). Only a caller
        that has checked this controller on this model already should skip it.
    actuator : ActuatorParameters, optional
        The sampled loop's actuator; default ``model.params.actuator``.
    sensors : SensorSet, optional
        The sampled loop's sensors (their noise is not part of this response to the track).
    ideal : bool
        The paper's continuous loop with an ideal actuator and the continuous controller
        instead (not with ``actuator``).

    Returns
    -------
    SpectralResponse

    Raises
    ------
    ParameterError
        Bad arguments, or an unstable closed loop.

    Notes
    -----
    ``G_y(f) = |H_y(j 2 pi f)|^2 G_eta(f)`` with ``H_y = sum_i H_(y,i) e^(-j omega tau_i)``
    the exact wheelbase-filtered response from the single profile, wheel ``i`` delayed by
    ``tau_i = (x_1 - x_i) / V`` (:func:`rrvctl.analysis.closed_loop_frequency_response`), and
    ``G_eta`` from :func:`temporal_psd`. Gaussian, stationary, linear: valid while every wheel
    stays in contact (compare with :func:`montecarlo` and ``contact="nonlinear"``).
    """
    profile = _profile(profile)
    v = _positive("speed", speed, "m/s")
    names = _outputs(outputs)
    if freq_hz is None:
        f = frequency_grid(model, profile, v)
    else:
        f = np.asarray(freq_hz, dtype=float)
        if f.ndim != 1 or f.size < 2 or not np.all(np.isfinite(f)) or f[0] <= 0.0:
            raise ParameterError("`freq_hz` must be a 1-D array of >= 2 finite frequencies > 0")
        if np.any(np.diff(f) <= 0.0):
            raise ParameterError("`freq_hz` must be strictly increasing [Hz]")
    loop = {"actuator": actuator, "sensors": sensors, "ideal": ideal}
    if check_stability:
        check_closed_loop_stable(model, controller, **loop)
    g_eta = temporal_psd(profile, f, v)
    h = closed_loop_frequency_response(
        model, controller, 2.0 * np.pi * f, outputs=names, speed=v, **loop
    )
    psd = {name: np.abs(h[:, i]) ** 2 * g_eta for i, name in enumerate(names)}
    provenance = {
        "method": "spectral",
        "preset": model.params.name,
        "track": model.track_kind,
        "track_preset": track_preset(model.params, model.track_kind),
        "profile": {k: val for k, val in profile.describe().items() if k != "seed"},
        "controller": _describe(controller),
        "loop": _loop_description(model, controller, actuator, ideal),
        "version": __version__,
    }
    return SpectralResponse(f, g_eta, names, h, psd, v, provenance)


def _loop_description(model: CoupledModel, controller: Any, actuator: Any, ideal: bool) -> Any:
    """``"passive"``, ``"ideal"`` (the paper's continuous ideal-actuator loop) or the sampled
    loop's actuator as a dict."""
    if controller is None:
        return "passive"
    if ideal:
        return "ideal"
    from .digital import loop_actuator
    from .parameters import to_dict

    return {"sampled": True, "actuator": to_dict(loop_actuator(model, controller, actuator)[0])}


# --------------------------------------------------------------------------------------------
# Monte Carlo


def default_discard(model: CoupledModel, profile: RandomProfile, speed: float) -> float:
    """Start-up time [s] a Monte Carlo record drops: ramp and wheelbase, then settling.

    ``(ramp_length + L) / V + DEFAULT_SETTLE_TIME``: the trailing wheel, ``L`` behind the
    leading one, reaches the end of the profile's ramp at ``(ramp_length + L) / V``; only
    then are all four inputs stationary (:data:`DEFAULT_SETTLE_TIME` for the transient).
    """
    v = _positive("speed", speed, "m/s")
    return (profile.ramp_length + _wheelbase(model)) / v + DEFAULT_SETTLE_TIME


@dataclass(frozen=True, eq=False)
class MonteCarloResult:
    """Metrics of time-domain runs over several realisations of a random profile.

    Attributes
    ----------
    seeds : tuple of int
        Profile seeds, one run each.
    per_seed : tuple of StochasticMetrics
        Metrics of each run's analysed record.
    mean, std : StochasticMetrics
        Mean and sample standard deviation (``ddof=1``; 0 for a single seed) over the seeds.
    contact_loss_s : ndarray, shape (n_seeds, 4)
        Time each wheel spent out of contact within the analysed record [s]; for the linear
        contact, the time its force was tensile (which the linear law lets pass: the linear
        model's own sign of contact loss).
    speed, duration, discard : float
        [m/s], simulated time [s], start-up time dropped [s].
    contact : str
        ``"nonlinear"`` or ``"linear"``.
    provenance : dict
    """

    seeds: tuple[int, ...]
    per_seed: tuple[StochasticMetrics, ...]
    mean: StochasticMetrics
    std: StochasticMetrics
    contact_loss_s: NDArray[np.float64]
    speed: float
    duration: float
    discard: float
    contact: str
    provenance: dict[str, Any] = field(default_factory=dict)

    @property
    def contact_loss_total_s(self) -> float:
        """Time out of contact summed over wheels and seeds [s]."""
        return float(np.sum(self.contact_loss_s))

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly: the mean metrics at the top level, then ``std``, ``n_seeds``,
        ``seeds``, ``per_seed``, ``contact_loss_s`` (per seed, per wheel),
        ``contact_loss_total_s``, ``duration_s``, ``discard_s``, ``contact``, provenance."""
        return {
            **self.mean.as_dict(),
            "std": self.std.as_dict(),
            "n_seeds": len(self.seeds),
            "seeds": list(self.seeds),
            "per_seed": [m.as_dict() for m in self.per_seed],
            "contact_loss_s": self.contact_loss_s.tolist(),
            "contact_loss_total_s": self.contact_loss_total_s,
            "speed_m_per_s": self.speed,
            "duration_s": self.duration,
            "discard_s": self.discard,
            "contact": self.contact,
            "provenance": self.provenance,
        }


def _dynamic(result: Any, name: str, model: CoupledModel) -> NDArray[np.float64]:
    """A recorded signal as a deviation from the static equilibrium (as in the linear model):
    the contact forces, recorded in total, less the static wheel load."""
    signal = result[name]
    for w in range(4):
        if name == f"contact{w + 1}.force":
            return signal - model.equilibrium.wheel_loads[w]
    return signal


def _record_metrics(
    result: Any, names: tuple[str, ...], start: int, model: CoupledModel
) -> StochasticMetrics:
    time = result.time[start:]
    dt = float(time[1] - time[0])
    output_rms = {
        name: float(np.sqrt(np.mean(_dynamic(result, name, model)[start:] ** 2))) for name in names
    }
    if COMFORT_OUTPUT not in names:
        return StochasticMetrics(None, None, None, None, None, output_rms)
    acc = result[COMFORT_OUTPUT][start:]
    comfort = comfort_metrics(dt, acc)
    return StochasticMetrics(
        rms=comfort.rms,
        weighted_rms=comfort.weighted_rms,
        weighted_rms_wb=weighted_rms(dt, acc, "wb"),
        sperling_wz=comfort.sperling_wz,
        nmv=comfort.nmv,
        output_rms=output_rms,
    )


def _loss_after(intervals: list[list[tuple[float, float]]], start: float) -> NDArray[np.float64]:
    """Time out of contact after ``start`` [s], per wheel."""
    return np.array(
        [sum(max(0.0, end - max(begin, start)) for begin, end in wheel) for wheel in intervals]
    )


def _aggregate(per_seed: Sequence[StochasticMetrics], reduce: Callable) -> StochasticMetrics:
    def over(values: list[float | None]) -> float | None:
        if any(v is None for v in values):
            return None
        return float(reduce(np.asarray(values, dtype=float)))

    names = list(per_seed[0].output_rms)
    return StochasticMetrics(
        **{m: over([getattr(s, m) for s in per_seed]) for m in METRICS},
        output_rms={n: over([s.output_rms[n] for s in per_seed]) for n in names},
    )


def _sample_std(values: NDArray[np.float64]) -> float:
    return float(np.std(values, ddof=1)) if values.size > 1 else 0.0


@dataclass(frozen=True, eq=False)
class _MonteCarloRun:
    """One Monte Carlo record: a picklable task ``(controller index, speed, discard, profile)
    -> (metrics, contact loss after the discard)``, shipped once to each worker."""

    model: CoupledModel
    controllers: tuple[Any, ...]
    duration: float
    contact: str
    integrator: str
    dt: float | None
    names: tuple[str, ...]
    actuator: Any = None
    sensors: Any = None
    max_lift_time: float = 0.1
    max_force_factor: float = 20.0

    @property
    def plausibility(self) -> dict[str, float]:
        """The plausibility limits of every run, as a result's provenance records them."""
        return {"max_lift_time_s": self.max_lift_time, "max_force_factor": self.max_force_factor}

    def __call__(self, job: tuple[int, float, float, RandomProfile]):
        from .simulate import simulate

        index, speed, t_cut, profile = job
        controller = self.controllers[index]
        result = simulate(
            self.model,
            profile,
            speed=speed,
            duration=self.duration,
            contact=self.contact,
            integrator=self.integrator,
            dt=self.dt,
            controller=controller,
            actuator=self.actuator,  # None: simulate's default, the preset's for a controller
            sensors=self.sensors,
            seed=int(getattr(profile, "seed", 0) or 0),
            max_lift_time=self.max_lift_time,
            max_force_factor=self.max_force_factor,
        )
        start = int(np.searchsorted(result.time, t_cut - 1e-12))
        if result.time.size - start < 2:
            raise ParameterError(
                f"`duration` - `discard` = {self.duration - t_cut:g} s leaves fewer than 2 samples"
            )
        metrics = _record_metrics(result, self.names, start, self.model)
        return metrics, _loss_after(result.contact_loss, float(result.time[start]))


def montecarlo(
    model: CoupledModel,
    profile_factory: RandomProfile | ProfileFactory,
    speed: float,
    *,
    seeds: int | Sequence[int],
    duration: float,
    controller: Any = None,
    contact: str = "nonlinear",
    discard: float | None = None,
    outputs: Sequence[str] = DEFAULT_OUTPUTS,
    integrator: str = "newmark",
    dt: float | None = None,
    actuator: Any = None,
    sensors: Any = None,
    workers: int = 1,
    executor: Executor | str | None = None,
    scheduler: Any = None,
    max_lift_time: float = 0.1,
    max_force_factor: float = 20.0,
) -> MonteCarloResult:
    """Ride metrics from time-domain runs over several realisations of a random track.

    Parameters
    ----------
    model : CoupledModel
    profile_factory : RandomProfile or callable seed -> RandomProfile
        A RandomProfile is re-seeded (``dataclasses.replace(profile, seed=s)``).
    speed : float
        Vehicle speed ``V`` [m/s].
    seeds : int or sequence of int
        The seeds, or their number ``n`` for seeds ``0 .. n-1``.
    duration : float
        Simulated time of each run [s], more than ``discard``.
    controller : Controller, optional
        Active suspension in the loop (as :func:`rrvctl.simulate.simulate` takes it).
    contact : {"nonlinear", "linear"}
        Contact law (:func:`rrvctl.simulate.simulate`).
    discard : float, optional
        Start-up time dropped from each record, >= 0 [s]; default :func:`default_discard`.
    outputs : sequence of str
        Signals whose r.m.s. is reported (:data:`DEFAULT_OUTPUTS`).
    integrator : str
        :data:`rrvctl.simulate.INTEGRATORS` key.
    dt : float, optional
        Time step [s]; default automatic.
    actuator : ActuatorParameters, "ideal" or None
        Servo, delay, force limit and bump stops of the runs (:func:`rrvctl.simulate.simulate`).
        None (default): with a controller, the preset's ``model.params.actuator``, the loop of
        :func:`spectral_response` (a controller's own ``actuator_time_constant`` stays its
        lag); ``"ideal"``: the paper's ideal force (or the controller's own lag) without delay
        or bump stops.
    sensors : SensorSet, optional
        Sensor noise of the runs, seeded with each record's seed.
    workers : int
        Local processes running the seeds (1: serial); the result does not depend on it.
    executor : Executor or {"serial", "processes", "dask"}, optional
        Where the runs go (:func:`rrvctl.executors.resolve_executor`).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address ``"tcp://host:port"`` (or client).
    max_lift_time, max_force_factor : float
        The plausibility limits of every run (:func:`rrvctl.simulate.simulate`): a wheel off
        the rail for longer than ``max_lift_time`` [s] in one interval, or a wheel-rail force
        above ``max_force_factor`` times the static wheel load [-], stops the set.

    Returns
    -------
    MonteCarloResult

    Raises
    ------
    ParameterError
        Bad arguments, or ``duration`` not above ``discard``.
    rrvctl.exceptions.SimulationError
        If a run diverges or is implausible (a wheel off the rail for tenths of a second, a
        wheel-rail force of many times the static load): the message gives time and signal.

    Notes
    -----
    Each record is analysed from ``discard`` to its end: :func:`rrvctl.comfort.comfort_metrics`
    of ``carbody.acc_z`` (the weightings start at rest at the first analysed sample; their
    start-up transient, ~1 s for the 0.4-Hz band limit of Wk and Wb, changes the weighted
    r.m.s. of a 16-s record by -0.1 to +1.4 % against weighting the whole run first) and
    plain r.m.s. values of the outputs (deviations from the static equilibrium, mean
    included; the contact forces less the static wheel loads, as in the linear model).
    Contact loss is counted over the analysed record only.
    """
    plan = _MonteCarloPlan.of(model, profile_factory, speed, seeds, duration, discard, outputs)
    run = _MonteCarloRun(
        model,
        (controller,),
        plan.duration,
        contact,
        integrator,
        dt,
        plan.names,
        actuator=actuator,
        sensors=sensors,
        **_plausibility(max_lift_time, max_force_factor),
    )
    with resolve_executor(executor, workers=workers, scheduler=scheduler) as pool:
        done = pool.map(run, plan.jobs(0))
    return plan.result(model, done, controller, run)


def _plausibility(max_lift_time: Any, max_force_factor: Any) -> dict[str, float]:
    """The plausibility limits checked before any run starts (the workers would each refuse
    them)."""
    return {
        "max_lift_time": _positive("max_lift_time", max_lift_time, "s"),
        "max_force_factor": _positive("max_force_factor", max_force_factor, "-"),
    }


@dataclass(frozen=True, eq=False)
class _MonteCarloPlan:
    """The checked arguments of one Monte Carlo set: seeds, profiles, discard."""

    speed: float
    duration: float
    seeds: tuple[int, ...]
    names: tuple[str, ...]
    profiles: tuple[RandomProfile, ...]
    discard: float

    @classmethod
    def of(cls, model, profile_factory, speed, seeds, duration, discard, outputs):
        factory = _factory(profile_factory)
        v = _positive("speed", speed, "m/s")
        t_end = _positive("duration", duration, "s")
        seed_list = _seeds(seeds)
        names = _outputs(outputs)
        profiles = tuple(_profile(factory(s), "profile_factory(seed)") for s in seed_list)
        if discard is None:
            t_cut = default_discard(model, profiles[0], v)
        else:
            t_cut = _positive("discard", discard, "s", allow_zero=True)
        if t_cut >= t_end:
            raise ParameterError(
                f"`duration` must be > `discard` [s] (the start-up time dropped); got "
                f"{t_end:g} <= {t_cut:g}"
            )
        return cls(v, t_end, seed_list, names, profiles, t_cut)

    def jobs(self, index: int) -> list[tuple[int, float, float, RandomProfile]]:
        """The :class:`_MonteCarloRun` items, for controller ``index``."""
        return [(index, self.speed, self.discard, prof) for prof in self.profiles]

    def result(self, model, done, controller, run: _MonteCarloRun) -> MonteCarloResult:
        per_seed = [metrics for metrics, _ in done]
        provenance = {
            "method": "montecarlo",
            "preset": model.params.name,
            "track": model.track_kind,
            "track_preset": track_preset(model.params, model.track_kind),
            "profile": {k: val for k, val in self.profiles[0].describe().items() if k != "seed"},
            "controller": _describe(controller),
            "integrator": run.integrator,
            "plausibility": run.plausibility,
            "version": __version__,
        }
        return MonteCarloResult(
            seeds=self.seeds,
            per_seed=tuple(per_seed),
            mean=_aggregate(per_seed, np.mean),
            std=_aggregate(per_seed, _sample_std),
            contact_loss_s=np.array([loss for _, loss in done]),
            speed=self.speed,
            duration=self.duration,
            discard=self.discard,
            contact=run.contact,
            provenance=provenance,
        )


# --------------------------------------------------------------------------------------------
# speed sweep

SWEEP_METHODS = ("spectral", "montecarlo")


@dataclass(frozen=True, eq=False)
class SpeedSweep:
    """Metrics against speed for several controllers: a table controller x speed.

    Attributes
    ----------
    speeds : ndarray, shape (n_speed,)
        [m/s]
    controllers : tuple of str
        Labels, in the order given.
    metrics : dict of str to tuple of StochasticMetrics
        Label -> one entry per speed (the mean over the seeds for Monte Carlo).
    std : dict of str to tuple of StochasticMetrics, or None
        Standard deviations over the seeds (Monte Carlo only).
    method : str
        ``"spectral"`` or ``"montecarlo"``.
    provenance : dict
    """

    speeds: NDArray[np.float64]
    controllers: tuple[str, ...]
    metrics: dict[str, tuple[StochasticMetrics, ...]]
    std: dict[str, tuple[StochasticMetrics, ...]] | None
    method: str
    provenance: dict[str, Any] = field(default_factory=dict)

    def _check_metric(self, metric: str) -> None:
        valid = (*METRICS, *self.metrics[self.controllers[0]][0].output_rms)
        if metric not in valid:
            raise ParameterError(f"unknown metric {metric!r}; valid: {', '.join(valid)}")

    def table(self, metric: str = "weighted_rms") -> NDArray[np.float64]:
        """``metric`` (a :data:`METRICS` name or an output name for its r.m.s.) as an array
        (n_controllers, n_speeds); NaN where undefined."""
        self._check_metric(metric)
        return np.array(
            [
                [np.nan if m[metric] is None else m[metric] for m in self.metrics[label]]
                for label in self.controllers
            ]
        )

    def spread(self, metric: str = "weighted_rms") -> NDArray[np.float64] | None:
        """Standard deviations over the seeds, like :meth:`table`; None for a spectral sweep."""
        if self.std is None:
            return None
        self._check_metric(metric)
        return np.array(
            [
                [np.nan if m[metric] is None else m[metric] for m in self.std[label]]
                for label in self.controllers
            ]
        )

    def as_dict(self) -> dict[str, Any]:
        """JSON-friendly ``{"method", "speeds_m_per_s", "controllers": {label: {metric:
        [per speed], "output_rms": {name: [per speed]}}}, "provenance"}`` (and ``"std"`` in
        the same layout for Monte Carlo)."""

        def layout(source: dict[str, tuple[StochasticMetrics, ...]]) -> dict[str, Any]:
            out = {}
            for label in self.controllers:
                rows = source[label]
                out[label] = {
                    **{m: [getattr(r, m) for r in rows] for m in METRICS},
                    "output_rms": {
                        name: [r.output_rms[name] for r in rows] for name in rows[0].output_rms
                    },
                }
            return out

        payload = {
            "method": self.method,
            "speeds_m_per_s": self.speeds.tolist(),
            "controllers": layout(self.metrics),
            "provenance": self.provenance,
        }
        if self.std is not None:
            payload["std"] = layout(self.std)
        return payload

    def to_text(self, metric: str = "weighted_rms") -> str:
        """The table of ``metric`` as aligned text, one row per controller."""
        values = self.table(metric)
        width = max(12, *(len(label) + 2 for label in self.controllers))
        head = f"{metric + ' / V [m/s]':<{width}}" + "".join(f"{v:>11.4g}" for v in self.speeds)
        rows = [
            f"{label:<{width}}" + "".join(f"{x:>11.4g}" for x in values[i])
            for i, label in enumerate(self.controllers)
        ]
        return "\n".join([head, *rows]) + "\n"

    def plot(self, metric: str = "weighted_rms", ax: Any = None) -> list:
        """See :func:`rrvctl.plots.plot_speed_sweep`."""
        from .plots import plot_speed_sweep

        return plot_speed_sweep(self, metric=metric, ax=ax)


def speed_sweep(
    model: CoupledModel,
    profile_factory: RandomProfile | ProfileFactory,
    speeds: ArrayLike,
    controllers: Mapping[str, Any],
    *,
    method: str = "spectral",
    outputs: Sequence[str] = DEFAULT_OUTPUTS,
    seeds: int | Sequence[int] = 3,
    duration: float = 20.0,
    contact: str = "nonlinear",
    workers: int = 1,
    executor: Executor | str | None = None,
    scheduler: Any = None,
    actuator: Any = None,
    sensors: Any = None,
    ideal: bool = False,
    max_lift_time: float = 0.1,
    max_force_factor: float = 20.0,
) -> SpeedSweep:
    """Ride metrics against speed for several controllers.

    Parameters
    ----------
    model : CoupledModel
    profile_factory : RandomProfile or callable seed -> RandomProfile
        The track; a spectral sweep uses only its PSD (``profile_factory(0)`` of a callable).
    speeds : array_like, shape (n_speed,)
        [m/s], > 0.
    controllers : mapping of str to controller or None
        Label -> controller (None: passive), e.g. ``{"passive": None, "pid": ..., "skyhook":
        ..., "lqr": ...}``.
    method : {"spectral", "montecarlo"}
        :func:`spectral_response` (fast: one frequency sweep per speed and controller) or
        :func:`montecarlo` (``seeds`` runs of ``duration`` each, per speed and controller).
    outputs : sequence of str
        As in :func:`spectral_response`.
    seeds, duration, contact, max_lift_time, max_force_factor
        Monte Carlo only (see :func:`montecarlo`).
    workers, executor, scheduler
        Where the Monte Carlo records run (see :func:`montecarlo`): all controllers, speeds
        and seeds go to the executor at once. The result does not depend on it.
    actuator, sensors, ideal
        The loop of every controller (:func:`spectral_response`, :func:`montecarlo`): by
        default the sampled loop with the preset's actuator; ``ideal=True`` the paper's loop
        with an ideal actuator.

    Returns
    -------
    SpeedSweep
    """
    if method not in SWEEP_METHODS:
        raise ParameterError(f"`method` must be one of {', '.join(SWEEP_METHODS)}; got {method!r}")
    v = np.atleast_1d(np.asarray(speeds, dtype=float))
    if v.ndim != 1 or v.size == 0 or not np.all(np.isfinite(v)) or np.any(v <= 0.0):
        raise ParameterError(f"`speeds` must be a 1-D array of speeds > 0 [m/s]; got {speeds!r}")
    if not isinstance(controllers, Mapping) or not controllers:
        raise ParameterError(
            f"`controllers` must be a non-empty mapping label -> controller; got {controllers!r}"
        )
    factory = _factory(profile_factory)
    labels = tuple(str(k) for k in controllers)
    metrics: dict[str, tuple[StochasticMetrics, ...]] = {}
    spread: dict[str, tuple[StochasticMetrics, ...]] | None = None
    if method == "spectral":
        profile = _profile(factory(0), "profile_factory(seed)")
        loop = {"actuator": actuator, "sensors": sensors, "ideal": ideal}
        for label, ctrl in zip(labels, controllers.values(), strict=True):
            check_closed_loop_stable(model, ctrl, label=label, **loop)
            metrics[label] = tuple(
                spectral_response(
                    model,
                    profile,
                    float(s),
                    controller=ctrl,
                    outputs=outputs,
                    check_stability=False,
                    **loop,
                ).metrics()
                for s in v
            )
    else:
        # every (controller, speed, seed) record in one map: the executor sees them all
        spread = {}
        ctrls = tuple(controllers.values())
        plans = [
            _MonteCarloPlan.of(model, factory, float(s), seeds, duration, None, outputs) for s in v
        ]
        first = plans[0]
        run = _MonteCarloRun(
            model,
            ctrls,
            first.duration,
            contact,
            "newmark",
            None,
            first.names,
            actuator="ideal" if ideal else actuator,
            sensors=sensors,
            **_plausibility(max_lift_time, max_force_factor),
        )
        jobs = [job for i in range(len(ctrls)) for plan in plans for job in plan.jobs(i)]
        with resolve_executor(executor, workers=workers, scheduler=scheduler) as pool:
            done = iter(pool.map(run, jobs))
        for label, ctrl in zip(labels, ctrls, strict=True):
            runs = [
                plan.result(model, [next(done) for _ in plan.seeds], ctrl, run) for plan in plans
            ]
            metrics[label] = tuple(r.mean for r in runs)
            spread[label] = tuple(r.std for r in runs)
    probe = _profile(factory(0), "profile_factory(seed)")
    provenance = {
        "preset": model.params.name,
        "track": model.track_kind,
        "track_preset": track_preset(model.params, model.track_kind),
        "profile": {k: val for k, val in probe.describe().items() if k != "seed"},
        "controllers": {
            label: _describe(c) for label, c in zip(labels, controllers.values(), strict=True)
        },
        "version": __version__,
    }
    if method == "montecarlo":
        provenance.update(
            {
                "seeds": list(_seeds(seeds)),
                "duration_s": duration,
                "contact": contact,
                "plausibility": run.plausibility,
            }
        )
    return SpeedSweep(v, labels, metrics, spread, method, provenance)
