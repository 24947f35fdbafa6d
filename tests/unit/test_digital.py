"""The exact sampled loop: plant + actuator ZOH, delay, margins, stability (rrvctl.digital)."""

from __future__ import annotations

import json

import control as ct
import numpy as np
import pytest

from rrvctl.actuator import IDEAL_ACTUATOR, actuator_system
from rrvctl.controllers import PIDGains, PIDSuspension, Skyhook
from rrvctl.digital import (
    DiscreteController,
    discrete_controller,
    sampled_closed_loop,
    sampled_margins,
    sampled_plant,
    sampled_spectral_radius,
    sampled_stability,
)
from rrvctl.exceptions import ParameterError
from rrvctl.linear import linearize
from rrvctl.model import build_model
from rrvctl.parameters import ActuatorParameters
from rrvctl.presets import load_preset
from rrvctl.reduction import modal_reduction

DT = 1e-3


@pytest.fixture(scope="module")
def params():
    return load_preset()


@pytest.fixture(scope="module")
def rigid(params):
    return build_model(params, track="rigid")


@pytest.fixture(scope="module")
def coupled(params):
    return build_model(params)


def _continuous_with_actuator(model, actuator, f_max):
    """Reduced continuous plant in series with the continuous servo, by python-control."""
    outputs = ["carbody.acc_z", "secondary1.stroke", "carbody.vel_z", "carbody.vel_pitch"]
    red = modal_reduction(linearize(model, outputs=outputs), f_max=f_max)
    act = actuator_system(actuator)
    mixer = ct.ss(
        [],
        [],
        [],
        [[1.0, 1.0], [1.0, -1.0]],
        inputs=["u1", "u2"],
        outputs=["actuator_front_command", "actuator_rear_command"],
        name="mix",
    )
    irr = [f"contact{i}_irregularity" for i in range(1, 5)]
    return ct.interconnect(
        [red, act, mixer],
        connections=[
            ["actuator.actuator_front_command", "mix.actuator_front_command"],
            ["actuator.actuator_rear_command", "mix.actuator_rear_command"],
            [f"{red.name}.actuator_front", "actuator.actuator_front"],
            [f"{red.name}.actuator_rear", "actuator.actuator_rear"],
        ],
        inplist=[f"{red.name}.{i}" for i in irr] + ["mix.u1", "mix.u2"],
        outlist=[
            f"{red.name}.{o}"
            for o in ["carbody_acc_z", "secondary1_stroke", "carbody_vel_z", "carbody_vel_pitch"]
        ]
        + ["actuator.actuator_front"],
        inputs=[*irr, "u1", "u2"],
        outputs=[
            "carbody_acc_z",
            "secondary1_stroke",
            "carbody_vel_z",
            "carbody_vel_pitch",
            "actuator_front",
        ],
        name="cont",
    )


@pytest.mark.parametrize("order", [1, 2])
def test_zoh_of_augmented_plant_matches_sample_system(rigid, order):
    act = ActuatorParameters(order=order, bandwidth_hz=8.0, computation_delay_samples=0)
    plant = sampled_plant(rigid, actuator=act, f_max=60.0)
    ref = ct.sample_system(_continuous_with_actuator(rigid, act, 60.0), DT, method="zoh")
    names = ["carbody_acc_z", "secondary1_stroke", "actuator_front"]
    rows = [list(plant.system.output_labels).index(n) for n in names]
    cols = [0, 2, 8, 9]  # contact1, contact3, u1, u2
    for f_hz in (0.5, 1.2, 8.0, 40.0, 300.0):
        z = np.exp(2j * np.pi * f_hz * DT)
        ours = plant.system(z)[np.ix_(rows, cols)]
        theirs = ref(z)[np.ix_([0, 1, 4], [0, 2, 4, 5])]
        np.testing.assert_allclose(ours, theirs, rtol=1e-7, atol=1e-9 * np.abs(theirs).max())


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_first_order_actuator_step_is_the_closed_form(rigid, delay):
    tau = 0.02
    act = ActuatorParameters(
        order=1, bandwidth_hz=1 / (2 * np.pi * tau), computation_delay_samples=delay
    )
    plant = sampled_plant(rigid, actuator=act, f_max=40.0)
    n = 60
    u = np.zeros((10, n))
    u[8] = 1000.0  # u1 step of 1 kN: front = rear = 1 kN
    resp = ct.forced_response(plant.system, timepts=np.arange(n) * DT, inputs=u)
    front = resp.outputs[list(plant.system.output_labels).index("actuator_front")]
    k = np.arange(n)
    expected = np.where(k >= delay, 1000.0 * (1 - np.exp(-(k - delay) * DT / tau)), 0.0)
    np.testing.assert_allclose(front, expected, rtol=1e-10, atol=1e-9)


def test_second_order_actuator_has_unit_dc_gain_and_its_damping(rigid):
    act = ActuatorParameters(order=2, bandwidth_hz=10.0, damping_ratio=0.7)
    plant = sampled_plant(rigid, actuator=act, f_max=40.0)
    i = list(plant.system.output_labels).index("actuator_front")
    assert abs(plant.system(1.0)[i, 8] - 1.0) < 1e-9
    # at the natural frequency a second-order servo lags 90 deg (and one sample of delay more)
    z = np.exp(2j * np.pi * 10.0 * DT)
    phase = np.angle(plant.system(z)[i, 8] * z, deg=True)
    assert phase == pytest.approx(-90.0 - 0.5 * 360 * 10.0 * DT, abs=0.2)  # ZOH half sample
    # and its magnitude there is 1 / (2 zeta), the damping's own signature
    assert abs(plant.system(z)[i, 8]) == pytest.approx(1.0 / (2 * 0.7), rel=2e-3)


def _independent_margins(model, actuator, controller, channel):
    """ct.sample_system of plant + servo, z^-1 per delay sample, ct.stability_margins."""
    cont = _continuous_with_actuator(model, actuator, 30.0)
    pd = ct.sample_system(cont, DT, method="zoh", name="pd")
    d = actuator.computation_delay_samples
    delay = ct.ss(
        np.kron(np.eye(2), np.eye(d, k=-1)),
        np.kron(np.eye(2), np.eye(d, 1)),
        np.kron(np.eye(2), np.eye(1, d, d - 1)),
        np.zeros((2, 2)),
        DT,
        inputs=["c1", "c2"],
        outputs=["u1", "u2"],
        name="delay",
    )
    mix_inv = 0.5 * np.array([[1.0, 1.0], [1.0, -1.0]])
    k = ct.ss(
        [],
        [],
        [],
        mix_inv @ controller.gain,
        DT,
        inputs=["carbody_vel_z", "carbody_vel_pitch"],
        outputs=["c1", "c2"],
        name="k",
    )
    j = ("u1", "u2").index(channel)
    o = 1 - j
    loop = ct.interconnect(
        [pd, delay, k],
        connections=[
            [f"pd.u{o + 1}", f"delay.u{o + 1}"],
            [f"delay.c{o + 1}", f"k.c{o + 1}"],
            ["k.carbody_vel_z", "pd.carbody_vel_z"],
            ["k.carbody_vel_pitch", "pd.carbody_vel_pitch"],
            [f"pd.u{j + 1}", f"delay.u{j + 1}"],
        ],
        inplist=[f"delay.c{j + 1}"],
        outlist=[f"k.c{j + 1}"],
        check_unused=False,
        dt=DT,
    )
    omega = np.geomspace(2 * np.pi * 1e-2, np.pi / DT * 0.999, 6000)
    gm, pm, sm, *_ = ct.stability_margins(ct.frd(-loop, omega))
    return gm, pm, sm


@pytest.mark.parametrize("channel", ["u1", "u2"])
def test_margins_match_python_control(rigid, channel):
    act = ActuatorParameters(order=1, bandwidth_hz=10.0, computation_delay_samples=1)
    sky = Skyhook(c_bounce=6e4, c_pitch=3e5, sample_time=DT)
    plant = sampled_plant(rigid, actuator=act, f_max=30.0)
    ours = sampled_margins(plant, sky)[channel]
    gm, pm, sm = _independent_margins(rigid, act, sky, channel)
    assert ours["gain_margin_db"] == pytest.approx(20 * np.log10(gm), abs=0.05)
    assert ours["phase_margin_deg"] == pytest.approx(pm, abs=0.05)
    assert ours["sensitivity_peak"] == pytest.approx(1 / sm, rel=2e-3)


def test_tuned_ideal_gains_with_a_20ms_lag_are_unstable(coupled):
    """The paper formulation's tuned bounce gains (at the search bounds) on a 20 ms lag: the
    exact sampled loop grows (spectral radius about 1.0013), although a force-lag update
    applied at once reports it stable."""
    lag = ActuatorParameters(
        order=1, bandwidth_hz=1 / (2 * np.pi * 0.02), computation_delay_samples=0
    )
    plant = sampled_plant(coupled, actuator=lag)
    pid = PIDSuspension.from_gains(PIDGains(8.2e7, 1e6, 9.2e5), PIDGains(0, 0, 0), sample_time=DT)
    verdict = sampled_stability(plant, pid)
    assert verdict["classification"] == "unstable"
    assert 1.0010 < verdict["spectral_radius"] < 1.0020
    # with the ideal force the same gains are stable
    ideal = sampled_plant(coupled, actuator=IDEAL_ACTUATOR)
    assert sampled_spectral_radius(ideal, pid) < 1.0


def test_one_sample_delay_costs_the_tuned_loop_its_margins(coupled):
    """At the search-bound gains the continuous view gives an infinite gain margin; the
    sampled loop with one sample of computation delay has about 6.6 dB and 36 deg."""
    gains = PIDGains(1e8, 1e8, 1e6)
    pid = PIDSuspension.from_gains(gains, gains, sample_time=DT)
    delayed = sampled_plant(coupled, actuator=ActuatorParameters(order=0))
    m = sampled_margins(delayed, pid)["u1"]
    assert m["gain_margin_db"] == pytest.approx(6.6, abs=0.1)
    assert m["phase_margin_deg"] == pytest.approx(36.3, abs=0.5)
    # delay margin: one more sample of delay at the crossover frequency costs about this much
    assert m["delay_margin_s"] == pytest.approx(
        np.deg2rad(m["phase_margin_deg"]) / (2 * np.pi * m["gain_crossover_hz"]), rel=1e-9
    )


def test_closed_loop_is_the_interconnection_of_plant_and_controller(rigid):
    plant = sampled_plant(rigid, f_max=40.0)
    sky = Skyhook(c_bounce=5e4, c_pitch=2e5)
    ours = sampled_closed_loop(plant, sky, outputs=["carbody.acc_z", "actuator.u1"])
    ctrl = discrete_controller(sky, DT)
    ref = ct.interconnect(
        [plant.system, ctrl],
        connections=[
            [f"{plant.system.name}.actuator_u1", "controller.actuator_u1"],
            [f"{plant.system.name}.actuator_u2", "controller.actuator_u2"],
            ["controller.carbody_vel_z", f"{plant.system.name}.carbody_vel_z"],
            ["controller.carbody_vel_pitch", f"{plant.system.name}.carbody_vel_pitch"],
        ],
        inplist=[f"{plant.system.name}.contact{i}_irregularity" for i in range(1, 5)],
        outlist=[f"{plant.system.name}.carbody_acc_z", "controller.actuator_u1"],
        check_unused=False,
    )
    for f_hz in (0.3, 1.1, 9.0, 70.0):
        z = np.exp(2j * np.pi * f_hz * DT)
        np.testing.assert_allclose(ours(z), ref(z), rtol=1e-9, atol=1e-12)


def test_discrete_controller_export_round_trip(rigid):
    sky = Skyhook(c_bounce=5e4, c_pitch=2e5)
    sys = discrete_controller(sky, DT)
    exported = DiscreteController(sys).as_dict()
    again = ct.ss(exported["A"], exported["B"], exported["C"], exported["D"], exported["dt"])
    np.testing.assert_allclose(again.D, [[-5e4, 0.0], [0.0, -2e5]])
    assert exported["inputs"] == ["carbody.vel_z", "carbody.vel_pitch"]
    assert exported["outputs"] == ["actuator.u1", "actuator.u2"]
    # front/rear form for the simulator
    _, _, _, d = DiscreteController(sys).discretize(DT)
    np.testing.assert_allclose(d, sky.gain)


def test_controller_with_its_own_lag_is_refused(rigid):
    plant = sampled_plant(rigid, f_max=30.0)
    with pytest.raises(ParameterError, match="actuator_time_constant"):
        sampled_margins(plant, Skyhook(1e4, 1e4, actuator_time_constant=0.01))


def test_algebraic_loop_is_refused(rigid):
    plant = sampled_plant(rigid, actuator=IDEAL_ACTUATOR, f_max=30.0)
    acc = PIDSuspension.from_gains((1e3, 0, 0), (1e3, 0, 0), measured="acceleration")
    with pytest.raises(ParameterError, match="algebraic loop"):
        sampled_stability(plant, acc)


def test_actuator_parameters_validation():
    with pytest.raises(ParameterError, match=r"`actuator.order` must be one of 0, 1, 2; got 3"):
        ActuatorParameters(order=3)
    with pytest.raises(ParameterError, match=r"`actuator.bandwidth_hz` must be > 0"):
        ActuatorParameters(bandwidth_hz=0.0)
    with pytest.raises(ParameterError, match="computation_delay_samples"):
        ActuatorParameters(computation_delay_samples=-1)


def test_preset_has_its_actuator(params):
    assert params.actuator.order == 2
    assert params.actuator.bandwidth_hz == 10.0
    assert params.actuator.computation_delay_samples == 1


def test_tuning_cost_penalises_the_20ms_lag_case(coupled):
    """The GA's sampled loop is the exact one: the tuned ideal-actuator bounce gains with a
    20 ms lag cost the penalty (the old force-lag update reported a decaying response)."""
    from rrvctl.excitation import surface_irregularity
    from rrvctl.tuning.problem import (
        TuningProblem,
        closed_loop_response,
        lag_actuator,
        reduced_plant,
    )
    from rrvctl.tuning.tune import _wheel_midpoints

    eta = _wheel_midpoints(coupled, surface_irregularity(), 7.5, DT, 1.0)
    gains = PIDGains(8.2e7, 1e6, 9.2e5)
    lagged = reduced_plant(coupled, dt=DT, actuator=lag_actuator(0.02, DT))
    problem = TuningProblem(plant=lagged, eta=eta, actuator_time_constant=0.02)
    assert 1.0010 < problem.spectral_radius(gains) < 1.0020
    assert problem.cost_of(gains) == problem.penalty
    # the same radius as the sampled-loop analysis
    pid = PIDSuspension.from_gains(gains, PIDGains(0, 0, 0), sample_time=DT)
    plant = sampled_plant(coupled, actuator=lag_actuator(0.02, DT))
    assert problem.spectral_radius(gains) == pytest.approx(
        sampled_spectral_radius(plant, pid), rel=1e-9
    )
    ideal = TuningProblem(plant=reduced_plant(coupled, dt=DT), eta=eta)
    assert ideal.cost_of(gains) < 1.0
    # the loop's response grows at the dominant pole's rate
    out, _ = closed_loop_response(
        lagged, problem.controller(gains), np.zeros((4, 4000)) + 1e-3, limit=1e9
    )
    env = np.abs(out[0])
    growth = np.log(env[3000:].max() / env[2000:3000].max()) / (1000 * DT)
    rate = sampled_stability(plant, pid)["growth_rate"]
    assert growth == pytest.approx(rate, rel=0.05)


def test_bode_control_reports_the_sampled_loop(capsys, params, rigid):
    """``rrvctl bode --control`` reports the margins of the loop that runs (the preset's servo
    and delay), the numbers of :func:`rrvctl.analysis.sampled_loop_analysis`."""
    import json

    from rrvctl.analysis import sampled_loop_analysis
    from rrvctl.cli import main

    argv = [
        "bode",
        "--input",
        "contact1.irregularity",
        "--output",
        "carbody.acc_z",
        "--track",
        "rigid",
        "--n",
        "20",
        "--control",
        "skyhook",
        "--skyhook",
        "4e4",
        "1e5",
    ]
    assert main([*argv, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    loop = data["loop"]
    ref = sampled_loop_analysis(rigid, Skyhook(4e4, 1e5))
    assert loop["stability"] == "stable"
    assert loop["actuator"]["order"] == params.actuator.order
    for ch in ("u1", "u2"):
        assert set(loop["margins"][ch]) >= {
            "gain_margin_db",
            "phase_margin_deg",
            "delay_margin_s",
            "sensitivity_peak",
        }
        assert loop["margins"][ch]["phase_margin_deg"] == pytest.approx(
            ref["margins"][ch]["phase_margin_deg"], rel=1e-9
        )
    assert main(argv) == 0
    assert "u1: gain margin" in capsys.readouterr().out


def test_undamped_rail_modes_are_marginal_not_unstable(coupled):
    """The full-order plant keeps the rail's undamped modes: the loop is marginal, not
    unstable (and stable once they are truncated)."""
    sky = Skyhook(4e4, 1.5e5, sample_time=DT)
    full = sampled_stability(sampled_plant(coupled, f_max=None), sky)
    assert full["classification"] == "marginal"
    assert abs(full["spectral_radius"] - 1.0) < 1e-9
    assert sampled_stability(sampled_plant(coupled), sky)["classification"] == "stable"


def test_margins_of_cross_coupled_channels_match_python_control(rigid):
    """A controller that couples the channels (each command also feeds back the other
    channel's car-body velocity): the margins of ``u1`` and ``u2``, each broken at its command
    with the other loop closed, against python-control's interconnection of the sampled plant
    and the controller alone (``ct.interconnect`` + ``ct.stability_margins``). The coupling
    moves the margins by far more than the 0.05 dB / 0.05 deg the two agree to; closing the
    other channel with the wrong sign moves them by tenths of a dB."""
    act = ActuatorParameters(order=1, bandwidth_hz=10.0, computation_delay_samples=1)
    plant = sampled_plant(rigid, actuator=act, f_max=30.0)
    sky = discrete_controller(Skyhook(c_bounce=6e4, c_pitch=3e5, sample_time=DT), DT)
    d = np.asarray(sky.D, dtype=float)  # (u1, u2) from (vel_z, vel_pitch), diagonal
    cross = np.array([[0.0, 0.4 * d[0, 0] * 3.0], [-0.4 * d[1, 1] / 3.0, 0.0]])  # l1 ~ 3 m
    ctrl = ct.ss(
        [], [], [], d + cross, DT,
        inputs=sky.input_labels, outputs=sky.output_labels, name="k",
    )  # fmt: skip
    assert sampled_stability(plant, ctrl)["classification"] == "stable"
    ours = sampled_margins(plant, ctrl)
    decoupled = sampled_margins(plant, sky)
    sys = ct.ss(plant.system, name="p")
    omega = np.geomspace(2 * np.pi * 1e-2, np.pi / DT * 0.999, 6000)
    for j, ch in enumerate(("u1", "u2")):
        o = 1 - j
        loop = ct.interconnect(
            [sys, ctrl],
            connections=[
                *([f"k.{m}", f"p.{m}"] for m in ctrl.input_labels),
                [f"p.actuator_u{o + 1}", f"k.actuator_u{o + 1}"],
            ],
            inplist=[f"p.actuator_u{j + 1}"],
            outlist=[f"k.actuator_u{j + 1}"],
            check_unused=False,
            dt=DT,
        )
        gm, pm, *_ = ct.stability_margins(ct.frd(-loop, omega))
        assert ours[ch]["gain_margin_db"] == pytest.approx(20 * np.log10(gm), abs=0.05)
        assert ours[ch]["phase_margin_deg"] == pytest.approx(pm, abs=0.05)
        moved = abs(ours[ch]["gain_margin_db"] - decoupled[ch]["gain_margin_db"])
        assert moved + abs(ours[ch]["phase_margin_deg"] - decoupled[ch]["phase_margin_deg"]) > 0.5


def test_discrete_controller_from_its_json_record_is_the_same_controller():
    """``DiscreteController.from_dict(as_dict())`` through JSON: the same matrices, names and
    sample time (what ``--gains`` reads from ``rrvctl tune --json``); a record that does not fit
    is refused naming the key."""
    from rrvctl.sensors import SensorSet
    from rrvctl.tuning.engineering import engineering_controller

    k = engineering_controller(
        PIDGains(2e5, 3e3, 5e3), PIDGains(6e5, 5e4, 1e4), sensors=SensorSet(), l1=3.0, dt=DT
    )
    back = DiscreteController.from_dict(json.loads(json.dumps(k.as_dict())), force_limit=1e4)
    for m in "ABCD":
        np.testing.assert_array_equal(getattr(back.system, m), getattr(k.system, m))
    assert back.dt == DT and back.measurements == k.measurements and back.force_limit == 1e4
    record = k.as_dict()
    with pytest.raises(ParameterError, match=r"`controller_ss.B` must be 6 x 4"):
        DiscreteController.from_dict({**record, "B": record["B"][:-1]})
    with pytest.raises(ParameterError, match=r"`controller_ss` lacks dt"):
        DiscreteController.from_dict({key: v for key, v in record.items() if key != "dt"})


# --------------------------------------------------------------------------------------------
# the anti-aliasing filters of the measured channels


def test_the_ideal_actuator_applies_the_mixed_command_at_once(rigid, params):
    """The paper's ideal force: ``(front, rear) = (u1 + u2, u1 - u2)`` in the same sample, and
    u1 = 1 N pushes the car body up by ``2 / m_c`` (both actuators, equal and opposite on the
    bogies)."""
    from rrvctl.actuator import IDEAL_ACTUATOR

    sys = sampled_plant(rigid, actuator=IDEAL_ACTUATOR, f_max=None).system
    cols = [sys.input_labels.index(n) for n in ("actuator_u1", "actuator_u2")]
    rows = [sys.output_labels.index(n) for n in ("actuator_front", "actuator_rear")]
    np.testing.assert_array_equal(np.asarray(sys.D)[np.ix_(rows, cols)], [[1, 1], [1, -1]])
    acc = np.asarray(sys.D)[sys.output_labels.index("carbody_acc_z"), cols[0]]
    assert acc == pytest.approx(2.0 / params.vehicle.carbody.mass, rel=1e-9)


def test_dominant_pole_frequency_is_that_of_the_pole(rigid):
    """``frequency_hz`` of the sampled loop's dominant pole is ``|arg z| / (2 pi dt)``: for a
    skyhook on the car body the lightly damped car-body bounce, near its passive 1.12 Hz."""
    result = sampled_stability(sampled_plant(rigid), Skyhook(3e4, 1e5))
    z = complex(*result["dominant_pole"])
    assert abs(z) == pytest.approx(result["spectral_radius"], rel=1e-12)
    assert result["frequency_hz"] == pytest.approx(abs(np.angle(z)) / (2 * np.pi * DT), rel=1e-12)
    assert 0.8 < result["frequency_hz"] < 1.3
    assert result["growth_rate"] == pytest.approx(np.log(abs(z)) / DT, rel=1e-12)


def test_a_front_rear_controller_is_kept_as_given_and_written_as_u1_u2():
    """A controller whose outputs are the front and rear commands drives them as written
    (``discretize``), and is stored on the channels ``u1 = (front + rear) / 2``,
    ``u2 = (front - rear) / 2`` (``as_dict``)."""
    d = np.array([[-1e4, 0.0, 0.0, 0.0], [0.0, -2e4, 0.0, 0.0]])
    inputs = ["sensor_acc_front", "sensor_acc_rear", "sensor_stroke_front", "sensor_stroke_rear"]
    sys = ct.ss(
        np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)), d, DT,
        inputs=inputs, outputs=["actuator_front", "actuator_rear"],
    )  # fmt: skip
    controller = DiscreteController(sys)
    np.testing.assert_array_equal(controller.discretize(DT)[3], d)
    stored = controller.as_dict()
    assert stored["outputs"] == ["actuator.u1", "actuator.u2"]
    np.testing.assert_allclose(stored["D"], [[-5e3, -1e4, 0, 0], [-5e3, 1e4, 0, 0]], rtol=1e-15)


@pytest.mark.parametrize("ideal", [True, False], ids=["ideal", "servo"])
def test_an_accelerometer_bias_through_a_static_gain_is_held_by_the_actuators(rigid, ideal):
    """``u1 = -K a_front`` with a constant bias ``e`` on the front accelerometer: the car body
    settles (no acceleration left), so the controller commands ``-K e`` on u1, both actuators
    hold it, whether the command reaches them at once (the ideal force, the feedthrough path
    of the steady state) or through the servo and the computation delay."""
    from rrvctl.actuator import IDEAL_ACTUATOR
    from rrvctl.digital import measurement_bias_response
    from rrvctl.sensors import MEASUREMENTS

    plant = sampled_plant(rigid, actuator=IDEAL_ACTUATOR if ideal else None)
    gain = 2000.0  # [N per m/s^2]
    static = ct.ss(
        np.zeros((0, 0)), np.zeros((0, 4)), np.zeros((2, 0)), [[-gain, 0, 0, 0], [0, 0, 0, 0]],
        plant.dt, inputs=[m.replace(".", "_") for m in MEASUREMENTS],
        outputs=["actuator_u1", "actuator_u2"],
    )  # fmt: skip
    steady = measurement_bias_response(
        plant, static, ["actuator.front", "actuator.rear", "carbody.acc_z"],
        measurements=("sensor.acc_front",),
    )[:, 0]  # fmt: skip
    np.testing.assert_allclose(steady[:2], [-gain, -gain], rtol=1e-6)
    assert abs(steady[2]) < 1e-6  # [m/s^2 per m/s^2]


class _GivenLoop:
    """A broken loop given by its frequency response, for the margins' search."""

    grid = None
    dt = DT

    def __init__(self, response):
        self.response = response

    def __call__(self, omega):
        return self.response(np.asarray(omega, dtype=float))


def test_a_crossover_on_the_lead_side_needs_the_lag_to_the_next_minus_180():
    """``L = (w_c / w) e^{+j 120 deg}``: the magnitude crosses 1 at ``w_c`` with the phase
    60 deg on the lead side of -180 (python-control's PM -60), so a delay must add 300 deg of
    lag, not 60, to reach -180: delay margin ``(300 pi / 180) / w_c``."""
    from rrvctl.digital import _margins_of

    w_c = 2 * np.pi * 2.0
    margins = _margins_of(_GivenLoop(lambda w: (w_c / w) * np.exp(2j * np.pi / 3)))
    assert margins["phase_margin_deg"] == pytest.approx(60.0, abs=1e-6)
    assert margins["phase_margin_side"] == "lead"
    assert margins["gain_crossover_hz"] == pytest.approx(2.0, rel=1e-6)
    assert margins["delay_margin_s"] == pytest.approx(np.deg2rad(300.0) / w_c, rel=1e-6)
    assert margins["gain_margin_db"] == np.inf  # the phase never reaches -180 deg


def test_a_conditionally_stable_loop_reports_the_gain_margin_nearest_0_db():
    """The phase passes -180 deg at 1 Hz with ``|L|`` = 10 dB and at 5 Hz with ``|L|`` = -3 dB
    (a conditionally stable loop; far below and above, more crossings with larger margins):
    the gain margin is the change of gain nearest 0 dB that destabilises, +3 dB at 5 Hz, not
    the smallest value, the -10 dB at 1 Hz or the lower ones below it."""
    from rrvctl.digital import _margins_of

    w1, w2 = 2 * np.pi * 1.0, 2 * np.pi * 5.0
    m1, m2 = 10 ** (10 / 20), 10 ** (-3 / 20)
    slope = np.log(m1 / m2) / np.log(w2 / w1)

    def response(w):
        phase = -np.pi + 0.4 * np.log(w / w1) * np.log(w / w2)
        return m1 * (w / w1) ** -slope * np.exp(1j * phase)

    margins = _margins_of(_GivenLoop(response))
    assert margins["gain_margin_db"] == pytest.approx(3.0, abs=1e-6)
    assert margins["phase_crossover_hz"] == pytest.approx(5.0, rel=1e-6)


def test_each_sensor_noise_enters_its_own_measurement(rigid):
    """The noise inputs reach the measurements through ``D`` only, each its own sensor's by
    name at that sensor's level (accelerometers [m/s^2], stroke sensors [m]), as the simulator
    adds them: the frequency-domain noise model and the time domain see the same sensors."""
    from rrvctl.sensors import MEASUREMENTS, NOISE_INPUTS, SensorSet
    from rrvctl.signals import control_name

    sensors = SensorSet(acceleration_noise=0.01, stroke_noise=1e-4)
    sys = sampled_plant(rigid, sensors=sensors).system
    noise = [sys.input_labels.index(control_name(n)) for n in NOISE_INPUTS]
    measured = [sys.output_labels.index(control_name(m)) for m in MEASUREMENTS]
    level = {"sensor.acc_front": 0.01, "sensor.acc_rear": 0.01}
    level |= {"sensor.stroke_front": 1e-4, "sensor.stroke_rear": 1e-4}
    for i, source in zip(noise, NOISE_INPUTS, strict=True):
        assert not np.asarray(sys.B)[:, i].any(), source
        for j, name in zip(measured, MEASUREMENTS, strict=True):
            same = source.removeprefix("noise.") == name.removeprefix("sensor.")
            assert np.asarray(sys.D)[j, i] == (level[name] if same else 0.0), (source, name)


def test_antialias_filter_is_the_second_order_butterworth():
    """``H = w^2 / (s^2 + sqrt(2) w s + w^2)``: unit DC gain, -3 dB and -90 deg at the cutoff,
    ``1 / sqrt(1 + (f / f_c)^4)`` above it (16 dB down at the 500 Hz Nyquist frequency)."""
    from rrvctl.sensors import SensorSet, antialias_filter

    a, b, c = antialias_filter(SensorSet())
    filt = ct.ss(a, b, c, 0.0)
    assert SensorSet().antialias_hz == 200.0
    assert filt(0.0).real == pytest.approx(1.0, rel=1e-12)
    at_cut = complex(filt(2j * np.pi * 200.0))
    assert abs(at_cut) == pytest.approx(1 / np.sqrt(2), rel=1e-12)
    assert np.angle(at_cut, deg=True) == pytest.approx(-90.0, abs=1e-9)
    for f in (20.0, 500.0, 1000.0):
        assert abs(complex(filt(2j * np.pi * f))) == pytest.approx(
            1 / np.sqrt(1 + (f / 200.0) ** 4), rel=1e-12
        )
    a, b, c = antialias_filter(SensorSet(antialias_hz=None))
    assert a.shape == (0, 0) and b.shape == (0, 1) and c.shape == (1, 0)


def test_sampled_measurements_are_the_zoh_of_plant_then_filter(rigid):
    """The sampled sensors are the ZOH of the continuous chain built by python-control: the
    plant (``linearize``, reduced), the accelerometer and stroke signals, each through the
    continuous Butterworth filter, then sampled; and the filter is why they differ from the
    unfiltered sampling."""
    from rrvctl.sensors import SensorSet

    ideal = ActuatorParameters(order=0, computation_delay_samples=0)
    sensors = SensorSet(antialias_hz=150.0)
    plant = sampled_plant(rigid, actuator=ideal, sensors=sensors, f_max=60.0)
    bare = sampled_plant(rigid, actuator=ideal, sensors=SensorSet(antialias_hz=None), f_max=60.0)
    assert plant.n_antialias == 8 and plant.n_states == bare.n_states + 8
    outputs = ["carbody.acc_front", "carbody.acc_rear", "secondary1.stroke", "secondary2.stroke"]
    red = modal_reduction(linearize(rigid, outputs=outputs), f_max=60.0)
    w = 2 * np.pi * 150.0
    aaf = ct.ss(ct.tf([w**2], [1.0, np.sqrt(2.0) * w, w**2]))
    mix = np.zeros((6, 6))
    mix[:4, :4] = np.eye(4)
    mix[4:, 4:] = [[1.0, 1.0], [1.0, -1.0]]  # (eta, u1, u2) -> (eta, front, rear)
    cont = ct.append(aaf, aaf, aaf, aaf) * red * ct.ss([], [], [], mix)
    ref = ct.sample_system(cont, DT, method="zoh")
    rows = [
        plant.output_index(m)
        for m in (
            "sensor.acc_front",
            "sensor.acc_rear",
            "sensor.stroke_front",
            "sensor.stroke_rear",
        )
    ]
    cols = [0, 1, 2, 3, 8, 9]  # the irregularities, u1, u2
    for f_hz in (0.5, 1.2, 8.0, 40.0, 300.0):
        z = np.exp(2j * np.pi * f_hz * DT)
        ours = plant.system(z)[np.ix_(rows, cols)]
        theirs = ref(z)
        np.testing.assert_allclose(ours, theirs, rtol=1e-7, atol=1e-9 * np.abs(theirs).max())
        unfiltered = bare.system(z)[np.ix_(rows, cols)]
        if f_hz >= 8.0:  # 1 ms of lag shows: the filter is there
            assert np.max(np.abs(unfiltered - theirs)) > 1e-2 * np.abs(theirs).max()
    # the true performance outputs are not filtered
    row = plant.output_index("carbody.acc_front")
    z = np.exp(2j * np.pi * 40.0 * DT)
    np.testing.assert_allclose(plant.system(z)[row, cols], bare.system(z)[row, cols], rtol=1e-8)


def test_antialias_cutoff_is_validated(rigid):
    from rrvctl.sensors import SensorSet

    with pytest.raises(ParameterError, match=r"`sensors.antialias_hz` must be > 0 \[Hz\]"):
        SensorSet(antialias_hz=-100.0)
    with pytest.raises(ParameterError, match=r"`sensors.antialias_hz` must be > 10 `sensors"):
        SensorSet(antialias_hz=1.0)
    nyquist = r"`sensors.antialias_hz` must be below the Nyquist frequency 1/\(2 dt\) = 500 Hz"
    with pytest.raises(ParameterError, match=nyquist):
        sampled_plant(rigid, sensors=SensorSet(antialias_hz=600.0), f_max=30.0)


def test_disk_margin_is_the_smallest_destabilising_pair_of_input_perturbations():
    """The simultaneous input disk margin against a brute-force search: at every frequency of
    a grid, the smallest ``max(|d1|, |d2|)`` with ``det(I - M diag(d1, d2)) = 0`` (one solved
    for each value of the other on a polar grid) is ``1 / mu(M)``; and the engineering design of
    the previous release has the +-4.4 dB / +-28 deg its review measured."""
    from rrvctl.controllers import PIDGains
    from rrvctl.digital import _grid, _LoopResponse, _structured_peak, sampled_disk_margin
    from rrvctl.model import build_model
    from rrvctl.presets import load_preset
    from rrvctl.tuning.engineering import EngineeringSettings, design_plant, engineering_controller

    model = build_model(load_preset())
    plant, _ = design_plant(model, EngineeringSettings())
    old = engineering_controller(
        PIDGains(1.92e5, 5.11e3, 6.64e3), PIDGains(5.77e5, 7.37e5, 1.74e3),
        sensors=plant.sensors, l1=plant.l1, dt=plant.dt,
    )  # fmt: skip
    dm = sampled_disk_margin(plant, old)
    assert dm["gain_margin_db"] == pytest.approx(4.4, abs=0.05)
    assert dm["phase_margin_deg"] == pytest.approx(28.0, abs=0.5)
    omega = _grid(plant.dt, 60)
    g = _LoopResponse(plant, old).loop_matrix(omega)
    s = np.linalg.inv(np.eye(2)[None] + g * -1.0)
    m = 0.5 * (s - (np.eye(2)[None] - s))
    mu, _ = _structured_peak(m)
    r = np.geomspace(1e-2, 1e2, 400)[:, None]
    d1 = (r * np.exp(1j * np.linspace(0.0, 2 * np.pi, 720, endpoint=False))[None]).ravel()
    for k in range(omega.size):
        (a, b), (c, e) = m[k]
        det = a * e - b * c
        d2 = (1.0 - a * d1) / (e - det * d1)  # d2 for each d1 of the grid, and d1 for each d2
        d1_of_d2 = (1.0 - e * d1) / (a - det * d1)
        smallest = min(
            np.min(np.maximum(np.abs(d1), np.abs(d2))),
            np.min(np.maximum(np.abs(d1), np.abs(d1_of_d2))),
        )
        assert 1.0 / mu[k] == pytest.approx(smallest, rel=2e-2), k
    assert 1.0 / dm["alpha"] >= mu.max() * (1 - 1e-9)  # the fine grid sees the peak too
    # unbalanced matrices, where the D-scaling matters (sigma_max is 10 to 100 times mu)
    rng = np.random.default_rng(7)
    m = rng.normal(size=(20, 2, 2)) + 1j * rng.normal(size=(20, 2, 2))
    m[:, 0, 1] *= 1e3
    m[:, 1, 0] *= 1e-3
    mu, _ = _structured_peak(m)
    assert np.all(np.linalg.norm(m, 2, axis=(1, 2)) > 10.0 * mu)
    for k in range(m.shape[0]):
        (a, b), (c, e) = m[k]
        det = a * e - b * c
        smallest = min(
            np.min(np.maximum(np.abs(d1), np.abs((1.0 - a * d1) / (e - det * d1)))),
            np.min(np.maximum(np.abs(d1), np.abs((1.0 - e * d1) / (a - det * d1)))),
        )
        assert 1.0 / mu[k] == pytest.approx(smallest, rel=2e-2), k


def test_stationary_covariance_against_closed_forms():
    """``X = A X A^T + Q`` by doubling: the first-order sequence's ``q / (1 - phi^2)``, also for
    a pole at ``1 - 4e-5`` (where the bilinear Lyapunov solver loses digits), a damped rotation
    against the brute-force sum, and an unstable matrix refused."""
    from rrvctl.digital import stationary_covariance

    for phi in (0.5, -0.9, 1.0 - 4e-5):
        x = stationary_covariance(np.array([[phi]]), np.array([[2.0]]))
        assert x[0, 0] == pytest.approx(2.0 / (1.0 - phi**2), rel=1e-10)
    r, th = 0.97, 0.3
    a = r * np.array([[np.cos(th), -np.sin(th)], [np.sin(th), np.cos(th)]]) + [[0.0, 0.05], [0, 0]]
    q = np.array([[1.0, 0.2], [0.2, 0.5]])
    brute, ak = np.zeros((2, 2)), np.eye(2)
    for _ in range(5000):
        brute += ak @ q @ ak.T
        ak = a @ ak
    np.testing.assert_allclose(stationary_covariance(a, q), brute, rtol=1e-10)
    with pytest.raises(ParameterError, match="not asymptotically stable"):
        stationary_covariance(np.array([[1.0 + 1e-6]]), np.array([[1.0]]))


def test_measurement_noise_rms_is_the_integral_of_the_loop_response(coupled):
    """The rms for white sensor noise equals ``(1/pi) int_0^pi |H(e^jw)|^2 dw`` of the loop
    from each measurement's noise to the outputs and commands (an independent computation on a
    fine grid), and scales with each level."""
    from rrvctl.baselines import complementary_skyhook
    from rrvctl.digital import measurement_noise_rms
    from rrvctl.sensors import MEASUREMENTS

    plant = sampled_plant(coupled, actuator=ActuatorParameters(), f_max=30.0)
    ctrl = complementary_skyhook(2e4, 1e5, l1=plant.l1, dt=plant.dt)
    levels = np.array([0.01, 0.02, 5e-5, 1e-4])
    outputs = ["actuator.front", "carbody.acc_front_end"]
    rms, commands = measurement_noise_rms(plant, ctrl, outputs, levels)
    # independent: u = K (y + n), the loop solved at each frequency from the plant's and the
    # controller's responses
    meas = [plant.output_index(m) for m in MEASUREMENTS]
    rows = [plant.output_index(o) for o in outputs]
    com = plant.input_slice("command")
    sys = ctrl.system
    theta = np.linspace(0.0, np.pi, 20001)
    power = np.zeros((len(outputs) + 2, theta.size))
    n, n_c = plant.n_states, sys.nstates
    for i, t in enumerate(theta):
        z = np.exp(1j * t)
        xu = np.linalg.solve(z * np.eye(n) - plant.a, plant.b[:, com])
        p_m = plant.c[meas] @ xu + plant.d[meas][:, com]
        p_y = plant.c[rows] @ xu + plant.d[rows][:, com]
        k = sys.C @ np.linalg.solve(z * np.eye(n_c) - sys.A, sys.B) + sys.D
        u = np.linalg.solve(np.eye(2) - k @ p_m, k) * levels[None, :]
        h = np.vstack([p_y @ u, u])
        power[:, i] = np.sum(np.abs(h) ** 2, axis=1)
    ref = np.sqrt(np.trapezoid(power, theta, axis=1) / np.pi)
    np.testing.assert_allclose(np.concatenate([rms, commands]), ref, rtol=2e-3)
    assert commands[0] > 0 and rms[0] > 0
    _, commands2 = measurement_noise_rms(plant, ctrl, outputs, 2 * levels)
    np.testing.assert_allclose(commands2, 2 * commands, rtol=1e-10)
    with pytest.raises(ParameterError, match="levels"):
        measurement_noise_rms(plant, ctrl, outputs, [0.01, 0.01])
