"""SIGINT and SIGTERM on the command line: one line, exit 130 / 143, workers stopped, no hang.

The signals go to the whole process group, as a Ctrl-C in a terminal (or systemd's stop) sends
them: the workers receive them too.
"""

from __future__ import annotations

import contextlib
import json
import os
import random
import select
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="POSIX signals and groups")

ROOT = Path(__file__).resolve().parents[2]
TUNE = [
    "tune",
    "--formulation",
    "paper",
    "--workers",
    "2",
    "--population",
    "8",
    "--generations",
    "100000",
    "--channel",
    "u1",
]
"""A tuning that never ends by itself, on two worker processes."""


def _env() -> dict[str, str]:
    return {**os.environ, "PYTHONPATH": str(ROOT)}


def _wait_for(path: Path, process: subprocess.Popen, timeout: float = 120.0) -> None:
    """Until ``path`` exists: the first checkpoint, written once the workers have evaluated the
    initial population."""
    end = time.monotonic() + timeout
    while not path.exists():
        assert process.poll() is None, "the run ended before its first checkpoint"
        assert time.monotonic() < end, "no checkpoint within the time limit"
        time.sleep(0.02)


def _group_gone(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return True
    return False


def _kill_group(pgid: int) -> None:
    if not _group_gone(pgid):
        os.killpg(pgid, signal.SIGKILL)


@contextlib.contextmanager
def _process_group(args: list[str]):
    """``python args`` in a process group of its own, its output piped; on leaving, the group
    killed if it is still there and the pipes closed."""
    process = subprocess.Popen(
        [sys.executable, *args],
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        yield process
    finally:
        _kill_group(process.pid)
        process.stdout.close()
        process.stderr.close()


@pytest.mark.parametrize(
    ("signum", "code"),
    [(signal.SIGINT, 130), pytest.param(signal.SIGTERM, 143, marks=pytest.mark.slow)],
)
def test_signal_on_tune_with_two_workers(tmp_path, signum, code):
    base = tmp_path / "run"
    with _process_group(["-m", "rrvctl", *TUNE, "--checkpoint", str(base)]) as process:
        _wait_for(tmp_path / "run.u1.json", process)
        time.sleep(random.uniform(0.0, 0.2))  # inside a generation or between two
        sent = time.monotonic()
        os.killpg(process.pid, signum)
        process.wait(timeout=5)
        elapsed = time.monotonic() - sent
        out, err = (stream.read().decode() for stream in (process.stdout, process.stderr))
        time.sleep(0.1)
        assert _group_gone(process.pid), "worker processes left behind"
    assert process.returncode == code and elapsed < 5
    assert out == ""
    # progress lines (stderr is not a terminal), then the one line of the interruption
    assert "Traceback" not in err and "Error" not in err, err
    last = err.splitlines()[-1]
    assert [x for x in err.splitlines() if "interrupted" in x] == [last]
    assert last.startswith("rrvctl tune: interrupted; resume with: rrvctl tune --formulation paper")
    assert last.endswith(f"--checkpoint {base} --resume")
    # the checkpoint is a complete one (atomic writes) and nothing temporary is left
    assert json.loads((tmp_path / "run.u1.json").read_text())["generation"] >= 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.u1.json"]


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_main_turns_a_signal_into_one_line_and_its_exit_code(monkeypatch, capsys, signum, code):
    """In-process: the signal raises in the command, ``main`` prints one line and returns the
    code; the handlers are restored afterwards."""
    from rrvctl import cli

    def interrupted(args):
        os.kill(os.getpid(), signum)
        time.sleep(5)  # interrupted at once
        raise AssertionError("the signal did not interrupt the command")

    before = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    # the first step of every command
    monkeypatch.setattr(cli._output, "_check_outputs", interrupted)
    start = time.monotonic()
    assert cli.main(["presets"]) == code
    assert time.monotonic() - start < 2
    out, err = capsys.readouterr()
    assert out == "" and err == "rrvctl presets: interrupted\n"
    assert {s: signal.getsignal(s) for s in before} == before


TWICE = textwrap.dedent(
    """
    import os, signal, sys, time
    from rrvctl._signals import Terminated, handling_signals
    with handling_signals():
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)
        except Terminated:
            time.sleep(float(sys.argv[1]))  # the clean-up, then the signal again
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.2)
            print("cleaned up", flush=True)
    """
)


@pytest.mark.parametrize(("delay", "cleaned"), [(0.0, True), (0.8, False)])
def test_the_same_signal_twice_at_once_is_one_stop(delay, cleaned):
    """GNU ``timeout`` signals the command, then its process group: the command receives its
    SIGTERM twice in a moment. That repeat lets the clean-up finish; the same signal later
    (beyond the repeat window) is a second request and exits at once, 143."""
    from rrvctl._signals import REPEAT_WINDOW

    assert REPEAT_WINDOW < 0.8  # the later repeat lies beyond the window
    run = subprocess.run(
        [sys.executable, "-c", TWICE, str(delay)],
        env=_env(), capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert ("cleaned up" in run.stdout) is cleaned, (run.stdout, run.stderr)
    assert run.returncode == (0 if cleaned else 143), run.stderr


DRIVER = textwrap.dedent(
    """
    import sys, time
    from rrvctl.cli import main
    for i in range(int(sys.argv[1])):
        code = main([*sys.argv[3:], "--checkpoint", f"{sys.argv[2]}/run{i}"])
        print(i, code, time.monotonic(), flush=True)
    """
)


@pytest.mark.slow
def test_sigint_on_tune_with_two_workers_twenty_times_in_a_row(tmp_path):
    """20 Ctrl-C in a row, each on a fresh pool of two busy workers: each run returns 130
    within 5 s of the signal. One interpreter runs the 20 commands (``main`` in a loop), so the
    test pays the start-up once; the interpreter's own exit is the test above."""
    n = 20
    with _process_group(["-c", DRIVER, str(n), str(tmp_path), *TUNE]) as process:
        for i in range(n):
            _wait_for(tmp_path / f"run{i}.u1.json", process)
            time.sleep(random.uniform(0.0, 0.2))
            sent = time.monotonic()
            os.killpg(process.pid, signal.SIGINT)
            ready, _, _ = select.select([process.stdout], [], [], 5.0)
            assert ready, f"run {i}: no exit within 5 s of SIGINT"
            index, code, done = process.stdout.readline().split()
            assert (int(index), int(code)) == (i, 130)
            assert float(done) - sent < 5
        process.wait(timeout=30)
        err = process.stderr.read().decode()
        time.sleep(0.1)
        assert _group_gone(process.pid), "worker processes left behind"
    assert process.returncode == 0
    assert "Traceback" not in err
    lines = [x for x in err.splitlines() if "interrupted" in x]
    assert len(lines) == n and all(
        x.startswith("rrvctl tune: interrupted; resume with:") for x in lines
    )


def _slow_square(x: float) -> float:
    time.sleep(3.0)
    return x * x


def test_signal_delivered_to_another_thread_interrupts_a_pool_map_at_once():
    """A signal may land on any thread that does not block it (a progress bar's monitor, say);
    the handler then runs in the main thread only when it next executes bytecode, so the main
    thread must never sit in an untimed wait on the workers' results."""
    import threading

    from rrvctl._signals import Terminated, handling_signals
    from rrvctl.executors import ProcessExecutor

    def signal_this_thread():
        time.sleep(0.5)
        signal.pthread_kill(threading.get_ident(), signal.SIGTERM)

    with handling_signals(), ProcessExecutor(2).bind(_slow_square) as (function, map_):
        other = threading.Thread(target=signal_this_thread)
        start = time.monotonic()
        other.start()
        with pytest.raises(Terminated):
            map_(function, [1.0, 2.0])
        elapsed = time.monotonic() - start
    other.join()
    assert 0.4 < elapsed < 1.5
