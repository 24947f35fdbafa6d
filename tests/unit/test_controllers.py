"""Controllers: PID algebra, discretisation, mixing, closed loops, skyhook, LQR, the protocol.

Findings recorded here (default preset ``talebitooti2017_road_rail``, an estimate):
the paper's Table 2 gains destabilise the bounce loop of our vehicle, on the rigid and on the
elastic track (a pair near 4.5 +- 26.6j rad/s, 4.2 Hz, growth e^(4.5 t)); the pitch loop alone
is stable. In the time domain a 1 s run over the dip still completes, a 3 s run diverges.
"""

import json
from functools import partial

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.signal as ss
from scipy.optimize import linear_sum_assignment

from rrvctl.controllers import (
    DEFAULT_LQR_WEIGHTS,
    LQR_MEASUREMENTS,
    PAPER_GAINS,
    PID,
    LQRSuspension,
    PIDGains,
    PIDSuspension,
    Skyhook,
    closed_loop,
    lqr_suspension,
)
from rrvctl.exceptions import ParameterError
from rrvctl.excitation import CosineDip
from rrvctl.linear import linearize
from rrvctl.model import build_model
from rrvctl.parameters import replace_path
from rrvctl.simulate import Controller, signal_names, simulate
from rrvctl.stability import classify_stability

from ..conftest import linear_ideal_run

S_POINTS = np.array([0.3j, 1.0 + 2.0j, 10.0j, -5.0 + 50.0j, 300.0j, 2.0])
GAIN_CASES = [
    (2.0e5, 3.0e6, 1.5e4),  # full PID
    (2.0e5, 0.0, 1.5e4),  # PD
    (2.0e5, 3.0e6, 0.0),  # PI
    (2.0e5, 0.0, 0.0),  # P
]
DIP = CosineDip()
# A PID that keeps our vehicle stable (bounce pole -0.21 rad/s on the rigid track).
MODERATE = {"u1": (2e5, 1e5, 2e4), "u2": (1e6, 5e5, 1e5)}


@pytest.fixture(scope="module")
def plant(model):
    return linearize(model)


@pytest.fixture(scope="module")
def rigid_plant(rigid_model):
    return linearize(rigid_model)


def assert_same_poles(actual, desired, rtol):
    """Pole sets equal up to ordering: nearest pairs, ``|a - d| <= rtol |d|``."""
    actual, desired = np.asarray(actual), np.asarray(desired)
    assert actual.shape == desired.shape
    rows, cols = linear_sum_assignment(np.abs(actual[:, None] - desired[None, :]))
    np.testing.assert_allclose(actual[rows], desired[cols], rtol=rtol)


def bounce_frf(sys, output, freq):
    """Response of ``output`` to the same irregularity under all four wheels, at ``freq`` [Hz]."""
    o = sys.output_labels.index(output)
    cols = [sys.input_labels.index(f"contact{i}_irregularity") for i in range(1, 5)]
    b, d = sys.B[:, cols].sum(axis=1), sys.D[o, cols].sum()
    eye = np.eye(sys.nstates)
    return np.array([sys.C[o] @ np.linalg.solve(2j * np.pi * f * eye - sys.A, b) + d for f in freq])


# --------------------------------------------------------------------------------------------
# one PID channel


@pytest.mark.parametrize("gains", GAIN_CASES)
def test_pid_transfer_function_and_state_space(gains):
    kp, ki, kd = gains
    tau = 2e-3
    pid = PID(PIDGains(kp, ki, kd), derivative_time_constant=tau)
    expected = kp + ki / S_POINTS + kd * S_POINTS / (tau * S_POINTS + 1)
    tf = pid.transfer_function(inputs="e", outputs="u", name="c")
    np.testing.assert_allclose([complex(tf(s)) for s in S_POINTS], expected, rtol=1e-12)
    assert tf.input_labels == ["e"] and tf.output_labels == ["u"] and tf.name == "c"
    sys = pid.state_space(inputs="carbody_z", outputs="u1")
    assert sys.nstates == (ki > 0) + (kd > 0)  # a zero gain drops its state
    assert sys.input_labels == ["carbody_z"] and sys.output_labels == ["u1"]
    resp = np.array([complex(np.squeeze(sys(s))) for s in S_POINTS])
    np.testing.assert_allclose(resp, expected, rtol=1e-10)


def test_pid_discretize_is_the_exact_zoh():
    kp, ki, kd, tau, dt = 2.0e5, 3.0e6, 1.5e4, 1e-3, 2.5e-4
    pid = PID((kp, ki, kd), derivative_time_constant=tau)
    a, b, c, d = pid.discretize(dt)
    sys = pid.state_space()
    ref = ss.cont2discrete((sys.A, sys.B, sys.C, sys.D), dt, method="zoh")
    for mine, theirs in zip((a, b, c, d), ref[:4], strict=True):
        np.testing.assert_allclose(mine, theirs, rtol=1e-12, atol=1e-15)
    # closed form: integrator (1, dt), filter (e^-dt/tau, 1 - e^-dt/tau) in the Notes' scaling
    decay = np.exp(-dt / tau)
    np.testing.assert_allclose(np.diag(a), [1.0, decay], rtol=1e-12)
    np.testing.assert_allclose(b.ravel(), [dt, 1.0 - decay], rtol=1e-12)

    # For a step the ZOH is exact: u(t) = kp + ki t + (kd/tau) e^(-t/tau) at the samples.
    x = np.zeros(2)
    out = []
    for _ in range(40):
        out.append((c @ x + d[:, 0]).item())
        x = a @ x + b[:, 0]
    t = np.arange(40) * dt
    np.testing.assert_allclose(out, kp + ki * t + kd / tau * np.exp(-t / tau), rtol=1e-10)


# --------------------------------------------------------------------------------------------
# the paper's suspension: mixing, sign, protocol


def test_suspension_mixing_and_sign():
    kp1, kp2 = 3.0e5, 7.0e5
    pid = PIDSuspension.from_gains(u1=(kp1, 0.0, 0.0), u2=(kp2, 0.0, 0.0))
    a, b, c, d = pid.discretize(1e-3)
    assert a.shape == (0, 0) and b.shape == (0, 2) and c.shape == (2, 0)
    z, pitch = 0.01, -0.002
    np.testing.assert_allclose(
        d @ [z, pitch], [-kp1 * z - kp2 * pitch, -kp1 * z + kp2 * pitch], rtol=1e-14
    )
    # with dynamics: a step on carbody.z alone drives front and rear with -(bounce PID step)
    full = PIDSuspension.from_gains(**PAPER_GAINS)
    dt = 1e-4
    a, b, c, d = full.discretize(dt)
    a1, b1, c1, d1 = full.bounce.discretize(dt)
    assert a.shape == (4, 4)
    x, x1 = np.zeros(4), np.zeros(2)
    for _ in range(20):
        u = c @ x + d @ [1.0, 0.0]
        u1 = (c1 @ x1 + d1[:, 0]).item()
        np.testing.assert_allclose(u, [-u1, -u1], rtol=1e-12)
        x, x1 = a @ x + b @ [1.0, 0.0], a1 @ x1 + b1[:, 0]


@pytest.mark.parametrize(
    ("measured", "expected"),
    [
        ("displacement", ("carbody.z", "carbody.pitch")),
        ("velocity", ("carbody.vel_z", "carbody.vel_pitch")),
        ("acceleration", ("carbody.acc_z", "carbody.acc_pitch")),
    ],
)
def test_protocol_and_measurements(model, measured, expected):
    pid = PIDSuspension.from_gains(**PAPER_GAINS, measured=measured, force_limit=5e4)
    assert isinstance(pid, Controller)
    assert pid.measurements == expected
    assert set(expected) <= set(signal_names(model))
    info = json.loads(json.dumps(pid.describe()))
    assert info["kind"] == "pid" and info["u1"]["ki"] == 68314788.0
    assert info["force_limit_N"] == 5e4
    system = pid.controller_system()
    assert system.input_labels == [m.replace(".", "_") for m in expected]
    assert system.output_labels == ["actuator_front", "actuator_rear"]


def test_controller_system_matches_discretize_and_adds_the_lag():
    pid = PIDSuspension.from_gains(**MODERATE)
    sys = pid.controller_system()
    ref = ss.cont2discrete((sys.A, sys.B, sys.C, sys.D), 1e-3, method="zoh")
    for mine, theirs in zip(pid.discretize(1e-3), ref[:4], strict=True):
        np.testing.assert_allclose(mine, theirs, rtol=1e-12, atol=1e-12)
    tau_a = 0.02
    lagged = PIDSuspension.from_gains(**MODERATE, actuator_time_constant=tau_a)
    lsys = lagged.controller_system()
    assert lsys.nstates == sys.nstates + 2 and not np.any(lsys.D)
    s = 3.0 + 4.0j
    np.testing.assert_allclose(lsys(s), sys(s) / (tau_a * s + 1), rtol=1e-12)


# --------------------------------------------------------------------------------------------
# closed loops


def toy_plant():
    """Decoupled mass-spring-damper in bounce and pitch; force (front + rear)/2 = u1 on the
    mass, moment (front - rear)/2 = u2."""
    m, c, k = 1000.0, 2000.0, 4.0e4
    inertia, c_t, k_t = 500.0, 1000.0, 3.0e4
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2, :] = [-k / m, 0.0, -c / m, 0.0]
    a[3, :] = [0.0, -k_t / inertia, 0.0, -c_t / inertia]
    b = np.zeros((4, 3))
    b[2] = [k / m, 0.5 / m, 0.5 / m]
    b[3] = [0.0, 0.5 / inertia, -0.5 / inertia]
    plant = ct.ss(
        a,
        b,
        np.eye(4)[:2],
        np.zeros((2, 3)),
        inputs=["road", "actuator_front", "actuator_rear"],
        outputs=["carbody_z", "carbody_pitch"],
        states=["z", "pitch", "vel_z", "vel_pitch"],
        name="toy",
    )
    return plant, (m, c, k), (inertia, c_t, k_t)


@pytest.mark.parametrize("ki", [0.0, 2.0e5])
def test_closed_loop_poles_of_a_mass_on_a_spring(ki):
    """PD: m s^2 + (c + kd) s + (k + kp); PID: m s^3 + (c + kd) s^2 + (k + kp) s + ki. The
    derivative filters add far poles near -1/tau, left out of the comparison."""
    plant, (m, c, k), (inertia, c_t, k_t) = toy_plant()
    g1, g2 = (6.0e4, ki, 3.0e3), (5.0e4, 0.5 * ki, 2.0e3)
    tau = 1e-5
    pid = PIDSuspension.from_gains(u1=g1, u2=g2, derivative_time_constant=tau)
    loop = closed_loop(plant, pid)
    assert loop.nstates == 4 + pid.controller_system().nstates
    assert loop.input_labels == ["road"]
    assert loop.output_labels == ["carbody_z", "carbody_pitch", "actuator_front", "actuator_rear"]
    poles = loop.poles()
    slow = poles[np.abs(poles) < 0.1 / tau]
    assert np.all(np.abs(poles[np.abs(poles) >= 0.1 / tau] + 1 / tau) < 0.1 / tau)
    expected = []
    for (mass, damp, stiff), (kp, ki_, kd) in (((m, c, k), g1), ((inertia, c_t, k_t), g2)):
        poly = [mass, damp + kd, stiff + kp] + ([ki_] if ki_ else [])
        expected.extend(np.roots(poly))
    assert_same_poles(slow, expected, rtol=1e-3)


def test_paper_gains_closed_loop_on_the_rigid_track(rigid_model, rigid_plant):
    """PAPER_GAINS on the rigid-track vehicle: 20 + 4 states, poles equal to A_cl assembled
    by hand. Finding: unstable (a pair near 4.48 +- 26.6j); see the next test."""
    pid = PIDSuspension.from_gains(**PAPER_GAINS)
    loop = closed_loop(rigid_plant, pid)
    assert loop.nstates == 24
    assert loop.input_labels == [f"contact{i}_irregularity" for i in range(1, 5)]
    assert loop.output_labels == [*rigid_plant.output_labels, "actuator_front", "actuator_rear"]
    poles = loop.poles()
    assert np.all(np.isfinite(poles))
    # by hand: x_c' = A_c x_c + B_c y, u = C_c x_c + D_c y with y = (carbody.z, carbody.pitch)
    sysc = pid.controller_system()
    out = rigid_plant.output_labels
    c_y = rigid_plant.C[[out.index("carbody_z"), out.index("carbody_pitch")]]
    b_u = rigid_plant.B[:, 4:]
    a_cl = np.block([[rigid_plant.A + b_u @ sysc.D @ c_y, b_u @ sysc.C], [sysc.B @ c_y, sysc.A]])
    assert_same_poles(poles, np.linalg.eigvals(a_cl), rtol=1e-8)


def test_finding_paper_gains_destabilise_the_bounce_of_our_estimated_vehicle(params):
    """The bounce PID of Table 2 on the estimated 10 000 kg (per rail) car body: too much
    integral action at the 4.2 Hz crossover. It is stable on a car body lighter than about
    3 400 kg per rail, or with ki(u1) below about 0.29 of the paper's value."""
    from ..validation.test_analytic_references import Hand, _pid_loop

    rigid = linearize(build_model(params, track="rigid"))
    poles = closed_loop(rigid, PIDSuspension.from_gains(**PAPER_GAINS)).poles()
    worst = poles[np.argmax(poles.real)]
    assert worst.real == pytest.approx(4.48, abs=0.05)
    assert abs(worst.imag) == pytest.approx(26.6, abs=0.2)
    # the same pole from the hand-built bounce chain with the PID (closed form of the loop)
    g = PAPER_GAINS["u1"]
    hand = np.linalg.eigvals(_pid_loop(*Hand.of(params).bounce(), (g.kp, g.ki, g.kd), 1e-3))
    hand_worst = hand[np.argmax(hand.real)]
    assert worst.real == pytest.approx(hand_worst.real, rel=1e-9)
    assert abs(worst.imag) == pytest.approx(abs(hand_worst.imag), rel=1e-9)
    pitch_only = PIDSuspension.from_gains(u1=(0.0, 0.0, 0.0), u2=PAPER_GAINS["u2"])
    assert classify_stability(closed_loop(rigid, pitch_only)).kind == "stable"
    light = replace_path(params, "vehicle.carbody.mass", 3000.0)
    light_plant = linearize(build_model(light, track="rigid"))
    light_loop = closed_loop(light_plant, PIDSuspension.from_gains(**PAPER_GAINS))
    assert classify_stability(light_loop).kind == "stable"


def test_paper_gains_in_the_time_domain(model):
    """The coupled model with the paper's PID in the paper's loop (ideal actuator): the 1 s run
    of the brief completes (the instability has grown ~90-fold but not yet past the bound), a
    3 s run diverges."""
    pid = PIDSuspension.from_gains(**PAPER_GAINS)
    run = partial(simulate, model, DIP, speed=7.5, controller=pid, actuator="ideal")
    short = run(duration=1.0)
    assert short.success
    assert short.provenance["controller"]["kind"] == "pid"
    assert short.provenance["actuator"] == "ideal"
    long = run(duration=3.0, raise_on_failure=False)
    assert not long.success and "diverged" in long.message


def test_simulator_with_pid_matches_the_closed_loop_statespace(model, plant):
    """Linear-contact Newmark with the discretised PID against forced_response of
    closed_loop(): same model and controller, up to the one-step hold of the command. The
    difference is first order in dt (halving dt halves it: 0.26 % of the peak acceleration and
    1.5 % of the peak force at 5e-5 s); the force is the larger one because the derivative
    path's high-frequency gain kd/tau sees the hold as a delay."""
    pid = PIDSuspension.from_gains(**MODERATE)
    dt, duration = 5e-5, 1.0
    loop = closed_loop(plant, pid, outputs=["carbody.acc_z", "actuator.front"])
    # closed_loop() is the continuous ideal-actuator loop
    run, timepts, eta = linear_ideal_run(model, DIP, pid, dt=dt, duration=duration)
    ref = ct.forced_response(loop, timepts, eta)
    acc, force = ref.outputs
    np.testing.assert_allclose(run["carbody.acc_z"], acc, atol=5e-3 * np.abs(acc).max())
    np.testing.assert_allclose(run["actuator.front"], force, atol=3e-2 * np.abs(force).max())


# --------------------------------------------------------------------------------------------
# skyhook


def test_skyhook_damps_the_bounce_resonance(model, plant):
    sky = Skyhook(c_bounce=3.0e4, c_pitch=1.0e5)
    assert isinstance(sky, Controller)
    loop = closed_loop(plant, sky)
    assert loop.nstates == plant.nstates
    freq = np.linspace(0.5, 2.0, 61)  # around the 1.1 Hz bounce mode
    passive = np.abs(bounce_frf(plant, "carbody_acc_z", freq)).max()
    active = np.abs(bounce_frf(loop, "carbody_acc_z", freq)).max()
    assert active < 0.5 * passive  # 69 vs 160 (m/s^2)/m
    a, b, c, d = sky.discretize(1e-4)
    assert a.shape == (0, 0) and b.shape == (0, 2) and c.shape == (2, 0)
    np.testing.assert_allclose(d, [[-3.0e4, -1.0e5], [-3.0e4, 1.0e5]], rtol=1e-15)
    lagged = closed_loop(plant, Skyhook(3.0e4, 1.0e5, actuator_time_constant=0.01))
    assert lagged.nstates == plant.nstates + 2


def test_skyhook_lowers_the_acceleration_in_the_time_domain(model):
    """On an ideal force (the preset's 10 Hz servo and delay cost the ideal skyhook most of
    its gain on this dip: :func:`rrvctl.baselines.complementary_skyhook` is the buildable
    one)."""
    sky = Skyhook(c_bounce=3.0e4, c_pitch=1.0e5, force_limit=2.0e4)
    active = simulate(model, DIP, speed=7.5, duration=3.0, controller=sky, actuator="ideal")
    passive = simulate(model, DIP, speed=7.5, duration=3.0)
    assert active.rms["carbody.acc_z"] < 0.95 * passive.rms["carbody.acc_z"]
    assert active.peak["actuator.front"] <= 2.0e4 * (1 + 1e-12)
    assert active.provenance["controller"]["kind"] == "skyhook"


# --------------------------------------------------------------------------------------------
# LQR


def test_lqr_on_the_rigid_track_is_stable_and_isolates_the_car_body(plant, rigid_plant):
    lqr = lqr_suspension(rigid_plant)
    assert isinstance(lqr, Controller) and lqr.measurements == LQR_MEASUREMENTS
    assert lqr.gain.shape == (2, 8)
    design = lqr.design
    assert design.state_gain.shape == (2, 20)
    assert design.poles.real.max() < 0 and design.output_feedback_poles.real.max() < 0
    assert design.projection_residual < 0.05
    assert design.q_weights == dict(DEFAULT_LQR_WEIGHTS)
    loop = closed_loop(rigid_plant, lqr)  # the stroke rates are derived outputs
    assert_same_poles(loop.poles(), design.output_feedback_poles, rtol=1e-8)
    freq = np.logspace(np.log10(0.3), np.log10(30.0), 120)
    passive = np.abs(bounce_frf(rigid_plant, "carbody_acc_z", freq)).max()
    active = np.abs(bounce_frf(loop, "carbody_acc_z", freq)).max()
    assert active < 0.1 * passive  # 1.8 vs 184 (m/s^2)/m

    def h2(sys):
        o = sys.output_labels.index("carbody_acc_z")
        b = sys.B[:, :4]
        gram = sla.solve_continuous_lyapunov(sys.A, -b @ b.T)
        return float(np.sqrt(sys.C[o] @ gram @ sys.C[o]))

    assert h2(loop) < 0.1 * h2(rigid_plant)
    # the same gains on the coupled model: no pole beyond the imaginary axis; only the rail's
    # undamped pinned-pinned modes sit on it (the passive model has them too)
    stability = classify_stability(closed_loop(plant, lqr))
    assert stability.kind == "marginal"
    assert stability.marginal and all(p.freq_hz > 1000.0 for p in stability.marginal)
    assert json.loads(json.dumps(lqr.describe()))["kind"] == "lqr"


def test_lqr_runs_in_the_simulator(model, rigid_plant):
    lqr = lqr_suspension(rigid_plant)
    active = simulate(model, DIP, speed=7.5, duration=1.5, controller=lqr, actuator="ideal")
    passive = simulate(model, DIP, speed=7.5, duration=1.5)
    assert active.rms["carbody.acc_z"] < 0.2 * passive.rms["carbody.acc_z"]


# --------------------------------------------------------------------------------------------
# validation


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: PIDGains(-1.0, 0.0, 0.0), r"`PIDGains.kp` must be >= 0 \[N/unit\]; got -1"),
        (lambda: PIDGains(0.0, float("nan"), 0.0), r"`PIDGains.ki` must be finite"),
        (lambda: PIDGains(0.0, 0.0, "1"), r"`PIDGains.kd` must be a number; got '1'"),
        (lambda: PID((1.0, 0.0, 0.0), 0.0), r"`PID.derivative_time_constant` must be > 0 \[s\]"),
        (lambda: PID((1.0, 0.0)), r"`PID.gains` must be PIDGains or a \(kp, ki, kd\) triple"),
        (
            lambda: PIDSuspension.from_gains(**PAPER_GAINS, measured="jerk"),
            r"`PIDSuspension.measured` must be one of displacement, velocity, acceleration; "
            r"got 'jerk'",
        ),
        (
            lambda: PIDSuspension.from_gains(**PAPER_GAINS, force_limit=0.0),
            r"`PIDSuspension.force_limit` must be > 0 \[N\]; got 0",
        ),
        (
            lambda: PIDSuspension(bounce=(1.0, 0.0, 0.0), pitch=PID((1.0, 0.0, 0.0))),
            r"`PIDSuspension.bounce` must be a PID",
        ),
        (lambda: PIDSuspension.from_gains(u1=(1, 2), u2=(1, 2, 3)), r"`u1` must be PIDGains"),
        (lambda: Skyhook(-1.0, 0.0), r"`Skyhook.c_bounce` must be >= 0 \[N s/m\]; got -1"),
        (
            lambda: Skyhook(1.0, 1.0, actuator_time_constant=-0.1),
            r"`Skyhook.actuator_time_constant` must be > 0 \[s\]; got -0.1",
        ),
        (lambda: Skyhook(1.0, 1.0).discretize(0.0), r"`dt` must be > 0 \[s\]; got 0"),
        (lambda: PID((1.0, 1.0, 1.0)).discretize(-1e-3), r"`dt` must be > 0 \[s\]"),
        (
            lambda: LQRSuspension(gain=np.zeros((2, 3)), measurements=("carbody.z",)),
            r"`LQRSuspension.gain` must be a finite \(2, 1\) array",
        ),
    ],
)
def test_bad_parameters(make, match):
    with pytest.raises(ParameterError, match=match):
        make()


def test_bad_loops_and_designs(model, rigid_plant):
    accel = PIDSuspension.from_gains(**MODERATE, measured="acceleration")
    with pytest.raises(ParameterError, match=r"algebraic loop: .*\(`actuator_time_constant`\)"):
        closed_loop(rigid_plant, accel)
    lagged = PIDSuspension.from_gains(
        **MODERATE, measured="acceleration", actuator_time_constant=1e-2
    )
    assert closed_loop(rigid_plant, lagged).nstates == 20 + 4 + 2
    bounce_pitch = linearize(model, actuators="bounce_pitch")
    with pytest.raises(ParameterError, match=r"must have the actuator inputs actuator_front"):
        closed_loop(bounce_pitch, Skyhook(1e4, 1e4))
    with pytest.raises(ParameterError, match=r"`controller` must provide controller_system"):
        closed_loop(rigid_plant, object())
    with pytest.raises(ParameterError, match=r"unknown output 'carbody.jerk'"):
        closed_loop(rigid_plant, Skyhook(1e4, 1e4), outputs=["carbody.jerk"])
    only_z = linearize(model, outputs=["carbody.z"])
    with pytest.raises(ParameterError, match=r"measurement 'carbody.pitch' is neither an output"):
        closed_loop(only_z, PIDSuspension.from_gains(**MODERATE))
    with pytest.raises(ParameterError, match=r"`q_weights` key 'carbody.jerk' is not an output"):
        lqr_suspension(rigid_plant, q_weights={"carbody.jerk": 1.0})
    with pytest.raises(ParameterError, match=r"'carbody.acc_z' has feedthrough from the actuator"):
        lqr_suspension(rigid_plant, measurements=["carbody.acc_z", "carbody.z"])
    with pytest.raises(ParameterError, match=r"`r_weight` must be > 0"):
        lqr_suspension(rigid_plant, r_weight=0.0)
