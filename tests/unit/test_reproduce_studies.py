"""The computations of the reproduce studies, on their own: no renderer, no plotting module.

The whole quick report runs in tests/test_reproduce.py; here a study's ``compute`` is called
with ``rrvctl.plots`` made unimportable, and its numbers are checked against hand values.
"""

import sys

import numpy as np
import pytest

from rrvctl.reproduce import Context
from rrvctl.reproduce.studies import fig6_7_wheel_flat


@pytest.fixture
def no_plots(monkeypatch):
    """Any import of rrvctl.plots fails while the test runs."""
    monkeypatch.setitem(sys.modules, "rrvctl.plots", None)


def _context(params, tmp_path, **kw):
    return Context(
        params=params,
        preset=params.name,
        quick=True,
        seed=0,
        workers=1,
        figures_dir=tmp_path,
        **kw,
    )


def test_wheel_flat_compute_is_newton_and_clark_without_plots(params, tmp_path, no_plots):
    result = fig6_7_wheel_flat.compute(_context(params, tmp_path))
    assert result.static_load == pytest.approx(82e3, rel=1e-9)
    assert result.hand_load == pytest.approx(result.static_load, rel=1e-6)
    # Hertz compression (P0 G)^(2/3)
    g = result.case.params.hertz_constant
    assert result.compression == pytest.approx(g * result.static_load ** (2 / 3), rel=1e-6)
    lin, non = result.stats["linear"], result.stats["nonlinear"]
    assert non["min_force"] == 0.0 and non["loss"] > 0.0
    assert lin["min_force"] < 0.0  # the linearised contact pulls (its "loss": time in tension)
    assert 2.0 < non["peak_force"] / result.static_load < 5.0
    # the ringing is the wheelset's kHz band, not the period of the whole force (its inverse);
    # only wheel 1 carries the flat: the others lose (much) less contact than it does
    for stats in (lin, non):
        assert 300.0 < stats["ringing"] < 3000.0
        assert stats["ringing"] * stats["period"] > 1.0
    assert non["others_lost"] < 0.5 * non["loss"]
    assert set(result.runs["nonlinear"].signals) == {"contact1.force", "contact1.irregularity"}
    assert not list(tmp_path.iterdir())  # compute draws nothing
    with pytest.raises(ImportError):
        fig6_7_wheel_flat.render(result, _context(params, tmp_path))


def test_rigid_track_wheel_force_rings_at_the_wheelset_on_the_hertz_spring(params, no_plots):
    """Fig. 8's ringing: the wheelset on the linearised Hertz spring and the primary spring,
    sqrt((k_H + K1) / m_w) / 2 pi, damped by the primary damper alone."""
    from rrvctl.excitation import surface_irregularity
    from rrvctl.model import build_model
    from rrvctl.reproduce.studies._verification import SPEED, surface_runs
    from rrvctl.reproduce.studies.fig8_rigid_vs_coupled import _ringing
    from rrvctl.simulate import choose_time_step

    rigid = build_model(params, track="rigid")
    excitation = surface_irregularity()
    dt = choose_time_step(rigid, excitation, SPEED)
    ring = _ringing(params, rigid, surface_runs(rigid, excitation, dt)["nonlinear"], dt)
    v = params.vehicle
    k = ring["hertz_stiffness"] + v.primary.stiffness
    hand = np.sqrt(k / v.wheelset_mass) / (2 * np.pi)
    assert ring["hand_hz"] == pytest.approx(hand, rel=1e-12)
    assert ring["mode_hz"] == pytest.approx(hand, rel=5e-3)  # the rest of the vehicle barely moves
    assert ring["measured_hz"] == pytest.approx(hand, rel=0.02)  # spectral resolution ~1 Hz
    zeta = v.primary.damping / (2 * np.sqrt(k * v.wheelset_mass))
    assert ring["mode_damping"] == pytest.approx(zeta, rel=0.02) and zeta < 0.02


def test_the_penalty_text_is_what_the_ga_counted():
    from types import SimpleNamespace as NS

    from rrvctl.reproduce.studies.fig10_11_ga import _penalty_text, off_scale_generations

    history = np.array([2e-5, 1.5e-5, 1.2e-5])
    lifted = np.array([3.5e9, 4e-5, 2e-5])

    def channel(n, mean):
        return NS(ga=NS(n_penalised=n, n_evaluations=60, history=history, mean_history=mean))

    settings = NS(ga=NS(penalty=1e10))
    assert off_scale_generations(lifted, history) == 1
    assert off_scale_generations(2 * history, history) == 0
    result = NS(channels={"u1": channel(7, lifted), "u2": channel(0, 2 * history)})
    text = _penalty_text(result, settings)
    assert "u1 7 of 60, u2 0 of 60" in text and "1 generation(s) of u1" in text
    assert "unstable" in text and "no candidate" not in text
    clean = _penalty_text(NS(channels={"u1": channel(0, 2 * history)}), settings)
    assert "u1 0 of 60" in clean and "beyond the plotted range" not in clean


def test_the_controllers_table_does_not_round_a_stable_loop_to_the_unit_circle():
    """0.99999985 with six decimals reads "1.000000", as if the loop were marginal."""
    from rrvctl.reproduce.studies.controller_comparison import _stable_cell

    cell = _stable_cell({"classification": "stable", "spectral_radius": 0.99999985})
    assert cell == "stable (1 - 1.5e-07)"
    assert _stable_cell({"classification": "stable", "spectral_radius": 0.95}) == (
        "stable (0.950000)"
    )


def test_gap_words_give_the_gap_in_per_cent_of_the_peak():
    """A 3.1 % gap (0.031 of the peak) reads "within 3.1 %", one below 0.1 % "identical to"."""
    from rrvctl.reproduce.studies._common import gap_words

    assert gap_words(0.031) == "within 3.1 %"
    assert gap_words(2e-4) == "identical to 2e-04"
    assert gap_words(0.0) == "identical"


def test_the_sleeper_count_converges_where_every_larger_count_is_within_tolerance():
    """Fig. 3's verdict: the smallest N from which this and every larger N are within the
    tolerance of the reference; a small N within it by chance, before one outside it, does
    not count."""
    from rrvctl.reproduce.studies.fig3_sleepers import converged

    assert converged([20, 40, 80], [0.05, 0.005, 0.0], 0.01) == 40
    assert converged([20, 30, 40, 80], [0.005, 0.05, 0.002, 0.0], 0.01) == 40
    assert converged([20, 40, 80], [0.002, 0.001, 0.0], 0.01) == 20
    assert converged([20, 40, 80], [0.05, 0.02, 0.0], 0.01) == 80


@pytest.mark.parametrize("phase", [0.0, 0.7, np.pi / 2, 2.0])
def test_the_dominant_period_is_that_of_the_largest_spectral_magnitude(phase):
    """Figs. 6-7's period and ringing: on a static load with a 100 Hz oscillation and a weaker
    1 kHz one, whatever their phases, the 20 Hz - 3 kHz band gives 10 ms and the 300 Hz - 3 kHz
    band 1 ms (the spectrum's magnitude, not its real part, which a phase can cancel)."""
    from rrvctl.reproduce.studies.fig6_7_wheel_flat import FLAT_DT, _dominant_period

    t = np.arange(round(0.08 / FLAT_DT)) * FLAT_DT
    force = 82e3 + 20e3 * np.sin(2 * np.pi * 100 * t + phase)
    force += 8e3 * np.sin(2 * np.pi * 1000 * t + 2 * phase + 0.3)
    start = 1000  # 10 ms: the impact
    assert _dominant_period(force, start, FLAT_DT, (20.0, 3000.0)) == pytest.approx(0.01, rel=0.01)
    assert _dominant_period(force, start, FLAT_DT, (300.0, 3000.0)) == pytest.approx(1e-3, rel=0.01)
