"""Integrator against integrator, and time-step convergence.

Newmark (implicit) and Zhai (explicit) solve the same equations; the solve_ivp reference
(scipy's Radau, rtol 1e-8) checks both. On the 10-DOF rigid-track model all three run quickly;
on the elastic track the Radau reference needs minutes and is marked slow.
"""

import numpy as np
import pytest

from rrvctl.excitation import CosineDip, DippedJoint, HarmonicProfile
from rrvctl.simulate import choose_time_step, explicit_step_limit, simulate

DIP = CosineDip(length=0.5, depth=0.002, start=0.1)
NAMES = ("carbody.acc_z", "carbody.acc_pitch", "contact1.force", "wheelset1.acc_z")


def peaks(result):
    return np.array([result.peak[n] for n in NAMES])


def test_three_integrators_agree_on_the_rigid_track(rigid_model):
    common = {"speed": 7.5, "duration": 0.3}
    ref = simulate(
        rigid_model,
        DIP,
        integrator="solve_ivp",
        dt=1e-4,
        options={"rtol": 1e-8, "atol": 1e-12},
        **common,
    )
    newmark = simulate(rigid_model, DIP, integrator="newmark", dt=1e-5, **common)
    zhai = simulate(rigid_model, DIP, integrator="zhai", **common)
    # Peaks of the solve_ivp run are taken on its 1e-4 s output grid: 0.1 % on wheel forces.
    np.testing.assert_allclose(peaks(newmark), peaks(ref), rtol=2e-3)
    np.testing.assert_allclose(peaks(zhai), peaks(ref), rtol=2e-3)
    at_ref = np.interp(ref.time, newmark.time, newmark["carbody.acc_z"])
    np.testing.assert_allclose(at_ref, ref["carbody.acc_z"], atol=1e-3 * ref.peak["carbody.acc_z"])


def test_newmark_and_zhai_agree_on_the_elastic_track(model):
    common = {"speed": 7.5, "duration": 0.4}
    newmark = simulate(model, DIP, dt=1e-5, **common)
    zhai = simulate(model, DIP, integrator="zhai", **common)
    assert zhai.provenance["dt_s"] <= explicit_step_limit(model)
    assert zhai.provenance["dt_rule"] == "explicit stability limit"
    np.testing.assert_allclose(peaks(zhai), peaks(newmark), rtol=2e-3)


@pytest.mark.slow
def test_solve_ivp_reference_on_the_elastic_track(model):
    common = {"speed": 7.5, "duration": 0.15}
    ref = simulate(
        model, DIP, integrator="solve_ivp", dt=1e-4, options={"rtol": 1e-6, "atol": 1e-10}, **common
    )
    newmark = simulate(model, DIP, dt=1e-5, **common)
    np.testing.assert_allclose(peaks(newmark), peaks(ref), rtol=2e-3)


def test_time_step_convergence(model):
    """Second-order convergence of Newmark, measured on the common 2e-4 s grid against a
    1.25e-5 s run (halving dt divides the error by ~4); the automatic step (over this dip the
    smooth-profile one) is within 1 % of the converged peaks, the wheelset's acceleration
    included."""
    common = {"speed": 7.5, "duration": 0.4, "output_dt": 2e-4}
    names = ("carbody.acc_z", "contact1.force", "wheelset1.acc_z")
    finest = simulate(model, DIP, dt=1.25e-5, **common)

    def error(result):
        return max(np.max(np.abs(result[n] - finest[n])) / finest.peak[n] for n in names)

    errors = [error(simulate(model, DIP, dt=dt, **common)) for dt in (2e-4, 1e-4, 5e-5)]
    assert errors[0] / errors[1] > 3 and errors[1] / errors[2] > 3
    auto = simulate(model, DIP, speed=7.5, duration=0.4)
    assert auto.provenance["dt_s"] == choose_time_step(model, DIP, 7.5) <= 2.5e-4
    assert auto.provenance["dt_rule"] == "smooth profile"
    np.testing.assert_allclose(peaks(auto), peaks(finest), rtol=0.01)


# --------------------------------------------------------------------------------------------
# the automatic step: the smooth-profile rule and the contact-resonance rule

PEAKS = ("carbody.acc_z", "carbody.acc_pitch", *(f"contact{w}.force" for w in range(1, 5)))


def peak_change(result, reference):
    """Largest relative change of the car-body and contact-force peaks against ``reference``."""
    return max(abs(result.peak[n] - reference.peak[n]) / reference.peak[n] for n in PEAKS)


@pytest.mark.parametrize(
    ("frame", "excitation", "speed"),
    [
        ("fixed", CosineDip(length=2.0, depth=0.002, start=1.0), 33.3),
        ("fixed", HarmonicProfile(wavelength=1.0, amplitude=5e-4), 20.0),
        ("window", CosineDip(length=1.0, depth=0.005, start=1.0), 20.0),
    ],
    ids=["dip-fixed", "sine-fixed", "dip-window"],
)
def test_the_smooth_profile_step_keeps_the_peaks_within_half_a_percent(
    model, frame, excitation, speed
):
    """Over a profile of continuous slope the automatic step is four times the
    contact-resonance step (the resonance is not excited); no wheel leaves the rail here, and
    every car-body and contact-force peak is within 0.5 % of a run at a quarter of the
    contact-resonance step (measured: 0.008 %, 0.009 % and 0.063 %)."""
    common = {"speed": speed, "duration": 1.0, "frame": frame}
    auto = simulate(model, excitation, **common)
    fine = choose_time_step(model, excitation, speed, contact_resonance=True)
    assert auto.provenance["dt_rule"] == "smooth profile"
    assert auto.provenance["dt_s"] == pytest.approx(4 * fine, rel=1e-12)
    assert auto.contact_loss_s == [0.0] * 4
    reference = simulate(model, excitation, dt=fine / 4, **common)
    assert peak_change(auto, reference) < 5e-3


def test_a_corner_in_the_profile_needs_the_contact_resonance_step(model):
    """A triangular joint (three corners) strikes the wheel, which rings at the contact
    resonance: the automatic step resolves it (peaks within 0.5 % of a run at a quarter of
    it, measured 0.08 %), where the smooth-profile step would be off by more than 1 % (measured
    2.7 %), with no loss of contact."""
    joint = DippedJoint(length=1.0, depth=0.0015, shape="triangular")
    common = {"speed": 33.3, "duration": 0.6}
    auto = simulate(model, joint, **common)
    dt = auto.provenance["dt_s"]
    assert auto.provenance["dt_rule"] == "contact resonance"
    assert dt == choose_time_step(model, joint, 33.3, contact_resonance=True)
    assert auto.contact_loss_s == [0.0] * 4
    reference = simulate(model, joint, dt=dt / 4, **common)
    coarse = simulate(model, joint, dt=4 * dt, **common)
    assert peak_change(auto, reference) < 5e-3
    assert peak_change(coarse, reference) > 1e-2


def test_a_run_that_loses_contact_is_made_again_at_the_contact_resonance_step(model):
    """At the smooth-profile step a loss of contact stops the run; the run returned is the one
    at the contact-resonance step, the same as with that ``dt`` given (every signal)."""
    dip = CosineDip(length=1.0, depth=0.01, start=1.0)
    common = {"speed": 33.3, "duration": 0.5}
    auto = simulate(model, dip, **common)
    fine = choose_time_step(model, dip, 33.3, contact_resonance=True)
    assert auto.provenance["dt_rule"] == (
        "contact resonance, after a loss of contact at the smooth-profile step"
    )
    assert auto.provenance["dt_s"] == pytest.approx(fine, rel=1e-12)
    assert min(auto.contact_loss_s) > 0.01
    given = simulate(model, dip, dt=auto.provenance["dt_s"], **common)
    assert given.provenance["dt_rule"] == "given"
    for name, values in given.signals.items():
        assert np.array_equal(auto[name], values), name
    linear = simulate(model, dip, contact="linear", **common)  # no loss on the tangent law
    assert linear.provenance["dt_rule"] == "smooth profile"


def test_a_run_made_again_draws_the_noise_of_a_generator_seed_once(model, params):
    """A sensor-noise run seeded with a numpy Generator that is made again at the
    contact-resonance step is the run with that ``dt`` given and a fresh Generator of the same
    seed, and leaves the Generator where that run leaves it."""
    from rrvctl.baselines import complementary_skyhook
    from rrvctl.sensors import SensorSet

    sky = complementary_skyhook(4e4, 1.5e5, l1=params.vehicle.bogie_semi_spacing, dt=1e-3)
    common = {
        "speed": 33.3,
        "duration": 0.5,
        "controller": sky,
        "actuator": params.actuator,
        "sensors": SensorSet(acceleration_noise=0.05, stroke_noise=1e-4),
    }
    dip = CosineDip(length=1.0, depth=0.01, start=1.0)
    rng = np.random.default_rng(7)
    auto = simulate(model, dip, seed=rng, **common)
    assert auto.provenance["dt_rule"].startswith("contact resonance, after a loss of contact")
    fresh = np.random.default_rng(7)
    given = simulate(model, dip, seed=fresh, dt=auto.provenance["dt_s"], **common)
    for name, values in given.signals.items():
        assert np.array_equal(auto[name], values), name
    assert rng.bit_generator.state == fresh.bit_generator.state


def test_which_rule_sets_the_automatic_step(model, rigid_model):
    """The contact-resonance rule on the rigid track, without an excitation and over a profile
    with a corner or a step; the smooth-profile rule over one of continuous slope."""
    from rrvctl.excitation import (
        CosineBump,
        GradeChange,
        MeasuredProfile,
        RandomProfile,
        VerticalHump,
        WheelFlat,
    )
    from rrvctl.simulate import resolves_contact_resonance

    continuous = [
        DIP,
        CosineBump(),
        DippedJoint(shape="cosine"),
        HarmonicProfile(wavelength=2.0, amplitude=1e-3),
        VerticalHump(),
        GradeChange(),
        RandomProfile.fra(5, seed=0),
    ]
    cornered = [
        DippedJoint(shape="triangular"),
        HarmonicProfile(wavelength=2.0, amplitude=1e-3, ramp_length=0.0),
        RandomProfile.fra(5, seed=0, ramp_length=0.0),
        MeasuredProfile(np.array([0.0, 1.0, 2.0]), np.array([0.0, -1e-3, 0.0])),
        WheelFlat(length=0.05),
        None,
    ]
    for excitation in continuous:
        assert excitation.slope_is_continuous(), excitation
        assert not resolves_contact_resonance(model, excitation), excitation
        assert resolves_contact_resonance(rigid_model, excitation), excitation
        fine = choose_time_step(model, excitation, 20.0, contact_resonance=True)
        assert choose_time_step(model, excitation, 20.0) > fine
    for excitation in cornered:
        assert resolves_contact_resonance(model, excitation), excitation
        fine = choose_time_step(model, excitation, 20.0, contact_resonance=True)
        assert choose_time_step(model, excitation, 20.0) == fine


@pytest.fixture(scope="module")
def staircase(model):
    """The paper's ideal actuator on a dip (a step of force at each 1 ms sample, the GA's corner
    gains): the run's arguments and a reference at a quarter of the contact-resonance step."""
    from rrvctl.controllers import PIDGains, PIDSuspension

    dip = CosineDip(length=1.0, depth=0.005, start=1.0)
    ideal = PIDSuspension.from_gains(
        PIDGains(1e8, 1.5e4, 1e6), PIDGains(1e8, 8.9e5, 1e6), sample_time=1e-3
    )
    common = {"speed": 7.5, "duration": 3.0, "actuator": "ideal", "controller": ideal}
    fine = 1e-3 / np.ceil(1e-3 / choose_time_step(model, dip, 7.5, contact_resonance=True))
    return dip, common, simulate(model, dip, dt=fine / 4, **common)


def test_the_ideal_force_staircase_takes_the_smooth_profile_step(model, staircase):
    """The Newmark kernel starts each step of the ideal force from the acceleration just after
    it, so the staircase converges at second order and the automatic (smooth-profile) step
    holds: the peaks within 0.011 % of the reference, four times closer at half the step.
    Averaging the two sides of each step of force (a plain trapezoidal step) is first order:
    1.7 % off at this step, 0.8 % at half of it; a jump 10 % too large, 0.18 % and 0.08 %."""
    dip, common, reference = staircase
    auto = simulate(model, dip, **common)
    assert auto.provenance["dt_rule"] == "smooth profile"
    assert auto.provenance["dt_s"] == pytest.approx(2e-4, rel=1e-12)  # 5 steps a sample
    half = simulate(model, dip, dt=1e-4, **common)
    assert peak_change(auto, reference) < 5e-4  # measured 1.1e-4
    assert peak_change(auto, reference) > 3.0 * peak_change(half, reference)  # measured 4.1


def test_zhai_restarts_the_ideal_force_staircase_too(model, staircase):
    """Zhai's explicit method, on its automatic step (9.7 us, the stability limit), shifts its
    current and previous accelerations alike at each step of force: within 1.3e-6 of the
    Newmark reference; without the shift, 9.9e-4 (first order)."""
    dip, common, reference = staircase
    zhai = simulate(model, dip, integrator="zhai", **common)
    assert zhai.provenance["dt_rule"] == "explicit stability limit"
    assert peak_change(zhai, reference) < 5e-5
