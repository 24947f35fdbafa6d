"""The comparison studies run every controller on the preset's real actuator and sensors.

The controller comparison and the comfort sweep of ``rrvctl reproduce`` judge the engineering
design, complementary skyhook and the LQG in the exact sampled loop (servo, computation delay,
sensors) and in the simulator behind the same actuator; the paper's ideal-force PID appears
only under its own label. The LQG's weights are chosen to meet the actuator's force rating.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rrvctl import load_preset
from rrvctl.baselines import DEFAULT_LQG_WEIGHTS, lqg_suspension, lqg_within_limits
from rrvctl.digital import margin_sizes, sampled_plant, sampled_stability
from rrvctl.reproduce._study import Context, StudyResult
from rrvctl.reproduce.studies import _control
from rrvctl.reproduce.studies._control import PAPER_LABEL, REAL_LABELS
from rrvctl.stochastic import DEFAULT_OUTPUTS
from rrvctl.tuning.engineering import EngineeringSettings

DESIGN = {
    "channels": {
        "u1": {"kp": 4.4149e04, "ki": 1.8792e03, "kd": 1.0736e03},
        "u2": {"kp": 2.4877e05, "ki": 1.1313e04, "kd": 6.4211e03},
    },
    "highpass_hz": 1.2243e-01,
    "settings": {"derivative_time_constant_s": 5e-3},
}
"""The engineering design of ``rrvctl tune`` (seed 0, the defaults; within every limit, the
vertical curves included)."""


@pytest.fixture(scope="module")
def params():
    return load_preset()


@pytest.fixture(scope="module")
def loop(params):
    return _control.real_loop(params, EngineeringSettings(speeds=(5.0, 20.0)))


@pytest.fixture(scope="module")
def real(loop):
    """The real controllers of the studies and the LQG's weight search."""
    design = _control.design_controller(
        StudyResult("engineering_design", "t", "s", data={"design": DESIGN}), loop
    )
    return _control.real_controllers(loop, design)


def _context(params, tmp_path, corner_ga):
    upstream = {
        "fig10_11_ga": corner_ga,
        "engineering_design": StudyResult("engineering_design", "t", "s", data={"design": DESIGN}),
    }
    return Context(
        params=params, preset=params.name, quick=True, seed=0, workers=1,
        figures_dir=tmp_path, upstream=upstream,
    )  # fmt: skip


def test_worst_reduction_is_the_worst_end_at_the_worst_speed():
    """The studies rank designs by the smallest Wb reduction over both car-body ends and every
    speed (other signals do not count); a loop without comfort (unstable) has none."""
    report = {
        "comfort": {
            "reduction_pct": {
                "carbody.acc_front_end": [30.0, 12.5, 40.0],
                "carbody.acc_rear_end": [25.0, 35.0, 18.0],
                "carbody.acc_z": [-50.0, -50.0, -50.0],
            }
        }
    }
    assert _control.COMFORT_ENDS == ("carbody.acc_front_end", "carbody.acc_rear_end")
    assert _control.worst_reduction(report) == 12.5
    report["comfort"]["reduction_pct"]["carbody.acc_rear_end"][2] = -3.0
    assert _control.worst_reduction(report) == -3.0
    assert _control.worst_reduction({"comfort": {"reduction_pct": None}}) is None
    assert _control.worst_reduction({}) is None


def test_the_default_lqg_exceeds_the_rating_and_the_search_meets_every_limit(loop, real):
    """Bryson's default weights ask for ~21 kN of a 10 kN servo at 20 m/s; the weight search
    returns a design within the stroke limit, the force rating and 6 dB / 45 deg."""
    design = sampled_plant(
        loop.model, actuator=loop.plant.actuator, sensors=loop.plant.sensors, f_max=30.0
    )
    rating = loop.plant.actuator.force_limit
    default = loop.report(lqg_suspension(design))
    assert not default["checks"]["force_peak"] and max(default["force_peak_n"]) > 1.5 * rating

    controllers, found = real
    assert controllers["LQG"] is found.controller
    assert found.meets and not found.failed
    report = loop.report(found.controller)
    assert report["feasible"]
    assert max(report["force_peak_n"]) <= rating
    assert max(report["stroke_3sigma_m"]) <= loop.plant.actuator.stroke_limit
    assert max(report["gradient_stroke_m"]) <= loop.plant.actuator.stroke_limit
    for margins in report["margins"].values():
        gm, pm = margin_sizes(margins)
        assert gm >= 6.0 and pm >= 45.0
    assert found.score == pytest.approx(_control.worst_reduction(report), rel=1e-12)
    assert 10.0 < found.score < 90.0  # a real comfort gain, not an ideal-actuator number
    # the design is the best feasible one of the grid
    feasible = [t["score"] for t in found.trials if not t["failed"]]
    assert found.score == max(feasible)


def test_an_lqg_crossing_0db_with_phase_lead_meets_the_margins_by_their_size(loop):
    """With little force allowed the LQG's loops cross 0 dB near 0.5 Hz with about 110 deg of
    lead: python-control's phase margin is about -70 deg, yet the loop is stable and the
    simultaneous disk margin (a lower bound on every loop-at-a-time margin) is near 69 deg:
    the phase margin is 70 deg (on the lead side) and meets the 45 deg requirement."""
    design = sampled_plant(
        loop.model, actuator=loop.plant.actuator, sensors=loop.plant.sensors, f_max=30.0
    )
    stroke_scale, force_scale = 0.71, 0.25
    weights = {
        k: v / stroke_scale**2 if k.endswith("stroke") else v
        for k, v in DEFAULT_LQG_WEIGHTS.items()
    }
    ctrl = lqg_suspension(design, q_weights=weights, r_weight=1.0 / (5e3 * force_scale) ** 2)
    report = loop.report(ctrl)
    assert report["checks"]["stable"] is not False
    disk = report["disk_margin"]
    for ch, margins in report["margins"].items():
        assert margins["phase_margin_side"] == "lead"  # python-control: about -70 deg
        gm, pm = margin_sizes(margins)
        assert margins["phase_margin_deg"] == pm  # reported as a size, the side beside it
        assert pm >= disk["phase_margin_deg"] > 45.0 and gm >= disk["gain_margin_db"] > 6.0
        assert report["checks"][f"{ch}.phase_margin"] and report["checks"][f"{ch}.gain_margin"]
        assert f"{ch}.phase_margin" not in report["binding_constraints"]


def test_the_weight_search_says_when_no_weight_meets_the_limits(loop):
    """With the default weights only, nothing meets the rating: the result says so."""
    design = sampled_plant(
        loop.model, actuator=loop.plant.actuator, sensors=loop.plant.sensors, f_max=30.0
    )

    def judge(ctrl):
        report = loop.report(ctrl)
        return report["checks"], _control.worst_reduction(report)

    found = lqg_within_limits(design, judge, force_scales=(1.0,), stroke_scales=(1.0,))
    assert not found.meets and "force_peak" in found.failed
    assert len(found.trials) == 1


def test_every_real_controller_runs_the_real_loop(loop, real, corner_ga):
    """The three real controllers in the sampled loop: stable, within the rating, and a comfort
    gain below 90 %; the paper's formulation, on an ideal force, shows the number no built
    system reaches, and its PID behind the real actuator is unstable."""
    real, _ = real
    assert tuple(real) == REAL_LABELS
    ideal, paper, _ = _control.paper_formulation(loop, corner_ga)
    assert ideal.actuator.order == 0 and loop.plant.actuator.order == 2
    systems = {"passive": (loop.passive, None), **{k: (loop.plant, c) for k, c in real.items()}}
    systems[PAPER_LABEL] = (ideal, paper)
    spectra = _control.sampled_spectra(
        loop, systems, loop.settings.profile, [7.5, 15.0], DEFAULT_OUTPUTS
    )
    passive = np.array([r.metrics().weighted_rms for r in spectra["passive"]])
    for label, ctrl in real.items():
        stability = sampled_stability(loop.plant, ctrl)
        assert stability["spectral_radius"] < 1.0, label
        report = loop.report(ctrl)
        assert report["feasible"], (label, report["checks"])
        assert max(report["force_peak_n"]) <= loop.plant.actuator.force_limit
        active = np.array([r.metrics().weighted_rms for r in spectra[label]])
        cut = 100 * (1 - active / passive)
        assert np.all(cut > 5.0) and np.all(cut < 90.0), (label, cut)
    paper_cut = 100 * (
        1 - np.array([r.metrics().weighted_rms for r in spectra[PAPER_LABEL]]) / passive
    )
    assert np.all(paper_cut > 90.0)
    assert sampled_stability(loop.plant, paper)["classification"] == "unstable"


def test_sampled_spectra_match_the_ride_cost(loop):
    """The PSDs of the comfort sweep integrate to the Wb r.m.s. of the engineering ride cost."""
    design = _control.design_controller(
        StudyResult("engineering_design", "t", "s", data={"design": DESIGN}), loop
    )
    report = loop.report(design)
    spectra = _control.sampled_spectra(
        loop, {"d": (loop.plant, design)}, loop.settings.profile, loop.settings.speeds,
        ("carbody.acc_z",),
    )["d"]  # fmt: skip
    wb = [r.rms("carbody.acc_z", "wb") for r in spectra]
    np.testing.assert_allclose(wb, report["comfort"]["active"]["carbody.acc_z"], rtol=2e-3)


def test_controller_comparison_runs_everyone_behind_the_preset_actuator(
    params, tmp_path, corner_ga
):
    from rrvctl.reproduce.studies import controller_comparison as study

    result = study.compute(_context(params, tmp_path, corner_ga))
    actuator = dataclasses.asdict(params.actuator)
    assert set(result.runs) == {"passive", *REAL_LABELS, PAPER_LABEL}
    for label in REAL_LABELS:
        for law in ("linear", "nonlinear"):
            run = result.runs[label][law]
            assert run.provenance["actuator"] == actuator, label
            force = max(run.peak["actuator.front"], run.peak["actuator.rear"])
            assert 0.0 < force <= params.actuator.force_limit
        assert result.stability[label]["spectral_radius"] < 1.0
    # the paper's PID: only under its own label, on its ideal force
    assert result.runs[PAPER_LABEL]["nonlinear"].provenance["actuator"] == "ideal"
    assert result.paper_real["classification"] == "unstable"
    # the LQG's weight search keeps its stroke and force within the limits; on the whole
    # constraint set of the engineering design (the vertical curves too) it does not, and the
    # study says so through this flag
    assert isinstance(result.lqg["meets"], bool)
    rendered = study.render(result, _context(params, tmp_path, corner_ga))
    labels = [row[0] for row in rendered.tables[0].rows]
    assert labels == ["passive", *REAL_LABELS, PAPER_LABEL]
    assert not any("PID" in label for label in labels if label != PAPER_LABEL)
    assert PAPER_LABEL in rendered.summary and "ideal" in rendered.summary


def test_a_ga_tuned_baseline_is_drawn_in_its_structures_colour():
    from rrvctl.reproduce.studies._control import TUNED_FROM, TUNED_LABELS
    from rrvctl.reproduce.studies.controller_comparison import controller_styles

    labels = ["passive", *REAL_LABELS, *TUNED_LABELS.values(), PAPER_LABEL]
    styles = controller_styles(labels)
    assert set(TUNED_FROM.values()) <= set(REAL_LABELS)
    for tuned, base in TUNED_FROM.items():
        assert styles[tuned] == {**styles[base], "ls": "-."}
    own = [styles[label]["color"] for label in labels if label not in TUNED_FROM]
    assert len(set(own)) == len(own)  # every other line a colour of its own


@pytest.mark.slow
def test_comfort_sweep_runs_everyone_behind_the_preset_actuator(
    params, tmp_path, monkeypatch, corner_ga
):
    from rrvctl.reproduce.studies import comfort_speed_sweep as study

    calls = []
    real_montecarlo = study.montecarlo

    def spy(*args, **kwargs):  # the real Monte Carlo, its arguments recorded
        calls.append(kwargs)
        return real_montecarlo(*args, **kwargs)

    monkeypatch.setattr(study, "montecarlo", spy)
    result = study.compute(_context(params, tmp_path, corner_ga))
    assert result.labels == ("passive", *REAL_LABELS)
    assert result.spectral.controllers == (*result.labels, PAPER_LABEL)
    table = result.spectral.table("weighted_rms")
    for i, label in enumerate(result.labels[1:], start=1):
        cut = 100 * (1 - table[i] / table[0])
        assert np.all(cut > 5.0) and np.all(cut < 90.0), (label, cut)
    assert np.all(100 * (1 - table[-1] / table[0]) > 90.0)  # the ideal-force formulation
    assert len(calls) == len(result.mc)  # one per cell (workers=1: in this process)
    for kwargs in calls:
        assert kwargs["actuator"] == params.actuator and kwargs["contact"] == "nonlinear"
    rendered = study.render(result, _context(params, tmp_path, corner_ga))
    assert rendered.tables[0].rows[-1][0] == PAPER_LABEL
    assert "no built system reaches" in rendered.summary


def test_the_tuned_baselines_are_rebuilt_from_the_engineering_result(loop, real):
    """The studies after ``engineering_design`` rebuild its GA-tuned baselines from its JSON:
    the same discrete controller (matrices, sample time, measurements, force limit) and the
    same loop report; a result without them gives none."""
    controllers, _ = real
    lqg = controllers["LQG"]
    entry = {"controller_ss": lqg.as_dict(), "force_limit_N": lqg.force_limit}
    record = StudyResult(
        "engineering_design", "t", "s", data={"tuned_baselines": {"LQG, GA-tuned": entry}}
    )
    rebuilt = _control.tuned_baselines(StudyResult.from_dict(record.as_dict()))
    assert list(rebuilt) == ["LQG, GA-tuned"]
    again = rebuilt["LQG, GA-tuned"]
    assert again.measurements == lqg.measurements and again.dt == lqg.dt
    assert again.force_limit == lqg.force_limit
    d_ref = np.asarray(lqg.as_dict()["D"])
    np.testing.assert_allclose(
        again.as_dict()["D"], d_ref, rtol=1e-12, atol=1e-12 * np.abs(d_ref).max()
    )
    report, ref = loop.report(again), loop.report(lqg)
    assert report["margins"]["u1"]["gain_margin_db"] == pytest.approx(
        ref["margins"]["u1"]["gain_margin_db"], rel=1e-9
    )
    assert _control.tuned_baselines(StudyResult("engineering_design", "t", "s", data={})) == {}
