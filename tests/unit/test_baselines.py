"""Complementary skyhook and LQG on the measurable signals (rrvctl.baselines)."""

from __future__ import annotations

import control as ct
import numpy as np
import pytest

from rrvctl.baselines import complementary_skyhook, lqg_suspension
from rrvctl.digital import sampled_margins, sampled_plant, sampled_stability
from rrvctl.model import build_model
from rrvctl.presets import load_preset
from rrvctl.sensors import SensorSet, absolute_velocity_estimator, complementary_velocity

DT = 1e-3


@pytest.fixture(scope="module")
def plant():
    return sampled_plant(build_model(load_preset(), track="rigid"), f_max=30.0)


def test_velocity_estimator_integrates_above_its_corner_and_blocks_dc():
    sensors = SensorSet(highpass_hz=0.2)
    est = absolute_velocity_estimator(sensors, l1=3.0, dt=DT)
    wc = 2 * np.pi * 0.2
    for f_hz in (0.2, 2.0, 10.0):
        z = np.exp(2j * np.pi * f_hz * DT)
        s = 2j * np.pi * f_hz
        g = est(z)
        # the ZOH of s/(s+wc)^2: the continuous filter behind a half-sample delay
        cont = s / (s + wc) ** 2 * np.exp(-s * DT / 2)
        assert g[0, 0] == pytest.approx(0.5 * cont, rel=2e-3)
        assert g[1, 0] == pytest.approx(0.5 / 3.0 * cont, rel=2e-3)
        assert g[1, 1] == pytest.approx(-0.5 / 3.0 * cont, rel=2e-3)
    # well above the corner it integrates: a -> a / (j omega)
    s = 2j * np.pi * 10.0
    assert abs(est(np.exp(s * DT))[0, 0] * s / 0.5 - 1) < 0.05
    assert abs(est(1.0)[0, 0]) < 1e-12  # a steady acceleration gives no velocity


def test_complementary_filter_sums_to_the_velocity():
    """v = H v_abs + (1 - H) v_rel: with a = s v and stroke = v / s (the body moving, the
    bogies still) the blend gives v at every frequency."""
    sensors = SensorSet(highpass_hz=0.3)
    comp = complementary_velocity(sensors, l1=3.0, dt=DT)
    for f_hz in (0.05, 0.3, 3.0):
        z = np.exp(2j * np.pi * f_hz * DT)
        s = (z - 1) / DT  # the backward difference is what the ZOH of s sees at low frequency
        g = comp(z)
        v = 0.5 * (g[0, 0] + g[0, 1]) * s + 0.5 * (g[0, 2] + g[0, 3]) / s
        assert abs(v - 0.5) < 0.03  # bounce of a unit front+rear body velocity, halved mix
    assert abs(comp(1.0)).max() < 1e-9  # no force for a steady acceleration or stroke


def test_complementary_filter_paths_are_the_zoh_of_the_blend_at_its_corner():
    """Each path against python-control's own ZOH of the blend written from its definition,
    ``H(s) = s^2 / (s + w_c)^2``: the acceleration path is ``H(s) / s`` (integrated), the stroke
    path ``(1 - H(s)) s`` (differentiated), with the bounce/pitch mix of the pair at ``+-l1``.
    At the corner ``|H(j w_c)| = 1/2``: a crossover off by 10 % moves the acceleration path
    there by ~10 %, far outside the 1e-6 the two discretisations agree to."""
    f_c, l1 = 0.3, 3.0
    comp = complementary_velocity(SensorSet(highpass_hz=f_c), l1=l1, dt=DT)
    s = ct.tf("s")
    w_c = 2 * np.pi * f_c
    h = s**2 / (s + w_c) ** 2
    assert abs(h(1j * w_c)) == pytest.approx(0.5, rel=1e-12)
    acc = ct.c2d(ct.minreal(h / s, verbose=False), DT, "zoh")
    rel = ct.c2d(ct.minreal((1 - h) * s, verbose=False), DT, "zoh")
    for f_hz in (0.03, f_c, 3.0, 30.0):
        z = np.exp(2j * np.pi * f_hz * DT)
        g = comp(z)
        a, r = complex(acc(z)), complex(rel(z))
        np.testing.assert_allclose(
            [g[0, 0], g[0, 1], g[1, 0], g[1, 1]],
            [0.5 * a, 0.5 * a, 0.5 / l1 * a, -0.5 / l1 * a],
            rtol=1e-6,
        )
        np.testing.assert_allclose(
            [g[0, 2], g[0, 3], g[1, 2], g[1, 3]],
            [0.5 * r, 0.5 * r, 0.5 / l1 * r, -0.5 / l1 * r],
            rtol=1e-6,
        )


def test_complementary_skyhook_is_stable_with_margins(plant):
    sky = complementary_skyhook(5e4, 2e5, l1=plant.l1, dt=DT)
    assert sampled_stability(plant, sky)["classification"] == "stable"
    for margins in sampled_margins(plant, sky).values():
        assert margins["gain_margin_db"] > 6 and margins["phase_margin_deg"] > 45
    exported = sky.as_dict()
    assert exported["inputs"] == [
        "sensor.acc_front",
        "sensor.acc_rear",
        "sensor.stroke_front",
        "sensor.stroke_rear",
    ]
    again = ct.ss(exported["A"], exported["B"], exported["C"], exported["D"], exported["dt"])
    np.testing.assert_allclose(again(np.exp(0.3j)), sky.system(np.exp(0.3j)), rtol=1e-12)


def test_lqg_is_stable_and_recovery_buys_margins(plant):
    bare = lqg_suspension(plant, recovery=0.0)
    lqg = lqg_suspension(plant)
    for design in (bare, lqg):
        assert sampled_stability(plant, design)["classification"] == "stable"
    assert sampled_margins(plant, bare)["u1"]["gain_margin_db"] < 3.0
    for margins in sampled_margins(plant, lqg).values():
        assert margins["gain_margin_db"] > 6 and margins["phase_margin_deg"] > 45
    assert lqg.system.nstates == plant.n_states
    assert lqg.measurements == (
        "sensor.acc_front",
        "sensor.acc_rear",
        "sensor.stroke_front",
        "sensor.stroke_rear",
    )
