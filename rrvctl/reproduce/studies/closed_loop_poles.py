"""Poles of the coupled model, open against closed loop: the vehicle modes without a
controller, with the tuned PID and with the paper's Table 2 gains; their frequencies, damping and
the stability margin (beyond the paper, which shows no poles)."""

from __future__ import annotations

__all__ = ["KEY", "PAPER_LABEL", "STUDY", "PolesResult", "compute", "render"]

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ...actuator import order_words
from ...analysis import sampled_loop_analysis
from ...controllers import PAPER_GAINS, PIDSuspension, closed_loop
from ...linear import linearize
from ...modal import VEHICLE_MODES, label_poles
from ...model import build_model
from ...model.coupled import CoupledModel
from ...stability import classify_stability, format_spectral_radius
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import save
from ._control import GA_KEY, pole_data, tuned_controller

KEY = "closed_loop_poles"
PAPER_LABEL = "PID (paper's Table 2 gains)"


def labelled_poles(model: CoupledModel, system: Any) -> list[tuple[complex, str]]:
    """``(pole, label)`` of a system built on ``model`` (upper half plane, by ``|pole|``),
    labelled as the open-loop modes are (:func:`rrvctl.modal.label_poles`)."""
    return [(mode.eigenvalue, mode.label) for mode in label_poles(model, system)]


def oscillatory(p: complex) -> bool:
    """A complex pole (of a pair), not a real one."""
    return p.imag > 1e-9 * max(1.0, abs(p))


def mode_of(poles: list[tuple[complex, str]], label: str) -> complex | None:
    """Lowest-frequency oscillatory pole with ``label`` (None if there is none)."""
    for p, lab in poles:
        if lab == label and oscillatory(p):
            return p
    return None


def mode_words(label: str) -> str:
    """A mode label in words: ``"carbody.bounce"`` -> ``"car-body bounce"``, ``"bogie1.pitch"``
    -> ``"bogie 1 pitch"``."""
    body, _, motion = label.partition(".")
    stem = body.rstrip("0123456789")
    number = body[len(stem) :]
    words = {"carbody": "car-body"}.get(stem, stem)
    return " ".join(w for w in (words, number, motion) if w)


@dataclass(frozen=True)
class PolesResult:
    """The poles of the study.

    Parameters
    ----------
    sets : dict of str to list of (complex, str)
        ``(pole [1/s], label)`` of the upper half plane by ``|pole|``, labelled as the
        open-loop modes are: ``"passive (open loop)"``, ``"PID (tuned)"`` and
        :data:`PAPER_LABEL`: the paper's continuous loop with an ideal actuator.
    sampled : dict of str to dict
        For the two PIDs, :func:`rrvctl.analysis.sampled_loop_analysis` behind the preset's
        actuator (servo, computation delay, zero-order hold): the loop that would run.
    """

    sets: dict[str, list[tuple[complex, str]]]
    sampled: dict[str, dict[str, Any]] = field(default_factory=dict)


def compute(context: Context) -> PolesResult:
    """The open-loop poles and the closed-loop poles with the tuned and the paper's gains."""
    ga = context.upstream[GA_KEY]
    controller = tuned_controller(ga)
    model = build_model(context.params)
    plant = linearize(model, outputs=["carbody.z", "carbody.pitch"])
    paper = PIDSuspension.from_gains(
        PAPER_GAINS["u1"],
        PAPER_GAINS["u2"],
        derivative_time_constant=controller.bounce.derivative_time_constant,
        sample_time=controller.sample_time,
    )
    paper_label = PAPER_LABEL
    sets = {
        "passive (open loop)": labelled_poles(model, plant),
        "PID (tuned)": labelled_poles(model, closed_loop(plant, controller)),
        paper_label: labelled_poles(model, closed_loop(plant, paper)),
    }
    sampled = {
        label: sampled_loop_analysis(model, ctrl)
        for label, ctrl in (("PID (tuned)", controller), (paper_label, paper))
    }
    return PolesResult(sets=sets, sampled=sampled)


def render(result: PolesResult, context: Context) -> StudyResult:
    """The table of modes, the comparisons, the pole maps and the text."""
    sets = result.sets
    paper_label = PAPER_LABEL
    vehicle = set(VEHICLE_MODES)
    classes = {
        label: classify_stability(np.array([p for p, _ in ps]), labels=[lab for _, lab in ps])
        for label, ps in sets.items()
    }

    def vehicle_max_real(poles: list[tuple[complex, str]]) -> float:
        """Largest real part of the oscillatory vehicle poles [1/s]."""
        return max(p.real for p, lab in poles if lab in vehicle and oscillatory(p))

    def slowest_real(poles: list[tuple[complex, str]]) -> complex | None:
        """The real pole nearest the origin (the integral action's, with a PID)."""
        real = [p for p, _ in poles if not oscillatory(p)]
        return min(real, key=lambda p: abs(p.real), default=None)

    rows = []
    for label in VEHICLE_MODES:
        cells = []
        for poles in sets.values():
            p = mode_of(poles, label)
            real = [q for q, lab in poles if lab == f"{label}.overdamped"]
            if p is not None:
                cells.append(f"{abs(p) / (2 * np.pi):.3g} Hz, zeta {-p.real / abs(p):.3f}")
            elif real:
                cells.append("real pole " + ", ".join(f"{q.real:.3g}" for q in real[:2]) + " 1/s")
            else:
                cells.append("-")
        rows.append((mode_words(label), *cells))
    table = Table(
        "Vehicle modes: natural frequency and damping ratio (each pole labelled by the body "
        "holding most of its kinetic energy)",
        ("mode", *sets),
        tuple(rows),
    )
    comparisons = []
    for label in ("carbody.bounce", "carbody.pitch", "bogie1.bounce", "bogie1.pitch"):
        for what in ("natural frequency", "damping ratio"):
            for set_label in ("passive (open loop)", "PID (tuned)"):
                p = mode_of(sets[set_label], label)
                value = None
                if p is not None:
                    value = (
                        abs(p) / (2 * np.pi) if what == "natural frequency" else -p.real / abs(p)
                    )
                comparisons.append(
                    Comparison(
                        f"{mode_words(label)} {what}, {set_label}",
                        "Hz" if what == "natural frequency" else "",
                        None,
                        value,
                        None,
                        "" if p is not None else "no oscillatory pole carries this label",
                    )
                )
    margins = {label: -vehicle_max_real(poles) for label, poles in sets.items()}
    for label, margin in margins.items():
        comparisons.append(
            Comparison(
                f"stability margin of the oscillatory vehicle modes (-max real part), {label}",
                "1/s",
                None,
                margin,
                None,
                "negative: unstable"
                if margin < 0
                else "the rail's undamped pinned-pinned modes sit on the imaginary axis "
                "whatever the controller (no rail damping, as in the paper), so only the "
                "vehicle modes are counted",
            )
        )
    for label, loop in result.sampled.items():
        act = loop["actuator"]
        comparisons.append(
            Comparison(
                f"spectral radius of the sampled loop on the preset's actuator, {label}",
                "",
                None,
                loop["sampled_spectral_radius"],
                None,
                f"{format_spectral_radius(loop['sampled_spectral_radius'])}, "
                f"{loop['stability']}: {order_words(act['order'])} {act['bandwidth_hz']:g} Hz "
                "servo, "
                f"{act['computation_delay_samples']} sample of delay at {act['sample_time']:g} s"
                + (
                    f", growing at {loop['growth_rate']:.3g} 1/s near "
                    f"{loop['dominant_pole_hz']:.3g} Hz"
                    if loop["stability"] == "unstable"
                    else ""
                ),
            )
        )
    integral_pole = slowest_real(sets["PID (tuned)"])
    if integral_pole is not None:
        comparisons.append(
            Comparison(
                "slowest real pole, PID (tuned)",
                "1/s",
                None,
                integral_pole.real,
                None,
                "the integral action (Ki / Kp small): a slow return of the car body to its "
                "reference height, not a stability concern",
            )
        )

    from ...plots import new_figure, plot_poles

    styles = {
        "passive (open loop)": {"marker": "x", "color": "0.3"},
        "PID (tuned)": {"marker": "o", "mfc": "none", "color": "C0"},
        paper_label: {"marker": "+", "color": "C3", "ms": 8},
    }
    poles = {label: np.array([p for p, _ in ps]) for label, ps in sets.items()}
    fig, axes = new_figure(1, 2, width=12.0, height=5.0)
    plot_poles(poles, ax=axes[0, 0], styles=styles, freq_limit=80.0, symlog=10.0)
    axes[0, 0].set_title("every pole below 80 Hz: vehicle modes and the lowest track modes")
    plot_poles(poles, ax=axes[0, 1], styles=styles, real_limits=(-40.0, 10.0), freq_limit=12.0)
    axes[0, 1].set_title("zoom: car body and bogies (linear axes),\npassive modes named")
    named = set()
    for p, mode in sets["passive (open loop)"]:
        f = p.imag / (2 * np.pi)
        if mode in named or not (oscillatory(p) and -40.0 < p.real < 10.0 and 0.0 < f < 12.0):
            continue
        named.add(mode)
        axes[0, 1].annotate(
            mode_words(mode), (p.real, f), xytext=(6, -10 - 9 * (len(named) % 2)),
            textcoords="offset points", fontsize=7, color="0.3",
        )  # fmt: skip
    fig.suptitle("Poles of the coupled model, passive and with the PID in the loop")
    figure = save(context, fig, "closed_loop_poles.png")

    def describe(label: str) -> str:
        p = mode_of(sets[label], "carbody.bounce")
        q = mode_of(sets[label], "carbody.pitch")
        parts = []
        for name, x in (("bounce", p), ("pitch", q)):
            if x is not None:
                parts.append(
                    f"car-body {name} {abs(x) / (2 * np.pi):.2f} Hz, zeta {-x.real / abs(x):.2f}"
                )
        return "; ".join(parts) or "no oscillatory pole labelled car body"

    merged = mode_of(sets["PID (tuned)"], "carbody.bounce") is None
    b_open = mode_of(sets["passive (open loop)"], "bogie1.bounce")
    b_pid = mode_of(sets["PID (tuned)"], "bogie1.bounce")
    bogie_text = (
        "bogie bounce "
        f"{abs(b_open) / (2 * np.pi):.2f} -> {abs(b_pid) / (2 * np.pi):.2f} Hz, zeta "
        f"{-b_open.real / abs(b_open):.2f} -> {-b_pid.real / abs(b_pid):.2f}: the bogies carry "
        "the actuator reaction"
        if b_open is not None and b_pid is not None
        else "the bogies carry the actuator reaction"
    )
    summary = (
        f"Open loop: {describe('passive (open loop)')}. With the tuned PID: "
        f"{describe('PID (tuned)')}. The PID on the absolute car-body displacement works as "
        "a stiff, heavily damped spring to the inertial frame"
        + (
            ": the car body no longer has a mode of its own - its motion is held by the loop, "
            f"what is left of it rides in the bogie modes ({bogie_text}) and in slow real poles "
            "of the integral action"
            if merged
            else ": the car-body modes move up in frequency and into the left half plane"
        )
        + (
            f" (the slowest at {integral_pole.real:.3g} 1/s, a time constant of "
            f"{-1 / integral_pole.real:.3g} s)"
            if integral_pole is not None and integral_pole.real < 0
            else ""
        )
        + ". Stability margin of the oscillatory vehicle modes: passive "
        f"{margins['passive (open loop)']:.3g} 1/s, tuned {margins['PID (tuned)']:.3g} 1/s, "
        "paper's Table 2 gains "
        f"{margins[paper_label]:.3g} 1/s "
        "(negative: unstable on this estimated vehicle). Classified with a relative tolerance "
        "of 1e-8 on the damping ratio: "
        + ", ".join(f"{label} {c.kind}" for label, c in classes.items())
        + "; the marginal poles are the rail's undamped pinned-pinned modes, on the imaginary "
        "axis in every case (no rail damping by default, like the paper's). These poles are "
        "the paper's continuous loop with an ideal actuator"
        + (
            "; behind the preset's actuator (its servo and one sample of computation delay, "
            "the sampled loop that would run) the tuned PID's loop is "
            f"{result.sampled['PID (tuned)']['stability']} (spectral radius "
            f"{format_spectral_radius(result.sampled['PID (tuned)']['sampled_spectral_radius'])})"
            if "PID (tuned)" in result.sampled
            else ""
        )
        + ". The paper shows no poles."
    )
    data = {
        label: [{**pole_data(p), "label": lab} for p, lab in ps if abs(p) < 2 * np.pi * 200]
        for label, ps in sets.items()
    }
    return StudyResult(
        key="closed_loop_poles",
        title="Poles - open against closed loop",
        summary=summary,
        comparisons=tuple(comparisons),
        comparison_note=(
            "Poles are a property of the linearised model: no nonlinear value; the paper gives "
            "none. Natural frequency |p|/2pi [Hz] and damping ratio -Re(p)/|p| of each pole, "
            "as in the table of modes below."
        ),
        tables=(table,),
        figures=(figure,),
        data={
            "poles_below_200_hz": data,
            "vehicle_stability_margin": margins,
            "stability": {label: c.as_dict() for label, c in classes.items()},
            "sampled_loop": {
                label: {k: loop[k] for k in ("stability", "sampled_spectral_radius", "actuator")}
                for label, loop in result.sampled.items()
            },
        },
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY,))
