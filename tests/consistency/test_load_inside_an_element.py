"""A wheel inside a rail element: the rail's point-load flexibility, exact at any position.

The rail between two nodes carries no foundation, so the deflection under a point load ``F``
inside an element is the element's nodal interpolation (exact: the IIE and Hermite shape
functions are the static homogeneous solutions) plus ``g F``, ``g`` the deflection of the
element clamped at both ends (:func:`rrvctl.model.track.bubble_compliance`). Statics are then
exact at any load position, which three references check to 1e-6:

- the element of length ``h`` split at the load into two exact elements, clamped at both ends
  (the load on a node);
- the whole track under a load inside an element against the mesh with a node at the load
  (the load's bay divided into more elements: exact elements, loads on nodes, so both are the
  exact static solution);
- a simply supported Timoshenko beam of span ``L`` under a load at ``a``: ``w = F a^2 b^2 /
  (3 EI L) + F a b / (kappa G A L)`` (Timoshenko & Gere, *Mechanics of Materials*; the shear
  part by the unit-load method), on a rail pinned at its ends over pads of negligible
  stiffness.

The nodal interpolation alone is too stiff by several per cent there (the tests check the
error they guard against is far above their tolerance). In the moving frame the missing
flexibility varies with the element period, a spurious force at the element-passing
frequency ``V / h``; with it the force's sleeper-passing harmonics ``k V / d`` are the same on
2, 4 and 8 elements a bay (``V / h`` is the ``p``-th of them on ``p`` elements a bay: its
physical part is the same on every mesh).
"""

import dataclasses

import control as ct
import numpy as np
import pytest
import scipy.sparse.linalg as spla

from rrvctl.excitation import CosineDip
from rrvctl.linear import linearize
from rrvctl.model import build_model
from rrvctl.model.track import beam_element, bubble_compliance, shear_parameter, track_matrices
from rrvctl.parameters import SpringDamper, replace_path
from rrvctl.presets import load_track
from rrvctl.simulate import moving_parameters, simulate

THEORIES = ("timoshenko", "euler_bernoulli")


@pytest.fixture(scope="module")
def track():
    return load_track("zhai2004_ballasted_track")


def _rail(track, theory):
    return dataclasses.replace(track.rail, theory=theory)


@pytest.mark.parametrize("theory", THEORIES)
@pytest.mark.parametrize("xi", [0.5, 0.2, 0.77])
def test_bubble_is_the_clamped_element_split_at_the_load(track, theory, xi):
    rail = _rail(track, theory)
    ei, kga, h = rail.bending_stiffness, rail.shear_stiffness, 0.3
    k = np.zeros((6, 6))
    for i, length in enumerate((xi * h, (1 - xi) * h)):
        k[2 * i : 2 * i + 4, 2 * i : 2 * i + 4] += beam_element(
            ei, rail.mass_per_length, length, shear_stiffness=kga
        )[0]
    exact = np.linalg.solve(k[2:4, 2:4], [1.0, 0.0])[0]
    g = bubble_compliance(xi, h, ei, shear_parameter(ei, kga, h))
    assert g == pytest.approx(exact, rel=1e-9)


def _static_track(track, theory, per_span, **changes):
    return dataclasses.replace(
        track,
        rail=_rail(track, theory),
        **{"n_sleepers": 20, **changes},
        elements_per_span=per_span,
    )


def _deflection(matrices, x):
    """Static deflection [m/N] of the rail at ``x`` under a unit load there."""
    row = matrices.rail_interpolation(x)
    nodal = row @ spla.spsolve(matrices.stiffness.tocsc(), row)
    return nodal + matrices.rail_compliance(x), nodal


@pytest.mark.parametrize("theory", THEORIES)
@pytest.mark.parametrize(
    ("per_span", "xi", "fine"), [(1, 0.5, 2), (2, 0.5, 4), (3, 0.5, 6), (4, 0.5, 8)]
)
def test_static_deflection_inside_an_element_is_the_all_nodes_mesh(
    track, theory, per_span, xi, fine
):
    """A load inside an element of a bay of ``per_span`` elements against the ``fine`` mesh
    with a node there (stiffer without the element's own flexibility: Timoshenko by 6.7 % at
    one element a bay, 2.7 % at two, 1.3 % at four; Euler-Bernoulli 1.5 %, 0.2 %, 0.02 %)."""
    coarse, nodes = (track_matrices(_static_track(track, theory, p)) for p in (per_span, fine))
    h = track.sleeper_spacing / per_span
    x = float(coarse.node_x[coarse.sleeper_nodes[9]] + h * (1 + xi if per_span > 1 else xi))
    assert np.min(np.abs(nodes.node_x - x)) < 1e-12  # a node of the fine mesh
    exact, at_node = _deflection(nodes, x)
    assert exact - at_node < 1e-12 * exact  # no compliance at a node
    total, nodal = _deflection(coarse, x)
    assert total == pytest.approx(exact, rel=1e-6)
    error = 1 - nodal / exact  # what the test guards against
    assert error > (0.01 if theory == "timoshenko" else 1e-4)


@pytest.mark.parametrize("theory", THEORIES)
@pytest.mark.parametrize("x", [0.75, 1.0, 1.39])
def test_load_on_a_pinned_rail_is_the_simply_supported_closed_form(track, theory, x):
    """Rail pinned at 0 and 1.8 m, two sleepers on pads of 1e-3 N/m (their reaction is ~1e-12
    of the load), one element a bay of 0.6 m; loads inside the elements."""
    support = _static_track(
        track,
        theory,
        1,
        n_sleepers=2,
        end_distance=0.6,
        boundary="pinned",
        pad=SpringDamper(1e-3, 0.0),
    )
    matrices = track_matrices(support)
    span = float(matrices.node_x[-1])
    a, b = x, span - x
    rail = support.rail
    closed = a * a * b * b / (3 * rail.bending_stiffness * span)
    if theory == "timoshenko":
        closed += a * b / (rail.shear_stiffness * span)
    total, nodal = _deflection(matrices, x)
    assert total == pytest.approx(closed, rel=1e-6)
    assert nodal < closed * (1 - 1e-3)


def _offset_model(params, theory, per_span, offset):
    params = replace_path(params, "track.rail.theory", theory)
    params = replace_path(params, "track.elements_per_span", per_span)
    return build_model(dataclasses.replace(params, vehicle_offset=offset))


@pytest.fixture(scope="module")
def mid_element(params):
    """Timoshenko rail, two elements a bay, the wheels at the middle of their elements; and
    the same with four elements a bay (the wheels on nodes)."""
    h = params.track.sleeper_spacing / 2
    return {p: _offset_model(params, "timoshenko", p, h / 2) for p in (2, 4)}


def test_coupled_statics_and_linear_model_inside_elements_are_the_all_nodes_mesh(mid_element):
    coarse, nodes = mid_element[2], mid_element[4]
    assert np.all(coarse.contact_compliance > 0) and np.all(nodes.contact_compliance == 0)
    np.testing.assert_allclose(coarse.equilibrium.wheel_loads, nodes.equilibrium.wheel_loads)
    # the wheelsets' static displacement: the rail under the wheel less the Hertz compression
    z_coarse, z_nodes = coarse.equilibrium.q[6:10], nodes.equilibrium.q[6:10]
    np.testing.assert_allclose(z_coarse, z_nodes, rtol=1e-6)
    # the linear model's static compliance at the wheelsets (Hertz springs, rail and track
    # in series, the suspension in parallel); the static response to irregularities does not
    # see the contact stiffness (the vehicle is statically determinate on its four wheels)
    compliance = []
    for m in (coarse, nodes):
        unit = np.zeros((m.n_dof, 4))
        unit[6:10] = np.eye(4)
        compliance.append(spla.spsolve(m.linear_stiffness.tocsc(), unit)[6:10])
    np.testing.assert_allclose(compliance[0], compliance[1], rtol=1e-6, atol=1e-12)
    # without the element's own flexibility the rail is stiffer under the wheel: by 3 % here
    rail = lambda m: (m.contact_map @ m.equilibrium.q)[0] + m.equilibrium.q[6]  # noqa: E731
    assert rail(coarse) > rail(nodes) * (1 - 0.02)


DIP = CosineDip(length=1.0, depth=0.001)


def test_fixed_frame_kernels_carry_the_element_flexibility(mid_element):
    """Wheels inside elements: Newmark on the linearised contact is the StateSpace (whose
    statics the mesh test checks), and Zhai's explicit method and the nonlinear Newmark agree
    with it on a small dip (as on the preset's mesh, where the wheels are on nodes)."""
    model = mid_element[2]
    dt, duration = 2e-5, 0.3
    sys = linearize(model, outputs=["contact1.force", "carbody.acc_z"])
    timepts = np.arange(round(duration / dt) + 1) * dt
    eta = DIP.wheel_inputs(timepts, 7.5, model.params.vehicle.wheel_positions)
    ref = ct.forced_response(sys, timepts, np.vstack([eta, np.zeros((2, timepts.size))]))
    force = ref.outputs[0]
    p0 = model.equilibrium.wheel_loads[0]
    common = {"speed": 7.5, "duration": duration, "dt": dt, "output_dt": dt}
    runs = {
        "newmark linear": simulate(model, DIP, contact="linear", **common),
        "newmark": simulate(model, DIP, **common),
        "zhai": simulate(model, DIP, integrator="zhai", **{**common, "dt": 2e-6}),
    }
    g = model.hertz_constant
    for name, run in runs.items():
        tol = 1e-3 if name == "newmark linear" else 2e-2  # the Hertz law's own nonlinearity
        dynamic = run["contact1.force"] - p0
        np.testing.assert_allclose(dynamic, force, atol=tol * np.abs(force).max(), err_msg=name)
        if name != "newmark linear":  # the rail under the wheel, with its own deflection there
            compression = g * run["contact1.force"] ** (2 / 3) - g * p0 ** (2 / 3)
            gap = run["contact1.rail_z"] + run["contact1.irregularity"] - run["wheelset1.z"]
            np.testing.assert_allclose(gap, compression, atol=1e-9, err_msg=name)


def _harmonics(params, speed, duration, per_span):
    """Complex amplitudes [N] of the sleeper-passing harmonics ``k V / d``, k = 1..8, of the
    contact force of wheel 1 in a moving run on a smooth Timoshenko track, least squares on
    the whole sleeper periods after the start."""
    base = replace_path(params, "track.rail.theory", "timoshenko")
    base = replace_path(base, "track.elements_per_span", per_span)
    moving = moving_parameters(base, speed=speed, duration=duration, margin=12)
    run = simulate(build_model(moving), None, speed=speed, duration=duration, frame="moving")
    assert run.success
    d = moving.track.sleeper_spacing
    t = run.time[run.time > 0.3]
    force = run["contact1.force"][run.time > 0.3]
    periods = int((t[-1] - t[0]) * speed / d)
    keep = t <= t[0] + periods * d / speed + 1e-12
    t, force = t[keep], force[keep]
    omega = 2 * np.pi * speed / d * np.arange(1, 9)
    basis = np.column_stack([np.cos(np.outer(t, omega)), np.sin(np.outer(t, omega))])
    basis = np.column_stack([basis, np.ones_like(t), t - t.mean()])
    coef = np.linalg.lstsq(basis, force, rcond=None)[0]
    return coef[:8] - 1j * coef[8:16]


def test_no_element_passing_line_in_the_moving_frame(params):
    """Smooth track, 20 m/s (V/d = 33 Hz, a 190 N line): the sleeper-passing harmonics on 2, 4
    and 8 elements a bay agree within 5 % of the V/d line at the element-passing one (k = p);
    found 0.1-3.8 %. Without the element's flexibility the line at V/h is 300, 260 and 320 N
    (1.6, 1.4 and 1.7 times the V/d line), 250-370 N from the other meshes' value of the same
    harmonic (1.3-1.9 times the V/d line)."""
    lines = {p: _harmonics(params, 20.0, 0.9, p) for p in (2, 4, 8)}
    sleeper = abs(lines[8][0])
    assert sleeper > 100.0  # the physical V/d line: 190 N
    for p, line in lines.items():
        for q, other in lines.items():
            if q != p:
                spurious = abs(line[p - 1] - other[p - 1])
                assert spurious < 0.05 * sleeper, (p, q, abs(line[p - 1]), abs(other[p - 1]))
