"""Assembly of the coupled model: matrices, static equilibrium, contact."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from rrvctl.exceptions import ParameterError
from rrvctl.model import build_model
from rrvctl.model.contact import compression, contact_force, contact_stiffness
from rrvctl.model.track import beam_element, hermite_shape, track_matrices
from rrvctl.model.vehicle import static_wheel_loads
from rrvctl.parameters import replace_path
from rrvctl.presets import load_preset

from ..conftest import VEHICLE_PRESETS


def _symmetric(matrix) -> bool:
    dense = matrix.toarray()
    return np.allclose(dense, dense.T, rtol=0, atol=1e-9 * np.abs(dense).max())


@pytest.mark.parametrize("track", ["elastic", "rigid"])
def test_matrices_symmetric_and_mass_positive_definite(params, track):
    model = build_model(params, track=track)
    for matrix in (model.mass, model.damping, model.stiffness, model.linear_stiffness):
        assert sp.issparse(matrix)
        assert _symmetric(matrix)
    assert np.linalg.eigvalsh(model.mass.toarray()).min() > 0
    # The linearised stiffness is positive definite: every DOF is held by some spring.
    assert np.linalg.eigvalsh(model.linear_stiffness.toarray()).min() > 0


def test_dof_count_and_names(params, model):
    n = params.track.n_sleepers
    nodes = (n + 1) * params.track.elements_per_span + 1
    assert model.n_dof == 10 + (2 * nodes - 2) + 2 * n  # pinned ends drop w at two nodes
    assert model.dof_names[:2] == ("carbody.z", "carbody.pitch")
    assert "rail.w[12]" in model.dof_names and "ballast.z[40]" in model.dof_names
    clamped = build_model(replace_path(params, "track.boundary", "clamped"))
    assert clamped.n_dof == model.n_dof - 2
    assert build_model(params, track="rigid").n_dof == 10


def test_paper_mesh_size():
    """One element per span reproduces the paper's matrix order of rail nodes at sleepers."""
    params = replace_path(load_preset(), "track.elements_per_span", 1)
    model = build_model(params)
    # N + 2 nodes (sleepers and ends); 2 DOF each less the pinned w's; N sleepers; N ballast.
    assert model.n_dof == 10 + 2 * 42 - 2 + 80


@pytest.mark.parametrize("name", VEHICLE_PRESETS)
def test_static_equilibrium_satisfies_the_equations(name):
    model = build_model(load_preset(name))
    eq = model.equilibrium
    residual = model.stiffness @ eq.q + model.contact_map.T @ eq.wheel_loads - model.weight
    assert np.max(np.abs(residual)) < 1e-6 * eq.wheel_loads.max()
    # Sum of wheel loads = the half vehicle's weight; each equals the determinate load.
    assert eq.wheel_loads.sum() == pytest.approx(-model.weight.sum(), rel=1e-10)
    vehicle = model.params.vehicle
    determinate = static_wheel_loads(vehicle, model.params.gravity)
    assert eq.wheel_loads == pytest.approx(determinate, rel=1e-8)
    # Static deflection of the secondary: M_c g / (2 K2) of extra compression over primary.
    k2 = vehicle.secondary.stiffness
    stroke = eq.q[0] - eq.q[2] - vehicle.bogie_semi_spacing * 0  # front secondary, no pitch
    assert -(eq.q[0] - eq.q[2]) == pytest.approx(
        vehicle.carbody.mass * model.params.gravity / (2 * k2), rel=1e-3
    )
    assert stroke < 0


def test_static_contact_compression_matches_hertz(params, model):
    """Hertz contact after Zhai: delta = G P^(2/3); k_H = dP/d(delta) = 1.5 P^(1/3) / G."""
    eq = model.equilibrium
    g = params.hertz_constant
    assert eq.compression == pytest.approx(g * eq.wheel_loads ** (2 / 3), rel=1e-9)
    assert eq.contact_stiffness == pytest.approx(1.5 * eq.wheel_loads ** (1 / 3) / g, rel=1e-9)


def test_hertz_anchor_of_the_reference():
    """R = 0.42 m, P0 = 70 kN: about 88 um of compression and k_H about 1.2e9 N/m."""
    g = 5.2e-8
    assert compression(70e3, g) == pytest.approx(88e-6, rel=0.02)
    assert contact_stiffness(compression(70e3, g), g) == pytest.approx(1.2e9, rel=0.03)


@settings(max_examples=60, deadline=None)
@given(st.floats(-1e-3, 1e-3, allow_nan=False))
def test_contact_force_non_negative_and_monotone(delta):
    g = 5.2e-8
    force = contact_force(delta, g)
    assert force >= 0.0
    if delta <= 0.0:
        assert force == 0.0
    elif delta > 1e-20:  # below that (delta/G)^1.5 underflows to 0
        assert force > 0.0
    assert contact_force(delta + 1e-6, g) >= force
    if delta > 0:
        assert compression(force, g) == pytest.approx(delta, rel=1e-9)


def test_hermite_beam_element_is_exact_for_a_simply_supported_beam():
    """Midspan deflection P L^3 / (48 EI) of a simply supported beam (nodally exact)."""
    ei, length, n_el, load = 6.6e6, 2.4, 4, 1e4
    h = length / n_el
    k_e, _ = beam_element(ei, 60.0, h)
    n = 2 * (n_el + 1)
    k = np.zeros((n, n))
    for e in range(n_el):
        k[2 * e : 2 * e + 4, 2 * e : 2 * e + 4] += k_e
    free = [i for i in range(n) if i not in (0, n - 2)]
    f = np.zeros(n)
    f[n_el] = -load  # node n_el/2, w DOF
    w = np.zeros(n)
    w[free] = np.linalg.solve(k[np.ix_(free, free)], f[free])
    assert w[n_el] == pytest.approx(-load * length**3 / (48 * ei), rel=1e-12)


def test_consistent_mass_carries_the_rail_mass(params):
    """A unit translation of the free rail nodes moves the rail's mass m L, less what the two
    pinned end nodes hold (at most one element each)."""
    matrices = track_matrices(params.track)
    ones = np.zeros(matrices.n_dof)
    w = matrices.node_dofs[:, 0]
    ones[w[w >= 0]] = 1.0
    rail_mass = ones @ (matrices.mass @ ones)
    total = params.track.rail.mass_per_length * params.track.length
    end_element = params.track.rail.mass_per_length * matrices.element_length
    assert total - 2 * end_element < rail_mass < total


def test_rail_interpolation_at_nodes_and_between(params):
    matrices = track_matrices(params.track)
    h = matrices.element_length
    row = matrices.rail_interpolation(5 * h)
    assert row[matrices.node_dofs[5, 0]] == pytest.approx(1.0)
    assert np.count_nonzero(np.abs(row) > 1e-12) == 1
    assert hermite_shape(0.5, h)[[0, 2]] == pytest.approx([0.5, 0.5])
    with pytest.raises(ParameterError, match=r"rail position must lie in"):
        matrices.rail_interpolation(-1.0)


def test_actuator_map_gives_the_papers_forces(params, model):
    """Paper Eqs. (5)-(8): u1 -> 2 u1 on the car body, u2 -> 2 u2 l1 pitch moment; the bogies
    take -u_f and -u_r."""
    l1 = params.vehicle.bogie_semi_spacing
    u1, u2 = 300.0, 70.0
    force = model.actuator_map @ np.array([u1 + u2, u1 - u2])
    assert force[0] == pytest.approx(2 * u1)
    assert force[1] == pytest.approx(2 * u2 * l1)
    assert force[2] == pytest.approx(-(u1 + u2))
    assert force[4] == pytest.approx(-(u1 - u2))
    assert np.all(force[6:] == 0)


def test_unknown_track_kind(params):
    with pytest.raises(ParameterError, match=r"`track` must be one of elastic, rigid"):
        build_model(params, track="soft")


@pytest.mark.parametrize("offset", [0.0, 0.1, 0.15])
def test_static_equilibrium_starts_from_the_exact_solution(offset):
    """The statically determinate wheel loads and their contact compression plus the rail's
    compliance under each wheel make Newton's start exact, wheels over a sleeper or inside an
    element: no iteration is needed (``iterations == 0``) and the loads are the hand ones."""
    params = replace_path(load_preset(), "vehicle_offset", offset)
    equilibrium = build_model(params).equilibrium
    assert equilibrium.iterations == 0
    loads = static_wheel_loads(params.vehicle, params.gravity)
    np.testing.assert_allclose(equilibrium.wheel_loads, loads, rtol=1e-9)
