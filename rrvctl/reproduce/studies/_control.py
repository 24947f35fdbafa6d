"""Helpers of the control studies (the paper's Section 6 and the analyses it lacks).

``fig10_11_ga`` runs the paper's GA (Table 1) and keeps the tuned gains in its ``data``; every
other control study rebuilds the same :class:`~rrvctl.controllers.PIDSuspension` from them
(:func:`tuned_controller`) and evaluates it on the linearised contact and on the nonlinear
Hertz contact (the same Newmark integrator), side by side with the paper's numbers where the
paper gives any.

The paper's vehicle data are unknown: the preset is an estimate, the surface irregularity of its
Fig. 4 is estimated too (a 1 m, 5 mm cosine dip), so the numbers are to be compared in trend
and size, not digit by digit. Nothing here is tuned to match the paper.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from ...controllers import PID, PIDGains, PIDSuspension, Skyhook, lqr_suspension
from ...linear import linearize
from ...metrics import iae, max_overshoot
from ...model import build_model
from ...simulate import SimulationResult
from .._study import Context, StudyResult

__all__ = [
    "ACC",
    "ACC_UNITS",
    "ACC_WORDS",
    "GA_KEY",
    "LAWS",
    "PAPER_SETTLING_S",
    "PAPER_TABLE3",
    "SKYHOOK_GAINS",
    "ZOH_CAPTION",
    "baselines",
    "channel_cost",
    "curve_gap",
    "eigen",
    "finite",
    "fmt",
    "law_styles",
    "lost_time",
    "peak_force",
    "peak_stroke",
    "pole_data",
    "run_conditions",
    "settling_note",
    "tuned_controller",
    "unstable_pole",
    "wheelbase",
]

GA_KEY = "fig10_11_ga"
LAWS = ("linear", "nonlinear")
ACC = ("carbody.acc_z", "carbody.acc_pitch")
ACC_UNITS = {"carbody.acc_z": "m/s^2", "carbody.acc_pitch": "rad/s^2"}
ACC_WORDS = {"carbody.acc_z": "vertical", "carbody.acc_pitch": "pitch"}
CHANNEL_SIGNALS = {"u1": "carbody.z", "u2": "carbody.pitch"}
COST_UNITS = {"u1": "m + m s", "u2": "rad + rad s"}

PAPER_TABLE3 = {0.8: (65.0, 78.0), 1.0: (58.0, 73.0), 1.2: (53.0, 71.0)}
"""Table 3: peak reduction [%] (vertical, pitch) at 0.8V, V, 1.2V, with the column headers
corrected (58 % vertical and 73 % pitch at V, as the text says)."""

PAPER_SETTLING_S = {
    "passive": {"carbody.acc_z": 1.3, "carbody.acc_pitch": 2.9},
    "active": {"carbody.acc_z": 0.053, "carbody.acc_pitch": 0.051},
}
"""Section 6.2: settling into +-0.02 m/s^2 and +-0.002 rad/s^2 at V [s]."""

SKYHOOK_GAINS = (3e4, 1e5)
"""Skyhook gains (bounce [N s/m], pitch [N s/rad]) of the baseline: the ``--skyhook`` default of
the CLI and example 02, about 0.4 of critical damping added to bounce and pitch of the car body
of the default preset on its secondary springs."""


# --------------------------------------------------------------------------------------------
# helpers


def tuned_controller(ga: StudyResult) -> PIDSuspension:
    """The PID suspension of a ``fig10_11_ga`` result, as :func:`rrvctl.tuning.tune.tune` built it.

    Parameters
    ----------
    ga : StudyResult
        With ``data["gains"] = {"u1": {"kp", "ki", "kd"}, "u2": {...}}`` and
        ``data["controller"]`` (derivative filter, sample time, actuator lag and limit).
    """
    gains, c = ga.data["gains"], ga.data["controller"]
    tau = c["derivative_time_constant_s"]
    return PIDSuspension(
        bounce=PID(PIDGains(**gains["u1"]), derivative_time_constant=tau),
        pitch=PID(PIDGains(**gains["u2"]), derivative_time_constant=tau),
        measured=c["measured"],
        sample_time=c["sample_time_s"],
        actuator_time_constant=c["actuator_time_constant_s"],
        force_limit=c["force_limit_n"],
    )


def run_conditions(ga: StudyResult) -> tuple[float, float]:
    """Speed V [m/s] and duration [s] of the tuning runs."""
    s = ga.data["settings"]
    return float(s["speed"]), float(s["duration"])


def finite(value: float | None) -> float | None:
    """``value`` as a float, None when missing or not finite (JSON has no inf)."""
    if value is None:
        return None
    value = float(value)
    return value if math.isfinite(value) else None


def fmt(value: float | None, digits: int = 4) -> str:
    return "-" if value is None or not math.isfinite(value) else f"{value:.{digits}g}"


def peak_force(result: SimulationResult) -> float:
    """Largest actuator force of the run, front or rear [N]."""
    return max(result.peak["actuator.front"], result.peak["actuator.rear"])


def peak_stroke(result: SimulationResult) -> float:
    """Largest secondary-suspension stroke of the run, front or rear [m]."""
    return max(result.peak["secondary1.stroke"], result.peak["secondary2.stroke"])


def channel_cost(result: SimulationResult, channel: str, integral: str) -> float:
    """The paper's Eq. (11) on a full-model run: ``max |e| + int |e| dt`` with ``e = -y``."""
    y = result[CHANNEL_SIGNALS[channel]]
    if integral == "absolute":
        return max_overshoot(y) + iae(result.time, y)
    return max_overshoot(y) - float(np.trapezoid(y, result.time))


def eigen(a: NDArray[np.float64]) -> NDArray[np.complex128]:
    """Eigenvalues of a dense state matrix, single-threaded BLAS (reproducible)."""
    with threadpool_limits(1):
        return np.linalg.eigvals(a)


def pole_data(p: complex) -> dict[str, float]:
    magnitude = abs(p)
    return {
        "real": float(p.real),
        "imag": float(p.imag),
        "freq_hz": float(magnitude / (2 * np.pi)),
        "damping_ratio": float(-p.real / magnitude) if magnitude > 0 else 1.0,
    }


def unstable_pole(poles: NDArray[np.complex128]) -> complex:
    """The pole of largest real part (upper half plane)."""
    upper = poles[poles.imag >= 0.0]
    return complex(upper[int(np.argmax(upper.real))])


def wheelbase(context: Context) -> float:
    """Distance from the leading to the trailing wheel [m]."""
    x = context.params.vehicle.wheel_positions
    return float(x[0] - x[-1])


def settling_note(arrival: float, passage: float) -> str:
    """How a settling time (last exit from the paper's band) is counted, in words."""
    return (
        "last exit from the paper's band (0.02 m/s^2, 0.002 rad/s^2), counted from the start of "
        f"the run; the dip reaches the leading wheel at {arrival:.3f} s and the trailing one "
        f"{passage:.2f} s later; the paper does not say from when it counts"
    )


def lost_time(result: SimulationResult) -> float:
    """Time out of contact summed over the wheels [s] (0 on the linear contact)."""
    return float(sum(result.contact_loss_s)) if result.provenance["contact"] == "nonlinear" else 0.0


def law_styles(labels: Mapping[str, int], *, markers: int = 60) -> dict[str, dict[str, Any]]:
    """Line styles: colour by group index (grey for index 7), a solid line for the linear
    contact, about ``markers`` open circles spread in time for the nonlinear one (which would
    hide under the linear line where the two coincide)."""
    styles = {}
    for label, index in labels.items():
        color = "0.45" if index == 7 else f"C{index}"
        if "nonlinear" in label:
            styles[label] = {
                "color": color,
                "ls": "none",
                "marker": "o",
                "ms": 3.5,
                "mfc": "none",
                "mew": 0.8,
                "marker_count": markers,
            }
        else:
            styles[label] = {"color": color, "ls": "-", "lw": 1.3}
    return styles


def curve_gap(linear: SimulationResult, nonlinear: SimulationResult, names: Sequence[str]) -> float:
    """Largest ``max |nonlinear - linear| / max |linear|`` over the signals ``names`` of two runs
    of the same input (the nonlinear run interpolated on the linear run's times) [-]."""
    gaps = []
    for name in names:
        lin = np.asarray(linear[name], dtype=float)
        non = np.interp(linear.time, nonlinear.time, np.asarray(nonlinear[name], dtype=float))
        scale = float(np.max(np.abs(lin)))
        gaps.append(float(np.max(np.abs(non - lin))) / scale if scale > 0 else 0.0)
    return max(gaps)


ZOH_CAPTION = (
    "The active traces carry a fine staircase: the digital PID updates its force every 1 ms "
    "and holds it in between (zero-order hold), and each step of the force jolts the car body; "
    "it is part of the response, not noise."
)
"""Caption text for time histories of the digital PID."""


def baselines(context: Context, controller: PIDSuspension) -> dict[str, Any]:
    """Passive, the tuned PID, skyhook and LQR (designed on the rigid-track vehicle).

    The PID is the digital controller the GA tuned (1 ms samples); skyhook and LQR are
    continuous designs and run as ``rrvctl simulate --control`` runs them, sampled at every
    simulation step. (Sampled at 1 ms, the LQR's static feedback of the secondary stroke rates
    rings at the wheelset frequencies and loses most of its advantage.)
    """
    rigid = linearize(build_model(context.params, track="rigid"))
    return {
        "passive": None,
        "PID (tuned)": controller,
        "skyhook": Skyhook(*SKYHOOK_GAINS),
        "LQR": lqr_suspension(rigid),
    }
