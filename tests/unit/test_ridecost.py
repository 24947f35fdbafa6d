"""The ride cost of a sampled loop: fast modal integration against a brute-force reference, a
discrete Lyapunov solution, the continuous spectral analysis, and the quasi-static expansion
against a time-domain run."""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.signal

from rrvctl.controllers import PIDGains, PIDSuspension
from rrvctl.exceptions import ParameterError
from rrvctl.excitation import RandomProfile
from rrvctl.ridecost import (
    DesignGeometry,
    RideCost,
    SpectralGrid,
    quasi_static,
    reference_ride_cost,
    third_octaves,
)
from rrvctl.stochastic import spectral_response
from rrvctl.tuning.problem import reduced_plant

PLANT_OUTPUTS = ("carbody.z", "carbody.pitch", "carbody.acc_z", "carbody.acc_pitch")
"""The first rows of the reduced plant's outputs."""
DT = 1e-3
SPEEDS = (10.0, 25.0, 40.0)


@pytest.fixture(scope="module")
def plant(model):
    return reduced_plant(model, dt=DT, f_max=100.0)


def _passive(plant):
    b = np.hstack([plant.b_eta, plant.b_u])
    d = np.hstack([plant.d_eta, plant.d_u])[:4]
    return plant.a, b, plant.c[:4], d


def _pid_loop(plant, gains=(1e6, 1e6, 1e5)):
    """The sampled plant with a PID on ``carbody.z`` / ``pitch`` (command applied at once)."""
    ctrl = PIDSuspension.from_gains(PIDGains(*gains), PIDGains(*(4 * g for g in gains)))
    ac, bc, cc, dc = (np.atleast_2d(m) for m in ctrl.discretize(DT))
    a, b_eta, b_u, c, d_eta = plant.a, plant.b_eta, plant.b_u, plant.c[:4], plant.d_eta[:4]
    d_u = plant.d_u[:4]
    cm, dm = c[:2], d_eta[:2]
    n, nc = a.shape[0], ac.shape[0]
    a_cl = np.block([[a + b_u @ dc @ cm, b_u @ cc], [bc @ cm, ac]])
    b_cl = np.vstack([b_eta + b_u @ dc @ dm, bc @ dm])
    c_cl = np.hstack([c + d_u @ dc @ cm, d_u @ cc])
    d_cl = d_eta + d_u @ dc @ dm
    assert np.max(np.abs(np.linalg.eigvals(a_cl))) < 1.0
    assert a_cl.shape == (n + nc, n + nc)
    return a_cl, b_cl, c_cl, d_cl


@pytest.fixture(scope="module")
def profile():
    return RandomProfile.german("low", seed=0)


@pytest.mark.parametrize("loop", ["passive", "pid"])
def test_fast_within_1e_4_of_brute_force_reference(params, plant, profile, loop):
    """Default grid + eigendecomposition against direct solves on a grid 8x finer."""
    sys = _passive(plant) if loop == "passive" else _pid_loop(plant)
    wheels = params.vehicle.wheel_positions
    grid = SpectralGrid.from_profile(profile, SPEEDS, wheel_positions=wheels, dt=DT)
    fast = RideCost(grid, PLANT_OUTPUTS).evaluate(*sys)
    assert fast.method == "modal"
    ref = reference_ride_cost(
        profile, SPEEDS, *sys, outputs=PLANT_OUTPUTS, wheel_positions=wheels, dt=DT
    )
    np.testing.assert_allclose(fast.mean_square, ref.mean_square, rtol=1e-4, atol=0.0)
    # a real error would show: 2 % off the speed
    moved = RideCost(
        SpectralGrid.from_profile(
            profile, [1.02 * v for v in SPEEDS], wheel_positions=wheels, dt=DT
        ),
        PLANT_OUTPUTS,
    ).evaluate(*sys)
    assert np.max(np.abs(moved.mean_square / ref.mean_square - 1.0)) > 1e-3


def test_discrete_passive_matches_the_continuous_spectral_analysis(model, plant, profile):
    """The ZOH-sampled modal plant at 1 ms against the full continuous model: within 0.2 %."""
    grid = SpectralGrid.from_profile(
        profile, SPEEDS, wheel_positions=model.params.vehicle.wheel_positions, dt=DT
    )
    fast = RideCost(grid, PLANT_OUTPUTS).evaluate(*_passive(plant))
    for s, v in enumerate(SPEEDS):
        cont = spectral_response(model, profile, v, outputs=("carbody.acc_z", "carbody.acc_pitch"))
        for name in ("carbody.acc_z", "carbody.acc_pitch"):
            for kind, weighting in (("rms", None), ("wb", "wb"), ("wk", "wk")):
                assert fast.rms(name, kind)[s] == pytest.approx(cont.rms(name, weighting), rel=2e-3)


def _lyapunov_case(rng):
    """A small stable discrete system with 4 inputs, whole-sample delays, AR(1) input."""
    n = 6
    q, _ = np.linalg.qr(rng.normal(size=(n, n)))
    a = q @ np.diag(rng.uniform(-0.9, 0.95, n)) @ q.T
    b = rng.normal(size=(n, 4))
    c = rng.normal(size=(2, n))
    d = rng.normal(size=(2, 4))
    return a, b, c, d


def test_matches_discrete_lyapunov_with_whole_sample_delays():
    """Frequency integration vs the covariance of the system augmented with a delay line, the
    AR(1) shaping filter of the input and a discrete weighting filter: exact to rounding."""
    rng = np.random.default_rng(3)
    a, b, c, d = _lyapunov_case(rng)
    lags = np.array([0, 3, 7, 10])
    alpha, sigma2, dt = 0.8, 2.0, 0.01
    wb, wa = scipy.signal.butter(2, 0.3)  # the weighting: a discrete low pass
    f = np.linspace(0.0, 0.5 / dt, 4001)
    z = np.exp(2j * np.pi * f * dt)
    g_eta = 2.0 * dt * sigma2 / np.abs(z - alpha) ** 2
    w2 = np.abs(np.polyval(wb, z) / np.polyval(wa, z)) ** 2
    grid = SpectralGrid.from_spectra(
        [f], [g_eta], [lags * dt], speeds=[1.0], dt=dt,
        weightings={"rms": np.ones_like, "w": lambda x: w2}, rule="trapezoid",
    )  # fmt: skip
    resp = RideCost(grid, ("y1", "y2")).evaluate(a, b, c, d)

    # augmented state: eta(k), eta(k-1) ... eta(k-10), x, weighting-filter state
    n, n_d = a.shape[0], lags.max()
    sel = np.zeros((4, n_d + 1))
    sel[np.arange(4), lags] = 1.0  # inputs = eta(k - lag_i)
    a_eta = np.zeros((n_d + 1, n_d + 1))
    a_eta[0, 0] = alpha
    a_eta[1:, :-1] = np.eye(n_d)
    aw, bw, cw, dw = scipy.signal.tf2ss(wb, wa)
    nw = aw.shape[0]
    big_a = np.zeros((n_d + 1 + n + 2 * nw,) * 2)
    i_x = slice(n_d + 1, n_d + 1 + n)
    big_a[: n_d + 1, : n_d + 1] = a_eta
    big_a[i_x, : n_d + 1] = b @ sel
    big_a[i_x, i_x] = a
    y_rows = np.hstack([d @ sel, c, np.zeros((2, 2 * nw))])  # y = C x + D u
    for k in range(2):  # one weighting filter per output
        iw = slice(n_d + 1 + n + k * nw, n_d + 1 + n + (k + 1) * nw)
        big_a[iw] += bw @ y_rows[[k]]
        big_a[iw, iw] += aw
    big_b = np.zeros((big_a.shape[0], 1))
    big_b[0, 0] = 1.0
    p = sla.solve_discrete_lyapunov(big_a, sigma2 * big_b @ big_b.T)
    plain = np.diag(y_rows @ p @ y_rows.T)
    weighted = []
    for k in range(2):
        row = dw[0, 0] * y_rows[k].copy()
        iw = slice(n_d + 1 + n + k * nw, n_d + 1 + n + (k + 1) * nw)
        row[iw] += cw[0]
        weighted.append(row @ p @ row)
    np.testing.assert_allclose(resp.mean_square[0, 0], plain, rtol=1e-9)
    np.testing.assert_allclose(resp.mean_square[0, 1], weighted, rtol=1e-9)
    # a one-sample error in one delay is visible
    off = SpectralGrid.from_spectra(
        [f], [g_eta], [(lags + np.array([0, 0, 0, 1])) * dt], speeds=[1.0], dt=dt,
        weightings={"rms": np.ones_like}, rule="trapezoid",
    )  # fmt: skip
    moved = RideCost(off, ("y1", "y2")).evaluate(a, b, c, d)
    assert np.max(np.abs(moved.mean_square[0, 0] / plain - 1.0)) > 1e-3


def test_defective_a_falls_back_to_direct_solves():
    """A Jordan block defeats the eigendecomposition; the direct path gives the same numbers
    as the reference."""
    a = np.array([[0.5, 1.0, 0.0], [0.0, 0.5, 1.0], [0.0, 0.0, 0.5]])
    b = np.ones((3, 4))
    c = np.array([[1.0, 0.0, 0.0]])
    d = np.zeros((1, 4))
    f = np.linspace(0.0, 50.0, 2001)
    grid = SpectralGrid.from_spectra(
        [f], [np.ones_like(f)], [np.zeros(4)], speeds=[1.0], dt=0.01,
        weightings={"rms": np.ones_like}, rule="trapezoid",
    )  # fmt: skip
    resp = RideCost(grid, ("y",)).evaluate(a, b, c, d)
    assert resp.method == "direct"
    # first row of (z I - A)^-1 times the four unit inputs
    w = np.exp(2j * np.pi * f * 0.01) - 0.5
    h = 4.0 * (1.0 / w + 1.0 / w**2 + 1.0 / w**3)
    weights = np.full(f.size, f[1] - f[0])
    weights[[0, -1]] *= 0.5
    assert resp.mean_square[0, 0, 0] == pytest.approx(np.sum(weights * np.abs(h) ** 2), rel=1e-10)


def test_nearly_defective_a_falls_back_to_direct_solves():
    """Eigenvalues 1e-6 apart in a chain: the modal form is off by ~1e-5 (far above 1e-7), so
    the direct solves are used and the mean square is theirs to rounding."""
    delta, dt = 1e-6, 0.01
    a = np.array([[0.5, 1.0, 0.0], [0.0, 0.5 + delta, 1.0], [0.0, 0.0, 0.5 + 2 * delta]])
    b = np.ones((3, 4))
    c = np.array([[1.0, 0.0, 0.0]])
    d = np.zeros((1, 4))
    f = np.linspace(0.0, 50.0, 2001)
    grid = SpectralGrid.from_spectra(
        [f], [np.ones_like(f)], [np.zeros(4)], speeds=[1.0], dt=dt,
        weightings={"rms": np.ones_like}, rule="trapezoid",
    )  # fmt: skip
    resp = RideCost(grid, ("y",)).evaluate(a, b, c, d)
    assert resp.method == "direct"
    z = np.exp(2j * np.pi * f * dt)
    h = np.array([(c @ np.linalg.solve(zk * np.eye(3) - a, b.sum(axis=1)))[0] for zk in z])
    weights = np.full(f.size, f[1] - f[0])
    weights[[0, -1]] *= 0.5
    assert resp.mean_square[0, 0, 0] == pytest.approx(np.sum(weights * np.abs(h) ** 2), rel=1e-9)


def test_trailing_wheel_sees_the_leading_profile_delayed(params, profile):
    """``y = eta_4``, the irregularity under the last wheel, is the leading wheel's profile
    ``tau = (x_1 - x_4) / V`` later: its response to the leading profile is
    ``exp(-j 2 pi f tau)``, a lag (a phase falling with frequency)."""
    x = np.asarray(params.vehicle.wheel_positions)
    v = 20.0
    grid = SpectralGrid.from_profile(profile, [v], wheel_positions=x, dt=DT, kinds=("rms",))
    d = np.array([[0.0, 0.0, 0.0, 1.0]])
    h = RideCost(grid, ("trail",)).frequency_response([[0.0]], np.zeros((1, 4)), [[0.0]], d)
    tau = (x[0] - x[-1]) / v
    np.testing.assert_allclose(h[:, 0], np.exp(-2j * np.pi * grid.freq_hz * tau), atol=1e-12)


def test_grid_resolves_the_ripple_of_the_whole_wheelbase(params, profile):
    """The response to the four wheels ripples in f with period V / L, L the leading to
    trailing wheel distance (not a bogie's wheelbase): with 32 points per ripple the grid step
    never exceeds V / (32 L)."""
    x = np.asarray(params.vehicle.wheel_positions)
    wheelbase = x[0] - x[-1]
    for v in (10.0, 40.0):
        grid = SpectralGrid.from_profile(
            profile, [v], wheel_positions=x, dt=DT, kinds=("rms",), points_per_ripple=32
        )
        assert np.max(np.diff(grid.freq_hz)) <= v / (32 * wheelbase) * (1 + 1e-9)


@pytest.mark.parametrize(
    ("low", "high", "match"), [(0.0, 75.0, "Nyquist"), (-1.0, 40.0, "strictly increasing, >= 0")]
)
def test_grid_frequencies_outside_zero_to_nyquist_are_refused(low, high, match):
    """At dt = 0.01 s the sampled response is defined on 0 ... 50 Hz."""
    f = np.linspace(low, high, 101)
    with pytest.raises(ParameterError, match=match):
        SpectralGrid.from_spectra(
            [f], [np.ones_like(f)], [np.zeros(4)], speeds=[1.0], dt=0.01,
            weightings={"rms": np.ones_like},
        )  # fmt: skip


def test_quasi_static_of_an_unstable_loop_is_refused():
    with pytest.raises(ParameterError, match="spectral radius"):
        quasi_static(
            [[1.5]], [[1.0, 0.0, 0.0, 0.0]], [[1.0]], [[0.0] * 4], outputs=("y",), dt=0.01,
            speeds=[20.0], wheel_positions=[9.9, 7.4, -7.4, -9.9],
        )  # fmt: skip


def test_a_band_below_the_top_of_the_grid_holds_only_its_own_points():
    """On a grid up to 50 Hz the band [0, 10) Hz holds the points below 10 Hz, no more."""
    f = np.linspace(0.0, 50.0, 501)
    grid = SpectralGrid.from_spectra(
        [f], [np.ones_like(f)], [np.zeros(4)], speeds=[1.0], dt=0.01,
        weightings={"rms": np.ones_like}, rule="trapezoid",
    )  # fmt: skip
    system = ([[0.9]], [[1.0, 0.0, 0.0, 0.0]], [[1.0]], [[0.0] * 4])
    band = RideCost(grid, ("y",)).band_mean_square(*system, [0.0, 10.0 - 1e-9])
    z = np.exp(2j * np.pi * f * 0.01)
    below = f < 10.0
    weights = np.full(f.size, f[1] - f[0])
    weights[[0, -1]] *= 0.5
    expect = np.sum((weights / np.abs(z - 0.9) ** 2)[below])
    assert band[0, 0, 0] == pytest.approx(expect, rel=1e-12)


def test_system_of_another_sample_time_is_refused():
    import control as ct

    f = np.linspace(0.0, 40.0, 101)
    grid = SpectralGrid.from_spectra(
        [f], [np.ones_like(f)], [np.zeros(4)], speeds=[1.0], dt=0.01,
        weightings={"rms": np.ones_like},
    )  # fmt: skip
    cost = RideCost(grid, ("y",))
    sys = ct.ss([[0.5]], [[1.0, 0.0, 0.0, 0.0]], [[1.0]], [[0.0] * 4], 0.02)
    with pytest.raises(ParameterError, match="differs"):
        cost.evaluate_system(sys)
    same = ct.ss([[0.5]], [[1.0, 0.0, 0.0, 0.0]], [[1.0]], [[0.0] * 4], 0.01)
    assert cost.evaluate_system(same).mean_square[0, 0, 0] > 0.0


def test_a_pole_on_the_unit_circle_is_refused():
    """``x+ = -x`` (spectral radius exactly 1) has no stationary response, though its
    frequency response is finite below the Nyquist frequency."""
    f = np.linspace(0.0, 40.0, 101)
    grid = SpectralGrid.from_spectra(
        [f], [np.ones_like(f)], [np.zeros(4)], speeds=[1.0], dt=0.01,
        weightings={"rms": np.ones_like},
    )  # fmt: skip
    with pytest.raises(ParameterError, match="spectral radius"):
        RideCost(grid, ("y",)).evaluate([[-1.0]], [[1.0, 0.0, 0.0, 0.0]], [[1.0]], [[0.0] * 4])


def test_unstable_loop_is_refused(plant, params, profile):
    a, b, c, d = _passive(plant)
    grid = SpectralGrid.from_profile(
        profile, SPEEDS, wheel_positions=params.vehicle.wheel_positions, dt=DT
    )
    with pytest.raises(ParameterError, match="spectral radius"):
        RideCost(grid, PLANT_OUTPUTS).evaluate(
            1.001 * a / np.max(np.abs(np.linalg.eigvals(a))), b, c, d
        )


def test_quasi_static_matches_a_time_domain_run(plant, params):
    """Stroke-like outputs of the PID loop on a vertical curve and a gradient, steady state of
    a dlsim run against F(0) u + F' u' + F'' u'' / 2."""
    a, b, c, d = _pid_loop(plant)
    x = np.asarray(params.vehicle.wheel_positions)
    v, radius, grad = 20.0, 500.0, 0.02
    qs = quasi_static(
        a, b, c, d, outputs=PLANT_OUTPUTS, dt=DT, speeds=[v], wheel_positions=x,
        geometry=DesignGeometry(vertical_curve_radius=radius, gradient=grad),
    )  # fmt: skip
    t = np.arange(30000) * DT  # 26 time constants of the slowest pole (0.88 1/s)
    tau = (x[0] - x) / v
    for shape in ("curve", "ramp"):
        s = t[:, None] - tau[None, :]
        eta = (v**2 * s**2 / (2 * radius)) if shape == "curve" else grad * v * s
        eta = np.where(s > 0, eta, 0.0)
        y = scipy.signal.dlsim((a, b, c, d, DT), eta)[1]
        for k, name in enumerate(PLANT_OUTPUTS):
            i = qs.outputs.index(name)
            if shape == "curve":
                u0, u1, u2 = eta[-1, 0], v**2 * t[-1] / radius, v**2 / radius
            else:
                u0, u1, u2 = eta[-1, 0], grad * v, 0.0
            expect = qs.f0[0, i] * u0 + qs.f1[0, i] * u1 + 0.5 * qs.f2[0, i] * u2
            scale = np.max(np.abs(y[:, k])) + 1e-30
            assert y[-1, k] == pytest.approx(expect, abs=1e-6 * scale + 1e-12)
    # the modal form of a ride evaluation gives the same expansion as the LU solves
    grid = SpectralGrid.from_profile(
        RandomProfile.fra(4, seed=0), [v], wheel_positions=x, dt=DT, kinds=("rms",)
    )
    modal = RideCost(grid, PLANT_OUTPUTS).evaluate(a, b, c, d).modal
    via_modal = quasi_static(
        a, b, c, d, outputs=PLANT_OUTPUTS, dt=DT, speeds=[v], wheel_positions=x,
        geometry=qs.geometry, modal=modal,
    )  # fmt: skip
    # an entry that is zero in exact arithmetic (the static gain of an acceleration) is
    # round-off of either path: compare it against the scale of that output over the three
    # terms, not against the largest entry of its own term (which mixes outputs)
    scale = np.max([np.max(np.abs(getattr(qs, k)), axis=0) for k in ("f0", "f1", "f2")], axis=0)
    for k in ("f0", "f1", "f2"):
        ref, got = getattr(qs, k), getattr(via_modal, k)
        for i, name in enumerate(PLANT_OUTPUTS):
            np.testing.assert_allclose(
                got[:, i], ref[:, i], rtol=1e-4, atol=1e-5 * scale[i], err_msg=f"{k} {name}"
            )
    # the car-body height of a PID on absolute displacement does not follow the track
    assert qs.f0[0, qs.outputs.index("carbody.z")] == pytest.approx(0.0, abs=1e-9)
    passive = quasi_static(
        *_passive(plant), outputs=PLANT_OUTPUTS, dt=DT, speeds=[v], wheel_positions=x
    )
    assert passive.f0[0, passive.outputs.index("carbody.z")] == pytest.approx(1.0, rel=1e-9)
    assert passive.bound("carbody.z")[0] > 0.99


def test_quasi_static_terms_of_pure_delays_closed_form():
    """A one-sample delay of the leading wheel, ``y = eta_1(t - dt)``, and the trailing
    wheel itself, ``y = eta_4(t) = eta_1(t - tau)`` with ``tau = (x_1 - x_4) / V``: a delay
    ``T`` has ``F(s) = exp(-s T)``, so ``F(0) = 1``, ``F'(0) = -T``, ``F''(0) = T^2``, and the
    design geometry gives level ``dh``, gradient ``-T g V`` and curve ``T^2 V^2 / (2 R)``."""
    dt, v, radius, grad, dh = 0.01, 20.0, 2000.0, 0.025, 0.4
    x = [9.9, 7.4, -7.4, -9.9]
    qs = quasi_static(
        [[0.0]], [[1.0, 0.0, 0.0, 0.0]], [[1.0], [0.0]], [[0.0] * 4, [0.0, 0.0, 0.0, 1.0]],
        outputs=("lead", "trail"), dt=dt, speeds=[v], wheel_positions=x,
        geometry=DesignGeometry(vertical_curve_radius=radius, gradient=grad, level_change=dh),
    )  # fmt: skip
    for name, delay in (("lead", dt), ("trail", (x[0] - x[3]) / v)):
        assert qs.level(name)[0] == pytest.approx(dh, rel=1e-9), name
        assert qs.gradient(name)[0] == pytest.approx(-delay * grad * v, rel=1e-9), name
        assert qs.curve(name)[0] == pytest.approx(delay**2 * v**2 / (2 * radius), rel=1e-9), name
        expected = dh + delay * grad * v + delay**2 * v**2 / (2 * radius)
        assert qs.bound(name)[0] == pytest.approx(expected, rel=1e-9), name


def test_band_mean_squares_of_a_one_pole_system_closed_form():
    """``x+ = a x + eta``, ``y = x`` on white input of one-sided PSD g: over a band
    ``[f1, f2)`` the mean square is ``g / (2 pi dt) [F(theta2) - F(theta1)]`` with
    ``F(theta) = 2 / (1 - a^2) arctan((1 + a) / (1 - a) tan(theta / 2))``, ``theta = 2 pi f dt``;
    bands covering the grid sum to the whole mean square."""
    a, g, dt = 0.9, 3.0, 0.01
    f = np.linspace(0.0, 0.5 / dt, 200_001)
    grid = SpectralGrid.from_spectra(
        [f], [np.full_like(f, g)], [np.zeros(4)], speeds=[1.0], dt=dt,
        weightings={"rms": np.ones_like}, rule="trapezoid",
    )  # fmt: skip
    cost = RideCost(grid, ("y",))
    system = (np.array([[a]]), np.array([[1.0, 0.0, 0.0, 0.0]]), np.eye(1), np.zeros((1, 4)))
    h = f[1] - f[0]  # inner edges half-way between points: each point's weight in one band
    edges = np.array([0.0, 1.0 + h / 2, 4.0 + h / 2, 12.5 + h / 2, 50.0 + 1e-9])
    bands = cost.band_mean_square(*system, edges)
    assert bands.shape == (1, 4, 1)

    def big_f(f_hz):
        theta = 2.0 * np.pi * f_hz * dt
        return 2.0 / (1.0 - a**2) * np.arctan((1.0 + a) / (1.0 - a) * np.tan(theta / 2.0))

    upper = np.append(edges[1:-1], 0.5 / dt - 1e-9)  # tan(pi/2): the limit pi / (1 - a^2)
    exact = g / (2.0 * np.pi * dt) * (big_f(upper) - big_f(edges[:-1]))
    np.testing.assert_allclose(bands[0, :, 0], exact, rtol=1e-6)
    whole = cost.evaluate(*system).mean_square[0, 0, 0]
    assert bands.sum() == pytest.approx(whole, rel=1e-12)
    # a band outside the grid holds nothing; unknown kind and bad edges refused
    assert cost.band_mean_square(*system, [60.0, 70.0])[0, 0, 0] == 0.0
    with pytest.raises(ParameterError, match="kind"):
        cost.band_mean_square(*system, edges, kind="wb")
    with pytest.raises(ParameterError, match="edges_hz"):
        cost.band_mean_square(*system, [1.0, 1.0])


def test_third_octaves_are_the_base_ten_bands():
    centres, edges = third_octaves(0.5, 80.0)
    assert centres.size == 23 and edges.size == 24
    assert centres[[0, 3, 13, -1]] == pytest.approx([10**-0.3, 1.0, 10.0, 10**1.9])
    np.testing.assert_allclose(edges[1:] / edges[:-1], 10**0.1, rtol=1e-12)
    np.testing.assert_allclose(np.sqrt(edges[1:] * edges[:-1]), centres, rtol=1e-12)
    assert third_octaves(1.0, 1.0)[0] == pytest.approx([1.0])
    with pytest.raises(ParameterError, match="third-octave"):
        third_octaves(1.1, 1.2)
    with pytest.raises(ParameterError, match="low_hz"):
        third_octaves(2.0, 1.0)


@pytest.mark.parametrize("n", [2, 3, 4, 7, 10])
def test_simpson_weights_are_scipy_simpson(n):
    from scipy.integrate import simpson

    from rrvctl.ridecost import _simpson_weights

    rng = np.random.default_rng(n)
    f = np.cumsum(rng.uniform(0.5, 1.5, n))
    y = rng.normal(size=n)
    assert _simpson_weights(f) @ y == pytest.approx(simpson(y, x=f), rel=1e-12)


def test_bad_inputs(params, profile):
    with pytest.raises(ParameterError, match="speeds"):
        SpectralGrid.from_profile(
            profile, [], wheel_positions=params.vehicle.wheel_positions, dt=DT
        )
    with pytest.raises(ParameterError, match="wheel_positions"):
        SpectralGrid.from_profile(profile, [10.0], wheel_positions=[0.0, 1.0], dt=DT)
    with pytest.raises(ParameterError, match="wheel_positions"):
        SpectralGrid.from_profile(profile, [10.0], wheel_positions=[1.0, 1.0], dt=DT)
    with pytest.raises(ParameterError, match="vertical_curve_radius"):
        DesignGeometry(vertical_curve_radius=-1.0)
