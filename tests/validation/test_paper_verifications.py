"""The paper's verification cases in the time domain (Sections 4-5, Figs. 5-8).

Fig. 5 - high-stiffness track against the rigid-track 10-DOF model. Every track stiffness x1e3:
the car-body response must coincide with the rigid-track model's (0.1 % of the peak).

Figs. 6-7 - wheel-flat impact with Newton & Clark's inputs (J. Mech. Eng. Sci. 21 (1979)):
82 kN static wheel load, 500 kg unsprung mass per wheel, 117 km/h, a 50 mm long, 0.3 mm deep
haversine flat.
Expected from the paper: the contact force falls to zero as the flat arrives, then an impact
several times the static load, with oscillations of the order of 10 ms. Obtained here (Zhai 2009
coach with the Newton & Clark wheel load, Zhai 2004 track): ~0.3 ms out of contact, a peak of
about 232 kN (2.8 x P0), a ~1.6 kHz ringing that dies out within ~6 ms and a dominant
oscillation near 62 Hz (16 ms; the largest spectral peak, 20 Hz - 3 kHz, of the 60 ms after the
impact). Newton & Clark's measured peak is in their figures only, not quoted in any
source found, so it is not asserted.

Fig. 8 - rigid-track vs coupled car-body response to the surface irregularity. The paper reports
"significant differences". With the default preset the track (86 MN/m per wheel) is ~100 times
stiffer than the suspension, so the car-body peaks differ by about 1 % (the elastic track's
slightly higher), while the wheel-rail force is larger on the rigid track (the paper's
"overloads"): that part agrees. Both facts are asserted.
"""

import numpy as np
import pytest

from rrvctl.excitation import surface_irregularity
from rrvctl.model import build_model
from rrvctl.parameters import scale_track_stiffness
from rrvctl.presets import newton_clark
from rrvctl.simulate import simulate


def test_fig5_high_stiffness_track_equals_the_rigid_track_model(params, rigid_model):
    excitation = surface_irregularity()
    rigid = simulate(rigid_model, excitation, speed=7.5, duration=3.0, dt=1e-4)
    stiff_model = build_model(scale_track_stiffness(params, 1e3))
    stiff = simulate(stiff_model, excitation, speed=7.5, duration=3.0, dt=1e-4)
    for name in ("carbody.z", "carbody.acc_z", "carbody.acc_pitch"):
        np.testing.assert_allclose(stiff[name], rigid[name], atol=1e-3 * rigid.peak[name])


def test_figs6_7_wheel_flat_impact():
    case = newton_clark()
    model = build_model(case.params)
    p0 = model.equilibrium.wheel_loads[0]
    assert p0 == pytest.approx(82e3)
    assert case.flat.depth == pytest.approx(3e-4)
    assert case.speed == pytest.approx(117 / 3.6)
    result = simulate(model, case.flat, speed=case.speed, duration=0.08, dt=1e-5)
    force, time = result["contact1.force"], result.time
    (start, end), *_ = result.contact_loss[0]
    impact = int(np.argmax(force))
    assert start < time[impact]  # unloading first, then the impact
    assert 1e-4 < end - start < 2e-3
    assert 2.0 < force[impact] / p0 < 5.0
    # dominant oscillation after the impact, 20 Hz - 3 kHz
    seg = force[impact : impact + 6000] - p0
    seg = (seg - seg.mean()) * np.hanning(seg.size)
    spectrum = np.abs(np.fft.rfft(seg, 8 * seg.size))
    freq = np.fft.rfftfreq(8 * seg.size, 1e-5)
    band = (freq > 20) & (freq < 3000)
    period = 1 / freq[band][np.argmax(spectrum[band])]
    assert 5e-3 < period < 30e-3
    assert result.contact_loss_s[1:] == [0.0, 0.0, 0.0]


def test_fig8_rigid_versus_coupled_car_body(params, model, rigid_model):
    excitation = surface_irregularity()
    rigid = simulate(rigid_model, excitation, speed=7.5, duration=3.0)
    coupled = simulate(model, excitation, speed=7.5, duration=3.0)
    for name in ("carbody.z", "carbody.acc_z", "carbody.acc_pitch"):
        assert coupled.peak[name] == pytest.approx(rigid.peak[name], rel=0.03)
    assert rigid.peak["contact1.force"] > coupled.peak["contact1.force"]
    assert rigid.peak["wheelset1.acc_z"] > coupled.peak["wheelset1.acc_z"]
