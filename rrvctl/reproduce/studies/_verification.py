"""Helpers of the paper's model-verification studies (its Sections 3-5, Figs. 3-8).

Each of those studies runs the passive vehicle on the linearised and on the nonlinear Hertz
contact (the same Newmark integrator, :func:`rrvctl.simulate.simulate_both`), compares the
outcome with what the paper states and draws the figure people look at. The paper prints
curves, not numbers, for these figures: where its text gives a number (40 sleepers, a 10 ms
period, a force falling to zero) that number is the "paper" column; elsewhere it is None and
the note quotes the text.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...frequency import receptance
from ...modal import modal_analysis
from ...model.coupled import CoupledModel
from ...parameters import Parameters
from ...simulate import SimulationResult, simulate_both

__all__ = [
    "DURATION",
    "LAWS",
    "RECORD_EVERY",
    "SPEED",
    "Series",
    "frequencies",
    "hand_wheel_load",
    "pct",
    "relative",
    "surface_runs",
    "track_stiffness",
]

SPEED = 27.0 / 3.6
"""The paper's speed V, 27 km/h [m/s]."""

DURATION = 3.0
"""Simulated time of the surface-irregularity runs [s]: the dip passes all four wheels by 1.2 s
and the car body (1.1 Hz, ~20 % damping) has settled well before the end."""

LAWS = ("linear", "nonlinear")
RECORD_EVERY = 10
"""Steps between recorded samples of the surface runs (0.6 ms at the usual 60 us step: ample for
the car body's 1-10 Hz and the figures; peaks are taken over every step)."""


@dataclass(frozen=True)
class Series:
    """Recorded time histories of one run, for a figure.

    Parameters
    ----------
    time : ndarray
        Sample times [s].
    signals : dict of str to ndarray
        By signal name (SI units).
    """

    time: np.ndarray
    signals: dict[str, np.ndarray]

    @classmethod
    def of(cls, run: SimulationResult, names: Sequence[str]) -> Series:
        """The signals ``names`` of ``run``."""
        return cls(np.asarray(run.time), {n: np.asarray(run[n]) for n in names})

    def __getitem__(self, name: str) -> np.ndarray:
        return self.signals[name]


def relative(value: float, reference: float) -> float:
    """``value / reference - 1`` [-]."""
    return float(value / reference - 1.0)


def pct(value: float) -> str:
    """A relative change as signed per cent text."""
    return f"{100 * value:+.2f} %"


def surface_runs(model: CoupledModel, excitation: Any, dt: float) -> dict[str, SimulationResult]:
    """Linear and nonlinear runs over the surface irregularity at :data:`SPEED`, step ``dt``
    [s], recorded every :data:`RECORD_EVERY` steps (peaks use every step)."""
    return simulate_both(
        model,
        excitation,
        speed=SPEED,
        duration=DURATION,
        dt=dt,
        output_dt=RECORD_EVERY * dt,
    )


def hand_wheel_load(params: Parameters) -> float:
    """Determinate static wheel load ``(M_c/4 + M_b/2 + M_w) g`` [N] (symmetric vehicle)."""
    v = params.vehicle
    return (v.carbody.mass / 4 + v.bogie.mass / 2 + v.wheelset_mass) * params.gravity


def track_stiffness(params: Parameters) -> float:
    """Static stiffness of the track at the rail top over a sleeper [N/m]."""
    return float(receptance(params, [5.0]).static_stiffness)


def frequencies(model: CoupledModel, labels: Sequence[str]) -> list[float]:
    """Natural frequencies [Hz] of the modes ``labels`` of ``model``."""
    modes = modal_analysis(model)
    return [float(modes.find(label).freq_hz) for label in labels]
