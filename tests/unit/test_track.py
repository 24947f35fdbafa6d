"""The track alone: its layers, ends and end distance; track-only files and their errors."""

import dataclasses
import json
import tomllib

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from rrvctl.cli import main
from rrvctl.exceptions import ParameterError
from rrvctl.frequency import receptance
from rrvctl.model import build_model
from rrvctl.model.track import rail_mesh, track_matrices
from rrvctl.parameters import SpringDamper, replace_path, track_from_dict
from rrvctl.presets import _preset_dir, load_preset, load_track

TRACK_FILE = _preset_dir() / "zhai2004_ballasted_track.toml"


def track_table() -> dict:
    with TRACK_FILE.open("rb") as handle:
        return tomllib.load(handle)["track"]


def two_layer(base):
    """The Zhai track without its ballast mass, shear and subgrade: the ballast spring in series
    with the subgrade becomes the one support spring of the sleeper (static value kept)."""
    k_b, k_s = base.ballast.stiffness, base.subgrade.stiffness
    return dataclasses.replace(
        base,
        ballast_mass=0.0,
        ballast_shear=None,
        subgrade=None,
        ballast=SpringDamper(k_b * k_s / (k_b + k_s), 3e4),
    )


def static_rail_deflection(track, x, force=1.0):
    """Static rail deflection [m] at ``x`` under a downward unit force there, and the ground
    reaction [N] (the sum of the forces of the springs to the ground)."""
    matrices = track_matrices(track)
    b = matrices.rail_interpolation(x)
    q = spla.spsolve(matrices.stiffness.tocsc(), -force * b)
    bottom = matrices.sleeper_dofs if track.two_layer else matrices.ballast_dofs
    k_ground = track.ballast.stiffness if track.two_layer else track.subgrade.stiffness
    return float(b @ q), float(np.sum(k_ground * q[bottom]))


def test_two_layer_track_is_valid_and_has_no_ballast_dofs(params):
    track = two_layer(params.track)
    matrices = track_matrices(track)
    assert matrices.ballast_dofs.size == 0
    assert not any(name.startswith("ballast.") for name in matrices.dof_names)
    assert matrices.n_dof == track_matrices(params.track).n_dof - track.n_sleepers
    # the coupled model and its modes build on it
    model = build_model(dataclasses.replace(params, track=track))
    assert model.n_dof == 10 + matrices.n_dof


def test_two_layer_static_stiffness_against_the_winkler_beam(params):
    """Beam on a Winkler foundation (Hetenyi 1946): ``k = 2 k_f / beta``, ``k_f = k_s / d``,
    ``beta = (k_f / 4 EI)^(1/4)``, ``k_s`` the pad in series with the support. The discrete
    supports under a load over a sleeper are within 1 % of it (0.2 % here)."""
    track = two_layer(params.track)
    k_s = 1 / (1 / track.pad.stiffness + 1 / track.ballast.stiffness)
    k_f = k_s / track.sleeper_spacing
    beta = (k_f / (4 * track.rail.bending_stiffness)) ** 0.25
    assert receptance(track, [0.01]).static_stiffness == pytest.approx(2 * k_f / beta, rel=0.01)


@pytest.mark.parametrize(
    "change, match",
    [
        ({"ballast_mass": 0.0}, r"`track.subgrade` must be omitted on a two-layer track"),
        ({"subgrade": None}, r"`track.subgrade` is required with a ballast mass"),
    ],
)
def test_inconsistent_layers_are_refused(params, change, match):
    with pytest.raises(ParameterError, match=match):
        dataclasses.replace(params.track, **change)


def test_no_ballast_shear_is_a_valid_ballasted_track(params):
    table = track_table()
    del table["ballast_shear"]
    track = track_from_dict(table)
    assert track.ballast_shear is None
    stiff = receptance(params, [0.01]).static_stiffness
    assert receptance(track, [0.01]).static_stiffness < stiff  # the shear spreads the load


@pytest.mark.parametrize("boundary", ["pinned", "clamped", "free"])
@pytest.mark.parametrize("end_distance", [0.0, 0.25, 0.6, 1.5])
def test_mesh_puts_the_sleepers_at_their_positions(params, boundary, end_distance):
    track = dataclasses.replace(params.track, boundary=boundary, end_distance=end_distance)
    node_x, sleeper_nodes = rail_mesh(track)
    assert node_x[0] == 0.0 and node_x[-1] == pytest.approx(track.length)
    assert track.length == pytest.approx(39 * 0.6 + 2 * end_distance)
    assert node_x[sleeper_nodes] == pytest.approx(track.sleeper_positions)
    assert np.all(np.diff(node_x) > 0) and np.max(np.diff(node_x)) <= 0.3 + 1e-12


def test_default_end_distance_is_one_spacing(params):
    assert params.track.end_distance == params.track.sleeper_spacing
    assert params.track.length == pytest.approx(41 * 0.6)


def test_free_rail_carries_its_whole_mass_and_load_to_the_ground(params):
    """Free ends: no node is constrained, so a unit translation of the rail nodes moves the
    whole rail mass m L, and a load reaches the ground entirely through the supports (pinned
    ends take a share at the rail ends)."""
    free = dataclasses.replace(params.track, boundary="free", end_distance=0.3)
    matrices = track_matrices(free)
    ones = np.zeros(matrices.n_dof)
    ones[matrices.node_dofs[:, 0]] = 1.0
    assert ones @ (matrices.mass @ ones) == pytest.approx(
        free.rail.mass_per_length * free.length, rel=1e-12
    )
    x_end = free.sleeper_positions[0]
    _, reaction = static_rail_deflection(free, x_end)
    assert reaction == pytest.approx(-1.0, rel=1e-9)
    pinned = dataclasses.replace(free, boundary="pinned")
    _, reaction = static_rail_deflection(pinned, x_end)
    assert abs(reaction) < 0.99


def test_ends_far_from_the_load_do_not_matter(params):
    """At the track centre, 20 bays from the ends, pinned, clamped and free ends give the same
    static stiffness; at the outer sleeper a free end is the softest."""
    centre = {
        b: receptance(replace_path(params, "track.boundary", b), [0.01]).static_stiffness
        for b in ("pinned", "clamped", "free")
    }
    assert centre["clamped"] == pytest.approx(centre["pinned"], rel=1e-6)
    assert centre["free"] == pytest.approx(centre["pinned"], rel=1e-6)
    at_end = {
        b: -static_rail_deflection(dataclasses.replace(params.track, boundary=b), 0.6)[0]
        for b in ("pinned", "clamped", "free")
    }
    assert at_end["free"] > at_end["pinned"] > at_end["clamped"]


# --------------------------------------------------------------------------------------------
# track-only files


def test_load_track_reads_a_track_preset_and_the_track_of_a_vehicle_preset(params):
    assert load_track("zhai2004_ballasted_track") == params.track
    assert load_track("talebitooti2017_road_rail") == params.track
    assert receptance(load_track("zhai2004_ballasted_track"), [10.0]).static_stiffness == (
        pytest.approx(receptance(params, [10.0]).static_stiffness, rel=1e-12)
    )


def write_track(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(TRACK_FILE.read_text() + text)
    return path


def test_errors_in_a_track_file_name_that_file(tmp_path):
    bad = write_track(tmp_path, "mytrack.toml", "\n[track.rail.extra]\nx = 1\n")
    with pytest.raises(ParameterError, match=r"^mytrack.toml: unknown key `track.rail.extra`"):
        load_track(str(bad))
    with pytest.raises(ParameterError, match=r"^mytrack.toml: unknown key `track.rail.extra`"):
        load_preset("talebitooti2017_road_rail", track=str(bad))
    text = TRACK_FILE.read_text().replace("stiffness = 6.5e7", "stiffness = -6.5e7")
    neg = tmp_path / "negpad.toml"
    neg.write_text(text)
    with pytest.raises(ParameterError, match=r"^negpad.toml: `track.pad.stiffness` must be > 0"):
        load_preset("talebitooti2017_road_rail", track=str(neg))
    few = tmp_path / "short.toml"
    few.write_text(TRACK_FILE.read_text().replace("n_sleepers = 40", "n_sleepers = 10"))
    with pytest.raises(ParameterError, match=r"^short.toml: `track.n_sleepers` must be >= 16"):
        load_preset("talebitooti2017_road_rail", track=str(few))


def test_cli_receptance_on_a_track_file(capsys, tmp_path):
    path = tmp_path / "two_layer.toml"
    text = TRACK_FILE.read_text()
    cut = text.index("[track.ballast_shear]")
    path.write_text(text[:cut].replace("ballast_mass = 531.4", "ballast_mass = 0.0"))
    code = main(["receptance", "--preset", str(path), "--n", "20", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    # the file's `[preset] name` (it copies the ballasted track's), not its file name
    assert data["preset"] == "zhai2004_ballasted_track" and len(data["freq_hz"]) == 20
    code = main(["receptance", "--preset", "zhai2004_ballasted_track", "--n", "5"])
    assert code == 0 and "static stiffness" in capsys.readouterr().out


def test_cli_track_file_error_names_the_file(capsys, tmp_path):
    bad = write_track(tmp_path, "mytrack.toml", "\n[track.rail.extra]\nx = 1\n")
    for argv in (
        ["modes", "--track-preset", str(bad)],
        ["receptance", "--preset", str(bad)],
    ):
        code = main(argv)
        err = capsys.readouterr().err
        assert code == 2
        assert "mytrack.toml: unknown key `track.rail.extra`" in err and "Traceback" not in err


# --------------------------------------------------------------------------------------------
# size limits and long tracks


def test_model_dofs_counts_the_new_tracks_without_assembly(params):
    from rrvctl.limits import model_dofs

    for track in (
        dataclasses.replace(params.track, boundary="clamped"),
        dataclasses.replace(params.track, boundary="free", end_distance=0.0),
        dataclasses.replace(params.track, n_sleepers=77, elements_per_span=3, end_distance=1.0),
        two_layer(params.track),
    ):
        assert model_dofs(track) == track_matrices(track).n_dof


def test_too_many_sleepers_refused_at_once(capsys):
    import time

    start = time.perf_counter()
    code = main(["modes", "--sleepers", "100000", "--fmax", "200", "--json"])
    err = capsys.readouterr().err
    assert code == 2 and "`--sleepers` = 100000 gives" in err
    assert time.perf_counter() - start < 5.0


def test_all_modes_of_a_long_track_refused_before_assembly(capsys, monkeypatch):
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", "0.5")
    code = main(["modes", "--sleepers", "400", "--all"])
    err = capsys.readouterr().err
    assert code == 2 and "the dense analysis of all 4828 states" in err
    assert "512 MiB memory limit" in err and "--force" not in err
    # without --all the default leaves the big dense analysis for the sparse one, and says so
    code = main(["modes", "--sleepers", "400", "--json"])
    captured = capsys.readouterr()
    assert code == 0 and json.loads(captured.out)["method"] == "sparse"
    assert "by the sparse path instead" in captured.err
    # --fmax takes the sparse path, within the same limit
    code = main(["modes", "--sleepers", "400", "--fmax", "20", "--json"])
    assert code == 0 and json.loads(capsys.readouterr().out)["method"] == "sparse"


def test_cli_sparse_modes_of_a_long_track(capsys):
    code = main(["modes", "--sleepers", "400", "--fmax", "45", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    assert data["method"] == "sparse" and data["fmax_hz"] == 45.0 and data["n_dof"] == 2414
    assert all(m["freq_hz"] <= 45.0 for m in data["modes"])
    labels = [m["label"] for m in data["modes"]]
    assert labels[:2] == ["carbody.bounce", "carbody.pitch"] and "wheelset1.bounce" in labels


# --------------------------------------------------------------------------------------------
# the Timoshenko rail in the parameters, the model and the simulator


@pytest.mark.parametrize(
    "change, match",
    [
        ({"theory": "rayleigh"}, r"`track.rail.theory` must be one of euler_bernoulli, timoshenko"),
        ({"theory": "timoshenko", "area": None}, r"`track.rail.area` \[m\^2\] is required with"),
        ({"shear_coefficient": -0.4}, r"`track.rail.shear_coefficient` must be > 0 \[-\]"),
    ],
)
def test_rail_theory_rules(change, match):
    table = track_table()
    table["rail"].update(change)
    if change.get("area", 0) is None:
        del table["rail"]["area"]
    with pytest.raises(ParameterError, match=match):
        track_from_dict(table)


def test_timoshenko_rail_in_the_coupled_model_and_the_simulator(params):
    """The simulator takes the Timoshenko track as it is (the contact rows are the element's
    shape functions): static wheel loads unchanged, the rail deflects more under them, and a
    run over a dip completes."""
    from rrvctl.excitation import CosineDip
    from rrvctl.simulate import simulate

    rail = dataclasses.replace(params.track.rail, theory="timoshenko")
    tim = build_model(replace_path(params, "track.rail", rail))
    base = build_model(params)
    np.testing.assert_allclose(tim.equilibrium.wheel_loads, base.equilibrium.wheel_loads)
    rail_z = lambda m: (m.contact_map @ m.equilibrium.q)[0] + m.equilibrium.q[6]  # noqa: E731
    assert rail_z(tim) < rail_z(base) < 0.0
    result = simulate(tim, CosineDip(length=1.0, depth=0.002), speed=10.0, duration=0.3)
    assert result.success


def test_each_layer_damps_across_its_own_spring():
    """The damping matrix of the ballasted track: the pad's damper between the rail above a
    sleeper and the sleeper, the ballast's between the sleeper and its ballast block, no
    damper between rail and ballast (Zhai's three layers, each its own spring-damper)."""
    track = load_track("zhai2004_ballasted_track")
    assert track.pad.damping != track.ballast.damping  # (7.5e4 and 5.88e4 N s/m)
    matrices = track_matrices(track)
    damping = matrices.damping.toarray()
    layers = zip(matrices.sleeper_nodes, matrices.sleeper_dofs, matrices.ballast_dofs, strict=True)
    for node, sleeper, ballast in layers:
        rail = matrices.node_dofs[node, 0]
        assert damping[rail, sleeper] == pytest.approx(-track.pad.damping, rel=1e-12)
        assert damping[sleeper, ballast] == pytest.approx(-track.ballast.damping, rel=1e-12)
        expected = track.pad.damping + track.ballast.damping
        assert damping[sleeper, sleeper] == pytest.approx(expected, rel=1e-12)
        assert damping[rail, ballast] == 0.0
