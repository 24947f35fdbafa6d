"""Linear (contact linearised at equilibrium) against nonlinear Hertz contact, same integrator.

For a small irregularity the compression changes by a small fraction ``e`` of its static value
and the Hertz law ``P ~ delta^1.5`` departs from its tangent by ~``e/4`` of the dynamic force:
a 0.5 mm dip changes the contact force by ~1.5 % (e ~ 1 %), so the runs must agree to 0.5 % in
the dynamic contact force and 0.1 % in the car-body acceleration (which the contact reaches
through two suspension stages). A 10 mm, 0.3 m dip at 20 m/s unloads the wheels completely: the
nonlinear run loses contact for tens of milliseconds, the linear one pulls the wheel down
through tension it cannot have, and they diverge.
"""

import numpy as np

from rrvctl.excitation import CosineDip
from rrvctl.simulate import simulate_both


def test_small_irregularity_agrees(model):
    runs = simulate_both(model, CosineDip(length=1.0, depth=0.0005), speed=7.5, duration=2.0)
    lin, non = runs["linear"], runs["nonlinear"]
    assert non.contact_loss_s == [0.0] * 4
    p0 = model.equilibrium.wheel_loads[0]
    np.testing.assert_allclose(
        non["carbody.acc_z"], lin["carbody.acc_z"], atol=1e-3 * lin.peak["carbody.acc_z"]
    )
    dyn_lin, dyn_non = lin["contact1.force"] - p0, non["contact1.force"] - p0
    np.testing.assert_allclose(dyn_non, dyn_lin, atol=5e-3 * np.abs(dyn_lin).max())


def test_large_irregularity_loses_contact_and_diverges(model):
    # an extreme dip (about 20 times the static wheel load at the impact): the point here is
    # the contact law, so the plausibility bound on the force is raised
    runs = simulate_both(
        model, CosineDip(length=0.3, depth=0.01), speed=20.0, duration=1.0, max_force_factor=50.0
    )
    lin, non = runs["linear"], runs["nonlinear"]
    assert all(t > 0.01 for t in non.contact_loss_s)
    assert lin["contact1.force"].min() < 0  # the linear contact pulls: not physical
    assert non["contact1.force"].min() == 0.0
    assert non.peak["contact1.force"] > 1.1 * lin.peak["contact1.force"]
    assert abs(non.peak["carbody.acc_z"] / lin.peak["carbody.acc_z"] - 1) > 0.2
