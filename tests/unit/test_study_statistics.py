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


def test_the_bode_peak_does_not_depend_on_the_frequency_grid():
    """The passive peak of |H| near 41 Hz read on two grids (the report's quick grid and the
    CLI's) is the same number once refined; on the grids themselves it is not."""
    import numpy as np

    from rrvctl import build_model, load_preset
    from rrvctl.analysis import closed_loop_frequency_response
    from rrvctl.reproduce.studies import bode_passive_active as bode

    model = build_model(load_preset())
    found = []
    for n in (31, 50):
        freq = np.geomspace(30.0, 55.0, n)
        h = {"passive": closed_loop_frequency_response(
            model, None, 2 * np.pi * freq, outputs=list(bode.ACC), speed=7.5, ideal=True
        )}  # fmt: skip
        peaks = bode._refined_peaks(model, (("passive", None),), freq, h, 7.5)
        grid = float(np.max(np.abs(h["passive"][:, 0])))
        found.append((peaks[("passive", "carbody.acc_z", "overall")], grid))
    (p1, f1), g1 = found[0]
    (p2, f2), g2 = found[1]
    assert abs(g1 / g2 - 1) > 5e-3  # the grids alone disagree
    np.testing.assert_allclose(p1, p2, rtol=1e-3)
    np.testing.assert_allclose(f1, f2, rtol=1e-3)


def test_the_bode_rows_at_one_frequency_compare_two_time_domain_runs(tmp_path):
    """Linear and nonlinear columns: the same harmonic-track run on the linearised and the
    Hertz contact, as in every paper study; the frequency response goes to the note."""
    import numpy as np

    from rrvctl import load_preset
    from rrvctl.reproduce._study import Context
    from rrvctl.reproduce.studies import bode_passive_active as bode

    freq = np.geomspace(0.1, 80.0, 40)
    labels = ("passive", "PID (tuned)")
    h = {lab: np.outer(1.0 / (1.0 + 1j * freq / (k + 1.0)), [1.0, 0.5]) for k, lab in
         enumerate(labels)}  # fmt: skip
    amplitude = bode.SINE_AMPLITUDE
    runs = {
        lab: {1.0: {
            "linear": {"carbody.acc_z": 14.63 * amplitude, "carbody.acc_pitch": 1.0 * amplitude,
                       "contact_loss_s": 0.0},
            "nonlinear": {"carbody.acc_z": 14.63 * amplitude, "carbody.acc_pitch": amplitude,
                          "contact_loss_s": 0.0},
        }}
        for lab in labels
    }  # fmt: skip
    margin = {"gain_margin": float("inf"), "phase_margin_deg": 61.0, "crossover_hz": 1.0}
    result = bode.BodeResult(
        speed=7.5, freq=freq, h=h, margins={"u1": margin, "u2": margin}, check_freqs=(1.0,),
        check=runs, frf_at={lab: np.array([[11.57, 1.0]]) for lab in labels}, worst_f=1.0,
        worst_k=0, gap_fine=0.0,
        peaks={(lab, name, band): (2.0, 1.0) for lab in labels for name in bode.ACC
               for band in ("car-body band", "overall")},
    )  # fmt: skip
    params = load_preset()
    context = Context(
        params=params, preset=params.name, quick=True, seed=0, workers=1, figures_dir=tmp_path
    )
    rendered = bode.render(result, context)
    (row,) = [
        c for c in rendered.comparisons
        if c.quantity == "|H| track profile -> car-body vertical acceleration, PID (tuned), 1 Hz"
    ]  # fmt: skip
    assert row.linear == 14.63 and row.nonlinear == 14.63  # both time domain
    assert "+0.00 % nonlinear against linear" in row.note
    assert "the continuous frequency response gives 11.57" in row.note
    margins = [c for c in rendered.comparisons if c.quantity.startswith("phase margin")]
    assert margins and all("sampled loop" in c.note for c in margins)
