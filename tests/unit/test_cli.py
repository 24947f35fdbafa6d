"""The command line, called in-process through ``main`` (as the console script does)."""

import json
import re

import numpy as np
import pytest

from rrvctl import load_preset
from rrvctl.cli import main
from rrvctl.model import build_model


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


DIP_RUN = ("simulate", "--irregularity", "dip", "--speed", "7.5", "--duration", "1")
"""One second over the default dip at the paper's speed."""


def test_presets(capsys):
    code, out, _ = run(capsys, "presets", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["default"] == "talebitooti2017_road_rail"
    assert {"zhai2009_double_deck_coach", "zhai2004_ballasted_track"} <= {
        p["name"] for p in data["presets"]
    }


def test_modes_json_keys_and_order(capsys):
    code, out, _ = run(capsys, "modes", "--json")
    assert code == 0
    data = json.loads(out)
    assert set(data) == {
        "preset",
        "track",
        "track_preset",
        "n_sleepers",
        "n_dof",
        "fmax_hz",
        "method",
        "stability",
        "modes",
    }
    assert data["method"] == "dense" and data["fmax_hz"] is None
    # the rail's undamped pinned-pinned modes: marginal, never unstable
    assert data["stability"]["kind"] in ("stable", "marginal")
    assert {m["label"] for m in data["stability"]["marginal_modes"]} <= {"track.rail"}
    assert data["n_sleepers"] == 40 and data["track"] == "elastic"
    # oscillatory and marginal modes by frequency, then the overdamped (real) poles
    order = [(m["kind"] == "overdamped", m["freq_hz"]) for m in data["modes"]]
    assert order == sorted(order)
    assert set(data["modes"][0]) == {"label", "kind", "freq_hz", "damping_ratio"}
    assert {m["kind"] for m in data["modes"]} <= {"oscillatory", "overdamped", "marginal"}
    assert data["modes"][0]["label"] == "carbody.bounce"


def test_modes_of_the_zhai_coach_mark_the_overdamped_poles(capsys):
    code, out, _ = run(capsys, "modes", "--json", "--preset", "zhai2009_double_deck_coach")
    assert code == 0
    modes = json.loads(out)["modes"]
    bounce = next(m for m in modes if m["label"] == "carbody.bounce")
    assert bounce["kind"] == "oscillatory" and abs(bounce["freq_hz"] - 1.617) < 0.005
    assert modes[0] == bounce
    real = next(m for m in modes if m["label"] == "carbody.bounce.overdamped")
    assert real["kind"] == "overdamped" and real["damping_ratio"] == 1.0
    code, out, _ = run(capsys, "modes", "--preset", "zhai2009_double_deck_coach")
    lines = out.splitlines()
    assert lines[2].split()[:2] == ["carbody.bounce", "oscillatory"]
    assert "stability: marginal" in out


def test_modes_rigid_and_sleepers(capsys):
    code, out, _ = run(capsys, "modes", "--track", "rigid", "--json")
    assert code == 0 and json.loads(out)["n_dof"] == 10
    code, out, _ = run(capsys, "modes", "--sleepers", "20")
    assert code == 0 and "carbody.bounce" in out


def test_static(capsys):
    code, out, _ = run(capsys, "static", "--json")
    data = json.loads(out)
    assert code == 0
    assert sum(data["wheel_loads_n"]) == pytest.approx(data["total_weight_n"], rel=1e-9)
    assert len(data["contact_compression_m"]) == 4 and len(data["contact_stiffness_n_per_m"]) == 4
    # the linear model's contact: the Hertz spring in series with the rail, never stiffer
    eq = build_model(load_preset()).equilibrium
    assert data["effective_stiffness_n_per_m"] == pytest.approx(eq.effective_stiffness.tolist())
    effective = np.asarray(data["effective_stiffness_n_per_m"])
    assert np.all(effective <= np.asarray(data["contact_stiffness_n_per_m"]) * (1 + 1e-12))
    assert "k_eff [MN/m]" in run(capsys, "static")[1]


def test_receptance_with_plot(capsys, tmp_path):
    png = tmp_path / "receptance.png"
    code, out, _ = run(
        capsys, "receptance", "--at", "midspan", "--n", "60", "--json", "--plot", str(png)
    )
    data = json.loads(out)
    assert code == 0
    assert data["freq_hz"][0] == pytest.approx(5.0) and data["freq_hz"][-1] == pytest.approx(3000)
    assert len(data["magnitude_m_per_n"]) == 60 and data["static_stiffness_n_per_m"] > 1e7
    assert png.stat().st_size > 10_000


def test_bode_any_named_pair(capsys, tmp_path):
    png = tmp_path / "bode.png"
    code, out, _ = run(
        capsys,
        "bode",
        "--input",
        "track.profile",
        "--output",
        "carbody.acc_z",
        "--n",
        "50",
        "--json",
        "--plot",
        str(png),
    )
    data = json.loads(out)
    assert code == 0 and len(data["magnitude"]) == 50 and png.exists()
    code, out, _ = run(capsys, "bode", "--input", "actuator_front", "--output", "contact1_force")
    assert code == 0 and "peak |H|" in out


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["modes", "--preset", "nope"], "`--preset` must be one of"),
        (["modes", "--track-preset", "nope"], "`--track-preset` must be one of"),
        (["modes", "--sleepers", "5"], "`--sleepers` must be >= 16"),
        (["modes", "--sleepers", "x"], "argument --sleepers: must be an integer"),
        (["modes", "--track", "soft"], "argument --track: invalid choice"),
        (["bode", "--input", "foo", "--output", "carbody.acc_z"], "unknown input 'foo'"),
        (["bode", "--input", "actuator.front", "--output", "bar"], "unknown output 'bar'"),
        (["receptance", "--fmin", "100", "--fmax", "10"], "`--fmin` must be < `--fmax`"),
        (["receptance", "--plot", "out.txt"], "`--plot` must end in .png, .pdf, .svg"),
        (["nothing"], "invalid choice"),
    ],
)
def test_bad_input_exits_2_with_a_message(capsys, tmp_path, argv, message):
    code = main(argv)
    _, err = capsys.readouterr()
    assert code == 2 and len(err.splitlines()) == 1
    assert message in err
    assert "Traceback" not in err


def test_failed_plot_leaves_no_file(capsys, tmp_path):
    target = tmp_path / "never.png"
    code, _, _ = run(capsys, "receptance", "--fmin", "100", "--fmax", "10", "--plot", str(target))
    assert code == 2 and not target.exists()


def test_simulate_json_both_models(capsys, tmp_path):
    out_file = tmp_path / "run.npz"
    png = tmp_path / "run.png"
    code, out, _ = run(
        capsys,
        "simulate",
        "--irregularity",
        "dip:length=1,depth=0.005",
        "--speed",
        "7.5",
        "--duration",
        "0.5",
        "--json",
        "--out",
        str(out_file),
        "--plot",
        str(png),
    )
    assert code == 0
    data = json.loads(out)
    assert set(data) == {"linear", "nonlinear"}
    for law in data:
        for key in ("carbody.acc_z", "carbody.acc_pitch", "contact1.force", "contact4.force"):
            assert data[law]["peak"][key] > 0 and key in data[law]["rms"]
    assert data["nonlinear"]["contact_loss_s"] == [0.0] * 4
    assert data["nonlinear"]["peak"]["contact1.force"] > 30e3  # total force [N]
    for law in data:  # what ran, the spec with every key
        assert data[law]["irregularity"] == "dip:length=1,depth=0.005,start=1"
        assert data[law]["frame"] == "fixed" and data[law]["speed_m_per_s"] == 7.5
        assert data[law]["duration_s"] == 0.5 and data[law]["preset"]
        assert data[law]["track"] == "elastic" and data[law]["n_sleepers"] > 0
    assert (tmp_path / "run.linear.npz").exists() and (tmp_path / "run.nonlinear.npz").exists()
    assert png.stat().st_size > 10_000


def test_simulate_flat_reports_contact_loss(capsys):
    code, out, _ = run(
        capsys,
        "simulate",
        "--irregularity",
        "flat:length=0.06,shape=new",
        "--speed",
        "20",
        "--duration",
        "0.1",
        "--model",
        "nonlinear",
        "--json",
    )
    assert code == 0
    assert json.loads(out)["nonlinear"]["contact_loss_s"][0] > 0


def test_simulate_plausibility_limits_are_options(capsys):
    """A 0.5 m flat (l^2 / 16 R = 34 mm deep on the 0.4575 m wheel) strikes the rail at over 20
    times the static wheel load: the run stops as implausible, naming the option that sets the
    limit; with the limit raised it completes and the JSON records the limits it ran under."""
    argv = ["simulate", "--irregularity", "flat:length=0.5", "--speed", "20", "--duration"]
    argv += ["0.06", "--model", "nonlinear", "--preset", "zhai2009_double_deck_coach"]
    code, _, err = run(capsys, *argv)
    assert code == 1 and "more than `--max-force-factor` = 20 times the static wheel" in err
    code, out, _ = run(capsys, *argv, "--max-force-factor", "100", "--json")
    assert code == 0
    data = json.loads(out)["nonlinear"]
    assert data["plausibility"] == {
        "max_displacement_m": 0.5,
        "max_lift_time_s": 0.1,
        "max_force_factor": 100.0,
    }
    static = 9.81 * (14800.0 / 4 + 850.0 / 2 + 950.0)  # wheel load of the halved coach [N]
    assert data["peak"]["contact1.force"] > 20 * static
    code, _, err = run(capsys, *argv, "--max-force-factor", "100", "--max-lift-time", "1e-3")
    assert code == 1 and "wheel 1 off the rail for more than `--max-lift-time` = 0.001 s" in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--irregularity", "dip:length=-1"], "`dip.length` must be > 0"),
        (["--irregularity", "wave:length=1"], "unknown"),
        (["--irregularity", "sine:wavelength=2"], "`sine` spec needs `sine.amplitude`"),
        (["--irregularity", "dip", "--integrator", "euler"], "argument --integrator: invalid"),
        (["--irregularity", "dip", "--integrator", "zhai", "--dt", "1e-4"], "stability limit"),
        (["--irregularity", "dip", "--out", "x.txt"], "`--out` must end in .npz, .csv"),
        (["--irregularity", "file:/nonexistent.csv"], "nonexistent.csv"),
        (["--irregularity", "dip", "--max-force-factor", "1"], "--max-force-factor: must be > 1"),
        (["--irregularity", "dip", "--max-lift-time", "0"], "--max-lift-time: must be > 0 [s]"),
    ],
)
def test_simulate_bad_input(capsys, tmp_path, argv, message):
    out_file = tmp_path / "never.npz"
    code, _, err = run(
        capsys,
        "simulate",
        "--speed",
        "7.5",
        "--duration",
        "0.1",
        *argv,
        *([] if "--out" in argv else ["--out", str(out_file)]),
    )
    assert code == 2 and message in err and "Traceback" not in err
    assert not out_file.exists()


def test_tune_json_and_simulate_with_the_gains(capsys, tmp_path):
    code, out, err = run(
        capsys, "tune", "--formulation", "paper", "--population", "6", "--generations", "2",
        "--json",
    )  # fmt: skip
    assert code == 0
    # stderr is not a terminal here (captured): one progress line per GA block, per channel
    progress = [line.split(" ", 1)[1] for line in err.splitlines()]
    assert progress == [
        "tune: channel u1, population 6, at most 2 generations",
        *[line for line in progress[1:3] if line.startswith("GA: generation")],
        "tune: channel u2, population 6, at most 2 generations",
        *[line for line in progress[4:] if line.startswith("GA: generation")],
    ]
    assert len(progress) == 6 and progress[2].startswith("GA: generation 2 of at most 2, best")
    data = json.loads(out)
    assert set(data["channels"]) == {"u1", "u2"}
    for channel in data["channels"].values():
        assert {"kp", "ki", "kd", "cost", "n_evaluations", "history"} <= set(channel)
    assert {
        "closed_loop_max_pole_real",
        "stability",
        "reduction_pct",
        "settling_time_s",
        "nonlinear_check",
    } <= set(data)
    # integral action on the absolute height (F(0) = -1 of the stroke): no finite gradient stroke
    assert data["sampled_stability"]["classification"] == "stable"
    assert data["gradient_stroke_m"] is None and data["gradient_stroke_unbounded"] is True
    gains = tmp_path / "gains.json"
    gains.write_text(out)
    code, out, _ = run(capsys, *DIP_RUN, "--control", "pid", "--gains", str(gains), "--json")
    assert code == 0
    active = json.loads(out)
    assert active["nonlinear"]["peak"]["actuator.front"] > 0


@pytest.mark.parametrize("control", ["skyhook", "lqr"])
def test_simulate_with_baseline_controllers(capsys, control):
    code, out, _ = run(capsys, *DIP_RUN, "--control", control, "--model", "linear", "--json")
    assert code == 0 and json.loads(out)["linear"]["peak"]["actuator.front"] > 0


def test_control_and_tune_bad_input(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"channels": {"u3": {}}}')
    code, _, err = run(capsys, *DIP_RUN, "--control", "pid", "--gains", str(bad))
    assert code == 2 and "`--gains` file" in err
    code, _, err = run(capsys, *DIP_RUN, "--gains", str(bad))
    assert code == 2 and "`--gains` goes with `--control pid`" in err
    code, _, err = run(capsys, "tune", "--resume")
    assert code == 2 and "`--resume` needs `--checkpoint FILE`" in err


def test_bode_with_control_prints_passive_and_active_side_by_side(capsys, tmp_path):
    gains = tmp_path / "gains.json"
    gains.write_text(
        json.dumps(
            {
                "channels": {
                    "u1": {"kp": 1e5, "ki": 1e5, "kd": 1e4},
                    "u2": {"kp": 1e5, "ki": 1e5, "kd": 1e5},
                }
            }
        )
    )
    argv = ["bode", "--input", "track.profile", "--output", "carbody.acc_z", "--n", "80"]
    code, out, _ = run(capsys, *argv, "--control", "pid", "--gains", str(gains))
    assert code == 0
    lines = out.splitlines()
    assert lines[1].split() == ["passive", "pid"]
    peak = next(line for line in lines if line.startswith("peak |H|"))
    assert "[(m/s^2)/m]" in peak
    passive_peak, active_peak = (float(v) for v in peak.split()[-2:])
    code, out, _ = run(capsys, *argv, "--control", "pid", "--gains", str(gains), "--json")
    data = json.loads(out)
    whole = data["peaks"][0]
    assert whole["band"] == "whole range"
    assert passive_peak == pytest.approx(whole["passive"]["magnitude"], rel=1e-3)
    assert active_peak == pytest.approx(whole["pid"]["magnitude"], rel=1e-3)
    # refined between the grid points: never below the grid's maximum (on 80 points, above:
    # the wheelset resonance near 41 Hz falls between two of them)
    assert passive_peak >= max(data["magnitude"]) * (1 - 1e-6)
    assert active_peak >= max(data["active"]["magnitude"]) * (1 - 1e-6)
    assert data["unit"] == "(m/s^2)/m"
    low = float(next(line for line in lines if line.startswith("|H| at 0.1 Hz")).split()[-1])
    assert low == pytest.approx(data["active"]["magnitude"][0], rel=1e-3)


def test_bode_plot_labels_the_unit_of_h_and_shows_the_phase(tmp_path, monkeypatch):
    import rrvctl.plots as plots

    captured = {}
    original = plots.save_figure

    def spy(fig, path, **kwargs):
        captured["labels"] = [ax.get_ylabel() for ax in fig.axes]
        return original(fig, path, **kwargs)

    monkeypatch.setattr(plots, "save_figure", spy)
    png = tmp_path / "bode.PNG"
    argv = ["bode", "--input", "contact1.irregularity", "--output", "contact1.force"]
    code = main([*argv, "--n", "20", "--plot", str(png)])
    assert code == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert captured["labels"] == ["|H| [dB re 1 N/m]", "phase [deg]"]


def test_simulate_pid_without_gains_says_the_paper_gains_are_used(capsys):
    code, _, err = run(
        capsys,
        "simulate",
        "--irregularity",
        "dip",
        "--speed",
        "7.5",
        "--duration",
        "0.05",
        "--model",
        "linear",
        "--control",
        "pid",
    )
    assert code == 0, err
    note, *rest = err.splitlines()
    assert "paper's Table 2 gains" in note and "--gains" in note
    assert [line.split(": ")[1] for line in rest] == ["warning"]  # the loop is unstable


def test_simulate_sample_time_is_the_actuators_line(capsys):
    """``--sample-time`` runs the PID and its one-sample computation delay on that clock;
    the actuator the text and the JSON report is that one."""
    argv = ["simulate", "--irregularity", "dip", "--speed", "7.5", "--duration", "0.05"]
    argv += ["--model", "linear", "--control", "pid", "--sample-time", "0.002"]
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    assert "1 sample delay at 0.002 s" in out
    code, js, err = run(capsys, *argv, "--json")
    assert code == 0, err
    assert json.loads(js)["linear"]["actuator"]["sample_time"] == 0.002


def test_static_text_gives_units(capsys):
    code, out, _ = run(capsys, "static", "--track", "rigid")
    assert code == 0
    rows = {line.split()[0]: line.split() for line in out.splitlines()[2:]}
    assert rows["carbody.z"][-1] == "mm" and rows["carbody.pitch"][-1] == "mrad"
    code, js, _ = run(capsys, "static", "--track", "rigid", "--json")
    z = json.loads(js)["displacements_m"]["carbody.z"]
    assert float(rows["carbody.z"][1]) == pytest.approx(z * 1e3, abs=1e-4)


def test_simulate_paper_gains_divergence_says_which_gains_ran(capsys):
    """The paper's gains on this vehicle: in the paper's loop (--ideal-actuator) the run
    diverges; on the preset's actuator (default) the force saturation bounds it, and the
    command warns that the sampled loop is unstable."""
    argv = ["simulate", "--irregularity", "dip", "--speed", "7.5", "--duration", "3"]
    argv += ["--model", "linear", "--track", "rigid", "--control", "pid", "--json"]
    code, _, err = run(capsys, *argv, "--ideal-actuator")
    note, error = err.splitlines()
    assert code == 1 and note.startswith("rrvctl simulate: note: ")
    assert error.startswith("rrvctl simulate: error: simulation diverged")
    assert "the paper's Table 2 gains were used (no --gains)" in error
    # the advice names the command whose output --gains takes (the default tune is the
    # engineering design, which --gains refuses)
    for line in (note, error):
        assert "`rrvctl tune --formulation paper --json > gains.json`" in line
        assert "`rrvctl tune --json > design.json` (the engineering design" in line
    code, out, err = run(capsys, *argv)
    note, warning = err.splitlines()
    assert code == 0 and warning.startswith("rrvctl simulate: warning: the sampled closed loop")
    assert "unstable" in warning and "saturation" in warning
    data = json.loads(out)["linear"]
    assert data["actuator"]["bandwidth_hz"] == 10.0
    # the command saturates at the rating; the servo (damping 0.7) overshoots it a little
    assert data["peak"]["actuator.front"] <= 1.2 * data["actuator"]["force_limit"]


def test_bode_control_draws_and_judges_the_sampled_loop(capsys, tmp_path):
    """The ideal-actuator optimum (bounce gains at the paper's bounds) behind the preset's servo
    and delay: ``bode --control`` reports the sampled loop unstable and warns that its curve is
    no steady-state response; ``--ideal-actuator`` (the paper's loop) is stable and labelled."""
    corner = tmp_path / "corner.json"
    corner.write_text(json.dumps({"channels": {"u1": {"kp": 8.2e7, "ki": 1e6, "kd": 9.2e5}}}))
    argv = ["bode", "--input", "track.profile", "--output", "carbody.acc_z", "--n", "40"]
    argv += ["--track", "rigid", "--control", "pid", "--gains", str(corner), "--json"]
    code, out, err = run(capsys, *argv)
    assert code == 0
    data = json.loads(out)
    assert data["loop"]["stability"] == "unstable" and not data["loop"]["ideal_actuator"]
    assert data["active"]["loop"] == "sampled" and data["active"]["control"] == "pid"
    assert "closed loop is unstable" in err
    code, text, _ = run(capsys, *argv[:-1])  # the text prints no margins for it
    assert code == 0 and "UNSTABLE, spectral radius" in text and "gain margin" not in text
    code, out, err = run(capsys, *argv, "--ideal-actuator")
    ideal = json.loads(out)
    assert code == 0 and "unstable" not in err
    assert ideal["loop"]["stability"] == "stable" and ideal["active"]["control"] == "pid-ideal"
    assert ideal["loop"]["actuator"]["order"] == 0
    # the two curves are different loops: near the crossover they differ by far more than 5 %
    f = np.asarray(data["freq_hz"])
    band = (f > 5) & (f < 40)
    ratio = (
        np.asarray(data["active"]["magnitude"])[band]
        / np.asarray(ideal["active"]["magnitude"])[band]
    )
    assert np.max(np.abs(np.log(ratio))) > 0.05


def test_tune_text_says_the_paper_loop_holds_an_absolute_height(capsys):
    argv = ["tune", "--formulation", "paper", "--channel", "u1", "--population", "4"]
    code, out, err = run(capsys, *argv, "--generations", "1")
    assert code == 0, err
    assert "gradient stroke: unbounded: the loop holds an absolute height" in out
    # the loop its margins belong to is named: the paper's ideal actuator, not a real one
    assert "sampled loop (the paper's ideal actuator, the PID sampled at 0.001 s" in out


def test_engineering_design_runs_in_bode_simulate_and_comfort(capsys, tmp_path):
    """The output of ``rrvctl tune --json`` (the engineering design) as ``--gains``: its exported
    discrete controller runs on the preset's actuator, and bode reports the very margins and
    spectral radius that tune did, comfort the Wb r.m.s. that tune did (same sampled loop)."""
    design = tmp_path / "design.json"
    code, out, _ = run(
        capsys, "tune", "--population", "4", "--generations", "1", "--speeds", "5,20",
        "--refine-evaluations", "300", "--json",
    )  # fmt: skip
    assert code == 0
    design.write_text(out)
    tuned = json.loads(out)
    pid = ["--control", "pid", "--gains", str(design)]
    code, out, err = run(
        capsys, "bode", "--input", "track.profile", "--output", "carbody.acc_z", "--n", "50",
        *pid, "--json",
    )  # fmt: skip
    assert code == 0 and err == ""
    loop = json.loads(out)["loop"]
    assert loop["sampled_spectral_radius"] == pytest.approx(tuned["sampled_spectral_radius"])
    for ch in ("u1", "u2"):
        for key in ("gain_margin_db", "phase_margin_deg", "sensitivity_peak"):
            assert loop["margins"][ch][key] == pytest.approx(tuned["margins"][ch][key], rel=1e-9)
    code, out, err = run(
        capsys, "comfort", "--irregularity", "fra:class=4,wavelength_min=0.5", "--speed", "5",
        "--method", "spectral", *pid, "--json",
    )  # fmt: skip
    assert code == 0 and err == ""
    wb = json.loads(out)["spectral"]["weighted_rms_wb"]
    assert wb == pytest.approx(tuned["comfort"]["active"]["carbody.acc_z"][0], rel=2e-3)
    # the FRA fit's own band (to 1.524 m): the run says the design was tuned on more of it
    code, out, err = run(
        capsys, "comfort", "--irregularity", "fra:class=4", "--speed", "5", "--method",
        "spectral", *pid, "--json",
    )  # fmt: skip
    assert code == 0
    assert "tuned on the track spectrum down to a 0.5 m wavelength" in err
    assert "stops at 1.524 m: add wavelength_min=0.5" in err
    assert json.loads(out)["spectral"]["weighted_rms_wb"] < wb  # less of the spectrum
    code, out, err = run(
        capsys, *DIP_RUN, "--model", "linear", "--track", "rigid", *pid, "--json",
    )  # fmt: skip
    assert code == 0 and err == ""
    data = json.loads(out)["linear"]
    assert data["success"] and data["actuator"]["bandwidth_hz"] == 10.0
    assert 0.0 < data["peak"]["actuator.front"] <= 1.2 * tuned["force_limit_n"]  # it acts


def test_tune_text_says_an_unstable_loop_has_no_margins(capsys):
    """The paper formulation behind a slow first-order lag: the sampled loop that tune reports
    is unstable, and its text says the printed crossings are no margins."""
    argv = ["tune", "--formulation", "paper", "--channel", "u1", "--population", "4"]
    argv += ["--generations", "1", "--actuator-bandwidth", "2", "--duration", "0.5"]
    code, text, err = run(capsys, *argv)
    assert code == 0, err
    assert "sampled loop (first-order actuator 2 Hz, 0 sample delay at 0.001 s): unstable" in text
    assert "unstable: these are the crossings of its loop gain, not margins" in text


def test_tune_text_says_when_no_candidate_was_feasible(capsys):
    """A 20 mm stroke at 20 m/s, below what the bounce channel alone can hold: every candidate
    of u1 is penalised, and the text says its gains are only the least infeasible, names the
    binding constraint and what to change; the run exits 3 (a design, but not a feasible one)."""
    argv = ["tune", "--population", "4", "--generations", "1", "--speeds", "20", "--channel", "u1"]
    code, out, err = run(capsys, *argv, "--stroke-limit", "0.02")
    assert code == 3, err
    assert "u1: no candidate met every constraint; these are the least infeasible" in out
    assert "binding constraints: stroke_3sigma" in out and "--stroke-limit" in out
    code, out, err = run(capsys, *argv)  # 50 mm: u1 has feasible candidates, no such line
    assert code == 0 and "u1: no candidate met" not in out


def test_a_stable_loop_short_of_the_margins_is_said_so():
    from rrvctl.cli._control import _short_margins

    good = {"gain_margin_db": 6.3, "phase_margin_deg": 46.0}
    assert _short_margins({"u1": good, "u2": good}) is None
    assert (
        _short_margins({"u1": {"gain_margin_db": None, "phase_margin_deg": float("inf")}}) is None
    )
    note = _short_margins({"u1": good, "u2": {"gain_margin_db": 5.9, "phase_margin_deg": -18.4}})
    assert "u1" not in note
    assert "u2 (gain margin 5.9 dB, phase margin -18.4 deg) below 6 dB / 45 deg" in note


BODE_PROFILE = ["bode", "--input", "track.profile", "--output", "carbody.acc_z", "--n", "40"]


def _spy_on_plot_bode(monkeypatch) -> dict:
    """``plots.plot_bode`` as it is, its artists kept under ``"artists"`` of the dict returned."""
    import rrvctl.plots as plots

    drawn = {}
    original = plots.plot_bode

    def spy(*args, **kwargs):
        drawn["artists"] = original(*args, **kwargs)
        return drawn["artists"]

    monkeypatch.setattr(plots, "plot_bode", spy)
    return drawn


def test_bode_of_an_unstable_loop_says_so_in_the_plot_and_prints_no_margins(
    capsys, tmp_path, monkeypatch
):
    """The paper's Table 2 gains behind the preset's servo and delay: an unstable sampled loop.
    The figure's title and legend say "UNSTABLE" (the curve dashed); the text has no active
    column, no reduction, no margins, and says why (spectral radius, dominant pole)."""
    drawn = _spy_on_plot_bode(monkeypatch)
    png = tmp_path / "x.png"
    argv = [*BODE_PROFILE, "--track", "rigid", "--control", "pid", "--plot", str(png)]
    code, text, err = run(capsys, *argv)
    assert code == 0 and png.exists() and "closed loop is unstable" in err
    mag_ax = drawn["artists"][0].axes
    legend = [t.get_text() for t in mag_ax.get_legend().get_texts()]
    assert legend[0] == "passive" and "UNSTABLE" in legend[1]
    assert "pid: closed loop UNSTABLE" in mag_ax.get_title()
    assert drawn["artists"][2].get_linestyle() == "--"
    assert re.search(r"margin -?[0-9]|Ms [0-9]|reduction \[%\]|  u[12]: ", text) is None
    assert text.splitlines()[1].split() == ["passive"]
    assert "UNSTABLE, spectral radius 1.00" in text and "growing at" in text
    code, out, _ = run(capsys, *argv[:-2], "--json")
    loop = json.loads(out)["loop"]
    assert loop["stability"] == "unstable" and loop["sampled_spectral_radius"] > 1.0
    assert f"near {loop['dominant_pole_hz']:.3g} Hz" in text


def test_bode_peaks_do_not_depend_on_the_grid(capsys):
    """The printed peaks are refined between the grid points: a grid of 150 and of 1500
    points give the same peak (a grid maximum alone differs by up to half a spacing)."""
    argv = [*BODE_PROFILE, "--track", "rigid", "--control", "skyhook", "--fmax", "50", "--json"]
    found = {}
    for n in (150, 1500):
        code, out, _ = run(capsys, *argv, "--n", str(n))
        assert code == 0
        found[n] = {e["band"]: e for e in json.loads(out)["peaks"]}
    for where in ("whole range", "car-body band"):
        for curve in ("passive", "skyhook"):
            coarse, fine = found[150][where][curve], found[1500][where][curve]
            assert coarse["magnitude"] == pytest.approx(fine["magnitude"], rel=2e-4)
            assert coarse["freq_hz"] == pytest.approx(fine["freq_hz"], rel=2e-3)


def test_bode_names_where_each_peak_reduction_is_taken(capsys, tmp_path, monkeypatch):
    """A stable loop: the peak reduction of the car-body band (0.1-4 Hz) and of the whole range,
    each from the peaks in its own range; the plot has no "unstable" in it."""
    drawn = _spy_on_plot_bode(monkeypatch)
    argv = [*BODE_PROFILE, "--track", "rigid", "--control", "skyhook", "--fmax", "50"]
    code, text, _ = run(capsys, *argv, "--plot", str(tmp_path / "x.png"))
    assert code == 0
    assert "UNSTABLE" not in drawn["artists"][0].axes.get_title()
    rows = {line.split("  ")[0]: line.split()[-1] for line in text.splitlines()}
    band = rows["peak reduction [%], car-body band 0.1-4 Hz"]
    whole = rows["peak reduction [%], whole range 0.1-50 Hz"]
    code, out, _ = run(capsys, *argv, "--json")
    data = json.loads(out)
    assert data["loop"]["stability"] == "stable" and "gain margin" in text
    peaks = {entry["band"]: entry for entry in data["peaks"]}
    assert peaks["car-body band"]["band_hz"] == [0.1, 4.0]

    def reduction(where):
        return 100 * (
            1 - peaks[where]["skyhook"]["magnitude"] / peaks[where]["passive"]["magnitude"]
        )

    expect_band, expect_whole = reduction("car-body band"), reduction("whole range")
    assert abs(expect_band - expect_whole) > 0.1  # the two are different numbers here
    assert float(band) == pytest.approx(expect_band, abs=0.051)
    assert float(whole) == pytest.approx(expect_whole, abs=0.051)


def test_a_phase_lead_crossover_far_from_minus_one_meets_the_margin():
    # -72 deg in python-control's signs: 72 deg from -1, a robust loop (an LQG's, e.g.)
    from rrvctl.cli._control import _short_margins

    lead = {"gain_margin_db": 16.8, "phase_margin_deg": -72.5}
    assert _short_margins({"u1": lead}) is None
    note = _short_margins({"u1": {"gain_margin_db": -4.0, "phase_margin_deg": -72.5}})
    assert "u1 (gain margin -4 dB) below" in note
