"""Closed-form references for the poles, static gains, step overshoot, PID loop and margins.

Source: the equations of motion of the pitch-plane vehicle written by hand (Lagrange, from the
masses, suspension and lever arms of the preset), in the symmetric and antisymmetric
coordinates in which the symmetric vehicle on rigid rails decouples. Nothing here calls the
package's assembly: the package's 10-DOF (or 20-state closed-loop) results must contain the
hand results exactly.

Decoupling (vehicle symmetric fore-aft, rigid rails, wheelsets on the linearised Hertz spring
``k_H = 1.5 P0^(1/3) / G``, ``P0 = (M_c/4 + M_b/2 + M_w) g``, ``G = 4.57e-8 R^-0.149`` for a
new tread, Zhai 2020 Eq. 2.85):

- **bounce** ``(z_c, z_b, z_w)`` with both bogies and all wheelsets moving together: masses
  ``(M_c, 2 M_b, 4 M_w)``, springs ``2 K_2`` (car body - bogies), ``4 K_1`` (bogies -
  wheelsets), ``4 k_H`` (wheelsets - rails), dampers ``2 C_2``, ``4 C_1``;
- **car-body pitch** ``(theta, y, w)`` with the bogies in anti-phase (``z_b1 = -z_b2 = y``) and
  the wheelsets with their bogie: inertias ``(I_c, 2 M_b, 4 M_w)``, potential energy
  ``K_2 (l_1 theta - y)^2 + 2 K_1 (y - w)^2 + 2 k_H w^2``;
- **bogie pitch** ``(phi, v)`` of each bogie with its wheelsets in anti-phase: ``(I_b, 2 M_w)``,
  ``K_1 (l_2 phi - v)^2 + k_H v^2`` (twice: two identical bogies).

Their 6 + 6 + 4 + 4 = 20 eigenvalues are the 20 of the coupled model on rigid rails (and with
the PID of each channel closed on its chain, the 24 of the closed loop).

Tolerances: relative 1e-9 on poles and static gains (two exact computations of the same
eigenvalues, rounding only); 0.01 percentage points on the step overshoot (the package's step
runs on a modal reduction at 100 Hz with static correction and a 2.5 ms grid: 0.003 points
off); 1e-6 relative on the crossover frequency and 1e-4 deg on the phase margin (the package
interpolates a 3000-point frequency grid: 1e-10 off).
``test_tolerances_reject_a_ten_percent_error`` checks that a 10 % change of any vehicle
parameter or gain moves the hand reference by more than these tolerances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import control as ct
import numpy as np
import pytest
import scipy.linalg as sla
import scipy.optimize as so

from rrvctl.analysis import continuous_loop_margins, step_analysis
from rrvctl.controllers import PID, PIDGains, PIDSuspension, closed_loop
from rrvctl.linear import linearize
from rrvctl.modal import modal_analysis
from rrvctl.model import build_model
from rrvctl.presets import load_preset

PRESETS = ("talebitooti2017_road_rail", "zhai2009_double_deck_coach")
GAINS = {"u1": (1e6, 1e5, 3e4), "u2": (2e6, 2e5, 6e4)}  # kp [N/m], ki [N/(m s)], kd [N s/m]
TAU = 1e-3  # derivative filter [s]
POLE_RTOL = 1e-9
OVERSHOOT_ATOL = 0.01  # [percentage points]
CROSSOVER_RTOL = 1e-6
PM_ATOL = 1e-4  # [deg]


@dataclass(frozen=True)
class Hand:
    """The preset's numbers, by their textbook names (one rail)."""

    m_c: float
    i_c: float
    m_b: float
    i_b: float
    m_w: float
    k1: float
    c1: float
    k2: float
    c2: float
    l1: float
    l2: float
    radius: float
    g: float

    @classmethod
    def of(cls, params) -> Hand:
        v = params.vehicle
        assert params.contact.formula == "new" and params.contact.hertz_constant is None
        return cls(
            m_c=v.carbody.mass,
            i_c=v.carbody.pitch_inertia,
            m_b=v.bogie.mass,
            i_b=v.bogie.pitch_inertia,
            m_w=v.wheelset_mass,
            k1=v.primary.stiffness,
            c1=v.primary.damping,
            k2=v.secondary.stiffness,
            c2=v.secondary.damping,
            l1=v.bogie_semi_spacing,
            l2=v.wheelset_semi_spacing,
            radius=v.wheel_radius,
            g=params.gravity,
        )

    @property
    def k_h(self) -> float:
        """Linearised Hertz spring at the static wheel load [N/m]."""
        p0 = (self.m_c / 4 + self.m_b / 2 + self.m_w) * self.g
        g_hertz = 4.57e-8 * self.radius**-0.149
        return 1.5 * p0 ** (1 / 3) / g_hertz

    def bounce(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """M, C, K of the bounce chain and the generalised force of ``u1`` (both actuators)."""
        m = np.diag([self.m_c, 2 * self.m_b, 4 * self.m_w])
        k = _chain(2 * self.k2, 4 * self.k1, 4 * self.k_h)
        c = _chain(2 * self.c2, 4 * self.c1, 0.0)
        return m, c, k, np.array([2.0, -2.0, 0.0])

    def pitch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """M, C, K of the car-body pitch chain ``(theta, y, w)`` and the force of ``u2``."""
        m = np.diag([self.i_c, 2 * self.m_b, 4 * self.m_w])
        lever = np.diag([self.l1, 1.0, 1.0])  # theta -> l1 theta: the bounce chain's form
        k = lever @ _chain(2 * self.k2, 4 * self.k1, 4 * self.k_h) @ lever
        c = lever @ _chain(2 * self.c2, 4 * self.c1, 0.0) @ lever
        return m, c, k, np.array([2.0 * self.l1, -2.0, 0.0])

    def bogie_pitch(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        m = np.diag([self.i_b, 2 * self.m_w])
        lever = np.diag([self.l2, 1.0])
        k = lever @ _chain(2 * self.k1, 2 * self.k_h) @ lever
        c = lever @ _chain(2 * self.c1, 0.0) @ lever
        return m, c, k


def _chain(*springs: float) -> np.ndarray:
    """Stiffness of a chain: spring 0 between masses 0 and 1, ..., the last to the ground."""
    n = len(springs)
    k = np.zeros((n, n))
    for i, s in enumerate(springs[:-1]):
        k[i : i + 2, i : i + 2] += s * np.array([[1.0, -1.0], [-1.0, 1.0]])
    k[-1, -1] += springs[-1]
    return k


def _first_order(m, c, k):
    n = len(m)
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -np.linalg.solve(m, k)
    a[n:, n:] = -np.linalg.solve(m, c)
    return a


def _hand_passive_poles(h: Hand) -> np.ndarray:
    b = _first_order(*h.bounce()[:3])
    p = _first_order(*h.pitch()[:3])
    bp = _first_order(*h.bogie_pitch())
    return np.concatenate([sla.eigvals(x) for x in (b, p, bp, bp)])


def _pid_loop(m, c, k, f, gains, tau):
    """Chain with ``u = C(s) (-x_0)``, ``C = kp + ki/s + kd s/(tau s + 1)``: states
    (q, q', x_i, x_f) with ``x_i' = e``, ``x_f' = (e - x_f)/tau``,
    ``u = ki x_i - kd/tau x_f + (kp + kd/tau) e``."""
    kp, ki, kd = gains
    n = len(m)
    a = np.zeros((2 * n + 2, 2 * n + 2))
    a[: 2 * n, : 2 * n] = _first_order(m, c, k)
    e_row = np.zeros(2 * n + 2)
    e_row[0] = -1.0  # e = -x_0 (car-body height or pitch)
    u_row = (kp + kd / tau) * e_row
    u_row[2 * n] += ki
    u_row[2 * n + 1] += -kd / tau
    a[n : 2 * n] += np.outer(np.linalg.solve(m, f), u_row)
    a[2 * n] = e_row
    a[2 * n + 1] = e_row / tau
    a[2 * n + 1, 2 * n + 1] -= 1.0 / tau
    return a


def _hand_closed_loop_poles(h: Hand, gains: dict, tau: float) -> np.ndarray:
    b = _pid_loop(*h.bounce(), gains["u1"], tau)
    p = _pid_loop(*h.pitch(), gains["u2"], tau)
    bp = _first_order(*h.bogie_pitch())
    return np.concatenate([sla.eigvals(x) for x in (b, p, bp, bp)])


def _match(found: np.ndarray, reference: np.ndarray) -> float:
    """Largest relative distance from each reference pole to the nearest found pole, and the
    counts must agree."""
    assert len(found) == len(reference)
    return max(np.min(np.abs(found - r)) / abs(r) for r in reference)


def _controller(gains=GAINS, tau=TAU) -> PIDSuspension:
    return PIDSuspension(
        bounce=PID(PIDGains(*gains["u1"]), derivative_time_constant=tau),
        pitch=PID(PIDGains(*gains["u2"]), derivative_time_constant=tau),
    )


def _eig(a):
    return np.linalg.eigvals(a)


@pytest.fixture(scope="module", params=PRESETS)
def case(request):
    params = load_preset(request.param)
    return Hand.of(params), build_model(params, track="rigid")


# --------------------------------------------------------------------------------------------
# passive poles


def test_passive_poles_are_the_hand_chains(case):
    """All 20 poles of the rigid-track vehicle are those of the three hand-built chains; the
    lowest oscillating pair of the bounce chain is the mode labelled ``carbody.bounce`` (and
    of the pitch chain ``carbody.pitch``)."""
    hand, model = case
    modes = modal_analysis(model)
    found = np.array([m.eigenvalue for m in modes])
    found = np.concatenate([found, np.conj(found[found.imag > 0])])
    assert _match(found, _hand_passive_poles(hand)) < POLE_RTOL
    for label, chain in (("carbody.bounce", hand.bounce), ("carbody.pitch", hand.pitch)):
        poles = sla.eigvals(_first_order(*chain()[:3]))
        oscillating = min((p for p in poles if p.imag > 0), key=abs)
        assert modes.find(label).eigenvalue == pytest.approx(oscillating, rel=POLE_RTOL)


# --------------------------------------------------------------------------------------------
# static gains


@pytest.mark.parametrize("track", ["rigid", "elastic"])
def test_static_gains_are_one_over_k2_and_k2_l1(track):
    """A steady force pair between car body and bogie moves only the car body (the bogie sees
    no net force): ``z_c = u1 / K_2`` for ``u1`` on both actuators, ``theta = u2 / (K_2 l_1)``
    for ``u2`` front and ``-u2`` rear, whatever the track (exact on the elastic one too)."""
    params = load_preset("talebitooti2017_road_rail")
    hand = Hand.of(params)
    plant = linearize(build_model(params, track=track), outputs=["carbody.z", "carbody.pitch"])
    dc = ct.dcgain(plant)
    front = list(plant.input_labels).index("actuator_front")
    rear = list(plant.input_labels).index("actuator_rear")
    assert dc[0, front] + dc[0, rear] == pytest.approx(1 / hand.k2, rel=1e-9)
    assert dc[1, front] - dc[1, rear] == pytest.approx(1 / (hand.k2 * hand.l1), rel=1e-9)
    assert abs(dc[1, front] + dc[1, rear]) < 1e-9 / (hand.k2 * hand.l1)


# --------------------------------------------------------------------------------------------
# passive step


def _hand_step(hand: Hand) -> tuple[float, float]:
    """Overshoot [%] and value at 10 s of ``z_c`` for a unit step of the rails under all four
    wheels: the bounce chain forced by ``4 k_H eta`` on the wheelsets (the pitch chain is not
    excited), by the exact step response ``y(t) = C A^-1 (e^(A t) - I) B`` on a 0.1 ms grid;
    the overshoot relative to the value at 10 s, as ``step_analysis`` measures it (the static
    gain is 1: the car body follows the rails)."""
    m, c, k, _ = hand.bounce()
    a = _first_order(m, c, k)
    b = np.zeros(6)
    b[3:] = np.linalg.solve(m, np.array([0.0, 0.0, 4 * hand.k_h]))
    lam, vec = np.linalg.eig(a)
    coef = np.linalg.solve(vec, np.linalg.solve(a, b))  # A^-1 B in modal coordinates
    t = np.linspace(0.0, 10.0, 100001)
    y = np.real((vec[0] * coef) @ (np.exp(np.outer(lam, t)) - 1.0))
    return float((np.max(y) - y[-1]) / y[-1] * 100.0), float(y[-1])


def _hand_overshoot(hand: Hand) -> float:
    return _hand_step(hand)[0]


def test_passive_step_overshoot_is_the_bounce_chain(case):
    hand, model = case
    info = step_analysis(model).info
    overshoot, final = _hand_step(hand)
    assert info["final_value"] == pytest.approx(final, abs=1e-6)
    assert info["overshoot_pct"] == pytest.approx(overshoot, abs=OVERSHOOT_ATOL)


# --------------------------------------------------------------------------------------------
# PID loop


def test_pid_closed_loop_poles_are_the_hand_loops(case):
    """The continuous PID loop (filtered derivative) on each channel: 24 poles = the bounce and
    pitch chains each with their PID's two states, and the bogie-pitch chains untouched."""
    hand, model = case
    plant = linearize(model, outputs=["carbody.z", "carbody.pitch"])
    found = _eig(closed_loop(plant, _controller()).A)
    assert _match(found, _hand_closed_loop_poles(hand, GAINS, TAU)) < POLE_RTOL


# --------------------------------------------------------------------------------------------
# margins


def _hand_loop(hand: Hand, channel: str, gains, tau):
    """``L(j w) = C(j w) P(j w)`` with ``P`` the chain's ``x_0 / u`` and the loop broken at
    ``u`` (the other channel open: the chains are decoupled)."""
    m, c, k, f = hand.bounce() if channel == "u1" else hand.pitch()
    kp, ki, kd = gains

    def loop(w):
        s = 1j * w
        p = np.linalg.solve(-(w**2) * m + s * c + k, f)[0]
        return (kp + ki / s + kd * s / (tau * s + 1)) * p

    return loop


def _hand_margins(hand: Hand, channel: str, gains=GAINS, tau=TAU) -> tuple[float, float]:
    """Gain crossover [Hz] (|L| = 1, by Brent's method on a bracket where |L| falls through 1)
    and phase margin ``180 + arg L`` [deg] there."""
    loop = _hand_loop(hand, channel, gains[channel], tau)
    w = np.geomspace(2 * np.pi * 0.01, 2 * np.pi * 300, 4000)
    mag = np.abs([loop(x) for x in w])
    i = int(np.flatnonzero((mag[:-1] >= 1) & (mag[1:] < 1))[-1])
    wc = so.brentq(lambda x: abs(loop(x)) - 1.0, w[i], w[i + 1], xtol=1e-12)
    pm = 180.0 + math.degrees(np.angle(loop(wc)))
    return wc / (2 * np.pi), (pm + 180.0) % 360.0 - 180.0


def test_loop_margins_are_the_hand_crossover(case):
    hand, model = case
    margins = continuous_loop_margins(model, _controller())
    for channel in ("u1", "u2"):
        f_c, pm = _hand_margins(hand, channel)
        assert margins[channel]["crossover_hz"] == pytest.approx(f_c, rel=CROSSOVER_RTOL)
        assert margins[channel]["phase_margin_deg"] == pytest.approx(pm, abs=PM_ATOL)


# --------------------------------------------------------------------------------------------
# the tolerances discriminate


def _perturbations():
    for name in Hand.__dataclass_fields__:
        if name != "g":
            yield name, None
    for channel in ("u1", "u2"):
        for i, gain in enumerate(("kp", "ki", "kd")):
            yield f"{channel}.{gain}", (channel, i)
    yield "tau", "tau"


@pytest.mark.parametrize(("name", "gain"), list(_perturbations()), ids=lambda x: str(x))
def test_tolerances_reject_a_ten_percent_error(name, gain):
    """A 10 % error in any vehicle parameter or gain moves at least one hand reference by more
    than its tolerance (so the tests above would catch it)."""
    hand = Hand.of(load_preset("talebitooti2017_road_rail"))
    gains, tau = dict(GAINS), TAU
    if gain is None:
        bad = replace(hand, **{name: 1.1 * getattr(hand, name)})
    else:
        bad = hand
        if gain == "tau":
            tau = 1.1 * TAU
        else:
            channel, i = gain
            values = list(gains[channel])
            values[i] *= 1.1
            gains[channel] = tuple(values)
    moved = []
    if gain is None:
        moved.append(_match(_hand_passive_poles(bad), _hand_passive_poles(hand)) > POLE_RTOL)
        moved.append(abs(_hand_overshoot(bad) - _hand_overshoot(hand)) > OVERSHOOT_ATOL)
    cl = _match(_hand_closed_loop_poles(bad, gains, tau), _hand_closed_loop_poles(hand, GAINS, TAU))
    moved.append(cl > POLE_RTOL)
    for channel in ("u1", "u2"):
        (f0, pm0), (f1, pm1) = _hand_margins(hand, channel), _hand_margins(bad, channel, gains, tau)
        moved.append(abs(f1 / f0 - 1) > CROSSOVER_RTOL or abs(pm1 - pm0) > PM_ATOL)
    assert any(moved), name
