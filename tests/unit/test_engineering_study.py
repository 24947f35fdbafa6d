"""The engineering study's tables name what a design makes worse, not only what it improves."""

from __future__ import annotations

import pytest

from rrvctl import load_preset
from rrvctl.reproduce._study import Context, StudyResult
from rrvctl.reproduce.studies import _control, engineering_design
from rrvctl.reproduce.studies._control import PAPER_LABEL
from rrvctl.tuning.engineering import EngineeringSettings

from .test_real_actuator_studies import DESIGN

SPEEDS = (5.0, 20.0)
PASSIVE_DIP = {
    "peak_acc_z": 1.0,
    "peak_acc_pitch": 0.0413,
    "rms_acc_pitch": 0.0100,
    "peak_bogie_acc_z": 2.0,
}
DESIGN_DIP = {
    "peak_acc_z": 0.80,  # 20 % better
    "peak_acc_pitch": 0.0539,  # 31 % worse, as measured on the dip of the paper's Fig. 4
    "rms_acc_pitch": 0.0118,  # 18 % worse
    "peak_bogie_acc_z": 2.0,  # the same
    "peak_force": 5.0e3,
}


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    params = load_preset()
    loop = _control.real_loop(params, EngineeringSettings(speeds=SPEEDS))
    design = _control.design_controller(
        StudyResult("engineering_design", "t", "s", data={"design": DESIGN}), loop
    )
    report = loop.report(design)
    reports = {"engineering design": report, PAPER_LABEL: report}
    reports["paper's PID, real actuator"] = report
    reports["LQG"] = report
    reports["complementary skyhook"] = report
    result = engineering_design.EngineeringResult(
        design={
            "speeds_m_per_s": list(SPEEDS),
            "channels": DESIGN["channels"],
            "settings": {"generations": 1},
        },
        reports=reports,
        robustness={"engineering design": {f: report for f in engineering_design.MASS_FACTORS}},
        dip={"passive": PASSIVE_DIP, "engineering design": DESIGN_DIP},
        speed=27.0,
        side_effects=_control.random_track_side_effects(loop, {"engineering design": design}),
    )
    context = Context(
        params=params, preset=params.name, quick=True, seed=0, workers=1,
        figures_dir=tmp_path_factory.mktemp("figures"),
    )  # fmt: skip
    return engineering_design.render(result, context)


def _dip_table(rendered):
    (table,) = [t for t in rendered.tables if "dip" in t.title]
    return table


def _row(table, label):
    return dict(zip(table.header, next(r for r in table.rows if r[0] == label), strict=True))


def test_the_dip_table_shows_the_worse_pitch_peak_beside_the_better_vertical_peak(rendered):
    table = _dip_table(rendered)
    row = _row(table, "engineering design")
    vertical = row["peak car-body vertical acceleration [m/s^2]"]
    pitch = row["peak pitch acceleration [rad/s^2]"]
    assert vertical == "0.8 (-20 %, better)"
    assert pitch == "0.0539 (+31 %, worse)"
    assert row["rms pitch acceleration [rad/s^2]"] == "0.0118 (+18 %, worse)"
    assert row["peak bogie vertical acceleration [m/s^2]"] == "2 (+0.0 %, the same)"
    assert row["worse than passive"] == (
        "peak pitch acceleration +31 %, rms pitch acceleration +18 %"
    )
    passive = _row(table, "passive")
    assert passive["peak pitch acceleration [rad/s^2]"] == "0.0413"


def test_the_summary_says_what_the_design_makes_worse(rendered):
    assert "the peak pitch acceleration by +31 % (worse)" in rendered.summary
    assert "the peak car-body vertical acceleration by -20 % (better)" in rendered.summary
    assert "Its sensitivity peaks Ms (u1, u2) " in rendered.summary
    assert "On the random track its bogies' r.m.s. vertical acceleration changes by " in (
        rendered.summary
    )
    assert "A 5 mg bias on its accelerometers holds " in rendered.summary


def test_the_comfort_table_has_a_column_of_what_each_loop_makes_worse(rendered):
    comfort = rendered.tables[0]
    assert comfort.header[-3] == "worse than passive (Wb rms)"
    assert comfort.header[-5] == "Ms u1, u2 (above 1: amplifies a band)"
    assert comfort.header[-2] == "bogie acceleration rms vs passive (worst speed)"
    assert comfort.header[-1].startswith("third octaves amplified at a car-body end")
    for row in comfort.rows:
        assert row[-3] == "none" or " % at " in row[-3], row
        ms = [float(m) for m in row[-5].split(", ")]
        assert len(ms) == 2 and all(m > 1.0 for m in ms), row  # every loop amplifies a band
    design = _row(comfort, "engineering design")
    # Ms > 1: the waterbed effect shows as third octaves where a car-body end is amplified
    assert " Hz (up to " in design[comfort.header[-1]]
    assert " m/s, " in design[comfort.header[-2]]
    # only the design's side effects were computed: the others say so
    assert _row(comfort, "LQG")[comfort.header[-1]] == "-"


def test_a_controller_that_does_nothing_changes_no_side_effect():
    """Zero skyhook gains: the closed loop is the passive vehicle (same plant, no force), so
    the bogies' r.m.s. is passive's and no band is amplified; a real skyhook changes both."""
    from rrvctl.baselines import complementary_skyhook

    loop = _control.real_loop(load_preset(), EngineeringSettings(speeds=SPEEDS))

    def skyhook(c):
        return complementary_skyhook(
            c, 3.0 * c, l1=loop.model.params.vehicle.bogie_semi_spacing, dt=loop.plant.dt,
            sensors=loop.plant.sensors,
        )  # fmt: skip

    side = _control.random_track_side_effects(loop, {"off": skyhook(0.0), "on": skyhook(1e5)})
    assert side["off"]["bogie_rms_m_s2"] == pytest.approx(side["passive"]["bogie_rms_m_s2"])
    assert max(abs(c) for c in side["off"]["bogie_change_pct"]) < 1e-6
    assert side["off"]["amplified_bands"] == []
    assert max(abs(c) for c in side["on"]["bogie_change_pct"]) > 0.5
    assert all(
        b["ratio"] > _control.SIDE_EFFECT_AMPLIFICATION for b in side["on"]["amplified_bands"]
    )


def test_the_side_effect_cells_join_adjacent_bands():
    bands = [
        {"centre_hz": 10 ** (k / 10), "ratio": r, "speed_m_per_s": v, "end": "x"}
        for k, r, v in ((6, 1.1, 5.0), (7, 1.3, 20.0), (8, 1.06, 5.0), (13, 1.2, 10.0))
    ]
    cell = engineering_design._bands_cell({"amplified_bands": bands})
    assert cell == "4-6.3 Hz (up to 1.30x at 20 m/s), 20 Hz (up to 1.20x at 10 m/s)"
    assert engineering_design._bands_cell({"amplified_bands": []}) == "none"
    assert engineering_design._bands_cell(None) == "-"
    side = {"bogie_change_pct": [8.3, -3.0]}
    assert engineering_design._bogie_cell(side, [5.0, 20.0]) == "+8 % at 5 m/s, worse"
    side = {"bogie_change_pct": [-8.3, -3.0]}
    assert engineering_design._bogie_cell(side, [5.0, 20.0]) == "-3 % at 20 m/s, better"


def test_a_worse_spectral_rms_is_named_at_its_worst_speed():
    rep = {
        "comfort": {
            "reduction_pct": {
                "carbody.acc_z": [10.0, 20.0],
                "carbody.acc_pitch": [-12.0, -3.0],
                "carbody.acc_front_end": [-0.2, 5.0],
            }
        }
    }
    words = engineering_design._spectral_worse(rep, [5.0, 20.0])
    assert words == "pitch +12 % at 5 m/s"
    assert engineering_design._spectral_worse({"comfort": {}}, [5.0]) == "-"


def test_the_sensor_bias_table_gives_each_loops_steady_stroke_and_force(rendered):
    (table,) = [t for t in rendered.tables if t.title.startswith("Sensor-bias budget")]
    assert "5 mg on both accelerometers at the worst signs" in table.title
    assert "budget: 10 % of the stroke limit and of the force rating" in table.title
    row = _row(table, "engineering design")
    stroke, share = row["steady stroke [mm] (of the limit)"].rstrip(" %)").split(" (")
    # the stroke limit is 50 mm: the share is the value over it
    assert float(share) == pytest.approx(100 * float(stroke) / 50.0, rel=1e-2)
    assert 0.0 < float(stroke) < 50.0
    assert row["within the budget"] in ("yes", "no")


def test_the_summary_compares_the_baselines_tuned_with_the_pids_effort():
    """The GA-tuned skyhook and LQG are reported beside the PID at its worst speed, with
    whether they meet the limits; without them the sentence is left out."""
    reduction = {"reduction_pct": {n: [50.0, 40.0] for n in _control.COMFORT_ENDS}}
    good = {"comfort": reduction, "feasible": True, "checks": {"force": True}}
    bad = {"comfort": reduction, "feasible": False, "checks": {"force": False}}
    reports = {engineering_design.TUNED_LABELS["skyhook"]: good}
    reports[engineering_design.TUNED_LABELS["lqg"]] = bad
    result = engineering_design.EngineeringResult({}, reports, {}, {}, 20.0, {})
    words = engineering_design._tuned_words(result, 30.0)
    assert "(the PID: 30 %)" in words
    assert "complementary skyhook 40 % and meets every limit" in words
    assert "the LQG 40 % and violates: force" in words
    empty = engineering_design.EngineeringResult({}, {}, {}, {}, 20.0, {})
    assert engineering_design._tuned_words(empty, 30.0) == ""


def test_change_words_and_worse_than_are_the_change_against_the_reference():
    """A quantity better lower: 1.3 against 1.0 is +30 % and worse, 0.8 is -20 % and better
    (the change relative to the reference, not to the value); ``worse_than`` names only the
    worse ones, with the same per cent."""
    from rrvctl.reproduce.studies._common import change_cell, change_words, worse_than

    assert change_words(1.3, 1.0) == "+30 %, worse"
    assert change_words(0.8, 1.0) == "-20 %, better"
    assert change_words(1.002, 1.0) == "+0.2 %, the same"
    assert change_cell(0.0539, 0.0413) == "0.0539 (+31 %, worse)"
    words = {"a": "peak pitch acceleration", "b": "peak vertical acceleration"}
    assert worse_than({"a": 0.6, "b": 0.8}, {"a": 0.4, "b": 1.0}, words) == (
        "peak pitch acceleration +50 %"
    )
    assert worse_than({"a": 0.4, "b": 0.8}, {"a": 0.4, "b": 1.0}, words) == "none"
