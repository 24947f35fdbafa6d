"""Package-level promises: a light import, the version, the console entry point."""

import subprocess
import sys

import rrvctl


def test_import_does_not_load_matplotlib_or_control():
    code = (
        "import sys, rrvctl; print(int('matplotlib' in sys.modules), int('control' in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["0", "0"]


def test_version_and_public_names():
    assert rrvctl.__version__.count(".") == 2
    assert rrvctl.load_preset().name == rrvctl.DEFAULT_PRESET
    for name in rrvctl.__all__:
        assert getattr(rrvctl, name) is not None


def test_tuning_package_re_exports_the_ga():
    from rrvctl import tuning
    from rrvctl.tuning import ga

    assert tuning.__all__ == ga.__all__
    for name in ga.__all__:
        assert getattr(tuning, name) is getattr(ga, name)


def test_python_dash_m_runs_the_cli():
    out = subprocess.run(
        [sys.executable, "-m", "rrvctl", "presets"], capture_output=True, text=True, check=True
    )
    assert "talebitooti2017_road_rail" in out.stdout
