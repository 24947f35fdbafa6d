"""Unit tests of rrvctl.comfort: weightings, time-domain and spectral ride-comfort metrics.

Reference values and why each tolerance:

* ISO 8041-1:2017 Annex B, Tables B.1 (Wb), B.3 (Wd), B.8 (Wk): design-goal weighting factors
  at the exact one-third-octave centres 10^(n/10) Hz, printed to four significant figures
  (transcribed in jmrplens/phonometry, tests/reference_data/vibration.py). The tables are
  computed from the same analog formulas, so the only error is the print rounding: half a unit
  in the fourth figure.
* ISO 2631-1:1997 Table 3: Wk factors x 1000 at the nominal band frequencies, three figures.
  The standard prints its parameters rounded (Q1 = Q2 = 0.71 for 1/sqrt(2)) and the nominal
  frequencies differ from the exact centres, so one unit of the last digit is allowed.
* Time-domain metrics of sines: the filter starts at rest, so the first ~1/sigma seconds
  (sigma = 1.78 1/s, the slowest Wk pole, the 0.4 Hz high pass) hold a build-up transient whose
  share of the mean square is of order 1/(sigma T); tolerances are set from that bound.
"""

from __future__ import annotations

import json
import math

import control as ct
import numpy as np
import pytest
import scipy.signal

from rrvctl import ParameterError
from rrvctl import comfort as cf

TWO_PI = 2.0 * math.pi


def gain(sys: ct.TransferFunction, freq_hz: np.ndarray | float) -> np.ndarray:
    """|H(j 2 pi f)| through python-control's own evaluation of the transfer function."""
    freq = np.atleast_1d(np.asarray(freq_hz, dtype=float))
    return np.abs(np.atleast_1d(sys(1j * TWO_PI * freq)))


def sperling_b(f: np.ndarray | float) -> np.ndarray:
    """Sperling's B(f) in Garg & Dukkipati's (1984) printed form (f in Hz)."""
    f = np.asarray(f, dtype=float)
    return 0.588 * np.sqrt(
        (1.911 * f**2 + (0.25 * f**2) ** 2)
        / ((1.0 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2)
    )


def half_unit_4th_figure(values: np.ndarray) -> np.ndarray:
    """Half a unit in the fourth significant figure of each printed value."""
    return 0.5 * 10.0 ** (np.floor(np.log10(values)) - 3) + 1e-12


# ISO 8041-1:2017 Annex B design-goal factors, band n = -10 ... 26 (0.1 Hz ... 398 Hz).
BANDS = np.arange(-10, 27)
ISO8041_WK = [  # Table B.8
    0.03121, 0.04931, 0.07756, 0.1207, 0.1832, 0.2644, 0.3504, 0.4188, 0.4588, 0.4767,
    0.4825, 0.4846, 0.4935, 0.5308, 0.6335, 0.8071, 0.9648, 1.039, 1.054, 1.037,
    0.9884, 0.8989, 0.7743, 0.6373, 0.5103, 0.4031, 0.316, 0.2451, 0.1857, 0.1339,
    0.08873, 0.05311, 0.02922, 0.01528, 0.007795, 0.003935, 0.001978,
]  # fmt: skip
ISO8041_WD = [  # Table B.3
    0.06242, 0.09867, 0.1553, 0.242, 0.3682, 0.533, 0.7097, 0.854, 0.9443, 0.9914,
    1.011, 1.007, 0.9707, 0.8913, 0.7733, 0.6398, 0.5143, 0.4081, 0.3226, 0.255,
    0.2017, 0.1597, 0.1266, 0.1004, 0.07958, 0.06299, 0.04965, 0.03872, 0.02946, 0.0213,
    0.01414, 0.008478, 0.004668, 0.002442, 0.001246, 0.0006293, 0.0003164,
]  # fmt: skip
ISO8041_WB = [  # Table B.1 (the ISO 2631-4 / ISO 8041 Q set)
    0.02494, 0.03941, 0.06198, 0.09645, 0.1464, 0.2113, 0.28, 0.3347, 0.3666, 0.3808,
    0.3853, 0.3864, 0.3916, 0.4168, 0.496, 0.6653, 0.885, 1.026, 1.054, 1.026,
    0.9745, 0.9042, 0.8144, 0.7088, 0.5973, 0.4906, 0.395, 0.3118, 0.2389, 0.1734,
    0.1154, 0.06929, 0.03818, 0.01999, 0.0102, 0.005154, 0.002591,
]  # fmt: skip


# --------------------------------------------------------------------------------------------
# weightings as transfer functions


@pytest.mark.parametrize("name", ["wk", "wd", "wb", "sperling"])
def test_weightings_are_named_stable_siso_tfs(name: str) -> None:
    sys = cf.weighting(name)
    assert isinstance(sys, ct.TransferFunction)
    assert sys.input_labels == ["acc"]
    assert sys.output_labels == ["acc_weighted"]
    assert ct.isctime(sys, strict=True)
    assert np.all(ct.poles(sys).real < 0.0)
    assert gain(sys, 0.0)[0] == 0.0  # every weighting rejects a constant acceleration


def test_weighting_signal_names_and_system_name_are_passed_on() -> None:
    sys = cf.weighting("Wk", inputs="carbody_acc_z", outputs="carbody_acc_z_wk", name="wk_carbody")
    assert sys.input_labels == ["carbody_acc_z"]
    assert sys.output_labels == ["carbody_acc_z_wk"]
    assert sys.name == "wk_carbody"
    assert cf.weighting("wb", q_set="iso2631-4").output_labels == ["acc_weighted"]


def test_weighting_unknown_name_lists_the_valid_ones() -> None:
    with pytest.raises(ParameterError, match=r"'wk', 'wd', 'wb', 'sperling'; got 'wz'"):
        cf.weighting("wz")
    with pytest.raises(ParameterError, match=r"`weighting` must be one of"):
        cf.weighted_rms(0.01, np.ones(10), "iso")


def test_weighting_bad_signal_name() -> None:
    with pytest.raises(ParameterError, match=r"`outputs` must be a non-empty signal name"):
        cf.iso2631_wk(outputs="")
    with pytest.raises(ParameterError, match=r"`inputs` must not contain '.'"):
        cf.iso2631_wk(inputs="carbody.acc_z")


def test_wk_matches_iso8041_table_b8() -> None:
    table = np.array(ISO8041_WK)
    deviation = np.abs(gain(cf.iso2631_wk(), 10.0 ** (BANDS / 10)) - table)
    assert np.all(deviation <= half_unit_4th_figure(table)), BANDS[np.argmax(deviation)]


def test_wd_matches_iso8041_table_b3() -> None:
    table = np.array(ISO8041_WD)
    deviation = np.abs(gain(cf.iso2631_wd(), 10.0 ** (BANDS / 10)) - table)
    assert np.all(deviation <= half_unit_4th_figure(table)), BANDS[np.argmax(deviation)]


def test_wb_iso_q_set_matches_iso8041_table_b1() -> None:
    table = np.array(ISO8041_WB)
    deviation = np.abs(gain(cf.en12299_wb(q_set="iso2631-4"), 10.0 ** (BANDS / 10)) - table)
    assert np.all(deviation <= half_unit_4th_figure(table)), BANDS[np.argmax(deviation)]


def test_wk_matches_iso2631_table3_nominal_frequencies() -> None:
    # ISO 2631-1:1997 Table 3, Wk x 1000 at the nominal one-third-octave frequencies 1-80 Hz
    nominal = [1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8, 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80]
    table = [482, 484, 494, 531, 631, 804, 967, 1039, 1054, 1036,
             988, 902, 768, 636, 513, 405, 314, 246, 186, 132]  # fmt: skip
    np.testing.assert_allclose(1000 * gain(cf.iso2631_wk(), nominal), table, rtol=0, atol=1.0)
    # the same table rounded to two figures at 1, 6.3 and 80 Hz
    np.testing.assert_allclose(gain(cf.iso2631_wk(), [1.0, 6.3, 80.0]), [0.48, 1.05, 0.13],
                               rtol=0, atol=0.005)  # fmt: skip


def test_wb_en12299_q_set_against_hand_evaluation() -> None:
    # Independent evaluation of the Annex A product with the EN 12299 numbers typed here:
    # f1 0.4, f2 100 (Q 1/sqrt2), f3 = f4 = 16 Hz, Q4 0.63, f5 2.5 Q5 0.8, f6 4 Q6 0.8, and
    # BS 6841's un-normalised upward step with K = 0.4.
    f = np.array([0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5, 80.0])
    s = 1j * TWO_PI * f
    w = {k: TWO_PI * v for k, v in dict(w1=0.4, w2=100.0, w3=16.0, w4=16.0, w5=2.5, w6=4.0).items()}
    q = 1.0 / math.sqrt(2.0)
    h_h = s**2 / (s**2 + w["w1"] * s / q + w["w1"] ** 2)
    h_l = w["w2"] ** 2 / (s**2 + w["w2"] * s / q + w["w2"] ** 2)
    h_t = (1 + s / w["w3"]) / (1 + s / (w["w4"] * 0.63) + (s / w["w4"]) ** 2)
    h_s = (
        0.4
        * (1 + s / (w["w5"] * 0.8) + (s / w["w5"]) ** 2)
        / (1 + s / (w["w6"] * 0.8) + (s / w["w6"]) ** 2)
    )
    expected = np.abs(h_h * h_l * h_t * h_s)
    np.testing.assert_allclose(gain(cf.en12299_wb(), f), expected, rtol=1e-12, atol=0)
    # and the documented relation between the two Q sets
    f = np.logspace(-1, 2.6, 400)
    ratio = gain(cf.en12299_wb(), f) / gain(cf.en12299_wb(q_set="iso2631-4"), f)
    assert np.all(np.abs(ratio[f <= 1.0] - 1.0) < 0.015)
    assert np.all(np.abs(ratio[f <= 2.5] - 1.0) < 0.05)
    assert 0.12 < np.max(ratio) - 1.0 < 0.14


def test_wb_unknown_q_set() -> None:
    with pytest.raises(ParameterError, match=r"`q_set` must be one of 'en12299', 'iso2631-4'"):
        cf.en12299_wb(q_set="bs6841")


def test_sperling_tf_magnitude_equals_b() -> None:
    f = np.logspace(-2, 3, 2001)
    np.testing.assert_allclose(gain(cf.sperling_weighting(), f), sperling_b(f), rtol=1e-12, atol=0)


def test_sperling_tf_is_minimum_phase_and_strictly_proper() -> None:
    sys = cf.sperling_weighting()
    zeros = ct.zeros(sys)
    assert len(ct.poles(sys)) == 3 and len(zeros) == 2
    np.testing.assert_allclose(np.sort(zeros.real), [-TWO_PI * math.sqrt(1.911) / 0.25, 0.0],
                               rtol=1e-12, atol=1e-12)  # fmt: skip


def test_weighting_parameters_validate() -> None:
    with pytest.raises(ParameterError, match=r"`f1` must be < `f2`"):
        cf.WeightingParameters(
            f1=200.0, f2=100.0, f3=2.0, f4=2.0, q4=0.63, f5=math.inf, q5=1.0, f6=math.inf,
            q6=1.0, k=1.0, source="test",
        )  # fmt: skip
    with pytest.raises(ParameterError, match=r"`f5` and `f6` must be both finite or both"):
        cf.WeightingParameters(
            f1=0.4, f2=100.0, f3=2.0, f4=2.0, q4=0.63, f5=2.0, q5=1.0, f6=math.inf,
            q6=1.0, k=1.0, source="test",
        )  # fmt: skip


# --------------------------------------------------------------------------------------------
# weighting a time history


def steady_amplitude_phase(t: np.ndarray, y: np.ndarray, f0: float) -> tuple[float, float]:
    """Least-squares amplitude and phase of y = amp sin(2 pi f0 t + phase)."""
    basis = np.column_stack([np.sin(TWO_PI * f0 * t), np.cos(TWO_PI * f0 * t)])
    (c_sin, c_cos), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return float(np.hypot(c_sin, c_cos)), float(np.arctan2(c_cos, c_sin))


@pytest.mark.parametrize("f0", [0.5, 1.0, 6.3, 16.0, 80.0, 400.0])
def test_weight_signal_fft_has_the_analog_gain_and_phase(f0: float) -> None:
    # fs = 1 kHz, so 400 Hz is at 0.8 of Nyquist; judged on 12-18 s, after the start-up
    # transient (slowest Wk pole 1.78 1/s: e^-21 by 12 s)
    t = np.arange(0.0, 20.0, 1e-3)
    y = cf.weight_signal(t, 0.7 * np.sin(TWO_PI * f0 * t), "wk")
    sel = (t >= 12.0) & (t < 18.0)
    amp, phase = steady_amplitude_phase(t[sel], y[sel], f0)
    h = complex(cf.iso2631_wk()(1j * TWO_PI * f0))
    assert amp == pytest.approx(0.7 * abs(h), rel=1e-6)
    assert np.angle(np.exp(1j * (phase - np.angle(h)))) == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("f0", [1.0, 6.3, 16.0])
def test_weight_signal_bilinear_is_accurate_well_below_nyquist(f0: float) -> None:
    # Tustin warps the frequency axis by tan(pi f dt)/(pi f dt) - 1 <= 8.4e-4 at 16 Hz, 1 kHz
    t = np.arange(0.0, 20.0, 1e-3)
    y = cf.weight_signal(t, np.sin(TWO_PI * f0 * t), "wk", method="bilinear")
    sel = t >= 12.0
    amp, _ = steady_amplitude_phase(t[sel], y[sel], f0)
    assert amp == pytest.approx(gain(cf.iso2631_wk(), f0)[0], rel=1e-3)


def test_weight_signal_accepts_a_transfer_function_and_dt() -> None:
    low_pass = ct.tf([1.0], [1.0 / (TWO_PI * 5.0), 1.0])  # first order, 5 Hz corner
    dt = 2e-3
    t = np.arange(0.0, 10.0, dt)
    a = np.sin(TWO_PI * 5.0 * t)
    y = cf.weight_signal(dt, a, low_pass)
    np.testing.assert_allclose(y, cf.weight_signal(t, a, low_pass), rtol=0, atol=1e-15)
    amp, phase = steady_amplitude_phase(t[t > 3.0], y[t > 3.0], 5.0)
    assert amp == pytest.approx(1.0 / math.sqrt(2.0), rel=1e-6)
    assert phase == pytest.approx(-math.pi / 4.0, abs=1e-6)


def test_weight_signal_none_returns_the_record() -> None:
    a = np.array([1.0, 2.0, 3.0])
    out = cf.weight_signal(0.1, a, None)
    np.testing.assert_array_equal(out, a)
    assert out is not a


def test_weighting_with_gain_at_0hz_keeps_the_mean() -> None:
    """Only a weighting with zero gain at 0 Hz may drop the record's mean: a first-order low
    pass (5 Hz, tau = 1 / (2 pi 5) s, gain 1 at 0 Hz) started from rest on a constant 2 m/s^2
    gives the step response 2 (1 - exp(-t / tau)) (to 5e-6 measured, 1e-4 allowed, after the
    first 0.5 s); dropping the mean would give 0."""
    tau = 1.0 / (TWO_PI * 5.0)
    low_pass = ct.tf([1.0], [tau, 1.0])
    dt = 1e-3
    t = np.arange(0.0, 2.0, dt)
    y = cf.weight_signal(dt, np.full(t.size, 2.0), low_pass)
    late = (t > 0.5) & (t < 1.5)
    np.testing.assert_allclose(y[late], 2.0 * (1.0 - np.exp(-t[late] / tau)), rtol=0, atol=1e-4)


def test_gravity_offset_does_not_change_weighted_metrics() -> None:
    t = np.arange(0.0, 30.0, 2e-3)
    a = 0.3 * np.sin(TWO_PI * 3.0 * t) + 0.1 * np.sin(TWO_PI * 11.0 * t)
    for name in ("wk", "wb", "sperling"):
        np.testing.assert_allclose(
            cf.weighted_rms(t, a + 9.81, name), cf.weighted_rms(t, a, name), rtol=1e-9, atol=0
        )


@pytest.mark.parametrize(
    ("weighting_", "match"),
    [
        (ct.tf([1.0], [1.0, -1.0]), r"must be stable"),
        (ct.tf([1.0], [1.0, 1.0], dt=0.01), r"must be continuous time"),
        (ct.tf([[[1.0]], [[1.0]]], [[[1.0, 1.0]], [[1.0, 2.0]]]), r"must be SISO"),
        (ct.tf([1.0, 0.0, 0.0], [1.0, 1.0]), r"must be proper"),
    ],
)
def test_weight_signal_rejects_bad_transfer_functions(weighting_, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        cf.weight_signal(0.01, np.zeros(8), weighting_)


def test_weight_signal_unknown_method() -> None:
    with pytest.raises(ParameterError, match=r"`method` must be one of 'fft', 'bilinear'"):
        cf.weight_signal(0.01, np.zeros(8), method="zoh")


@pytest.mark.parametrize(
    ("timepts", "acc", "match"),
    [
        (np.arange(10) * 0.1, np.zeros(9), r"`acc` must have the same length as `timepts` \(10\)"),
        (np.array([0.0, 0.1, 0.2, 0.35]), np.zeros(4), r"`timepts` must be evenly spaced"),
        (np.array([0.0, 0.1, 0.1, 0.3]), np.zeros(4), r"strictly increasing"),
        (np.array([0.3, 0.2, 0.1]), np.zeros(3), r"strictly increasing"),
        (0.1, np.array([0.0, np.nan, 1.0]), r"`acc` must be finite; got nan at index 1"),
        (0.1, np.zeros((3, 2)), r"`acc` must be a 1-D array"),
        (0.1, np.zeros(1), r"at least 2 samples"),
        (-0.1, np.zeros(4), r"`timepts` as a sampling interval must be > 0"),
        (np.array([0.0, np.inf]), np.zeros(2), r"`timepts` must be finite"),
    ],
)
def test_record_validation(timepts, acc, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        cf.weighted_rms(timepts, acc)


# --------------------------------------------------------------------------------------------
# time-domain metrics on sines, by hand

T_SINE = 60.0  # [s]
DT_SINE = 1e-3  # [s]
# start-up transient share of the mean square ~ 1/(sigma T) = 1/(1.78 * 60) ~ 1 %; the r.m.s.
# feels half of it and the measured error is <= 0.17 % at 1 Hz (less at higher frequency)
RTOL_TRANSIENT = 0.5 / (1.78 * T_SINE)


@pytest.mark.parametrize("f0", [1.0, 4.0, 6.3, 16.0])
def test_weighted_rms_of_a_sine(f0: float) -> None:
    t = np.arange(0.0, T_SINE, DT_SINE)
    a = 0.5 * np.sin(TWO_PI * f0 * t)
    expected = 0.5 * gain(cf.iso2631_wk(), f0)[0] / math.sqrt(2.0)
    assert cf.weighted_rms(t, a) == pytest.approx(expected, rel=RTOL_TRANSIENT)
    assert cf.weighted_rms(t, a, None) == pytest.approx(0.5 / math.sqrt(2.0), rel=1e-12)


def test_vdv_of_a_sine() -> None:
    # integral of (A sin)^4 over whole periods = 3/8 A^4 T
    t = np.arange(0.0, T_SINE, DT_SINE)
    a = 0.5 * np.sin(TWO_PI * 4.0 * t)
    assert cf.vdv(t, a, None) == pytest.approx(0.5 * (3.0 * T_SINE / 8.0) ** 0.25, rel=1e-12)
    expected = 0.5 * gain(cf.iso2631_wk(), 4.0)[0] * (3.0 * T_SINE / 8.0) ** 0.25
    assert cf.vdv(t, a) == pytest.approx(expected, rel=RTOL_TRANSIENT)


def test_sperling_wz_of_a_sine_by_hand() -> None:
    # A = 0.2 m/s^2 = 20 cm/s^2 at 4 Hz:
    #   B(4) = 0.588 sqrt((1.911*16 + 4^2) / ((1 - 0.277*16)^2 + (1.563*4 - 0.0368*64)^2))
    #        = 0.588 sqrt(46.576 / (11.7786 + 15.1866)) = 0.772803
    #   Wz   = (20^2 * 0.772803^2 / 2)^(1/6.67) = 119.445^(1/6.67) = exp(4.78284 / 6.67)
    #        = exp(0.717067) = 2.04842
    b4 = 0.588 * math.sqrt(46.576 / ((1 - 0.277 * 16) ** 2 + (1.563 * 4 - 0.0368 * 64) ** 2))
    assert b4 == pytest.approx(0.772803, rel=1e-6)
    wz_hand = (20.0**2 * b4**2 / 2.0) ** (1 / 6.67)
    assert wz_hand == pytest.approx(2.04842, rel=1e-5)
    t = np.arange(0.0, T_SINE, DT_SINE)
    a = 0.2 * np.sin(TWO_PI * 4.0 * t)
    # Wz ~ ms^0.15: the transient error of the mean square is shrunk 0.15 times
    assert cf.sperling_wz(t, a) == pytest.approx(wz_hand, rel=0.15 * 2 * RTOL_TRANSIENT)
    assert cf.sperling_wz(t, a, amplitude="peak") == pytest.approx(
        wz_hand * 2.0 ** (1 / 6.67), rel=0.15 * 2 * RTOL_TRANSIENT
    )


@pytest.mark.parametrize("f0", [0.5, 1.0, 2.0, 4.0, 5.0, 8.0, 12.0, 20.0])
def test_sperling_peak_convention_reproduces_the_classic_index(f0: float) -> None:
    # Sperling's single-frequency index Wz = 0.896 (A^3 F(f) / f)^(1/10), A the peak in cm/s^2,
    # F = 0.325 f^2 (0.5-5.9 Hz), 400/f^2 (5.9-20 Hz), 1 above. B(f) is a rational fit of
    # (0.896^10 F/f)^(1/3); the fit error is at most 40 % in F, i.e. 5 % in Wz (f^0.1).
    amplitude_cm = 30.0
    correction = 0.325 * f0**2 if f0 < 5.9 else (400.0 / f0**2 if f0 < 20.0 else 1.0)
    classic = 0.896 * (amplitude_cm**3 * correction / f0) ** 0.1
    dt = 1e-3
    t = np.arange(0.0, 40.0, dt)
    a = amplitude_cm / 100.0 * np.sin(TWO_PI * f0 * t)
    assert cf.sperling_wz(t, a, amplitude="peak") == pytest.approx(classic, rel=0.06)


def test_sperling_unknown_amplitude() -> None:
    with pytest.raises(ParameterError, match=r"`amplitude` must be one of 'rms', 'peak'"):
        cf.sperling_wz(0.01, np.ones(16), amplitude="rms-peak")


def test_nmv_vertical_of_a_sine() -> None:
    # 4 Hz: every 5-s block holds 20 whole periods, so every block r.m.s. is A |Wb| / sqrt 2
    t = np.arange(0.0, T_SINE, DT_SINE)
    a = 0.4 * np.sin(TWO_PI * 4.0 * t)
    expected = 6.0 * 0.4 * gain(cf.en12299_wb(), 4.0)[0] / math.sqrt(2.0)
    # the first block carries the start-up transient, 1/60 of the record's share: < 1e-4
    assert cf.nmv_vertical(t, a) == pytest.approx(expected, rel=1e-4)
    iso = 6.0 * 0.4 * gain(cf.en12299_wb(q_set="iso2631-4"), 4.0)[0] / math.sqrt(2.0)
    assert cf.nmv_vertical(t, a, q_set="iso2631-4") == pytest.approx(iso, rel=1e-4)


def test_nmv_vertical_takes_the_95th_percentile_of_5s_blocks() -> None:
    # 20 blocks of 5 s with amplitudes 0.05 ... 1.00 m/s^2 at 4 Hz; the trailing 2.5 s is dropped
    dt = 1e-3
    amps = 0.05 * np.arange(1, 21)
    t = np.arange(0.0, 102.5, dt)
    block = np.minimum((t // 5.0).astype(int), 19)
    a = np.where(t < 100.0, amps[block], 5.0) * np.sin(TWO_PI * 4.0 * t)
    rms_blocks = amps * gain(cf.en12299_wb(), 4.0)[0] / math.sqrt(2.0)
    expected = 6.0 * np.percentile(rms_blocks, 95.0)  # 0.95*19 = 18.05: 0.95 r_19 + 0.05 r_20
    # amplitude jumps ring the weighting at each block start: 0.06 % measured, 1 % allowed
    assert cf.nmv_vertical(t, a) == pytest.approx(expected, rel=1e-2)


def test_comfort_metrics_give_nmv_from_exactly_one_5s_block() -> None:
    """A record of exactly 5 s (500 samples at 10 ms) is one EN 12299 block: N_MV is given;
    one sample fewer, none."""
    t = np.arange(500) * 0.01
    a = np.sin(2.0 * np.pi * t)
    assert cf.comfort_metrics(0.01, a).nmv == pytest.approx(
        cf.nmv_vertical(0.01, a, window=5.0), rel=1e-12
    )
    assert cf.comfort_metrics(0.01, a[:-1]).nmv is None


def test_fft_weighting_filters_from_rest_not_circularly() -> None:
    """A burst at the end of a quiet record: the weighted signal is the analog filter's
    response from rest (python-control, the same Wk), quiet before the burst. A circular FFT
    filter would wrap the burst's ring-down onto the start (measured: 0.445 of the peak there;
    zero-padded: 1e-6)."""
    dt = 1e-3
    t = np.arange(10_000) * dt
    a = np.where(t >= 9.0, np.sin(2.0 * np.pi * 5.0 * (t - 9.0)), 0.0)
    y = cf.weight_signal(dt, a, "wk")
    expected = ct.forced_response(cf.weighting("wk"), t, a).outputs
    peak = np.max(np.abs(expected))
    assert np.max(np.abs(y[t < 9.0])) < 1e-4 * peak
    assert np.max(np.abs(y - expected)) < 2e-3 * peak


def test_nmv_vertical_interpolates_the_95th_percentile_linearly() -> None:
    """20 blocks of 5 s at 4 Hz, amplitudes 0.05 ... 0.95 m/s^2 and a last block of 3 m/s^2:
    the 95th percentile of the 20 block r.m.s. values sits at rank 0.95 * 19 = 18.05, so
    N_MV = 6 |Wb(4)| / sqrt(2) (0.95 * 0.95 + 0.05 * 3) = 6 |Wb(4)| / sqrt(2) * 1.0525. The
    nearest rank would give 0.95 (-10 %), the percentile of the mean squares
    sqrt(0.95 * 0.95^2 + 0.05 * 3^2) = 1.143 (+9 %); the jump rings the weighting by < 1 %."""
    dt = 2e-3
    t = np.arange(0.0, 100.0, dt)
    amps = np.append(0.05 * np.arange(1, 20), 3.0)
    a = amps[np.minimum((t // 5.0).astype(int), 19)] * np.sin(TWO_PI * 4.0 * t)
    expected = 6.0 * gain(cf.en12299_wb(), 4.0)[0] / math.sqrt(2.0) * 1.0525
    assert cf.nmv_vertical(dt, a) == pytest.approx(expected, rel=1e-2)


def test_nmv_window_is_rounded_to_whole_samples_not_truncated() -> None:
    """At 99 samples/s, 5 s is 495 samples, but 5 / (1/99) = 494.99999999999994 in floating
    point: the block length is rounded to 495, so a 494-sample record is one sample short of
    a block (refused, as comfort_metrics gives no N_MV for it) and a 495-sample record is one
    block, N_MV = 6 times its Wb-weighted r.m.s."""
    dt = 1.0 / 99.0
    assert 5.0 / dt < 495.0
    a = 0.3 * np.sin(TWO_PI * 2.0 * np.arange(495) * dt)
    with pytest.raises(ParameterError, match=r"got 494 samples"):
        cf.nmv_vertical(dt, a[:-1])
    assert cf.comfort_metrics(dt, a[:-1]).nmv is None
    assert cf.nmv_vertical(dt, a) == pytest.approx(6.0 * cf.weighted_rms(dt, a, "wb"), rel=1e-12)


def test_nmv_vertical_short_record_is_an_error() -> None:
    t = np.arange(0.0, 4.0, 0.01)
    with pytest.raises(ParameterError, match=r"at least `window` = 5 s for N_MV; got 400 samples"):
        cf.nmv_vertical(t, np.sin(t))
    with pytest.raises(ParameterError, match=r"`window` must be > 0"):
        cf.nmv_vertical(t, np.sin(t), window=0.0)
    # a one-block record is fine: a_ZP95 is that block's r.m.s.
    assert cf.nmv_vertical(t, np.sin(t), window=4.0) > 0.0


# --------------------------------------------------------------------------------------------
# comfort scales


_SPERLING_WORDS = [
    (0.0, "very good"),
    (1.0, "very good"),
    (1.01, "good"),
    (2.0, "good"),
    (2.5, "satisfactory"),
    (3.0, "satisfactory"),
    (3.5, "acceptable for running"),
    (4.0, "acceptable for running"),
    (4.2, "not acceptable for running"),
    (4.5, "not acceptable for running"),
    (4.7, "dangerous"),
    (9.0, "dangerous"),
]
_NMV_WORDS = [
    (0.0, "very comfortable"),
    (0.99, "very comfortable"),
    (1.0, "comfortable"),
    (1.99, "comfortable"),
    (2.0, "medium"),
    (3.99, "medium"),
    (4.0, "uncomfortable"),
    (4.99, "uncomfortable"),
    (5.0, "very uncomfortable"),
    (12.0, "very uncomfortable"),
]


@pytest.mark.parametrize(
    ("scale", "value", "word"),
    [("sperling", *case) for case in _SPERLING_WORDS] + [("nmv", *case) for case in _NMV_WORDS],
)
def test_comfort_class_words(scale: str, value: float, word: str) -> None:
    """Sperling's Wz classes and EN 12299's N_MV classes, each boundary on its upper class."""
    classify = {"sperling": cf.sperling_class, "nmv": cf.nmv_class}[scale]
    assert classify(value) == word


@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf, "2", None, True])
def test_classes_reject_bad_values(value) -> None:
    with pytest.raises(ParameterError, match=r"`wz` must be"):
        cf.sperling_class(value)
    with pytest.raises(ParameterError, match=r"`nmv` must be"):
        cf.nmv_class(value)


# --------------------------------------------------------------------------------------------
# bundles


def test_comfort_metrics_bundle_and_as_dict() -> None:
    t = np.arange(0.0, 30.0, 2e-3)
    a = 0.3 * np.sin(TWO_PI * 1.2 * t) + 0.2 * np.sin(TWO_PI * 7.0 * t)
    m = cf.comfort_metrics(t, a)
    assert m.rms == pytest.approx(math.sqrt((0.3**2 + 0.2**2) / 2.0), rel=1e-12)
    assert m.weighted_rms == pytest.approx(cf.weighted_rms(t, a), rel=1e-12)
    assert m.vdv == pytest.approx(cf.vdv(t, a), rel=1e-12)
    assert m.sperling_wz == pytest.approx(cf.sperling_wz(t, a), rel=1e-12)
    assert m.nmv == pytest.approx(cf.nmv_vertical(t, a), rel=1e-12)
    assert m.classes.sperling == cf.sperling_class(m.sperling_wz)
    assert m.classes.nmv == cf.nmv_class(m.nmv)
    d = json.loads(json.dumps(m.as_dict()))
    assert set(d) == {"rms", "weighted_rms", "sperling_wz", "nmv", "vdv", "classes"}
    assert d["classes"] == {"sperling": m.classes.sperling, "nmv": m.classes.nmv}
    with pytest.raises(AttributeError):
        m.rms = 0.0  # frozen


def test_comfort_metrics_short_record_has_no_nmv() -> None:
    t = np.arange(0.0, 3.0, 1e-3)
    m = cf.comfort_metrics(t, 0.2 * np.sin(TWO_PI * 2.0 * t))
    assert m.nmv is None and m.classes.nmv is None
    assert json.loads(json.dumps(m.as_dict()))["nmv"] is None


# --------------------------------------------------------------------------------------------
# spectral metrics


def test_spectral_rms_of_a_flat_band() -> None:
    f = np.linspace(0.0, 50.0, 5001)
    g = np.where((f >= 1.0) & (f <= 20.0), 0.02, 0.0)
    # trapezoid: each band edge becomes a ramp over one 0.01 Hz step, adding half a step each
    assert cf.spectral_rms(f, g) == pytest.approx(math.sqrt(0.02 * 19.01), rel=1e-12)


def test_spectral_rms_is_the_trapezoidal_rule_on_an_uneven_grid() -> None:
    """G(f) = 1 + 2 f on 0, 1, 3, 7, 15 Hz: the trapezoidal rule is exact for a linear PSD,
    integral = 15 + 15^2 = 240 (a left-point sum would give 155, a sum with the first step as
    df 20.5)."""
    f = np.array([0.0, 1.0, 3.0, 7.0, 15.0])
    assert cf.spectral_rms(f, 1.0 + 2.0 * f) == pytest.approx(math.sqrt(240.0), rel=1e-12)


def test_spectral_sperling_of_a_narrow_band_is_the_sine_value() -> None:
    # a PSD line of area A^2/2 at 4 Hz is a sine of amplitude A
    f = np.array([3.999, 4.0, 4.001])
    g = np.array([0.0, 1.0, 0.0]) * (0.2**2 / 2.0) / 0.001
    b4 = sperling_b(4.0)
    assert cf.spectral_sperling_wz(f, g) == pytest.approx(
        (20.0**2 * b4**2 / 2.0) ** (1 / 6.67), rel=1e-5
    )


def make_record(rng: np.random.Generator, psd, duration: float, dt: float):
    """Gaussian record of one-sided PSD ``psd(f)``: complex-normal DFT coefficients.

    With x = irfft(C) over N samples and E|C_k|^2 = N^2 G_k df / 2, E[mean(x^2)] = sum G_k df.
    Each |C_k|^2 is exponential (its std equals its mean), so a mean square sum_k q_k |C_k|^2
    has relative standard deviation sqrt(sum q_k^2) / sum q_k.
    """
    n = round(duration / dt)
    freq = np.fft.rfftfreq(n, dt)
    g = psd(freq)
    scale = n * np.sqrt(g / duration / 4.0)
    coeffs = scale * (rng.standard_normal(freq.size) + 1j * rng.standard_normal(freq.size))
    coeffs[0] = coeffs[-1] = 0.0
    return np.arange(n) * dt, np.fft.irfft(coeffs, n), freq, g


def test_spectral_and_time_domain_metrics_agree_on_a_random_record() -> None:
    rng = np.random.default_rng(20240613)
    band = (0.5, 40.0)

    def psd(f):
        return np.where((f >= band[0]) & (f <= band[1]), 0.01, 0.0)  # [(m/s^2)^2/Hz]

    t, a, freq, g = make_record(rng, psd, duration=400.0, dt=5e-3)
    f_fine = np.linspace(0.0, 60.0, 60001)
    spec = cf.spectral_metrics(f_fine, psd(f_fine))

    def rel_std_ms(name):  # relative std of the record's (weighted) mean square
        w2 = 1.0 if name is None else gain(cf.weighting(name), freq) ** 2
        q = w2 * g
        return math.sqrt(np.sum(q**2)) / np.sum(q)

    # 4 standard deviations (the r.m.s. carries half the mean-square scatter, Wz 0.15 of it)
    # plus 1e-3 for the start-up transient of a 400 s record
    checks = [
        (cf.weighted_rms(t, a, None), spec.rms, 0.5 * rel_std_ms(None)),
        (cf.weighted_rms(t, a, "wk"), spec.weighted_rms, 0.5 * rel_std_ms("wk")),
        (cf.weighted_rms(t, a, "wb"), spec.weighted_rms_wb, 0.5 * rel_std_ms("wb")),
        (cf.sperling_wz(t, a), spec.sperling_wz, 0.15 * rel_std_ms("sperling")),
    ]
    for measured, predicted, sigma in checks:
        assert sigma < 0.01
        assert measured == pytest.approx(predicted, rel=4.0 * sigma + 1e-3)

    # on the record's own periodogram, time and frequency domain agree up to the transient
    f_p, g_p = scipy.signal.periodogram(a, fs=200.0, window="boxcar", detrend=False)
    # (the filter's start-up transient is ~1e-5 of the mean square of this 400-s record)
    assert cf.weighted_rms(t, a, "wk") == pytest.approx(cf.spectral_rms(f_p, g_p, "wk"), rel=1e-4)
    assert cf.sperling_wz(t, a) == pytest.approx(cf.spectral_sperling_wz(f_p, g_p), rel=1e-4)
    # the stationary N_MV estimate is a lower bound of the percentile definition here
    assert cf.nmv_vertical(t, a) > 6.0 * spec.weighted_rms_wb
    assert set(spec.as_dict()) == {"rms", "weighted_rms", "weighted_rms_wb", "sperling_wz"}


@pytest.mark.parametrize(
    ("freq", "psd", "match"),
    [
        (np.array([0.0, 1.0, 1.0]), np.ones(3), r"`freq_hz` must be finite, >= 0 and strictly"),
        (np.array([-1.0, 1.0]), np.ones(2), r"`freq_hz` must be finite, >= 0"),
        (np.array([0.0, 1.0]), np.ones(3), r"`psd` must have the shape of `freq_hz`"),
        (np.array([0.0, 1.0]), np.array([1.0, -1e-3]), r"`psd` must be finite and >= 0"),
        (np.array([1.0]), np.ones(1), r"`freq_hz` must be a 1-D array of >= 2 points"),
    ],
)
def test_spectral_validation(freq, psd, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        cf.spectral_rms(freq, psd)
    with pytest.raises(ParameterError, match=match):
        cf.spectral_metrics(freq, psd)
