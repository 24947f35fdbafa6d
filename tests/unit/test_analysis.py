"""Closed-loop frequency responses, loop margins and step analysis of the active suspension."""

import control as ct
import numpy as np
import pytest

from rrvctl.analysis import (
    closed_loop_frequency_response,
    continuous_loop_margins,
    loop_margins,
    sampled_loop_analysis,
    step_analysis,
)
from rrvctl.controllers import PIDGains, PIDSuspension, Skyhook, closed_loop
from rrvctl.digital import discrete_controller, sampled_plant
from rrvctl.exceptions import ParameterError
from rrvctl.linear import linearize

MILD = PIDSuspension.from_gains((1e6, 1e5, 3e4), (1e6, 1e5, 3e4))
DT = 1e-3


@pytest.mark.parametrize("controller", [MILD, Skyhook(3e4, 1e5), "lqr"])
def test_ideal_closed_loop_response_equals_the_interconnected_statespace(
    model, rigid_model, controller
):
    """The paper's continuous ideal-actuator loop (``ideal=True``); the LQR measures stroke
    rates, which the fast path makes as ``j omega`` times the strokes."""
    from rrvctl.controllers import LQR_MEASUREMENTS, lqr_suspension

    if controller == "lqr":
        controller = lqr_suspension(linearize(rigid_model))
    omega = 2 * np.pi * np.array([0.3, 1.0, 3.0, 8.0, 20.0])
    fast = closed_loop_frequency_response(
        model, controller, omega, outputs=["carbody.acc_z"], ideal=True
    )
    measured = [m for m in LQR_MEASUREMENTS if not m.endswith("_rate")]  # rates: closed_loop
    plant = linearize(model, outputs=[*measured, "carbody.acc_z"])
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
    margins = continuous_loop_margins(model, MILD)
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


# --------------------------------------------------------------------------------------------
# the sampled loop that runs (the default of every active curve)


def _brute_force(plant, controller, omega, outputs):
    """``P_ye + P_yu feedback(K, P_mu, +1) P_me`` of the discrete python-control systems,
    evaluated by python-control: an interconnection independent of ``closed_loop_matrices``."""
    sys = plant.system
    k = discrete_controller(controller, plant.dt)
    meas = [list(sys.output_labels).index(m) for m in k.input_labels]
    out = [list(sys.output_labels).index(o.replace(".", "_")) for o in outputs]
    eta, com = list(range(4)), [8, 9]
    p_ye, p_yu = sys[out, eta], sys[out, com]
    p_me, p_mu = sys[meas, eta], sys[meas, com]
    loop = ct.parallel(p_ye, ct.series(p_me, ct.feedback(k, p_mu, sign=1), p_yu))
    resp = np.asarray(ct.frequency_response(loop, omega).complex)
    return np.transpose(resp.reshape(len(out), 4, len(omega)), (2, 0, 1))


@pytest.mark.parametrize(
    "controller",
    [
        PIDSuspension.from_gains((1e6, 1e5, 3e4), (1e6, 1e5, 3e4), sample_time=DT),
        Skyhook(3e4, 1e5),
    ],
)
def test_sampled_response_is_python_controls_feedback_of_the_discrete_systems(model, controller):
    """Default path (preset servo, one sample of delay, ZOH, discrete controller) against
    ``ct.feedback`` of the same discrete plant and controller, within 1e-6."""
    omega = 2 * np.pi * np.array([0.2, 0.7, 1.1, 3.0, 8.5, 40.0])
    outputs = ["carbody.acc_z", "secondary1.stroke", "actuator.front"]
    ours = closed_loop_frequency_response(model, controller, omega, outputs=outputs)
    plant = sampled_plant(model, outputs=controller.measurements)
    ref = _brute_force(plant, controller, omega, outputs)
    for i in range(len(outputs)):
        atol = 1e-9 * np.abs(ref[:, i]).max()
        np.testing.assert_allclose(ours[:, i], ref[:, i], rtol=1e-6, atol=atol)


def test_sampled_passive_limit_is_the_continuous_plant_behind_the_hold(rigid_model):
    """With zero gains the sampled loop is the plant sampled behind the zero-order hold: far
    below the sampling frequency, the continuous passive response delayed by half a sample.
    Full order (no modal truncation): within 2e-5 up to 2 Hz (the hold's next term, its droop
    ``(omega dt)^2 / 24``, is 7e-6 at 2 Hz); without the half-sample delay it is off by
    ``omega dt / 2`` (3e-4 at 0.1 Hz)."""
    zero = PIDSuspension.from_gains((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), sample_time=DT)
    omega = 2 * np.pi * np.geomspace(0.1, 2.0, 12)
    outputs = ["carbody.acc_z", "carbody.z", "secondary1.stroke"]
    sampled = closed_loop_frequency_response(rigid_model, zero, omega, outputs=outputs, f_max=None)
    passive = closed_loop_frequency_response(rigid_model, None, omega, outputs=outputs)
    hold = np.exp(-0.5j * omega * DT)[:, None, None]
    np.testing.assert_allclose(sampled, passive * hold, rtol=2e-5)
    # the same passive curve with or without ``ideal``
    np.testing.assert_array_equal(
        passive,
        closed_loop_frequency_response(rigid_model, None, omega, outputs=outputs, ideal=True),
    )


def test_sampled_and_ideal_curves_differ_where_the_actuator_acts(model):
    """The default curve is not the ideal one: the preset's 10 Hz servo and delay change the
    active response near the loop crossover by more than 5 %; far below it they agree."""
    omega = 2 * np.pi * np.array([0.05, 3.0, 6.0])
    sampled = closed_loop_frequency_response(model, MILD, omega)[:, 0, 0]
    ideal = closed_loop_frequency_response(model, MILD, omega, ideal=True)[:, 0, 0]
    ratio = np.abs(sampled / ideal)
    assert abs(ratio[0] - 1.0) < 0.02
    assert np.max(np.abs(ratio[1:] - 1.0)) > 0.05


def test_corner_gains_behind_a_20ms_lag_are_unstable_in_every_view(model):
    """The ideal-actuator optimum (bounce gains at the paper's bounds) with a 20 ms first-order
    lag on the controller: the sampled analysis reports it unstable, the margins say why; the
    ideal loop of the same gains is stable."""
    corner = PIDGains(8.2e7, 1e6, 9.2e5)
    lagged = PIDSuspension.from_gains(
        corner, PIDGains(0, 0, 0), sample_time=DT, actuator_time_constant=0.02
    )
    report = sampled_loop_analysis(model, lagged)
    assert report["stability"] == "unstable"
    assert 1.0010 < report["sampled_spectral_radius"] < 1.0020
    assert report["actuator"]["order"] == 1 and report["actuator"]["computation_delay_samples"] == 0
    ideal = PIDSuspension.from_gains(corner, PIDGains(0, 0, 0), sample_time=DT)
    from rrvctl.actuator import IDEAL_ACTUATOR

    assert sampled_loop_analysis(model, ideal, actuator=IDEAL_ACTUATOR)["stability"] == "stable"
    # the preset's servo and delay: unstable too
    assert sampled_loop_analysis(model, ideal)["stability"] == "unstable"


def test_loop_margins_are_the_sampled_ones(model):
    sky = Skyhook(3e4, 1e5)
    margins = loop_margins(model, sky)
    assert margins == sampled_loop_analysis(model, sky)["margins"]
    assert set(margins["u1"]) >= {"gain_margin_db", "phase_margin_deg", "delay_margin_s"}
    assert np.isfinite(margins["u1"]["gain_margin_db"])  # the delay bounds the gain


def test_sampled_response_bad_input(model):
    with pytest.raises(ParameterError, match="Nyquist"):
        closed_loop_frequency_response(model, MILD, [2 * np.pi * 600.0])
    with pytest.raises(ParameterError, match="ideal"):
        closed_loop_frequency_response(
            model, MILD, [1.0], ideal=True, actuator=model.params.actuator
        )
    with pytest.raises(ParameterError, match="`ideal`"):
        closed_loop_frequency_response(model, MILD, [1.0], ideal="yes")
    with pytest.raises(ParameterError, match="wheelset9"):
        closed_loop_frequency_response(model, MILD, [1.0], outputs=["wheelset9.z"])
