"""The response to the track's vertical alignment: the closed form against time stepping, the
cases' geometry, and their validation."""

import numpy as np
import pytest

from rrvctl.alignment import (
    ALIGNMENT_CASES,
    AlignmentCases,
    AlignmentGrid,
    alignment_response,
    simulate_alignment,
)
from rrvctl.exceptions import ParameterError

WHEELS = (9.0, 6.5, -6.5, -9.0)  # [m], leading first
DT = 0.005


def _system(seed=0, n=6, outputs=3):
    """A stable discrete system with distinct eigenvalues in 0.5 < |z| < 0.97 (no defective
    or vanishing modes), four wheel inputs."""
    rng = np.random.default_rng(seed)
    radii = rng.uniform(0.5, 0.97, n // 2)
    angles = rng.uniform(0.01, 0.5, n // 2)
    blocks = [
        r * np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        for r, t in zip(radii, angles, strict=True)
    ]
    t = rng.normal(size=(n, n))
    a = (
        t
        @ np.block(
            [
                [blocks[i] if i == j else np.zeros((2, 2)) for j in range(n // 2)]
                for i in range(n // 2)
            ]
        )
        @ np.linalg.inv(t)
    )
    return a, rng.normal(size=(n, 4)), rng.normal(size=(outputs, n)), rng.normal(size=(outputs, 4))


def _modal(a, b, c):
    lam, vec = np.linalg.eig(a)
    return lam, c @ vec, np.linalg.solve(vec, b.astype(complex))


def test_closed_form_peaks_are_the_time_stepped_ones():
    a, b, c, d = _system()
    cases = AlignmentCases(settle=3.0)
    speeds = (5.0, 20.0)
    grid = AlignmentGrid(cases, speeds, wheel_positions=WHEELS, dt=DT, stride=1)
    resp = alignment_response(_modal(a, b, c), d, outputs=("y0", "y1", "y2"), grid=grid,
                              fast_decay=0.0)  # fmt: skip
    for s_i, v in enumerate(speeds):
        for name, profile in cases.profiles(v).items():
            if name == "curve":
                continue  # its exit needs the settled curve: below
            span = profile.breaks()[0][-1] + WHEELS[0] - WHEELS[-1]
            y = simulate_alignment(a, b, c, d, profile=profile, speed=v, dt=DT,
                                   wheel_positions=WHEELS, duration=span / v + 3.0)  # fmt: skip
            ref = np.max(np.abs(y), axis=1)
            got = resp.peaks[ALIGNMENT_CASES.index(name), s_i]
            # the tail bound (beyond the window, 0.97^600 of the transient) is below 1e-7
            np.testing.assert_allclose(got, ref, rtol=1e-6)


def test_the_stride_and_the_fast_modes_bound_keep_the_peaks_close():
    a, b, c, d = _system(seed=2)
    grid1 = AlignmentGrid(AlignmentCases(), (15.0,), wheel_positions=WHEELS, dt=DT, stride=1)
    grid4 = AlignmentGrid(AlignmentCases(), (15.0,), wheel_positions=WHEELS, dt=DT, stride=4)
    exact = alignment_response(_modal(a, b, c), d, outputs=("a", "b", "c"), grid=grid1,
                               fast_decay=0.0).peaks  # fmt: skip
    coarse = alignment_response(_modal(a, b, c), d, outputs=("a", "b", "c"), grid=grid4).peaks
    np.testing.assert_allclose(coarse, exact, rtol=0.05)


def test_radius_scales_with_the_speed_and_the_hump_keeps_its_height():
    cases = AlignmentCases()
    assert cases.radius(20.0) == pytest.approx(2000.0, rel=1e-12)
    assert cases.radius(5.0) == pytest.approx(125.0, rel=1e-12)
    for v in (5.0, 20.0):
        hump = cases.profiles(v)["hump"]
        s = np.linspace(-10.0, 4 * hump.arc_length + 10.0, 20001)
        assert np.max(hump.profile(s)) == pytest.approx(0.2, rel=1e-6)
        # curvature +-1/R: V^2/R = a_v, the same vertical acceleration at every speed
        curvature = np.gradient(np.gradient(hump.profile(s), s), s)
        assert np.max(np.abs(curvature)) * v**2 == pytest.approx(0.2, rel=1e-2)


def test_bad_cases_and_grids_are_refused():
    with pytest.raises(ParameterError, match=r"`alignment.vertical_acceleration` must be > 0"):
        AlignmentCases(vertical_acceleration=0.0)
    with pytest.raises(ParameterError, match=r"`hump.height` must be <= 0.5"):
        AlignmentCases(hump_height=0.8)
    with pytest.raises(ParameterError, match=r"`grade.change` must be <= 0.1"):
        AlignmentCases(gradient=0.2)
    with pytest.raises(ParameterError, match=r"`stride` must be an integer >= 1"):
        AlignmentGrid(AlignmentCases(), (10.0,), wheel_positions=WHEELS, dt=DT, stride=0)
    a, b, c, d = _system()
    grid = AlignmentGrid(AlignmentCases(), (10.0,), wheel_positions=WHEELS, dt=DT)
    lam, r, q = _modal(a, b, c)
    with pytest.raises(ParameterError, match="asymptotically stable"):
        alignment_response(
            (lam / np.min(np.abs(lam)) * 1.01, r, q), d, outputs=("a", "b", "c"), grid=grid
        )
    with pytest.raises(ParameterError, match="one row per output"):
        alignment_response((lam, r, q), d, outputs=("a",), grid=grid)
