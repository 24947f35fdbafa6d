"""The computations of the reproduce studies, on their own: no renderer, no plotting module.

The whole quick report runs in tests/test_reproduce.py; here a study's ``compute`` is called
with ``rrvctl.plots`` made unimportable, and its numbers are checked against hand values.
"""

import sys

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
    assert set(result.runs["nonlinear"].signals) == {"contact1.force", "contact1.irregularity"}
    assert not list(tmp_path.iterdir())  # compute draws nothing
    with pytest.raises(ImportError):
        fig6_7_wheel_flat.render(result, _context(params, tmp_path))
