"""Property tests over random valid parameter sets (hypothesis).

For any valid vehicle on the (shortened) Zhai track: M, C, K symmetric, M positive definite,
the static equilibrium carries exactly the determinate wheel loads with compressive contact,
and a run with no excitation stays at the equilibrium.
"""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rrvctl.model import build_model
from rrvctl.model.vehicle import static_wheel_loads
from rrvctl.parameters import minimum_sleepers, replace_path
from rrvctl.presets import load_preset
from rrvctl.simulate import simulate

BASE = load_preset()


@st.composite
def parameter_sets(draw):
    params = BASE
    scales = {
        "vehicle.carbody.mass": (2e3, 3e4),
        "vehicle.carbody.pitch_inertia": (1e4, 2e6),
        "vehicle.bogie.mass": (300.0, 3e3),
        "vehicle.bogie.pitch_inertia": (100.0, 3e3),
        "vehicle.wheelset_mass": (300.0, 1.5e3),
        "vehicle.primary.stiffness": (2e5, 5e6),
        "vehicle.primary.damping": (0.0, 1e5),
        "vehicle.secondary.stiffness": (1e5, 2e6),
        "vehicle.secondary.damping": (0.0, 1e5),
        "track.pad.stiffness": (2e7, 5e8),
        "track.ballast.stiffness": (5e7, 5e8),
        "track.subgrade.stiffness": (2e7, 3e8),
    }
    for path, (low, high) in scales.items():
        params = replace_path(params, path, draw(st.floats(low, high)))
    l2 = draw(st.floats(0.8, 1.5))
    l1 = draw(st.floats(l2 + 1.0, 6.0))
    params = replace_path(params, "vehicle.carbody_length", None)  # then 2 l1 + 2 overhang
    params = replace_path(params, "vehicle.wheelset_semi_spacing", l2)
    params = replace_path(params, "vehicle.bogie_semi_spacing", l1)
    params = replace_path(params, "vehicle.carbody_length", 2 * l1 + draw(st.floats(0.0, 8.0)))
    needed = minimum_sleepers(params.vehicle, params.track.sleeper_spacing)
    return replace_path(params, "track.n_sleepers", needed + draw(st.integers(0, 4)))


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(parameter_sets())
def test_assembly_and_equilibrium_properties(params):
    model = build_model(params)
    for matrix in (model.mass, model.damping, model.stiffness):
        dense = matrix.toarray()
        np.testing.assert_allclose(dense, dense.T, atol=1e-9 * np.abs(dense).max())
    assert np.linalg.eigvalsh(model.mass.toarray()).min() > 0
    eq = model.equilibrium
    np.testing.assert_allclose(
        eq.wheel_loads, static_wheel_loads(params.vehicle, params.gravity), rtol=1e-8
    )
    assert np.all(eq.compression > 0) and np.all(eq.contact_stiffness > 0)


@settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(parameter_sets())
def test_no_excitation_stays_at_equilibrium(params):
    result = simulate(build_model(params), None, speed=10.0, duration=0.01, dt=1e-4)
    assert result.peak["carbody.acc_z"] < 1e-10 and result.peak["wheelset1.z"] < 1e-12
