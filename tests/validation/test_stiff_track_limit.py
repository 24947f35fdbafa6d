"""Stiff-track limit: the paper's first verification (Section 4, Fig. 5).

Talebitooti & Bayat verify their coupled model by giving the track "a great number for the
stiffness" and comparing with the rigid-track 10-DOF model of Li et al. Here the same vehicle is
put on the Zhai 2004 track with every track stiffness (rail EI, pad, ballast, ballast shear,
subgrade) multiplied by a factor; the vehicle modes must converge to those of the rigid-track
model, which keeps only the Hertz spring under each wheel.

Tolerance: at a factor 1e4 the track under a wheel is ~1e12 N/m, 1000 times the Hertz
stiffness (~1e9 N/m), so the wheelset-on-Hertz-spring mode is within ~0.1 % of the rigid one
(the moving rail mass adds a little more) and the suspension modes agree to 1e-4.
"""

import numpy as np
import pytest

from rrvctl.modal import modal_analysis
from rrvctl.model import build_model
from rrvctl.parameters import scale_track_stiffness as stiffened

LABELS = ("carbody.bounce", "carbody.pitch", "bogie1.bounce", "bogie1.pitch")


def vehicle_frequencies(model):
    modes = modal_analysis(model)
    return np.array([modes.find(label).freq_hz for label in LABELS])


def test_vehicle_modes_converge_to_the_rigid_track_model(params):
    rigid = vehicle_frequencies(build_model(params, track="rigid"))
    errors = []
    for factor in (1.0, 1e2, 1e4):
        elastic = vehicle_frequencies(build_model(stiffened(params, factor)))
        errors.append(np.max(np.abs(elastic / rigid - 1)))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-4


def test_wheelset_mode_converges_to_the_hertz_spring(params):
    rigid = modal_analysis(build_model(params, track="rigid")).find("wheelset1.bounce").freq_hz
    # m_w on k_H: sqrt(k_H / m_w) / 2 pi with the static Hertz stiffness.
    k_h = build_model(params, track="rigid").equilibrium.contact_stiffness[0]
    m_w = params.vehicle.wheelset_mass
    assert rigid == pytest.approx(np.sqrt(k_h / m_w) / (2 * np.pi), rel=0.01)
    stiff = build_model(stiffened(params, 1e4))
    wheel = [m.freq_hz for m in modal_analysis(stiff) if m.label.startswith("wheelset")]
    assert min(wheel) == pytest.approx(rigid, rel=0.01)
