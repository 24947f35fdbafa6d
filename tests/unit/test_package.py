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


def test_top_level_names_do_not_change_when_the_subpackages_load():
    """Each top-level name is the same object whatever was imported before it: importing a
    subpackage binds it to the package's attribute of its name, so ``rrvctl.simulate`` must
    be the subpackage from the first access on (called, it runs the simulator)."""
    code = (
        "import importlib, pkgutil, rrvctl\n"
        "first = {name: getattr(rrvctl, name) for name in rrvctl.__all__}\n"
        "for info in pkgutil.walk_packages(rrvctl.__path__, 'rrvctl.'):\n"
        "    if info.name != 'rrvctl.__main__':\n"
        "        importlib.import_module(info.name)\n"
        "print([name for name in rrvctl.__all__ if getattr(rrvctl, name) is not first[name]])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_simulate_subpackage_called_is_the_simulator():
    from rrvctl.excitation import CosineDip
    from rrvctl.simulate import simulate

    model = rrvctl.build_model(rrvctl.load_preset(), track="rigid")
    dip = CosineDip(length=1.0, depth=0.005, start=1.0)
    called = rrvctl.simulate(model, dip, speed=7.5, duration=0.4, contact="linear")
    direct = simulate(model, dip, speed=7.5, duration=0.4, contact="linear")
    assert called.signals["carbody.acc_z"].tolist() == direct.signals["carbody.acc_z"].tolist()
    assert called.peak["carbody.acc_z"] > 0
