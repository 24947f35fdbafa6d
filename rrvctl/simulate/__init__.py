"""Time-domain simulation: the nonlinear coupled model and its linearisation, side by side.

``rrvctl.simulate`` is this subpackage and, called, its function :func:`simulate`:
``rrvctl.simulate(model, excitation, speed=..., duration=...)`` and
``from rrvctl.simulate import simulate`` run the same simulator.
"""

import sys
import types
from typing import Any

from .core import (
    CONTACT_LAWS,
    END_DECAY_LENGTHS,
    FRAMES,
    INTEGRATORS,
    Controller,
    choose_time_step,
    explicit_step_limit,
    moving_parameters,
    resolves_contact_resonance,
    signal_names,
    simulate,
    simulate_both,
    track_sleepers_needed,
)
from .result import SimulationResult

__all__ = [
    "CONTACT_LAWS",
    "END_DECAY_LENGTHS",
    "FRAMES",
    "INTEGRATORS",
    "Controller",
    "SimulationResult",
    "choose_time_step",
    "explicit_step_limit",
    "moving_parameters",
    "resolves_contact_resonance",
    "signal_names",
    "simulate",
    "simulate_both",
    "track_sleepers_needed",
]


class _CallablePackage(types.ModuleType):
    """The subpackage, which calling runs :func:`simulate`.

    Importing a subpackage binds it to its parent's attribute of the same name, so the
    top-level name ``rrvctl.simulate`` cannot stay the function once anything has imported the
    subpackage: it is the subpackage, and calling it is calling the function.
    """

    def __call__(self, *args: Any, **kwargs: Any) -> SimulationResult:
        return simulate(*args, **kwargs)


sys.modules[__name__].__class__ = _CallablePackage
