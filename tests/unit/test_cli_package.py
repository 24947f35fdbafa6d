"""The layout of the ``rrvctl.cli`` package: one module per sub-command, short modules and
functions, a light import, and a help that builds for every sub-command."""

import argparse
import ast
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import rrvctl.cli
from rrvctl.cli import COMMANDS, build_parser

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
