"""What a tuning run returns, shared by both formulations (:mod:`rrvctl.tuning.tune` and
:mod:`rrvctl.tuning.engineering`): the best gains of a channel with its GA run, the channels'
seeds and the JSON form of a report.

The dispatcher :func:`rrvctl.tuning.tune.tune` imports the engineering formulation; both import
this module, which imports neither, so the two never import each other.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..controllers import PIDGains
from ..exceptions import ParameterError
from .ga import GAResult

__all__ = ["ChannelResult", "finite_json", "run_header"]


@dataclass(frozen=True)
class ChannelResult:
    """Best gains of one channel and its GA run."""

    gains: PIDGains
    cost: float
    ga: GAResult

    def as_dict(self) -> dict[str, Any]:
        """``{"kp", "ki", "kd", "cost", "n_evaluations", "history", ...}``."""
        return {
            "kp": self.gains.kp,
            "ki": self.gains.ki,
            "kd": self.gains.kd,
            "cost": self.cost,
            "n_evaluations": self.ga.n_evaluations,
            "n_generations": self.ga.n_generations,
            "penalised": self.ga.n_penalised,
            "history": [float(h) for h in self.ga.history],
            "mean_history": [float(h) for h in self.ga.mean_history],
            "seed": self.ga.seed,
            "crossover_fraction": self.ga.settings.crossover_fraction,
            "stop_reason": self.ga.stop_reason,
        }

    def summary(self) -> str:
        """One line: the gains ``Kp`` [N/m], ``Ki`` [N/(m s)], ``Kd`` [N s/m] (per radian for
        ``u2``), the best cost and the GA's evaluations."""
        g = self.gains
        return (
            f"Kp {g.kp:.3e}  Ki {g.ki:.3e}  Kd {g.kd:.3e}  cost {self.cost:.3g}  "
            f"({self.ga.n_evaluations} evaluations)"
        )


def _channel_seeds(seed: int) -> dict[str, int]:
    """The GA seed of each channel (``u1``, ``u2``), drawn from the run's ``seed``."""
    words = np.random.SeedSequence(seed).generate_state(2)
    return {"u1": int(words[0]), "u2": int(words[1])}


def _check_gain_bounds(lower: Any, upper: Any) -> None:
    """Raise a :class:`ParameterError` unless ``lower`` and ``upper`` are 3 gains (``kp``,
    ``ki``, ``kd``) with ``0 < lower < upper``."""
    low, high = np.asarray(lower, float), np.asarray(upper, float)
    if low.shape != (3,) or high.shape != (3,) or np.any(low <= 0) or np.any(high <= low):
        raise ParameterError(
            f"`lower` and `upper` must be 3 gains with 0 < lower < upper; got {lower}, {upper}"
        )


def finite_json(value: Any) -> Any:
    """``value`` with every non-finite float replaced by None (JSON has no inf or NaN: an
    infinite margin, no crossover, becomes null)."""
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [finite_json(v) for v in value]
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    return value


def run_header(formulation: str, result: Any) -> dict[str, Any]:
    """The keys that open every tuning's JSON: what was tuned, on what, with which seed and
    which version of rrvctl (``result`` has ``preset``, ``track_preset``, ``parameters_sha256``
    and ``seed``)."""
    from .._version import __version__

    return {
        "formulation": formulation,
        "preset": result.preset,
        "track_preset": result.track_preset,
        "parameters_sha256": result.parameters_sha256,
        "seed": result.seed,
        "version": __version__,
    }
