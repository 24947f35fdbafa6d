"""Running a sub-command: its output files checked before any work, its payload to standard
output, its progress lines on stderr, and every error or interruption as one line and an exit
code."""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
from collections.abc import Iterator, Sequence
from contextlib import contextmanager

from .. import limits
from ..exceptions import ParameterError, RrvctlError

EXIT_FAILURE = 1
"""Exit code of a run that failed (divergence, a write that failed)."""
EXIT_USAGE = 2
"""Exit code of bad usage or a bad parameter, refused before any work."""
EXIT_INFEASIBLE = 3
"""Exit code of ``rrvctl tune`` (engineering formulation) whose design misses a constraint: the
output is written, names the binding constraints and what to change."""


def _note(args: argparse.Namespace, text: str, *, kind: str = "note") -> None:
    """One line on stderr that is neither an error nor progress: a note or a warning."""
    print(f"rrvctl {args.command}: {kind}: {text}", file=sys.stderr)


def _on_terminal() -> bool:
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty())


PROGRESS_LOGGERS = {"reproduce": ("rrvctl.reproduce", "rrvctl.progress")}
"""Sub-command -> the loggers whose progress it shows off a terminal (default all of rrvctl's):
``reproduce`` shows one line per study and, inside a long study, the timed lines of
:mod:`rrvctl.progress` (fraction done, time left), not the GA blocks of every run."""


@contextmanager
def _progress_log(command: str) -> Iterator[None]:
    """Off a terminal (a log, CI), the library's progress records as lines on stderr."""
    if _on_terminal():
        yield
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("%(asctime)s %(message)s", "%H:%M:%S"))
    loggers = [logging.getLogger(name) for name in PROGRESS_LOGGERS.get(command, ("rrvctl",))]
    previous = [logger.level for logger in loggers]
    for logger in loggers:
        logger.addHandler(handler)
        logger.setLevel(logging.INFO)
    try:
        yield
    finally:
        for logger, level in zip(loggers, previous, strict=True):
            logger.removeHandler(handler)
            logger.setLevel(level)


def _check_environment() -> None:
    """Environment variables rrvctl's libraries read at import, checked with a clear message."""
    text = os.environ.get("NUMBA_NUM_THREADS")
    if text is not None:
        try:
            value = int(text)
        except ValueError:
            value = 0
        if value < 1:
            raise ParameterError(
                f"environment variable NUMBA_NUM_THREADS must be an integer >= 1 (threads of "
                f"the compiled kernels); got {text!r}: unset it or give e.g. 1"
            )
    limits.memory_limit_bytes()  # RRVCTL_MEMORY_LIMIT


def _check_outputs(args: argparse.Namespace) -> None:
    from .._io import check_output_path, output_format

    args.formats = {}
    for option in args.outputs:
        path = getattr(args, option.dest)
        if path is None:
            continue
        what = f"`{option.flag}`"
        args.formats[option.dest] = output_format(path, option.formats, what=what)
        check_output_path(path, what=what)


class _StdoutError(Exception):
    """Standard output could not be written (``> /dev/full``, a closed descriptor)."""


def _write_stdout(text: str) -> None:
    try:
        sys.stdout.write(text)
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as err:
        raise _StdoutError(err.strerror or str(err)) from None


def _silence_stdout() -> None:
    """After a failed write to stdout, point it at /dev/null: no second error at exit."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
    except (OSError, ValueError, AttributeError):  # not a real file (captured in a test)
        pass


def _interrupted(args: argparse.Namespace, argv: Sequence[str] | None, code: int) -> int:
    """One line after SIGINT (code 130) or SIGTERM (143): how to resume, where one can."""
    import shlex

    words = list(sys.argv[1:] if argv is None else argv)
    again = shlex.join(["rrvctl", *words, *([] if "--resume" in words else ["--resume"])])
    if args.command == "tune" and getattr(args, "checkpoint", None):
        hint = f"; resume with: {again}"
    elif args.command == "tune":
        hint = "; nothing saved (with --checkpoint FILE a run can be resumed)"
    elif args.command == "reproduce":
        hint = f"; resume with: {shlex.join(['rrvctl', *words])} (finished studies are cached)"
    else:
        hint = ""
    print(f"rrvctl {args.command}: interrupted{hint}", file=sys.stderr)
    return code


def run_command(args: argparse.Namespace, argv: Sequence[str] | None) -> int:
    """Run the parsed sub-command: its output files checked first, its payload to stdout (text
    or ``--json``); every error one line on stderr and its exit code, no traceback."""
    from .._signals import EXIT_SIGINT, EXIT_SIGTERM, Terminated, handling_signals

    prefix = f"rrvctl {args.command}: error:"
    try:
        with handling_signals():
            _check_environment()
            _check_outputs(args)
            with _progress_log(args.command):
                payload, text = args.run(args)
            as_json = getattr(args, "json", False)
            _write_stdout(json.dumps(payload, indent=2) + "\n" if as_json else text(payload))
            if payload.get("formulation") == "engineering" and payload.get("feasible") is False:
                return EXIT_INFEASIBLE
    except KeyboardInterrupt:
        return _interrupted(args, argv, EXIT_SIGINT)
    except Terminated:
        return _interrupted(args, argv, EXIT_SIGTERM)
    except ParameterError as err:
        print(f"{prefix} {err}", file=sys.stderr)
        return EXIT_USAGE
    except RrvctlError as err:
        print(f"{prefix} {err}", file=sys.stderr)
        return EXIT_FAILURE
    except BrokenPipeError:  # e.g. `rrvctl modes --json | head`
        _silence_stdout()
        return 0
    except MemoryError:
        print(f"{prefix} out of memory; try a smaller problem", file=sys.stderr)
        return EXIT_FAILURE
    except _StdoutError as err:
        _silence_stdout()
        print(f"{prefix} cannot write to standard output: {err}", file=sys.stderr)
        return EXIT_FAILURE
    except OSError as err:  # a write that failed after the checks (disk full, ...)
        where = f" {str(err.filename)!r}" if err.filename else ""
        print(f"{prefix} cannot write{where}: {err.strerror or err}", file=sys.stderr)
        return EXIT_FAILURE
    return 0
