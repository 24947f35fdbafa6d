"""The track alone: resonances of the receptance (Knothe & Grassie, Vehicle System Dynamics
22 (1993); track of Zhai, Wang & Lin, J. Sound Vib. 270 (2004)).

- Pinned-pinned resonance of an Euler-Bernoulli rail on supports at spacing d:
  f = (pi / (2 d^2)) sqrt(EI / m), 1.44 kHz for the Zhai 2004 track; a peak at midspan and an
  anti-resonance over the sleeper. Tolerance 2 %: the FE rail (0.3 m elements) and the pad
  stiffness shift it a little.
- Lower peaks from the sleeper and ballast masses on their springs: tens to a few hundred Hz.
- Static stiffness against the beam on a Winkler foundation, k = 2 k_f / beta with
  k_f = k_support / d and beta = (k_f / 4 EI)^(1/4) (Timoshenko, Strength of Materials II); with
  the ballast shear switched off the discrete supports are within 3 % of it.
"""

import numpy as np
import pytest
from scipy.signal import argrelextrema

from rrvctl.frequency import receptance
from rrvctl.parameters import replace_path

FREQ = np.geomspace(5.0, 3000.0, 1500)


def pinned_pinned(track):
    d = track.sleeper_spacing
    return np.pi / (2 * d * d) * np.sqrt(track.rail.bending_stiffness / track.rail.mass_per_length)


def test_pinned_pinned_resonance(params):
    f_pp = pinned_pinned(params.track)
    assert f_pp == pytest.approx(1442.0, rel=1e-3)
    mid = receptance(params, FREQ, at="midspan")
    high = FREQ > 800
    peak = FREQ[high][np.argmax(mid.magnitude[high])]
    assert peak == pytest.approx(f_pp, rel=0.02)
    over = receptance(params, FREQ, at="sleeper")
    near = (FREQ > 0.9 * f_pp) & (FREQ < 1.1 * f_pp)
    # Over the sleeper the rail hardly moves in that mode: far less than at midspan.
    assert over.magnitude[near].min() < 0.1 * mid.magnitude[near].max()


def test_low_frequency_track_resonances(params):
    over = receptance(params, FREQ, at="sleeper")
    maxima = FREQ[argrelextrema(over.magnitude, np.greater)[0]]
    low = maxima[maxima < 500]
    assert len(low) >= 2
    assert 20 < low[0] < 150  # whole track on ballast and subgrade
    assert low[1] < 500  # rail on pads over the sleepers


def test_static_stiffness_against_the_winkler_beam(params):
    no_shear = replace_path(params, "track.ballast_shear.stiffness", 1e-6)
    track = no_shear.track
    k_support = 1 / (
        1 / track.pad.stiffness + 1 / track.ballast.stiffness + 1 / track.subgrade.stiffness
    )
    k_f = k_support / track.sleeper_spacing
    beta = (k_f / (4 * track.rail.bending_stiffness)) ** 0.25
    winkler = 2 * k_f / beta
    assert receptance(no_shear, [10.0]).static_stiffness == pytest.approx(winkler, rel=0.03)
    # The shear coupling spreads the load over more ballast: a stiffer track.
    assert receptance(params, [10.0]).static_stiffness > winkler


def test_receptance_is_the_static_compliance_at_low_frequency(params):
    result = receptance(params, [0.01])
    assert result.magnitude[0] == pytest.approx(1 / result.static_stiffness, rel=1e-4)
