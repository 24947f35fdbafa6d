"""The ``rrvctl`` command line: one module per sub-command over the public API.

Layout, for whoever adds an option or a sub-command:

- each sub-command is a module of this package (``modes.py``, ``bode.py``, ...) holding its
  ``COMMAND``, a :class:`Command`: a ``configure(parser)`` that adds its options (mostly
  through the shared ``add_*`` helpers of ``_options.py``, so that an option name means one
  thing in every sub-command), a ``run(args)`` of a few lines over the public API that returns
  a JSON-able payload, and the text rendering of that payload; :data:`COMMANDS` lists them in
  the order of ``rrvctl --help``;
- output files are declared with ``add_output_option`` (``_options.py``): their extension
  (case-insensitive) names the format and :func:`main` checks each one writable before any
  work (``_output.py``);
- the active suspension of ``--control`` and ``--gains`` is built in ``_control.py``;
- input files are read through :mod:`rrvctl._io` (one place, one kind of error).

Errors: bad usage or parameters print one line ``rrvctl <command>: error: ...`` to stderr and
exit with code 2; a run that fails (a diverging simulation, a write that fails at the end) prints
one line of the same form and exits with code 1. No traceback for either, and no half-written
output file. Progress goes to stderr: tqdm bars on a terminal, one log line per step otherwise.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from typing import Any

from .. import __version__
from ..exceptions import ParameterError, RrvctlError
from . import bench, bode, comfort, modes, presets, receptance, reproduce, simulate, static, tune
from ._options import INTEGRATOR_CHOICES, Command, _Parser
from ._output import (
    EXIT_FAILURE,
    EXIT_USAGE,
    _check_environment,
    _check_outputs,
    _interrupted,
    _progress_log,
    _silence_stdout,
    _StdoutError,
    _write_stdout,
)

__all__ = [
    "COMMANDS",
    "EXIT_FAILURE",
    "EXIT_USAGE",
    "INTEGRATOR_CHOICES",
    "Command",
    "build_parser",
    "main",
]

COMMANDS: tuple[Command, ...] = (
    presets.COMMAND,
    modes.COMMAND,
    static.COMMAND,
    receptance.COMMAND,
    bode.COMMAND,
    simulate.COMMAND,
    tune.COMMAND,
    comfort.COMMAND,
    reproduce.COMMAND,
    bench.COMMAND,
)
"""Every sub-command, in the order of ``rrvctl --help``."""


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rrvctl`` (exposed for the docs and the tests)."""
    parser = _Parser(
        prog="rrvctl",
        description="Vertical dynamics and active suspension of a road-rail vehicle on an "
        "elastic track.",
    )
    parser.add_argument("--version", action="version", version=f"rrvctl {__version__}")
    sub = parser.add_subparsers(
        dest="command", required=True, parser_class=_Parser, metavar="COMMAND"
    )
    for command in COMMANDS:
        p = sub.add_parser(command.name, help=command.summary, description=command.description)
        p.set_defaults(run=command.run, outputs=[])
        command.configure(p)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``rrvctl`` console script; returns the exit code."""
    from .._signals import EXIT_SIGINT, EXIT_SIGTERM, Terminated, handling_signals

    parser = build_parser()
    try:
        args, extra = parser.parse_known_args(argv)
    except SystemExit as exit_:  # --help, --version, or a usage error already printed
        return int(exit_.code or 0) if not isinstance(exit_.code, str) else EXIT_USAGE
    if extra:  # in the sub-command's words, not the top-level parser's
        print(
            f"rrvctl {args.command}: error: unrecognized arguments: {' '.join(extra)} "
            f"(see rrvctl {args.command} --help)",
            file=sys.stderr,
        )
        return EXIT_USAGE
    prefix = f"rrvctl {args.command}: error:"
    try:
        with handling_signals():
            _check_environment()
            _check_outputs(args)
            with _progress_log(args.command):
                payload, text = args.run(args)
            as_json = getattr(args, "json", False)
            _write_stdout(json.dumps(payload, indent=2) + "\n" if as_json else text(payload))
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


def _run() -> Any:  # pragma: no cover - python -m rrvctl
    sys.exit(main())
