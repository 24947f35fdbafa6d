"""Ride comfort against speed on random track, every controller on the real actuator (beyond
the paper).

Passive, the engineering design (tuned by ``engineering_design``), complementary skyhook and
the LQG whose weights meet the actuator's limits
(:func:`rrvctl.reproduce.studies._control.real_controllers`), all behind the preset's servo,
computation delay and sensors. Linear: the spectral response of the exact sampled loop
(:func:`rrvctl.reproduce.studies._control.sampled_spectra`, the wheelbase delays exact);
nonlinear: Monte Carlo runs of the simulator on the Hertz contact with the same actuator,
force saturation and bump stops (:func:`rrvctl.stochastic.montecarlo`, one cell per
controller and speed, in parallel over ``context.workers`` or ``context.scheduler``), on an
FRA class-4 random track. The paper's tuned PID appears only in its own formulation (an ideal
force on the true absolute displacement), labelled so, in the spectral sweep.
"""

from __future__ import annotations

__all__ = [
    "COMFORT_METRICS",
    "COMFORT_TRACK_CLASS",
    "KEY",
    "STUDY",
    "ComfortResult",
    "compute",
    "render",
]

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ...digital import sampled_stability
from ...excitation import RandomProfile
from ...executors import resolve_executor
from ...metrics import percent_reduction
from ...model.coupled import CoupledModel
from ...stochastic import (
    DEFAULT_OUTPUTS,
    MonteCarloResult,
    SpeedSweep,
    default_discard,
    montecarlo,
)
from .._study import Comparison, Context, Study, StudyResult, Table
from ._common import save
from ._control import (
    ENGINEERING_KEY,
    GA_KEY,
    PAPER_LABEL,
    design_controller,
    engineering_settings,
    fmt,
    paper_formulation,
    real_controllers,
    real_loop,
    run_conditions,
    sampled_spectra,
    tuned_baselines,
)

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
    actuator: Any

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
            actuator=self.actuator,
        )


COMFORT_METRICS = {
    "weighted_rms": ("ISO 2631 Wk-weighted rms", "m/s^2"),
    "sperling_wz": ("Sperling Wz", ""),
    "nmv": ("vertical N_MV, 6 x P95 of the 5-s block rms (EN 12299 form, vertical term only)", ""),
}


@dataclass(frozen=True)
class ComfortResult:
    """The numbers of the comfort sweep.

    Parameters
    ----------
    speed_v : float
        Speed V [m/s].
    labels : tuple of str
        Controller labels on the real actuator, passive first (the spectral sweep adds
        :data:`~rrvctl.reproduce.studies._control.PAPER_LABEL` last).
    spectral_speeds, mc_speeds : ndarray and tuple of float
        Speeds of the spectral sweep and of the Monte Carlo cells [m/s].
    seeds : tuple of int
        Seeds of the Monte Carlo records.
    record : float
        Analysed length of each record [s].
    spectral, mc_sweep : SpeedSweep
        The spectral (linear, exact sampled loop) sweep and the Monte Carlo (nonlinear) one.
    mc : dict of (str, float) to MonteCarloResult
        The Monte Carlo cells by (controller, speed).
    at_v : dict of str to SpectralResponse
        Spectral response of the sampled loop at V per controller.
    lqg : dict
        The LQG's weight search (:meth:`rrvctl.baselines.LimitedLQG.as_dict`).
    paper_real : str
        Verdict of the paper's PID behind the real actuator (sampled loop).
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
    lqg: dict[str, Any]
    paper_real: str


def _map_with_progress(executor: Any, runner: Any, items: list, context: Context) -> list:
    """``executor.map(runner, items)`` one batch of ``executor.workers`` points at a time, the
    progress (:class:`rrvctl.progress.Progress`) moved after each batch: the same results."""
    from ...progress import Progress

    step = max(1, int(getattr(executor, "workers", 1) or 1))
    cells: list = []
    with Progress(len(items), "comfort sweep", unit="points", bar=context.progress) as progress:
        for lo in range(0, len(items), step):
            cells += executor.map(runner, items[lo : lo + step])
            progress.update(len(items[lo : lo + step]))
    return cells


def _p95_metrics(response: Any) -> Any:
    """The metrics of a spectral response with N_MV the P95 estimate
    (:meth:`~rrvctl.stochastic.SpectralResponse.nmv_percentile`, 6 x the P95 of the 5-s
    block r.m.s.): the statistic the standard and the Monte Carlo records use, so the
    spectral and the Monte Carlo N_MV compare like with like."""
    import dataclasses

    return dataclasses.replace(response.metrics(), nmv=response.nmv_percentile())


def compute(context: Context) -> ComfortResult:
    """The spectral sweep, the Monte Carlo cells and the spectral responses at V."""
    ga = context.upstream[GA_KEY]
    speed_v, _ = run_conditions(ga)
    loop = real_loop(context.params, engineering_settings(context.quick))
    model = loop.model
    real, lqg = real_controllers(loop, design_controller(context.upstream[ENGINEERING_KEY], loop))
    real.update(tuned_baselines(context.upstream[ENGINEERING_KEY]))
    controllers = {"passive": None, **real}
    profile = RandomProfile.fra(COMFORT_TRACK_CLASS, seed=context.seed)
    if context.quick:
        spectral_speeds = np.array([2.5, 5.0, 7.5, 10.0, 15.0, 20.0])
        mc_speeds, n_seeds, record = (speed_v, 15.0), 1, 6.0
    else:
        spectral_speeds = np.arange(2.5, 20.0 + 1e-9, 1.25)
        mc_speeds, n_seeds, record = (2.5, 5.0, speed_v, 10.0, 15.0, 20.0), 3, 20.0
    seeds = tuple(context.seed + k for k in range(n_seeds))
    ideal, paper, _ = paper_formulation(loop, ga)
    systems = {
        "passive": (loop.passive, None),
        **{label: (loop.plant, ctrl) for label, ctrl in real.items()},
        PAPER_LABEL: (ideal, paper),
    }
    spectra = sampled_spectra(loop, systems, profile, spectral_speeds, DEFAULT_OUTPUTS)
    spectral = SpeedSweep(
        speeds=np.asarray(spectral_speeds, dtype=float),
        controllers=tuple(systems),
        metrics={label: tuple(_p95_metrics(r) for r in rs) for label, rs in spectra.items()},
        std=None,
        method="spectral",
        provenance={
            "loop": "exact sampled loop (plant ZOH, actuator servo, computation delay, "
            "discrete controller)",
            "profile": {k: v for k, v in profile.describe().items() if k != "seed"},
        },
    )
    runner = MonteCarloRun(model, profile, controllers, seeds, record, loop.plant.actuator)
    items = [(label, float(v)) for label in controllers for v in mc_speeds]
    with resolve_executor(workers=context.workers, scheduler=context.scheduler) as executor:
        cells = _map_with_progress(executor, runner, items, context)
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
    # at V: the sampled loop's spectral estimate of N_MV with the scatter of the 5-s blocks
    at_v = {
        label: rs[0]
        for label, rs in sampled_spectra(
            loop, {k: systems[k] for k in controllers}, profile, [speed_v], DEFAULT_OUTPUTS
        ).items()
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
        lqg=lqg.as_dict(),
        paper_real=sampled_stability(loop.plant, paper)["classification"],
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
            "nmv": "both 6 x the P95 of the 5-s block r.m.s.: spectral, estimated from the "
            "spectrum with the blocks' scatter (the stationary 6 a_Wb,rms is "
            f"{resp.metrics().nmv:.3g}), Monte Carlo, of the record's blocks; vertical term "
            "only (see above)",
        }
        loss_v = cell.contact_loss_total_s
        for metric, (words, unit) in COMFORT_METRICS.items():
            comparisons.append(
                Comparison(
                    f"{words}, {label}, V",
                    unit,
                    None,
                    _p95_metrics(resp)[metric],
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
        k = spectral.controllers.index(PAPER_LABEL)
        rows.append(
            (
                PAPER_LABEL,
                *(
                    f"{fmt(spec_table[k, int(np.argmin(np.abs(spectral_speeds - v)))], 3)} | -"
                    if np.min(np.abs(spectral_speeds - v)) < 1e-9
                    else "- | -"
                    for v in mc_speeds
                ),
            )
        )
        tables.append(
            Table(
                f"{words}{f' [{unit}]' if unit else ''} of the car-body vertical acceleration: "
                "spectral (linear, exact sampled loop) | Monte Carlo (nonlinear), every controller "
                "on the real actuator; the paper's formulation (ideal force) spectral only",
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

    import dataclasses

    from ...plots import add_caption, new_figure, plot_speed_sweep_comparison

    real_sweep = dataclasses.replace(spectral, controllers=labels)
    paper_row = spectral.controllers.index(PAPER_LABEL)
    fig, axes = new_figure(3, 1, width=10.5, height=3.0, sharex=True)
    ylabels = {
        "weighted_rms": "Wk-weighted r.m.s. car-body\nvertical acceleration [m/s$^2$]",
        "sperling_wz": "Sperling ride index\nWz [-]",
        "nmv": "vertical term of the mean comfort\nindex N$_{MV}$, 6 a$_{Wb,P95}$ [-]",
    }
    for k, (ax, metric) in enumerate(zip(axes[:, 0], COMFORT_METRICS, strict=True)):
        plot_speed_sweep_comparison(real_sweep, mc_sweep, metric, ax=ax)
        ax.semilogy(
            spectral_speeds,
            spectral.table(metric)[paper_row],
            "--",
            color="0.45",
            lw=1.2,
            label="paper formulation, spectral\n(ideal actuator, absolute\ndisplacement feedback)",
        )
        if metric == "sperling_wz":  # an index that grows like a(V)^0.3: read it linearly
            ax.set_yscale("linear")
        ax.set_ylabel(ylabels[metric])
        ax.set_xlabel("speed [m/s]" if k == len(COMFORT_METRICS) - 1 else "")
        if k:
            ax.get_legend().remove()
        else:
            ax.legend(fontsize="x-small", ncol=1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.suptitle(
        f"Ride comfort on FRA class {COMFORT_TRACK_CLASS} track, every controller on the real "
        "actuator\nlines: spectral (exact sampled loop); "
        f"markers: Monte Carlo (nonlinear, {len(seeds)} seed(s), +-1 std)"
    )
    add_caption(
        fig,
        "N_MV: the vertical term of the EN 12299 mean comfort index only, lines and markers "
        "alike 6 x the P95 of the 5-s block r.m.s. (the standard's form; lines: estimated from "
        "the spectrum with the blocks' scatter, markers: of the Monte Carlo records); the "
        "standard adds lateral and longitudinal terms, which this vertical model has not, so the "
        "values are lower bounds of the full index (EN 12299: below 1.5 very comfortable). "
        "Wide pale band: passive. Dashed grey: the paper's tuned PID in its own formulation, an "
        "ideal force on the true "
        "absolute displacement, not a system that can be built.",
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
    nmv_rms = {label: at_v[label].metrics().nmv for label in labels}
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
    wk_table = spectral.table("weighted_rms")
    sweep_cut = {
        label: 100.0 * (1.0 - wk_table[spectral.controllers.index(label)] / wk_table[0])
        for label in spectral.controllers
        if label != "passive"
    }
    lqg = result.lqg
    summary = (
        f"Beyond the paper: ride comfort on a random track of FRA class "
        f"{COMFORT_TRACK_CLASS}, chosen because it is the usual class of the main lines such a "
        "road-rail rescue vehicle would run on and its speed limit (60 mph freight, 26.8 m/s) "
        "covers the whole sweep, so every speed is a legal running condition; the German "
        "spectra describe high-speed lines, far from the paper's 7.5 m/s. At V = "
        f"{speed_v:g} m/s the Wk-weighted rms car-body acceleration is "
        + ", ".join(f"{label} {wk[label]:.3g} m/s^2" for label in labels)
        + " (spectral), N_MV "
        + ", ".join(f"{label} {nmv[label]:.3g}" for label in labels)
        + " (6 x the P95 of the 5-s block r.m.s., estimated from the spectrum with their "
        "scatter, the statistic of the table and the figure; the stationary estimate "
        "6 a_Wb,rms, another statistic: "
        + ", ".join(f"{label} {nmv_rms[label]:.3g}" for label in labels)
        + ")"
        + " (vertical term only; EN 12299 rates the full index, which adds the lateral and "
        "longitudinal terms, below 1.5 very comfortable, so these are lower bounds on that "
        "scale): the weighted rms falls by "
        + ", ".join(f"{cut[label]:.1f} % ({label})" for label in labels if label != "passive")
        + f" and over {spectral_speeds[0]:g}-{spectral_speeds[-1]:g} m/s by "
        + ", ".join(
            f"{np.min(sweep_cut[label]):.0f}-{np.max(sweep_cut[label]):.0f} % ({label})"
            for label in labels
            if label != "passive"
        )
        + ". Every one of them runs on the preset's actuator (servo, one sample of computation "
        "delay; in the simulator also force saturation and bump stops) and on the "
        "accelerometers and stroke sensors, in the exact sampled loop; the LQG with the "
        f"acceptable force {lqg['acceptable_force_N'] / 1e3:.3g} kN and stroke "
        f"{20 * lqg['stroke_scale']:.3g} mm its weight search chose to meet the actuator's "
        "limits. The paper's tuned PID, shown only in its own formulation (an ideal force "
        "acting at once on the true absolute displacement, which no sensor measures), would cut "
        f"{np.min(sweep_cut[PAPER_LABEL]):.0f}-{np.max(sweep_cut[PAPER_LABEL]):.0f} %: a number "
        f"no built system reaches; behind the real actuator its sampled loop is "
        f"{result.paper_real}. The weighted rms grows with speed for "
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
        + "; both run the same digital controllers (1 ms sample and hold) behind the same "
        "actuator. "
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
            f"Linear: spectral, exact for the sampled linear loop; nonlinear: Monte Carlo, "
            f"{len(seeds)} seed(s) x {record:g} s analysed per cell. N_MV here is the vertical "
            "term of the EN 12299 mean comfort index only, of the car-body vertical "
            "acceleration, in both columns 6 x the P95 of the 5-s block r.m.s. (the standard's "
            "form): linear, estimated from the spectrum with the blocks' scatter (the "
            "stationary 6 a_Wb,rms, another statistic, is in each row's note); nonlinear, of "
            "the record's blocks; the standard's N_MV adds the "
            "lateral and longitudinal floor accelerations (Wd-weighted), which this vertical "
            "model has not, so these values are lower bounds of the full index and are read "
            "against its scale (below 1.5 very comfortable) with that caveat."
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
            "lqg_weight_search": result.lqg,
            "paper_pid_real_actuator": result.paper_real,
        },
    )


STUDY = Study(KEY, compute, render, requires=(GA_KEY, ENGINEERING_KEY))
