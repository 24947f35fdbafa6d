"""The time-domain simulator: equilibrium, linear vs StateSpace, controller loop, results."""

import dataclasses
import json

import control as ct
import numpy as np
import pytest

from rrvctl import digital
from rrvctl.controllers import PAPER_GAINS, PIDSuspension
from rrvctl.exceptions import ParameterError, SimulationError
from rrvctl.excitation import CosineDip, WheelFlat
from rrvctl.linear import linearize
from rrvctl.parameters import to_dict
from rrvctl.simulate import INTEGRATORS, SimulationResult, core, simulate, simulate_both

from ..conftest import linear_ideal_run

DIP = CosineDip(length=1.0, depth=0.005, start=1.0)


class SkyhookTest:
    """Front = rear = -c * carbody.vel_z: the smallest controller the protocol allows."""

    measurements = ("carbody.vel_z",)
    force_limit = None
    actuator_time_constant = None

    def __init__(self, c):
        self.c = c

    def discretize(self, dt):
        return np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((2, 0)), -self.c * np.ones((2, 1))

    def describe(self):
        return {"kind": "skyhook_test", "c": self.c}


@pytest.mark.parametrize("integrator", sorted(INTEGRATORS))
@pytest.mark.parametrize("track", ["rigid", "elastic"])
def test_zero_excitation_stays_at_equilibrium(params, model, rigid_model, integrator, track):
    m = rigid_model if track == "rigid" else model
    dt = 1e-5 if integrator == "zhai" else 1e-4
    result = simulate(m, None, speed=7.5, duration=0.02, integrator=integrator, dt=dt)
    assert result.success
    for name in ("carbody.z", "carbody.acc_z", "bogie1.pitch", "wheelset1.z", "secondary1.stroke"):
        assert result.peak[name] < 1e-12, name
    loads = m.equilibrium.wheel_loads
    for w in range(4):
        np.testing.assert_allclose(result[f"contact{w + 1}.force"], loads[w], rtol=1e-9)
    assert result.contact_loss_s == [0.0] * 4


def test_linear_run_is_the_statespace(model):
    """Newmark on the linearised contact against python-control's forced_response of
    linearize(): the same model, so only the integration error remains (O(dt^2); 2e-5 s
    gives ~1e-7 on the car body and ~1e-4 on the contact force)."""
    dt, duration = 2e-5, 0.3
    sys = linearize(model, outputs=["carbody.acc_z", "contact1.force", "secondary1.stroke"])
    timepts = np.arange(round(duration / dt) + 1) * dt
    eta = DIP.wheel_inputs(timepts, 7.5, model.params.vehicle.wheel_positions)
    ref = ct.forced_response(sys, timepts, np.vstack([eta, np.zeros((2, timepts.size))]))
    run = simulate(model, DIP, speed=7.5, duration=duration, dt=dt, contact="linear")
    acc, force, stroke = ref.outputs
    np.testing.assert_allclose(run["carbody.acc_z"], acc, atol=1e-5 * np.abs(acc).max())
    dynamic = run["contact1.force"] - model.equilibrium.wheel_loads[0]
    np.testing.assert_allclose(dynamic, force, atol=1e-3 * np.abs(force).max())
    np.testing.assert_allclose(run["secondary1.stroke"], stroke, atol=1e-5 * np.abs(stroke).max())


def test_linear_run_from_a_raised_rail_is_the_statespace(rigid_model):
    """A rail 10 um higher everywhere from t = 0: the wheels start pushed into their springs,
    the initial acceleration ``M^-1 (-B^T dP)`` throws the wheelsets up, and the run follows
    python-control's forced response of the same step (measured: 4.6e-4 of the contact
    force's peak, 2.3e-4 of the car body's; with the initial acceleration's sign flipped,
    1.3e-2 and 6.5e-3)."""
    from rrvctl.excitation import MeasuredProfile

    raised = MeasuredProfile(np.array([-40.0, 40.0]), np.array([1e-5, 1e-5]))
    dt, duration = 1e-5, 0.05
    sys = linearize(rigid_model, outputs=["carbody.acc_z", "contact1.force"])
    timepts = np.arange(round(duration / dt) + 1) * dt
    eta = raised.wheel_inputs(timepts, 7.5, rigid_model.params.vehicle.wheel_positions)
    ref = ct.forced_response(sys, timepts, np.vstack([eta, np.zeros((2, timepts.size))]))
    run = simulate(rigid_model, raised, speed=7.5, duration=duration, dt=dt, contact="linear")
    acc, force = ref.outputs
    dynamic = run["contact1.force"] - rigid_model.equilibrium.wheel_loads[0]
    np.testing.assert_allclose(dynamic, force, atol=3e-3 * np.abs(force).max())
    np.testing.assert_allclose(run["carbody.acc_z"], acc, atol=2e-3 * np.abs(acc).max())


def test_controller_in_the_loop_matches_the_closed_loop_statespace(model):
    """Skyhook force on the car body, sign and loop checked against A + B K C; the simulator
    holds the command for one step (zero-order hold), an O(dt) difference."""
    c, dt, duration = 4e4, 2e-5, 2.0
    controller = SkyhookTest(c)
    sys = linearize(model, outputs=["carbody.acc_z", "carbody.vel_z"])
    gain = np.zeros((6, 2))
    gain[4:, 1] = -c  # actuator inputs <- vel_z output
    # vel_z has no feedthrough, so u = gain y closes the loop without an algebraic loop; the
    # actuator force reaches the car-body acceleration directly (D).
    closed = ct.ss(sys.A + sys.B @ gain @ sys.C, sys.B, sys.C + sys.D @ gain @ sys.C, sys.D)
    # the loop A + B K C: an ideal force
    run, timepts, eta = linear_ideal_run(model, DIP, controller, dt=dt, duration=duration)
    ref = ct.forced_response(closed, timepts, np.vstack([eta, np.zeros((2, timepts.size))]))
    acc = ref.outputs[0]
    np.testing.assert_allclose(run["carbody.acc_z"], acc, atol=2e-3 * np.abs(acc).max())
    np.testing.assert_allclose(
        run["actuator.front"],
        -c * run["carbody.vel_z"],
        atol=1e-3 * c * np.abs(run["carbody.vel_z"]).max() + 1e-9,
    )
    passive = simulate(model, DIP, speed=7.5, duration=duration, dt=dt, contact="linear")
    assert run.rms["carbody.vel_z"] < passive.rms["carbody.vel_z"]
    assert run.provenance["controller"] == {"kind": "skyhook_test", "c": c}


@pytest.mark.parametrize(
    ("y", "first"),
    [
        ([0.0, 0.5, -1.0], -1),  # at the limit is within it
        ([0.0, np.nan, 0.0], 1),
        ([0.0, 0.5, -np.inf], 2),
        ([0.0, -1.5, np.nan], 1),  # the first of two
    ],
)
def test_the_divergence_check_finds_the_first_dof_beyond_the_limit_or_not_finite(y, first):
    from rrvctl.simulate import _kernels

    assert _kernels._diverged(np.array(y), 1.0) == first


def test_divergence_raises_with_time_and_signal(model):
    unstable = SkyhookTest(-5e6)  # negative damping of the car body
    with pytest.raises(SimulationError, match=r"diverged at t = [0-9.]+ s: \S+ left"):
        simulate(model, DIP, speed=7.5, duration=5.0, controller=unstable, actuator="ideal")
    result = simulate(
        model,
        DIP,
        speed=7.5,
        duration=5.0,
        controller=unstable,
        actuator="ideal",
        raise_on_failure=False,
    )
    assert not result.success and "diverged" in result.message
    assert np.all(np.isfinite(result["carbody.z"]))


def test_loss_of_contact_is_recorded(model):
    flat = WheelFlat(length=0.06, wheel=1, shape="new", wheel_radius=0.42, start=0.3)
    result = simulate(model, flat, speed=20.0, duration=0.1)
    assert result.contact_loss_s[0] > 0 and result.contact_loss_s[1:] == [0.0] * 3
    start, end = result.contact_loss[0][0]
    assert 0.3 / 20.0 < start < end < 0.1
    assert sum(e - s for s, e in result.contact_loss[0]) == pytest.approx(
        result.contact_loss_s[0], abs=2 * result.provenance["dt_s"]
    )
    assert result.peak["contact1.force"] > 2 * model.equilibrium.wheel_loads[0]


def test_results_export_and_provenance(model, tmp_path):
    pair = simulate_both(model, DIP, speed=7.5, duration=0.2)
    result = pair["nonlinear"]
    prov = result.provenance
    assert prov["preset"] == model.params.name and prov["integrator"] == "newmark"
    assert prov["excitation"]["kind"] == "dip" and prov["contact"] == "nonlinear"
    assert prov["version"] and prov["dt_s"] > 0
    loaded = SimulationResult.from_npz(result.to_npz(tmp_path / "run.npz"))
    np.testing.assert_array_equal(loaded["carbody.acc_z"], result["carbody.acc_z"])
    assert loaded.provenance == json.loads(json.dumps(prov))
    csv_path = result.to_csv(tmp_path / "run.csv")
    lines = csv_path.read_text().splitlines()
    assert lines[0].startswith("# rrvctl") and lines[1].startswith("time,carbody.z")
    assert len(lines) == 2 + result.time.size
    summary = result.summary(["carbody.acc_z"])
    assert set(summary) >= {"peak", "rms", "contact_loss_s"}
    assert "contact_loss_s" not in pair["linear"].summary()
    with pytest.raises(ParameterError, match=r"unknown signal 'carbody.jerk'"):
        result["carbody.jerk"]


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": -1.0}, r"`speed` must be > 0"),
        ({"duration": 0.0}, r"`duration` must be > 0"),
        ({"contact": "soft"}, r"`contact` must be one of nonlinear, linear"),
        ({"integrator": "euler"}, r"`integrator` must be one of newmark, zhai, solve_ivp"),
        ({"dt": float("nan")}, r"`dt` must be > 0"),
        ({"integrator": "zhai", "dt": 1e-4}, r"above the stability limit .* 2/omega_max = "),
        ({"output_dt": 1.5e-4, "dt": 1e-4}, r"`output_dt` must be a multiple of `dt`"),
    ],
)
def test_bad_arguments(model, kwargs, match):
    args = {"speed": 7.5, "duration": 0.01, **kwargs}
    with pytest.raises(ParameterError, match=match):
        simulate(model, DIP, **args)


def test_recording_interval(model):
    result = simulate(model, DIP, speed=7.5, duration=0.1, dt=1e-4, output_dt=1e-3)
    assert result.time.size == 101
    assert result.time[1] == pytest.approx(1e-3)


FLAT = WheelFlat(length=0.06, wheel=1, shape="new", wheel_radius=0.42, start=0.3)
CHUNKED_CASES = {
    "newmark-passive-dip": {"excitation": DIP, "duration": 0.3, "dt": 1e-4, "output_dt": 3e-4},
    "zhai-passive-dip": {"excitation": DIP, "duration": 0.08, "integrator": "zhai"},
    "newmark-pid-dip": {
        "excitation": DIP,
        "duration": 0.3,
        "dt": 1e-4,
        "output_dt": 3e-4,
        "controller": PIDSuspension.from_gains(
            **PAPER_GAINS, force_limit=2e3, actuator_time_constant=5e-3, sample_time=1e-3
        ),
    },
    "zhai-pid-dip": {
        "excitation": DIP,
        "duration": 0.08,
        "integrator": "zhai",
        "controller": PIDSuspension.from_gains(**PAPER_GAINS, actuator_time_constant=5e-3),
    },
    "newmark-ideal-pid-dip": {  # a step of force at each sample: the restart across chunks
        "excitation": DIP,
        "duration": 0.3,
        "controller": PIDSuspension.from_gains(**PAPER_GAINS, sample_time=1e-3),
        "actuator": "ideal",
    },
    "zhai-ideal-pid-dip": {
        "excitation": CosineDip(length=0.5, depth=0.005, start=0.1),  # there at 13 ms
        "duration": 0.08,
        "integrator": "zhai",
        "controller": PIDSuspension.from_gains(**PAPER_GAINS, sample_time=1e-3),
        "actuator": "ideal",
    },
    "newmark-flat": {"excitation": FLAT, "speed": 20.0, "duration": 0.1},
    "zhai-flat": {"excitation": FLAT, "speed": 20.0, "duration": 0.1, "integrator": "zhai"},
    "newmark-diverges": {
        "excitation": DIP,
        "duration": 5.0,
        "controller": SkyhookTest(-5e6),
        "actuator": "ideal",
    },
}


@pytest.mark.parametrize("case", sorted(CHUNKED_CASES))
def test_chunked_run_is_bit_identical_to_one_call(model, monkeypatch, case):
    """The kernels stream the wheel inputs in chunks of CHUNK_STEPS steps, carrying their whole
    state: small chunks (97 steps, not a multiple of the record or controller interval; on the
    flat, a size that ends a chunk inside a loss of contact) give the one-call run exactly
    (the same operations in the same order): every signal, peak, rms, contact loss and the
    failure."""
    kwargs = {"speed": 7.5, "raise_on_failure": False, **CHUNKED_CASES[case]}
    excitation = kwargs.pop("excitation")
    monkeypatch.setattr(core, "CHUNK_STEPS", 10**9)
    whole = simulate(model, excitation, **kwargs)
    dt = whole.provenance["dt_s"]
    chunk = 97
    if excitation is FLAT:
        first, last = (round(t / dt) for t in whole.contact_loss[0][0])
        chunk = (first + last) // 2
        assert first < chunk < last
    assert chunk < kwargs["duration"] / dt / 3
    monkeypatch.setattr(core, "CHUNK_STEPS", chunk)
    chunked = simulate(model, excitation, **kwargs)
    assert (chunked.success, chunked.message) == (whole.success, whole.message)
    assert np.array_equal(chunked.time, whole.time)
    assert list(chunked.signals) == list(whole.signals)
    for name, values in whole.signals.items():
        assert np.array_equal(chunked[name], values), name
    assert chunked.peak == whole.peak and chunked.rms == whole.rms
    assert chunked.contact_loss == whole.contact_loss
    assert chunked.contact_loss_s == whole.contact_loss_s
    if case.endswith("diverges"):
        assert not whole.success and "diverged" in whole.message
        t_fail = float(whole.message.split("t = ")[1].split(" s")[0])
        assert t_fail / dt > 3 * chunk  # fails in a later chunk


def test_recorded_carbody_end_accelerations_are_the_rigid_body_points(params, model):
    """The simulator's rows of ``carbody.acc_front_end`` / ``acc_rear_end``: a pure pitch
    acceleration theta'' gives +-(L/2) theta'' (L = 10 m), a pure bounce the same at both
    ends; above the bogies +-l1 theta''."""
    from rrvctl.simulate.core import _signal_rows, signal_names

    names, rows = _signal_rows(model)
    assert {"carbody.acc_front_end", "carbody.acc_rear_end"} <= set(signal_names(model))
    n = model.n_dof
    rows = rows.toarray()
    for dof, expected in (
        ("carbody.pitch", {"_front_end": 5.0, "_rear_end": -5.0, "_front": 3.0, "_rear": -3.0}),
        ("carbody.z", {"_front_end": 1.0, "_rear_end": 1.0, "_front": 1.0, "_rear": 1.0}),
    ):
        state = np.zeros(3 * n)
        state[2 * n + model.dof_index(dof)] = 1.0  # the acceleration block
        for suffix, value in expected.items():
            assert rows[names.index(f"carbody.acc{suffix}")] @ state == pytest.approx(value)
    assert params.vehicle.carbody_half_length == 5.0


def test_actuator_of_a_controlled_run(rigid_model):
    """``actuator="ideal"`` is the paper's ideal force (said so in the provenance); a given
    actuator samples a controller without a sample time at the actuator's, so the run is the
    loop :mod:`rrvctl.digital` analyses; anything else is refused, naming the parameter."""
    from rrvctl.controllers import Skyhook

    sky = Skyhook(3e4, 1e5)
    kw = {"speed": 7.5, "duration": 0.2, "contact": "linear", "controller": sky}
    ideal = simulate(rigid_model, DIP, actuator="ideal", **kw)
    assert ideal.provenance["actuator"] == "ideal"
    assert ideal.provenance["controller"]["sample_time_s"] is None
    real = simulate(rigid_model, DIP, actuator=rigid_model.params.actuator, **kw)
    assert real.provenance["actuator"]["bandwidth_hz"] == rigid_model.params.actuator.bandwidth_hz
    assert real.provenance["controller"]["sample_time_s"] == rigid_model.params.actuator.sample_time
    # a controller on a clock of its own: the recorded actuator is on it, as in the analyses
    slow = dataclasses.replace(sky, sample_time=2e-3)
    own = simulate(rigid_model, DIP, **{**kw, "controller": slow})
    assert own.provenance["controller"]["sample_time_s"] == 2e-3
    assert own.provenance["actuator"]["sample_time"] == 2e-3
    actuator, _ = digital.loop_actuator(rigid_model, slow)
    assert own.provenance["actuator"] == to_dict(actuator)
    with pytest.raises(ParameterError, match=r"`actuator` must be ActuatorParameters, 'ideal'"):
        simulate(rigid_model, DIP, actuator="real", **kw)
