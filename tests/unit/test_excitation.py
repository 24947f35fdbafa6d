"""Unit tests of rrvctl.excitation: profiles, wheel delays, wheel flats, spectra, files, specs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.signal import welch

from rrvctl.exceptions import ParameterError
from rrvctl.excitation import (
    EXCITATION_KINDS,
    CosineBump,
    CosineDip,
    DippedJoint,
    Excitation,
    FRASpectrum,
    GermanSpectrum,
    GradeChange,
    HarmonicProfile,
    MeasuredProfile,
    RandomProfile,
    TrackProfile,
    VerticalHump,
    WheelFlat,
    parse_spec,
    spec_of,
    surface_irregularity,
)

# l1 = 9 m, l2 = 1.25 m: (l1 + l2, l1 - l2, -l1 + l2, -l1 - l2)
WHEELS = (10.25, 7.75, -7.75, -10.25)


@pytest.fixture(scope="module")
def fra4() -> RandomProfile:
    return RandomProfile.fra(4, seed=11)


@pytest.fixture(scope="module")
def german_high() -> RandomProfile:
    return RandomProfile.german("high", seed=12)


# --------------------------------------------------------------------------------------------
# local profiles


def test_cosine_dip_shape_and_peak():
    dip = CosineDip(length=2.0, depth=0.004, start=3.0)
    s = np.array([0.0, 2.999, 3.0, 3.5, 4.0, 4.5, 5.0, 5.001, 10.0])
    expected = -0.002 * (1.0 - np.cos(2.0 * np.pi * (s - 3.0) / 2.0))
    expected[(s < 3.0) | (s > 5.0)] = 0.0
    np.testing.assert_allclose(dip.profile(s), expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(dip.profile(4.0), -0.004, rtol=1e-12, atol=0)
    np.testing.assert_allclose(dip.profile([3.5, 4.5]), [-0.002, -0.002], rtol=1e-12, atol=0)
    assert dip.profile(np.zeros((2, 3))).shape == (2, 3)


def test_defaults_and_surface_irregularity():
    assert CosineDip() == CosineDip(length=1.0, depth=0.005, start=1.0)
    assert surface_irregularity() == CosineDip(length=1.0, depth=0.005, start=1.0)
    assert DippedJoint() == DippedJoint(length=1.0, depth=0.003, shape="cosine", start=1.0)
    assert WheelFlat() == WheelFlat(0.05, 1, "rounded", 0.42, 0.5)


def test_cosine_bump_is_minus_the_dip():
    bump = CosineBump(length=1.5, height=0.003, start=0.5)
    dip = CosineDip(length=1.5, depth=0.003, start=0.5)
    s = np.linspace(-1.0, 4.0, 501)
    np.testing.assert_allclose(bump.profile(s), -dip.profile(s), rtol=0, atol=1e-16)
    np.testing.assert_allclose(bump.profile(1.25), 0.003, rtol=1e-12, atol=0)


def test_dipped_joint_shapes():
    cosine = DippedJoint(length=1.0, depth=0.003, shape="cosine", start=2.0)
    s = np.linspace(0.0, 5.0, 1001)
    np.testing.assert_allclose(
        cosine.profile(s), CosineDip(1.0, 0.003, 2.0).profile(s), rtol=0, atol=1e-16
    )
    tri = DippedJoint(length=1.0, depth=0.0035, shape="triangular", start=2.0)
    np.testing.assert_allclose(
        tri.profile([1.9, 2.0, 2.25, 2.5, 2.75, 3.0, 3.1]),
        [0.0, 0.0, -0.00175, -0.0035, -0.00175, 0.0, 0.0],
        rtol=0,
        atol=1e-15,
    )


@settings(max_examples=60)
@given(
    s=st.lists(st.floats(-10.0, 20.0), min_size=1, max_size=30),
    length=st.floats(0.01, 5.0),
    depth=st.floats(1e-5, 0.05),
    start=st.floats(0.0, 10.0),
    shape=st.sampled_from(["cosine", "triangular"]),
)
def test_property_local_profiles_bounded(s, length, depth, start, shape):
    s = np.array(s)
    dip = CosineDip(length, depth, start).profile(s)
    assert np.all(dip <= 0.0) and np.all(dip >= -depth * (1 + 1e-12))
    bump = CosineBump(length, depth, start).profile(s)
    assert np.all(bump >= 0.0) and np.all(bump <= depth * (1 + 1e-12))
    joint = DippedJoint(length, depth, shape, start).profile(s)
    assert np.all(joint <= 0.0) and np.all(joint >= -depth * (1 + 1e-12))
    outside = (s < start) | (s > start + length)
    assert np.all(dip[outside] == 0.0) and np.all(joint[outside] == 0.0)


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: CosineDip(depth=-0.01), r"`dip.depth` must be > 0 \[m\]; got -0.01"),
        (lambda: CosineDip(length=0.0), r"`dip.length` must be > 0 \[m\]; got 0"),
        (lambda: CosineDip(start=-1.0), r"`dip.start` must be >= 0 \[m\]; got -1"),
        (lambda: CosineDip(depth=math.nan), r"`dip.depth` must be finite"),
        (lambda: CosineDip(depth="5"), r"`dip.depth` must be a number; got '5'"),
        (lambda: CosineDip(depth=True), r"`dip.depth` must be a number; got True"),
        (lambda: CosineBump(height=0.0), r"`bump.height` must be > 0 \[m\]"),
        (lambda: CosineBump(length=-1.0), r"`bump.length` must be > 0 \[m\]"),
        (lambda: CosineBump(start=-0.1), r"`bump.start` must be >= 0 \[m\]"),
        (lambda: DippedJoint(depth=-1.0), r"`joint.depth` must be > 0 \[m\]"),
        (lambda: DippedJoint(length=0.0), r"`joint.length` must be > 0 \[m\]"),
        (lambda: DippedJoint(start=-2.0), r"`joint.start` must be >= 0 \[m\]"),
        (lambda: DippedJoint(shape="square"), r"`joint.shape` must be one of cosine, triang"),
    ],
)
def test_local_profile_validation(build, match):
    with pytest.raises(ParameterError, match=match):
        build()


@pytest.mark.parametrize(
    "build",
    [
        lambda a: CosineDip(depth=a),
        lambda a: CosineBump(height=a),
        lambda a: DippedJoint(depth=a),
        lambda a: HarmonicProfile(wavelength=1.0, amplitude=a),
    ],
    ids=["dip", "bump", "joint", "sine"],
)
def test_irregularity_limit_is_0_1_m_inclusive(build):
    """A depth, height or amplitude is bounded by three flange heights, 0.1 m, itself allowed."""
    assert build(0.1) is not None
    with pytest.raises(ParameterError, match=r"must be <= 0.1 \[m\]; got 0.1001"):
        build(0.1001)


def test_frozen():
    dip = CosineDip()
    with pytest.raises(AttributeError):
        dip.depth = 0.1  # type: ignore[misc]


# --------------------------------------------------------------------------------------------
# wheel inputs and delays


def test_wheel_inputs_shape_and_delays():
    dip = CosineDip(length=1.0, depth=0.005, start=2.0)
    speed = 20.0
    t = np.linspace(0.0, 2.0, 20001)
    eta = dip.wheel_inputs(t, speed, WHEELS)
    assert eta.shape == (4, t.size)
    tau = dip.exact_delays(speed, WHEELS)
    np.testing.assert_allclose(tau, [0.0, 2.5 / 20, 18.0 / 20, 20.5 / 20], rtol=1e-14, atol=0)
    # wheel i sees wheel 1's history delayed by tau_i = (x_1 - x_i) / V
    for i in range(4):
        np.testing.assert_allclose(eta[i], dip.profile(speed * (t - tau[i])), rtol=0, atol=1e-15)
    # the lowest point reaches wheel i at (start + length/2 + x_1 - x_i) / V
    t_min = t[np.argmin(eta, axis=1)]
    np.testing.assert_allclose(t_min, (2.5 + np.array([0, 2.5, 18.0, 20.5])) / speed, atol=1e-4)
    np.testing.assert_allclose(eta.min(axis=1), -0.005, rtol=1e-6, atol=0)
    assert np.all(eta[:, 0] == 0.0)  # starts from equilibrium


def test_wheel_inputs_scalar_time():
    eta = CosineDip(start=0.0).wheel_inputs(0.0125, 20.0, WHEELS)
    assert eta.shape == (4,)
    np.testing.assert_allclose(eta, [-0.0025, 0.0, 0.0, 0.0], rtol=1e-12, atol=1e-18)


def test_random_profile_wheel_delays(fra4):
    speed = 30.0
    t = np.linspace(0.0, 3.0, 3001)
    eta = fra4.wheel_inputs(t, speed, WHEELS)
    tau = fra4.exact_delays(speed, WHEELS)
    for i in range(4):
        np.testing.assert_allclose(eta[i], fra4.profile(speed * (t - tau[i])), rtol=0, atol=1e-12)
    assert np.all(eta[1:, 0] == 0.0)  # trailing wheels stand at s < 0


@settings(max_examples=40)
@given(
    x1=st.floats(0.0, 15.0),
    gaps=st.lists(st.floats(0.0, 12.0), min_size=3, max_size=3),
    speed=st.floats(1.0, 120.0),
    start=st.floats(0.0, 5.0),
)
def test_property_wheel_delays(x1, gaps, speed, start):
    x = x1 - np.cumsum([0.0, *gaps])  # front first
    bump = CosineBump(length=0.7, height=0.002, start=start)
    t = np.linspace(0.0, 1.0, 101)
    eta = bump.wheel_inputs(t, speed, x)
    np.testing.assert_allclose(bump.exact_delays(speed, x), (x[0] - x) / speed, rtol=1e-14, atol=0)
    for i in range(4):
        np.testing.assert_allclose(
            eta[i], bump.profile(speed * t + x[i] - x[0]), rtol=0, atol=1e-15
        )


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": 0.0}, r"`speed` must be > 0 \[m/s\]; got 0"),
        ({"speed": -5.0}, r"`speed` must be > 0 \[m/s\]; got -5"),
        ({"speed": math.inf}, r"`speed` must be finite"),
        ({"speed": "fast"}, r"`speed` must be a number"),
        ({"wheel_positions": (1.0, 0.0, -1.0)}, r"`wheel_positions` must be 4 numbers"),
        ({"wheel_positions": ("a", 0, 0, 0)}, r"`wheel_positions` must be 4 numbers"),
        ({"wheel_positions": (1.0, 0.0, math.nan, -1.0)}, r"`wheel_positions` must be finite"),
        ({"wheel_positions": (-10.25, -7.75, 7.75, 10.25)}, r"must be front first"),
        ({"timepts": [0.0, math.nan]}, r"`timepts` must be finite"),
        ({"timepts": ["x"]}, r"`timepts` must be an array of times"),
    ],
)
@pytest.mark.parametrize("excitation", [CosineDip(), WheelFlat()], ids=["dip", "flat"])
def test_wheel_inputs_validation(excitation, kwargs, match):
    args = {"timepts": [0.0, 0.1], "speed": 10.0, "wheel_positions": WHEELS, **kwargs}
    with pytest.raises(ParameterError, match=match):
        excitation.wheel_inputs(**args)


def test_exact_delays_validation():
    with pytest.raises(ParameterError, match=r"`speed` must be > 0"):
        CosineDip().exact_delays(0.0, WHEELS)
    with pytest.raises(ParameterError, match=r"front first"):
        CosineDip().exact_delays(10.0, WHEELS[::-1])


def test_class_hierarchy_and_names():
    for exc, name in [
        (CosineDip(), "dip"),
        (CosineBump(), "bump"),
        (DippedJoint(), "joint"),
        (WheelFlat(), "flat"),
        (RandomProfile.fra(3, seed=0), "fra"),
        (RandomProfile.german("low", seed=0), "german"),
    ]:
        assert isinstance(exc, Excitation)
        assert exc.name == name
        assert exc.describe()["kind"] == name
        json.dumps(exc.describe())
    assert not isinstance(WheelFlat(), TrackProfile)


# --------------------------------------------------------------------------------------------
# wheel flat


def test_flat_only_on_its_wheel_and_repeats():
    flat = WheelFlat(length=0.06, wheel=3, shape="rounded", wheel_radius=0.45, start=0.2)
    speed = 25.0
    period = 2.0 * math.pi * 0.45 / speed
    t = np.linspace(0.0, 0.5, 50001)
    eta = flat.wheel_inputs(t, speed, WHEELS)
    assert np.all(eta[[0, 1, 3]] == 0.0)
    assert eta[2].min() < 0.0
    # repeats every 2 pi R / V once it has arrived
    later = t[t > 0.2 / speed]
    np.testing.assert_allclose(
        flat.wheel_inputs(later + period, speed, WHEELS)[2],
        flat.wheel_inputs(later, speed, WHEELS)[2],
        rtol=0,
        atol=1e-12,
    )
    # first arrival at rolling distance `start`, nothing before
    assert np.all(eta[2][speed * t < 0.2] == 0.0)
    first = t[np.argmax(eta[2] < 0.0)]
    np.testing.assert_allclose(first * speed, 0.2, atol=2 * speed * (t[1] - t[0]))
    # number of passes in 0.5 s
    r = speed * t
    passes = np.unique(np.floor((r[eta[2] < 0.0] - 0.2) / flat.circumference))
    assert passes.size == math.floor((r[-1] - 0.2) / flat.circumference) + 1


def test_rounded_flat_depth_and_shape():
    flat = WheelFlat(length=0.05, wheel_radius=0.42, start=0.0)
    depth = 0.05**2 / (16 * 0.42)
    np.testing.assert_allclose(flat.depth, depth, rtol=1e-14, atol=0)
    np.testing.assert_allclose(flat.depth, 3.72e-4, rtol=1e-3, atol=0)
    u = np.array([0.0, 0.0125, 0.025, 0.0375, 0.05, 0.06])
    expected = [0.0, -depth / 2, -depth, -depth / 2, 0.0, 0.0]
    np.testing.assert_allclose(flat.equivalent_irregularity(u), expected, rtol=0, atol=1e-15)
    assert flat.span == 0.05
    np.testing.assert_allclose(flat.circumference, 2 * math.pi * 0.42, rtol=1e-15, atol=0)
    assert flat.describe()["depth"] == flat.depth


def test_new_flat_depth_about_L2_over_8R():
    flat = WheelFlat(length=0.05, shape="new", wheel_radius=0.42, start=0.0)
    alpha = math.asin(0.05 / 0.84)
    np.testing.assert_allclose(flat.depth, 0.42 * (1 - math.cos(alpha)), rtol=1e-14, atol=0)
    # R (1 - cos alpha) = L^2/(8R) (1 + (L/2R)^2/4 + ...): 0.09 % more for L/(2R) = 0.06
    np.testing.assert_allclose(flat.depth, 0.05**2 / (8 * 0.42), rtol=2e-3, atol=0)
    u = np.linspace(-0.01, 0.07, 8001)
    eta = flat.equivalent_irregularity(u)
    # deepest with the flat level, u = R alpha (a kink there: the pivot changes edge)
    np.testing.assert_allclose(flat.equivalent_irregularity(0.42 * alpha), -flat.depth, rtol=1e-12)
    assert np.all(eta >= -flat.depth)
    np.testing.assert_allclose(u[np.argmin(eta)], 0.42 * alpha, atol=2e-5)
    np.testing.assert_allclose(flat.span, 2 * 0.42 * alpha, rtol=1e-14, atol=0)
    assert flat.span > flat.length
    assert np.all(eta[(u < 0) | (u > flat.span)] == 0.0)


def _drop_by_geometry(radius: float, length: float, phi: float) -> float:
    """Drop of the centre of a circle with a flat chord, rotated by phi, on a level rail."""
    alpha = math.asin(length / (2 * radius))
    theta = np.linspace(-np.pi / 2 + alpha, 3 * np.pi / 2 - alpha, 200001)  # the round part
    chord = np.linspace(-1, 1, 2001) * radius * math.sin(alpha)  # the flat
    x = np.concatenate([radius * np.cos(theta), chord])
    y = np.concatenate([radius * np.sin(theta), np.full(2001, -radius * math.cos(alpha))])
    y_rotated = x * math.sin(phi) + y * math.cos(phi)
    return radius + y_rotated.min()


@pytest.mark.parametrize("phi_fraction", [-1.0, -0.6, -0.2, 0.0, 0.3, 0.8, 1.0, 1.5])
def test_new_flat_matches_chord_geometry(phi_fraction):
    radius, length = 0.42, 0.08
    flat = WheelFlat(length=length, shape="new", wheel_radius=radius, start=0.0)
    alpha = math.asin(length / (2 * radius))
    phi = phi_fraction * alpha
    u = radius * (phi + alpha)  # rolling distance since the flat reached the rail
    expected = -_drop_by_geometry(radius, length, phi) if abs(phi) <= alpha else 0.0
    np.testing.assert_allclose(flat.equivalent_irregularity(u), expected, rtol=0, atol=1e-9)


@settings(max_examples=60)
@given(
    r=st.lists(st.floats(0.0, 30.0), min_size=1, max_size=20),
    length=st.floats(0.005, 0.2),
    shape=st.sampled_from(["rounded", "new"]),
)
def test_property_flat_bounded(r, length, shape):
    flat = WheelFlat(length=length, shape=shape, start=0.3)
    eta = flat.equivalent_irregularity(np.array(r))
    assert np.all(eta <= 0.0) and np.all(eta >= -flat.depth * (1 + 1e-12))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"length": 0.0}, r"`flat.length` must be > 0 \[m\]; got 0"),
        ({"length": 0.9}, r"`flat.length` must be < 2 `flat.wheel_radius`.*got 0.9 >= 0.84"),
        ({"wheel": 0}, r"`flat.wheel` must be one of 1, 2, 3, 4; got 0"),
        ({"wheel": 5}, r"`flat.wheel` must be one of 1, 2, 3, 4; got 5"),
        ({"wheel": 1.0}, r"`flat.wheel` must be an integer; got 1.0"),
        ({"wheel": True}, r"`flat.wheel` must be an integer; got True"),
        ({"shape": "square"}, r"`flat.shape` must be one of rounded, new; got 'square'"),
        ({"wheel_radius": -0.42}, r"`flat.wheel_radius` must be > 0 \[m\]; got -0.42"),
        ({"start": -0.1}, r"`flat.start` must be >= 0 \[m\]; got -0.1"),
    ],
)
def test_flat_validation(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        WheelFlat(**kwargs)


def test_flat_chord_must_be_shorter_than_the_wheel_diameter():
    """A flat is a chord of the wheel's circle, 0 < L < 2 R: the diameter itself is rejected."""
    assert WheelFlat(length=0.8399, wheel_radius=0.42).length == 0.8399
    with pytest.raises(ParameterError, match=r"`flat.length` must be < 2 .*got 0.84 >= 0.84"):
        WheelFlat(length=0.84, wheel_radius=0.42)


# --------------------------------------------------------------------------------------------
# spectra


def test_psd_by_hand():
    # FRA class 4 at Omega = 1 rad/m: k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)) cm^2
    fra = 0.25 * 0.5376 * 0.8245**2 / (1.0 * (1.0 + 0.8245**2)) * 1e-4
    np.testing.assert_allclose(FRASpectrum(4).psd(1.0), fra, rtol=1e-12, atol=0)
    np.testing.assert_allclose(FRASpectrum(4).psd(1.0), 5.43905e-6, rtol=1e-5, atol=0)
    # German low at Omega = 0.5 rad/m, m^2/(rad/m)
    ger = 4.032e-7 * 0.8246**2 / ((0.25 + 0.0206**2) * (0.25 + 0.8246**2))
    np.testing.assert_allclose(GermanSpectrum("low").psd(0.5), ger, rtol=1e-12, atol=0)
    np.testing.assert_allclose(
        GermanSpectrum("high").psd(0.5) / GermanSpectrum("low").psd(0.5),
        1.080e-6 / 4.032e-7,
        rtol=1e-12,
        atol=0,
    )
    ratio = FRASpectrum(1).psd([0.1, 2.0]) / FRASpectrum(6).psd([0.1, 2.0])
    np.testing.assert_allclose(ratio, 1.2107 / 0.0339, rtol=1e-12, atol=0)


@pytest.mark.parametrize(
    ("track_class", "roughness"),
    [(1, 1.2107), (2, 1.0181), (3, 0.6816), (4, 0.5376), (5, 0.2095), (6, 0.0339)],
)
def test_fra_spectrum_of_every_class_is_the_published_one(track_class, roughness):
    """S = k A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)) cm^2/(rad/m), k = 0.25, Omega_c =
    0.8245 rad/m, A_v [cm^2 rad/m] of the class (US FRA track classes, Hamid and Yang)."""
    omega = np.array([0.05, 0.5, 2.0])
    expected = 0.25 * roughness * 0.8245**2 / (omega**2 * (omega**2 + 0.8245**2)) * 1e-4
    np.testing.assert_allclose(FRASpectrum(track_class).psd(omega), expected, rtol=1e-12, atol=0)


@pytest.mark.parametrize("spectrum", [FRASpectrum(2), GermanSpectrum("high")], ids=["fra", "ger"])
def test_integral_matches_quad(spectrum):
    for lo, hi in [(0.0206, 4.12), (0.1, 0.2), (1.0, 3.0)]:
        value, _ = quad(lambda w: float(spectrum.psd(w)), lo, hi)
        np.testing.assert_allclose(spectrum.integral(lo, hi), value, rtol=1e-9, atol=0)


def test_variance_closed_form():
    profile = RandomProfile.fra(6, seed=0)
    lo, hi, c = 2 * np.pi / 304.8, 2 * np.pi / 1.524, 0.8245
    # k A_v [1/lo - 1/hi - (atan(hi/c) - atan(lo/c))/c] cm^2
    value = 0.25 * 0.0339 * (1 / lo - 1 / hi - (np.arctan(hi / c) - np.arctan(lo / c)) / c) * 1e-4
    np.testing.assert_allclose(profile.variance(), value, rtol=1e-8, atol=0)
    np.testing.assert_allclose(profile.variance(), 3.952e-5, rtol=1e-3, atol=0)


def test_psd_band_limited_and_temporal(fra4):
    omega = np.array([0.01, 0.0207, 1.0, 4.1, 5.0])
    np.testing.assert_allclose(
        fra4.psd(omega), [0, *FRASpectrum(4).psd(omega[1:4]), 0], rtol=1e-14, atol=0
    )
    # S_t(omega) = S(omega / V) / V: the same variance in time as in space
    speed = 40.0
    np.testing.assert_allclose(fra4.temporal_psd(40.0, speed), fra4.psd(1.0) / 40.0, rtol=1e-14)
    w = np.linspace(fra4.omega_min * speed, fra4.omega_max * speed, 400001)
    np.testing.assert_allclose(
        np.trapezoid(fra4.temporal_psd(w, speed), w), fra4.variance(), rtol=1e-3, atol=0
    )
    with pytest.raises(ParameterError, match=r"`speed` must be > 0"):
        fra4.temporal_psd(1.0, -1.0)


# --------------------------------------------------------------------------------------------
# random profiles


@pytest.mark.parametrize("which", ["fra4", "german_high"])
def test_sample_variance_matches_psd_integral(which, request):
    """The mean square over one period equals the band integral of S (Parseval).

    The cosines are whole harmonics of the period and a_n^2 / 2 is the integral of S over
    bin n, so over one full period the sample variance equals `variance()` for any phases; what
    is left is the Hermite interpolation (1e-7 relative here) and quad (1e-10). rtol = 1e-4 is
    tight enough to catch a factor 2 (one- vs two-sided) or 2 pi (Hz vs rad/m) mistake by a wide
    margin. The profile sampled at 2^17 points of the period (> twice the highest harmonic).
    """
    profile = request.getfixturevalue(which)
    s = profile.ramp_length + np.arange(2**17) * (profile.period / 2**17)
    z = profile.profile(s)
    np.testing.assert_allclose(np.mean(z), 0.0, rtol=0, atol=1e-6 * np.sqrt(profile.variance()))
    np.testing.assert_allclose(np.var(z), profile.variance(), rtol=1e-4, atol=0)
    assert profile.period > 10_000.0


@pytest.mark.parametrize("which", ["fra4", "german_high"])
def test_welch_band_powers_match_spectrum(which, request):
    """Welch's estimate of the profile's PSD, integrated over octave bands, matches S.

    Checks where the power sits in frequency (rad/m vs cycles/m), which Parseval cannot.
    Segments of 819 m over one period (~30 segments, 50 % overlap) leave a few per cent of
    scatter in each band; the lowest octave (0.05-0.1 rad/m) is left out as the Hann window's
    leakage of the steep spectrum biases it by ~10 %. Tolerance 10 %.
    """
    profile = request.getfixturevalue(which)
    h = 0.1
    z = profile.profile(np.arange(profile.ramp_length, profile.ramp_length + profile.period, h))
    freq, pxx = welch(z, fs=1.0 / h, nperseg=2**13)
    omega, s_omega = 2 * np.pi * freq, pxx / (2 * np.pi)  # m^2/(cycle/m) -> m^2/(rad/m)
    for lo, hi in [(0.1, 0.2), (0.2, 0.4), (0.4, 0.8), (0.8, 1.6), (1.6, 3.2)]:
        band = (omega >= lo) & (omega < hi)
        estimate = np.sum(s_omega[band]) * (omega[1] - omega[0])
        np.testing.assert_allclose(estimate, profile.spectrum.integral(lo, hi), rtol=0.1, atol=0)


def test_interpolation_matches_direct_sum(fra4, german_high):
    s = np.random.default_rng(5).uniform(fra4.ramp_length, 3000.0, 200)
    for profile in (fra4, german_high):
        direct = profile.direct_profile(s)
        std = math.sqrt(profile.variance())
        np.testing.assert_allclose(profile.profile(s), direct, rtol=0, atol=1e-6 * std)
    # beyond the period as well, and inside the ramp
    s = np.array([0.5, 2.5, fra4.period + 123.4, 3 * fra4.period + 7.0])
    np.testing.assert_allclose(fra4.profile(s), fra4.direct_profile(s), rtol=0, atol=1e-8)


def test_ramp_and_zero_before_start(fra4):
    s = np.array([-100.0, -1e-9, 0.0])
    np.testing.assert_array_equal(fra4.profile(s), 0.0)
    ramp = fra4.ramp_length
    unramped = RandomProfile.fra(4, seed=11, ramp_length=0.0)
    np.testing.assert_allclose(
        fra4.profile(ramp / 2), 0.5 * unramped.profile(ramp / 2), rtol=1e-12, atol=0
    )
    s = np.linspace(ramp, ramp + 50, 11)
    np.testing.assert_allclose(fra4.profile(s), unramped.profile(s), rtol=1e-12, atol=0)
    # smooth start: the first centimetres stay far below the profile's rms
    assert abs(fra4.profile(0.01)) < 1e-4 * math.sqrt(fra4.variance())
    assert unramped.profile(-0.5) == 0.0
    assert fra4.ramp_length == 5.0


def test_seeds():
    a = RandomProfile.german("low", seed=3)
    s = np.linspace(0.0, 200.0, 101)
    np.testing.assert_array_equal(a.profile(s), RandomProfile.german("low", seed=3).profile(s))
    assert a == RandomProfile.german("low", seed=3)
    b = RandomProfile.german("low", seed=4)
    assert not np.allclose(a.profile(s), b.profile(s), rtol=0, atol=1e-4)
    assert a != b
    # no seed: a fresh one, recorded, so the profile can be rebuilt from describe()
    c = RandomProfile.german("low")
    assert isinstance(c.seed, int) and c.describe()["seed"] == c.seed
    np.testing.assert_array_equal(
        c.profile(s), RandomProfile.german("low", seed=c.describe()["seed"]).profile(s)
    )
    assert RandomProfile.german("low").seed != c.seed
    # a Generator gives one draw
    d = RandomProfile.german("low", seed=np.random.default_rng(9))
    assert d.seed == RandomProfile.german("low", seed=np.random.default_rng(9)).seed


def test_random_profile_describe(fra4):
    info = fra4.describe()
    assert info == {
        "kind": "fra",
        "track_class": 4,
        "seed": 11,
        "wavelength_min": 1.524,
        "wavelength_max": 304.8,
        "n_components": 8192,
        "ramp_length": 5.0,
        "variance": fra4.variance(),
    }
    json.dumps(info)
    assert RandomProfile.german("high", seed=1).describe()["level"] == "high"


def test_random_profile_long_record(fra4):
    """A long record at speed evaluates (speed is measured by the benchmark, not here)."""
    t = np.linspace(0.0, 10.0, 100_000)
    eta = fra4.wheel_inputs(t, 50.0, WHEELS)
    assert eta.shape == (4, 100_000) and np.all(np.isfinite(eta))


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: RandomProfile.fra(0), r"`fra.track_class` must be one of 1, 2, 3, 4, 5, 6; got 0"),
        (lambda: RandomProfile.fra(7), r"`fra.track_class` must be one of .*; got 7"),
        (lambda: RandomProfile.fra("4"), r"`fra.track_class` must be an integer; got '4'"),
        (lambda: RandomProfile.fra(4.0), r"`fra.track_class` must be an integer; got 4.0"),
        (lambda: RandomProfile.german("medium"), r"`german.level` must be one of low, high"),
        (lambda: RandomProfile.fra(4, seed=-1), r"`fra.seed` must be >= 0; got -1"),
        (lambda: RandomProfile.fra(4, seed=1.5), r"`fra.seed` must be an integer; got 1.5"),
        (
            lambda: RandomProfile.fra(4, wavelength_min=0.0),
            r"`fra.wavelength_min` must be > 0 \[m\]; got 0",
        ),
        (
            lambda: RandomProfile.german("low", wavelength_max=-3.0),
            r"`german.wavelength_max` must be > 0 \[m\]; got -3",
        ),
        (
            lambda: RandomProfile.fra(4, wavelength_min=50.0, wavelength_max=20.0),
            r"`fra.wavelength_min` must be < `fra.wavelength_max` \[m\]; got 50 >= 20",
        ),
        (lambda: RandomProfile.fra(4, n_components=8), r"`fra.n_components` must be in 16"),
        (lambda: RandomProfile.fra(4, n_components=1e4), r"`fra.n_components` must be an int"),
        (lambda: RandomProfile.fra(4, ramp_length=-1.0), r"`fra.ramp_length` must be >= 0"),
        (lambda: RandomProfile("fra"), r"`random.spectrum` must be a TrackSpectrum"),
    ],
)
def test_random_profile_validation(build, match):
    with pytest.raises(ParameterError, match=match):
        build()


@pytest.mark.parametrize(
    "profile",
    [RandomProfile.fra(4, seed=0), RandomProfile.german("high", seed=0)],
    ids=["fra4", "german-high"],
)
def test_the_components_tile_the_band(profile):
    """The harmonics ``n dOmega`` run from the band's lower to its upper edge, each carrying the
    spectrum's integral over its own bin clipped to the band, so their powers ``a_n^2 / 2``
    add up to the band's whole variance (exactly, by the closed-form integral: a bin left out
    at either edge is missing from the sum)."""
    n, amplitude, _ = profile._components
    step = profile.omega_step
    assert abs(n[0] * step - profile.omega_min) <= 0.5 * step
    assert abs(n[-1] * step - profile.omega_max) <= 0.5 * step
    assert np.all(np.diff(n) == 1)
    total = profile.spectrum.integral(profile.omega_min, profile.omega_max)
    assert np.sum(amplitude**2 / 2) == pytest.approx(total, rel=1e-11)


def test_few_components_still_match_variance():
    profile = RandomProfile.fra(2, seed=1, n_components=16, wavelength_min=2.0, wavelength_max=50.0)
    z = profile.profile(profile.ramp_length + np.arange(4096) * profile.period / 4096)
    np.testing.assert_allclose(np.var(z), profile.variance(), rtol=1e-4, atol=0)


def test_the_first_harmonic_carries_the_band_below_it():
    """With dOmega > 2 Omega_min the first harmonic (n = 1) takes S from the band's lower edge
    up, so the mean square over a period is still the band integral of S (Parseval)."""
    profile = RandomProfile.fra(
        2, seed=3, n_components=16, wavelength_min=1.0, wavelength_max=100.0
    )
    assert profile.omega_min < 0.5 * profile.omega_step  # the band starts below bin n = 1
    z = profile.profile(profile.ramp_length + np.arange(4096) * profile.period / 4096)
    np.testing.assert_allclose(np.var(z), profile.variance(), rtol=1e-4, atol=0)


def test_n_components_bounds_16_and_65536_are_allowed():
    """The documented range of the number of cosines, 16..65536, includes both ends."""
    assert RandomProfile.fra(4, seed=0, n_components=16).n_components == 16
    assert RandomProfile.fra(4, seed=0, n_components=65536).n_components == 65536
    for n in (15, 65537):
        with pytest.raises(ParameterError, match=rf"must be in 16..65536; got {n}"):
            RandomProfile.fra(4, seed=0, n_components=n)


def test_period_is_n_components_over_the_band_in_cycles_per_metre():
    """dOmega = (2 pi / lambda_min - 2 pi / lambda_max) / N, so the period 2 pi / dOmega is
    N / (1 / lambda_min - 1 / lambda_max): 12.55 km for N = 8192 over 5-1000 ft."""
    for n in (16, 8192):
        period = RandomProfile.fra(4, seed=0, n_components=n).period
        np.testing.assert_allclose(period, n / (1 / 1.524 - 1 / 304.8), rtol=1e-12, atol=0)
    np.testing.assert_allclose(RandomProfile.fra(4, seed=0).period, 12547.4, rtol=1e-5, atol=0)


# --------------------------------------------------------------------------------------------
# measured profiles


def _write(tmp_path, text, name="track.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_measured_profile_from_csv(tmp_path):
    path = _write(
        tmp_path,
        "# measured on line 3\n"
        "distance [m],height [m]\n"
        "\n"
        "10.0, 0.0\n"
        "11.0, -0.002  # joint\n"
        "12.5, 0.001\n"
        "14.0, 0.0\n",
    )
    profile = MeasuredProfile.from_csv(path)
    np.testing.assert_array_equal(profile.distance, [10.0, 11.0, 12.5, 14.0])
    s = np.array([0.0, 9.99, 10.0, 10.5, 11.0, 11.75, 13.25, 14.0, 14.01, 100.0])
    expected = [0.0, 0.0, 0.0, -0.001, -0.002, -0.0005, 0.0005, 0.0, 0.0, 0.0]
    np.testing.assert_allclose(profile.profile(s), expected, rtol=0, atol=1e-15)
    eta = profile.wheel_inputs([0.0, 1.1], 10.0, WHEELS)
    np.testing.assert_allclose(eta[0], [0.0, -0.002], rtol=0, atol=1e-15)
    info = profile.describe()
    assert info["kind"] == "file" and info["source"] == str(path) and info["n_points"] == 4
    assert (info["distance_min"], info["distance_max"]) == (10.0, 14.0)
    json.dumps(info)
    with pytest.raises(ValueError, match="read-only"):
        profile.height[0] = 1.0


def test_measured_profile_whitespace_and_no_header(tmp_path):
    path = _write(tmp_path, "0 0\n1\t0.001\n2   0\n")
    np.testing.assert_allclose(MeasuredProfile.from_csv(str(path)).profile(0.5), 0.0005, rtol=1e-12)


def test_measured_profile_is_zero_outside_a_record_that_ends_off_zero():
    """Beyond either end of the record the profile is 0, not the end height held; inside it is
    the straight line between the points."""
    profile = MeasuredProfile([2.0, 3.0, 5.0], [0.004, -0.002, 0.003])
    np.testing.assert_array_equal(profile.profile([0.0, 1.999, 5.001, 50.0]), 0.0)
    np.testing.assert_allclose(
        profile.profile([2.0, 4.0, 5.0]), [0.004, 0.0005, 0.003], rtol=1e-12, atol=0
    )


def test_measured_profile_length_scale_is_four_of_its_smallest_spacings():
    """A non-uniform record's shortest length is 4 times its smallest sample spacing."""
    profile = MeasuredProfile([0.0, 1.0, 1.25, 3.0, 7.0], [0.0] * 5)
    assert profile.shortest_length() == 1.0


def test_csv_first_line_with_a_number_is_data_not_a_header(tmp_path):
    """Only a first line without numbers is a header: one with a number and a bad field is a
    data error on line 1."""
    path = _write(tmp_path, "0,abc\n1,0\n2,0\n", name="bad.csv")
    with pytest.raises(ParameterError, match=r"line 1: height must be a number \[m\]; got 'abc'"):
        MeasuredProfile.from_csv(path)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("d,h\n0,0\n1\n", r"line 3: expected 2 columns \(distance \[m\], height \[m\]\); got 1"),
        ("0,0,0\n", r"line 1: expected 2 columns"),
        ("0,0\n1,abc\n", r"line 2: height must be a number \[m\]; got 'abc'"),
        ("0,0\nx,0.1\n", r"line 2: distance must be a number \[m\]; got 'x'"),
        ("d,h\n0,0\nd,h\n", r"line 3: distance must be a number"),
        ("0,0\n1,nan\n", r"line 2: height must be finite \[m\]; got 'nan'"),
        ("0,0\ninf,0\n", r"line 2: distance must be finite \[m\]; got 'inf'"),
        (
            "0,0\n1,0\n# c\n1,0.1\n",
            r"line 4: distance must increase strictly \[m\]; got 1 after "
            r"1 \(line 2\)",
        ),
        ("0,0\n2,0\n1,0\n", r"line 3: distance must increase strictly"),
        ("d,h\n0,0\n", r"needs >= 2 data rows .*; got 1"),
        ("# nothing\n", r"needs >= 2 data rows .*; got 0"),
    ],
)
def test_measured_profile_bad_files(tmp_path, text, match):
    path = _write(tmp_path, text, name="bad.csv")
    with pytest.raises(ParameterError, match=r"profile file .*bad\.csv.*" + match):
        MeasuredProfile.from_csv(path)


def test_measured_profile_missing_file(tmp_path):
    with pytest.raises(ParameterError, match=r"profile file .*missing\.csv' does not exist"):
        MeasuredProfile.from_csv(tmp_path / "missing.csv")
    with pytest.raises(ParameterError, match=r"profile file .* is a directory, not a file"):
        MeasuredProfile.from_csv(tmp_path)


@pytest.mark.parametrize(
    ("distance", "height", "match"),
    [
        ([0.0, 1.0], [0.0], r"same length; got 2 and 1"),
        ([0.0], [0.0], r"needs >= 2 points; got 1"),
        ([0.0, 0.0], [0.0, 0.0], r"must increase strictly"),
        ([[0.0, 1.0]], [[0.0, 1.0]], r"`file.distance` must be 1-D"),
        ([0.0, math.inf], [0.0, 1.0], r"`file.distance` must be finite"),
        ([0.0, 1.0], [0.0, "a"], r"`file.height` must be an array of numbers"),
    ],
)
def test_measured_profile_validation(distance, height, match):
    with pytest.raises(ParameterError, match=match):
        MeasuredProfile(distance, height)


# --------------------------------------------------------------------------------------------
# harmonic profile


def test_harmonic_profile_value_and_zero_before_start():
    sine = HarmonicProfile(wavelength=2.0, amplitude=0.003, start=1.5, ramp_length=4.0)
    s = np.array([-3.0, 0.0, 1.0, 1.5, 1.5 + 4.0 + 0.5, 1.5 + 4.0 + 1.5, 20.0])
    x = s - 1.5
    expected = np.where(x >= 4.0, 0.003 * np.sin(np.pi * x), 0.0)
    np.testing.assert_allclose(sine.profile(s), expected, rtol=0, atol=1e-15)
    assert sine.profile(6.0) == pytest.approx(0.003, rel=1e-12)  # a crest past the ramp
    assert sine.profile(np.zeros((2, 3))).shape == (2, 3)
    steady = sine.profile(np.linspace(5.5, 25.5, 20001))
    assert np.max(np.abs(steady)) == pytest.approx(0.003, rel=1e-6)


def test_harmonic_profile_ramps_in_smoothly():
    """Inside the ramp the amplitude is ``(1 - cos(pi x / ramp_length)) / 2`` times the sine:
    zero value and zero slope at the start, the full sine at the end of the ramp."""
    sine = HarmonicProfile(1.0, 0.002, ramp_length=3.0)
    x = np.linspace(0.0, 3.0, 301)
    w = 0.5 * (1.0 - np.cos(np.pi * x / 3.0))
    np.testing.assert_allclose(sine.profile(x), 0.002 * w * np.sin(2 * np.pi * x), atol=1e-15)
    h = 1e-6
    assert abs(sine.profile(h) - sine.profile(-h)) / (2 * h) < 1e-9  # no kink at the start
    assert sine.profile(3.25) == pytest.approx(0.002, rel=1e-12)
    # the default ramp is two wavelengths, kept in the description
    assert HarmonicProfile(1.5, 0.002).ramp_length == 3.0
    assert HarmonicProfile(1.5, 0.002).describe() == {
        "kind": "sine",
        "wavelength": 1.5,
        "amplitude": 0.002,
        "start": 0.0,
        "ramp_length": 3.0,
    }
    # no ramp: the sine from the start, a kink there
    bare = HarmonicProfile(1.0, 0.002, ramp_length=0.0)
    assert bare.profile(0.25) == pytest.approx(0.002, rel=1e-12) and bare.profile(-0.1) == 0.0


def test_harmonic_profile_under_the_wheels_and_its_length_scale():
    sine = HarmonicProfile(2.0, 0.001)
    t = np.linspace(0.0, 8.0, 81)
    eta = sine.wheel_inputs(t, 5.0, WHEELS)
    np.testing.assert_allclose(eta[3], sine.profile(5.0 * t - 20.5), rtol=0, atol=1e-15)
    assert sine.shortest_length() == 2.0
    assert HarmonicProfile(2.0, 0.001, ramp_length=0.25).shortest_length() == 0.5
    assert HarmonicProfile(2.0, 0.001, ramp_length=0.0).shortest_length() == 2.0


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"wavelength": 0.0, "amplitude": 0.001}, r"`sine.wavelength` must be > 0 \[m\]; got 0"),
        ({"wavelength": 1.0, "amplitude": -1e-3}, r"`sine.amplitude` must be > 0 \[m\]"),
        ({"wavelength": 1.0, "amplitude": 1e-3, "start": -1.0}, r"`sine.start` must be >= 0"),
        (
            {"wavelength": 1.0, "amplitude": 1e-3, "ramp_length": -2.0},
            r"`sine.ramp_length` must be >= 0 \[m\]; got -2",
        ),
    ],
)
def test_harmonic_profile_validation(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        HarmonicProfile(**kwargs)


# --------------------------------------------------------------------------------------------
# command-line specs


@pytest.mark.parametrize(
    ("spec", "expected"),
    [
        ("dip:length=1,depth=0.005", CosineDip(1.0, 0.005, 1.0)),
        ("dip:length=2,depth=0.01,start=3", CosineDip(2.0, 0.01, 3.0)),
        ("dip", CosineDip()),
        (" DIP : depth = 0.002 ", CosineDip(depth=0.002)),
        ("bump:length=0.5,height=0.002", CosineBump(0.5, 0.002, 1.0)),
        ("joint:length=1,depth=0.0035,shape=triangular", DippedJoint(1.0, 0.0035, "triangular")),
        ("joint:depth=0.003", DippedJoint()),
        ("flat:length=0.05", WheelFlat(0.05, wheel_radius=0.46)),
        ("flat:length=0.06,wheel=2,shape=new,start=1", WheelFlat(0.06, 2, "new", 0.46, 1.0)),
        ("fra:class=4,seed=7", RandomProfile.fra(4, seed=7)),
        (
            "fra:class=5,seed=1,n_components=1024,ramp_length=2",
            RandomProfile.fra(5, seed=1, n_components=1024, ramp_length=2.0),
        ),
        ("sine:wavelength=2,amplitude=0.001", HarmonicProfile(2.0, 0.001)),
        (
            "sine:amplitude=0.002,wavelength=0.5,start=1,ramp_length=0",
            HarmonicProfile(0.5, 0.002, start=1.0, ramp_length=0.0),
        ),
        ("german:low,seed=2", RandomProfile.german("low", seed=2)),
        ("german:level=high,seed=3", RandomProfile.german("high", seed=3)),
        (
            "german:HIGH,seed=3,wavelength_max=100",
            RandomProfile.german("high", seed=3, wavelength_max=100.0),
        ),
    ],
)
def test_parse_spec(spec, expected):
    assert parse_spec(spec, wheel_radius=0.46) == expected


def test_parse_spec_round_trip_from_describe():
    for exc in [
        CosineDip(1.5, 0.004, 2.0),
        CosineBump(0.3, 0.001, 0.0),
        DippedJoint(0.8, 0.0035, "triangular", 4.0),
        HarmonicProfile(1.25, 0.002, 0.5, 3.0),
        WheelFlat(0.07, 4, "new", 0.42, 0.1),
    ]:
        info = {k: v for k, v in exc.describe().items() if k not in ("kind", "wheel_radius")}
        if exc.name == "flat":
            del info["depth"]  # derived
        spec = f"{exc.name}:" + ",".join(f"{k}={v}" for k, v in info.items())
        assert parse_spec(spec) == exc
    rand = RandomProfile.german("high")
    info = rand.describe()
    assert parse_spec(f"german:{info['level']},seed={info['seed']}") == rand


@pytest.mark.parametrize(
    ("spec", "written"),
    [
        ("dip", "dip:length=1,depth=0.005,start=1"),
        ("bump:height=0.002", "bump:length=1,height=0.002,start=1"),
        ("joint:shape=triangular", "joint:length=1,depth=0.003,start=1,shape=triangular"),
        ("flat:length=0.06,wheel=2", "flat:length=0.06,start=0.5,wheel=2,shape=rounded"),
        ("sine:wavelength=0.3,amplitude=1e-4", "sine:wavelength=0.3,amplitude=0.0001,start=0,"
         "ramp_length=0.6"),
        ("hump:height=0.15", "hump:radius=2000,height=0.15,start=20"),
        ("grade:change=0.01", "grade:radius=2000,change=0.01,start=20"),
        ("fra:class=4,seed=7", "fra:class=4,seed=7,wavelength_min=1.524,wavelength_max=304.8,"
         "n_components=8192,ramp_length=5"),
        ("german:high,seed=3", "german:level=high,seed=3,wavelength_min=1.524,"
         "wavelength_max=304.8,n_components=8192,ramp_length=5"),
    ],
)  # fmt: skip
def test_spec_of_writes_every_key_and_reads_back(spec, written):
    """The defaults a spec left out are written out, and the written spec is the same
    excitation again (a random profile's unseeded draw included)."""
    exc = parse_spec(spec, wheel_radius=0.46)
    assert spec_of(exc) == written
    assert parse_spec(written, wheel_radius=0.46) == exc
    unseeded = parse_spec("fra:class=5")
    assert parse_spec(spec_of(unseeded)) == unseeded
    third = spec_of(CosineDip(1.0, 0.01 / 3.0))  # every digit that reads back
    assert third.startswith("dip:length=1,depth=0.0033333333333333335,")


def test_spec_of_a_file_and_of_no_spec(tmp_path):
    path = _write(tmp_path, "0,0\n1,0.001\n")
    assert spec_of(parse_spec(f"file:{path}")) == f"file:{path}"
    with pytest.raises(ParameterError, match="no excitation spec describes"):
        spec_of(object())


def test_parse_spec_file(tmp_path):
    path = _write(tmp_path, "0,0\n1,0.001\n")
    profile = parse_spec(f"file:{path}")
    assert isinstance(profile, MeasuredProfile) and profile.source == str(path)
    with pytest.raises(ParameterError, match=r"profile file .*nothere\.csv' does not exist"):
        parse_spec(f"file:{tmp_path / 'nothere.csv'}")


@pytest.mark.parametrize(
    ("spec", "match"),
    [
        (
            "wave:length=1",
            r"unknown excitation kind `wave`.*valid kinds: bump, dip, file, flat, "
            r"fra, german, grade, hump, joint, sine",
        ),
        ("dip:width=1", r"unknown key `dip.width`; valid keys: depth, length, start"),
        ("bump:depth=0.001", r"unknown key `bump.depth`; valid keys: height, length, start"),
        ("flat:radius=0.4", r"unknown key `flat.radius`; valid keys: length, shape, start, wheel"),
        ("dip:depth=abc", r"`dip.depth` must be a number; got 'abc'"),
        ("dip:depth=-0.01", r"`dip.depth` must be > 0 \[m\]; got -0.01"),
        ("dip:depth=nan", r"`dip.depth` must be finite"),
        ("dip:depth=0.1,depth=0.2", r"key `dip.depth` given twice"),
        ("dip:length", r"`dip` spec items must be key=value; got 'length'"),
        ("dip:length=1,,depth=0.1", r"empty item in `dip` spec"),
        ("flat:wheel=1.5", r"`flat.wheel` must be an integer; got '1.5'"),
        ("flat:wheel=6", r"`flat.wheel` must be one of 1, 2, 3, 4; got 6"),
        ("flat:shape=square", r"`flat.shape` must be one of rounded, new"),
        ("flat:length=1", r"`flat.length` must be < 2 `flat.wheel_radius`"),
        ("joint:shape=round", r"`joint.shape` must be one of cosine, triangular"),
        ("sine:wavelength=2", r"`sine` spec needs `sine.amplitude`; got 'sine:wavelength=2'"),
        ("sine:amplitude=0.001", r"`sine` spec needs `sine.wavelength`"),
        ("sine", r"`sine` spec needs `sine.wavelength`"),
        ("sine:wavelength=2,amplitude=x", r"`sine.amplitude` must be a number; got 'x'"),
        ("sine:wavelength=-2,amplitude=0.001", r"`sine.wavelength` must be > 0 \[m\]; got -2"),
        (
            "sine:wavelength=2,amplitude=0.001,phase=1",
            r"unknown key `sine.phase`; valid keys: amplitude, ramp_length, start, wavelength",
        ),
        ("fra:seed=1", r"`fra` spec needs `fra.class`"),
        ("fra:class=9", r"`fra.class` must be one of 1, 2, 3, 4, 5, 6; got 9"),
        ("fra:class=four", r"`fra.class` must be an integer; got 'four'"),
        ("fra:4", r"`fra` spec items must be key=value; got '4'"),
        ("german:seed=1", r"`german` spec needs `german.level`"),
        ("german:medium", r"`german.level` must be one of low, high; got 'medium'"),
        ("german:low,high", r"`german` spec items must be key=value; got 'high'"),
        ("german:low,level=high", r"key `german.level` given twice"),
        ("german:low,class=2", r"unknown key `german.class`; valid keys: level, n_components, "),
        ("file:", r"`file` spec needs a path"),
    ],
)
def test_parse_spec_errors(spec, match):
    with pytest.raises(ParameterError, match=match):
        parse_spec(spec)


def test_parse_spec_not_a_string():
    with pytest.raises(ParameterError, match=r"excitation spec must be a string; got 3"):
        parse_spec(3)  # type: ignore[arg-type]
    assert set(EXCITATION_KINDS) == {
        "dip",
        "bump",
        "joint",
        "sine",
        "flat",
        "fra",
        "german",
        "file",
        "hump",
        "grade",
    }


def test_vertical_curves_hump_and_grade_geometry():
    """The hump rises by its height over sag, crest and sag of radius R (curvature +-1/R); the
    grade change reaches its gradient after the curve, ``change R`` long."""
    from rrvctl.excitation import GradeChange, VerticalHump, parse_spec

    hump = parse_spec("hump:radius=2000,height=0.2,start=20")
    assert isinstance(hump, VerticalHump) and hump.arc_length == pytest.approx(20.0, rel=1e-12)
    s = np.array([0.0, 20.0, 40.0, 60.0, 80.0, 100.0, 130.0])
    np.testing.assert_allclose(
        hump.profile(s), [0.0, 0.0, 0.1, 0.2, 0.1, 0.0, 0.0], rtol=1e-12, atol=1e-15
    )
    x = np.linspace(20.0, 100.0, 8001)
    curvature = np.diff(hump.profile(x), 2) / (x[1] - x[0]) ** 2
    assert np.max(np.abs(curvature)) == pytest.approx(1.0 / 2000.0, rel=1e-6)
    grade = parse_spec("grade:radius=2000,change=0.025")
    assert isinstance(grade, GradeChange) and grade.start == 20.0
    y = grade.profile(np.array([20.0, 70.0, 170.0]))
    np.testing.assert_allclose(y, [0.0, 0.025 * 50.0 / 2.0, 0.625 + 0.025 * 100.0], rtol=1e-12)
    inputs = hump.wheel_inputs(np.array([1.0]), 20.0, (9.0, 6.5, -6.5, -9.0))
    np.testing.assert_allclose(inputs[:, 0], hump.profile(20.0 + np.array([0, -2.5, -15.5, -18])))


def test_vertical_curve_length_scales_are_the_sag_and_the_curve():
    """The hump's shortest length is one sag, L = sqrt(h R) (20 m for 0.2 m at R = 2000 m); the
    grade change's is its curve, change R (50 m for 0.025 at 2000 m)."""
    hump = VerticalHump(radius=2000.0, height=0.2)
    assert hump.shortest_length() == pytest.approx(20.0, rel=1e-12)
    assert GradeChange(radius=2000.0, change=0.025).shortest_length() == pytest.approx(
        50.0, rel=1e-12
    )


def test_alignment_limits_are_inclusive():
    """A hump may rise 0.5 m and a grade change by 0.1 (100 per mille), the limits included."""
    assert VerticalHump(height=0.5).height == 0.5
    assert GradeChange(change=0.1).change == 0.1
    with pytest.raises(ParameterError, match=r"`hump.height` must be <= 0.5 \[m\]"):
        VerticalHump(height=0.5000001)
    with pytest.raises(ParameterError, match=r"`grade.change` must be <= 0.1 \[-\]"):
        GradeChange(change=0.1000001)
