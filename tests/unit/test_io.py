"""Atomic writes: whole file or nothing, the permissions of a plain open(), parents created."""

import os
import stat

import numpy as np
import pytest

import rrvctl._io as io_module
from rrvctl._io import (
    atomic_path,
    check_output_path,
    is_temporary_name,
    probe_folder,
    read_json,
    read_text,
    remove_stale_temporaries,
    write_text_atomic,
)
from rrvctl.exceptions import ParameterError
from rrvctl.plots import new_figure, save_figure
from rrvctl.simulate import SimulationResult

posix_modes = pytest.mark.skipif(os.name != "posix", reason="POSIX permission bits")


@pytest.fixture(params=[0o022, 0o077], ids=["umask022", "umask077"])
def umask(request):
    """Run the test under a known umask, then restore the caller's."""
    previous = os.umask(request.param)
    yield request.param
    os.umask(previous)


def _mode(path):
    return stat.S_IMODE(path.stat().st_mode)


def _plain_open_mode(tmp_path):
    """The mode ``open(..., "w")`` gives a new file under the current umask."""
    probe = tmp_path / "probe"
    with open(probe, "w"):
        pass
    mode = _mode(probe)
    probe.unlink()
    return mode


@posix_modes
def test_written_file_is_whole_with_the_mode_of_a_plain_open(tmp_path, umask):
    expected = 0o666 & ~umask
    assert _plain_open_mode(tmp_path) == expected
    target = tmp_path / "report.md"
    assert write_text_atomic(target, "# Report\nμ = 0.3\n") == target
    assert target.read_text(encoding="utf-8") == "# Report\nμ = 0.3\n"
    assert _mode(target) == expected
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.md"]


@posix_modes
def test_replacing_a_file_keeps_its_permissions(tmp_path, umask):
    target = tmp_path / "results.json"
    target.write_text("old")
    target.chmod(0o600)  # a private file stays private
    write_text_atomic(target, "new")
    assert target.read_text() == "new"
    assert _mode(target) == 0o600
    target.chmod(0o664)  # a shared one stays shared, whatever the umask
    write_text_atomic(target, "newer")
    assert _mode(target) == 0o664


@pytest.mark.parametrize("error", [RuntimeError, KeyboardInterrupt])
def test_failure_leaves_the_target_unchanged_and_no_temporary_file(tmp_path, error):
    target = tmp_path / "checkpoint.json"
    target.write_text("previous, complete")
    with pytest.raises(error, match="interrupted"):
        with atomic_path(target) as tmp:
            tmp.write_text("half a fi")
            raise error("interrupted")
    assert target.read_text() == "previous, complete"
    assert [p.name for p in tmp_path.iterdir()] == ["checkpoint.json"]


def test_failure_does_not_create_a_missing_target(tmp_path):
    target = tmp_path / "figure.png"
    with pytest.raises(ValueError, match="bad format"):
        with atomic_path(target, suffix=".png"):
            raise ValueError("bad format")
    assert list(tmp_path.iterdir()) == []


def test_parent_folders_are_created(tmp_path):
    target = tmp_path / "a" / "b" / "c.txt"
    write_text_atomic(target, "deep")
    assert target.read_text() == "deep"
    assert sorted(p.name for p in target.parent.iterdir()) == ["c.txt"]


def test_temporary_file_is_hidden_next_to_the_target_with_the_suffix(tmp_path):
    target = tmp_path / "run.npz"
    with atomic_path(target, suffix=".npz") as tmp:
        assert tmp.parent == tmp_path
        assert tmp.name.startswith(".rrvctl-tmp-run.npz-")
        assert tmp.name.endswith(".partial.npz")
        assert tmp.is_file() and tmp.stat().st_size == 0
        assert not target.exists()  # nothing is renamed before the block ends
        np.savez(tmp, time=np.arange(3.0))  # name ends in .npz: numpy appends nothing
    with np.load(target) as data:
        np.testing.assert_array_equal(data["time"], [0.0, 1.0, 2.0])
    assert [p.name for p in tmp_path.iterdir()] == ["run.npz"]


def test_temporary_names_do_not_collide(tmp_path):
    target = tmp_path / "same.txt"
    with atomic_path(target) as first, atomic_path(target) as second:
        assert first != second
        first.write_text("first")
        second.write_text("second")
    assert target.read_text() == "first"  # the outer block ends last and wins
    assert [p.name for p in tmp_path.iterdir()] == ["same.txt"]


def test_a_signal_just_after_the_temporary_file_is_made_leaves_nothing(tmp_path, monkeypatch):
    """A signal's exception can come between any two bytecodes, e.g. right after ``os.open``
    has created the temporary file and before the write's clean-up is armed."""
    real_open = os.open

    def interrupted_open(*args, **kwargs):
        os.close(real_open(*args, **kwargs))
        raise KeyboardInterrupt

    monkeypatch.setattr("rrvctl._io.os.open", interrupted_open)
    with pytest.raises(KeyboardInterrupt):
        write_text_atomic(tmp_path / "run.u1.json", "{}")
    assert list(tmp_path.iterdir()) == []


def test_a_name_taken_by_another_file_is_never_removed(tmp_path, monkeypatch):
    import rrvctl._io as io_module

    taken = tmp_path / ".rrvctl-tmp-run.json-0000000000000000.partial"
    taken.write_text("another writer's")
    names = iter(["0000000000000000", "1111111111111111"])
    monkeypatch.setattr(io_module.secrets, "token_hex", lambda n: next(names))
    with pytest.raises(RuntimeError), atomic_path(tmp_path / "run.json") as tmp:
        assert tmp.name == ".rrvctl-tmp-run.json-1111111111111111.partial"
        raise RuntimeError
    assert sorted(p.name for p in tmp_path.iterdir()) == [taken.name]


def test_fsync_flushes_the_temporary_file_before_the_rename(tmp_path, monkeypatch):
    target = tmp_path / "checkpoint.json"
    synced = []
    real_fsync = os.fsync

    def fsync(fd):
        synced.append(target.exists())
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync)
    write_text_atomic(target, "{}", fsync=True)
    assert synced == [False]
    write_text_atomic(tmp_path / "report.md", "text")
    assert synced == [False]  # not asked for, not done


def _result():
    time = np.linspace(0.0, 1.0, 5)
    return SimulationResult(
        time=time,
        signals={"carbody.z": np.sin(time)},
        peak={"carbody.z": 1.0},
        rms={"carbody.z": 0.5},
        contact_loss=[[]],
        contact_loss_s=[0.0],
        success=True,
        message="ok",
        provenance={"preset": "test"},
    )


@posix_modes
@pytest.mark.parametrize(
    "name, write",
    [
        ("figure.png", lambda path: save_figure(new_figure()[0], path, dpi=20)),
        ("figure", lambda path: save_figure(new_figure()[0], path, dpi=20)),
        ("run.npz", lambda path: _result().to_npz(path)),
        ("run", lambda path: _result().to_npz(path)),
        ("run.csv", lambda path: _result().to_csv(path)),
    ],
    ids=["save_figure-png", "save_figure-bare", "to_npz", "to_npz-bare", "to_csv"],
)
def test_package_writers_are_atomic_and_shareable(tmp_path, umask, name, write):
    target = tmp_path / "out" / name
    assert write(target) == target
    assert sorted(p.name for p in target.parent.iterdir()) == [name]  # as named, nothing else
    assert _mode(target) == 0o666 & ~umask


def test_results_and_figures_read_back(tmp_path):
    result = _result()
    back = SimulationResult.from_npz(result.to_npz(tmp_path / "run"))
    np.testing.assert_array_equal(back["carbody.z"], result["carbody.z"])
    save_figure(new_figure()[0], tmp_path / "figure", dpi=20)
    assert (tmp_path / "figure").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"  # no suffix: PNG
    save_figure(new_figure()[0], tmp_path / "figure.svg")
    assert b"<svg" in (tmp_path / "figure.svg").read_bytes()[:500]


# --------------------------------------------------------------------------------------------
# temporaries of killed writes: which names are removed

STAMP = "0123456789abcdef"  # the 16 hex digits of a temporary's name


def test_only_the_names_atomic_path_gives_are_temporaries():
    assert is_temporary_name(f".rrvctl-tmp-run.json-{STAMP}.partial")
    assert is_temporary_name(f".rrvctl-tmp-a.png-{STAMP}.partial.png", "a.png")
    assert not is_temporary_name(f".rrvctl-tmp-a.png-{STAMP}.partial.png", "b.png")
    for name in (
        f".rrvctl-tmp-run.json-{STAMP}.partial.json~",  # an editor's backup of one
        f".rrvctl-tmp-run.json-{STAMP}.partial-notes",
        ".rrvctl-tmp-run.json-0123abcd.partial",  # 8 hex digits
        f".rrvctl-tmp-run.json-{STAMP}0.partial",  # 17 hex digits
        f"rrvctl-tmp-run.json-{STAMP}.partial",  # not hidden
    ):
        assert not is_temporary_name(name), name


@pytest.mark.skipif(not hasattr(os, "symlink"), reason="symbolic links")
def test_stale_removal_takes_only_regular_temporaries_not_links_or_a_users_files(tmp_path):
    stale = tmp_path / f".rrvctl-tmp-run.json-{STAMP}.partial"
    stale.write_bytes(b"")
    mine = tmp_path / "mine.json"
    mine.write_text("mine")
    link = tmp_path / f".rrvctl-tmp-run.json-{'f' * 16}.partial"
    link.symlink_to(mine)
    folder = tmp_path / f".rrvctl-tmp-run.json-{'e' * 16}.partial"
    folder.mkdir()
    users = [f".rrvctl-tmp-run.json-{STAMP}.partial.json~", ".notes.20241231.txt"]
    for name in users:
        (tmp_path / name).write_text("mine")
    assert remove_stale_temporaries(tmp_path) == [stale]
    assert link.is_symlink() and mine.read_text() == "mine" and folder.is_dir()
    assert all((tmp_path / name).read_text() == "mine" for name in users)
    assert remove_stale_temporaries(tmp_path / "missing") == []


def test_stale_temporaries_of_a_long_named_target_are_found(tmp_path):
    name = "y" * 236 + ".npz"  # its temporary's name keeps only the start of it
    with atomic_path(tmp_path / name, suffix=".npz") as tmp:
        leftover = tmp_path / tmp.name
    leftover.write_bytes(b"")  # as a killed write leaves it
    assert is_temporary_name(leftover.name, name)
    assert remove_stale_temporaries(tmp_path, target="z" * 236 + ".npz") == []
    assert remove_stale_temporaries(tmp_path, target=name) == [leftover]
    assert [p.name for p in tmp_path.iterdir()] == [name]


# --------------------------------------------------------------------------------------------
# input files: size limit, bad bytes


def test_input_of_exactly_the_size_limit_is_read_and_one_byte_more_refused(tmp_path, monkeypatch):
    monkeypatch.setattr(io_module, "INPUT_LIMIT_BYTES", 8)
    at = tmp_path / "at.json"
    at.write_bytes(b'"123456"')  # 8 bytes
    assert read_json(at, what="gains file") == "123456"
    over = tmp_path / "over.json"
    over.write_bytes(b'"1234567"')  # 9 bytes
    with pytest.raises(ParameterError, match=r"gains file '.*over\.json' is larger than"):
        read_json(over, what="gains file")


def test_a_non_utf8_byte_is_named_with_its_line_counted_from_one(tmp_path):
    path = tmp_path / "profile.csv"
    path.write_bytes("x,z\n0,0\n1,caf\u00e9\n".encode("latin-1"))
    with pytest.raises(ParameterError, match=r"is not UTF-8 text \(byte 0xe9 on line 3\)"):
        read_text(path, what="profile file")
    path.write_bytes(b"\xff")
    with pytest.raises(ParameterError, match=r"\(byte 0xff on line 1\)"):
        read_text(path, what="profile file")


# --------------------------------------------------------------------------------------------
# output paths and the CSV of a result


@pytest.mark.skipif(not hasattr(os, "pathconf"), reason="POSIX pathconf")
def test_output_name_of_exactly_the_folders_limit_is_accepted_and_leaves_no_probe(tmp_path):
    name_max = os.pathconf(tmp_path, "PC_NAME_MAX")
    fits = tmp_path / ("r" * (name_max - 4) + ".csv")
    assert check_output_path(fits, what="`--out`") == fits
    assert list(tmp_path.iterdir()) == []  # the probe file is removed, nothing is created
    over = tmp_path / ("r" * (name_max - 3) + ".csv")
    with pytest.raises(ParameterError, match=r"`--out` '.*\.csv' cannot be written: "):
        check_output_path(over, what="`--out`")
    assert list(tmp_path.iterdir()) == []


def test_probing_a_folder_leaves_nothing_and_a_missing_one_raises(tmp_path):
    probe_folder(tmp_path)
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(FileNotFoundError):
        probe_folder(tmp_path / "missing")
    assert list(tmp_path.iterdir()) == []


def test_csv_has_time_then_each_signal_under_its_own_header(tmp_path):
    result = SimulationResult(
        time=np.array([0.0, 0.5]),
        signals={"carbody.z": np.array([1.0, 2.0]), "carbody.acc_z": np.array([-3.0, 4.5])},
        peak={},
        rms={},
        contact_loss=[[]],
        contact_loss_s=[0.0],
        success=True,
        message="ok",
        provenance={"preset": "test"},
    )
    path = result.to_csv(tmp_path / "run.csv")
    assert path.read_bytes() == (
        b'# rrvctl simulation; provenance: {"preset": "test"}\n'
        b"time,carbody.z,carbody.acc_z\r\n0.0,1.0,-3.0\r\n0.5,2.0,4.5\r\n"
    )
    assert [p.name for p in tmp_path.iterdir()] == ["run.csv"]
