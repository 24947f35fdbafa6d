"""Time-domain simulation: the nonlinear coupled model and its linearisation, side by side."""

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
