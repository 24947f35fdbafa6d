"""Every ``rrvctl`` command line of README.md and docs/*.md runs as documented.

The command lines are read from the pages themselves: each line of a fenced code block that
starts with ``rrvctl `` (a ``\\`` continuation joined, a ``# comment`` dropped, ``> FILE``
kept as a redirection of standard output), and each inline code span that starts with
``rrvctl ``. Each runs in-process through :func:`rrvctl.cli.main` in a fresh folder holding
the files the docs' commands read (made first by the documented commands that make them).

- A full command (it parses) runs and must exit 0. A long one runs as the documented short
  variant of :data:`SHORT` (``--quick``, a small GA, a shorter duration), said in its test id
  and reason; the long ones and the heavy short variants are marked ``slow``.
- A synopsis (``[--json]``, ``FILE``, ``…``) or a message (``rrvctl bode: error: …``) is no
  command: its sub-command and every option it names must exist.
- An inline fragment (a sub-command and an option or two, its required options left out, e.g.
  ``rrvctl simulate --moving``) names a sub-command and options that must exist.
- A command that needs a Dask cluster (``--scheduler tcp://…``) is parsed, not run.
"""

from __future__ import annotations

import contextlib
import io
import re
import shlex
import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

from rrvctl.cli import build_parser, main

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

GA_SHORT = ["--population", "4", "--generations", "1", "--workers", "1"]
"""A GA of one generation of four on one worker: the short variant of every documented
``tune`` (the engineering design at one speed, ``--speeds 10``, with :data:`REFINE_SHORT`)."""

REFINE_SHORT = ["--refine-evaluations", "200"]
"""The engineering design's refinement in the short variant: 200 evaluations a member (the
default's 1 500 a member would make each documented ``tune`` a minute on one worker)."""

SHORT: dict[str, tuple[list[str], str]] = {
    "rrvctl simulate --irregularity dip:length=1,depth=0.005 --speed 7.5 --duration 3 "
    "--model both": (
        shlex.split(
            "simulate --irregularity dip:length=1,depth=0.005 --speed 7.5 --duration 0.5 "
            "--model both"
        ),
        "0.5 s instead of 3 s",
    ),
}
"""Documented command (comment dropped) -> the short variant the suite runs, and why; beside
the rules of :func:`short_variant` for ``tune``, ``reproduce`` and ``bench``."""


def short_variant(command: str) -> tuple[list[str], str]:
    """The argv the suite runs for a documented ``command`` and, when it is not the command as
    written, why: a GA of :data:`GA_SHORT` for ``tune``, ``--quick`` for ``reproduce`` and
    ``bench`` (their documented short runs), or the entry of :data:`SHORT`."""
    if command in SHORT:
        return SHORT[command]
    if _synopsis(command):
        return command.split()[1:], ""
    argv = shlex.split(command)[1:]
    if argv[0] == "tune":
        drop = {"--workers", "--population", "--generations"}
        kept = [w for i, w in enumerate(argv) if w not in drop and argv[i - 1] not in drop]
        paper = "--formulation" in argv and argv[argv.index("--formulation") + 1 :][:1] == ["paper"]
        speeds = [] if paper or "--speeds" in argv else ["--speeds", "10"]
        refine = [] if paper or "--refine-evaluations" in argv else REFINE_SHORT
        return [*kept, *GA_SHORT, *speeds, *refine], (
            "a GA of 1 generation x 4, one worker"
            + ("" if paper else ", 200 refinement evaluations")
        )
    if argv[0] in {"reproduce", "bench"} and "--quick" not in argv:
        return [argv[0], "--quick", *argv[1:]], "the documented --quick run"
    return argv, ""


SLOW_COMMANDS = {"reproduce", "bench"}
"""Sub-commands whose documented short run still takes a minute or more: marked ``slow``."""

SLOW = {
    "rrvctl modes --sleepers 1000 --fmax 200 --json",
    "rrvctl simulate --irregularity flat:length=0.06,shape=new --speed 20 --duration 0.2 --dt 1e-5",
}
"""Other documented commands of 20 s or more: marked ``slow``."""

REFUSED = {
    "rrvctl modes --sleepers 100000": 2,
    "rrvctl simulate --irregularity dip:length=1,depth=0.005 --speed 7.5 --duration 3 "
    "--control pid --ideal-actuator": 1,
}
"""Documented commands the docs say fail (refused, or the run diverges, as their example) ->
the documented exit code; their error is one line, no traceback."""

MAKERS = {
    "gains.json": "rrvctl tune --formulation paper --workers 2 --json",
    "design.json": "rrvctl tune --workers 2 --json",
}
"""File a documented command reads -> the documented command that makes it (``> FILE``)."""


@dataclass(frozen=True)
class Documented:
    """One ``rrvctl`` command line of a page."""

    page: str
    command: str  # without its comment and redirection
    stdout: str | None  # the file of ``> FILE``
    inline: bool

    @property
    def id(self) -> str:
        words = self.command.split()[1:4]
        short = " (short variant)" if short_variant(self.command)[1] else ""
        return f"{self.page}:{'-'.join(words)}{short}"


def _split(line: str) -> tuple[str, str | None]:
    """``rrvctl tune --json > x.json  # note`` -> (``rrvctl tune --json``, ``x.json``)."""
    words = shlex.split(line, comments=True)
    stdout = None
    if ">" in words:
        i = words.index(">")
        stdout, words = words[i + 1], words[:i]
    return shlex.join(words), stdout


def documented_commands() -> list[Documented]:
    """Every ``rrvctl`` line of the fenced blocks and every inline ``rrvctl …`` span."""
    found = []
    for page in PAGES:
        text = page.read_text(encoding="utf-8")
        name = str(page.relative_to(ROOT))
        for block in re.findall(r"^ *```[^\n]*\n(.*?)^ *```", text, flags=re.S | re.M):
            for line in re.sub(r"\\\n\s*", " ", block).splitlines():
                line = re.sub(r"^\s*\$ ", "", line).strip()
                if line.startswith("rrvctl "):
                    found.append(Documented(name, *_split(line), inline=False))
        prose = re.sub(r"^ *```.*?^ *```", "", text, flags=re.S | re.M)
        for span in re.findall(r"`(rrvctl [^`]+)`", prose):  # a span may wrap a line
            if "\n\n" not in span:
                found.append(Documented(name, " ".join(span.split()), None, inline=True))
    return found


COMMANDS = documented_commands()


def _synopsis(command: str) -> bool:
    """A usage synopsis or a printed message, not a command to run."""
    words = command.split()
    return words[1].endswith(":") or bool(re.search(r"[\[\]…<>|]|\b[A-Z][A-Z_.0-9]*\b", command))


def _parses(argv: list[str]) -> bool:
    with contextlib.redirect_stderr(io.StringIO()), contextlib.redirect_stdout(io.StringIO()):
        try:
            build_parser().parse_args(argv)
        except SystemExit:
            return False
    return True


def _check_names(command: str) -> None:
    """The sub-command and every ``--option`` of ``command`` exist."""
    parser = build_parser()
    subparsers = next(a for a in parser._actions if a.dest == "command").choices
    words = command.split()
    sub = words[1].rstrip(":")
    assert sub in subparsers or sub in {"COMMAND", "<command>"}, f"no sub-command {sub!r}"
    if sub not in subparsers:
        return
    known = {s for a in subparsers[sub]._actions for s in a.option_strings}
    options = set(re.findall(r"(?<![\w-])--[a-z][a-z0-9-]*", command))
    assert options <= known, f"`rrvctl {sub}` has no option {sorted(options - known)}"


def _run(argv: list[str], stdout: str | None = None) -> tuple[int, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(argv)
    if stdout is not None:
        Path(stdout).write_text(out.getvalue(), encoding="utf-8")
    return code, err.getvalue()


@pytest.fixture(scope="module")
def inputs(tmp_path_factory) -> Path:
    """The files the documented commands read: the gains and the design made by the
    documented ``tune`` commands (their short variants), and the vehicle and track files of
    the tutorial (a shipped preset under another name)."""
    import importlib.resources

    folder = tmp_path_factory.mktemp("docs-inputs")
    with contextlib.chdir(folder):
        for name, maker in MAKERS.items():
            argv = short_variant(maker)[0]
            code, err = _run(argv, stdout=name)
            # a 4 x 1 GA need not meet every constraint of the engineering design: exit 3,
            # the design written all the same, which the commands that read it run
            ok = (0, 3) if "--formulation" not in maker else (0,)
            assert code in ok, f"{maker} (making {name}): {err}"
    presets = importlib.resources.files("rrvctl") / "presets"
    vehicle = (presets / "talebitooti2017_road_rail.toml").read_text(encoding="utf-8")
    (folder / "my_vehicle.toml").write_text(
        vehicle.replace('name = "talebitooti2017_road_rail"', 'name = "my_vehicle"'),
        encoding="utf-8",
    )
    shutil.copy(presets / "zhai2004_ballasted_track.toml", folder / "my_track.toml")
    # the engineering-design page's preset with a servo 30 % slower (7 Hz)
    assert vehicle.count("bandwidth_hz = 10.0") == 1
    (folder / "slow_servo.toml").write_text(
        vehicle.replace('name = "talebitooti2017_road_rail"', 'name = "slow_servo"').replace(
            "bandwidth_hz = 10.0", "bandwidth_hz = 7.0"
        ),
        encoding="utf-8",
    )
    return folder


def _cases() -> list:
    cases, seen = [], set()
    for doc in COMMANDS:
        run = doc.command if _synopsis(doc.command) else tuple(short_variant(doc.command)[0])
        if run in seen:  # the same command (or short variant) on another page
            continue
        seen.add(run)
        slow = not _synopsis(doc.command) and (
            doc.command in SLOW or doc.command.split()[1] in SLOW_COMMANDS
        )
        marks = [pytest.mark.slow] if slow else []
        cases.append(pytest.param(doc, id=doc.id, marks=marks))
    return cases


def test_the_pages_document_commands():
    """The extraction finds the commands (a broken reader would pass every case)."""
    commands = {doc.command for doc in COMMANDS}
    assert "rrvctl comfort --irregularity german:low --speed 15 --control pid --gains " in " ".join(
        c + " " for c in commands
    )
    assert sum(not doc.inline for doc in COMMANDS) >= 20
    assert "rrvctl modes --sleepers 1000 --fmax 200 --json" in commands  # wraps a line
    assert {doc.stdout for doc in COMMANDS} >= {"gains.json", "design.json"}


@pytest.mark.parametrize("doc", _cases())
def test_documented_command_runs(doc: Documented, inputs: Path, tmp_path, monkeypatch):
    if _synopsis(doc.command):
        _check_names(doc.command)
        return
    argv = shlex.split(doc.command)[1:]
    if doc.command in MAKERS.values():
        return  # run by the fixture `inputs`, which needs it
    if not _parses(argv):
        # an inline mention of a sub-command or an option (its required options left out)
        assert doc.inline, f"{doc.page}: `{doc.command}` is not a valid command line"
        _check_names(doc.command)
        return
    if "--scheduler" in argv:
        _check_names(doc.command)  # needs a Dask cluster: parsed above, not run
        return
    for item in inputs.iterdir():
        shutil.copy(item, tmp_path / item.name)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    argv = short_variant(doc.command)[0]
    code, err = _run(argv, stdout=doc.stdout)
    expected = REFUSED.get(doc.command, 0)
    if expected:
        last = err.strip().splitlines()[-1]
        assert code == expected and "Traceback" not in err, err
        assert last.startswith(f"rrvctl {argv[0]}: error: "), err
        return
    # the 4 x 1 GA of a short engineering tune need not meet every constraint: exit 3, the
    # design and its report written all the same
    short_design = (
        argv[0] == "tune" and "--formulation" not in argv and short_variant(doc.command)[1]
    )
    ok = (0, 3) if short_design else (0,)
    assert code in ok, f"{doc.page}: `{doc.command}` exited {code}: {err.strip()[-1500:]}"
