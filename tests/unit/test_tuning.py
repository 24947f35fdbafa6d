"""The paper's tuning problem and the GA tuning of the PID suspension."""

import json
import re
from dataclasses import replace

import numpy as np
import pytest

from rrvctl.controllers import PAPER_GAINS, PIDGains
from rrvctl.exceptions import ParameterError
from rrvctl.excitation import surface_irregularity
from rrvctl.tuning import GASettings
from rrvctl.tuning.problem import TuningProblem, reduced_plant
from rrvctl.tuning.tune import TuneSettings, _wheel_midpoints, tune

GAINS = [
    PIDGains(1e5, 1e4, 1e4),
    PIDGains(1e6, 1e5, 3e4),
    PIDGains(0.0, 0.0, 0.0),
    PIDGains(1e7, 1e6, 1e5),
]
SMALL = TuneSettings(ga=GASettings(population_size=8, generations=4, mutation="adaptive_feasible"))


@pytest.fixture(scope="module")
def plants(model):
    return {f: reduced_plant(model, dt=1e-3, f_max=f) for f in (100.0, None)}


@pytest.fixture(scope="module")
def eta(model):
    return _wheel_midpoints(model, surface_irregularity(), 7.5, 1e-3, 3.0)


@pytest.mark.parametrize("channel", ["u1", "u2"])
def test_reduced_cost_within_one_percent_of_full_order(plants, eta, channel):
    """The GA evaluates on the reduced plant; the sampled full-order closed loop (508 states)
    is the reference. Measured: 1e-5 relative or better."""
    for gains in GAINS:
        reduced = TuningProblem(plant=plants[100.0], eta=eta, channel=channel).cost_of(gains)
        full = TuningProblem(plant=plants[None], eta=eta, channel=channel).cost_of(gains)
        assert reduced == pytest.approx(full, rel=0.01)
        assert reduced < 1.0


@pytest.mark.parametrize("plant_kind", ["modal", "modal with servo", "full order"])
def test_reduced_loop_is_python_controls_sampled_feedback(model, params, plants, eta, plant_kind):
    """The GA's loop against the same closed loop assembled by hand and run by
    ``control.forced_response``: the tridiagonal band of the modes (and the dense columns of
    the servo's states, or the dense full-order matrix), the four wheel inputs, the
    controller and the outputs. Measured: 4e-14 of each signal's peak or less; with a wrong
    neighbour in the band the loop diverges, with a wheel input swapped it is off by the
    signal's own size."""
    import control as ct

    from rrvctl.tuning.problem import closed_loop_response

    plant = {
        "modal": plants[100.0],
        "modal with servo": reduced_plant(model, dt=1e-3, f_max=100.0, actuator=params.actuator),
        "full order": plants[None],
    }[plant_kind]
    controller = TuningProblem(plant=plants[100.0], eta=eta, channel="u1").controller(GAINS[1])
    assert controller.force_limit is None  # no saturation: the loop is linear
    ac, bc, cc, dc = (np.atleast_2d(m) for m in controller.discretize(plant.dt))
    c_m, d_m = plant.c[:2], plant.d_eta[:2]
    assert not plant.d_u[:2].any()  # the measurements see no command at once
    a_cl = np.block([[plant.a + plant.b_u @ dc @ c_m, plant.b_u @ cc], [bc @ c_m, ac]])
    b_cl = np.vstack([plant.b_eta + plant.b_u @ dc @ d_m, bc @ d_m])
    c_cl = np.hstack([plant.c + plant.d_u @ dc @ c_m, plant.d_u @ cc])
    d_cl = plant.d_eta + plant.d_u @ dc @ d_m
    timepts = np.arange(eta.shape[1]) * plant.dt
    expected = ct.forced_response(ct.ss(a_cl, b_cl, c_cl, d_cl, plant.dt), timepts, eta).outputs
    out, status = closed_loop_response(plant, controller, eta)
    assert status == 0 and out.shape == expected.shape == (6, eta.shape[1])
    scale = np.max(np.abs(expected), axis=1, keepdims=True)
    assert np.max(np.abs(out - expected) / scale) < 1e-9
    measured, _ = closed_loop_response(plant, controller, eta, measured_only=True)
    np.testing.assert_array_equal(measured, out[:2])


def test_wheel_inputs_at_the_sample_midpoints_converge_at_second_order(model):
    """The GA's plant holds each wheel input over a sample; taken at the interval's midpoint
    the held value is the interval's mean to second order, so the 1 ms loop matches the
    same loop at 0.1 ms: car-body displacements within 6e-6 of their peaks, accelerations
    1.1e-3 (measured). Taken at the interval's start, the inputs lag by half a sample:
    3.7e-3 and 1.7e-2."""
    from rrvctl.tuning.problem import closed_loop_response

    out = {}
    for dt in (1e-3, 1e-4):
        plant = reduced_plant(model, dt=dt, f_max=100.0)
        eta = _wheel_midpoints(model, surface_irregularity(), 7.5, dt, 2.0)
        out[dt], status = closed_loop_response(plant, None, eta)
        assert status == 0
    coarse, fine = out[1e-3][:4], out[1e-4][:4, ::10]  # no actuator force: passive
    error = np.max(np.abs(coarse - fine), axis=1) / np.max(np.abs(fine), axis=1)
    assert np.all(error[:2] < 1e-4), error  # carbody.z, carbody.pitch
    assert np.all(error[2:4] < 5e-3), error  # carbody.acc_z, carbody.acc_pitch


def test_unstable_gains_get_the_finite_penalty(plants, eta):
    """The paper's Table 2 gains destabilise the bounce loop of the estimated road-rail vehicle
    (a 4.2 Hz pole pair in the right half plane): the GA sees the penalty, never a crash."""
    problem = TuningProblem(plant=plants[100.0], eta=eta, channel="u1")
    assert problem.spectral_radius(PAPER_GAINS["u1"]) > 1.0
    assert problem.cost_of(PAPER_GAINS["u1"]) == problem.penalty
    assert np.isfinite(problem.penalty)
    x = np.log10([PAPER_GAINS["u1"].kp, PAPER_GAINS["u1"].ki, PAPER_GAINS["u1"].kd])
    assert problem(x) == problem.penalty


def test_cost_definition(plants, eta):
    """CF = max|e| + int |e| dt with e = -carbody.z; the signed form integrates e itself."""
    problem = TuningProblem(plant=plants[100.0], eta=eta, channel="u1")
    gains = GAINS[1]
    out, status = problem.response(gains)
    e = -out[0]
    assert status == 0
    assert problem.cost_of(gains) == pytest.approx(np.max(np.abs(e)) + np.sum(np.abs(e)) * 1e-3)
    signed = replace(problem, integral="signed")
    assert signed.cost_of(gains) == pytest.approx(np.max(np.abs(e)) + np.sum(e) * 1e-3)
    with pytest.raises(ParameterError, match=r"`channel` must be one of u1, u2"):
        replace(problem, channel="u3")


def test_tune_is_seeded_and_serial_equals_parallel(params):
    serial = tune(params, settings=SMALL, seed=3, check=False)
    again = tune(params, settings=SMALL, seed=3, check=False)
    parallel = tune(params, settings=SMALL, seed=3, workers=2, check=False)
    other = tune(params, settings=SMALL, seed=4, check=False)
    for name in ("u1", "u2"):
        assert serial.channels[name].gains == again.channels[name].gains
        assert serial.channels[name].gains == parallel.channels[name].gains
        np.testing.assert_array_equal(
            serial.channels[name].ga.history, parallel.channels[name].ga.history
        )
    assert not np.array_equal(serial.channels["u1"].ga.history, other.channels["u1"].ga.history)
    # MATLAB: the initial population, then per generation all but the elite (1 for 8)
    assert serial.channels["u1"].ga.n_evaluations == 8 + 4 * (8 - 1)


def test_resume_from_checkpoint_gives_the_same_result(params, tmp_path):
    base = tmp_path / "run"
    first = tune(params, settings=SMALL, seed=5, checkpoint=base, check=False)
    assert (tmp_path / "run.u1.json").exists() and (tmp_path / "run.u2.json").exists()
    resumed = tune(params, settings=SMALL, seed=5, checkpoint=base, resume=True, check=False)
    for name in ("u1", "u2"):
        assert resumed.channels[name].gains == first.channels[name].gains


def test_tune_result_json_keys(params):
    result = tune(params, settings=SMALL, seed=1)
    data = json.loads(json.dumps(result.as_dict()))
    assert set(data["channels"]) == {"u1", "u2"}
    assert (data["preset"], data["track_preset"]) == (params.name, "zhai2004_ballasted_track")
    for channel in data["channels"].values():
        assert {"kp", "ki", "kd", "cost", "n_evaluations", "history"} <= set(channel)
        assert len(channel["history"]) == 4
        assert channel["history"] == sorted(channel["history"], reverse=True)
    assert set(data["reduction_pct"]) == {"carbody.acc_z", "carbody.acc_pitch"}
    assert set(data["settling_time_s"]) == {"passive", "active"}
    assert set(data["settling_time_s"]["active"]) == {"carbody.acc_z", "carbody.acc_pitch"}
    assert data["stability"]["kind"] in ("stable", "marginal")
    assert {m["label"] for m in data["stability"]["marginal_modes"]} <= {"track.rail"}
    assert data["stability"]["figure"] == data["closed_loop_max_pole_real"]
    poles = data["closed_loop_poles"]
    assert poles and all(p["imag"] >= 0 for p in poles)
    assert poles == sorted(poles, key=lambda p: p["freq_hz"])
    assert {"peak", "reduction_pct", "settling_time_s", "contact_loss_s"} <= set(
        data["nonlinear_check"]
    )
    unchecked = replace(result, evaluation={}).as_dict()  # as tune(..., check=False) returns
    assert set(unchecked) == set(data)
    for name, channel in result.channels.items():  # the line the tutorial prints
        entry = data["channels"][name]
        assert channel.summary() == (
            f"Kp {entry['kp']:.3e}  Ki {entry['ki']:.3e}  Kd {entry['kd']:.3e}  "
            f"cost {entry['cost']:.3g}  ({entry['n_evaluations']} evaluations)"
        )


def test_tune_result_json_without_the_check(params):
    """``check=False`` skips the runs on the full models: their keys stay, with the value None,
    and the rest is the checked run's."""
    result = tune(params, settings=SMALL, seed=1, check=False)
    assert result.evaluation == {}
    data = json.loads(json.dumps(result.as_dict()))
    for key in ("reduction_pct", "settling_time_s", "linear_check", "nonlinear_check"):
        assert data[key] is None
    assert set(data["channels"]) == {"u1", "u2"} and data["closed_loop_poles"]
    assert data["stability"]["kind"] in ("stable", "marginal")


def test_bad_settings():
    with pytest.raises(ParameterError, match=r"`lower` and `upper` must be 3 gains"):
        TuneSettings(lower=(1.0, 1.0, 1.0), upper=(0.5, 2.0, 2.0))
    with pytest.raises(ParameterError, match=r"`sample_time` must be > 0"):
        TuneSettings(sample_time=0.0)


@pytest.mark.parametrize(
    ("lower", "upper"),
    [
        ((1.0, 1.0, 1.0), (0.5, 2.0, 2.0)),
        ((0.0, 1.0, 1.0), (2.0, 2.0, 2.0)),
        ((1.0, 1.0), (2.0, 2.0)),
    ],
)
def test_both_formulations_check_the_gain_bounds_alike(lower, upper):
    from rrvctl.tuning.engineering import EngineeringSettings

    message = f"`lower` and `upper` must be 3 gains with 0 < lower < upper; got {lower}, {upper}"
    for settings in (TuneSettings, EngineeringSettings):
        with pytest.raises(ParameterError, match=re.escape(message) + "$"):
            settings(lower=lower, upper=upper)


class _Run:
    """A simulation result reduced to what PassiveActive reads."""

    def __init__(self, time, signals, peak, contact="linear", contact_loss_s=None):
        self.time, self.signals, self.peak = np.asarray(time), signals, peak
        self.provenance, self.contact_loss_s = {"contact": contact}, contact_loss_s

    def __getitem__(self, name):
        return self.signals[name]


def _hand_runs(contact):
    """Straight ramps to zero over 1 s: ``a (1 - t)`` leaves the band ``b`` at ``1 - b / a``."""
    t = [0.0, 1.0]
    passive = _Run(
        t,
        {"carbody.acc_z": np.array([0.1, 0.0]), "carbody.acc_pitch": np.array([0.01, 0.0])},
        {"carbody.acc_z": 0.1, "carbody.acc_pitch": 0.01},
        contact,
        [0.0, 0.02, 0.0, 0.0],
    )
    active = _Run(
        t,
        {"carbody.acc_z": np.array([-0.05, 0.0]), "carbody.acc_pitch": np.array([0.004, 0.0])},
        {
            "carbody.acc_z": 0.05,
            "carbody.acc_pitch": 0.004,
            "actuator.front": 900.0,
            "actuator.rear": 400.0,
        },
        contact,
        [0.0, 0.0, 0.01, 0.0],
    )
    return passive, active


def test_passive_active_measures_of_hand_made_runs():
    """Peaks as given, reductions 100 (P - A) / P, last exits from the paper's bands (0.02 m/s^2
    and 0.002 rad/s^2) of straight ramps, the active run's force peaks and contact losses."""
    from rrvctl.tuning.tune import PassiveActive

    compared = PassiveActive(*_hand_runs("nonlinear"))
    assert compared.peaks() == {
        "passive": {"carbody.acc_z": 0.1, "carbody.acc_pitch": 0.01},
        "active": {"carbody.acc_z": 0.05, "carbody.acc_pitch": 0.004},
    }
    reduction = compared.reduction_pct()
    assert reduction["carbody.acc_z"] == pytest.approx(50.0, rel=1e-12)
    assert reduction["carbody.acc_pitch"] == pytest.approx(60.0, rel=1e-12)
    settling = compared.settling_time_s()
    assert settling["passive"]["carbody.acc_z"] == pytest.approx(1 - 0.02 / 0.1, rel=1e-12)
    assert settling["passive"]["carbody.acc_pitch"] == pytest.approx(1 - 0.002 / 0.01, rel=1e-12)
    assert settling["active"]["carbody.acc_z"] == pytest.approx(1 - 0.02 / 0.05, rel=1e-12)
    assert settling["active"]["carbody.acc_pitch"] == pytest.approx(1 - 0.002 / 0.004, rel=1e-12)
    data = compared.as_dict()
    assert data["actuator_peak_n"] == {"front": 900.0, "rear": 400.0}
    assert data["contact_loss_s"] == [0.0, 0.0, 0.01, 0.0]  # the active run's
    assert PassiveActive(*_hand_runs("linear")).as_dict()["contact_loss_s"] is None


def test_pole_table_is_in_hertz_with_the_damping_ratio():
    """A pole ``-3 + 4j`` rad/s: ``|p| / 2 pi`` = 0.796 Hz, damping ``-Re p / |p|`` = 0.6; an
    undamped one at 1.5 Hz: damping 0."""
    from rrvctl.tuning.tune import TuneResult

    poles = (complex(-3.0, 4.0), complex(0.0, 2 * np.pi * 1.5))
    result = TuneResult(
        channels={},
        controller=None,
        closed_loop_max_pole_real=0.0,
        closed_loop_poles=poles,
        evaluation={},
        settings=TuneSettings(),
        seed=0,
        preset="hand",
    )
    table = result.as_dict()["closed_loop_poles"]
    assert [p["real"] for p in table] == [-3.0, 0.0]
    np.testing.assert_allclose([p["freq_hz"] for p in table], [5 / (2 * np.pi), 1.5], rtol=1e-14)
    np.testing.assert_allclose([p["damping_ratio"] for p in table], [0.6, 0.0], atol=1e-15)


def test_build_problem_carries_the_settings(model):
    """The problem the GA sees has the settings' integral form, filter, lag, saturation,
    search space and penalty, the channel and the held gains."""
    from rrvctl.tuning.tune import _plant_and_inputs, build_problem

    settings = TuneSettings(
        duration=0.1,
        integral="signed",
        derivative_time_constant=2e-3,
        actuator_time_constant=5e-3,
        force_limit=1500.0,
        log_space=False,
        ga=GASettings(penalty=123.0),
    )
    plant, eta = _plant_and_inputs(model, surface_irregularity(), settings)
    assert plant.actuator.order == 1 and plant.actuator.time_constant == pytest.approx(5e-3)
    problem = build_problem(plant, eta, "u2", GAINS[1], settings)
    assert (problem.channel, problem.fixed, problem.integral) == ("u2", GAINS[1], "signed")
    assert problem.derivative_time_constant == 2e-3 and problem.actuator_time_constant == 5e-3
    assert problem.force_limit == 1500.0 and problem.log_space is False
    assert problem.penalty == 123.0
    controller = problem.controller(GAINS[0])  # u2 tuned: the held gains on bounce
    assert (controller.bounce.gains, controller.pitch.gains) == (GAINS[1], GAINS[0])
    assert controller.pitch.derivative_time_constant == 2e-3 and controller.force_limit == 1500.0


@pytest.fixture
def no_full_model_checks(monkeypatch):
    """Skip tune's closing analyses on the full model (poles, stability, loop report)."""
    from types import SimpleNamespace

    import rrvctl.tuning.tune as module

    monkeypatch.setattr(module, "_closed_loop_poles", lambda model, controller: np.zeros(0))
    monkeypatch.setattr(
        module, "_closed_loop_stability", lambda model, controller: SimpleNamespace(figure=0.0)
    )
    monkeypatch.setattr(module, "_paper_report", lambda *args: ({}, None))


def test_the_tuned_controller_holds_the_fixed_gains_not_sequential(
    params, model, no_full_model_checks
):
    """``u2`` tuned alone with ``sequential=False`` and ``u1`` fixed: the search holds the fixed
    ``u1`` gains (under a force limit the cost depends on them), and the tuned controller has
    the fixed gains on bounce, the tuned ones on pitch and the settings' filter and limit."""
    from rrvctl.tuning.tune import _plant_and_inputs, build_problem

    settings = replace(
        TuneSettings(ga=GASettings(population_size=4, generations=1, mutation="adaptive_feasible")),
        sequential=False,
        force_limit=1000.0,
        derivative_time_constant=2e-3,
    )
    fixed = GAINS[3]
    result = tune(params, channels=["u2"], settings=settings, fixed={"u1": fixed}, check=False)
    tuned = result.channels["u2"]
    controller = result.controller
    assert controller.bounce.gains == fixed and controller.pitch.gains == tuned.gains
    assert controller.force_limit == 1000.0
    assert controller.bounce.derivative_time_constant == 2e-3
    assert controller.pitch.derivative_time_constant == 2e-3
    plant, eta = _plant_and_inputs(model, surface_irregularity(), settings)
    held = build_problem(plant, eta, "u2", fixed, settings).cost_of(tuned.gains)
    free = build_problem(plant, eta, "u2", None, settings).cost_of(tuned.gains)
    assert tuned.cost == pytest.approx(held, rel=1e-9)
    assert abs(free - held) > 1e-3 * held  # the force limit couples the channels


def test_resume_runs_a_channel_whose_checkpoint_is_missing(params, tmp_path, no_full_model_checks):
    """Resuming needs the first channel's checkpoint only: a later channel without one (the
    interrupted run had not reached it) is run afresh."""
    settings = TuneSettings(
        ga=GASettings(population_size=4, generations=1, mutation="adaptive_feasible")
    )
    base = tmp_path / "run"
    first = tune(params, channels=["u1"], settings=settings, seed=2, checkpoint=base, check=False)
    assert not (tmp_path / "run.u2.json").exists()
    resumed = tune(params, settings=settings, seed=2, checkpoint=base, resume=True, check=False)
    assert resumed.channels["u1"].gains == first.channels["u1"].gains
    assert (tmp_path / "run.u2.json").exists() and set(resumed.channels) == {"u1", "u2"}


def test_finite_json_writes_every_non_finite_float_as_null():
    from rrvctl.tuning.result import finite_json

    value = {"gm": float("inf"), "pm": [1.5, np.nan, (-np.inf, np.float64(2.0))], "n": 3}
    assert finite_json(value) == {"gm": None, "pm": [1.5, None, [None, 2.0]], "n": 3}
    assert json.dumps(finite_json(value), allow_nan=False)  # strict JSON
