"""The vehicle moving along the track (``frame="moving"``) against the quasi-static moving load
and the fixed frame.

- Sleeper passing: a vehicle on a perfect track at speed V sees the rail stiffness vary with
  the sleeper period, so its wheel-rail force and the rail deflection under the wheel vary at
  V / d. At low speed (2 m/s, 3.3 Hz, far below every track resonance) the response is
  quasi-static: the rail deflection under wheel 1 follows the static deflection of the track
  under the four static wheel loads standing at the wheels' positions (the static solution
  of a constant moving load on a periodically supported beam: between its above-sleeper and
  midspan values). Tolerance 3 % on the peak-to-peak variation (the wheels' inertia on the
  Hertz springs and the rail's own at 3 Hz are below 1 %).
- Continuous support: with sleepers every 5 cm (the supports scaled to the same stiffness
  per metre) the rail is uniform under the wheels, and moving the vehicle along it gives the
  fixed-frame response to a dip: peaks within 1 % (the moving-load effects on the beam at
  10 m/s, far below its critical speed, are smaller still).
"""

import dataclasses

import numpy as np
import pytest
import scipy.sparse.linalg as spla

from rrvctl.exceptions import ParameterError
from rrvctl.excitation import CosineDip
from rrvctl.model import build_model
from rrvctl.parameters import SpringDamper, replace_path
from rrvctl.presets import load_preset
from rrvctl.simulate import choose_time_step, moving_parameters, simulate


def quasi_static_rail(params, shifts):
    """Rail deflection [m] under wheel 1 of the track under the four static wheel loads,
    with the vehicle shifted by ``shifts`` [m] from where ``params`` puts it: the nodal
    interpolation and the rail's own flexibility under the load inside its element."""
    model = build_model(params)
    loads = model.equilibrium.wheel_loads
    track = model.track
    k = track.stiffness.tocsc()
    lu = spla.splu(k)
    out = []
    for s in shifts:
        x = model.contact_positions + s
        rows = np.array([track.rail_interpolation(float(xi)) for xi in x])
        q = lu.solve(-(rows.T @ loads))
        out.append(rows[0] @ q - track.rail_compliance(float(x[0])) * loads[0])
    return np.array(out)


def quasi_static_wheelset(params, shifts):
    """Static displacement [m] of wheelset 1 with the vehicle standing shifted by ``shifts``
    [m]: the rail under the wheel less the Hertz compression, both exact at any position."""
    return np.array(
        [
            build_model(
                dataclasses.replace(params, vehicle_offset=params.vehicle_offset + s)
            ).equilibrium.q[6]
            for s in shifts
        ]
    )


@pytest.mark.parametrize(
    ("theory", "per_span"), [("euler_bernoulli", 2), ("timoshenko", 2), ("timoshenko", 4)]
)
def test_sleeper_passing_at_low_speed_is_the_quasi_static_moving_load(theory, per_span):
    """The rail under wheel 1 and the wheelset's displacement follow the quasi-static ones.

    The wheel sees the rail's flexibility under it, which varies along each element (1.1 um
    at 34 kN from node to mid-element on the two-element Timoshenko bay), in series with the
    Hertz spring: the compression the kernel solves is the Hertz compression of the force it
    reports, on the rail it reports, ``rail_z - wheelset.z = G (P^(2/3) - P0^(2/3))`` to
    round-off (a 10 % error in the moving contact's compliance leaves 0.1 um)."""
    speed, duration = 2.0, 1.2
    base = replace_path(load_preset(), "track.rail.theory", theory)
    base = replace_path(base, "track.elements_per_span", per_span)
    params = moving_parameters(base, speed=speed, duration=duration, margin=12)
    d = params.track.sleeper_spacing
    result = simulate(build_model(params), None, speed=speed, duration=duration, frame="moving")
    assert result.success and result.provenance["frame"] == "moving"
    late = result.time > 0.5  # after the start transient
    rail = result.signals["contact1.rail_z"][late]
    shifts = np.linspace(0.0, d, 41)
    expected = quasi_static_rail(params, shifts)
    assert np.ptp(expected) > 1e-7  # the sleeper-passing variation exists (0.4 um and more)
    assert np.ptp(rail) == pytest.approx(np.ptp(expected), rel=0.03)
    wheelset = result.signals["wheelset1.z"][late]
    x = (speed * result.time[late]) % d  # the wheels' shift from their start, in the bay
    static = quasi_static_wheelset(params, shifts)
    on_grid = np.interp(x, shifts, static - static[0])
    swing = np.ptp(static)
    np.testing.assert_allclose(
        wheelset - wheelset.mean(), on_grid - on_grid.mean(), atol=0.05 * swing
    )
    g = params.hertz_constant
    force = result.signals["contact1.force"][late]
    compression = g * force ** (2 / 3) - g * result.signals["contact1.force"][0] ** (2 / 3)
    np.testing.assert_allclose(rail - wheelset, compression, atol=1e-3 * 1e-6)


def test_sleeper_passing_force_at_v_over_d_and_none_in_the_fixed_frame():
    speed, duration = 20.0, 1.0
    params = moving_parameters(load_preset(), speed=speed, duration=duration, margin=12)
    model = build_model(params)
    fixed = simulate(model, None, speed=speed, duration=0.2)
    moving = simulate(model, None, speed=speed, duration=duration, frame="moving")
    assert np.ptp(fixed.signals["contact1.force"]) < 1e-6
    late = moving.time > 0.3
    force = moving.signals["contact1.force"][late]
    assert np.ptp(force) > 50.0  # 110 N here, 0.3 % of the 34 kN static load
    spectrum = np.abs(np.fft.rfft(force - force.mean()))
    freq = np.fft.rfftfreq(force.size, moving.time[1] - moving.time[0])
    resolution = freq[1]
    d = params.track.sleeper_spacing
    assert freq[np.argmax(spectrum)] == pytest.approx(speed / d, abs=resolution)


@pytest.mark.parametrize("frame", ["moving", "window"])
def test_moving_frame_converges_at_second_order_in_the_time_step(frame):
    """Newmark's average acceleration is second order in ``dt``, the moving contact points and
    the track window's shifts too.

    Sleeper passing at 20 m/s (33 Hz), run with ``h = 0.2 ms`` and three halvings of it: the
    wheelset's displacement and the car body's acceleration against the finest run differ by
    ``C h^2``, so each halving divides the difference by about 4 (4.2 and 4.7 here, in either
    frame; with the finest run as reference the last ratio is
    ``(1/4 - 1/64) / (1/16 - 1/64) = 5`` at exact second order). A wheel placed where it stood
    at the start of each step lags ``V dt`` behind: a first-order error (ratios 2.4 and 3.0);
    so is a window shift that moves the displacements and velocities but leaves the
    accelerations where they were (2.9 and 2.2: the velocity update takes ``dt/2`` of the
    wrong acceleration at each of the ten shifts). The contact force itself is left out: the
    moving loads ring the rail's element modes (tens of kHz) at 1 N, 3e-5 of the load,
    whatever the step.
    """
    speed, duration, h = 20.0, 0.3, 2e-4
    if frame == "moving":
        params = moving_parameters(load_preset(), speed=speed, duration=duration, margin=12)
    else:  # the preset's 40 sleepers, the window moved back a bay each 0.6 m travelled
        params = load_preset()
    model = build_model(params)
    halvings = (1, 2, 4, 8)
    runs = {
        k: simulate(model, None, speed=speed, duration=duration, frame=frame, dt=h / k)
        for k in halvings
    }
    for name in ("wheelset1.z", "carbody.acc_z"):
        finest = runs[8].signals[name][::8]  # on the coarsest run's time points
        errors = [np.max(np.abs(runs[k].signals[name][::k] - finest)) for k in halvings[:3]]
        ratios = [errors[0] / errors[1], errors[1] / errors[2]]
        assert min(ratios) > 3.5, (name, errors)


NAMES = ("contact1.force", "contact4.force", "carbody.acc_z", "wheelset1.acc_z")


@pytest.mark.slow
def test_moving_vehicle_on_a_continuously_supported_track_is_the_fixed_frame():
    base = load_preset()
    d0, d = base.track.sleeper_spacing, 0.05
    track = dataclasses.replace(
        base.track,
        sleeper_spacing=d,
        n_sleepers=400,
        elements_per_span=1,
        pad=SpringDamper(base.track.pad.stiffness * d / d0, base.track.pad.damping * d / d0),
        sleeper_mass=base.track.sleeper_mass * d / d0,
        ballast=SpringDamper(
            base.track.ballast.stiffness * d / d0, base.track.ballast.damping * d / d0
        ),
        ballast_mass=base.track.ballast_mass * d / d0,
        ballast_shear=None,
        subgrade=SpringDamper(
            base.track.subgrade.stiffness * d / d0, base.track.subgrade.damping * d / d0
        ),
    )
    speed, duration = 10.0, 1.1
    params = moving_parameters(
        replace_path(base, "track", track), speed=speed, duration=duration, margin=60
    )
    model = build_model(params)
    dip = CosineDip(length=1.0, depth=0.002, start=1.0)
    response = {}
    dt = choose_time_step(model, dip, speed)  # the dip's automatic step, for both runs
    for frame in ("fixed", "moving"):
        # the dip's response: less the run on the perfect track (the moving vehicle's start
        # from rest rings the car body a little, the same with and without the dip)
        runs = [
            simulate(model, e, speed=speed, duration=duration, frame=frame, dt=dt)
            for e in (dip, None)
        ]
        response[frame] = {name: runs[0].signals[name] - runs[1].signals[name] for name in NAMES}
    for name in NAMES:
        swing = np.ptp(response["fixed"][name])
        assert np.ptp(response["moving"][name]) == pytest.approx(swing, rel=0.01), name


def test_moving_frame_rules(model, rigid_model):
    with pytest.raises(ParameterError, match=r"`frame` must be one of fixed, moving, window"):
        simulate(model, None, speed=10.0, duration=0.1, frame="rolling")
    with pytest.raises(ParameterError, match=r"needs the elastic track"):
        simulate(rigid_model, None, speed=10.0, duration=0.1, frame="moving")
    with pytest.raises(ParameterError, match=r"newmark integrator on the nonlinear contact"):
        simulate(model, None, speed=10.0, duration=0.1, frame="moving", contact="linear")
    with pytest.raises(ParameterError, match=r"front wheel reaches x = .* beyond the last"):
        simulate(model, None, speed=20.0, duration=3.0, frame="moving")


def test_moving_frame_refuses_a_controller_reading_the_rail(model):
    from types import SimpleNamespace

    controller = SimpleNamespace(measurements=("sensor.acc_front", "contact1.rail_z"))
    with pytest.raises(ParameterError, match=r"'contact1.rail_z' is not available in a moving"):
        simulate(model, None, speed=10.0, duration=0.1, frame="moving", controller=controller)


def test_track_window_is_the_long_track():
    """The 40-sleeper window that follows the vehicle (its states moved one bay back each
    spacing travelled) against the vehicle on a track long enough for the run: the same
    response to a dip 2 m ahead, within 0.2 % of each signal's swing."""
    speed, duration = 20.0, 0.5
    dip = CosineDip(length=1.0, depth=0.002, start=2.0)
    base = load_preset()
    window = simulate(build_model(base), dip, speed=speed, duration=duration, frame="window")
    long = build_model(moving_parameters(base, speed=speed, duration=duration, margin=20))
    moving = simulate(long, dip, speed=speed, duration=duration, frame="moving")
    for name in ("contact1.force", "contact4.force", "carbody.acc_z", "contact1.rail_z"):
        a, b = window.signals[name], moving.signals[name]
        assert np.max(np.abs(a - b)) < 2e-3 * np.ptp(b), name
