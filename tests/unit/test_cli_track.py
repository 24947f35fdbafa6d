"""The track on the command line: a smooth rail, the track preset's name, the scope of a
partial spectrum's stability verdict and the size limits of ``modes``."""

import json

import numpy as np
import pytest

from rrvctl.cli import main
from rrvctl.presets import load_preset


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("name", ["none", "smooth", "None"])
def test_smooth_rail_on_rigid_track_stays_at_equilibrium(capsys, name):
    """No irregularity, no track: nothing moves, each wheel carries its static load."""
    code, out, err = run(
        capsys, "simulate", "--irregularity", name, "--track", "rigid", "--speed", "20",
        "--duration", "0.2", "--json",
    )  # fmt: skip
    assert code == 0, err
    data = json.loads(out)
    for law in ("linear", "nonlinear"):
        peak, rms = data[law]["peak"], data[law]["rms"]
        static = rms["contact1.force"]
        assert static > 10e3  # [N], a quarter of the vehicle's weight at least
        for i in range(1, 5):
            assert peak[f"contact{i}.force"] == pytest.approx(static, rel=1e-9)
        for key in ("carbody.acc_z", "carbody.acc_pitch", "carbody.z", "secondary1.stroke"):
            assert abs(peak[key]) < 1e-12  # exactly zero up to round-off of ~g-sized terms


def test_smooth_rail_in_the_window_gives_the_sleeper_passing_lines_only(capsys, tmp_path):
    """On the elastic track the moving contact points cross the sleepers: the only excitation
    left is the sleeper-passing frequency V / d and its harmonics."""
    out_file = tmp_path / "smooth.npz"
    speed = 33.3
    code, _, err = run(
        capsys, "simulate", "--irregularity", "none", "--frame", "window", "--model",
        "nonlinear", "--speed", str(speed), "--duration", "1", "--out", str(out_file),
    )  # fmt: skip
    assert code == 0, err
    data = np.load(out_file)
    t = data["time"]
    f_pass = speed / load_preset("talebitooti2017_road_rail").track.sleeper_spacing  # [Hz]
    steady = t > 0.2  # [s]
    for name in ("contact1.force", "contact4.force", "wheelset1.acc_z"):
        x = data[f"signal:{name}"][steady]
        x = x - x.mean()
        power = np.abs(np.fft.rfft(x * np.hanning(x.size))) ** 2
        freq = np.fft.rfftfreq(x.size, t[1] - t[0])
        order = np.round(freq / f_pass)
        near = (order >= 1) & (np.abs(freq - order * f_pass) < 3.0)  # 3 Hz: ~2.5 bins
        assert np.ptp(x) > 0  # the sleepers are felt
        assert power[near].sum() > 0.99 * power.sum(), name


@pytest.mark.parametrize("preset", ["zhai2004_ballasted_track", "talebitooti2017_road_rail"])
def test_receptance_json_names_the_preset_not_its_file(capsys, tmp_path, preset):
    """A preset copied under another file name keeps its ``[preset] name`` in the result."""
    from rrvctl.presets import _resolve

    text = _resolve(preset).read_text(encoding="utf-8")
    assert f'name = "{preset}"' in text
    copy = tmp_path / "my_copy.toml"
    copy.write_text(text.replace(f'name = "{preset}"', 'name = "renamed_track"'), "utf-8")
    argv = ("receptance", "--sleepers", "20", "--n", "3", "--json", "--preset")
    code, out, err = run(capsys, *argv, str(copy))
    assert code == 0, err
    assert json.loads(out)["preset"] == "renamed_track"
    code, out, err = run(capsys, *argv, preset)
    assert code == 0, err
    assert json.loads(out)["preset"] == preset


def test_a_partial_spectrum_says_its_verdict_covers_only_the_modes_found(capsys, monkeypatch):
    """``--fmax`` on the sparse path: the rail's undamped pinned-pinned modes lie above 200 Hz,
    so the verdict "stable" holds for the modes below 200 Hz only, and says so."""
    import rrvctl.modal

    monkeypatch.setattr(rrvctl.modal, "SPARSE_ABOVE", 0)  # the sparse path on a short track
    argv = ("modes", "--sleepers", "20", "--fmax", "200")
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["method"] == "sparse"
    verdict = data["stability"]
    n = len(data["modes"])
    assert verdict["n_poles"] == n and verdict["scope_fmax_hz"] == 200.0
    assert verdict["scope"] == f"of the {n} modes below 200 Hz"
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    assert f"stability: {verdict['kind']} of the {n} modes below 200 Hz (" in out
    # every mode: the scope is the whole spectrum, and the text does not restrict it
    code, out, err = run(capsys, "modes", "--sleepers", "20", "--json")
    whole = json.loads(out)["stability"]
    assert whole["scope_fmax_hz"] is None and whole["scope"].startswith("all ")
    assert whole["kind"] == "marginal"  # the undamped rail modes the partial run cannot see
    code, out, err = run(capsys, "modes", "--sleepers", "20")
    assert "modes below" not in out.splitlines()[-1]


@pytest.fixture
def no_long_work(monkeypatch):
    """Fail the test if a long track is assembled or any modal analysis runs."""
    import rrvctl.modal
    import rrvctl.model

    build = rrvctl.model.build_model

    def short_only(params, **kwargs):
        assert params.track.n_sleepers <= 100, "a long track was assembled"
        return build(params, **kwargs)

    def never(*args, **kwargs):
        raise AssertionError("the analysis ran")

    monkeypatch.setattr(rrvctl.model, "build_model", short_only)
    monkeypatch.setattr(rrvctl.modal, "modal_analysis", never)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (("--sleepers", "40000", "--fmax", "200"), r"sparse analysis of the ~\d+ modes below 200 "
         r"Hz of 240014 DOF: about [\d.]+ h and [\d.]+ [GT]iB; more than the 10 min limit"),
        (("--sleepers", "1000", "--fmax", "1e9"), r"more than half of the model's 6014"),
        (("--sleepers", "1000", "--all"), r"dense analysis of all 12028 states of 6014 DOF: "
         r"about [\d.]+ min"),
    ],
)  # fmt: skip
def test_modes_beyond_the_limits_are_refused_before_the_work(capsys, no_long_work, argv, message):
    import re

    code, out, err = run(capsys, "modes", *argv)
    assert code == 2 and not out
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert re.search(message, err), err
    # --force goes past the time estimate, never past the memory limit
    from rrvctl.limits import memory_limit_bytes

    size = re.search(r"and ([\d.e+]+) (MiB|GiB|TiB)", err)
    need = float(size.group(1)) * {"MiB": 2**20, "GiB": 2**30, "TiB": 2**40}[size.group(2)]
    assert ("--force" in err) is (need <= memory_limit_bytes())


def test_modes_force_runs_past_the_estimate_with_a_warning(capsys, monkeypatch):
    import rrvctl.modal

    monkeypatch.setattr(rrvctl.modal, "MAX_MODAL_SECONDS", 1e-9)
    code, out, err = run(capsys, "modes", "--sleepers", "16", "--all")
    assert code == 2 and "more than the" in err
    code, out, err = run(capsys, "modes", "--sleepers", "16", "--all", "--force")
    assert code == 0 and "carbody.bounce" in out
    assert "warning:" in err and "running it anyway (--force)" in err


def test_modes_default_takes_the_sparse_path_when_dense_is_slow_and_says_so(capsys, monkeypatch):
    import rrvctl.modal

    code, out, err = run(capsys, "modes", "--sleepers", "20", "--json")
    assert code == 0 and json.loads(out)["method"] == "dense" and not err
    monkeypatch.setattr(rrvctl.modal, "DENSE_SLOW_SECONDS", 1e-9)
    code, out, err = run(capsys, "modes", "--sleepers", "20", "--json")
    assert code == 0
    data = json.loads(out)
    assert data["method"] == "sparse" and data["fmax_hz"] == 120.0
    assert data["stability"]["scope"].endswith("modes below 120 Hz")
    assert "note: the dense analysis of all" in err and "by the sparse path instead" in err


@pytest.mark.parametrize(("sleepers", "fmax"), [(60, 200.0), (90, 120.0)])
def test_modal_cost_counts_the_modes_of_the_sparse_path(sleepers, fmax):
    """The estimate's mode count, extrapolated from two short tracks, is the sparse path's."""
    from rrvctl.modal import modal_analysis, modal_cost
    from rrvctl.model import build_model
    from rrvctl.parameters import replace_path

    params = replace_path(load_preset(), "track.n_sleepers", sleepers)
    cost = modal_cost(params, fmax=fmax, method="sparse")
    found = len(modal_analysis(build_model(params), fmax=fmax, method="sparse"))
    assert cost.method == "sparse" and cost.refusal is None
    assert cost.n_modes == pytest.approx(found, rel=0.05)
    dense = modal_cost(params, method="dense")
    assert dense.n_modes == 2 * dense.n_dof and dense.seconds < cost.seconds * 1e3


def _vehicle_presets():
    from rrvctl.presets import list_presets

    return [p.name for p in list_presets() if p.kind == "vehicle"]


def test_decay_length_is_the_winkler_closed_form():
    """``1 / beta = (4 E I / k)^(1/4)``, ``k`` the support springs in series per spacing."""
    from rrvctl.model.track import decay_length, foundation_stiffness

    track = load_preset("zhai2009_double_deck_coach").track
    springs = [track.pad.stiffness, track.ballast.stiffness, track.subgrade.stiffness]
    k = 1.0 / sum(1.0 / s for s in springs) / track.sleeper_spacing  # [N/m^2]
    assert foundation_stiffness(track) == pytest.approx(k, rel=1e-12)
    ei = track.rail.youngs_modulus * track.rail.second_moment  # [N m^2]
    assert decay_length(track) == pytest.approx((4 * ei / k) ** 0.25, rel=1e-12)
    assert 0.5 < decay_length(track) < 1.5  # [m], a ballasted main-line track


@pytest.mark.parametrize("frame", ["fixed", "window"])
@pytest.mark.parametrize("name", _vehicle_presets())
def test_track_sleepers_needed_is_the_fewest_that_keep_the_clearance(name, frame):
    from rrvctl.model.track import decay_length
    from rrvctl.parameters import replace_path
    from rrvctl.simulate import END_DECAY_LENGTHS, track_sleepers_needed

    params = load_preset(name)
    needed = track_sleepers_needed(params, frame=frame)
    clear = END_DECAY_LENGTHS * decay_length(params.track)
    clear += params.track.sleeper_spacing if frame == "window" else 0.0
    for n, enough in ((needed, True), (needed - 1, False)):
        track = replace_path(params, "track.n_sleepers", n).track
        gap = (track.length - params.vehicle.length_over_wheels) / 2  # [m], wheel to rail end
        assert (gap >= clear - 1e-9) is enough, (n, gap, clear)


@pytest.mark.parametrize("name", _vehicle_presets())
def test_window_on_every_vehicle_is_as_long_as_needed_or_refused(capsys, name):
    """Every shipped vehicle: too few ``--sleepers`` refused naming the count; the preset's
    track lengthened to the count, and then the window's contact force within 1 % of a window
    30 sleepers longer, over a dip."""
    from rrvctl.simulate import track_sleepers_needed

    needed = track_sleepers_needed(load_preset(name), frame="window")
    argv = ("simulate", "--preset", name, "--frame", "window", "--model", "nonlinear",
            "--irregularity", "dip:length=2,depth=0.002", "--speed", "33.3", "--duration",
            "0.8", "--json")  # fmt: skip
    code, out, err = run(capsys, *argv, "--sleepers", str(needed - 1))
    assert code == 2 and not out
    assert f"needs at least {needed} sleepers" in err and "decay lengths" in err
    code, out, err = run(capsys, *argv)
    assert code == 0, err
    short = load_preset(name).track.n_sleepers < needed
    assert (f"running on {needed} sleepers" in err) is short
    peak = json.loads(out)["nonlinear"]["peak"]
    code, out, err = run(capsys, *argv, "--sleepers", str(needed + 30))
    assert code == 0 and not err
    long = json.loads(out)["nonlinear"]["peak"]
    for key in ("contact1.force", "contact4.force", "carbody.acc_z"):
        assert peak[key] == pytest.approx(long[key], rel=0.01), key


def test_manchester_window_agrees_with_the_moving_vehicle(capsys):
    """The Manchester vehicle over a 2 mm dip at 33.3 m/s; its preset's
    40-sleeper track put the outer wheels 1.5 m from the rail ends (+92 % on the contact-force
    peak). On the track sized for it the window is within 1 % of the moving vehicle; and on
    smooth track the window's contact force swings as the long window's."""
    argv = ("simulate", "--preset", "iwnicki1998_manchester_benchmark", "--model", "nonlinear",
            "--speed", "33.3", "--duration", "2", "--json")  # fmt: skip
    dip = ("--irregularity", "dip:length=2,depth=0.002")
    peaks = {}
    for frame in ("window", "moving"):
        code, out, err = run(capsys, *argv, *dip, "--frame", frame)
        assert code == 0, err
        peaks[frame] = json.loads(out)["nonlinear"]["peak"]["contact1.force"]
    assert 60e3 < peaks["moving"] < 75e3  # [N]
    assert peaks["window"] == pytest.approx(peaks["moving"], rel=0.01)
    smooth = ("--irregularity", "none", "--frame", "window", "--duration", "0.5")
    code, out, err = run(capsys, *argv, *smooth)
    assert code == 0, err
    sized = json.loads(out)["nonlinear"]["peak"]["contact1.force"]
    code, out, err = run(capsys, *argv, *smooth, "--sleepers", "100")
    long = json.loads(out)["nonlinear"]["peak"]["contact1.force"]
    assert sized == pytest.approx(long, rel=0.01)


def test_every_command_names_the_track_preset_that_ran(capsys, tmp_path):
    """``track_preset`` in each command's JSON: the vehicle preset's track, the
    ``--track-preset`` file's ``[preset] name`` in its place, null on rigid rails."""
    from rrvctl.presets import _resolve

    text = _resolve("zhai2004_ballasted_track").read_text(encoding="utf-8")
    mine = tmp_path / "mine.toml"
    mine.write_text(text.replace('name = "zhai2004_ballasted_track"', 'name = "my_track"'), "utf-8")
    short = ("--speed", "20", "--duration", "0.05", "--model", "linear")
    commands = {
        "static": ("static",),
        "modes": ("modes", "--fmax", "3"),
        "bode": ("bode", "--n", "3", "--input", "track.profile", "--output", "carbody.acc_z"),
        "simulate": ("simulate", "--irregularity", "dip", *short),
    }
    for name, argv in commands.items():
        for extra, expected in (
            ((), "zhai2004_ballasted_track"),
            (("--track-preset", str(mine)), "my_track"),
            (("--track", "rigid"), None),
        ):
            code, out, err = run(capsys, *argv, *extra, "--json")
            assert code == 0, (name, extra, err)
            data = json.loads(out)
            run_data = data["linear"] if name == "simulate" else data
            assert run_data["track_preset"] == expected, (name, extra)
    for argv, expected in ((("--preset", str(mine)), "my_track"), ((), "zhai2004_ballasted_track")):
        code, out, err = run(capsys, "receptance", "--n", "3", "--sleepers", "20", *argv, "--json")
        assert code == 0, err
        assert json.loads(out)["track_preset"] == expected
