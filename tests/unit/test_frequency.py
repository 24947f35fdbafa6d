"""Frequency-domain helpers of rrvctl.frequency against closed forms."""

from __future__ import annotations

import numpy as np
import pytest

from rrvctl.frequency import Receptance, receptance, refined_peak

GRID = np.geomspace(0.1, 100.0, 60)  # 12 % steps


def _oscillator(f_n: float, zeta: float):
    """``|H| = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2)``, ``r = f / f_n``."""

    def mag(f):
        r = np.asarray(f, dtype=float) / f_n
        return 1.0 / np.sqrt((1 - r**2) ** 2 + (2 * zeta * r) ** 2)

    return mag


def _peak(zeta: float) -> float:
    """Peak of the oscillator's ``|H|``, at ``r = sqrt(1 - 2 zeta^2)``."""
    return 1.0 / (2 * zeta * np.sqrt(1 - zeta**2))


def test_receptance_magnitude_and_phase_of_hand_values():
    """``magnitude`` is ``|H|`` and ``phase_deg`` is ``angle(H)`` in degrees."""
    values = np.array([3.0 + 4.0j, -2.0j, -1.0 + 0.0j])
    result = Receptance(np.array([1.0, 2.0, 3.0]), values, 1e8, 12.0, "sleeper")
    np.testing.assert_allclose(result.magnitude, [5.0, 2.0, 1.0], rtol=1e-15)
    data = result.as_dict()
    np.testing.assert_allclose(data["magnitude_m_per_n"], [5.0, 2.0, 1.0], rtol=1e-15)
    expected = [np.degrees(np.arctan2(4.0, 3.0)), -90.0, 180.0]
    np.testing.assert_allclose(data["phase_deg"], expected, rtol=1e-13)
    assert expected[0] == pytest.approx(53.130102354, rel=1e-9)


def test_receptance_of_the_damped_track_lags_the_force(params):
    """With ``Z = K - w^2 M + j w C`` symmetric and ``q = Z^-1 b``, ``conj(H) = q^H Z q`` whose
    imaginary part is ``w q^H C q > 0``: the displacement lags the force, phase in (-180, 0)."""
    result = receptance(params, [20.0, 100.0, 500.0, 1442.0], at="midspan")
    assert np.all(result.receptance.imag < 0.0)
    phase = np.asarray(result.as_dict()["phase_deg"])
    assert np.all((phase > -180.0) & (phase < 0.0))


@pytest.mark.parametrize("fraction", [0.25, 0.75])
def test_refined_peak_between_grid_points_on_either_side(fraction):
    """A resonance a quarter or three quarters of the way (in log) between two grid points:
    the zoom spans both neighbours of the largest grid point, so either side is found."""
    zeta = 0.05
    f_peak = GRID[30] ** (1 - fraction) * GRID[31] ** fraction
    mag = _oscillator(f_peak / np.sqrt(1 - 2 * zeta**2), zeta)
    largest = 31 if fraction > 0.5 else 30
    assert int(np.argmax(mag(GRID))) == largest
    assert mag(GRID).max() < 0.95 * _peak(zeta)  # what the grid alone would say
    peak, at = refined_peak(mag, GRID, mag(GRID), (0.1, 100.0))
    assert peak == pytest.approx(_peak(zeta), rel=1e-4)
    assert at == pytest.approx(f_peak, rel=1e-3)


def test_refined_peak_of_a_band_above_the_resonance_is_its_lowest_grid_point():
    """Above the resonance ``|H|`` falls: the peak in the band is at the band's lowest grid
    point, and nothing below the band is searched."""
    mag = _oscillator(1.0, 0.05)
    band = (2.0, 100.0)
    first = GRID[GRID >= band[0]][0]
    peak, at = refined_peak(mag, GRID, mag(GRID), band)
    assert at == first
    assert peak == pytest.approx(float(mag(first)), rel=1e-12)


def test_refined_peak_with_one_candidate_refines_the_largest():
    """Two resonances, 10.0 at 1 Hz (zeta 0.05) and 2.55 at 10 Hz (zeta 0.2): with one
    candidate it is the larger one that is refined."""

    def mag(f):
        return np.maximum(_oscillator(1.0, 0.05)(f), _oscillator(10.0, 0.2)(f))

    peak, at = refined_peak(mag, GRID, mag(GRID), (0.1, 100.0), candidates=1)
    assert peak == pytest.approx(_peak(0.05), rel=1e-4)
    assert at == pytest.approx(np.sqrt(1 - 2 * 0.05**2), rel=1e-3)
