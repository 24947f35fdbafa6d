"""rrvctl: vertical dynamics and active suspension of a road-rail vehicle on an elastic track.

``import rrvctl`` is light: python-control (which loads matplotlib) and the heavier modules are
imported on first use of the names that need them.
"""

from __future__ import annotations

import importlib
from typing import Any

from ._version import __version__
from .exceptions import ParameterError, RrvctlError, SimulationError
from .parameters import (
    ActuatorParameters,
    Contact,
    Parameters,
    Rail,
    RigidBody,
    SpringDamper,
    Track,
    Vehicle,
)
from .presets import DEFAULT_PRESET, list_presets, load_preset, load_track

# Public names served lazily: name -> module
_LAZY = {
    "build_model": ".model",
    "CoupledModel": ".model",
    "linearize": ".linear",
    "actuator_mixer": ".linear",
    "modal_analysis": ".modal",
    "label_poles": ".modal",
    "classify_stability": ".stability",
    "frequency_response": ".frequency",
    "receptance": ".frequency",
    "simulate": ".simulate",
    "simulate_both": ".simulate",
    "SimulationResult": ".simulate",
    "PID": ".controllers",
    "PIDGains": ".controllers",
    "PIDSuspension": ".controllers",
    "Skyhook": ".controllers",
    "lqr_suspension": ".controllers",
    "closed_loop": ".controllers",
    "tune": ".tuning.tune",
    "TuneSettings": ".tuning.tune",
    "sampled_plant": ".digital",
    "sampled_closed_loop": ".digital",
    "sampled_margins": ".digital",
    "sampled_stability": ".digital",
    "DiscreteController": ".digital",
    "SensorSet": ".sensors",
    "complementary_skyhook": ".baselines",
    "lqg_suspension": ".baselines",
    "closed_loop_frequency_response": ".analysis",
    "loop_margins": ".analysis",
    "continuous_loop_margins": ".analysis",
    "sampled_loop_analysis": ".analysis",
    "step_analysis": ".analysis",
    "spectral_response": ".stochastic",
    "montecarlo": ".stochastic",
    "speed_sweep": ".stochastic",
    "crossover_study": ".tuning.studies",
    "seed_study": ".tuning.studies",
    "pareto_front": ".tuning.studies",
}

__all__ = [
    "DEFAULT_PRESET",
    "ActuatorParameters",
    "Contact",
    "ParameterError",
    "Parameters",
    "Rail",
    "RigidBody",
    "RrvctlError",
    "SimulationError",
    "SpringDamper",
    "Track",
    "Vehicle",
    "__version__",
    "list_presets",
    "load_preset",
    "load_track",
    *_LAZY,
]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        module = importlib.import_module(_LAZY[name], __name__)
        if module.__name__ == f"{__name__}.{name}":  # `simulate`: the subpackage, callable
            return module
        return getattr(module, name)
    raise AttributeError(f"module 'rrvctl' has no attribute {name!r}")
