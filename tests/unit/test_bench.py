"""rrvctl.bench and ``rrvctl bench``: the schema of the quick benchmark (never its timings)."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from rrvctl.bench import TARGETS, format_table
from rrvctl.cli import main

CASES = [
    "nonlinear_simulation",
    "ga_evaluation",
    "paper_ga",
    "scaling",
    "frequency_response",
    "engineering_ga",
    "moving_vehicle",
]


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench") / "bench.json"
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(["bench", "--quick", "--json", "--out", str(out)])
    assert code == 0
    printed = json.loads(stdout.getvalue())
    assert json.loads(out.read_text()) == printed
    return printed


def test_cases_in_order_with_the_common_keys(quick):
    assert [c["name"] for c in quick["cases"]] == CASES
    for case in quick["cases"]:
        for key in ("seconds", "baseline_seconds", "speedup", "error", "targets", "met"):
            assert key in case, (case["name"], key)
        assert case["seconds"] > 0 and case["baseline_seconds"] > 0
        assert case["speedup"] == pytest.approx(case["baseline_seconds"] / case["seconds"])
        assert case["targets"] == TARGETS[case["name"]]
        assert set(case["met"]) <= set(case["targets"])


def test_case_figures(quick):
    sim, ga_eval, paper, scaling, frf, engineering, moving = quick["cases"]
    assert sim["realtime_factor"] == pytest.approx(sim["simulated_s"] / sim["seconds"])
    assert sim["error"] >= 0.0 and sim["baseline_extrapolated"] is True
    assert ga_eval["error"] < 0.01  # the reduced cost within 1 % of the full-order one
    assert paper["identical"] is True and paper["error"] == 0.0
    assert [p["n_sleepers"] for p in scaling["points"]] == [20, 40, 80]
    assert isinstance(scaling["scaling_exponent"], float)
    assert frf["error"] < 1e-6
    # the fast ride cost within 1e-4 of the brute-force reference; serial = parallel
    assert engineering["candidates_checked"] >= 1 and engineering["error"] < 1e-4
    assert engineering["identical"] is True
    assert quick["memory"]["peak_rss_mb"] > 0 and quick["memory"]["records"] > 0
    # the track window following the vehicle against the long track: the same peaks
    assert moving["error"] < 0.01 and moving["baseline_n_dof"] > moving["n_dof"]
    assert moving["realtime_factor"] == pytest.approx(moving["simulated_s"] / moving["seconds"])
    # and the moving frame at 120 km/h on the track long enough for it, timed alone
    long_track = moving["long_track"]
    assert long_track["speed_m_s"] == pytest.approx(120 / 3.6)
    assert long_track["n_dof"] > moving["n_dof"] and long_track["n_sleepers"] > 40
    assert moving["long_track_realtime_factor"] == pytest.approx(
        long_track["simulated_s"] / long_track["seconds"]
    )


def test_table_shows_targets(quick):
    text = format_table(quick)
    for name in CASES:
        assert name in text
    assert ">= 30" in text and "<= 1.1" in text
    assert "long_track_realtime_factor" in text and "km/h on a" in text


def test_bad_out_is_refused_before_the_run(tmp_path, capsys):
    out = tmp_path / "bench.txt"
    assert main(["bench", "--quick", "--out", str(out)]) == 2
    assert "`--out` must end in .json" in capsys.readouterr().err
    assert not out.exists()
