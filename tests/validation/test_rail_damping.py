"""Rayleigh rail damping: the pinned-pinned modes get exactly ``zeta = beta omega / 2``.

Source: the stiffness-proportional (Rayleigh) damping ``C_r = beta K_r`` of a beam (Clough &
Penzien, *Dynamics of Structures*, section 12-4): a mode ``phi`` of ``K phi = omega^2 M phi``
with ``C phi = beta K phi`` is a mode of the damped system with ``s^2 + beta omega^2 s + omega^2
= 0``, i.e. damping ratio ``beta omega / 2``. A pinned-pinned rail mode has a node at every
sleeper, so no pad deforms: ``K phi = K_r phi`` and the rail's Rayleigh damping is the only
damping it sees. Without it (``beta = 0``, the paper's model) these modes are on the imaginary
axis and the model is *marginal*; with it, *stable*.

Tolerance: 1e-6 relative on the damping ratio (the relation is exact; the eigensolver's rounding
is ~1e-12), and the mode frequency within 1e-6 of the undamped one times
``sqrt(1 - zeta^2)``. A factor 2 on the damping, or damping that also reaches the pads, fails.
"""

import math

import pytest

from rrvctl import build_model, load_preset
from rrvctl.modal import modal_analysis
from rrvctl.parameters import replace_path

BETA = 2.2e-6  # [s]: loss factor 0.02 at the 1.45 kHz pinned-pinned frequency


def test_pinned_pinned_modes_get_beta_omega_over_two():
    params = load_preset("talebitooti2017_road_rail")
    undamped = modal_analysis(build_model(params))
    stability = undamped.stability()
    assert stability.kind == "marginal"
    assert len(stability.marginal) >= 2
    damped = modal_analysis(build_model(replace_path(params, "track.rail.rayleigh_beta", BETA)))
    assert damped.stability().kind == "stable"
    for pole in stability.marginal:
        omega = 2 * math.pi * pole.freq_hz
        zeta = BETA * omega / 2
        mode = min(damped, key=lambda m: abs(m.eigenvalue.imag - omega * math.sqrt(1 - zeta**2)))
        assert mode.label == "track.rail"
        assert mode.damping_ratio == pytest.approx(zeta, rel=1e-6)
        assert mode.freq_hz == pytest.approx(pole.freq_hz, rel=1e-6)


def test_zero_beta_leaves_the_track_matrices_unchanged():
    """The default adds nothing (the reproduction stays the paper's model)."""
    params = load_preset("talebitooti2017_road_rail")
    assert params.track.rail.rayleigh_beta == 0.0
    base = build_model(params).damping
    again = build_model(replace_path(params, "track.rail.rayleigh_beta", 0.0)).damping
    assert (base != again).nnz == 0
