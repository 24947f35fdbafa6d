"""The ``rrvctl`` command line: one module per sub-command over the public API.

Layout, for whoever adds an option or a sub-command:

- each sub-command is a module of this package (``modes.py``, ``bode.py``, ...) holding its
  ``configure_<name>(parser)``, which adds its options (mostly through the shared ``add_*``
  helpers of ``_options.py``, so that an option name means one thing in every sub-command), its
  ``run_<name>(args)``, a few lines over the public API that return a JSON-able payload, and the
  text rendering of that payload; :data:`COMMANDS` below names each one with its summary and
  description, in the order of ``rrvctl --help``;
- output files are declared with ``add_output_option`` (``_options.py``): their extension
  (case-insensitive) names the format and :func:`main` checks each one writable before any
  work; running a command, its exit codes and its progress lines are in ``_output.py``;
- the active suspension of ``--control`` and ``--gains`` is built in ``_control.py``;
- input files are read through :mod:`rrvctl._io` (one place, one kind of error).

Errors: bad usage or parameters print one line ``rrvctl <command>: error: ...`` to stderr and
exit with code 2; a run that fails (a diverging simulation, a write that fails at the end) prints
one line of the same form and exits with code 1. No traceback for either, and no half-written
output file. Progress goes to stderr: tqdm bars on a terminal, one log line per step otherwise.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from typing import Any

from .. import __version__
from . import bench, bode, comfort, modes, presets, receptance, reproduce, simulate, static, tune
from ._options import INTEGRATOR_CHOICES, Command, _Parser
from ._output import EXIT_FAILURE, EXIT_INFEASIBLE, EXIT_USAGE, run_command

__all__ = [
    "COMMANDS",
    "EXIT_FAILURE",
    "EXIT_INFEASIBLE",
    "EXIT_USAGE",
    "INTEGRATOR_CHOICES",
    "Command",
    "build_parser",
    "main",
]

COMMANDS: tuple[Command, ...] = (
    Command(
        "presets",
        "list the shipped parameter presets",
        "List the shipped vehicle and track presets with the published source of each.",
        presets.configure_presets,
        presets.run_presets,
    ),
    Command(
        "modes",
        "natural frequencies and damping of the coupled model",
        "Modal analysis of the vehicle on the track (or on rigid rails): natural "
        "frequencies [Hz] and damping ratios, each mode labelled by the body that dominates it.",
        modes.configure_modes,
        modes.run_modes,
    ),
    Command(
        "static",
        "static equilibrium under gravity (nonlinear contact)",
        "Static equilibrium under gravity with the nonlinear Hertz contact: wheel loads, "
        "contact compression and stiffness, and the displacement of each body.",
        static.configure_static,
        static.run_static,
    ),
    Command(
        "receptance",
        "direct receptance of the track alone at the rail top",
        "Direct receptance |w/F| [m/N] of the track alone (no vehicle) at the rail top near the "
        "track centre, over a sleeper or at midspan, and its static stiffness.",
        receptance.configure_receptance,
        receptance.run_receptance,
    ),
    Command(
        "bode",
        "frequency response between any named input and output",
        "Frequency response H = output / input of the linearised coupled model between any "
        "named input and output, passive and, with --control, active side by side. The active "
        "curve is the sampled loop that runs (the preset's [actuator] servo, computation delay, "
        "zero-order hold and the discrete controller) at z = exp(j w dt), up to the Nyquist "
        "frequency; above ~0.1-0.2 of the sampling frequency it is the zero-order-hold "
        "equivalent of the continuous output. --ideal-actuator draws the paper's continuous "
        "loop with an ideal actuator instead.",
        bode.configure_bode,
        bode.run_bode,
    ),
    Command(
        "simulate",
        "time-domain run, linear and nonlinear contact",
        "Time-domain run of the coupled model over a rail irregularity, with the linearised and "
        "the nonlinear Hertz contact side by side, passive or with an active suspension. With "
        "--control the actuators are the preset's [actuator]: servo, computation delay, force "
        "saturation and bump stops, the controller sampled at its sample time; "
        "--ideal-actuator gives the paper's ideal force without delay or bump stops.",
        simulate.configure_simulate,
        simulate.run_simulate,
    ),
    Command(
        "tune",
        "GA tuning of the PID active suspension (engineering or the paper's formulation)",
        "Tune the PID gains of the active secondary suspension with the genetic algorithm (u1 "
        "then u2). The engineering formulation (default) designs for Wb comfort on random "
        "track with the real actuator and sensors under stroke, force and margin constraints; "
        "the paper's reproduces its displacement cost on the ideal plant and checks the gains "
        "on the full linear and nonlinear models (its --json output is the --gains file of "
        "simulate, bode and comfort).",
        tune.configure_tune,
        tune.run_tune,
    ),
    Command(
        "comfort",
        "ride comfort on a random track: spectral, Monte Carlo",
        "Ride comfort of the car body on a random track (ISO 2631-1, EN 12299, Sperling): the "
        "spectral estimate of the linear model and Monte Carlo runs of the nonlinear simulator. "
        "With --control both run the loop that runs: the preset's [actuator] servo, computation "
        "delay and the digital controller (the spectral estimate from the exact sampled loop, "
        "refused when that loop is unstable; the Monte Carlo runs with force saturation and "
        "bump stops); --ideal-actuator gives the paper's loop with an ideal actuator.",
        comfort.configure_comfort,
        comfort.run_comfort,
    ),
    Command(
        "reproduce",
        "every study of the paper: report.md, report.html, results.json",
        "Run every study of the paper and beyond into a folder: report.md, report.html, "
        "results.json and figures/. Finished studies are cached, so a run picks up where an "
        "interrupted one stopped.",
        reproduce.configure_reproduce,
        reproduce.run_reproduce,
    ),
    Command(
        "bench",
        "performance benchmark: each case against its baseline",
        "Performance benchmark: each case (time step, GA evaluation, frequency response, ...) "
        "timed against its baseline, target against achieved.",
        bench.configure_bench,
        bench.run_bench,
    ),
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
    return run_command(args, argv)


def _run() -> Any:  # pragma: no cover - python -m rrvctl
    sys.exit(main())
