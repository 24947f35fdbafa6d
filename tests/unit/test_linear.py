"""The linearised StateSpace and the frequency responses."""

import control as ct
import numpy as np
import pytest

from rrvctl.exceptions import ParameterError
from rrvctl.frequency import frequency_response, wheel_delays
from rrvctl.linear import actuator_mixer, linearize
from rrvctl.signals import canonical_name, control_name


@pytest.fixture(scope="module")
def sys(model):
    return linearize(model)


def test_named_signals(model, sys):
    assert sys.nstates == 2 * model.n_dof
    assert sys.input_labels == [
        "contact1_irregularity",
        "contact2_irregularity",
        "contact3_irregularity",
        "contact4_irregularity",
        "actuator_front",
        "actuator_rear",
    ]
    for name in (
        "carbody.z",
        "carbody.vel_z",
        "carbody.acc_z",
        "carbody.pitch",
        "carbody.vel_pitch",
        "carbody.acc_pitch",
        "bogie1.z",
        "bogie2.pitch",
        "wheelset4.z",
        "contact1.force",
        "contact4.force",
        "secondary1.stroke",
        "secondary2.stroke",
        "primary3.stroke",
    ):
        assert control_name(name) in sys.output_labels
    assert "rail_w[12]" in sys.state_labels and "carbody_vel_z" in sys.state_labels


def test_static_gains_of_a_uniform_lift(sys):
    """Lifting all four rails by 1 m lifts every body by 1 m and changes no force."""
    dc = ct.dcgain(sys)
    rows = {name: dc[sys.output_labels.index(name)] for name in sys.output_labels}
    lift = {name: row[:4].sum() for name, row in rows.items()}
    for name in ("carbody_z", "bogie1_z", "bogie2_z", "wheelset1_z", "wheelset4_z"):
        assert lift[name] == pytest.approx(1.0, rel=1e-6)
    for name in ("carbody_pitch", "carbody_acc_z", "contact1_force", "secondary1_stroke"):
        assert abs(lift[name]) < 1e-6 * (1 if "force" not in name else 1e9)


def test_static_gain_of_the_actuators(params, sys):
    """A front-and-rear force pair F lifts the car body by F/K2 relative to the bogies."""
    dc = ct.dcgain(sys)
    k2 = params.vehicle.secondary.stiffness
    stroke = dc[sys.output_labels.index("secondary1_stroke")]
    assert stroke[4] + stroke[5] == pytest.approx(1.0 / k2, rel=1e-6)
    # The pair reacts on the bogies: no net load on the track at rest.
    force = dc[sys.output_labels.index("contact1_force")]
    assert abs(force[4] + force[5]) < 1e-9


def test_acceleration_output_agrees_with_differentiated_velocity(sys):
    omega = np.array([3.0, 30.0, 300.0])
    resp = ct.frequency_response(sys, omega)
    acc = resp.complex[sys.output_labels.index("carbody_acc_z")]
    vel = resp.complex[sys.output_labels.index("carbody_vel_z")]
    np.testing.assert_allclose(acc, 1j * omega * vel, rtol=1e-8)


@pytest.mark.parametrize("bogie", ["bogie1", "bogie2"])
def test_bogie_acceleration_is_the_twice_differentiated_displacement(sys, bogie):
    """``a(j w) = -w^2 z(j w)`` from every input (track and actuators): the equation of motion
    of the lumped bogie, its mass, stiffness, damping and force rows, against the kinematics."""
    omega = np.array([3.0, 30.0, 100.0])  # rad/s: around the bogie modes (the sum of large
    # stiffness and inertia terms loses digits far above them)
    resp = ct.frequency_response(sys, omega)
    acc = resp.complex[sys.output_labels.index(f"{bogie}_acc_z")]
    disp = resp.complex[sys.output_labels.index(f"{bogie}_z")]
    scale = np.max(np.abs(acc), axis=-1, keepdims=True)  # per input, over the frequencies
    np.testing.assert_allclose(acc / scale, -(omega**2) * disp / scale, rtol=0, atol=1e-6)


def test_bounce_pitch_inputs_use_the_mixer(model, sys):
    mixed = linearize(model, actuators="bounce_pitch")
    assert mixed.input_labels[4:] == ["actuator_u1", "actuator_u2"]
    via_mixer = ct.interconnect(
        [sys, actuator_mixer()],
        inplist=["actuator_u1", "actuator_u2"],
        outlist=["carbody_z", "carbody_pitch"],
        check_unused=False,
    )
    np.testing.assert_allclose(
        ct.dcgain(via_mixer), ct.dcgain(mixed)[[0, 3]][:, 4:], rtol=1e-8, atol=1e-15
    )
    np.testing.assert_array_equal(actuator_mixer().D, [[1, 1], [1, -1]])


def test_selected_outputs_and_bad_names(model):
    small = linearize(model, outputs=["carbody.acc_z", "carbody_acc_pitch"])
    assert small.output_labels == ["carbody_acc_z", "carbody_acc_pitch"]
    with pytest.raises(ParameterError, match=r"unknown output 'carbody.jerk'"):
        linearize(model, outputs=["carbody.jerk"])
    with pytest.raises(ParameterError, match=r"`actuators` must be"):
        linearize(model, actuators="u1")
    assert canonical_name("contact1_force", ["contact1.force"]) == "contact1.force"


def test_sparse_frequency_response_equals_the_dense_statespace(model, sys):
    omega = np.geomspace(1.0, 3000.0, 25)
    fast = frequency_response(model, omega)
    dense = ct.frequency_response(sys, omega)
    scale = np.abs(dense.complex).max(axis=2, keepdims=True)
    # The dense path solves (j w I - A) with A = -M^-1 K formed explicitly: its round-off near
    # the lightly damped rail modes reaches ~1e-7 of the largest entry; the sparse path does not
    # form M^-1 K.
    np.testing.assert_allclose(fast.complex / scale, dense.complex / scale, atol=1e-6)
    assert fast.input_labels == sys.input_labels and fast.output_labels == sys.output_labels


def test_wheelbase_filtering_is_the_sum_of_delayed_inputs(model):
    speed = 7.5
    omega = np.geomspace(0.5, 200.0, 40)
    per_wheel = frequency_response(
        model,
        omega,
        inputs=[f"contact{i}.irregularity" for i in range(1, 5)],
        outputs=["carbody.acc_z"],
    )
    profile = frequency_response(
        model, omega, inputs=["track.profile"], outputs=["carbody.acc_z"], speed=speed
    )
    tau = wheel_delays(model, speed)
    l1, l2 = model.params.vehicle.bogie_semi_spacing, model.params.vehicle.wheelset_semi_spacing
    assert tau == pytest.approx([0, 2 * l2 / speed, 2 * l1 / speed, 2 * (l1 + l2) / speed])
    expected = sum(per_wheel.complex[0, i] * np.exp(-1j * omega * tau[i]) for i in range(4))
    np.testing.assert_allclose(np.asarray(profile.complex).ravel(), expected, rtol=1e-10)
    # The car-body bounce filter has zeros where the bogie spacing is a whole number of
    # half wavelengths out of phase: |H| dips at f = V (2k+1) / (4 l1).
    with pytest.raises(ParameterError, match=r"needs `speed`"):
        frequency_response(model, omega, inputs=["track.profile"])
    with pytest.raises(ParameterError, match=r"`omega` must be"):
        frequency_response(model, [-1.0])


def test_carbody_end_accelerations_closed_form(params, model):
    """The rigid car body: a point at x accelerates by z'' + x theta''. With only the car-body
    pitch displaced by theta0 (everything else at rest) the two secondary springs at x = +-l1
    give theta'' = -2 k2 l1^2 theta0 / I_c and no bounce, so the ends (x = +-L/2 = +-5 m on
    the preset's 10 m body) accelerate by +-(L/2) theta''; a bounce z0 alone gives
    z'' = -2 k2 z0 / m_c, the same at every point; a front actuator force F (feedthrough)
    gives F / m_c + x l1 F / I_c."""
    v = params.vehicle
    half, l1, k2 = v.carbody_half_length, v.bogie_semi_spacing, v.secondary.stiffness
    m_c, i_c = v.carbody.mass, v.carbody.pitch_inertia
    assert half == 5.0  # the preset's car body: 10 m
    names = ["carbody.acc_z", "carbody.acc_pitch", "carbody.acc_front", "carbody.acc_rear",
             "carbody.acc_front_end", "carbody.acc_rear_end"]  # fmt: skip
    sys = linearize(model, outputs=names)
    c, d = np.asarray(sys.C), np.asarray(sys.D)
    x = np.zeros(sys.nstates)
    x[model.dof_index("carbody.pitch")] = 1e-3
    theta_dd = -2.0 * k2 * l1**2 * 1e-3 / i_c
    np.testing.assert_allclose(
        c @ x, [0.0, theta_dd, l1 * theta_dd, -l1 * theta_dd, half * theta_dd, -half * theta_dd],
        rtol=1e-9, atol=1e-12 * abs(theta_dd),
    )  # fmt: skip
    x[:] = 0.0
    x[model.dof_index("carbody.z")] = 1e-3
    z_dd = -2.0 * k2 * 1e-3 / m_c
    np.testing.assert_allclose(c @ x, [z_dd, 0.0, z_dd, z_dd, z_dd, z_dd], rtol=1e-9, atol=1e-15)
    front = d[:, sys.input_labels.index("actuator_front")]
    np.testing.assert_allclose(
        front,
        [1 / m_c, l1 / i_c, *(1 / m_c + pos * l1 / i_c for pos in (l1, -l1, half, -half))],
        rtol=1e-9,
    )


def test_refined_peak_of_a_single_oscillator_closed_form():
    """``|H| = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2)``, ``r = f / f_n``, peaks at
    ``r = sqrt(1 - 2 zeta^2)`` with ``1 / (2 zeta sqrt(1 - zeta^2))``; a coarse grid refined
    finds it, a band that excludes it gives its edge's largest value, an empty band NaN."""
    from rrvctl.frequency import refined_peak

    grid = np.geomspace(0.1, 100.0, 60)  # 12 % steps
    zeta = 0.05
    f_n = np.sqrt(grid[30] * grid[31] / (1 - 2 * zeta**2))  # the peak half-way between two

    def mag(f):
        r = np.asarray(f) / f_n
        return 1.0 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)

    peak, at = refined_peak(mag, grid, mag(grid), (0.1, 100.0))
    assert peak == pytest.approx(1 / (2 * zeta * np.sqrt(1 - zeta**2)), rel=1e-4)
    assert at == pytest.approx(f_n * np.sqrt(1 - 2 * zeta**2), rel=1e-3)
    assert mag(grid).max() < 0.9 * peak  # what the grid alone would say
    low, at_low = refined_peak(mag, grid, mag(grid), (0.1, 2.0))  # below the resonance
    assert at_low <= 2.0 and low == pytest.approx(mag(grid[grid <= 2.0]).max(), rel=1e-12)
    assert np.isnan(refined_peak(mag, grid, mag(grid), (200.0, 300.0))[0])
