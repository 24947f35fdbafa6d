"""The layout of the ``rrvctl.cli`` package: one module per sub-command, short modules and
functions, a light import, and a help that builds for every sub-command."""

import argparse
import ast
import json
import logging
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import rrvctl.cli
from rrvctl.cli import COMMANDS, build_parser, main

PACKAGE = Path(rrvctl.cli.__file__).parent
MODULES = sorted(PACKAGE.glob("*.py"))
MAX_MODULE_LINES = 600
MAX_FUNCTION_LINES = 80
HEAVY = ("matplotlib", "scipy", "control", "numba")
"""Libraries that neither ``import rrvctl.cli`` nor any ``--help`` may load."""


def test_the_package_holds_its_modules():
    names = {path.stem for path in MODULES}
    assert {"__init__", "_options", "_output", "_control"} <= names
    assert {c.name for c in COMMANDS} <= names


@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c.name)
def test_each_subcommand_lives_in_its_own_module(command):
    assert command.configure.__module__ == f"rrvctl.cli.{command.name}"
    assert command.run.__module__ == f"rrvctl.cli.{command.name}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: p.name)
def test_no_module_over_600_lines(path):
    n_lines = len(path.read_text(encoding="utf-8").splitlines())
    assert n_lines <= MAX_MODULE_LINES, f"{path.name}: {n_lines} lines"


def _long_functions(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return [
        f"{path.name}:{node.lineno} {node.name} ({node.end_lineno - node.lineno + 1} lines)"
        for node in ast.walk(tree)
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef)
        and node.end_lineno - node.lineno + 1 > MAX_FUNCTION_LINES
    ]


def test_no_function_over_80_lines():
    assert [f for path in MODULES for f in _long_functions(path)] == []


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    (action,) = (a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


@pytest.mark.parametrize("name", [c.name for c in COMMANDS])
def test_every_subcommand_help_builds_and_lists_its_options(name):
    parser = _subparsers(build_parser())[name]
    text = parser.format_help()
    assert text.startswith(f"usage: rrvctl {name} ")
    for action in parser._actions:
        for flag in action.option_strings:
            assert flag in text, f"{name}: {flag} missing from the help"


def test_import_and_every_help_load_no_plotting_or_solver():
    """In a fresh interpreter: ``import rrvctl.cli`` and then every sub-command's ``--help``."""
    code = textwrap.dedent(
        f"""
        import contextlib, io, sys
        import rrvctl.cli
        print(sorted(m for m in {HEAVY!r} if m in sys.modules))
        for command in rrvctl.cli.COMMANDS:
            with contextlib.redirect_stdout(io.StringIO()):
                assert rrvctl.cli.main([command.name, "--help"]) == 0
        print(sorted(m for m in {HEAVY!r} if m in sys.modules))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.splitlines() == ["[]", "[]"]


def _pid_of_gains_file(tmp_path, channels):
    """The controller ``--control pid --gains FILE`` builds from a file of ``channels``."""
    from rrvctl import load_preset
    from rrvctl.cli._control import _controller

    path = tmp_path / "gains.json"
    path.write_text(json.dumps({"channels": channels}))
    argv = ["bode", "--input", "track.profile", "--output", "carbody.acc_z"]
    args = build_parser().parse_args([*argv, "--control", "pid", "--gains", str(path)])
    return _controller(args, load_preset())


def _gains(pid):
    return (pid.gains.kp, pid.gains.ki, pid.gains.kd)


def test_a_gains_file_sets_kp_ki_kd_of_its_channels_and_zero_of_a_missing_one(tmp_path):
    """Each channel of a ``--gains`` file gives its kp, ki, kd to its own PID (u1 bounce, u2
    pitch); a channel the file leaves out has zero gains."""
    pid = _pid_of_gains_file(tmp_path, {"u1": {"kp": 1000.0, "ki": 20.0, "kd": 300.0}})
    assert _gains(pid.bounce) == (1000.0, 20.0, 300.0)
    assert _gains(pid.pitch) == (0.0, 0.0, 0.0)
    pid = _pid_of_gains_file(tmp_path, {"u2": {"kp": 4.0, "ki": 5.0, "kd": 6.0}})
    assert _gains(pid.bounce) == (0.0, 0.0, 0.0)
    assert _gains(pid.pitch) == (4.0, 5.0, 6.0)


def test_a_run_leaves_the_loggers_as_it_found_them(capsys):
    """Off a terminal a command shows progress through a handler on rrvctl's logger; after the
    run the logger has its handlers and level of before."""
    logger = logging.getLogger("rrvctl")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        handlers = list(logger.handlers)
        assert main(["presets", "--json"]) == 0
        capsys.readouterr()
        assert (logger.handlers, logger.level) == (handlers, logging.WARNING)
    finally:
        logger.setLevel(level)


def test_gains_for_another_preset_are_refused_and_with_force_warned_on_stderr(capsys, tmp_path):
    """A ``--gains`` file tuned for another preset is refused (exit 2, naming ``--force``);
    with ``--force`` it runs, one warning on stderr and stdout pure JSON."""
    path = tmp_path / "gains.json"
    channels = {"u1": {"kp": 1000.0, "ki": 20.0, "kd": 300.0}}
    path.write_text(json.dumps({"preset": "zhai2009_double_deck_coach", "channels": channels}))
    argv = ["bode", "--input", "track.profile", "--output", "carbody.acc_z", "--n", "3"]
    argv += ["--track", "rigid", "--control", "pid", "--gains", str(path), "--json"]
    assert main(argv) == 2
    out, err = capsys.readouterr()
    assert out == "" and "--force" in err and "zhai2009_double_deck_coach" in err
    assert main([*argv, "--force"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["active"]["control"] == "pid"
    (warning,) = err.splitlines()
    assert warning.startswith("rrvctl bode: warning: ") and "zhai2009_double_deck_coach" in warning
