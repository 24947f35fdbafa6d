"""Every statistic of a study compared only with one of the same kind."""

from __future__ import annotations

from rrvctl.reproduce.studies import comfort_speed_sweep
from rrvctl.stochastic import StochasticMetrics


class _Response:
    """A spectral response: its stationary metrics and its P95 estimate of N_MV."""

    def __init__(self, metrics, p95):
        self._metrics, self._p95 = metrics, p95

    def metrics(self):
        return self._metrics

    def nmv_percentile(self):
        return self._p95


def test_the_spectral_n_mv_of_the_comfort_sweep_is_the_p95_like_the_monte_carlo_one():
    """The Monte Carlo N_MV is 6 x the P95 of the 5-s block rms (EN 12299); the spectral
    sweep's column, lines and comparison carry the same statistic, not 6 a_Wb,rms."""
    fields = StochasticMetrics.__dataclass_fields__
    stationary = StochasticMetrics(**{name: 0.343 for name in fields if name != "output_rms"},
                                   output_rms={})  # fmt: skip
    metrics = comfort_speed_sweep._p95_metrics(_Response(stationary, 0.49))
    assert metrics.nmv == 0.49
    assert metrics.weighted_rms == stationary.weighted_rms == 0.343
    assert "P95" in comfort_speed_sweep.COMFORT_METRICS["nmv"][0]
