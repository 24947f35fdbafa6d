"""Ride comfort against speed on random track, passive, PID, skyhook and LQR (beyond the paper).

Spectral sweep of the linear model (:func:`rrvctl.stochastic.speed_sweep`) against Monte Carlo
runs of the nonlinear simulator (:func:`rrvctl.stochastic.montecarlo`, one cell per controller
and speed, in parallel over ``context.workers`` or ``context.scheduler``) on an FRA class-4
random track; the controllers are those of
:func:`rrvctl.reproduce.studies._control.baselines`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...excitation import RandomProfile
from ...executors import resolve_executor
from ...metrics import percent_reduction
from ...model import build_model
from ...model.coupled import CoupledModel
from ...stochastic import (
    MonteCarloResult,
    SpeedSweep,
    default_discard,
    montecarlo,
    spectral_response,
    speed_sweep,
)
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import save
from ._control import GA_KEY, baselines, fmt, run_conditions, tuned_controller

__all__ = [
    "COMFORT_METRICS",
    "COMFORT_TRACK_CLASS",
    "KEY",
    "STUDY",
    "ComfortResult",
    "compute",
    "render",
]

KEY = "comfort_speed_sweep"

COMFORT_TRACK_CLASS = 4
"""FRA class of the random track (see the study's summary for why)."""


@dataclass(frozen=True, eq=False)
class MonteCarloRun:
    """One (controller, speed) cell of the Monte Carlo sweep, for the executor."""

    model: CoupledModel
    profile: RandomProfile
    controllers: dict[str, Any]
    seeds: tuple[int, ...]
    record: float

    def __call__(self, item: tuple[str, float]) -> MonteCarloResult:
        label, speed = item
        discard = default_discard(self.model, self.profile, speed)
        return montecarlo(
            self.model,
            self.profile,
            speed,
            seeds=self.seeds,
            duration=discard + self.record,
            discard=discard,
            controller=self.controllers[label],
            contact="nonlinear",
        )


COMFORT_METRICS = {
    "weighted_rms": ("ISO 2631 Wk-weighted rms", "m/s^2"),
    "sperling_wz": ("Sperling Wz", ""),
    "nmv": ("vertical N_MV (EN 12299 form, vertical term only)", ""),
}


@dataclass(frozen=True)
class ComfortResult:
    """The numbers of the comfort sweep.

    Parameters
    ----------
    speed_v : float
        Speed V [m/s].
    labels : tuple of str
        Controller labels, passive first.
    spectral_speeds, mc_speeds : ndarray and tuple of float
        Speeds of the spectral sweep and of the Monte Carlo cells [m/s].
    seeds : tuple of int
        Seeds of the Monte Carlo records.
    record : float
        Analysed length of each record [s].
    spectral, mc_sweep : SpeedSweep
        The spectral (linear) sweep and the Monte Carlo (nonlinear) one.
    mc : dict of (str, float) to MonteCarloResult
        The Monte Carlo cells by (controller, speed).
    at_v : dict of str to SpectralResponse
        Spectral response at V per controller.
    """

    speed_v: float
    labels: tuple[str, ...]
    spectral_speeds: np.ndarray
    mc_speeds: tuple[float, ...]
    seeds: tuple[int, ...]
    record: float
    spectral: SpeedSweep
    mc_sweep: SpeedSweep
    mc: dict[tuple[str, float], MonteCarloResult]
    at_v: dict[str, Any]


def compute(context: Context) -> ComfortResult:
    """The spectral sweep, the Monte Carlo cells and the spectral responses at V."""
    ga = context.upstream[GA_KEY]
    speed_v, _ = run_conditions(ga)
    model = build_model(context.params)
    controllers = baselines(context, tuned_controller(ga))
    profile = RandomProfile.fra(COMFORT_TRACK_CLASS, seed=context.seed)
    if context.quick:
        spectral_speeds = np.array([2.5, 5.0, 7.5, 10.0, 15.0, 20.0])
        mc_speeds, n_seeds, record = (speed_v, 15.0), 1, 6.0
    else:
        spectral_speeds = np.arange(2.5, 20.0 + 1e-9, 1.25)
        mc_speeds, n_seeds, record = (2.5, 5.0, speed_v, 10.0, 15.0, 20.0), 3, 20.0
    seeds = tuple(context.seed + k for k in range(n_seeds))
    spectral = speed_sweep(model, profile, spectral_speeds, controllers, method="spectral")
    runner = MonteCarloRun(model, profile, controllers, seeds, record)
    items = [(label, float(v)) for label in controllers for v in mc_speeds]
    with resolve_executor(workers=context.workers, scheduler=context.scheduler) as executor:
        cells = executor.map(runner, items)
    mc = {item: cell for item, cell in zip(items, cells, strict=True)}
    labels = tuple(controllers)
    mc_sweep = SpeedSweep(
        speeds=np.asarray(mc_speeds, dtype=float),
        controllers=labels,
        metrics={lab: tuple(mc[(lab, float(v))].mean for v in mc_speeds) for lab in labels},
        std={lab: tuple(mc[(lab, float(v))].std for v in mc_speeds) for lab in labels},
        method="montecarlo",
        provenance={
            "seeds": list(seeds),
            "record_s": record,
            "contact": "nonlinear",
            "profile": {k: v for k, v in profile.describe().items() if k != "seed"},
        },
    )
    # at V: the spectral estimate of N_MV with the scatter of the 5-s blocks (P95)
    at_v = {
        label: spectral_response(model, profile, speed_v, controller=ctrl, check_stability=False)
        for label, ctrl in controllers.items()
    }
    return ComfortResult(
        speed_v=speed_v,
        labels=labels,
        spectral_speeds=spectral_speeds,
        mc_speeds=tuple(float(v) for v in mc_speeds),
        seeds=seeds,
        record=record,
        spectral=spectral,
        mc_sweep=mc_sweep,
        mc=mc,
        at_v=at_v,
    )


def render(result: ComfortResult, context: Context) -> StudyResult:
    """The comparisons, the tables, the figure and the text."""
    r = result
    speed_v, labels, spectral_speeds, mc_speeds = (
        r.speed_v,
        r.labels,
        r.spectral_speeds,
        r.mc_speeds,
    )
    seeds, record, spectral, mc_sweep, mc, at_v = (
        r.seeds,
        r.record,
        r.spectral,
        r.mc_sweep,
        r.mc,
        r.at_v,
    )
    comparisons = []
    for label in labels:
        cell = mc[(label, float(speed_v))]
        resp = at_v[label]
        scatter = resp.rms_relative_std("carbody.acc_z", record, weighting="wk")
        extra = {
            "weighted_rms": f"a record this short scatters by about +-{100 * scatter:.0f} % "
            "in the weighted rms",
            "sperling_wz": "",
            "nmv": "spectral N_MV = 6 a_Wb,rms (Gaussian estimate; with the scatter of the "
            f"5-s blocks, P95 = {resp.nmv_percentile():.3g}), Monte Carlo N_MV = 6 x the P95 of "
            "the 5-s blocks of the record; vertical term only (see above)",
        }
        loss_v = cell.contact_loss_total_s
        for metric, (words, unit) in COMFORT_METRICS.items():
            comparisons.append(
                Comparison(
                    f"{words}, {label}, V",
                    unit,
                    None,
                    resp.metrics()[metric],
                    cell.mean[metric],
                    "; ".join(
                        t
                        for t in (extra[metric], f"{loss_v:.3g} s out of contact" * (loss_v > 0))
                        if t
                    ),
                )
            )
    tables = []
    for metric, (words, unit) in COMFORT_METRICS.items():
        spec_table, mc_table = spectral.table(metric), mc_sweep.table(metric)
        rows = []
        for i, label in enumerate(labels):
            cells = []
            for v_index, v in enumerate(mc_speeds):
                j = int(np.argmin(np.abs(spectral_speeds - v)))
                exact = abs(spectral_speeds[j] - v) < 1e-9
                spec = fmt(spec_table[i, j], 3) if exact else "-"
                cells.append(f"{spec} | {fmt(mc_table[i, v_index], 3)}")
            rows.append((label, *cells))
        tables.append(
            Table(
                f"{words}{f' [{unit}]' if unit else ''}: spectral (linear) | Monte Carlo "
                "(nonlinear)",
                ("controller", *(f"{v:g} m/s" for v in mc_speeds)),
                tuple(rows),
            )
        )
    loss_rows = [
        (label, *(f"{mc[(label, float(v))].contact_loss_total_s:.3g}" for v in mc_speeds))
        for label in labels
    ]
    tables.append(
        Table(
            "Time out of wheel-rail contact in the Monte Carlo records [s] (4 wheels, all seeds)",
            ("controller", *(f"{v:g} m/s" for v in mc_speeds)),
            tuple(loss_rows),
        )
    )

    from ...plots import add_caption, new_figure, plot_speed_sweep_comparison

    fig, axes = new_figure(3, 1, width=9.5, height=3.0, sharex=True)
    ylabels = {
        "weighted_rms": "Wk-weighted r.m.s. car-body\nvertical acceleration [m/s$^2$]",
        "sperling_wz": "Sperling ride index\nWz [-]",
        "nmv": "vertical term of the mean\ncomfort index N$_{MV}$ [-]",
    }
    for k, (ax, metric) in enumerate(zip(axes[:, 0], COMFORT_METRICS, strict=True)):
        plot_speed_sweep_comparison(spectral, mc_sweep, metric, ax=ax)
        ax.set_ylabel(ylabels[metric])
        ax.set_xlabel("speed [m/s]" if k == len(COMFORT_METRICS) - 1 else "")
        if k:
            ax.get_legend().remove()
        else:
            ax.legend(fontsize="x-small", ncol=2, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(
        f"Ride comfort on FRA class {COMFORT_TRACK_CLASS} track\nlines: spectral (linear); "
        f"markers: Monte Carlo (nonlinear, {len(seeds)} seed(s), +-1 std)"
    )
    add_caption(
        fig,
        "N_MV: the vertical term 6 a_Wb,P95 of the EN 12299 mean comfort index only; the "
        "standard adds lateral and longitudinal terms, which this vertical model has not, so "
        "the values are lower bounds of the full index (EN 12299: below 1.5 very comfortable).",
        width=110,
    )
    figure = save(context, fig, "comfort_speed_sweep.png")

    lost = [
        f"{label} at {v:g} m/s ({mc[(label, float(v))].contact_loss_total_s:.3g} s)"
        for label in labels
        for v in mc_speeds
        if mc[(label, float(v))].contact_loss_total_s > 0
    ]
    wk = {label: at_v[label].metrics().weighted_rms for label in labels}
    nmv = {label: at_v[label].nmv_percentile() for label in labels}
    # Monte Carlo against spectral at V, against the sampling scatter of the records
    rel, beyond = {}, []
    for label in labels:
        mean = mc[(label, float(speed_v))].mean.weighted_rms
        rel[label] = mean / wk[label] - 1
        sigma = at_v[label].rms_relative_std("carbody.acc_z", record, weighting="wk")
        if abs(rel[label]) > 2 * sigma / math.sqrt(len(seeds)):
            beyond.append(label)
    rising = [
        label
        for i, label in enumerate(labels)
        if np.all(np.diff(spectral.table("weighted_rms")[i]) > 0)
    ]
    cut = {label: percent_reduction(wk["passive"], wk[label]) for label in labels}
    summary = (
        f"Beyond the paper: ride comfort on a random track of FRA class "
        f"{COMFORT_TRACK_CLASS}, chosen because it is the usual class of the main lines such a "
        "road-rail rescue vehicle would run on and its speed limit (60 mph freight, 27 m/s) "
        "covers the whole sweep, so every speed is a legal running condition; the German "
        "spectra describe high-speed lines, far from 27 km/h. At V = "
        f"{speed_v:g} m/s the Wk-weighted rms car-body acceleration is "
        + ", ".join(f"{label} {wk[label]:.3g} m/s^2" for label in labels)
        + " (spectral), N_MV (P95 estimate) "
        + ", ".join(f"{label} {nmv[label]:.2g}" for label in labels)
        + " (vertical term only; EN 12299 rates the full index, which adds the lateral and "
        "longitudinal terms, below 1.5 very comfortable, so these are lower bounds on that "
        "scale): the weighted rms falls by "
        + ", ".join(f"{cut[label]:.1f} % ({label})" for label in labels if label != "passive")
        + ". The PID and the LQR feed back the absolute car-body motion, skyhook only its "
        "velocity. The weighted rms grows with speed for "
        + (", ".join(rising) if len(rising) < len(labels) else "every controller")
        + f". Monte Carlo on the nonlinear contact ({len(seeds)} seed(s), {record:g} s records"
        + (", quick mode" if context.quick else "")
        + ") against the spectral linear values at V: "
        + ", ".join(f"{label} {100 * rel[label]:+.0f} %" for label in labels)
        + (
            " - within twice the expected sampling scatter of such records"
            if not beyond
            else f" - beyond twice the expected sampling scatter for {', '.join(beyond)}"
        )
        + "; the time domain runs the digital PID (1 ms sample and hold), the spectral method its "
        "continuous form, which matters for its stiff loop. "
        + (
            "Contact is lost: " + "; ".join(lost) + "."
            if lost
            else "No wheel leaves the rail in any Monte Carlo record."
        )
    )
    return StudyResult(
        key="comfort_speed_sweep",
        title="Ride comfort against speed on random track",
        summary=summary,
        comparisons=tuple(comparisons),
        comparison_note=(
            f"Linear: spectral (exact for the linear model); nonlinear: Monte Carlo, "
            f"{len(seeds)} seed(s) x {record:g} s analysed per cell. N_MV here is the vertical "
            "term of the EN 12299 mean comfort index only, 6 a_Wb,P95 of the car-body vertical "
            "acceleration: the standard's N_MV adds the lateral and longitudinal floor "
            "accelerations (Wd-weighted), which this vertical model has not, so these values are "
            "lower bounds of the full index and are read against its scale (below 1.5 very "
            "comfortable) with that caveat."
        ),
        tables=tuple(tables),
        figures=(figure,),
        data={
            "track": {"kind": "fra", "class": COMFORT_TRACK_CLASS, "seeds": list(seeds)},
            "spectral": spectral.as_dict(),
            "montecarlo": {
                **mc_sweep.as_dict(),
                "contact_loss_total_s": {
                    label: [mc[(label, float(v))].contact_loss_total_s for v in mc_speeds]
                    for label in labels
                },
            },
            "spectral_at_v": {label: at_v[label].as_dict() for label in labels},
        },
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY,))
