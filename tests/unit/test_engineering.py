"""The engineering formulation: its fast evaluation against the generic sampled-loop path, the
margins of the exported controller against python-control alone, the GA's constraint
handling and counting, the paper's gains with a lag reported unstable, and the design's
must-shows (slow)."""

import dataclasses
import json
import re

import control as ct
import numpy as np
import pytest

from rrvctl.cli import main
from rrvctl.controllers import PIDGains, PIDSuspension
from rrvctl.digital import closed_loop_matrices, sampled_margins
from rrvctl.exceptions import ParameterError
from rrvctl.excitation import RandomProfile
from rrvctl.linear import linearize
from rrvctl.model import build_model
from rrvctl.parameters import scale_carbody_mass
from rrvctl.presets import load_preset
from rrvctl.stochastic import spectral_response
from rrvctl.tuning.engineering import (
    CHECK_STAGES,
    COMFORT_SIGNALS,
    ENGINEERING_BOUNDS,
    INFEASIBLE,
    UNSTABLE,
    EngineeringProblem,
    EngineeringSettings,
    _run_seed,
    design_plant,
    engineering_controller,
    infeasible_cost,
    loop_report,
    scaled_plants,
    tune_engineering,
)
from rrvctl.tuning.ga import GASettings, run_ga
from rrvctl.tuning.tune import TuneSettings, _paper_report

U1 = PIDGains(2.0e5, 3.0e3, 5.0e3)  # a design near the GA's optimum (skyhook ~2e5 N s/m)
U2 = PIDGains(6.0e5, 5.0e4, 1.0e4)


@pytest.fixture(scope="module")
def setup(model):
    # the random-track constraints and the margins (the vertical curves and the disk margin:
    # their own tests)
    settings = EngineeringSettings(alignment=None, disk_margin_db=None)
    plant, passive = design_plant(model, settings)
    problem = EngineeringProblem(
        plant, settings, wheel_positions=model.params.vehicle.wheel_positions, channel="u2",
        fixed=U1, passive=passive,
    )  # fmt: skip
    return settings, plant, passive, problem


def test_fast_closed_loop_is_the_digital_one(setup):
    _, plant, _, problem = setup
    ctrl = problem.controller(U1, U2)
    fast = problem.closed_loop(*problem.basis.matrices(U1, U2))
    generic = closed_loop_matrices(plant, ctrl, outputs=problem._rows)
    for mine, ref in zip(fast, generic, strict=True):
        # two assemblies through BLAS: equal to round-off, whose last bits depend on the build
        np.testing.assert_allclose(mine, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))


def test_sensor_bias_budget_fast_path_is_the_generic_one(setup, model):
    """The GA's steady stroke and force for the accelerometer bias equal
    :func:`measurement_bias_response`, which equals the steady state of the loop driven by a
    constant on its noise inputs (a unit noise level: the same additive measurement error),
    reached in the time domain; the report checks it and names it when it fails."""
    import dataclasses

    from rrvctl.digital import measurement_bias_response

    settings, plant, passive, problem = setup
    ctrl = problem.controller(U1, U2)
    a, _, c, _ = problem.closed_loop(*problem.basis.matrices(U1, U2))
    matrices = problem.basis.matrices(U1, U2)
    stroke, force = problem.bias_steady(a, c, matrices[1], matrices[3])
    names = ("secondary1.stroke", "secondary2.stroke", "actuator.front", "actuator.rear")
    gain = measurement_bias_response(plant, ctrl, names)
    worst = np.abs(gain).sum(axis=1) * settings.accelerometer_bias
    assert stroke == pytest.approx(max(worst[:2]), rel=1e-9)
    assert force == pytest.approx(max(worst[2:]), rel=1e-9)
    assert force > 10.0  # the PID's integral acts on the bias: a real steady force

    rows = [plant.output_index(n) for n in names]
    d = plant.d.copy()
    d[:, 4:8] = 0.0
    d[[0, 1], [4, 5]] = 1.0  # a unit error added to each accelerometer's sample
    big = dataclasses.replace(plant, system=ct.ss(plant.a, plant.b, plant.c, d, plant.dt))
    a_n, b_n, c_n, d_n = closed_loop_matrices(big, ctrl, inputs=[4, 5], outputs=rows)
    x = np.zeros(a_n.shape[0])
    for _ in range(40_000):  # 40 s at 1 kHz: the slowest closed-loop pole has settled
        x = a_n @ x + b_n @ np.array([1.0, 0.0])
    settled = c_n @ x + d_n @ np.array([1.0, 0.0])
    np.testing.assert_allclose(settled, gain[:, 0], rtol=1e-3, atol=1e-6 * np.abs(gain).max())

    report = loop_report(
        plant, ctrl, settings=dataclasses.replace(settings, bias_fraction=0.5 * force / 1e4),
        wheel_positions=model.params.vehicle.wheel_positions, passive=passive,
    )  # fmt: skip
    assert report["sensor_bias"]["steady_force_n"] == pytest.approx(force, rel=1e-9)
    assert report["checks"]["bias_force"] is False and report["feasible"] is False
    assert report["advice"][0].startswith("bias_")  # what to change, named
    # the GA sees it too: over the budget, the candidate is infeasible at the stroke and
    # force stage
    tight = EngineeringProblem(
        plant, dataclasses.replace(settings, bias_fraction=0.5 * force / 1e4),
        wheel_positions=model.params.vehicle.wheel_positions, channel="u2", fixed=U1,
        passive=passive,
    )  # fmt: skip
    ev = tight.evaluate(U1, U2)
    assert ev.violations["bias_force"] == pytest.approx(1.0, rel=1e-6)  # twice the budget
    assert ev.cost >= INFEASIBLE
    assert problem.evaluate(U1, U2).violations["bias_force"] < 0.0  # within the default


def test_fast_margins_match_the_exact_sampled_margins(setup):
    _, plant, _, problem = setup
    fast = problem.fast_margins(*problem.basis.matrices(U1, U2), active=(U1, U2))
    exact = sampled_margins(plant, problem.controller(U1, U2))
    for ch in ("u1", "u2"):
        assert fast[ch][0] == pytest.approx(exact[ch]["gain_margin_db"], abs=0.05)
        assert fast[ch][1] == pytest.approx(exact[ch]["phase_margin_deg"], abs=0.2)


def test_fast_margins_of_cross_coupled_channels_are_the_exact_ones(setup):
    """Each channel's loop is broken with the other closed: with a controller that couples
    the channels (each command mixed with 40 % of the other's) the other loop enters, and
    the GA's margins stay python-control's exact sampled margins (0.05 dB, 0.2 deg). The
    symmetric vehicle's PID alone is diagonal and cannot show this."""
    _, plant, _, problem = setup
    ac, bc, cc, dc = problem.basis.matrices(U1, U2)
    mix = np.array([[1.0, 0.4], [0.4, 1.0]])
    ctrl = problem.controller(U1, U2)
    sys = ctrl.system
    coupled = dataclasses.replace(
        ctrl,
        system=ct.ss(ac, bc, mix @ cc, mix @ dc, sys.dt, inputs=sys.input_labels,
                     outputs=sys.output_labels),
    )  # fmt: skip
    exact = sampled_margins(plant, coupled)
    fast = problem.fast_margins(ac, bc, mix @ cc, mix @ dc, active=(U1, U2))
    plain = sampled_margins(plant, ctrl)
    for ch in ("u1", "u2"):
        assert abs(exact[ch]["phase_margin_deg"] - plain[ch]["phase_margin_deg"]) > 5.0
        assert fast[ch][0] == pytest.approx(exact[ch]["gain_margin_db"], abs=0.05)
        assert fast[ch][1] == pytest.approx(exact[ch]["phase_margin_deg"], abs=0.2)


def test_tolerance_plants_share_one_reduction_per_mass_and_are_the_sampled_plants(model):
    """Each point of the tolerance set is :func:`sampled_plant` of its car body, servo and
    delay, to the bit, though the modal reduction is made once per car-body mass."""
    from rrvctl.digital import sampled_plant
    from rrvctl.parameters import scale_carbody_mass
    from rrvctl.tuning.engineering import tolerance_key, tolerance_plants

    settings = EngineeringSettings(tolerance_mass_scales=(0.8, 1.0), tolerance_servo_scales=(0.7,))
    plants = tolerance_plants(model, settings)
    act = model.params.actuator
    for m, w, d in settings.tolerance_points:
        ref = sampled_plant(
            model if m == 1.0 else build_model(scale_carbody_mass(model.params, m)),
            actuator=dataclasses.replace(
                act, bandwidth_hz=act.bandwidth_hz * w,
                computation_delay_samples=act.computation_delay_samples + d,
            ),
            sensors=settings.sensors, f_max=settings.f_max,
        )  # fmt: skip
        got = plants[tolerance_key(m, w, d)]
        for name in ("a", "b", "c", "d"):
            np.testing.assert_array_equal(getattr(got, name), getattr(ref, name))
        assert got.dt == ref.dt and got.actuator == ref.actuator


def test_the_nonlinear_confirmation_is_the_same_on_two_threads(setup, model):
    """The hump runs of :func:`confirm_nonlinear` side by side on two threads give the rows of
    the one-thread run, to the bit (each run its own arrays; the kernel releases the GIL)."""
    from rrvctl.tuning.engineering import confirm_nonlinear

    *_, problem = setup
    settings = EngineeringSettings(speeds=(10.0, 20.0))
    one = confirm_nonlinear(model, problem.controller(U1, U2), settings)
    two = confirm_nonlinear(model, problem.controller(U1, U2), settings, workers=2)
    assert one == two
    assert [row["speed_m_per_s"] for row in two["speeds"]] == [10.0, 20.0]
    assert all(row["passive_stroke_m"] < row["stroke_m"] for row in two["speeds"])


def test_fast_margins_are_the_sizes_a_requirement_is_checked_on():
    """A crossover with 108 deg of phase lead is 72 deg from -1 (python-control: -72 deg);
    the GA's fast margins give the size, as the loop report's checks do."""
    from rrvctl.tuning.engineering import _fast_margins

    omega = np.geomspace(2 * np.pi * 1e-2, np.pi / 1e-3, 800)
    lead = 3.0 / (omega / omega[0]) ** 0.5 * np.exp(1j * np.radians(108.0))
    gm, pm = _fast_margins(lead)
    assert gm == np.inf  # the phase never reaches -180 deg
    assert pm == pytest.approx(72.0, abs=1e-9)
    assert _fast_margins(np.conj(lead))[1] == pytest.approx(72.0, abs=1e-9)  # 108 deg of lag


def _margins_one_loop(resp):
    """The fast margins of one loop written crossing by crossing (the definition that
    :func:`rrvctl.tuning.engineering._fast_margins_rows` evaluates for many loops at once)."""
    gms, pms = [], []
    for i in range(resp.size - 1):
        a, b = resp[i], resp[i + 1]
        if np.sign(a.imag) != np.sign(b.imag):
            t = a.imag / (a.imag - b.imag)
            re = a.real + t * (b.real - a.real)
            if re < 0:
                gms.append(abs(20.0 * np.log10(-re)))
        if np.sign(abs(a) - 1.0) != np.sign(abs(b) - 1.0):
            t = (abs(a) - 1.0) / (abs(a) - abs(b))
            ph0, ph1 = np.angle(a, deg=True), np.angle(b, deg=True)
            ph1 = ph0 + ((ph1 - ph0 + 180.0) % 360.0 - 180.0)
            pms.append(abs(np.remainder(ph0 + t * (ph1 - ph0), 360.0) - 180.0))
    last = resp[-1]
    if last.real < 0 and abs(last.imag) <= 1e-9 * abs(last):
        gms.append(abs(20.0 * np.log10(abs(last))))
    return min(gms, default=np.inf), min(pms, default=np.inf)


def test_fast_margins_of_many_loops_are_each_loops_own():
    """Loops with no crossing, one, several, and a -180 deg crossing at the Nyquist frequency
    itself, evaluated together: each row keeps its own smallest sizes."""
    from rrvctl.tuning.engineering import _fast_margins_rows

    theta = np.linspace(1e-3, np.pi, 600)  # an increasing grid ending at the Nyquist frequency
    z = np.exp(1j * theta)
    loops = [
        0.5 / (z - 0.2),  # no gain crossover, phase -180 deg only at the Nyquist point
        4.0 * 0.01 / (z - 0.99) / z**2,  # one crossover, crossings of the real axis
        2.0 * (z + 0.5) / (z**2 - 1.6 * z + 0.8) / z**3,  # a resonance: several crossings
        np.full(theta.size, 0.3 + 0.0j),  # constant: none
        -1.5 * z**0,  # on the negative real axis everywhere, past -1
        # the gain crossover where the phase steps from +180 to -180 deg: 0 deg of margin
        2.0 * np.exp(-theta) * np.exp(1j * (np.pi + 0.5 * (theta - np.log(2.0)))),
    ]
    resp = np.array(loops)
    gm, pm = _fast_margins_rows(resp)
    for row, loop in enumerate(loops):
        ref_gm, ref_pm = _margins_one_loop(loop)
        assert gm[row] == pytest.approx(ref_gm, rel=1e-12), row
        assert pm[row] == pytest.approx(ref_pm, rel=1e-12), row
    finite = np.isfinite(gm) & np.isfinite(pm)
    assert finite[1] and finite[2]  # the test's loops do cross
    assert gm[0] == pytest.approx(20 * np.log10(1.2 / 0.5))  # |L(-1)| = 0.5 / 1.2
    assert np.isinf(gm[3]) and np.isinf(pm[3])
    assert pm[5] < 0.1  # unwrapped across the step, not interpolated through 0 deg


def test_evaluation_agrees_with_the_loop_report(setup, model):
    settings, plant, passive, problem = setup
    ev = problem.evaluate(U1, U2)
    report = loop_report(
        plant, problem.controller(U1, U2), settings=settings,
        wheel_positions=model.params.vehicle.wheel_positions, passive=passive,
    )  # fmt: skip
    np.testing.assert_allclose(ev.stroke_3sigma, report["stroke_3sigma_m"], rtol=1e-9)
    np.testing.assert_allclose(ev.force_peak, report["force_peak_n"], rtol=1e-9)
    ratio = np.max(
        [
            np.asarray(report["comfort"]["active"][n]) / np.asarray(report["comfort"]["passive"][n])
            for n in COMFORT_SIGNALS
        ],
        axis=0,
    )
    np.testing.assert_allclose(ev.ratio, ratio, rtol=1e-9)
    assert ev.feasible == report["feasible"]


def test_violations_are_the_closed_forms_of_the_evaluation(setup, model):
    """Each violation is ``required / achieved`` less one on the quantity the evaluation
    records: the margins against 6 dB / 45 deg plus the GA's guard (0.2 dB / 1 deg, so a
    design the GA accepts keeps them after rounding), the strokes against the preset's
    50 mm, the force peak against its 10 kN."""
    settings, _, _, problem = setup
    ev = problem.evaluate(U1, U2)
    assert (settings.margin_guard_db, settings.margin_guard_deg) == (0.2, 1.0)
    for ch, (gm, pm) in ev.margins.items():
        assert ev.violations[f"{ch}.gain_margin"] == pytest.approx((6.2 - gm) / 6.2, rel=1e-12)
        assert ev.violations[f"{ch}.phase_margin"] == pytest.approx((46.0 - pm) / 46.0, rel=1e-12)
    act = model.params.actuator
    assert (act.stroke_limit, act.force_limit) == (0.05, 10e3)
    for name, values, limit in (
        ("stroke_3sigma", ev.stroke_3sigma, act.stroke_limit),
        ("stroke_quasi_static", ev.stroke_quasi_static, act.stroke_limit),
        ("force_peak", ev.force_peak, act.force_limit),
    ):
        assert ev.violations[name] == pytest.approx(np.max(values) / limit - 1.0, rel=1e-12)


def test_the_passive_reference_is_the_passive_vehicle_with_a_softened_damper(model):
    """``damper_scale`` softens the design plant's passive dampers (the active part adds to
    what is left); the comfort the ratio divides by stays that of the passive vehicle."""
    wheels = model.params.vehicle.wheel_positions
    refs = []
    for scale in (1.0, 0.5):
        settings = EngineeringSettings(alignment=None, disk_margin_db=None, damper_scale=scale)
        plant, passive = design_plant(model, settings)
        problem = EngineeringProblem(
            plant, settings, wheel_positions=wheels, channel="u2", fixed=U1, passive=passive
        )
        refs.append(problem.passive_wb)
    soft = design_plant(model, EngineeringSettings(damper_scale=0.5))[0]
    assert not np.array_equal(soft.a, design_plant(model, EngineeringSettings())[0].a)
    for name in refs[0]:
        np.testing.assert_array_equal(refs[1][name], refs[0][name])


def test_cost_sees_the_band_down_to_half_a_metre_with_the_named_wb_set(setup, model):
    """The design spectrum reaches a 0.5 m wavelength at every speed (V / 0.5 m: 10 Hz at
    5 m/s, 40 Hz at 20 m/s), where the 1.524 m fit stops at a third of it; the passive Wb
    r.m.s. grows with the band; the cost's Wb is the EN 12299 set the report names."""
    from rrvctl.comfort import en12299_wb
    from rrvctl.ridecost import _weighting_power
    from rrvctl.tuning.engineering import DESIGN_WB_Q_SET

    settings, plant, passive, problem = setup
    grid = problem.ride.grid
    for k, v in enumerate(settings.speeds):
        top = grid.freq_hz[grid.speed_index == k].max()
        assert top == pytest.approx(v / 0.5, rel=1e-9), v
    fit = EngineeringProblem(
        plant, dataclasses.replace(settings, profile=dataclasses.replace(
            settings.profile, wavelength_min=1.524)),
        wheel_positions=model.params.vehicle.wheel_positions, channel="u2", fixed=U1,
        passive=passive,
    )  # fmt: skip
    for name in COMFORT_SIGNALS:
        more = problem.passive_wb[name] / fit.passive_wb[name]
        assert np.all(more > 1.0) and more[0] > 1.05, (name, more)  # 5 m/s: 13 % more
    f = np.geomspace(0.1, 80.0, 50)
    wb = np.abs(np.asarray(en12299_wb(q_set=DESIGN_WB_Q_SET)(2j * np.pi * f)).ravel()) ** 2
    np.testing.assert_allclose(_weighting_power("wb", f), wb, rtol=1e-12)
    report = loop_report(
        plant, problem.controller(U1, U2), settings=settings,
        wheel_positions=model.params.vehicle.wheel_positions, passive=passive,
    )  # fmt: skip
    assert (report["comfort"]["weighting"], report["comfort"]["wb_q_set"]) == ("wb", "en12299")


def test_design_is_judged_at_the_car_body_ends(setup, model):
    """The signals the engineering cost judges are the car-body ends ``x = +-L/2``: their
    passive Wb r.m.s. in the loop report is the continuous spectral analysis of
    ``carbody.acc_front_end`` / ``acc_rear_end`` (within 0.2 %; the sampled modal plant is
    within 0.03 % of it), 30-55 % above the car body over the bogie centres on the preset's
    10 m body (the overhang adds pitch), and the u2 channel's ratio is that of the ends."""
    settings, plant, passive, problem = setup
    report = loop_report(
        plant, problem.controller(U1, U2), settings=settings,
        wheel_positions=model.params.vehicle.wheel_positions, passive=passive,
    )  # fmt: skip
    ends = ("carbody.acc_front_end", "carbody.acc_rear_end")
    bogies = ("carbody.acc_front", "carbody.acc_rear")
    comfort = report["comfort"]
    for s, speed in enumerate(report["speeds_m_per_s"]):
        cont = spectral_response(model, settings.profile, speed, outputs=ends + bogies)
        judged = [comfort["passive"][n][s] for n in COMFORT_SIGNALS]
        assert judged == pytest.approx([cont.rms(n, "wb") for n in ends], rel=2e-3)
        assert min(judged) > 1.25 * max(cont.rms(n, "wb") for n in bogies)
    ratio = np.max([np.divide(comfort["active"][n], comfort["passive"][n]) for n in ends], axis=0)
    np.testing.assert_allclose(problem.evaluate(U1, U2).ratio, ratio, rtol=1e-9)


def test_constraint_handling_orders_feasible_infeasible_unstable(setup):
    _, _, _, problem = setup
    good = problem.evaluate(U1, U2)
    assert good.feasible and good.cost < 1.0
    # twice the pitch skyhook: short of phase margin, still stable (the ride is not evaluated)
    strong = problem.evaluate(U1, PIDGains(1.2e6, 5.0e4, 1.0e4))
    assert INFEASIBLE < strong.cost < UNSTABLE
    assert strong.violations["u2.phase_margin"] > 0 and strong.active_wb is None
    # the good design with a 5 kN actuator: margins met, force rating violated
    small = EngineeringProblem(
        problem.plant, dataclasses.replace(problem.settings, force_limit=5e3),
        wheel_positions=problem.wheel_positions, channel="u2", fixed=U1,
    )  # fmt: skip
    weak = small.evaluate(U1, U2)
    assert INFEASIBLE < weak.cost < UNSTABLE and weak.violations["force_peak"] > 0
    assert weak.cost == pytest.approx(infeasible_cost(weak.violations["force_peak"], 1), rel=1e-12)
    # a large inertance term destabilises the sampled loop
    wild = problem.evaluate(U1, PIDGains(6.0e5, 5.0e4, 1.0e6))
    assert wild.cost >= UNSTABLE and wild.active_wb is None


def test_ga_counts_every_penalised_candidate():
    """A cost returning its own penalty is counted, not only exceptions and non-finite values."""
    seen = []

    def cost(x):
        value = 2.0 * INFEASIBLE if x[0] > 0.5 else float(x[0])
        seen.append(value >= INFEASIBLE)
        return value

    ga = run_ga(cost, [0.0], [1.0], GASettings(generations=3, penalty=INFEASIBLE), seed=1)
    assert ga.n_penalised == sum(seen) > 0
    assert ga.n_evaluations == len(seen)


def _sampled_plant_python_control(model, actuator, dt, l1, antialias_hz):
    """The plant with python-control alone: linearise, put the servo in series, mix, the
    sensors' second-order Butterworth anti-aliasing filters after the measurements, sample."""
    sys = linearize(
        model,
        actuators="bounce_pitch",
        outputs=["carbody.acc_z", "carbody.acc_pitch", "secondary1.stroke", "secondary2.stroke"],
    )
    w, zeta = 2 * np.pi * actuator.bandwidth_hz, actuator.damping_ratio
    servo = ct.tf([w**2], [1.0, 2 * zeta * w, w**2])
    mix = np.array([[1.0, 1.0], [1.0, -1.0]])
    act = ct.append(ct.ss(servo), ct.ss(servo)) * ct.ss([], [], [], mix)  # (u1, u2) -> forces
    meas = ct.ss([], [], [], np.array([[1, l1, 0, 0], [1, -l1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]))
    forces = ct.ss(
        sys.A, sys.B[:, 4:] @ np.linalg.inv(mix), sys.C, sys.D[:, 4:] @ np.linalg.inv(mix)
    )
    w_f = 2 * np.pi * antialias_hz
    aaf = ct.ss(ct.tf([w_f**2], [1.0, np.sqrt(2.0) * w_f, w_f**2]))
    cont = ct.append(aaf, aaf, aaf, aaf) * meas * forces * act
    disc = ct.sample_system(cont, dt, method="zoh")
    delay = ct.ss(np.zeros((2, 2)), np.eye(2), np.eye(2), np.zeros((2, 2)), dt)  # one sample
    return disc * delay


def test_exported_controller_margins_against_python_control_alone(setup, model):
    """Margins of the exported ``controller_ss`` (JSON) on a plant built with python-control
    from ``rrvctl.linearize`` (full order, no modal reduction), loop broken at each channel with
    the other closed, ``ct.stability_margins`` of the frequency response: >= 6 dB / 45 deg and
    within 0.05 dB / 0.2 deg of rrvctl's."""
    settings, plant, _, problem = setup
    ctrl = problem.controller(U1, U2)
    exported = json.loads(json.dumps(ctrl.as_dict()))
    k = ct.ss(*(np.array(exported[m]) for m in "ABCD"), exported["dt"])
    assert exported["inputs"] == [
        "sensor.acc_front", "sensor.acc_rear", "sensor.stroke_front", "sensor.stroke_rear",
    ]  # fmt: skip
    assert settings.sensors.antialias_hz == 200.0
    pd = _sampled_plant_python_control(
        model, plant.actuator, plant.dt, plant.l1, settings.sensors.antialias_hz
    )
    omega = np.concatenate(
        [
            np.geomspace(2 * np.pi * 0.05, 2 * np.pi * 200, 1500),
            np.linspace(2 * np.pi * 201, np.pi / plant.dt * 0.999, 300),
        ]
    )
    # the full-order plant's response by its eigendecomposition (python-control's own
    # frequency_response solves a 500-state system per frequency: minutes)
    lam, vec = np.linalg.eig(pd.A)
    z = np.exp(1j * omega * plant.dt)
    left, right = pd.C @ vec, np.linalg.solve(vec, pd.B)
    p_resp = np.einsum("ok,mk,ki->moi", left, 1.0 / (z[:, None] - lam[None, :]), right) + pd.D
    k_resp = np.transpose(k.frequency_response(omega).complex, (2, 0, 1))  # (m, 2, 4)
    g = k_resp @ p_resp  # (m, 2, 2): command -> controller output
    ours = sampled_margins(plant, ctrl)
    for j, ch in enumerate(("u1", "u2")):
        i = 1 - j
        loop = -(g[:, j, j] + g[:, j, i] * g[:, i, j] / (1.0 - g[:, i, i]))
        gm, pm, *_ = ct.stability_margins(ct.frd(loop, omega, dt=plant.dt))
        gm_db = 20 * np.log10(gm)
        assert gm_db >= settings.gain_margin_db and pm >= settings.phase_margin_deg
        assert gm_db == pytest.approx(ours[ch]["gain_margin_db"], abs=0.05)
        assert pm == pytest.approx(ours[ch]["phase_margin_deg"], abs=0.2)


def test_paper_gains_with_a_20_ms_lag_are_reported_unstable(model):
    """The ideal-actuator optimum (the corner of the paper's box) behind a 20 ms first-order
    actuator: the sampled loop that ``tune`` reports is unstable; with the ideal force it is
    stable."""
    corner = PIDSuspension.from_gains(PIDGains(8.2e7, 1e8, 9.2e5), PIDGains(0.0, 0.0, 0.0))
    lagged, _ = _paper_report(
        model, corner, TuneSettings(actuator_time_constant=0.02), None, loop_report
    )
    assert lagged["sampled_stability"]["classification"] == "unstable"
    assert lagged["sampled_spectral_radius"] > 1.0
    ideal, _ = _paper_report(model, corner, TuneSettings(), None, loop_report)
    assert ideal["sampled_stability"]["classification"] != "unstable"


def test_engineering_controller_has_no_pole_on_the_unit_circle(setup):
    _, plant, _, _ = setup
    ctrl = engineering_controller(U1, U2, sensors=plant.sensors, l1=plant.l1, dt=plant.dt)
    assert np.max(np.abs(np.linalg.eigvals(ctrl.system.A))) < 1.0 - 1e-4


def test_cli_tune_engineering_json_contract(capsys):
    argv = ["tune", "--population", "6", "--generations", "2", "--speeds", "5,15"]
    code = main([*argv, "--refine-evaluations", "100", "--json"])
    out, err = capsys.readouterr()
    assert code in (0, 3), err  # a 6 x 2 GA need not meet every constraint: the JSON all the same
    data = json.loads(out, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c}"))
    assert data["formulation"] == "engineering"
    assert data["track_preset"] == "zhai2004_ballasted_track"
    for key in (
        "bounds", "margins", "sampled_spectral_radius", "comfort", "stroke_3sigma_m",
        "gradient_stroke_m", "force_rms_n", "force_peak_n", "stroke_limit_m", "force_limit_n",
        "penalised", "controller_ss",
    ):  # fmt: skip
        assert key in data, key
    assert data["speeds_m_per_s"] == [5.0, 15.0]
    assert set(data["comfort"]) >= {"passive", "active"}
    for ch in ("u1", "u2"):
        ss = data["channels"][ch]["controller_ss"]
        assert set(ss) == {"A", "B", "C", "D", "dt", "inputs", "outputs"}
        assert ss["outputs"] == [f"actuator.{ch}"]
        assert set(data["margins"][ch]) >= {
            "gain_margin_db", "phase_margin_deg", "delay_margin_s", "sensitivity_peak",
        }  # fmt: skip
        assert isinstance(data["penalised"][ch], int)
    code = main(["tune", "--speeds", "5,-1"])
    _, err = capsys.readouterr()
    assert code == 2 and "--speeds" in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_engineering_design_must_show(params):
    """The default engineering design (seven genes, 60 x 25, refined): gains inside the box and
    away from the upper bounds, Wb at the car-body ends >= 40 % below passive at every design
    speed, 3-sigma and quasi-static stroke within the stroke limit, force peak within the
    rating, margins."""
    result = tune_engineering(params, workers=2)
    data = result.as_dict()
    for ch in ("u1", "u2"):
        for gain, dist in data["channels"][ch]["bound_distance_decades"].items():
            assert dist["to_upper"] > 0.1, (ch, gain)
            assert dist["to_lower"] >= 0.0, (ch, gain)
        m = data["margins"][ch]
        assert m["gain_margin_db"] >= 6.0 and m["phase_margin_deg"] >= 45.0
    red = data["comfort"]["reduction_pct"]
    assert COMFORT_SIGNALS == ("carbody.acc_front_end", "carbody.acc_rear_end")
    for name in COMFORT_SIGNALS:
        assert min(red[name]) >= 40.0, (name, red[name])
    assert max(data["stroke_3sigma_m"]) <= data["stroke_limit_m"]
    assert max(data["gradient_stroke_m"]) <= data["stroke_limit_m"]
    assert max(data["force_peak_n"]) <= data["force_limit_n"]
    assert data["feasible"]
    assert data["bounds"]["lower"] == list(ENGINEERING_BOUNDS[0])


@pytest.mark.slow
def test_design_passes_the_hump_on_the_nonlinear_simulator(tmp_path, capsys):
    """``rrvctl tune --seed 0 --json > design.json``, then ``rrvctl simulate --control pid
    --gains design.json --model nonlinear --irregularity hump:radius=2000,height=0.2 --speed
    20``: stroke <= 80 % of the limit, no saturation, car-body peak <= 1.1 x passive (the
    passive run the same command without control); and the design's own report of the same
    hump at every design speed on the nonlinear model (bounce and both ends)."""
    design = tmp_path / "design.json"
    code = main(["tune", "--seed", "0", "--json", "--workers", "2"])
    out, err = capsys.readouterr()
    assert code == 0, err
    design.write_text(out, encoding="utf-8")
    data = json.loads(out)
    run = ["simulate", "--model", "nonlinear", "--irregularity", "hump:radius=2000,height=0.2",
           "--speed", "20", "--duration", "9", "--json"]  # fmt: skip
    assert main([*run, "--control", "pid", "--gains", str(design)]) == 0
    active = json.loads(capsys.readouterr().out)
    assert main(run) == 0
    passive = json.loads(capsys.readouterr().out)

    act, pas = active["nonlinear"]["peak"], passive["nonlinear"]["peak"]
    limit, rating = data["stroke_limit_m"], data["force_limit_n"]
    assert max(act["secondary1.stroke"], act["secondary2.stroke"]) <= 0.8 * limit
    assert max(act["actuator.front"], act["actuator.rear"]) < rating * (1.0 - 1e-6)
    assert act["carbody.acc_z"] <= 1.1 * pas["carbody.acc_z"]  # the command's bounce peak
    nonlinear = data["vertical_curves"]["nonlinear"]["speeds"]
    assert [row["speed_m_per_s"] for row in nonlinear] == data["speeds_m_per_s"]
    for row in nonlinear:
        assert row["stroke_fraction_of_limit"] <= 0.8 and not row["saturated"], row
        assert row["carbody_ratio"] <= 1.1, row


def test_gradient_stroke_of_a_loop_holding_an_absolute_height_is_unbounded(model, setup):
    """The paper's formulation (integral action on the absolute car-body height, here mild
    gains, stable in its ideal loop): the stroke's F(0) is -1, so it takes up every change of
    level and its quasi-static "offset" is that of the slow poles, metres and more; the report
    says unbounded (JSON null) and the check fails. The engineering design follows the track
    (F(0) = 0): a finite gradient stroke within the limit."""
    from rrvctl.digital import sampled_plant
    from rrvctl.ridecost import quasi_static
    from rrvctl.tuning.problem import lag_actuator

    mild = PIDSuspension.from_gains((1e6, 1e5, 3e4), (1e6, 1e5, 3e4))
    report, _ = _paper_report(model, mild, TuneSettings(), None, loop_report)
    assert report["sampled_stability"]["classification"] == "stable"
    assert report["gradient_stroke_m"] is None and report["gradient_stroke_unbounded"] is True
    assert report["checks"]["gradient_stroke"] is False and report["feasible"] is False
    assert json.loads(json.dumps(report["gradient_stroke_m"])) is None
    # what the number would have been
    plant = sampled_plant(model, actuator=lag_actuator(None, 1e-3))
    rows = [plant.output_index("secondary1.stroke")]
    a, b, c, d = closed_loop_matrices(plant, mild, outputs=rows)
    qs = quasi_static(
        a, b, c, d, outputs=["secondary1.stroke"], dt=plant.dt, speeds=[10.0],
        wheel_positions=model.params.vehicle.wheel_positions,
    )  # fmt: skip
    assert qs.f0[0, 0] == pytest.approx(-1.0, abs=1e-6) and qs.holds_level("secondary1.stroke")
    assert qs.bound("secondary1.stroke")[0] > 1.0
    # the engineering design follows the track's level
    settings, design_plant_, passive, _ = setup
    ctrl = engineering_controller(
        U1, U2, sensors=design_plant_.sensors, l1=design_plant_.l1, dt=design_plant_.dt
    )
    eng = loop_report(
        design_plant_, ctrl, settings=settings,
        wheel_positions=model.params.vehicle.wheel_positions, passive=passive,
    )  # fmt: skip
    assert eng["gradient_stroke_unbounded"] is False
    assert 0.0 < max(eng["gradient_stroke_m"]) <= eng["stroke_limit_m"]


# --- margins over a car-body mass range


def _small_ga_settings(**kw):
    ga = GASettings(
        population_size=6, generations=3, mutation="adaptive_feasible", penalty=INFEASIBLE
    )
    # the formulation before the vertical curves, the disk margin and the sensor bias were
    # constrained, on the FRA fit's band (1.524 m), before the design band reached 0.5 m
    kw = {"strategy": "sequential", "refine_evaluations": 0, "alignment": None,
          "disk_margin_db": None, "bias_fraction": None,
          "profile": RandomProfile.fra(4, seed=0), **kw}  # fmt: skip
    return EngineeringSettings(speeds=(5.0, 15.0), ga=ga, **kw)


def test_default_mass_scales_give_todays_gains(params):
    """The preset's mass only, ``(1.0,)``: the gains and costs of a small GA are those of the
    formulation before mass scales existed (pinned from that code, seed 1; the sequential
    strategy without refinement, which is that code's; u2 re-pinned when the margin
    requirements came to be checked on the margins' sizes, which admits its better gains)."""
    result = tune_engineering(params, settings=_small_ga_settings(), seed=1)
    pinned = {
        "u1": (181426.27372661847, 6242.749579323476, 2249.6851315764447, 0.7580886815873604),
        "u2": (165798.09402163434, 4122.63139816131, 7977.170001226368, 0.6481800239157679),
    }
    for ch, (kp, ki, kd, cost) in pinned.items():
        got = result.channels[ch]
        # the cost goes through BLAS and the compiled kernels: its last bits differ between
        # CPUs and builds (2.6e-11 relative seen), the gains only through the GA's selection
        assert (got.gains.kp, got.gains.ki, got.gains.kd) == pytest.approx((kp, ki, kd), rel=1e-6)
        assert got.cost == pytest.approx(cost, rel=1e-6)
    assert "margins_by_mass_scale" not in result.as_dict()


def test_mass_scales_are_validated_and_make_another_run():
    from rrvctl._provenance import content_hash
    from rrvctl.exceptions import ParameterError

    assert EngineeringSettings(carbody_mass_scales=(1.2, 0.8, 1.2)).carbody_mass_scales == (
        0.8,
        1.2,
    )
    assert EngineeringSettings(carbody_mass_scales=(0.8, 1.0)).off_nominal_scales == (0.8,)
    for bad, where in (((), "carbody_mass_scales"), ((0.8, 2.5), "carbody_mass_scales[1]"),
                       ((0.4,), "carbody_mass_scales[0]"), ((float("nan"),), "[0]"),
                       ("heavy", "carbody_mass_scales")):  # fmt: skip
        with pytest.raises(ParameterError, match=re.escape(where)):
            EngineeringSettings(carbody_mass_scales=bad)
    # the checkpoint's settings hash is that of the dataclass: the factors are part of it
    assert content_hash(EngineeringSettings()) != content_hash(
        EngineeringSettings(carbody_mass_scales=(0.8, 1.2))
    )


@pytest.fixture(scope="module")
def scaled_setup(model):
    settings = EngineeringSettings(
        speeds=(5.0, 15.0), carbody_mass_scales=(0.8, 1.0, 1.2), alignment=None,
        disk_margin_db=None,
    )  # fmt: skip
    plant, passive = design_plant(model, settings)
    scaled = scaled_plants(model, settings)
    kw = dict(wheel_positions=model.params.vehicle.wheel_positions, channel="u2", fixed=U1)
    problem = EngineeringProblem(plant, settings, passive=passive, scaled=scaled, **kw)
    nominal = EngineeringProblem(
        plant, dataclasses.replace(settings, carbody_mass_scales=(1.0,)), passive=passive, **kw
    )
    return settings, plant, passive, scaled, problem, nominal


def test_scaled_plants_are_the_scaled_car_body(model, scaled_setup):
    """Each off-nominal plant is the design plant of the preset with the car-body mass and
    pitch inertia (only) scaled: the rigid car-body bounce on the secondary springs moves by
    ``1/sqrt(factor)``."""
    settings, *_, scaled, _, _ = scaled_setup
    assert sorted(scaled) == [0.8, 1.2]
    body = model.params.vehicle.carbody
    for f, p in scaled.items():
        varied = scale_carbody_mass(model.params, f)
        assert varied.vehicle.carbody.mass == pytest.approx(body.mass * f, rel=1e-15)
        assert varied.vehicle.carbody.pitch_inertia == pytest.approx(
            body.pitch_inertia * f, rel=1e-15
        )
        assert varied.vehicle.bogie == model.params.vehicle.bogie
        ref, _ = design_plant(build_model(varied), settings)
        np.testing.assert_array_equal(p.a, ref.a)


def test_margins_are_constrained_at_every_car_body_mass(scaled_setup):
    """A design that meets 6 dB / 45 deg at the preset's mass (U1, U2) but not at 0.8 x the
    mass (u1 about 5.9 dB / 42.6 deg there) is feasible with the preset's mass only and
    infeasible over 0.8-1.2, its cost counting the violations at 0.8; the fast margins at each
    factor are within the guard of the exact sampled margins of that car body's loop."""
    _, _, _, scaled, problem, nominal = scaled_setup
    assert nominal.evaluate(U1, U2).feasible
    ev = problem.evaluate(U1, U2)
    assert not ev.feasible and ev.active_wb is None
    assert sorted(ev.scaled_margins) == [0.8, 1.2] and sorted(ev.scaled_radius) == [0.8, 1.2]
    assert ev.violations["u1.gain_margin@0.8"] > 0 and ev.violations["u1.phase_margin@0.8"] > 0
    assert all(ev.violations[f"{ch}.{m}@1.2"] < 0 for ch in ("u1", "u2")
               for m in ("gain_margin", "phase_margin"))  # fmt: skip
    short = sum(max(v, 0.0) for v in ev.violations.values())
    assert ev.cost == pytest.approx(infeasible_cost(short, 0), rel=1e-12)
    ctrl = problem.controller(U1, U2)
    for f, p in scaled.items():
        exact = sampled_margins(p, ctrl)
        for ch in ("u1", "u2"):
            assert ev.scaled_margins[f][ch][0] == pytest.approx(
                exact[ch]["gain_margin_db"], abs=0.05
            )
            assert ev.scaled_margins[f][ch][1] == pytest.approx(
                exact[ch]["phase_margin_deg"], abs=0.2
            )
        assert ev.scaled_radius[f] == pytest.approx(
            np.max(np.abs(np.linalg.eigvals(closed_loop_matrices(p, ctrl, outputs=[0])[0]))),
            rel=1e-9,
        )
    # a milder bounce skyhook keeps the margins at 0.8 x the mass: feasible over the range,
    # with the nominal comfort cost
    mild = PIDGains(1.6e5, 3.0e3, 5.0e3)
    ev_mild, ev_nominal = problem.evaluate(mild, U2), nominal.evaluate(mild, U2)
    assert ev_mild.feasible and ev_mild.cost == ev_nominal.cost


def test_an_unstable_off_nominal_car_body_costs_by_the_worst_radius(model):
    """A pitch inertance that the nominal loop carries (spectral radius 0.99911) and a car
    body of half the mass does not (1.00524): the design is unstable, and its cost
    ``UNSTABLE + 1e3 (rho_max - 1)`` grows with the worst radius, so that the GA climbs out
    of instability on the worst plant, not the nominal one (below UNSTABLE, it would pass
    for a stable design short of margin)."""
    settings = EngineeringSettings(
        speeds=(5.0, 15.0), carbody_mass_scales=(0.5, 1.0), alignment=None, disk_margin_db=None
    )
    plant, passive = design_plant(model, settings)
    problem = EngineeringProblem(
        plant, settings, wheel_positions=model.params.vehicle.wheel_positions, channel="u2",
        fixed=U1, passive=passive, scaled=scaled_plants(model, settings),
    )  # fmt: skip
    ev = problem.evaluate(U1, PIDGains(6.0e5, 5.0e4, 3.0e4))
    assert ev.spectral_radius < 1.0 < ev.scaled_radius[0.5]
    assert ev.cost == pytest.approx(UNSTABLE + 1e3 * (ev.scaled_radius[0.5] - 1.0), rel=1e-12)
    assert ev.violations["stability@0.5"] == pytest.approx(ev.scaled_radius[0.5] - 1.0)


def test_loop_report_gives_the_margins_per_car_body_mass(model, scaled_setup):
    settings, plant, passive, scaled, problem, _ = scaled_setup
    ctrl = problem.controller(U1, U2)
    report = loop_report(
        plant, ctrl, settings=settings, wheel_positions=model.params.vehicle.wheel_positions,
        passive=passive, scaled=scaled,
    )  # fmt: skip
    by = report["margins_by_mass_scale"]
    assert list(by) == ["0.8", "1.0", "1.2"]
    assert by["1.0"] == report["margins"]
    for f in (0.8, 1.2):
        ref, _ = design_plant(build_model(scale_carbody_mass(model.params, f)), settings)
        assert by[str(f)] == sampled_margins(ref, ctrl)
        assert report["spectral_radius_by_mass_scale"][str(f)] < 1.0
        assert report["checks"][f"stable@{f:g}"] is True
    assert report["checks"]["u1.gain_margin@0.8"] is False
    assert report["checks"]["u1.gain_margin@1.2"] is True
    assert report["checks"]["u1.gain_margin"] is True and report["feasible"] is False


def test_cli_tune_mass_scales(capsys):
    code = main([
        "tune", "--population", "4", "--generations", "1", "--speeds", "5", "--channel", "u1",
        "--mass-scales", "0.8,1.2", "--json",
    ])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    assert list(data["margins_by_mass_scale"]) == ["0.8", "1.0", "1.2"]
    assert data["margins_by_mass_scale"]["1.0"] == data["margins"]
    assert (
        data["margins_by_mass_scale"]["0.8"]["u1"]["gain_margin_db"]
        < data["margins"]["u1"]["gain_margin_db"]
    )  # a lighter car body: less margin
    assert data["settings"]["carbody_mass_scales"] == [0.8, 1.2]
    code = main(["tune", "--population", "4", "--generations", "1", "--speeds", "5",
                 "--channel", "u1", "--mass-scales", "0.8,1.2"])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    assert "car-body mass x 0.8: u1 " in out and "car-body mass x 1.2: u1 " in out


# --- one design problem: both channels together, refined inside the constraints


def test_refine_reaches_a_minimum_inside_the_box_within_its_budget():
    """A quadratic whose minimum lies outside the box on one axis: the refinement ends on the
    bound there and at the minimum on the others, never above its start, within the budget."""
    from rrvctl.tuning.engineering import refine

    centre = np.array([0.3, -0.2, 2.0])
    calls = []

    def cost(x):
        calls.append(np.array(x))
        return float(np.sum((np.asarray(x) - centre) ** 2))

    lo, up = np.full(3, -1.0), np.full(3, 1.0)
    r = refine(cost, [0.9, 0.9, -0.9], lo, up, max_evaluations=400)
    np.testing.assert_allclose(r.x, [0.3, -0.2, 1.0], atol=2e-3)
    assert r.cost <= r.start_cost and r.n_evaluations == len(calls) <= 400
    assert all(np.all(c >= lo) and np.all(c <= up) for c in calls)
    short = refine(cost, [0.9, 0.9, -0.9], lo, up, max_evaluations=10)
    assert short.n_evaluations == 10 and short.cost <= short.start_cost
    same = refine(cost, [0.9, 0.9, -0.9], lo, up, max_evaluations=0, start_cost=cost([0.9] * 3))
    assert same.n_evaluations == 0 and same.cost == same.start_cost


def test_refine_halves_its_simplex_until_a_hundredth_of_a_decade():
    """On a flat cost no run improves: each restart halves the simplex, from 1 decade to
    1/64 (the last above 0.01): seven runs, six restarts."""
    from rrvctl.tuning.engineering import refine

    r = refine(lambda x: 1.0, [0.0, 0.0], [-1.0, -1.0], [1.0, 1.0], max_evaluations=10**5)
    assert r.n_restarts == 6 and r.cost == 1.0
    np.testing.assert_array_equal(r.x, [0.0, 0.0])


def test_bound_proximity_is_decades_to_each_bound():
    from rrvctl.tuning.engineering import bound_proximity

    found = bound_proximity(PIDGains(1e3, 1e3, 1e3), (1e1, 1e1, 1e0), (1e9, 1e10, 1e8))
    expected = {"kp": (2.0, 6.0), "ki": (2.0, 7.0), "kd": (3.0, 5.0)}
    for name, (lower, upper) in expected.items():
        assert found[name]["to_lower"] == pytest.approx(lower, abs=1e-12)
        assert found[name]["to_upper"] == pytest.approx(upper, abs=1e-12)
    skyhook = bound_proximity(PIDGains(1e3, 0.0, 0.0), (1e1, 1e1, 1e0), (1e9, 1e10, 1e8),
                              searched=("kp",))  # fmt: skip
    assert set(skyhook) == {"kp"}


def test_refine_keeps_a_feasible_design_feasible():
    """With the penalty rule every infeasible point costs more than any feasible one: from a
    feasible start the refined point is feasible, on the constraint ``x0 + x1 >= 1``."""
    from rrvctl.tuning.engineering import refine

    def cost(x):
        short = 1.0 - (x[0] + x[1])
        return INFEASIBLE + short if short > 0 else float(x[0] ** 2 + x[1] ** 2)

    r = refine(cost, [0.9, 0.9], [-2.0, -2.0], [2.0, 2.0], max_evaluations=300)
    assert r.cost < INFEASIBLE and r.x.sum() >= 1.0
    np.testing.assert_allclose(r.x, [0.5, 0.5], atol=5e-3)


def _valley(x):
    """A curved valley with a kink (a worst case of two terms, as the design's cost)."""
    x = np.asarray(x, dtype=float)
    return float(max(100.0 * (x[1] - x[0] ** 2) ** 2, 0.5 * abs(x[2])) + (1.0 - x[0]) ** 2)


def test_refine_portfolio_keeps_its_best_member_wherever_the_members_run():
    """Each member is :func:`refine` with its own run length; the outcome is the best of them
    (here the second: the premise is checked), the same on two worker processes as in the
    calling process."""
    from rrvctl.executors import ProcessExecutor
    from rrvctl.tuning.engineering import refine, refine_portfolio

    lo, up, x0 = np.full(3, -2.0), np.full(3, 2.0), [-1.2, 1.0, 0.8]
    lengths = (12, 200)
    alone = [refine(_valley, x0, lo, up, max_evaluations=300, run_evaluations=n) for n in lengths]
    assert alone[1].cost < alone[0].cost  # the premise: the first member is not the best
    here = refine_portfolio(_valley, x0, lo, up, run_lengths=lengths, max_evaluations=300)
    with ProcessExecutor(2) as pool:
        there = refine_portfolio(
            _valley, x0, lo, up, run_lengths=lengths, max_evaluations=300, pool=pool
        )
    for result in (here, there):
        assert result.cost == alone[1].cost and result.run_evaluations == 200
        np.testing.assert_array_equal(result.x, alone[1].x)
        assert [m.cost for m in result.members] == [a.cost for a in alone]
        assert result.total_evaluations == sum(a.n_evaluations for a in alone)
    data = here.as_dict()
    assert [m["run_evaluations"] for m in data["members"]] == [12, 200]
    assert data["total_evaluations"] == here.total_evaluations


def test_joint_problem_is_the_pair_evaluation(setup, model):
    settings, plant, passive, _ = setup
    from rrvctl.tuning.engineering import JointProblem

    wheels = model.params.vehicle.wheel_positions
    problem = EngineeringProblem(
        plant, settings, wheel_positions=wheels, channel="u2", passive=passive
    )
    joint = JointProblem(problem)
    x = np.log10([U1.kp, U1.ki, U1.kd, U2.kp, U2.ki, U2.kd, 0.2])  # gains, filter corner
    assert joint(x) == problem.evaluate(*joint.gains(x), joint.highpass(x)).cost
    u1, u2 = joint.gains(x)
    assert (u1.kp, u2.ki) == pytest.approx((U1.kp, U2.ki), rel=1e-12)
    with pytest.raises(Exception, match="channel 'u2'"):
        JointProblem(
            EngineeringProblem(
                plant, settings, wheel_positions=wheels, channel="u1", passive=passive
            )
        )


def _joint_tiny(**kw):
    ga = GASettings(
        population_size=6, generations=2, mutation="adaptive_feasible", penalty=INFEASIBLE
    )
    return EngineeringSettings(speeds=(5.0, 15.0), ga=ga, **kw)


def test_both_channels_are_tuned_together_and_refined(params):
    """The default strategy: seven genes (six gains, the filter corner) in each GA run, the
    best run refined (its cost never
    above its GA's, and here strictly below: a 6 x 2 GA is far from a minimum); the design's
    channels carry the refined gains and the report judges them."""
    result = tune_engineering(
        params, settings=_joint_tiny(refine_evaluations=120, ga_runs=2), seed=3
    )
    data = result.as_dict()
    assert data["strategy"] == "joint" and len(data["ga_runs"]) == 2
    ref = data["refinement"]
    assert ref["n_evaluations"] <= 120 and ref["cost"] < ref["start_cost"]
    costs = [run["cost"] for run in data["ga_runs"]]
    assert data["channels"]["u1"]["cost"] == data["channels"]["u2"]["cost"] == min(costs)
    assert ref["cost"] == min(costs) and costs[0] != costs[1]  # the best run's refinement
    # run 0 keeps the channel's seed, run 1 its own derived from it
    seeds = [run["seed"] for run in data["ga_runs"]]
    assert seeds[1] == _run_seed(seeds[0], 1) != seeds[0]
    for run in data["ga_runs"]:
        assert run["cost"] <= run["ga_cost"]
    assert result.channels["u1"].ga.settings.population_size == 6
    assert len(result.channels["u1"].ga.x) == 7  # both channels' gains and the corner
    if ref["cost"] < INFEASIBLE:
        red = data["comfort"]["reduction_pct"]
        worst = min(min(red[n]) for n in COMFORT_SIGNALS)
        assert worst == pytest.approx(100.0 * (1.0 - ref["cost"]), rel=1e-6)
    # without refinement the design is the best GA run's
    plain = tune_engineering(params, settings=_joint_tiny(refine_evaluations=0, ga_runs=2), seed=3)
    assert plain.refinement is None
    assert plain.channels["u1"].cost == min(r["ga_cost"] for r in plain.runs)
    assert plain.channels["u1"].cost > result.channels["u1"].cost


def test_the_skyhook_structure_searches_k_p_alone_on_the_same_problem(setup, model):
    """``structure="skyhook"``: one gene a channel (``k_p``) and the corner; its cost is the
    PID problem's with ``k_i = k_d = 0``, in the same box on ``k_p``."""
    from rrvctl.tuning.engineering import JointProblem

    settings, plant, passive, _ = setup
    wheels = model.params.vehicle.wheel_positions
    kw = {"wheel_positions": wheels, "channel": "u2", "passive": passive}
    sky = JointProblem(
        EngineeringProblem(plant, dataclasses.replace(settings, structure="skyhook"), **kw)
    )
    pid = JointProblem(EngineeringProblem(plant, settings, **kw))
    assert (sky.n_genes, pid.n_genes) == (3, 7)
    x = np.log10([U1.kp, U2.kp, 0.2])
    u1, u2 = sky.gains(x)
    assert (u1.ki, u1.kd, u2.ki, u2.kd) == (0.0, 0.0, 0.0, 0.0)
    assert (u1.kp, u2.kp) == pytest.approx((U1.kp, U2.kp), rel=1e-12)
    assert sky.highpass(x) == pytest.approx(0.2, rel=1e-12)
    assert sky(x) == pid.problem.evaluate(u1, u2, sky.highpass(x)).cost
    lo, hi = sky.box()
    p_lo, p_hi = pid.box()
    np.testing.assert_array_equal(lo, p_lo[[0, 3, 6]])
    np.testing.assert_array_equal(hi, p_hi[[0, 3, 6]])


def test_a_tuned_skyhook_has_no_integral_or_inertance_and_says_so(params):
    from rrvctl.exceptions import ParameterError

    tiny = _joint_tiny(structure="skyhook", refine_evaluations=40)
    result = tune_engineering(params, settings=tiny, seed=1)
    data = result.as_dict()
    assert data["settings"]["structure"] == "skyhook"
    assert len(result.channels["u1"].ga.x) == 3
    for ch in ("u1", "u2"):
        gains = data["channels"][ch]
        assert gains["ki"] == gains["kd"] == 0.0 and gains["kp"] > 0.0
        assert set(gains["bound_distance_decades"]) == {"kp"}
    from rrvctl.cli.tune import _text

    head = _text(data, result=result).splitlines()[0]
    assert "complementary skyhook gains (Kp alone) tuned by the GA" in head
    with pytest.raises(ParameterError, match="`structure` 'skyhook' tunes both channels"):
        tune_engineering(params, settings=_joint_tiny(structure="skyhook"), channels=("u1",))


def test_settings_refuse_a_bad_strategy_or_budget():
    from rrvctl.exceptions import ParameterError

    with pytest.raises(ParameterError, match="`strategy` must be one of joint, sequential"):
        EngineeringSettings(strategy="u2-first")
    with pytest.raises(ParameterError, match="`refine_evaluations` must be an integer >= 0"):
        EngineeringSettings(refine_evaluations=-1)
    with pytest.raises(ParameterError, match="`ga_runs` must be an integer >= 1"):
        EngineeringSettings(ga_runs=0)
    with pytest.raises(ParameterError, match="`structure` must be one of pid, skyhook, lqg"):
        EngineeringSettings(structure="h-infinity")
    with pytest.raises(ParameterError, match=r"tune it with rrvctl\.tuning\.lqg\.tune_lqg"):
        tune_engineering(load_preset(), settings=EngineeringSettings(structure="lqg"))
    for bad in ((0.01,), (-1.0, 0.0)):
        with pytest.raises(ParameterError, match="sensor_noise"):
            EngineeringSettings(sensor_noise=bad)
    with pytest.raises(ParameterError, match="`noise_fraction` must be in"):
        EngineeringSettings(noise_fraction=1.5)
    with pytest.raises(ParameterError, match="`structure` 'skyhook' needs the joint strategy"):
        EngineeringSettings(structure="skyhook", strategy="sequential")
    for bad in ((), (300, 0), (300.0,)):
        with pytest.raises(ParameterError, match="`refine_run_lengths` must be a non-empty"):
            EngineeringSettings(refine_run_lengths=bad)


def test_an_infeasible_design_names_its_binding_constraints_and_what_to_change(setup, model):
    settings, plant, passive, _ = setup
    weak = dataclasses.replace(settings, force_limit=500.0)
    ctrl = engineering_controller(U1, U2, sensors=plant.sensors, l1=plant.l1, dt=plant.dt)
    kw = {"wheel_positions": model.params.vehicle.wheel_positions, "passive": passive}
    report = loop_report(plant, ctrl, settings=weak, **kw)
    assert report["feasible"] is False and report["checks"]["force_peak"] is False
    assert report["binding_constraints"][0] == "force_peak"
    assert report["constraint_slack"]["force_peak"] < 0
    assert any("--force-limit" in line for line in report["advice"])
    ok = loop_report(plant, ctrl, settings=settings, **kw)
    assert ok["advice"] == [] and "force_peak" not in ok["binding_constraints"]
    for name in ok["binding_constraints"]:  # met, within 3 % of the limit
        assert 0.0 <= ok["constraint_slack"][name] < 0.03


def test_cli_tune_infeasible_exits_3_naming_what_to_change(capsys):
    argv = ["tune", "--population", "4", "--generations", "1", "--speeds", "15",
            "--channel", "u1", "--force-limit", "100"]  # fmt: skip
    code = main([*argv, "--json"])
    out, err = capsys.readouterr()
    assert code == 3, err
    data = json.loads(out)
    assert data["feasible"] is False and "force_peak" in data["binding_constraints"]
    assert any("--force-limit" in line for line in data["advice"])
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 3 and "binding constraints: " in out and "to change: " in out
    assert "force_peak" in out and "--force-limit" in out
    assert "tolerance set, 17 points (car-body mass x 0.8, 1, 1.2; servo bandwidth x 0.7" in out
    assert "disk margin, both commands at once: +-" in out
    assert set(data["margins_by_tolerance"]) == {
        f"mass{m:g},servo{w:g},delay+{d}"
        for m in (0.8, 1.0, 1.2) for w in (0.7, 1.0, 1.3) for d in (0, 1)
    } - {"mass1,servo1,delay+0"}  # fmt: skip
    code = main(["tune", "--formulation", "paper", "--ga-runs", "2"])
    _, err = capsys.readouterr()
    assert code == 2 and "--ga-runs" in err and len(err.strip().splitlines()) == 1


# --- robust margins: the tolerance grid (car-body mass, servo bandwidth, extra delay)

U1_SHARP = PIDGains(1.077e5, 2.434e3, 8.347e3)  # the best nominal design without a tolerance
U2_SHARP = PIDGains(6.708e5, 1.385e7, 1.531e4)  # set (6.2 dB / 47 deg on u2, 59 % worst end)


@pytest.fixture(scope="module")
def tolerance_setup(model):
    from rrvctl.tuning.engineering import tolerance_plants

    settings = EngineeringSettings(  # the margins alone
        alignment=None, disk_margin_db=None, bias_fraction=None
    )
    plant, passive = design_plant(model, settings)
    return settings, plant, passive, tolerance_plants(model, settings)


def test_tolerance_points_are_the_grid_but_the_nominal(tolerance_setup, model):
    from rrvctl.exceptions import ParameterError
    from rrvctl.tuning.engineering import tolerance_key

    settings, plant, _, tolerance = tolerance_setup
    points = settings.tolerance_points
    assert len(points) == 3 * 3 * 2 - 1 and (1.0, 1.0, 0) not in points
    assert set(tolerance) == {tolerance_key(*p) for p in points}
    slow = tolerance["mass1,servo0.7,delay+1"]
    assert slow.actuator.bandwidth_hz == pytest.approx(0.7 * plant.actuator.bandwidth_hz)
    assert slow.actuator.computation_delay_samples == plant.actuator.computation_delay_samples + 1
    light = tolerance["mass0.8,servo1,delay+0"]  # the car body of --mass-scales 0.8
    same = scaled_plants(model, dataclasses.replace(settings, carbody_mass_scales=(0.8, 1.0)))
    np.testing.assert_array_equal(light.a, same[0.8].a)
    with pytest.raises(ParameterError, match="`tolerance_servo_scales` must be factors"):
        EngineeringSettings(tolerance_servo_scales=(0.1,))
    with pytest.raises(ParameterError, match="`tolerance_extra_delays` must be whole samples"):
        EngineeringSettings(tolerance_extra_delays=(0.5,))
    off = EngineeringSettings(
        tolerance_mass_scales=(1.0,), tolerance_servo_scales=(1.0,), tolerance_extra_delays=(0,)
    )
    assert off.tolerance_points == ()


def test_the_tolerance_grid_is_a_constraint(tolerance_setup, model):
    """A design that meets 6 dB / 45 deg at the nominal point and is left with ~25 deg on u2
    behind a 30 % slower servo with one more sample of delay: feasible without the tolerance
    set, infeasible with it, the violation named at that point; and the loop report says the
    same with the exact margins."""
    settings, plant, passive, tolerance = tolerance_setup
    settings = dataclasses.replace(settings, force_limit=11e3)  # the margins are the question
    wheels = model.params.vehicle.wheel_positions
    kw = {"wheel_positions": wheels, "channel": "u2", "passive": passive}
    bare = EngineeringProblem(plant, settings, **kw).evaluate(U1_SHARP, U2_SHARP)
    assert bare.cost < INFEASIBLE
    robust = EngineeringProblem(plant, settings, tolerance=tolerance, **kw)
    ev = robust.evaluate(U1_SHARP, U2_SHARP)
    assert INFEASIBLE < ev.cost < UNSTABLE
    assert ev.violations["u2.phase_margin@mass1,servo0.7,delay+1"] > 0.0
    ctrl = engineering_controller(
        U1_SHARP, U2_SHARP, sensors=plant.sensors, l1=plant.l1, dt=plant.dt
    )
    report = loop_report(
        plant, ctrl, settings=settings, wheel_positions=wheels, passive=passive,
        tolerance=tolerance,
    )  # fmt: skip
    assert report["feasible"] is False
    assert report["checks"]["u2.phase_margin@mass1,servo0.7,delay+1"] is False
    slow = report["margins_by_tolerance"]["mass1,servo0.7,delay+1"]["u2"]
    assert slow["phase_margin_deg"] < settings.tolerance_phase_margin_deg
    worst = report["tolerance_worst"]["u2"]
    assert worst["phase_margin_deg"] <= slow["phase_margin_deg"]
    assert "u2.phase_margin@" in report["binding_constraints"][0]
    assert any("--actuator-bandwidth" in line for line in report["advice"])
    # each point's violation is against the set's own 4 dB / 30 deg plus the guard (the
    # nominal 6 dB / 45 deg would reject designs the set allows): the margins it implies are
    # the report's exact ones, to 0.05 dB and 0.2 deg (the GA's read on a grid)
    assert (settings.tolerance_gain_margin_db, settings.tolerance_phase_margin_deg) == (4.0, 30.0)
    assert set(report["margins_by_tolerance"]) == set(tolerance)
    for key, by_channel in report["margins_by_tolerance"].items():
        for ch, exact in by_channel.items():
            gm = 4.2 * (1.0 - ev.violations[f"{ch}.gain_margin@{key}"])
            pm = 31.0 * (1.0 - ev.violations[f"{ch}.phase_margin@{key}"])
            assert gm == pytest.approx(exact["gain_margin_db"], abs=0.05), (key, ch)
            assert pm == pytest.approx(exact["phase_margin_deg"], abs=0.2), (key, ch)


def test_the_tolerance_points_nearest_their_margins_are_checked_for_stability(
    tolerance_setup, model
):
    """Once a design meets everything else, the closed loops of the tolerance points nearest
    their margins are checked for stability (the margins of a loop do not prove it stable).
    Here the plant of the nearest point is swapped, after its margins were stored, for one
    that grows by 1 % a sample: the check finds it and the design fails at that stage."""
    from rrvctl.tuning.engineering import TOLERANCE_STABILITY_CHECKS

    settings, plant, passive, tolerance = tolerance_setup
    settings = dataclasses.replace(
        settings, tolerance_gain_margin_db=3.0, tolerance_phase_margin_deg=20.0
    )  # the seed-0 design meets these everywhere
    kw = {"wheel_positions": model.params.vehicle.wheel_positions, "channel": "u2"}
    robust = EngineeringProblem(plant, settings, passive=passive, tolerance=tolerance, **kw)
    ev = robust.evaluate(SEED0_U1, SEED0_U2, SEED0_CORNER)
    assert ev.feasible
    nearest: dict[str, float] = {}
    for name, value in ev.violations.items():
        if "_margin@" in name:
            key = name.split("@")[1]
            nearest[key] = max(nearest.get(key, -np.inf), value)
    order = sorted(nearest, key=nearest.__getitem__, reverse=True)
    checked = {name.split("@")[1] for name in ev.violations if name.startswith("stability@")}
    assert checked == set(order[:TOLERANCE_STABILITY_CHECKS]) and TOLERANCE_STABILITY_CHECKS > 0
    real = tolerance[order[0]]
    grows = ct.ss(1.01 * real.a, real.b, real.c, real.d, real.dt)
    growing = dataclasses.replace(real, system=grows)
    robust.tolerance[order[0]] = growing  # the stored margins stay those of the real point
    ev = robust.evaluate(SEED0_U1, SEED0_U2, SEED0_CORNER)
    assert ev.violations[f"stability@{order[0]}"] > 0.0
    excess = sum(max(v, 0.0) for v in ev.violations.values())
    assert ev.cost == pytest.approx(infeasible_cost(excess, 2), rel=1e-12)


def test_cli_design_keeps_its_margins_behind_a_servo_30_percent_slower(capsys, tmp_path):
    """The design of ``rrvctl tune`` run by ``rrvctl bode --preset <the preset with a 7 Hz
    servo> --gains design.json --force``: >= 4 dB / 30 deg on both loops (a small GA here;
    the default design's numbers are in the docs)."""
    from pathlib import Path

    import rrvctl.presets

    code = main([
        "tune", "--population", "4", "--generations", "1", "--speeds", "5,20",
        "--refine-evaluations", "300", "--json",
    ])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    design = tmp_path / "design.json"
    design.write_text(out)
    disk = json.loads(out)["disk_margin"]  # both inputs at once: below the loop-at-a-time ones
    assert 0.0 < disk["gain_margin_db"] and 0.0 < disk["phase_margin_deg"] < 90.0
    assert disk["alpha"] == pytest.approx(
        2.0 * np.tan(np.radians(disk["phase_margin_deg"]) / 2.0), rel=1e-12
    )
    shipped = Path(rrvctl.presets.__file__).parent / "presets" / "talebitooti2017_road_rail.toml"
    text = shipped.read_text(encoding="utf-8")
    assert text.count("bandwidth_hz = 10.0") == 1
    slow = tmp_path / "slow_servo.toml"
    slow.write_text(text.replace("bandwidth_hz = 10.0", "bandwidth_hz = 7.0"), encoding="utf-8")
    code = main([
        "bode", "--preset", str(slow), "--input", "track.profile", "--output", "carbody.acc_z",
        "--n", "20", "--control", "pid", "--gains", str(design), "--force", "--json",
    ])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    loop = json.loads(out)["loop"]
    for ch in ("u1", "u2"):
        m = loop["margins"][ch]
        assert m["gain_margin_db"] is None or m["gain_margin_db"] >= 4.0, (ch, m)
        assert m["phase_margin_deg"] is None or m["phase_margin_deg"] >= 30.0, (ch, m)
        assert m["phase_margin_side"] in ("lag", "lead", None)


# --- the vertical curves in the time domain (sampled linear loop)

# today's design before the vertical curves were constrained: the 0.2 Hz filter corner
U1_FLAT = PIDGains(1.66e5, 334.0, 4.35e3)
U2_FLAT = PIDGains(5.83e5, 5.4e6, 1.3e4)


def test_vertical_curve_peaks_are_the_time_stepped_loop(setup, model):
    """The closed form on the design's loop (76 states) against time stepping the same
    discrete loop over the hump and the curve (its entry, its exit 4 s later) at 10 m/s."""
    from rrvctl.alignment import ALIGNMENT_CASES, AlignmentGrid, simulate_alignment
    from rrvctl.excitation import VerticalCurves
    from rrvctl.tuning.engineering import _ALIGNMENT_OUTPUTS, _OUTPUTS, _alignment_peaks

    class Curve(VerticalCurves):  # 4 s on the curve at 10 m/s, then out of it
        def breaks(self):
            k = 1.0 / settings.alignment.radius(10.0)
            return np.array([0.0, 40.0]), np.array([k, -k])

    _, plant, _, problem = setup
    settings = EngineeringSettings()
    a, b, c, d = problem.closed_loop(*problem.basis.matrices(U1_FLAT, U2_FLAT))
    resp = problem.ride.evaluate(a, b, c, d)
    wheels = model.params.vehicle.wheel_positions
    grid = AlignmentGrid(settings.alignment, (10.0,), wheel_positions=wheels, dt=plant.dt)
    peaks = _alignment_peaks(resp, a, b, c, d, grid)
    rows = [_OUTPUTS.index(o) for o in _ALIGNMENT_OUTPUTS]
    for name, profile, duration in (
        ("hump", settings.alignment.profiles(10.0)["hump"], 10.0),
        ("curve", Curve(), 18.0),
    ):
        y = simulate_alignment(a, b, c[rows], d[rows], profile=profile, speed=10.0,
                               dt=plant.dt, wheel_positions=wheels, duration=duration)  # fmt: skip
        ref = np.max(np.abs(y), axis=1)
        # every 10th sample and the fast modes bounded: within 1 % (and never below by more)
        got = peaks.peaks[ALIGNMENT_CASES.index(name), 0]
        np.testing.assert_allclose(got, ref, rtol=1e-2)


def test_the_vertical_curves_are_a_constraint(setup, model):
    """The 0.2 Hz design of the previous release meets the random-track constraints but not
    the vertical curves: its hump stroke and force exceed the limits in the linear loop, and
    the evaluation and the report say so."""
    from rrvctl.tuning.engineering import JointProblem

    _, plant, passive, _ = setup
    # 5 % more force than the rating: the design meets the random-track force peak then (its
    # integral gains on the 0.2 Hz filter's velocity turn a 5 mg bias into a steady 6 kN: the
    # sensor bias is out of this test)
    settings = EngineeringSettings(force_limit=10.5e3, bias_fraction=None)
    joint = JointProblem(
        EngineeringProblem(
            plant, settings, wheel_positions=model.params.vehicle.wheel_positions,
            channel="u2", passive=passive,
        )
    )  # fmt: skip
    gains = np.log10([U1_FLAT.kp, U1_FLAT.ki, U1_FLAT.kd, U2_FLAT.kp, U2_FLAT.ki, U2_FLAT.kd])
    flat = joint.evaluate(np.append(gains, np.log10(0.2)))
    assert not flat.feasible and flat.alignment is not None
    assert flat.violations["force_peak"] < 0.0  # met: only the vertical curves fail
    assert flat.violations["curve_stroke"] > 0.5 and flat.violations["curve_force"] > 0.5
    assert flat.cost == pytest.approx(
        infeasible_cost(sum(max(v, 0.0) for v in flat.violations.values()), 3), rel=1e-12
    )

    # the car-body peaks against the passive vehicle's, case by case: 1.1 and 1.0 allowed
    from rrvctl.tuning.engineering import _alignment_violations

    strict = dataclasses.replace(settings, alignment_carbody_ratio=1.0)
    tight = _alignment_violations(
        flat.alignment, joint.problem.passive_alignment, strict, 0.05, 10.5e3
    )
    assert tight["curve_carbody"] + 1.0 == pytest.approx(
        1.1 * (flat.violations["curve_carbody"] + 1.0), rel=1e-12
    )
    assert tight["curve_carbody"] > 0.05  # the 0.2 Hz design: 9 % above passive somewhere
    off = dataclasses.replace(settings, alignment=None)  # the check switched off
    joint_off = JointProblem(
        EngineeringProblem(
            plant, off, wheel_positions=model.params.vehicle.wheel_positions, channel="u2",
            passive=passive,
        )
    )  # fmt: skip
    assert "curve_stroke" not in joint_off.evaluate(np.append(gains, np.log10(0.2))).violations
    ctrl = engineering_controller(U1_FLAT, U2_FLAT, sensors=plant.sensors, l1=plant.l1, dt=plant.dt)
    report = loop_report(
        plant, ctrl, settings=settings, wheel_positions=model.params.vehicle.wheel_positions,
        passive=passive,
    )  # fmt: skip
    assert report["checks"]["curve_stroke"] is False and report["checks"]["curve_force"] is False
    assert "curve_stroke" in report["binding_constraints"]
    assert any("curve_stroke" in line for line in report["advice"])
    hump20 = report["vertical_curves"]["speeds"][-1]
    assert hump20["radius_m"] == pytest.approx(2000.0, rel=1e-12)
    assert hump20["cases"]["hump"]["stroke_m"] > 0.05  # beyond the 50 mm limit
    assert hump20["cases"]["hump"]["passive_stroke_m"] < 0.01
    # the GA's stroke violation: the worst peak over the speeds and curves against 80 % of
    # the 50 mm stroke (room left for the random track on the curve)
    assert settings.alignment_stroke_fraction == 0.8
    worst = max(
        case["stroke_m"] for speed in report["vertical_curves"]["speeds"]
        for case in speed["cases"].values()
    )  # fmt: skip
    assert flat.violations["curve_stroke"] == pytest.approx(worst / (0.8 * 0.05) - 1.0, rel=1e-6)


def test_the_filter_corner_is_the_seventh_gene(setup, model):
    """The joint problem's seventh gene is the complementary-filter corner: its loop is the
    generic sampled loop of the controller with that corner, and it changes the cost."""
    from rrvctl.tuning.engineering import HIGHPASS_BOUNDS, JointProblem

    settings, plant, passive, _ = setup
    joint = JointProblem(
        EngineeringProblem(
            plant, settings, wheel_positions=model.params.vehicle.wheel_positions,
            channel="u2", passive=passive,
        )
    )  # fmt: skip
    lo, hi = joint.box()
    assert joint.n_genes == 7 and lo.size == 7
    np.testing.assert_allclose(10.0 ** np.array([lo[6], hi[6]]), HIGHPASS_BOUNDS, rtol=1e-12)
    x = np.log10([U1.kp, U1.ki, U1.kd, U2.kp, U2.ki, U2.kd, 0.5])
    assert joint.highpass(x) == pytest.approx(0.5, rel=1e-12)
    problem = joint.problem
    fast = problem.closed_loop(*problem.basis_for(0.5).matrices(U1, U2))
    ctrl = problem.controller(U1, U2, 0.5)
    assert ctrl.description["highpass_hz"] == pytest.approx(0.5, rel=1e-12)
    generic = closed_loop_matrices(plant, ctrl, outputs=problem._rows)
    for mine, ref in zip(fast, generic, strict=True):
        np.testing.assert_allclose(mine, ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(ref)))
    x2 = x.copy()
    x2[6] = np.log10(0.2)
    assert joint(x) != joint(x2)
    assert joint(x) == pytest.approx(problem.evaluate(U1, U2, 0.5).cost, rel=1e-9)
    fixed = JointProblem(
        EngineeringProblem(
            plant, dataclasses.replace(settings, highpass_bounds=None),
            wheel_positions=model.params.vehicle.wheel_positions, channel="u2", passive=passive,
        )
    )  # fmt: skip
    assert fixed.n_genes == 6 and fixed.highpass(x[:6]) is None
    with pytest.raises(ParameterError, match="`highpass_bounds` must be"):
        EngineeringSettings(highpass_bounds=(0.5, 0.1))
    with pytest.raises(ParameterError, match="`alignment_force_fraction` must be in"):
        EngineeringSettings(alignment_force_fraction=1.5)
    with pytest.raises(ParameterError, match="`alignment_carbody_ratio` must be >= 1"):
        EngineeringSettings(alignment_carbody_ratio=0.9)


def test_the_disk_margin_is_a_constraint(setup, model):
    """The previous release's seed-0 design keeps 8.9 / 7.6 dB loop at a time but 5.4 dB for
    both channels at once: required 6 dB it is short of the disk margin only, required 4 dB
    it meets it; the GA's estimate is within 0.1 dB of the exact function's."""
    from rrvctl.digital import sampled_disk_margin
    from rrvctl.tuning.engineering import _fast_disk_margin_db

    _, plant, passive, _ = setup
    kw = {"wheel_positions": model.params.vehicle.wheel_positions, "passive": passive}
    exact = sampled_disk_margin(
        plant, engineering_controller(U1_FLAT, U2_FLAT, sensors=plant.sensors, l1=plant.l1,
                                      dt=plant.dt)
    )["gain_margin_db"]  # fmt: skip
    assert 5.0 < exact < 6.0
    for required, short in ((6.0, True), (4.0, False)):
        settings = EngineeringSettings(alignment=None, disk_margin_db=required)
        problem = EngineeringProblem(plant, settings, channel="u2", **kw)
        ev = problem.evaluate(U1_FLAT, U2_FLAT)
        assert (ev.violations["disk_margin"] > 0.0) is short
        assert all(ev.violations[f"{ch}.gain_margin"] < 0.0 for ch in ("u1", "u2"))
        if short:
            assert ev.cost > INFEASIBLE and ev.active_wb is None  # rejected before the ride
        ctrl = problem.controller(U1_FLAT, U2_FLAT)
        report = loop_report(plant, ctrl, settings=settings, **kw)
        assert report["checks"]["disk_margin"] is not short
        assert report["constraint_slack"]["disk_margin"] == pytest.approx(
            exact / required - 1.0, rel=1e-9
        )
    ctrl_ss = problem.basis.matrices(U1_FLAT, U2_FLAT)
    g = problem._controller_response(*ctrl_ss) @ problem._plant_margin
    assert _fast_disk_margin_db(g) == pytest.approx(exact, abs=0.1)
    off = EngineeringProblem(
        plant, EngineeringSettings(alignment=None, disk_margin_db=None), channel="u2", **kw
    )
    assert "disk_margin" not in off.evaluate(U1_FLAT, U2_FLAT).violations


def test_a_candidate_that_passes_more_checks_ranks_better():
    """The staged checks: a bare miss of the first check (the margins) costs more than any miss
    of the last (the vertical curves); within one check the nearer miss costs less; every
    infeasible cost lies between INFEASIBLE and UNSTABLE."""
    first, last = 0, len(CHECK_STAGES) - 1
    assert infeasible_cost(1e-9, first) > infeasible_cost(1e6, last)
    assert infeasible_cost(1e-9, 1) > infeasible_cost(1e6, 2)
    assert infeasible_cost(0.1, last) < infeasible_cost(0.2, last)
    costs = [infeasible_cost(e, k) for e in (1e-12, 1.0, 1e12) for k in range(len(CHECK_STAGES))]
    assert INFEASIBLE < min(costs) and max(costs) < INFEASIBLE + len(CHECK_STAGES) < UNSTABLE


# today's seed-0 design (docs/engineering-design.md): feasible with every check
SEED0_U1 = PIDGains(4.49e4, 5.3e3, 7.56e3)
SEED0_U2 = PIDGains(1.89e5, 1.49e4, 2.06e4)
SEED0_CORNER = 0.0956


def test_the_sensor_noise_is_a_constraint(setup, model):
    """The command that the sensors' noise alone causes: the GA's estimate on the margin grid
    and its exact value both equal :func:`measurement_noise_rms` (the estimate to 0.5 % for a
    command that rolls off); a budget below it makes the design infeasible on ``noise_command``
    only, in the GA and in the report, and with no budget the check is gone."""
    from rrvctl.digital import measurement_noise_rms

    _, plant, passive, _ = setup
    kw = {"wheel_positions": model.params.vehicle.wheel_positions, "passive": passive}
    base = {"alignment": None, "disk_margin_db": None, "sensor_noise": (0.01, 5e-5)}
    settings = EngineeringSettings(**base)
    problem = EngineeringProblem(plant, settings, channel="u2", **kw)
    ctrl = problem.controller(SEED0_U1, SEED0_U2, SEED0_CORNER)
    mats = problem.basis_for(SEED0_CORNER).matrices(SEED0_U1, SEED0_U2)
    _, exact = measurement_noise_rms(plant, ctrl, ["actuator.front"], [0.01, 0.01, 5e-5, 5e-5])
    a = problem.closed_loop(*mats)[0]
    np.testing.assert_allclose(problem.noise_command_rms(a, *mats), exact, rtol=1e-9)
    estimate = problem.noise_command_estimate(problem._controller_response(*mats))
    np.testing.assert_allclose(estimate, exact, rtol=5e-3)
    assert 10.0 < np.max(exact) < 300.0  # N: tens of newtons for a PID on these sensors
    ev = problem.evaluate(SEED0_U1, SEED0_U2, SEED0_CORNER)
    assert ev.feasible, {k: v for k, v in ev.violations.items() if v > 0}
    report = loop_report(plant, ctrl, settings=settings, **kw)
    np.testing.assert_allclose(report["sensor_noise"]["command_rms_n"], exact, rtol=1e-9)
    assert report["checks"]["noise_command"] and report["feasible"]
    # a budget of half the design's 3-sigma command: infeasible on the noise alone
    tight = 0.5 * 3.0 * float(np.max(exact)) / problem.force_limit
    settings = EngineeringSettings(**base, noise_fraction=tight)
    problem = EngineeringProblem(plant, settings, channel="u2", **kw)
    ev = problem.evaluate(SEED0_U1, SEED0_U2, SEED0_CORNER)
    short = {k for k, v in ev.violations.items() if v > 0}
    assert short == {"noise_command"}
    assert ev.violations["noise_command"] == pytest.approx(1.0, rel=1e-6)
    assert INFEASIBLE < ev.cost < INFEASIBLE + 1  # failed at the last stage
    report = loop_report(plant, ctrl, settings=settings, **kw)
    assert not report["checks"]["noise_command"] and not report["feasible"]
    # 25 % over a budget: the screen compares the estimate's three sigma (above half the
    # budget) and hands over to the exact value, which the violation is
    over = 3.0 * float(np.max(exact)) / (1.25 * problem.force_limit)
    problem = EngineeringProblem(
        plant, EngineeringSettings(**base, noise_fraction=over), channel="u2", **kw
    )
    ev = problem.evaluate(SEED0_U1, SEED0_U2, SEED0_CORNER)
    assert ev.violations["noise_command"] == pytest.approx(0.25, rel=1e-9)
    assert "noise_command" in report["binding_constraints"] or report["advice"]
    off = EngineeringSettings(**base, noise_fraction=None)
    problem = EngineeringProblem(plant, off, channel="u2", **kw)
    assert "noise_command" not in problem.evaluate(SEED0_U1, SEED0_U2, SEED0_CORNER).violations
    assert "noise_command" not in loop_report(plant, ctrl, settings=off, **kw)["checks"]
