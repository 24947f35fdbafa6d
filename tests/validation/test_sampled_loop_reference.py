"""Sampled-loop margins (ZOH, actuator servo, one sample of computation delay) against a
z-domain transfer function made by hand.

Source: the sampled-data loop of a digital controller (Franklin, Powell & Workman, *Digital
Control of Dynamic Systems*, 3rd ed., sections 4.3 and 6.2): the plant driven through a
zero-order hold is exactly ``P(z) = C (z I - Phi)^-1 Gamma`` with ``Phi = e^(A T)``,
``Gamma = int_0^T e^(A s) ds B``; a computation delay of one sample multiplies the loop by
``z^-1``; the PID ``kp + ki/s + kd s/(tau s + 1)`` realised with its states held over the
sample (ZOH equivalent) is

    C(z) = kp + kd/tau + ki T / (z - 1) - (kd/tau) (1 - a) / (z - a),    a = e^(-T/tau).

The plant is the bounce (``u1``) or car-body pitch (``u2``) chain of the symmetric vehicle on
rigid rails (tests/validation/test_analytic_references.py), driven through the preset's
second-order actuator servo ``f'' = w_a^2 (u - f) - 2 zeta_a w_a f'`` on each side; ``Phi``
and ``Gamma`` here come from :func:`scipy.signal.cont2discrete`, independently of the
package's sampled plant. On rigid rails the two channels decouple, so breaking one with the
other closed (the package's definition) is the hand loop. The margins are read where
``|L| = 1`` and ``arg L = -180 deg`` on ``z = e^(j w T)``, located by Brent's method.

Tolerances: 1e-6 relative on the crossover frequencies, 1e-4 deg on the phase margin and 1e-4
dB on the gain margin (both sides solve the same crossings to 1e-9). A 10 % error in the sample
time, the delay, a gain, the derivative filter or the actuator bandwidth moves them by 1e-3 or
more.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.optimize as so
import scipy.signal as sig

from rrvctl.controllers import PID, PIDGains, PIDSuspension
from rrvctl.digital import sampled_margins, sampled_plant
from rrvctl.model import build_model
from rrvctl.presets import load_preset

from .test_analytic_references import Hand, _first_order

GAINS = {"u1": (1e6, 1e5, 3e4), "u2": (2e6, 2e5, 6e4)}
TAU = 5e-3  # derivative filter [s]
PRESET = "talebitooti2017_road_rail"


def _hand_discrete_plant(hand: Hand, actuator, channel: str, dt: float):
    """``(Phi, Gamma, C)`` of chain + actuator servo, command ``u`` -> car-body ``z`` or
    ``theta``, by scipy's ZOH."""
    m, c, k, f = hand.bounce() if channel == "u1" else hand.pitch()
    a_v = _first_order(m, c, k)
    n = a_v.shape[0]
    w = 2 * math.pi * actuator.bandwidth_hz
    zeta = actuator.damping_ratio
    a = np.zeros((n + 2, n + 2))
    a[:n, :n] = a_v
    a[n // 2 : n, n] = np.linalg.solve(m, f)  # the actuator force f on both sides
    a[n, n + 1] = 1.0
    a[n + 1, n] = -(w**2)
    a[n + 1, n + 1] = -2 * zeta * w
    b = np.zeros((n + 2, 1))
    b[n + 1, 0] = w**2
    c_out = np.zeros((1, n + 2))
    c_out[0, 0] = 1.0
    phi, gamma, *_ = sig.cont2discrete((a, b, c_out, np.zeros((1, 1))), dt, method="zoh")
    return phi, gamma, c_out


def _hand_loop(hand: Hand, actuator, channel: str, dt: float, gains, tau: float, delay: int):
    phi, gamma, c_out = _hand_discrete_plant(hand, actuator, channel, dt)
    kp, ki, kd = gains
    a = math.exp(-dt / tau)
    eye = np.eye(phi.shape[0])

    def loop(omega: float) -> complex:
        z = complex(np.exp(1j * omega * dt))
        p = (c_out @ np.linalg.solve(z * eye - phi, gamma))[0, 0]
        ctrl = kp + kd / tau + ki * dt / (z - 1) - (kd / tau) * (1 - a) / (z - a)
        return complex(ctrl * p * z**-delay)

    return loop


def _hand_margins(loop, dt: float) -> dict[str, float]:
    """Phase margin at the last gain crossover, gain margin at the first -180 deg crossing
    above it (the loops here have one of each)."""
    nyquist = math.pi / dt
    w = np.geomspace(2 * math.pi * 1e-2, 0.999 * nyquist, 6000)
    resp = np.array([loop(x) for x in w])
    mag = np.abs(resp)
    i = int(np.flatnonzero((mag[:-1] >= 1) & (mag[1:] < 1))[-1])
    wc = so.brentq(lambda x: abs(loop(x)) - 1.0, w[i], w[i + 1], xtol=1e-12)
    pm = float(np.remainder(np.angle(loop(wc), deg=True), 360.0) - 180.0)
    cross = [
        j
        for j in np.flatnonzero(np.sign(resp.imag[:-1]) != np.sign(resp.imag[1:]))
        if resp[j].real < 0 and w[j] > wc
    ]
    j = cross[0]
    w180 = so.brentq(lambda x: loop(x).imag, w[j], w[j + 1], xtol=1e-12)
    gm_db = -20 * math.log10(abs(loop(w180)))
    return {
        "gain_crossover_hz": wc / (2 * math.pi),
        "phase_margin_deg": pm,
        "phase_crossover_hz": w180 / (2 * math.pi),
        "gain_margin_db": gm_db,
    }


def _controller(gains=GAINS, tau=TAU, dt=1e-3) -> PIDSuspension:
    return PIDSuspension(
        bounce=PID(PIDGains(*gains["u1"]), derivative_time_constant=tau),
        pitch=PID(PIDGains(*gains["u2"]), derivative_time_constant=tau),
        sample_time=dt,
    )


@pytest.fixture(scope="module")
def setup():
    params = load_preset(PRESET)
    actuator = params.actuator
    assert actuator.order == 2 and actuator.computation_delay_samples == 1
    model = build_model(params, track="rigid")
    plant = sampled_plant(model, f_max=None)  # the full 20 states: the chains are exact
    return Hand.of(params), actuator, plant


def test_sampled_margins_are_the_hand_z_domain_loop(setup):
    hand, actuator, plant = setup
    dt = actuator.sample_time
    margins = sampled_margins(plant, _controller(dt=dt))
    for channel in ("u1", "u2"):
        loop = _hand_loop(hand, actuator, channel, dt, GAINS[channel], TAU, 1)
        ref = _hand_margins(loop, dt)
        got = margins[channel]
        assert got["gain_crossover_hz"] == pytest.approx(ref["gain_crossover_hz"], rel=1e-6)
        assert got["phase_margin_deg"] == pytest.approx(ref["phase_margin_deg"], abs=1e-4)
        assert got["phase_crossover_hz"] == pytest.approx(ref["phase_crossover_hz"], rel=1e-6)
        assert got["gain_margin_db"] == pytest.approx(ref["gain_margin_db"], abs=1e-4)
        # the side of -180 deg and the delay margin: the margins' sizes alone are the same for
        # L(z) and its conjugate, these are not (one crossover: the lag that reaches -180 deg)
        assert got["phase_margin_side"] == ("lag" if ref["phase_margin_deg"] >= 0 else "lead")
        w_c = 2 * math.pi * ref["gain_crossover_hz"]
        lag = np.deg2rad(np.remainder(ref["phase_margin_deg"], 360.0))
        assert got["delay_margin_s"] == pytest.approx(lag / w_c, rel=1e-5)


@pytest.mark.parametrize("change", ["dt", "delay", "kp", "ki", "kd", "tau", "bandwidth", "zeta"])
def test_a_ten_percent_error_moves_the_hand_margins(setup, change):
    """What the comparison above would catch: each of these errors moves the hand margins of
    the bounce loop by more than the tolerances."""
    hand, actuator, _ = setup
    dt, gains, tau, delay = actuator.sample_time, list(GAINS["u1"]), TAU, 1
    base = _hand_margins(_hand_loop(hand, actuator, "u1", dt, gains, tau, delay), dt)
    act = actuator
    if change == "dt":
        dt *= 1.1
    elif change == "delay":
        delay = 0
    elif change in ("kp", "ki", "kd"):
        gains[("kp", "ki", "kd").index(change)] *= 1.1
    elif change == "tau":
        tau *= 1.1
    else:
        from dataclasses import replace

        field = "bandwidth_hz" if change == "bandwidth" else "damping_ratio"
        act = replace(actuator, **{field: 1.1 * getattr(actuator, field)})
    bad = _hand_margins(_hand_loop(hand, act, "u1", dt, gains, tau, delay), dt)
    assert (
        abs(bad["gain_crossover_hz"] / base["gain_crossover_hz"] - 1) > 1e-3
        or abs(bad["phase_margin_deg"] - base["phase_margin_deg"]) > 1e-2
        or abs(bad["gain_margin_db"] - base["gain_margin_db"]) > 1e-2
    )
