"""``rrvctl comfort``: ride comfort on a random track, called in-process through ``main``."""

import json

import pytest

from rrvctl.cli import main

METRIC_KEYS = {"rms", "weighted_rms", "sperling_wz", "nmv"}


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_comfort_json_both_methods(capsys):
    """Both methods on the rigid-track model (cheap), one short Monte Carlo run."""
    code, out, err = run(
        capsys,
        "comfort",
        "--irregularity",
        "fra:class=6,seed=7",
        "--speed",
        "10",
        "--track",
        "rigid",
        "--seeds",
        "1",
        "--duration",
        "10",
        "--json",
    )
    assert code == 0, err
    data = json.loads(out)
    assert {"spectral", "montecarlo"} <= set(data)
    assert (
        data["irregularity"] == "fra:class=6,seed=7"
        and data["track"] == "rigid"
        and data["speed_m_per_s"] == 10.0
    )
    for method in ("spectral", "montecarlo"):
        assert METRIC_KEYS <= set(data[method])
        assert all(data[method][k] > 0 for k in METRIC_KEYS)
        assert set(data[method]["output_rms"]) == {
            "carbody.acc_z",
            "carbody.acc_pitch",
            "secondary1.stroke",
            "secondary2.stroke",
        }
    mc = data["montecarlo"]
    assert mc["n_seeds"] == 1 and mc["seeds"] == [7]  # seed=S is the first seed
    assert mc["contact_loss_s"] == [[0.0] * 4] and mc["contact"] == "nonlinear"
    assert data["spectral"]["nmv_p95"] > data["spectral"]["nmv"]


def test_comfort_spectral_text_and_controller(capsys):
    code, out, _ = run(
        capsys, "comfort", "--irregularity", "german:low", "--speed", "20", "--method", "spectral"
    )
    assert code == 0
    assert "Sperling Wz" in out and "montecarlo" not in out.splitlines()[1]
    code, out, _ = run(
        capsys,
        "comfort",
        "--irregularity",
        "german:high",
        "--speed",
        "20",
        "--method",
        "spectral",
        "--control",
        "skyhook",
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and set(data) >= {"spectral"} and "montecarlo" not in data
    assert data["control"] == "skyhook" and data["loop"] == "sampled"
    assert data["spectral"]["provenance"]["controller"]["kind"] == "skyhook"
    assert data["spectral"]["provenance"]["loop"]["actuator"]["bandwidth_hz"] == 10.0


def test_comfort_montecarlo_default_seeds(capsys):
    code, out, _ = run(
        capsys,
        "comfort",
        "--irregularity",
        "fra:class=6",
        "--speed",
        "20",
        "--track",
        "rigid",
        "--method",
        "montecarlo",
        "--seeds",
        "2",
        "--duration",
        "6",
        "--contact",
        "linear",
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and "spectral" not in data
    assert data["montecarlo"]["seeds"] == [0, 1] and data["montecarlo"]["contact"] == "linear"
    assert data["montecarlo"]["nmv"] is None  # 6 s - 3.64 s dropped: no 5-s block


def test_comfort_montecarlo_of_one_seed_shows_no_spread(capsys):
    """One run has no spread: no "+-0" beside its values, and the text says so; the time kept
    after the start-up transient is printed."""
    code, out, _ = run(
        capsys, "comfort", "--irregularity", "fra:class=6", "--speed", "20", "--track", "rigid",
        "--method", "montecarlo", "--seeds", "1", "--duration", "6", "--contact", "linear",
    )  # fmt: skip
    assert code == 0
    assert "+-" not in out and "1 seed x 6 s" in out and "one seed: no spread" in out
    assert "s dropped, 2.36 s kept" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (
            ["--irregularity", "dip:length=1,depth=0.005"],
            "`--irregularity` must be a random profile",
        ),
        (["--irregularity", "file:track.csv"], "`--irregularity` must be a random profile"),
        (["--irregularity", "wavy:x=1"], "`--irregularity` must be a random profile"),
        (
            ["--irregularity", "fra:class=6,depth=1"],
            "`--irregularity` 'fra:class=6,depth=1': unknown key",
        ),
        (
            ["--irregularity", "fra:class=9"],
            "`--irregularity` 'fra:class=9': `fra.class` must be",
        ),
        (["--irregularity", "german:medium"], "`--irregularity` 'german:medium': `german.level`"),
        (["--irregularity", "fra:class=6", "--control", "pid"], "gives an unstable sampled"),
        (
            ["--irregularity", "fra:class=6", "--control", "pid", "--ideal-actuator"],
            "unstable closed loop with an ideal actuator",
        ),
    ],
)
def test_comfort_bad_track_exits_2(capsys, argv, message):
    code, out, err = run(capsys, "comfort", "--speed", "10", "--method", "spectral", *argv)
    assert code == 2 and out == ""
    assert message in err and "Traceback" not in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--irregularity", "fra:class=6"], "the following arguments are required: --speed"),
        (["--speed", "10"], "the following arguments are required: --irregularity"),
        (["--irregularity", "fra:class=6", "--speed", "10", "--method", "exact"], "invalid choice"),
        (["--irregularity", "fra:class=6", "--speed", "10", "--seeds", "0"], "must be >= 1"),
        (["--irregularity", "fra:class=6", "--speed", "-5"], "argument --speed"),
    ],
)
def test_comfort_bad_usage_exits_2(capsys, argv, message):
    code = main(["comfort", *argv])
    _, err = capsys.readouterr()
    assert code == 2 and message in err and len(err.splitlines()) == 1


def test_comfort_plausibility_limits_are_options_of_the_monte_carlo_runs(capsys):
    """``--max-force-factor`` and ``--max-lift-time`` set the limits of the Monte Carlo runs: a
    run stopped at one names the option; the spectral method has no runs and refuses them."""
    argv = (
        "comfort", "--irregularity", "fra:class=6", "--speed", "10", "--track", "rigid",
        "--seeds", "1", "--duration", "5",
    )  # fmt: skip
    code, _, err = run(capsys, *argv, "--method", "montecarlo", "--max-force-factor", "1.001")
    assert code == 1
    assert "more than `--max-force-factor` = 1.001 times the static wheel load" in err
    code, out, err = run(
        capsys, *argv, "--method", "montecarlo", "--max-lift-time", "0.05", "--json"
    )
    assert code == 0, err
    limits = json.loads(out)["montecarlo"]["provenance"]["plausibility"]
    assert limits == {"max_lift_time_s": 0.05, "max_force_factor": 20.0}
    code, _, err = run(
        capsys, "comfort", "--irregularity", "fra:class=6", "--speed", "10", "--method",
        "spectral", "--max-force-factor", "30",
    )  # fmt: skip
    assert code == 2
    assert "`--max-force-factor` sets the Monte Carlo runs; `--method spectral` has none" in err
