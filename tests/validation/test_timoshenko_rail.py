"""The Timoshenko rail element against closed forms of Timoshenko beam theory.

Element: the interdependent-interpolation element (IIE) of Friedman & Kosmatka, Computers &
Structures 47 (1993) 473-481. Rail: the Zhai 2004 track's 60 kg/m rail with the section values
of the shipped preset (A = 77.45 cm^2, G = E / (2 (1 + 0.3)), kappa = 0.4).

- Pinned-pinned resonance: the mode of an infinite beam on rigid supports at spacing d whose
  half-wavelength is one bay is the first mode of one simply supported bay, w = W sin(pi x / d),
  theta = T cos(pi x / d), which solves Timoshenko's equations exactly with omega^2 the lower
  root of ``(rho A w^2 - kGA k^2)(rho I w^2 - EI k^2 - kGA) - (kGA k)^2 = 0``, k = pi / d
  (Timoshenko, Phil. Mag. 41 (1921) 744; e.g. Han, Benaroya & Wei, J. Sound Vib. 225 (1999)
  935). Tolerance 1 %. The IIE frequencies converge as h^2 here (the rail's shear parameter
  phi = 12 EI / (kGA h^2) is 3.6 on a 0.3 m element): 4.2 % at two elements a bay, 1.0 % at
  four, 0.45 % at six, so the test uses six (a Timoshenko rail wants elements_per_span >= 4).
- Static stiffness of an infinite Timoshenko beam on a Winkler foundation of modulus k under a
  point load: from the Fourier transform of the static equations,
  ``w(0)/P = (1/sqrt(q) + b) / (2 EI sqrt(p + 2 sqrt(q)))`` with ``b = EI / kGA``,
  ``p = k b / EI``, ``q = k / EI`` (``b = 0``: Hetenyi's ``beta / (2 k)``). The FE track
  approximates the foundation by supports every 5 cm; tolerance 1 %.
"""

import dataclasses

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse.linalg as spla

from rrvctl.frequency import receptance
from rrvctl.model.track import (
    beam_element,
    shear_parameter,
    timoshenko_rotation_shape,
    timoshenko_shape,
    track_matrices,
)
from rrvctl.parameters import SpringDamper
from rrvctl.presets import load_track


@pytest.fixture(scope="module")
def track():
    return load_track("zhai2004_ballasted_track")


@pytest.fixture(scope="module")
def rail(track):
    return dataclasses.replace(track.rail, theory="timoshenko")


def pinned_pinned_timoshenko(rail, d):
    """Lowest root omega [rad/s] of the simply supported Timoshenko bay (module docstring)."""
    ei, kga, rho_a, rho_i = (
        rail.bending_stiffness,
        rail.shear_stiffness,
        rail.mass_per_length,
        rail.rotary_inertia,
    )
    k = np.pi / d
    # a w^4 + b w^2 + c = 0 in w^2
    a = rho_a * rho_i
    b = -(rho_a * (ei * k * k + kga) + rho_i * kga * k * k)
    c = kga * k * k * (ei * k * k + kga) - (kga * k) ** 2
    return np.sqrt(min(np.roots([a, b, c]).real))


def bay_frequency(rail, d, n_el):
    """First natural frequency [rad/s] of one pinned-pinned bay of ``n_el`` elements."""
    h = d / n_el
    k_e, m_e = beam_element(
        rail.bending_stiffness,
        rail.mass_per_length,
        h,
        shear_stiffness=rail.shear_stiffness,
        rotary_inertia=rail.rotary_inertia,
    )
    n = 2 * (n_el + 1)
    k, m = np.zeros((n, n)), np.zeros((n, n))
    for e in range(n_el):
        k[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += k_e
        m[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += m_e
    free = [i for i in range(n) if i not in (0, n - 2)]
    values = sla.eigh(k[np.ix_(free, free)], m[np.ix_(free, free)], eigvals_only=True)
    return np.sqrt(values[0])


def test_pinned_pinned_frequency_against_timoshenko_theory(track, rail):
    d = track.sleeper_spacing
    exact = pinned_pinned_timoshenko(rail, d)
    assert bay_frequency(rail, d, 6) == pytest.approx(exact, rel=0.01)
    # far below Euler-Bernoulli's (pi / 2 d^2) sqrt(EI / m): shear and rotary inertia matter
    euler = np.pi**2 / d**2 * np.sqrt(rail.bending_stiffness / rail.mass_per_length)
    assert exact / (2 * np.pi) == pytest.approx(1072.7, rel=1e-3)
    assert exact < 0.8 * euler


def test_convergence_with_elements_per_bay_without_shear_locking(track, rail):
    """The error falls monotonically and at second order with the elements per bay; with the
    shear stiffness a hundred times larger (towards a slender beam, where elements with
    independent interpolations lock) the IIE tends to the Hermite element's accuracy: no
    locking."""
    d = track.sleeper_spacing
    exact = pinned_pinned_timoshenko(rail, d)
    errors = np.array([bay_frequency(rail, d, n) / exact - 1 for n in (1, 2, 4, 8)])
    assert np.all(errors > 0)  # consistent mass: from above
    assert np.all(np.diff(errors) < 0)
    assert np.all((errors[1:-1] / errors[2:] > 3.5) & (errors[1:-1] / errors[2:] < 4.5))
    assert errors[3] < 0.003
    slender = dataclasses.replace(rail, shear_modulus=100 * rail.shear_modulus)
    exact = pinned_pinned_timoshenko(slender, d)
    assert bay_frequency(slender, d, 2) == pytest.approx(exact, rel=0.01)


def test_track_receptance_peaks_at_the_timoshenko_pinned_pinned_frequency(track, rail):
    """On the whole track (pads, not rigid supports) the midspan receptance peaks within 2 % of
    the closed form, as the Euler-Bernoulli track does at its own (test_track_receptance)."""
    freq = np.geomspace(800.0, 1600.0, 800)
    fine = dataclasses.replace(track, rail=rail, elements_per_span=6)
    tim = receptance(fine, freq, at="midspan")
    peak = freq[np.argmax(tim.magnitude)]
    exact = pinned_pinned_timoshenko(rail, track.sleeper_spacing) / (2 * np.pi)
    assert peak == pytest.approx(exact, rel=0.02)


@pytest.mark.parametrize("modulus", [1e8, 1e9])
def test_static_stiffness_on_a_winkler_foundation(track, rail, modulus):
    """Supports every 5 cm (stiff pads on a spring of k d each) against the closed form, over a
    support; the Euler-Bernoulli rail on the same foundation is stiffer by more than the
    tolerance (by 0.4 % at the track's own 1e8 N/m^2, 23 % at 1e9)."""
    d = 0.05
    ei, b = rail.bending_stiffness, rail.bending_stiffness / rail.shear_stiffness
    deflection = {}
    for theory in ("timoshenko", "euler_bernoulli"):
        support = dataclasses.replace(
            track,
            rail=dataclasses.replace(rail, theory=theory),
            sleeper_spacing=d,
            n_sleepers=400,
            elements_per_span=1,
            boundary="free",
            end_distance=0.0,
            ballast_mass=0.0,
            ballast_shear=None,
            subgrade=None,
            pad=SpringDamper(1e14, 0.0),
            ballast=SpringDamper(modulus * d, 0.0),
        )
        matrices = track_matrices(support)
        row = matrices.rail_interpolation(support.sleeper_positions[200])
        deflection[theory] = row @ spla.spsolve(matrices.stiffness.tocsc(), row)
    p, q = modulus * b / ei, modulus / ei
    closed = (1 / np.sqrt(q) + b) / (2 * ei * np.sqrt(p + 2 * np.sqrt(q)))
    assert deflection["timoshenko"] == pytest.approx(closed, rel=0.01)
    assert deflection["euler_bernoulli"] < closed * (1 - 0.003)


def test_euler_bernoulli_recovered_as_the_shear_stiffness_grows(rail):
    """kappa G A -> infinity (and no rotary inertia): the Hermite element, matrices and shape
    functions, to the order of 1 / (kappa G A)."""
    h = 0.3
    k_eb, m_eb = beam_element(rail.bending_stiffness, rail.mass_per_length, h)
    k_t, m_t = beam_element(
        rail.bending_stiffness, rail.mass_per_length, h, shear_stiffness=1e20 * rail.area
    )
    np.testing.assert_allclose(k_t, k_eb, rtol=1e-9, atol=1e-9 * np.abs(k_eb).max())
    np.testing.assert_allclose(m_t, m_eb, rtol=1e-9, atol=1e-9 * np.abs(m_eb).max())
    phi = shear_parameter(rail.bending_stiffness, rail.shear_stiffness, h)
    assert 3.0 < phi < 4.0  # the rail's own on a 0.3 m element: shear dominates the element
    stiff = dataclasses.replace(rail, shear_modulus=rail.shear_modulus * 1e9)
    rec = {
        r.theory: receptance(
            dataclasses.replace(load_track("zhai2004_ballasted_track"), rail=r), [0.01, 900.0]
        )
        for r in (stiff, dataclasses.replace(rail, theory="euler_bernoulli"))
    }
    # equal statically; at 900 Hz the rotary inertia left in (a Rayleigh beam) adds 0.5 %,
    # where the rail's real shear flexibility makes a 4 % difference
    assert rec["timoshenko"].static_stiffness == pytest.approx(
        rec["euler_bernoulli"].static_stiffness, rel=1e-6
    )
    np.testing.assert_allclose(
        rec["timoshenko"].magnitude, rec["euler_bernoulli"].magnitude, rtol=0.01
    )
    real = receptance(
        dataclasses.replace(load_track("zhai2004_ballasted_track"), rail=rail), [900.0]
    )
    assert abs(real.magnitude[0] / rec["euler_bernoulli"].magnitude[1] - 1) > 0.03


def test_iie_stiffness_is_the_strain_energy_of_its_shape_functions(rail):
    """``int EI N_theta'^T N_theta' + kGA (N_w' - N_theta)^T (N_w' - N_theta) dx`` by
    quadrature (from the shape functions) equals the closed-form stiffness: the contact
    interpolation (N_w) and the element matrices are one element."""
    h = 0.3
    ei, kga = rail.bending_stiffness, rail.shear_stiffness
    phi = shear_parameter(ei, kga, h)
    k_closed, _ = beam_element(ei, rail.mass_per_length, h, shear_stiffness=kga)
    points, weights = np.polynomial.legendre.leggauss(6)
    eps = 1e-6
    k = np.zeros((4, 4))
    for point, weight in zip(points, weights, strict=True):
        xi = 0.5 * (point + 1)
        # derivatives d/dx = (1/h) d/dxi by central differences of the polynomials
        dw = (timoshenko_shape(xi + eps, h, phi) - timoshenko_shape(xi - eps, h, phi)) / (
            2 * eps * h
        )
        rot = timoshenko_rotation_shape(xi, h, phi)
        drot = (
            timoshenko_rotation_shape(xi + eps, h, phi)
            - timoshenko_rotation_shape(xi - eps, h, phi)
        ) / (2 * eps * h)
        gamma = dw - rot
        k += 0.5 * h * weight * (ei * np.outer(drot, drot) + kga * np.outer(gamma, gamma))
    np.testing.assert_allclose(k, k_closed, rtol=1e-6, atol=1e-6 * np.abs(k_closed).max())
