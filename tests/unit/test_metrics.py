"""Tests of rrvctl.metrics against signals with known measures."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from rrvctl import metrics
from rrvctl.exceptions import ParameterError

# --------------------------------------------------------------------------------------------
# settling time


def test_settling_time_of_an_exponential_decay():
    # |e^-t| = 0.02 at t = ln 50 = 3.912 s
    t = np.linspace(0.0, 10.0, 10001)
    assert metrics.settling_time(t, np.exp(-t), 0.02) == pytest.approx(math.log(50.0), abs=1e-6)


def _last_exit_of_decaying_cosine(sigma: float, omega: float, band: float) -> float:
    """Hand-computed last exit of y = exp(-sigma t) cos(omega t) from |y| <= band.

    The extrema of y are at omega t_n = n pi - atan(sigma/omega), with |y(t_n)| =
    exp(-sigma t_n) omega / sqrt(sigma^2 + omega^2). Take the last n whose extremum is outside
    the band; |y| then falls monotonically to zero at omega z_n = (n + 1/2) pi, and the last exit
    is the single root of |y| = band in (t_n, z_n).
    """
    phase = math.atan(sigma / omega)
    peak = omega / math.hypot(sigma, omega)

    def t_extremum(n: int) -> float:
        return (n * math.pi - phase) / omega

    n = 1
    while math.exp(-sigma * t_extremum(n + 1)) * peak > band:
        n += 1
    start, end = t_extremum(n), (n + 0.5) * math.pi / omega
    return brentq(
        lambda s: abs(math.exp(-sigma * s) * math.cos(omega * s)) - band, start, end, xtol=1e-14
    )


def test_settling_time_of_a_decaying_cosine_is_the_last_exit():
    sigma, omega, band = 0.5, 2.0 * math.pi, 0.02
    expected = _last_exit_of_decaying_cosine(sigma, omega, band)
    assert 6.5 < expected < 7.9  # before the envelope enters the band at ln(50)/0.5 = 7.82 s
    t = np.linspace(0.0, 12.0, 24001)
    y = np.exp(-sigma * t) * np.cos(omega * t)
    assert metrics.settling_time(t, y, band) == pytest.approx(expected, abs=1e-5)
    # the same response about a non-zero final value, and mirrored
    assert metrics.settling_time(t, 3.0 + y, band, final_value=3.0) == pytest.approx(
        expected, abs=1e-5
    )
    assert metrics.settling_time(t, -y, band) == pytest.approx(expected, abs=1e-5)


def test_settling_time_uneven_sampling_interpolates_the_crossing():
    t = np.array([0.0, 1.0, 1.5, 4.0])
    y = np.array([0.5, 0.1, -0.06, 0.0])
    # last sample outside |y| <= 0.05 is t = 1.5 (-0.06); -0.05 is crossed 1/6 of the way to 4.0
    assert metrics.settling_time(t, y, 0.05) == pytest.approx(1.5 + 2.5 / 6.0, rel=1e-12)


def test_settling_time_never_outside_and_never_settled():
    t = np.linspace(2.0, 3.0, 11)
    assert metrics.settling_time(t, np.full(11, 0.01), 0.02) == 2.0  # t[0]
    assert metrics.settling_time(t, np.full(11, 0.02), 0.02) == 2.0  # on the edge is inside
    assert metrics.settling_time(t, np.linspace(0.0, 1.0, 11), 0.02) == 3.0  # t[-1]


def test_paper_settling_bands():
    assert metrics.SETTLING_BAND_ACC_Z == 0.02
    assert metrics.SETTLING_BAND_ACC_PITCH == 0.002


def test_settling_time_rejects_a_bad_band():
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ParameterError, match=r"`band` must be > 0"):
        metrics.settling_time(t, t, 0.0)
    with pytest.raises(ParameterError, match=r"`final_value` must be finite"):
        metrics.settling_time(t, t, 0.1, final_value=math.nan)


# --------------------------------------------------------------------------------------------
# peaks


def test_peak_abs_and_max_overshoot():
    y = np.array([0.0, 0.3, -0.5, 0.1])
    assert metrics.peak_abs(y) == 0.5
    assert metrics.max_overshoot(y) == 0.5
    assert metrics.max_overshoot(y, reference=0.1) == pytest.approx(0.6, rel=1e-12)
    assert metrics.max_overshoot(y, reference=-0.5) == pytest.approx(0.8, rel=1e-12)


# --------------------------------------------------------------------------------------------
# integral measures


def test_rms_of_a_sine_over_whole_periods():
    t = np.linspace(0.0, 5.0, 5001)  # five periods of 1 s
    y = 2.0 * np.sin(2.0 * np.pi * t)
    assert metrics.rms(t, y) == pytest.approx(2.0 / math.sqrt(2.0), rel=1e-6)


def test_rms_is_time_weighted_on_uneven_grids():
    t = np.geomspace(1e-3, 1.0, 4001) - 1e-3  # dense at the start
    assert metrics.rms(t, np.full(t.size, -3.0)) == pytest.approx(3.0, rel=1e-12)
    # rms of y = t on [0, T] is T/sqrt(3), whatever the spacing
    assert metrics.rms(t, t) == pytest.approx(t[-1] / math.sqrt(3.0), rel=1e-5)
    # the sample rms (t=None) is not time-weighted: it is biased by the dense start
    assert metrics.rms(None, t) < 0.5 * metrics.rms(t, t)
    assert metrics.rms(None, [3.0, -4.0]) == pytest.approx(math.sqrt(12.5), rel=1e-12)


def test_rms_of_a_record_that_starts_late():
    """The mean is over the record's own length ``t[-1] - t[0]``, not from ``t = 0``."""
    t = np.linspace(1.0, 2.0, 1001)
    assert metrics.rms(t, np.full(t.size, 3.0)) == pytest.approx(3.0, rel=1e-12)
    t = np.linspace(10.0, 12.0, 2001)  # two periods of 1 s, ten seconds in
    assert metrics.rms(t, 2.0 * np.sin(2.0 * np.pi * t)) == pytest.approx(math.sqrt(2.0), rel=1e-6)


def test_iae_ise_itae_of_an_exponential_error():
    # ∫ e^-t = 1, ∫ e^-2t = 1/2, ∫ t e^-t = 1 over [0, inf)
    t = np.linspace(0.0, 40.0, 40001)
    e = -np.exp(-t)  # the sign must not matter
    assert metrics.iae(t, e) == pytest.approx(1.0, rel=1e-6)
    assert metrics.ise(t, e) == pytest.approx(0.5, rel=1e-6)
    assert metrics.itae(t, e) == pytest.approx(1.0, rel=1e-6)
    # ITAE weights the time since the start of the record
    assert metrics.itae(t + 5.0, e) == pytest.approx(1.0, rel=1e-6)


def test_iae_of_a_sine_over_one_period():
    t = np.linspace(0.0, 2.0 * np.pi, 20001)
    assert metrics.iae(t, np.sin(t)) == pytest.approx(4.0, rel=1e-6)


# --------------------------------------------------------------------------------------------
# reductions


def test_percent_reduction():
    assert metrics.percent_reduction(10.0, 4.2) == pytest.approx(58.0, rel=1e-12)
    assert metrics.percent_reduction(1.0, 0.0) == 100.0
    assert metrics.percent_reduction(2.0, 3.0) == pytest.approx(-50.0, rel=1e-12)


@pytest.mark.parametrize(
    ("passive", "active", "match"),
    [
        (0.0, 1.0, r"`passive` must be > 0"),
        (1.0, -0.1, r"`active` must be >= 0"),
        (math.nan, 1.0, r"`passive` must be finite"),
        (1.0, "0.5", r"`active` must be a number"),
    ],
)
def test_percent_reduction_validation(passive, active, match):
    with pytest.raises(ParameterError, match=match):
        metrics.percent_reduction(passive, active)


# --------------------------------------------------------------------------------------------
# input validation


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: metrics.peak_abs(np.ones((2, 2))), r"`y` must be 1-D; got shape \(2, 2\)"),
        (lambda: metrics.peak_abs([]), r"`y` must not be empty"),
        (lambda: metrics.peak_abs([1.0, math.nan]), r"`y` must be finite; got nan at index 1"),
        (lambda: metrics.peak_abs(["a"]), r"`y` must be an array of numbers"),
        (
            lambda: metrics.rms([0.0, 1.0, 2.0], [1.0, 2.0]),
            r"`t` and `y` must have the same length; got 3 and 2",
        ),
        (lambda: metrics.iae([0.0], [1.0]), r"`t` must have at least 2 points"),
        (
            lambda: metrics.ise([0.0, 1.0, 1.0], [1.0, 2.0, 3.0]),
            r"`t` must be strictly increasing \[s\]; got t\[1\] = 1 >= t\[2\] = 1",
        ),
        (lambda: metrics.itae([0.0, 1.0], [1.0, math.inf]), r"`e` must be finite"),
        (
            lambda: metrics.settling_time([0.0, 1.0], [1.0, 2.0, 3.0], 0.1),
            r"`t` and `y` must have the same length",
        ),
    ],
)
def test_input_validation(call, match):
    with pytest.raises(ParameterError, match=match):
        call()


def test_settling_time_crossing_when_the_next_sample_is_across_zero():
    """Last outside sample 0.3, next -0.1, band 0.2: the segment crosses +0.2 a quarter way."""
    t = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([0.0, 0.3, -0.1, 0.0])
    # e(s) = 0.3 - 0.4 s on [1, 2] equals +0.2 at s = 1/4
    assert metrics.settling_time(t, y, 0.2) == pytest.approx(1.25, rel=1e-12)
    assert metrics.settling_time(t, -y, 0.2) == pytest.approx(1.25, rel=1e-12)
    assert metrics.settling_time(t, 1.0 + y, 0.2, final_value=1.0) == pytest.approx(1.25, rel=1e-12)


def test_itae_of_a_constant_magnitude_error_is_half_t_squared():
    """|e| = c on [t0, t0 + T]: ITAE = c T^2 / 2 (the trapezoid is exact on a linear integrand),
    whereas IAE = c T."""
    t = np.array([0.0, 0.5, 2.0, 3.0])  # uneven
    e = np.array([2.0, -2.0, 2.0, -2.0])  # |e| = 2, sign changes at the samples only
    assert metrics.itae(t, e) == pytest.approx(2.0 * 3.0**2 / 2.0, rel=1e-12)
    assert metrics.itae(t + 7.0, e) == pytest.approx(9.0, rel=1e-12)
    assert metrics.iae(t, e) == pytest.approx(6.0, rel=1e-12)


def test_numbers_refuse_booleans():
    """A bool is not a magnitude, a band or a reference, though Python counts it as an int."""
    t = np.linspace(0.0, 1.0, 5)
    with pytest.raises(ParameterError, match=r"`passive` must be a number; got True"):
        metrics.percent_reduction(True, 0.5)
    with pytest.raises(ParameterError, match=r"`band` must be a number; got True"):
        metrics.settling_time(t, t, True)
    with pytest.raises(ParameterError, match=r"`reference` must be a number; got False"):
        metrics.max_overshoot(t, reference=False)
