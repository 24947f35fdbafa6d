"""The control studies of ``rrvctl reproduce``: registry, helpers and plots (fast; the studies
themselves run in tests/test_reproduce.py)."""

import json

import numpy as np
import pytest

from rrvctl import build_model, load_preset, modal_analysis
from rrvctl.controllers import PID, PIDGains, PIDSuspension
from rrvctl.linear import linearize
from rrvctl.reproduce._study import StudyResult
from rrvctl.reproduce.registry import STUDIES
from rrvctl.reproduce.studies import _control, bode_passive_active, closed_loop_poles
from rrvctl.reproduce.studies import fig10_11_ga as ga_study
from rrvctl.simulate import SimulationResult


def test_studies_are_registered_in_order_after_the_ga():
    keys = [s.key for s in STUDIES][4:]
    assert keys == [
        "fig10_11_ga",
        "fig12_active_passive",
        "fig13_14_table3",
        "bode_passive_active",
        "closed_loop_poles",
        "engineering_design",
        "controller_comparison",
        "comfort_speed_sweep",
    ]
    assert all(s.requires == () for s in STUDIES[:5])
    assert all(s.requires == ("fig10_11_ga",) for s in STUDIES[5:10])
    # the comparisons judge the engineering design beside the baselines
    assert all(s.requires == ("fig10_11_ga", "engineering_design") for s in STUDIES[10:])


def test_tune_settings_are_the_papers_unless_quick():
    full, quick = ga_study.tune_settings(False), ga_study.tune_settings(True)
    assert full.ga.population_size == 20 and full.ga.generations == 100
    assert full.crossover_fractions == {"u1": 0.8, "u2": 0.4}
    assert quick.ga.generations == ga_study.QUICK_GENERATIONS < 100
    assert quick.ga.population_size == 20


def test_tuned_controller_survives_json():
    """The downstream studies rebuild exactly the controller the GA study tuned."""
    controller = PIDSuspension(
        bounce=PID(PIDGains(8.123456789e7, 2.3e4, 7.7e5), derivative_time_constant=1e-3),
        pitch=PID(PIDGains(7.9e7, 9.1e4, 8.2e5), derivative_time_constant=1e-3),
        sample_time=1e-3,
    )
    data = {
        "gains": {"u1": controller.bounce.gains.as_dict(), "u2": controller.pitch.gains.as_dict()},
        "controller": ga_study._controller_data(controller),
    }
    result = StudyResult("fig10_11_ga", "t", "s", data=json.loads(json.dumps(data)))
    rebuilt = _control.tuned_controller(
        StudyResult.from_dict(json.loads(json.dumps(result.as_dict())))
    )
    assert rebuilt == controller


def _result(time, signals):
    return SimulationResult(
        time=time,
        signals=signals,
        peak={k: float(np.max(np.abs(v))) for k, v in signals.items()},
        rms={},
        contact_loss=[[]] * 4,
        contact_loss_s=[0.0] * 4,
        success=True,
        message="completed",
        provenance={"contact": "linear"},
    )


def test_harmonic_amplitude_ignores_the_transient_and_the_offset():
    t = np.linspace(0.0, 10.0, 20001)
    y = 0.3 * np.sin(2 * np.pi * 2.0 * t + 0.4) + 0.05 + np.exp(-5 * t)
    run = _result(t, {"carbody.acc_z": y})
    assert bode_passive_active._harmonic_amplitude(run, "carbody.acc_z", 2.0, 4.0) == pytest.approx(
        0.3, rel=1e-4
    )


def test_channel_cost_is_eq_11_on_the_displacement():
    t = np.linspace(0.0, 1.0, 1001)
    z = -0.002 * np.sin(np.pi * t)
    run = _result(t, {"carbody.z": z})
    expected = 0.002 + 0.002 * 2 / np.pi  # max |e| + int |e| dt
    assert _control.channel_cost(run, "u1", "absolute") == pytest.approx(expected, rel=1e-5)


def test_labelled_poles_match_the_modal_analysis():
    model = build_model(load_preset(), track="rigid")
    poles = closed_loop_poles.labelled_poles(model, linearize(model).A)
    modes = modal_analysis(model)
    for label in ("carbody.bounce", "carbody.pitch", "bogie1.bounce"):
        p = closed_loop_poles.mode_of(poles, label)
        assert abs(p) / (2 * np.pi) == pytest.approx(modes.find(label).freq_hz, rel=1e-9)


def test_the_new_plots_draw(tmp_path):
    from rrvctl.plots import new_figure, plot_frequency_magnitude, plot_poles, save_figure

    fig, axes = new_figure(1, 2)
    freq = np.geomspace(0.1, 10.0, 50)
    plot_frequency_magnitude(
        freq, {"a": 1 / (1 + 1j * freq)}, ax=axes[0, 0], points={"x": (freq[:2], [1.0, 0.9])}
    )
    artists = plot_poles({"p": np.array([-1 + 6j, -2 - 3j])}, ax=axes[0, 1], freq_limit=2.0)
    assert len(artists) == 2  # the imaginary axis and one set of poles (upper half only)
    assert save_figure(fig, tmp_path / "f.png").stat().st_size > 0


@pytest.mark.slow
def test_engineering_design_study_quick(tmp_path, corner_ga):
    """The study in quick mode: the engineering design within limits and stable, the paper's
    PID unstable behind the real actuator, every controller judged and rendered."""
    from rrvctl.reproduce._study import Context
    from rrvctl.reproduce.studies import engineering_design as study

    context = Context(
        params=load_preset(), preset="p", quick=True, seed=0, workers=1,
        figures_dir=tmp_path, upstream={"fig10_11_ga": corner_ga},
    )  # fmt: skip
    result = study.compute(context)
    eng = result.reports["engineering design"]
    assert eng["sampled_stability"]["classification"] == "stable" and eng["feasible"]
    assert (
        result.reports["paper's PID, real actuator"]["sampled_stability"]["classification"]
        == "unstable"
    )
    # the LQG is judged on the engineering design's limits; its weight search keeps stroke and
    # force within them, not the vertical curves, and the report says whether it meets them all
    assert isinstance(result.reports["LQG"]["feasible"], bool)
    assert isinstance(result.reports["LQG"]["weight_search"]["meets"], bool)
    # the skyhook and the LQG tuned with the PID's GA, cost and limits, judged beside it
    for label in study.TUNED_LABELS.values():
        assert result.reports[label]["sampled_stability"]["classification"] == "stable"
        assert result.reports[label]["tuned"]["bound_distance_decades"]
        assert label in result.dip and label in result.robustness
    rendered = study.render(result, context)
    assert "Tuned by the same GA" in rendered.summary
    assert (tmp_path / rendered.figures[0]).exists()
    assert [t.title.split(":")[0] for t in rendered.tables[1:3]] == [
        "Sensor-bias budget",
        "Robustness",
    ]
    assert len(rendered.tables) == 4
    # the robustness table says, per mass, which loop violates which constraint
    robust = rendered.tables[2]
    assert robust.header[2] == "mass x 0.8: meets constraints"
    for row in robust.rows:
        for factor, cell in zip(study.MASS_FACTORS, row[2::2], strict=True):
            report = result.robustness[row[0]][factor]
            assert (cell == "yes") if report["feasible"] else cell.startswith("no: ")
            if not report["feasible"]:
                assert cell in rendered.summary or cell[4:] in rendered.summary
    assert any(c.linear is not None for c in rendered.comparisons)
    assert any(c.nonlinear is not None for c in rendered.comparisons)
    json.dumps(rendered.as_dict())


def test_closed_loop_poles_study_judges_the_sampled_loop_too(tmp_path, corner_ga):
    """The study's poles are the paper's continuous ideal-actuator loop; beside them it gives
    the sampled loop on the preset's actuator: the tuned corner gains are stable in the first
    and unstable in the second, and the text says so."""
    from rrvctl.reproduce._study import Context

    context = Context(
        params=load_preset(), preset="p", quick=True, seed=0, workers=1,
        figures_dir=tmp_path, upstream={"fig10_11_ga": corner_ga},
    )  # fmt: skip
    result = closed_loop_poles.compute(context)
    assert result.sampled["PID (tuned)"]["stability"] == "unstable"
    rendered = closed_loop_poles.render(result, context)
    assert rendered.data["stability"]["PID (tuned)"]["kind"] != "unstable"
    assert "the tuned PID's loop is unstable" in rendered.summary
    rows = [c for c in rendered.comparisons if c.quantity.startswith("spectral radius")]
    assert len(rows) == 2 and rows[0].linear > 1.0
    # each mode's natural frequency and damping ratio rebuild one of its loop's poles,
    # -zeta w_n + j w_n sqrt(1 - zeta^2) with w_n = 2 pi f (the damped frequency Im p / 2 pi
    # in place of f would miss it by the factor sqrt(1 - zeta^2))
    values = {c.quantity: c.linear for c in rendered.comparisons}
    checked = 0
    for name, f in values.items():
        if " natural frequency, " not in name or f is None:
            continue
        mode, set_label = name.split(" natural frequency, ")
        zeta = values[f"{mode} damping ratio, {set_label}"]
        wn = 2 * np.pi * f
        pole = complex(-zeta * wn, wn * np.sqrt(1.0 - zeta**2))
        nearest = min(abs(pole - q) for q, _ in result.sets[set_label])
        assert nearest < 1e-9 * abs(pole), name
        checked += 1
    assert checked >= 6  # car body and bogie bounce and pitch, passive and tuned
    json.dumps(rendered.as_dict())


def test_channel_cost_with_the_signed_integral_counts_the_error_e_minus_y():
    """Eq. (11) with the signed integral: ``max |e| + int e dt``, ``e = -y``; a displacement
    below zero is a positive error, so the integral adds to the peak, and a whole sine period
    integrates to zero."""
    t = np.linspace(0.0, 1.0, 2001)
    below = _result(t, {"carbody.z": -0.002 * np.sin(np.pi * t)})
    assert _control.channel_cost(below, "u1", "signed") == pytest.approx(
        0.002 + 0.002 * 2 / np.pi, rel=1e-5
    )
    period = _result(t, {"carbody.z": 0.002 * np.sin(2 * np.pi * t)})
    assert _control.channel_cost(period, "u1", "signed") == pytest.approx(0.002, rel=1e-5)


def test_pole_data_is_the_natural_frequency_in_hz_and_the_damping_ratio():
    """A pole ``-zeta w_n + j w_n sqrt(1 - zeta^2)`` of a 1.5 Hz, 20 %-damped mode reads back
    1.5 Hz (not rad/s, not w_n / pi) and +0.2 (a stable pole has a positive ratio)."""
    wn, zeta = 2 * np.pi * 1.5, 0.2
    data = _control.pole_data(complex(-zeta * wn, wn * np.sqrt(1 - zeta**2)))
    assert data["freq_hz"] == pytest.approx(1.5, rel=1e-12)
    assert data["damping_ratio"] == pytest.approx(0.2, rel=1e-12)
    assert _control.pole_data(complex(0.3, 4.0))["damping_ratio"] < 0  # unstable: negative


def test_the_unstable_pole_is_the_one_of_largest_real_part_not_largest_magnitude():
    """The worst pole is the rightmost one, not the most damped (largest |Re|) one."""
    poles = np.array([-5 + 1j, -5 - 1j, 0.1 + 3j, 0.1 - 3j, -0.5 + 10j, -0.5 - 10j])
    assert _control.unstable_pole(poles) == 0.1 + 3j


def test_curve_gap_is_relative_to_the_peak_magnitude_of_a_negative_curve():
    """A car body pushed down by the dip: the linear curve is never positive; a nonlinear curve
    1 % larger everywhere is a gap of 1 % of the linear curve's largest magnitude."""
    t = np.linspace(0.0, 1.0, 1001)
    lin = -0.003 * np.sin(np.pi * t)
    gap = _control.curve_gap(
        _result(t, {"carbody.z": lin}), _result(t, {"carbody.z": 1.01 * lin}), ["carbody.z"]
    )
    assert gap == pytest.approx(0.01, rel=1e-9)


def test_peak_stroke_and_force_take_the_larger_end():
    """The largest secondary stroke and actuator force of the run, front or rear, whichever end
    is the larger (here the rear for the stroke, the front for the force)."""
    t = np.linspace(0.0, 1.0, 11)
    run = _result(
        t,
        {
            "secondary1.stroke": 0.01 * np.sin(t),
            "secondary2.stroke": -0.03 * np.sin(t),
            "actuator.front": -4e3 * t,
            "actuator.rear": 1e3 * t,
        },
    )
    assert _control.peak_stroke(run) == pytest.approx(0.03 * np.sin(1.0), rel=1e-12)
    assert _control.peak_force(run) == pytest.approx(4e3, rel=1e-12)


def test_lost_time_counts_the_nonlinear_contact_only():
    """Time out of contact summed over the four wheels on the nonlinear contact; the linear
    contact never leaves the rail (its tension is no loss)."""
    import dataclasses

    t = np.linspace(0.0, 1.0, 11)
    run = dataclasses.replace(
        _result(t, {"carbody.z": 0 * t}), contact_loss_s=[0.01, 0.0, 0.02, 0.005]
    )
    assert _control.lost_time(run) == 0.0
    nonlinear = dataclasses.replace(run, provenance={"contact": "nonlinear"})
    assert _control.lost_time(nonlinear) == pytest.approx(0.035, rel=1e-12)


def test_the_wheelbase_is_the_length_over_the_outer_wheels(tmp_path):
    """The dip takes ``2 (l_1 + l_2) / V`` from the leading to the trailing wheel."""
    from rrvctl.reproduce._study import Context

    params = load_preset()
    context = Context(
        params=params, preset="p", quick=True, seed=0, workers=1, figures_dir=tmp_path
    )  # fmt: skip
    v = params.vehicle
    assert _control.wheelbase(context) == pytest.approx(
        2 * (v.bogie_semi_spacing + v.wheelset_semi_spacing), rel=1e-12
    )
