"""Stochastic ride analysis: spectral (linear model, track PSD) against Monte Carlo runs.

Statistical tolerances. For a stationary Gaussian signal of one-sided PSD G the r.m.s. of a
record of length T scatters with relative standard deviation ``1 / (2 sqrt(B_e T))``,
``B_e = (int G df)^2 / int G^2 df`` (Bendat & Piersol, Random Data, section 8.2.1;
:meth:`SpectralResponse.rms_relative_std`); the mean over n independent seeds has that over
``sqrt(n)``. The tests allow three of those standard deviations (a 0.3 % chance of a false
failure per metric for a Gaussian estimate, less here: the seeds are fixed, so each test is
deterministic, and the sum-of-cosines profile, amplitudes fixed and phases random, scatters
less than a Gaussian one), plus 1 % for the start-up transient of the weightings on the
analysed record. Sperling's Wz is ``(mean square)^(1/6.67)``: 2/6.67 of the relative scatter
of the B-weighted r.m.s.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from rrvctl.controllers import PAPER_GAINS, PIDSuspension, Skyhook, lqr_suspension
from rrvctl.exceptions import ParameterError, SimulationError
from rrvctl.excitation import RandomProfile
from rrvctl.linear import linearize
from rrvctl.stochastic import (
    DEFAULT_SETTLE_TIME,
    METRICS,
    SpeedSweep,
    check_closed_loop_stable,
    default_discard,
    frequency_grid,
    montecarlo,
    spectral_response,
    speed_sweep,
    temporal_psd,
)

GERMAN_LOW = RandomProfile.german("low")
FRA6 = RandomProfile.fra(6)
FRA1 = RandomProfile.fra(1)
MODERATE = {"u1": (2e5, 1e5, 2e4), "u2": (1e6, 5e5, 1e5)}  # stable PID gains (test_controllers)
WEIGHTING = {"rms": None, "weighted_rms": "wk", "weighted_rms_wb": "wb", "sperling_wz": "sperling"}
START_UP = 0.01  # the weightings' start-up transient on the analysed record (module docs)


def _tolerance(resp, metric, duration, n_seeds):
    """Three standard deviations of the seed mean of ``metric`` (relative)."""
    if metric in WEIGHTING:
        name, weighting = "carbody.acc_z", WEIGHTING[metric]
    else:
        name, weighting = metric, None
    sigma = resp.rms_relative_std(name, duration, weighting) / math.sqrt(n_seeds)
    if metric == "sperling_wz":
        sigma *= 2.0 / 6.67
    return 3.0 * sigma + (START_UP if weighting else 0.0)


def _assert_agree(spec, runs, metrics, resp):
    analysed = runs.duration - runs.discard
    for metric in metrics:
        tol = _tolerance(resp, metric, analysed, len(runs.seeds))
        ratio = runs.mean[metric] / spec[metric]
        assert ratio == pytest.approx(1.0, abs=tol), (metric, ratio, tol)


# --------------------------------------------------------------------------------------------
# temporal PSD and frequency grid


@pytest.mark.parametrize("profile", [FRA6, GERMAN_LOW], ids=["fra6", "german_low"])
@pytest.mark.parametrize("speed", [7.5, 40.0])
def test_temporal_psd_units_and_variance(profile, speed):
    """G(f) = S(2 pi f / V) 2 pi / V [m^2/Hz] is 2 pi times the per-rad/s temporal_psd of the
    profile, zero outside the mapped band, and keeps the variance: int G df over
    [V / wavelength_max, V / wavelength_min] = int S dOmega over the band."""
    f_lo, f_hi = speed / profile.wavelength_max, speed / profile.wavelength_min
    freq = np.geomspace(f_lo, f_hi, 50)
    g = temporal_psd(profile, freq, speed)
    np.testing.assert_allclose(g, 2 * np.pi * profile.temporal_psd(2 * np.pi * freq, speed))
    np.testing.assert_allclose(
        g, profile.psd(2 * np.pi * freq / speed) * 2 * np.pi / speed, rtol=1e-14
    )
    assert np.all(temporal_psd(profile, [0.5 * f_lo, 2.0 * f_hi], speed) == 0.0)
    # the band edges themselves, whatever the rounding of 2 pi f / V
    for v in np.linspace(3.1, 150.0, 300):
        edges = [v / profile.wavelength_max, v / profile.wavelength_min]
        assert np.all(temporal_psd(profile, edges, v) > 0.0)
    variance = profile.variance()
    exact, _ = quad(
        lambda f: float(temporal_psd(profile, f, speed)), f_lo, f_hi, limit=200, epsrel=1e-10
    )
    assert exact == pytest.approx(variance, rel=1e-8)
    # the trapezoidal rule on the (unclipped) default grid, as spectral_response integrates
    grid = np.geomspace(f_lo, f_hi, 200 * 3)
    assert np.trapezoid(temporal_psd(profile, grid, speed), grid) == pytest.approx(
        variance, rel=1e-4
    )


def test_frequency_grid_covers_the_band_at_the_speed(model):
    wheelbase = 7.8  # x_1 - x_4 of the default preset [m]
    for speed in (1.0, 5.0, 40.0, 200.0):
        f = frequency_grid(model, FRA6, speed)
        assert f[0] == pytest.approx(max(speed / 304.8, 0.01))
        assert f[-1] == pytest.approx(min(speed / 1.524, 100.0))
        assert np.all(np.diff(f) > 0)
    # a coarse log grid is capped by the wheelbase-filter ripple, period V / L in f
    coarse = frequency_grid(model, FRA6, 20.0, points_per_decade=4, points_per_ripple=8)
    assert np.max(np.diff(coarse)) <= 20.0 / (wheelbase * 8) * (1 + 1e-9)
    with pytest.raises(ParameterError, match="misses `band`"):
        frequency_grid(model, FRA6, 5.0, band=(50.0, 100.0))
    with pytest.raises(ParameterError, match="`points_per_decade` must be an integer >= 4"):
        frequency_grid(model, FRA6, 5.0, points_per_decade=2)


def test_profile_grid_steps_never_exceed_the_log_ratio_or_the_ripple_cap():
    """Each step of the grid is at most min((10^(1/ppd) - 1) f, V / (L ppr)): logarithmic at
    ``points_per_decade`` below f* = step_max / ratio, linear at the ripple cap above, both
    ends on the band. At 20 m/s on FRA class 6 (1.524-304.8 m) with L = 7.8 m, ppd = 4 and
    ppr = 8, the log part runs 0.0656-0.412 Hz and needs ceil(4 * 0.798) + 1 = 5 points."""
    from rrvctl.stochastic import profile_grid

    for speed, ppd, ppr in ((20.0, 4, 8), (20.0, 50, 4), (3.0, 200, 8), (60.0, 7, 5)):
        f = profile_grid(FRA6, speed, wheelbase=7.8, points_per_decade=ppd, points_per_ripple=ppr)
        ratio = 10.0 ** (1.0 / ppd) - 1.0
        step_max = speed / (7.8 * ppr)
        allowed = np.minimum(ratio * f[:-1], step_max)
        assert np.all(np.diff(f) <= allowed * (1.0 + 1e-9)), (speed, ppd, ppr)
        assert f[0] == pytest.approx(max(speed / 304.8, 0.01), rel=1e-12)
        assert f[-1] == pytest.approx(min(speed / 1.524, 100.0), rel=1e-12)
    f = profile_grid(FRA6, 20.0, wheelbase=7.8, points_per_decade=4, points_per_ripple=8)
    f_star = 20.0 / (7.8 * 8) / (10.0**0.25 - 1.0)
    assert f_star == pytest.approx(0.412, abs=5e-4)
    assert np.count_nonzero(f < f_star * (1 - 1e-9)) == 4
    assert f[4] == pytest.approx(f_star, rel=1e-12)


@pytest.mark.parametrize("control", ["passive", "skyhook"])
def test_frequency_grid_converges(model, control):
    """The trapezoidal integrals converge as the square of the spacing: the default grid is
    within 1e-4 of one 4 times denser (observed ~1e-5), and a 4-times coarser one is further
    off than the default."""
    controller = None if control == "passive" else Skyhook(c_bounce=3e4, c_pitch=1e5)
    speed = 20.0

    def metrics(**density):
        f = frequency_grid(model, GERMAN_LOW, speed, **density) if density else None
        resp = spectral_response(
            model, GERMAN_LOW, speed, controller=controller, freq_hz=f, check_stability=False
        )
        return resp.metrics()

    keys = ("rms", "weighted_rms", "sperling_wz", "carbody.acc_pitch", "secondary1.stroke")
    ref = metrics(points_per_decade=800, points_per_ripple=32)
    default = metrics()
    coarse = metrics(points_per_decade=50, points_per_ripple=4)
    err_default = max(abs(default[k] / ref[k] - 1) for k in keys)
    err_coarse = max(abs(coarse[k] / ref[k] - 1) for k in keys)
    assert err_default < 1e-4
    assert err_coarse > 2 * err_default


# --------------------------------------------------------------------------------------------
# spectral response


def test_spectral_response_definitions(rigid_model):
    resp = spectral_response(rigid_model, GERMAN_LOW, 15.0)
    f = resp.freq_hz
    assert resp.outputs == (
        "carbody.acc_z",
        "carbody.acc_pitch",
        "secondary1.stroke",
        "secondary2.stroke",
    )
    for i, name in enumerate(resp.outputs):
        np.testing.assert_allclose(resp[name], np.abs(resp.response[:, i]) ** 2 * resp.input_psd)
    m = resp.metrics()
    g = resp["carbody.acc_z"]
    assert m.rms == pytest.approx(math.sqrt(np.trapezoid(g, f)), rel=1e-12)
    assert m.rms == m.output_rms["carbody.acc_z"]
    assert m.nmv == pytest.approx(6.0 * m.weighted_rms_wb, rel=1e-12)
    assert m.weighted_rms < m.rms  # Wk < 1 below 3 Hz, where the car body moves
    # the block scatter lifts the 95th percentile above the stationary estimate
    assert m.nmv < resp.nmv_percentile() < 1.6 * m.nmv
    assert resp.nmv_percentile(percentile=50.0) == pytest.approx(m.nmv, rel=0.02)
    d = resp.as_dict()
    assert {*METRICS, "output_rms", "nmv_p95", "freq_range_hz", "provenance"} <= set(d)
    assert "freq_hz" not in d and len(resp.as_dict(spectra=True)["psd"]["carbody.acc_z"]) == f.size
    with pytest.raises(ParameterError, match=r"unknown output 'contact1\.force'"):
        resp["contact1.force"]
    with pytest.raises(ParameterError, match="unknown metric 'vdv'"):
        m["vdv"]


def test_spectral_response_is_linear_in_the_roughness(rigid_model):
    """Output PSDs scale with the spectrum's A_v: German high / low = 1.080e-6 / 4.032e-7."""
    low = spectral_response(rigid_model, GERMAN_LOW, 20.0)
    high = spectral_response(rigid_model, RandomProfile.german("high"), 20.0)
    ratio = 1.080e-6 / 4.032e-7
    for name in low.outputs:
        np.testing.assert_allclose(high[name], ratio * low[name], rtol=1e-12)
    assert high.metrics().weighted_rms == pytest.approx(
        math.sqrt(ratio) * low.metrics().weighted_rms, rel=1e-12
    )


def test_outputs_without_the_car_body_acceleration(rigid_model):
    m = spectral_response(rigid_model, FRA6, 10.0, outputs=["contact1.force"]).metrics()
    assert m.rms is None and m.nmv is None and m.output_rms["contact1.force"] > 0


def test_unstable_closed_loop_is_rejected(rigid_model):
    """The paper's Table 2 PID destabilises the estimated vehicle (test_controllers): no
    stationary response, so no spectral analysis, in the sampled loop (default) as in the
    paper's continuous ideal-actuator loop."""
    pid = PIDSuspension.from_gains(**PAPER_GAINS)
    with pytest.raises(ParameterError, match=r"unstable sampled closed loop \(pole at z = "):
        spectral_response(rigid_model, FRA6, 10.0, controller=pid)
    with pytest.raises(ParameterError, match=r"ideal actuator \(pole at 4\.4"):
        spectral_response(rigid_model, FRA6, 10.0, controller=pid, ideal=True)
    assert check_closed_loop_stable(rigid_model, None) == -math.inf
    assert check_closed_loop_stable(rigid_model, PIDSuspension.from_gains(**MODERATE)) < 0
    assert (
        check_closed_loop_stable(rigid_model, PIDSuspension.from_gains(**MODERATE), ideal=True) < 0
    )


def test_corner_gains_behind_a_20ms_lag_are_rejected(model):
    """The ideal-actuator optimum (bounce gains at the paper's bounds) is stable in the ideal
    loop; behind a 20 ms first-order lag (the controller's own) or the preset's servo and delay
    the sampled loop grows (|z| = 1.0013 for the lag), and comfort refuses it."""
    corner = {"u1": (8.2e7, 1e6, 9.2e5), "u2": (0.0, 0.0, 0.0)}
    ideal = PIDSuspension.from_gains(**corner, sample_time=1e-3)
    lagged = PIDSuspension.from_gains(**corner, sample_time=1e-3, actuator_time_constant=0.02)
    # ideal loop: passes (marginal at most, the rail's undamped modes on the imaginary axis)
    assert check_closed_loop_stable(model, ideal, ideal=True) < 1e-6
    unstable = r"\|z\| = 1\.001.*first-order 7\.96 Hz servo, 0 sample"
    with pytest.raises(ParameterError, match=unstable):
        check_closed_loop_stable(model, lagged, label="corner")
    with pytest.raises(ParameterError, match=r"'corner' gives an unstable sampled closed loop"):
        check_closed_loop_stable(model, ideal, label="corner")
    with pytest.raises(ParameterError, match="unstable sampled closed loop"):
        spectral_response(model, FRA6, 10.0, controller=lagged)


def test_spectral_comfort_of_the_sampled_loop(rigid_model, params):
    """A stable design on the real actuator (the complementary-filter skyhook on the measured
    signals) passes the check, and its spectral response is that of the sampled loop: the
    sampled frequency response times the track PSD, different from the ideal loop's."""
    from rrvctl.analysis import closed_loop_frequency_response
    from rrvctl.baselines import complementary_skyhook

    design = complementary_skyhook(3e4, 1e5, l1=params.vehicle.bogie_semi_spacing, dt=1e-3)
    assert check_closed_loop_stable(rigid_model, design) < 0
    resp = spectral_response(rigid_model, FRA6, 10.0, controller=design)
    h = closed_loop_frequency_response(
        rigid_model, design, 2 * np.pi * resp.freq_hz, outputs=["carbody.acc_z"], speed=10.0
    )
    np.testing.assert_allclose(
        resp.psd["carbody.acc_z"], np.abs(h[:, 0]) ** 2 * resp.input_psd, rtol=1e-12
    )
    assert resp.provenance["loop"]["actuator"]["order"] == params.actuator.order
    sky = Skyhook(c_bounce=3e4, c_pitch=1e5)
    sampled = spectral_response(rigid_model, FRA6, 10.0, controller=sky).metrics()
    ideal = spectral_response(rigid_model, FRA6, 10.0, controller=sky, ideal=True).metrics()
    # the servo's lag costs the ideal skyhook part of its comfort gain
    assert sampled.weighted_rms_wb > 1.01 * ideal.weighted_rms_wb


def test_bad_arguments(rigid_model):
    with pytest.raises(ParameterError, match="`profile` must be a RandomProfile"):
        spectral_response(rigid_model, "fra:class=6", 10.0)
    with pytest.raises(ParameterError, match=r"`speed` must be finite and > 0 \[m/s\]"):
        spectral_response(rigid_model, FRA6, -1.0)
    with pytest.raises(ParameterError, match="`freq_hz` must be strictly increasing"):
        spectral_response(rigid_model, FRA6, 10.0, freq_hz=[1.0, 3.0, 2.0])
    with pytest.raises(ParameterError, match="`outputs` must not repeat"):
        spectral_response(rigid_model, FRA6, 10.0, outputs=["carbody.acc_z"] * 2)
    with pytest.raises(ParameterError, match="`seeds` must not repeat"):
        montecarlo(rigid_model, FRA6, 10.0, seeds=[1, 1], duration=10.0)
    with pytest.raises(ParameterError, match="`seeds` must be >= 1"):
        montecarlo(rigid_model, FRA6, 10.0, seeds=0, duration=10.0)
    with pytest.raises(ParameterError, match="`profile_factory` must be a RandomProfile"):
        montecarlo(rigid_model, 6, 10.0, seeds=1, duration=10.0)
    with pytest.raises(ParameterError, match=r"`duration` must be > `discard` \[s\]"):
        montecarlo(rigid_model, FRA6, 10.0, seeds=1, duration=4.0)
    with pytest.raises(ParameterError, match=r"`discard` must be finite and >= 0 \[s\]"):
        montecarlo(rigid_model, FRA6, 10.0, seeds=1, duration=4.0, discard=-1.0)


# --------------------------------------------------------------------------------------------
# Monte Carlo


def test_default_discard(rigid_model):
    """Ramp (5 m) plus wheelbase (7.8 m) at the speed, then the settling time."""
    assert default_discard(rigid_model, FRA6, 10.0) == pytest.approx(
        12.8 / 10.0 + DEFAULT_SETTLE_TIME
    )


@pytest.fixture(scope="module")
def german_linear(rigid_model):
    """4 seeds x 60 s, linear contact, rigid track (the cheap model: ~2 s per run)."""
    return montecarlo(rigid_model, GERMAN_LOW, 15.0, seeds=4, duration=60.0, contact="linear")


def test_linear_montecarlo_agrees_with_spectral(rigid_model, german_linear):
    """German low-disturbance track at 15 m/s. Observed: every metric within 1.1 % of the
    spectral value, against allowed 3 sigma of 6-11 % (3 % for Wz)."""
    resp = spectral_response(rigid_model, GERMAN_LOW, 15.0)
    spec = resp.metrics()
    runs = german_linear
    assert runs.seeds == (0, 1, 2, 3) and runs.contact_loss_total_s == 0.0
    assert _tolerance(resp, "rms", runs.duration - runs.discard, 4) < 0.10  # a real test
    _assert_agree(spec, runs, [*WEIGHTING, *resp.outputs[1:]], resp)
    # the seeds scatter as the Gaussian estimate says, within the scatter of a 4-sample std
    predicted = resp.rms_relative_std("carbody.acc_z", runs.duration - runs.discard)
    assert 0.4 < runs.std.rms / spec.rms / predicted < 2.0
    # N_MV of the records: the 95th percentile of 11 blocks per record, above the stationary
    # estimate 6 a_Wb and near the chi-square percentile (observed +14 % and -5 %)
    assert runs.mean.nmv > spec.nmv
    assert runs.mean.nmv == pytest.approx(resp.nmv_percentile(), rel=0.15)


def test_montecarlo_result(german_linear):
    d = german_linear.as_dict()
    assert {*METRICS, "output_rms", "std", "n_seeds", "seeds", "contact_loss_s"} <= set(d)
    assert d["n_seeds"] == 4 and len(d["per_seed"]) == 4
    assert np.asarray(d["contact_loss_s"]).shape == (4, 4)
    per_seed = [m.rms for m in german_linear.per_seed]
    assert german_linear.mean.rms == pytest.approx(np.mean(per_seed), rel=1e-12)
    assert german_linear.std.rms == pytest.approx(np.std(per_seed, ddof=1), rel=1e-12)
    assert d["discard_s"] == pytest.approx(12.8 / 15.0 + DEFAULT_SETTLE_TIME)


def test_nonlinear_montecarlo_on_a_good_track(rigid_model):
    """FRA class 6 at 10 m/s: no wheel leaves the rail and the Hertz contact barely departs
    from its linearisation (dynamic loads ~1 % of the static), so a nonlinear run equals the
    linear one of the same seed (observed 1e-8), and the nonlinear runs agree with the
    spectral analysis within the statistical tolerance (observed -1 to -3 %, allowed 3 sigma
    of 13-15 %, 5 % for Wz: the car body's narrow band around its 1.1-Hz bounce makes this
    the slower-converging case)."""
    nonlinear = montecarlo(rigid_model, FRA6, 10.0, seeds=4, duration=40.0)
    linear = montecarlo(rigid_model, FRA6, 10.0, seeds=[0], duration=40.0, contact="linear")
    assert nonlinear.contact_loss_total_s == 0.0 and linear.contact_loss_total_s == 0.0
    for metric in (*METRICS, "carbody.acc_pitch", "secondary1.stroke"):
        assert nonlinear.per_seed[0][metric] == pytest.approx(linear.mean[metric], rel=1e-6)
    resp = spectral_response(rigid_model, FRA6, 10.0)
    _assert_agree(resp.metrics(), nonlinear, [*WEIGHTING, *resp.outputs[1:]], resp)


def test_montecarlo_runs_stop_at_the_plausibility_limits_given(rigid_model):
    """The limits reach every run: FRA class 6 at 10 m/s moves each wheel load by a few per
    cent, so a force limit of 1.001 times the static load stops a set (Monte Carlo or speed
    sweep) naming the argument; the limits a set ran with are in its provenance."""
    short = {"seeds": 1, "duration": 5.0}
    with pytest.raises(SimulationError, match=r"more than `max_force_factor` = 1.001 times"):
        montecarlo(rigid_model, FRA6, 10.0, max_force_factor=1.001, **short)
    with pytest.raises(SimulationError, match=r"more than `max_force_factor` = 1.001 times"):
        speed_sweep(
            rigid_model, FRA6, [10.0], {"passive": None}, method="montecarlo",
            max_force_factor=1.001, **short,
        )  # fmt: skip
    with pytest.raises(ParameterError, match=r"`max_lift_time` must be finite and > 0 \[s\]"):
        montecarlo(rigid_model, FRA6, 10.0, max_lift_time=0.0, **short)
    runs = montecarlo(rigid_model, FRA6, 10.0, max_lift_time=0.05, **short)
    assert runs.provenance["plausibility"] == {"max_lift_time_s": 0.05, "max_force_factor": 20.0}
    sweep = speed_sweep(
        rigid_model, FRA6, [10.0], {"passive": None}, method="montecarlo", max_force_factor=30.0,
        **short,
    )  # fmt: skip
    assert sweep.provenance["plausibility"] == {"max_lift_time_s": 0.1, "max_force_factor": 30.0}


def test_nonlinear_montecarlo_on_the_elastic_track(model):
    """The default (elastic-track) model, German low track at 15 m/s, nonlinear contact,
    3 seeds x 20 s. Observed within 2.5 % of the spectral values (allowed 3 sigma: 13-24 %,
    5 % for Wz)."""
    runs = montecarlo(model, GERMAN_LOW, 15.0, seeds=3, duration=20.0)
    resp = spectral_response(model, GERMAN_LOW, 15.0)
    assert runs.contact_loss_total_s == 0.0
    _assert_agree(resp.metrics(), runs, [*WEIGHTING, *resp.outputs[1:]], resp)


def test_contact_loss_on_a_poor_track_at_high_speed(rigid_model):
    """FRA class 1 at 50 m/s. Contact loss starts near 45 m/s (observed 0.15 % of the time on
    wheels 2 and 4 at 45 m/s, 1.3-3.2 % at 50 m/s, 26-33 % at 60 m/s); FRA class 1 is a
    10-15 mph (4.5-6.7 m/s) track, so there is no loss at speeds plausible on it. With loss the
    dynamic wheel load differs from the linear one (the wheel lands back on the stiffening
    Hertz spring: +18-39 % r.m.s. at 50 m/s), while the two suspension stages keep the
    car-body comfort within 0.1 % (0.5 % at 60 m/s): linear comfort figures hold well past
    the onset of contact loss."""
    outputs = ("carbody.acc_z", "contact2.force", "contact4.force")
    kwargs = {"seeds": 2, "duration": 12.0, "outputs": outputs}
    nonlinear = montecarlo(rigid_model, FRA1, 50.0, contact="nonlinear", **kwargs)
    linear = montecarlo(rigid_model, FRA1, 50.0, contact="linear", **kwargs)
    loss = nonlinear.contact_loss_s.sum(axis=0) / (2 * (12.0 - nonlinear.discard))
    assert np.all(loss[[1, 3]] > 0.01)
    # the linear law lets the force turn tensile instead (counted as its contact loss)
    assert np.all(linear.contact_loss_s[:, [1, 3]] > 0.0)
    for name in ("contact2.force", "contact4.force"):
        assert nonlinear.mean[name] > 1.1 * linear.mean[name]
    for metric in ("rms", "weighted_rms", "sperling_wz"):
        assert nonlinear.mean[metric] == pytest.approx(linear.mean[metric], rel=0.005)
    # the linear runs still agree with the spectral dynamic wheel load (~2 % observed)
    spec = spectral_response(rigid_model, FRA1, 50.0, outputs=outputs).metrics()
    assert linear.mean["contact2.force"] == pytest.approx(spec["contact2.force"], rel=0.1)


def test_factory_and_explicit_seeds(rigid_model):
    """A callable factory and a re-seeded RandomProfile give the same runs."""
    kwargs = {"seeds": [3], "duration": 6.0, "contact": "linear", "discard": 2.0}
    a = montecarlo(rigid_model, FRA6, 10.0, **kwargs)
    b = montecarlo(rigid_model, lambda s: RandomProfile.fra(6, seed=s), 10.0, **kwargs)
    assert a.mean.as_dict() == b.mean.as_dict()
    assert a.discard == 2.0
    assert a.mean.nmv is None and a.std.nmv is None  # 4 s analysed: no 5-s block
    assert a.mean.rms > 0


# --------------------------------------------------------------------------------------------
# speed sweep


@pytest.fixture(scope="module")
def controllers(rigid_model):
    return {
        "passive": None,
        "pid": PIDSuspension.from_gains(**MODERATE, sample_time=1e-3),
        "skyhook": Skyhook(c_bounce=3e4, c_pitch=1e5),
        "lqr": lqr_suspension(linearize(rigid_model)),
    }


def test_spectral_speed_sweep(rigid_model, controllers):
    speeds = [10.0, 20.0, 40.0]
    sweep = speed_sweep(rigid_model, GERMAN_LOW, speeds, controllers)
    assert isinstance(sweep, SpeedSweep) and sweep.method == "spectral"
    assert sweep.controllers == ("passive", "pid", "skyhook", "lqr")
    table = sweep.table("weighted_rms")
    assert table.shape == (4, 3) and np.all(np.isfinite(table)) and np.all(table > 0)
    assert sweep.spread() is None
    assert np.all(np.diff(table[0]) > 0)  # passive comfort worsens with speed
    assert np.all(table[1:] < table[0])  # every controller improves on passive
    assert sweep.table("secondary1.stroke").shape == (4, 3)
    single = spectral_response(rigid_model, GERMAN_LOW, 20.0, controller=controllers["skyhook"])
    assert table[2, 1] == pytest.approx(single.metrics().weighted_rms, rel=1e-12)
    d = sweep.as_dict()
    assert d["speeds_m_per_s"] == speeds and set(d["controllers"]) == set(controllers)
    assert set(d["controllers"]["lqr"]) == {*METRICS, "output_rms"}
    assert len(d["controllers"]["pid"]["output_rms"]["secondary2.stroke"]) == 3
    text = sweep.to_text("sperling_wz")
    assert text.splitlines()[0].startswith("sperling_wz") and "skyhook" in text
    with pytest.raises(ParameterError, match="unknown metric 'comfort'"):
        sweep.table("comfort")


def test_speed_sweep_plot_and_montecarlo(rigid_model, controllers):
    subset = {k: controllers[k] for k in ("passive", "skyhook")}
    sweep = speed_sweep(
        rigid_model, FRA6, [10.0, 20.0], subset, method="montecarlo", seeds=1, duration=8.0
    )
    assert sweep.method == "montecarlo" and sweep.spread("rms").shape == (2, 2)
    assert sweep.as_dict()["std"]["passive"]["rms"] == [0.0, 0.0]  # one seed
    spectral = speed_sweep(rigid_model, FRA6, [10.0, 20.0], subset)
    artists = spectral.plot("weighted_rms")
    assert len(artists) == 2 and artists[0].get_label() == "passive"
    ax = artists[0].axes
    assert "Wk" in ax.get_ylabel() and ax.get_xlabel() == "speed [m/s]"
    bars = sweep.plot("secondary1.stroke", ax=ax.figure.add_subplot(2, 1, 2))
    assert len(bars) == 2 and bars[0].lines[0].axes.get_ylabel().endswith("[m]")
    with pytest.raises(ParameterError, match="`method` must be one of spectral, montecarlo"):
        speed_sweep(rigid_model, FRA6, [10.0], subset, method="exact")
    unstable = {"paper": PIDSuspension.from_gains(**PAPER_GAINS)}
    with pytest.raises(ParameterError, match="`controller` 'paper' gives an unstable"):
        speed_sweep(rigid_model, FRA6, [10.0], unstable)


def test_spectral_response_is_the_ride_cost_of_the_same_sampled_loop(rigid_model, params):
    """One computation: the spectral comfort of a controller is the Wb and plain r.m.s. that
    :class:`rrvctl.ridecost.RideCost` (the GA's cost) gives for the same sampled closed loop,
    within the two quadratures' difference (1e-4; observed 1.3e-5)."""
    from rrvctl.baselines import complementary_skyhook
    from rrvctl.digital import closed_loop_matrices, sampled_plant
    from rrvctl.ridecost import RideCost, SpectralGrid

    design = complementary_skyhook(3e4, 1e5, l1=params.vehicle.bogie_semi_spacing, dt=1e-3)
    plant = sampled_plant(rigid_model)
    a, b, c, d = closed_loop_matrices(plant, design, outputs=[plant.output_index("carbody.acc_z")])
    grid = SpectralGrid.from_profile(
        FRA6, [10.0], wheel_positions=params.vehicle.wheel_positions, dt=plant.dt,
        kinds=("rms", "wb"),
    )  # fmt: skip
    ride = RideCost(grid, ["carbody.acc_z"]).evaluate(a, b, c, d)
    spectral = spectral_response(rigid_model, FRA6, 10.0, controller=design).metrics()
    assert spectral.rms == pytest.approx(ride.rms("carbody.acc_z")[0], rel=1e-4)
    assert spectral.weighted_rms_wb == pytest.approx(ride.rms("carbody.acc_z", "wb")[0], rel=1e-4)


def _flat_response(freq_hz: np.ndarray, psd: np.ndarray):
    from rrvctl.stochastic import SpectralResponse

    return SpectralResponse(
        freq_hz=freq_hz, input_psd=np.ones_like(freq_hz), outputs=("carbody.acc_z",),
        response=np.zeros((freq_hz.size, 1), dtype=complex), psd={"carbody.acc_z": psd},
        speed=10.0,
    )  # fmt: skip


def test_statistical_bandwidth_of_white_noise_through_a_one_pole_low_pass():
    """White noise on 0-1000 Hz through ``1 / (1 + s / (2 pi f_c))``, ``f_c`` = 1 Hz: the
    weighted PSD is ``1 / (1 + x^2)``, ``x = f / f_c``, so ``B_e = f_c atan(X)^2 /
    (atan(X) / 2 + X / (2 (1 + X^2)))`` = 3.13759 Hz with ``X = 1000`` (pi f_c for an
    unbounded band); the weighting enters squared, ``|W|^2``."""
    import control as ct

    f = np.linspace(0.0, 1000.0, 400_001)
    response = _flat_response(f, np.ones_like(f))
    big_x = 1000.0
    expected = math.atan(big_x) ** 2 / (0.5 * math.atan(big_x) + 0.5 * big_x / (1 + big_x**2))
    low_pass = ct.tf([1.0], [1.0 / (2 * np.pi), 1.0])
    assert response.statistical_bandwidth("carbody.acc_z", low_pass) == pytest.approx(
        expected, rel=1e-6
    )
    assert response.statistical_bandwidth("carbody.acc_z") == pytest.approx(1000.0, rel=1e-9)


def test_rms_relative_std_of_band_limited_white_noise():
    """A flat PSD on 0-10 Hz has B_e = 10 Hz, so the r.m.s. of a 100-s record scatters by
    1 / (2 sqrt(B_e T)) = 0.5 / sqrt(1000) = 0.0158. Checked against 400 records of 2000
    independent Gaussian samples (white noise sampled at 20 Hz, Nyquist 10 Hz): their
    r.m.s. values scatter by that, within the 5 % sampling error of a 400-record estimate
    (four of them allowed). With the one-pole 1 Hz low pass, B_e = 3.13759 Hz."""
    import control as ct

    f = np.linspace(0.0, 10.0, 1001)
    response = _flat_response(f, np.full(f.size, 0.1))
    expected = 0.5 / math.sqrt(10.0 * 100.0)
    assert response.rms_relative_std("carbody.acc_z", 100.0) == pytest.approx(expected, rel=1e-12)
    rng = np.random.default_rng(7)
    rms = np.sqrt(np.mean(rng.standard_normal((400, 2000)) ** 2, axis=1))
    assert np.std(rms, ddof=1) / np.mean(rms) == pytest.approx(expected, rel=0.2)
    f = np.linspace(0.0, 1000.0, 400_001)
    response = _flat_response(f, np.ones_like(f))
    low_pass = ct.tf([1.0], [1.0 / (2 * np.pi), 1.0])
    assert response.rms_relative_std("carbody.acc_z", 20.0, low_pass) == pytest.approx(
        0.5 / math.sqrt(3.13759 * 20.0), rel=1e-5
    )


def test_nmv_percentile_is_the_chi_square_percentile_of_5s_blocks():
    """N_MV,p95 = 6 a_Wb sqrt(q95(nu) / nu) with ``nu = 2 B_e T`` degrees of freedom (Bendat &
    Piersol 8.2.1), a_Wb and B_e integrated here from ``G |Wb|^2`` by the trapezoidal rule."""
    from scipy.stats import chi2

    from rrvctl.comfort import weighting

    f = np.linspace(0.0, 80.0, 160_001)
    g = 1e-3 / (1.0 + (f / 1.5) ** 4)  # [(m/s^2)^2/Hz], a car-body-like band
    response = _flat_response(f, g)
    gw = g * np.abs(weighting("wb")(2j * np.pi * f)) ** 2
    mean_square = float(np.sum(0.5 * (gw[1:] + gw[:-1]) * np.diff(f)))
    squares = float(np.sum(0.5 * (gw[1:] ** 2 + gw[:-1] ** 2) * np.diff(f)))
    nu = 2.0 * (mean_square**2 / squares) * 5.0
    expected = 6.0 * math.sqrt(mean_square) * math.sqrt(chi2.ppf(0.95, nu) / nu)
    assert response.nmv_percentile() == pytest.approx(expected, rel=1e-9)
    assert response.nmv_percentile(percentile=50.0) < response.nmv_percentile()


def test_contact_loss_is_counted_after_the_discard_only():
    """Loss intervals straddling the start of the analysed record count from there on."""
    from rrvctl.stochastic import _loss_after

    intervals = [[(0.5, 1.5), (2.0, 3.0)], [], [(0.0, 0.2)], [(4.0, 4.5)]]
    np.testing.assert_allclose(_loss_after(intervals, 1.0), [1.5, 0.0, 0.0, 0.5], atol=1e-15)
