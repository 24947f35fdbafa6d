"""The simulator runs the sampled loop of the analysis: servo, delay, saturation, bump stops.

The analysis (:mod:`rrvctl.digital`) samples plant and actuator exactly; the simulator integrates
the servo states exactly over each step with the command held. Their closed loops must agree:
a growing simulated response grows at the rate of the dominant sampled-loop pole.
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial

import numpy as np
import pytest

from rrvctl.controllers import PIDGains, PIDSuspension
from rrvctl.digital import sampled_plant, sampled_stability
from rrvctl.exceptions import SimulationError
from rrvctl.excitation import surface_irregularity
from rrvctl.model import build_model
from rrvctl.parameters import ActuatorParameters
from rrvctl.presets import load_preset
from rrvctl.simulate import simulate
from rrvctl.tuning.problem import lag_actuator

DT = 1e-3


@pytest.fixture(scope="module")
def rigid():
    return build_model(load_preset(), track="rigid")


@pytest.fixture(scope="module")
def tuned_pid():
    """The paper formulation's tuned bounce gains (ideal actuator), pitch passive."""
    return PIDSuspension.from_gains(PIDGains(8.2e7, 1e6, 9.2e5), PIDGains(0, 0, 0), sample_time=DT)


def _run(model, duration, **kwargs):
    """The simulator on the paper's surface irregularity at 7.5 m/s, 0.1 ms steps."""
    return simulate(model, surface_irregularity(), speed=7.5, duration=duration, dt=1e-4, **kwargs)


def _lag_20ms():
    # no saturation, no bump stop: the linear loop as the analysis sees it
    return replace(lag_actuator(0.02, DT), force_limit=1e12, bump_stop_stiffness=0.0)


def test_simulated_growth_matches_the_dominant_sampled_pole(rigid, tuned_pid):
    act = _lag_20ms()
    verdict = sampled_stability(sampled_plant(rigid, actuator=act), tuned_pid)
    assert verdict["classification"] == "unstable"
    res = _run(rigid, 5.0, contact="linear", controller=tuned_pid, actuator=act)
    z, t = res.signals["carbody.z"], res.time
    peaks = [np.abs(z[(t >= a) & (t < a + 1.0)]).max() for a in (2.0, 3.0, 4.0)]
    growth = np.log(peaks[2] / peaks[0]) / 2.0
    assert growth == pytest.approx(verdict["growth_rate"], rel=0.05)


def test_tuned_ideal_gains_with_a_20ms_lag_diverge_in_the_simulator(rigid, tuned_pid):
    """The regression of the non-conservative lag update: the loop the GA accepted grows
    without bound, and the simulator says where and when."""
    with pytest.raises(SimulationError, match=r"diverged at t = \d.*s: \S+ left the"):
        _run(rigid, 12.0, contact="linear", controller=tuned_pid, actuator=_lag_20ms())
    # the same gains with the ideal force are stable and the run completes
    res = _run(rigid, 2.0, contact="linear", controller=tuned_pid)
    assert res.success


def test_computation_delay_applies_the_command_one_sample_later(rigid):
    pid = PIDSuspension.from_gains(PIDGains(1e5, 0, 0), PIDGains(1e5, 0, 0), sample_time=DT)
    act = ActuatorParameters(order=0, computation_delay_samples=1, bump_stop_stiffness=0.0)
    res = _run(rigid, 0.5, controller=pid, actuator=act, output_dt=1e-4)
    cmd, force = res.signals["actuator.front_command"], res.signals["actuator.front"]
    assert np.max(np.abs(cmd)) > 1.0
    # the force at step k is the command of the previous controller sample (10 steps)
    np.testing.assert_allclose(force[11:], cmd[1:-10], rtol=0, atol=1e-9 * np.max(np.abs(cmd)))


def test_servo_force_is_the_exact_first_order_response(rigid):
    pid = PIDSuspension.from_gains(PIDGains(1e5, 0, 0), PIDGains(0, 0, 0), sample_time=DT)
    tau = 0.01
    act = replace(lag_actuator(tau, DT), bump_stop_stiffness=0.0)
    res = _run(rigid, 0.4, controller=pid, actuator=act, output_dt=1e-4)
    cmd, force = res.signals["actuator.front_command"], res.signals["actuator.front"]
    # integrate the first-order lag exactly over each 0.1 ms step with the command held
    expected = np.zeros_like(force)
    e = np.exp(-1e-4 / tau)
    for k in range(1, force.size):
        held = cmd[10 * ((k - 1) // 10) + 1]  # recorded after the step of its sample
        expected[k] = e * expected[k - 1] + (1 - e) * held
    np.testing.assert_allclose(force[1:], expected[1:], atol=1e-6 * np.max(np.abs(cmd)))


class _Lift:
    """The front bogie's wheels lifted by ``height`` over ``rise`` seconds, a smooth
    (half-cosine) ramp (a test input)."""

    def __init__(self, height: float, rise: float):
        self.height, self.rise = height, rise

    def wheel_inputs(self, timepts, speed, wheel_positions):
        phase = np.clip(np.asarray(timepts) / self.rise, 0.0, 1.0)
        ramp = self.height * 0.5 * (1.0 - np.cos(np.pi * phase))
        return np.vstack([ramp, ramp, 0 * ramp, 0 * ramp])

    def shortest_length(self):
        return 1.0

    def describe(self):
        return {"kind": "lift", "height_m": self.height}


def test_bump_stop_engages_beyond_the_stroke_limit(rigid):
    """A quick 0.12 m lift of the front wheels (0.15 s) compresses the front secondary dynamically
    beyond the 50 mm free travel; the bump stop resists the excess with ``-k (s + limit)``
    (from the stroke at the start of each Newmark step) and limits the compression."""
    lift = _Lift(0.12, 0.15)
    act = ActuatorParameters(stroke_limit=0.05, bump_stop_stiffness=5e6)
    kw = {"speed": 7.5, "duration": 1.0, "dt": 1e-4, "contact": "linear", "output_dt": 1e-4}
    free = simulate(rigid, lift, **kw)
    stopped = simulate(rigid, lift, actuator=act, **kw)
    s_free, s_stop = free.signals["secondary1.stroke"], stopped.signals["secondary1.stroke"]
    assert s_free.min() < -0.08
    assert -0.08 < s_stop.min() < -0.05
    bump = stopped.signals["secondary1.bump_force"]
    before = s_stop[:-1]
    expected = np.where(
        before < -0.05, -5e6 * (before + 0.05), np.where(before > 0.05, -5e6 * (before - 0.05), 0)
    )
    np.testing.assert_allclose(bump[1:], expected, rtol=1e-9, atol=1e-6)
    assert bump.max() > 1e4  # engaged, pushing the compressed suspension open
    assert np.all(free.signals["secondary1.bump_force"] == 0.0)


def test_implausible_runs_fail_with_time_and_signal(rigid):
    """A wheel off the rail too long, or a wheel-rail force too large, is not "completed"."""
    drop = _Lift(-0.1, 0.02)  # the front rail drops away faster than the wheels can follow
    named = r"implausible: wheel 1 off the rail for more than `max_lift_time` = 0.01 s at t ="
    with pytest.raises(SimulationError, match=named):
        simulate(rigid, drop, speed=7.5, duration=0.5, dt=1e-4, max_lift_time=0.01)
    res = simulate(
        rigid,
        drop,
        speed=7.5,
        duration=0.5,
        dt=1e-4,
        max_force_factor=1.2,
        raise_on_failure=False,
    )
    assert not res.success
    assert "contact" in res.message and "static wheel load" in res.message and "t =" in res.message
    assert "reached" in res.message  # the landing impact
    assert "more than `max_force_factor` = 1.2 times the static wheel load" in res.message
    ok = _run(rigid, 0.5)
    assert ok.success and ok.message == "completed"


def test_simulator_and_sampled_loop_give_the_same_response(rigid):
    """Complementary skyhook on the sensors, the preset's second-order servo and one sample of
    delay: the simulated car-body acceleration (linear contact) is the sampled closed loop's."""
    import control as ct

    from rrvctl.baselines import complementary_skyhook
    from rrvctl.digital import sampled_closed_loop

    params = load_preset()
    act = replace(params.actuator, force_limit=1e9, bump_stop_stiffness=0.0)
    sky = complementary_skyhook(4e4, 1.5e5, l1=params.vehicle.bogie_semi_spacing, dt=DT)
    exc = surface_irregularity()
    res = simulate(
        rigid,
        exc,
        speed=7.5,
        duration=3.0,
        dt=1e-4,
        contact="linear",
        controller=sky,
        actuator=act,
        output_dt=DT,
    )
    loop = sampled_closed_loop(
        sampled_plant(rigid, actuator=act, f_max=None),
        sky,
        outputs=["carbody.acc_z", "secondary1.stroke", "actuator.front"],
    )
    t = np.arange(3000) * DT
    # the held wheel inputs over each sample: their mid-sample values
    eta = exc.wheel_inputs(t + DT / 2, 7.5, rigid.params.vehicle.wheel_positions)
    lin = ct.forced_response(loop, timepts=t, inputs=eta)
    for i, name in enumerate(["carbody.acc_z", "secondary1.stroke", "actuator.front"]):
        sim = res.signals[name][:3000]
        ref = lin.outputs[i]
        # 1e-4 of the peak here; one sample of delay less would be 4e-3 (acc) and 2e-2 (force)
        assert np.max(np.abs(sim - ref)) < 2e-3 * np.max(np.abs(ref)), name
    assert np.max(np.abs(res.signals["actuator.front"])) > 100.0  # the loop is doing work


def test_sensor_noise_reaches_the_controller_and_is_seeded(rigid):
    from rrvctl.baselines import complementary_skyhook
    from rrvctl.sensors import SensorSet

    sky = complementary_skyhook(4e4, 1.5e5, l1=3.0, dt=DT)
    noisy = SensorSet(acceleration_noise=0.05, stroke_noise=1e-4)
    kw = {"speed": 7.5, "duration": 0.5, "dt": 1e-4, "controller": sky, "output_dt": 1e-4}
    quiet = simulate(rigid, None, **kw)
    a = simulate(rigid, None, sensors=noisy, seed=3, **kw)
    b = simulate(rigid, None, sensors=noisy, seed=3, **kw)
    c = simulate(rigid, None, sensors=noisy, seed=4, **kw)
    assert np.max(np.abs(quiet.signals["actuator.front_command"])) < 1e-9
    cmd = a.signals["actuator.front_command"]
    assert np.max(np.abs(cmd)) > 1.0  # the noise drives the actuators
    np.testing.assert_array_equal(cmd, b.signals["actuator.front_command"])
    assert not np.array_equal(cmd, c.signals["actuator.front_command"])


def test_paper_gains_nonlinear_run_is_implausible_not_completed():
    """The paper's Table 2 gains on the estimated vehicle, in the paper's loop (ideal force):
    the nonlinear run does not blow up (the wheels lift off the rail and bound it) but it is
    not a result: wheels off the rail for most of the run, meganewton impacts. It fails with
    the time and the signal."""
    from rrvctl.controllers import PAPER_GAINS

    model = build_model(load_preset())
    pid = PIDSuspension.from_gains(**PAPER_GAINS, sample_time=DT)
    with pytest.raises(SimulationError, match=r"implausible: wheel \d off the rail .* t = 1\.\d"):
        simulate(
            model, surface_irregularity(), speed=7.5, duration=2.0, controller=pid, actuator="ideal"
        )


def test_monte_carlo_runs_on_the_given_actuator_and_sensors(rigid):
    """A Monte Carlo record is the simulator's run with the same actuator, noise and seed."""
    from rrvctl.baselines import complementary_skyhook
    from rrvctl.excitation import RandomProfile
    from rrvctl.sensors import SensorSet
    from rrvctl.stochastic import montecarlo

    sky = complementary_skyhook(4e4, 1.5e5, l1=3.0, dt=DT)
    profile = RandomProfile.fra(6)
    noisy = SensorSet(acceleration_noise=0.02)
    act = load_preset().actuator
    record = partial(
        montecarlo,
        rigid,
        profile,
        10.0,
        seeds=[2],
        duration=3.0,
        discard=1.0,
        controller=sky,
        outputs=("carbody.acc_z", "actuator.front"),
    )
    mc = record(actuator=act, sensors=noisy)
    direct = simulate(
        rigid,
        replace(profile, seed=2),
        speed=10.0,
        duration=3.0,
        controller=sky,
        actuator=act,
        sensors=noisy,
        seed=2,
    )
    start = int(np.searchsorted(direct.time, 1.0 - 1e-12))
    force = direct.signals["actuator.front"][start:]
    assert mc.per_seed[0].output_rms["actuator.front"] == pytest.approx(
        np.sqrt(np.mean(force**2)), rel=1e-12
    )
    default = record(sensors=noisy)  # with a controller the preset's actuator is the default
    assert default.per_seed[0].output_rms == mc.per_seed[0].output_rms
    ideal = record(actuator="ideal")
    assert ideal.per_seed[0].output_rms["actuator.front"] != pytest.approx(
        mc.per_seed[0].output_rms["actuator.front"], rel=1e-3
    )


def test_simulator_filters_the_measurements_as_the_sampled_plant(rigid):
    """A 100 Hz anti-aliasing filter (a 2.3 ms lag) on the sensors of the complementary
    skyhook: the simulator's run is the sampled closed loop's with the same filter, and
    differs from the loop without it by much more than that agreement. The actuator force
    agrees to 3e-5 of its peak; the filters driven by the measurements held over each step
    (a zero-order hold instead of the first-order one the kernel's update is exact for) give
    8e-4, the car-body acceleration's own agreement is set by the time step (1.2e-4)."""
    import control as ct

    from rrvctl.baselines import complementary_skyhook
    from rrvctl.digital import sampled_closed_loop
    from rrvctl.sensors import SensorSet

    params = load_preset()
    act = replace(params.actuator, force_limit=1e9, bump_stop_stiffness=0.0)
    sky = complementary_skyhook(4e4, 1.5e5, l1=params.vehicle.bogie_semi_spacing, dt=DT)
    exc = surface_irregularity()
    names = ["carbody.acc_z", "actuator.front"]
    t = np.arange(2000) * DT
    eta = exc.wheel_inputs(t + DT / 2, 7.5, rigid.params.vehicle.wheel_positions)
    slow = SensorSet(antialias_hz=100.0)
    res = simulate(
        rigid, exc, speed=7.5, duration=2.0, dt=1e-4, contact="linear", controller=sky,
        actuator=act, output_dt=DT, sensors=slow,
    )  # fmt: skip
    errors = {}
    for label, sensors in (("same", slow), ("none", SensorSet(antialias_hz=None))):
        plant = sampled_plant(rigid, actuator=act, sensors=sensors, f_max=None)
        lin = ct.forced_response(
            sampled_closed_loop(plant, sky, outputs=names), timepts=t, inputs=eta
        )
        errors[label] = [
            np.max(np.abs(res.signals[n][:2000] - lin.outputs[i])) / np.max(np.abs(lin.outputs[i]))
            for i, n in enumerate(names)
        ]
    assert max(errors["same"]) < 1e-3, errors
    assert errors["same"][1] < 2e-4, errors  # the force, behind the filters
    assert min(errors["none"]) > 10 * max(errors["same"]), errors
