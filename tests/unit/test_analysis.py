"""Closed-loop frequency responses, loop margins and step analysis of the active suspension."""

import control as ct
import numpy as np
import pytest

from rrvctl.analysis import closed_loop_frequency_response, loop_margins, step_analysis
from rrvctl.controllers import PIDSuspension, Skyhook, closed_loop
from rrvctl.linear import linearize

MILD = PIDSuspension.from_gains((1e6, 1e5, 3e4), (1e6, 1e5, 3e4))


@pytest.mark.parametrize("controller", [MILD, Skyhook(3e4, 1e5)])
def test_closed_loop_response_equals_the_interconnected_statespace(model, controller):
    omega = 2 * np.pi * np.array([0.3, 1.0, 3.0, 8.0, 20.0])
    fast = closed_loop_frequency_response(model, controller, omega, outputs=["carbody.acc_z"])
    plant = linearize(
        model,
        outputs=[
            "carbody.z",
            "carbody.pitch",
            "carbody.vel_z",
            "carbody.vel_pitch",
            "carbody.acc_z",
        ],
    )
    loop = closed_loop(plant, controller)
    ref = np.asarray(ct.frequency_response(loop, omega).complex)
    row = list(loop.output_labels).index("carbody_acc_z")
    np.testing.assert_allclose(
        fast[:, 0, :], ref[row][:4].T, rtol=1e-7, atol=1e-9 * np.abs(ref[row]).max()
    )


def test_passive_is_the_plant_and_profile_input_applies_the_delays(model):
    omega = 2 * np.pi * np.array([0.5, 2.0])
    per_wheel = closed_loop_frequency_response(model, None, omega)
    profile = closed_loop_frequency_response(model, None, omega, speed=7.5)
    tau = np.array([0.0, 1.8, 6.0, 7.8]) / 7.5
    expected = (per_wheel[:, 0, :] * np.exp(-1j * omega[:, None] * tau)).sum(axis=1)
    np.testing.assert_allclose(profile[:, 0], expected, rtol=1e-12)


def test_active_pid_lowers_the_low_frequency_response(model):
    omega = 2 * np.pi * np.geomspace(0.3, 1.5, 30)  # below the loop crossover (~2.4 Hz)
    passive = np.abs(closed_loop_frequency_response(model, None, omega, speed=7.5))
    active = np.abs(closed_loop_frequency_response(model, MILD, omega, speed=7.5))
    assert np.max(active) < 0.5 * np.max(passive)


def _hand(params):
    from ..validation import test_analytic_references as ref

    return ref, ref.Hand.of(params)


def test_loop_margins_of_a_mild_pid_on_the_elastic_track(model, params):
    """Far below the track's modes the elastic track barely moves the loop: the margins are
    the hand-computed rigid-track ones (tests/validation/test_analytic_references.py) within
    0.2 % in crossover and 0.3 deg in phase (0.09 % and 0.12 deg found); a 10 % error in a
    gain or the secondary suspension moves them by several times that."""
    ref, hand = _hand(params)
    margins = loop_margins(model, MILD)
    gains = {"u1": (1e6, 1e5, 3e4), "u2": (1e6, 1e5, 3e4)}
    for channel in ("u1", "u2"):
        f_c, pm = ref._hand_margins(hand, channel, gains, MILD.bounce.derivative_time_constant)
        assert margins[channel]["crossover_hz"] == pytest.approx(f_c, rel=2e-3)
        assert margins[channel]["phase_margin_deg"] == pytest.approx(pm, abs=0.3)


def test_step_analysis_passive_and_active(model, params):
    ref, hand = _hand(params)
    passive = step_analysis(model)
    assert passive.info["final_value"] == pytest.approx(1.0, abs=1e-3)
    # the hand-built rigid-track bounce chain gives 63.27 %; the elastic track adds 0.1 point
    assert passive.info["overshoot_pct"] == pytest.approx(ref._hand_overshoot(hand), abs=0.3)
    active = step_analysis(model, MILD)
    # the integral action on the absolute height pulls the car body back from the lift
    assert abs(active.info["final_value"]) < 0.2
    assert np.isnan(active.info["overshoot_pct"])
    sky = step_analysis(model, Skyhook(3e4, 1e5))
    assert sky.info["overshoot_pct"] < passive.info["overshoot_pct"]
