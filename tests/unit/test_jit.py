"""Compiled kernels in a read-only installation with a read-only home folder (rrvctl._jit)."""

from __future__ import annotations

import os
import shlex
import shutil
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from rrvctl import _jit

ROOT = Path(__file__).resolve().parents[2]

IMPORT = textwrap.dedent(
    """
    import rrvctl.simulate._kernels, rrvctl.tuning.problem
    from numba.core import config
    print(config.CACHE_DIR)
    """
)

SIMULATE = textwrap.dedent(
    """
    from numba.core import config
    from rrvctl.excitation import surface_irregularity
    from rrvctl.model import build_model
    from rrvctl.presets import load_preset
    from rrvctl.simulate import simulate

    model = build_model(load_preset())
    run = simulate(model, surface_irregularity(), speed=7.5, duration=0.4, contact="linear")
    print(config.CACHE_DIR)
    print(run.success, run.peak["carbody.acc_z"])
    """
)


def _read_only_run(tmp_path: Path, code: str) -> subprocess.CompletedProcess:
    """Run ``code`` with rrvctl installed in a read-only folder and HOME read-only.

    As a normal user the folders lose their write permission; as root (who writes anyway) they
    are bind-mounted read-only in a private mount namespace (``unshare``), or the test skips.
    """
    install, home, tmp = tmp_path / "install", tmp_path / "home", tmp_path / "tmp"
    shutil.copytree(
        ROOT / "rrvctl", install / "rrvctl", ignore=shutil.ignore_patterns("__pycache__")
    )
    home.mkdir()
    tmp.mkdir()
    # the cache of the optimised build is what is checked (``NUMBA_OPT=0`` caches nothing)
    dropped = ("XDG_CACHE_HOME", "NUMBA_CACHE_DIR", "NUMBA_OPT")
    env = {k: v for k, v in os.environ.items() if k not in dropped}
    # matplotlib (imported by python-control) has its own fallback, with a warning: quiet it
    env.update(HOME=str(home), TMPDIR=str(tmp), PYTHONPATH=str(install), MPLCONFIGDIR=str(tmp))
    command = [sys.executable, "-c", code]
    if os.geteuid() == 0:
        if shutil.which("unshare") is None:
            pytest.skip("running as root without unshare: no way to make a folder read-only")
        mounts = " && ".join(
            f"mount --bind {shlex.quote(str(d))} {shlex.quote(str(d))} && "
            f"mount -o remount,bind,ro {shlex.quote(str(d))}"
            for d in (install, home)
        )
        probe = subprocess.run(
            ["unshare", "--user", "--map-root-user", "--mount", "sh", "-c", mounts],
            capture_output=True,
        )
        if probe.returncode:
            pytest.skip(f"running as root and unshare cannot mount: {probe.stderr.decode()}")
        command = [
            "unshare",
            "--user",
            "--map-root-user",
            "--mount",
            "sh",
            "-c",
            f"{mounts} && exec {shlex.join(command)}",
        ]
        return subprocess.run(command, env=env, cwd=home, capture_output=True, text=True)
    for folder in (install, home):
        for path in [folder, *folder.rglob("*")]:
            path.chmod(path.stat().st_mode & ~(stat.S_IWUSR | stat.S_IWGRP | stat.S_IWOTH))
    try:
        return subprocess.run(command, env=env, cwd=home, capture_output=True, text=True)
    finally:
        for folder in (install, home):
            for path in [folder, *folder.rglob("*")]:
                path.chmod(path.stat().st_mode | stat.S_IWUSR)


def _private_cache(tmp_path: Path) -> str:
    uid = os.getuid() if hasattr(os, "getuid") else 0
    return str(tmp_path / "tmp" / f"rrvctl-{uid}" / "numba")


@pytest.mark.skipif(sys.platform == "win32", reason="POSIX permissions")
def test_kernels_import_in_a_read_only_install(tmp_path):
    """Without a writable cache folder, numba refuses ``cache=True`` functions at import
    ("no locator available"): the kernels must come up with the private temporary cache."""
    result = _read_only_run(tmp_path, IMPORT)
    assert result.returncode == 0, result.stderr
    assert result.stderr == ""
    assert result.stdout.strip() == _private_cache(tmp_path)
    info = Path(_private_cache(tmp_path)).parent.stat()
    assert stat.S_IMODE(info.st_mode) == 0o700


@pytest.mark.slow
@pytest.mark.skipif(sys.platform == "win32", reason="POSIX permissions")
def test_simulation_in_a_read_only_install(tmp_path):
    """A short simulation compiles its kernels into the private cache and runs."""
    result = _read_only_run(tmp_path, SIMULATE)
    assert result.returncode == 0, result.stderr
    folder, outcome = result.stdout.strip().splitlines()
    assert folder == _private_cache(tmp_path)
    success, peak = outcome.split()
    assert success == "True" and float(peak) > 0
    assert any(Path(folder).rglob("*.nbi"))  # the compiled kernels were cached there


def test_numba_default_places_are_left_alone(tmp_path):
    """A writable in-tree cache (this checkout): numba's own choice, nothing set."""
    assert _jit._numba_would_find_one(Path(_jit.__file__).parent / "simulate" / "_kernels.py")


def test_no_writable_folder_disables_the_cache_with_one_note(tmp_path, monkeypatch, capsys):
    from numba.core import config

    shared = tmp_path / "shared"
    shared.mkdir()
    uid = os.getuid() if hasattr(os, "getuid") else 0
    (shared / f"rrvctl-{uid}").mkdir(mode=0o777)
    (shared / f"rrvctl-{uid}").chmod(0o777)  # writable by others: not trusted
    monkeypatch.setattr(_jit, "_numba_would_find_one", lambda source: False)
    monkeypatch.setattr("tempfile.tempdir", str(shared))
    monkeypatch.setattr(config, "CACHE_DIR", config.CACHE_DIR)
    monkeypatch.setattr(config, "OPT", 3)  # an optimised build (``NUMBA_OPT=0`` caches nothing)
    assert _jit.jit_cache.__wrapped__() is False
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("rrvctl: note: no writable cache folder")
    # a private folder is used when it can be made
    (shared / f"rrvctl-{uid}").chmod(0o700)
    assert _jit.jit_cache.__wrapped__() is True
    assert config.CACHE_DIR == str(shared / f"rrvctl-{uid}" / "numba")


def test_no_disk_cache_for_unoptimised_kernels(monkeypatch):
    """``NUMBA_OPT=0``: numba cannot cache the unoptimised kernels (a NumbaWarning per kernel,
    an error under ``filterwarnings = error``), so they are compiled without ``cache=True``."""
    from numba.core import config

    monkeypatch.setattr(config, "OPT", 0)
    assert _jit.jit_cache.__wrapped__(str(ROOT / "rrvctl" / "simulate" / "_kernels.py")) is False
    monkeypatch.setattr(config, "OPT", 3)
    assert _jit.jit_cache.__wrapped__(str(ROOT / "rrvctl" / "simulate" / "_kernels.py")) is True
