"""Stability classification: stable, marginal (on the boundary to a tolerance), unstable."""

import json

import control as ct
import numpy as np
import pytest

from rrvctl import build_model, load_preset
from rrvctl.exceptions import ParameterError
from rrvctl.modal import modal_analysis
from rrvctl.stability import DEFAULT_RTOL, classify_stability, pole_classes


def _pair(re, im):
    return [complex(re, im), complex(re, -im)]


def test_stable_marginal_unstable_continuous():
    assert classify_stability(_pair(-1.0, 10.0)).kind == "stable"
    # round-off on the imaginary axis, either sign: marginal, never unstable
    for re in (-1e-16, 1.4e-10, 0.0):
        s = classify_stability([*_pair(-1.0, 10.0), *_pair(re, 6e3)])
        assert s.kind == "marginal"
        assert len(s.marginal) == 1
        assert s.marginal[0].freq_hz == pytest.approx(6e3 / (2 * np.pi), rel=1e-12)
        assert s.figure == pytest.approx(max(re, -1.0))
        assert s.damped_figure == -1.0
    # a damping ratio of 1e-6 is damping; -1e-6 is instability
    assert classify_stability(_pair(-6e-3, 6e3)).kind == "stable"
    s = classify_stability(_pair(6e-3, 6e3))
    assert s.kind == "unstable" and s.unstable[0].damping_ratio == pytest.approx(-1e-6)


def test_tolerance_is_relative_to_the_pole():
    # 2e-8 damping at 6e3 rad/s is beyond rtol = 1e-8; 0.5e-8 is within
    assert classify_stability(_pair(2e-8 * 6e3, 6e3)).kind == "unstable"
    assert classify_stability(_pair(0.5e-8 * 6e3, 6e3)).kind == "marginal"
    assert classify_stability(_pair(2e-8 * 6e3, 6e3), rtol=1e-7).kind == "marginal"
    assert classify_stability([0.0, -1.0]).rtol == DEFAULT_RTOL


def test_pole_at_origin_uses_the_absolute_tolerance():
    # an integrator computed as +1e-13 in a system of spectral radius 1e3: marginal
    s = classify_stability([1e-13, -1.0, -1e3])
    assert s.kind == "marginal" and s.marginal[0].freq_hz < 1e-12
    assert s.atol == pytest.approx(1e-10 * 1e3)
    assert classify_stability([1e-3, -1.0, -1e3]).kind == "unstable"
    assert classify_stability([1e-3, -1.0], atol=1e-2).kind == "marginal"


def test_discrete():
    z = np.exp(np.array(_pair(-1.0, 10.0)) * 1e-3)
    assert classify_stability(z, dt=1e-3).kind == "stable"
    s = classify_stability([*z, *np.exp(np.array(_pair(0.0, 600.0)) * 1e-3), 0.0], dt=1e-3)
    assert s.kind == "marginal" and s.figure_name == "spectral_radius"
    assert s.figure == pytest.approx(1.0, abs=1e-15)
    assert s.marginal[0].freq_hz == pytest.approx(600.0 / (2 * np.pi), rel=1e-9)
    assert classify_stability([1.001, 0.5], dt=1e-3).kind == "unstable"
    # a discrete StateSpace brings its own dt
    sys = ct.ss([[1.001]], [[1.0]], [[1.0]], [[0.0]], 1e-3)
    s = classify_stability(sys)
    assert s.kind == "unstable" and s.dt == 1e-3


def test_pole_exactly_on_the_boundary_is_marginal_with_zero_tolerance():
    """With ``rtol = atol = 0`` only an exact boundary pole is marginal: ``s = +-3j``, and
    ``z = +-j`` (``|z| = 1`` exactly)."""
    s = classify_stability([*_pair(0.0, 3.0), -1.0], rtol=0.0, atol=0.0)
    assert s.kind == "marginal" and s.rtol == 0.0 and s.atol == 0.0
    assert classify_stability([1e-300 + 3j, 1e-300 - 3j], rtol=0.0, atol=0.0).kind == "unstable"
    assert classify_stability([1j, -1j, 0.5], dt=1e-3, rtol=0.0, atol=0.0).kind == "marginal"


def test_one_unstable_pole_makes_a_system_with_marginal_modes_unstable():
    for poles, dt in (
        ([*_pair(1e-15, 6e3), *_pair(6e-3, 10.0), -1.0], None),
        ([1j, -1j, 1.01, 0.5], 1e-3),
    ):
        s = classify_stability(poles, dt=dt)
        assert s.kind == "unstable" and len(s.marginal) == 1 and len(s.unstable) == 1


def test_damped_figure_is_the_slowest_decay_of_the_damped_modes():
    """Damped pairs at Re s = -1 and -5 and an undamped one: the damped figure is -1 [1/s]
    (continuous) and ``exp(-1 dt)`` (discrete), not the undamped mode's 0 or 1."""
    poles = np.array([*_pair(-5.0, 3.0), *_pair(-1.0, 10.0), *_pair(0.0, 600.0)])
    s = classify_stability(poles)
    assert s.kind == "marginal" and s.damped_figure == pytest.approx(-1.0, rel=1e-12)
    dt = 1e-3
    s = classify_stability(np.exp(poles * dt), dt=dt)
    assert s.kind == "marginal" and s.figure == pytest.approx(1.0, abs=1e-15)
    assert s.damped_figure == pytest.approx(np.exp(-dt), rel=1e-12)
    d = s.as_dict()
    assert d["domain"] == "discrete" and d["dt"] == dt and d["figure_name"] == "spectral_radius"
    assert s.summary().startswith("marginal (spectral radius = 1;")


def test_discrete_tolerances_are_the_given_ones():
    """``||z| - 1| <= rtol + atol``: 5e-4 outside is unstable by default, marginal with
    ``rtol = 1e-3`` or ``atol = 1e-3``."""
    poles = [1.0005, 0.5]
    assert classify_stability(poles, dt=1e-3).kind == "unstable"
    assert classify_stability(poles, dt=1e-3, rtol=1e-3).kind == "marginal"
    s = classify_stability(poles, dt=1e-3, atol=1e-3)
    assert s.kind == "marginal" and s.atol == 1e-3
    assert list(pole_classes(poles, dt=1e-3, rtol=1e-3)) == ["marginal", "stable"]


def test_continuous_state_space_is_classified_as_continuous():
    """A continuous StateSpace has ``dt = 0``: its poles are ``s``, not ``z``."""
    s = classify_stability(ct.ss([[0.0, 1.0], [-100.0, -2.0]], [[0.0], [1.0]], [[1.0, 0.0]], 0.0))
    assert s.kind == "stable" and s.dt is None and s.figure == pytest.approx(-1.0, rel=1e-12)


def test_discrete_state_space_of_unspecified_sample_time_is_refused():
    sys = ct.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], True)
    with pytest.raises(ParameterError, match="dt=True"):
        classify_stability(sys)
    assert classify_stability(sys, dt=1e-3).kind == "stable"


def test_marginal_modes_are_listed_by_frequency():
    s = classify_stability([*_pair(0.0, 6e3), *_pair(0.0, 10.0), *_pair(0.0, 600.0), -1.0])
    freqs = [p.freq_hz for p in s.marginal]
    assert freqs == pytest.approx(np.array([10.0, 600.0, 6e3]) / (2 * np.pi), rel=1e-12)


def test_state_matrix_and_labels():
    a = np.array([[0.0, 1.0], [-100.0, 0.0]])  # undamped oscillator, 10 rad/s
    s = classify_stability(a, labels=["x", "x"])
    assert s.kind == "marginal" and s.marginal[0].label == "x"
    d = json.loads(json.dumps(s.as_dict()))
    assert d["kind"] == "marginal" and d["marginal_modes"][0]["label"] == "x"
    assert d["figure_name"] == "max_real_part" and d["domain"] == "continuous"
    assert "marginal" in s.summary() and "x at" in s.summary()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"rtol": -1.0}, "`rtol` must be"),
        ({"atol": float("nan")}, "`atol` must be"),
        ({"dt": 0.0}, "`dt` must be > 0"),
        ({"labels": ["a"]}, "`labels` must have one entry per pole"),
    ],
)
def test_bad_arguments(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        classify_stability([-1.0, -2.0], **kwargs)


def test_bad_system():
    with pytest.raises(ParameterError, match="poles_or_system"):
        classify_stability(np.zeros((2, 3)))
    with pytest.raises(ParameterError, match="finite"):
        classify_stability([np.nan])


def test_passive_elastic_track_is_marginal_by_its_rail_modes():
    """Without rail damping, the pinned-pinned rail modes are on the imaginary axis: the
    passive coupled model is marginal (their computed damping is round-off of either sign)
    and every marginal mode is a rail mode."""
    model = build_model(load_preset("talebitooti2017_road_rail"))
    s = modal_analysis(model).stability()
    assert s.kind == "marginal"
    assert s.marginal and {p.label for p in s.marginal} == {"track.rail"}
    assert s.damped_figure < -1.0  # the vehicle's modes decay


def test_rigid_track_is_stable():
    model = build_model(load_preset("talebitooti2017_road_rail"), track="rigid")
    s = modal_analysis(model).stability()
    assert s.kind == "stable" and not s.marginal


def test_pole_classes_follow_the_classification():
    poles = [-1.0 + 10j, 1e-15 + 6e3j, 6e-3 + 6e3j, 1e-13]
    assert list(pole_classes(poles)) == ["stable", "marginal", "unstable", "marginal"]
    assert list(pole_classes([0.5, 1.0 + 1e-12, 1.01], dt=1e-3)) == [
        "stable",
        "marginal",
        "unstable",
    ]


def test_unstable_radius_is_the_classifiers_rule():
    from rrvctl.stability import UNSTABLE_RADIUS

    for radius, kind in (
        (UNSTABLE_RADIUS * (1 + 1e-12), "unstable"),
        (UNSTABLE_RADIUS - 1e-12, "marginal"),
    ):
        pole = radius * np.exp(0.3j)
        assert classify_stability([pole, np.conj(pole), 0.5], dt=1e-3).kind == kind


@pytest.mark.parametrize(
    ("radius", "text"),
    [
        (0.99999985, "1 - 1.5e-07"),
        (1.00915, "1.009150"),
        (1.00025, "1 + 0.00025"),
        (0.912345, "0.912345"),
        (0.9985, "0.998500"),
        (1.0, "1 (on the unit circle)"),
    ],
)
def test_a_spectral_radius_near_one_is_printed_as_its_distance_from_one(radius, text):
    """Six decimals would print 0.99999985 as 1.000000, a stable loop read as marginal."""
    from rrvctl.stability import format_spectral_radius

    assert format_spectral_radius(radius) == text
