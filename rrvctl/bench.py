"""The performance benchmark: each case against its baseline, in one process, with accuracy.

:func:`run_benchmark` measures, in order (``rrvctl bench``):

1. ``nonlinear_simulation``: the nonlinear passive run (default preset, 40 sleepers, the
   paper's surface irregularity, 3 s at the automatic, converged step) by the compiled Newmark
   kernel, against scipy's ``solve_ivp`` Radau on the same first-order system with its analytic
   Jacobian, at the loosest tolerance whose peak car-body acceleration is within 1 % of the
   Newmark one. Radau is timed over a window holding the peak and extrapolated per simulated
   second when the window is shorter than the run (the JSON says so).
2. ``ga_evaluation``: one cost evaluation as the tuner runs it (modal reduction to 100 Hz,
   compiled closed loop, the stability test included), against ``control.forced_response`` of
   the full-order sampled closed loop; the error is the relative difference of the costs.
3. ``paper_ga``: the paper's whole GA (u1 then u2, population 20, 100 generations each, then the
   linear and nonlinear checks of the best gains) on 2 worker processes, against the serial run;
   the error is 0 when both find bit-identical gains.
4. ``scaling``: wall time per simulated second against the number of sleepers, and the fitted
   exponent, against the cost of one dense factorised solve per step (what a dense implicit
   integrator needs at least).
5. ``frequency_response``: the sparse second-order frequency response of the full coupled
   model at 1 000 frequencies, against ``control.frequency_response`` of its dense StateSpace.
6. ``engineering_ga``: the engineering GA (:func:`rrvctl.tuning.engineering.tune_engineering`:
   both channels' six gains in one GA of the design's defaults, population 30, 50 generations,
   the Nelder-Mead refinement of its best, then the exact report of the design) on 2 worker
   processes, against the serial run; the error is the largest relative difference,
   over every output, speed and metric of the ride cost of candidates of the final
   population, between the fast evaluation and the brute-force reference
   (:func:`rrvctl.ridecost.reference_ride_cost`: direct solves on a grid 8 times finer).

7. ``moving_vehicle``: the vehicle travelling 3 s at 20 m/s (60 m) with the nonlinear contact
   over the design irregularity, on the 40-sleeper track window that follows it
   (``frame="window"``), against the same run on a track long enough for the 60 m
   (``frame="moving"``, some 950 DOF); the error is the largest relative difference of the
   contact-force and car-body peaks. Beside it, timed alone, the moving frame at 120 km/h for
   2 s on its long track (``long_track``: some 165 sleepers, 1 000 DOF) over a 2 mm dip 2 m
   long, the case where the track's length sets the cost (at that speed the 5 mm design dip
   lifts every wheel off the rail for 0.12 s: an impact, run at the contact-resonance step).

And the peak memory of a 60 s random-track run with decimated outputs, in a subprocess.
Timings are the best of a few repeats (machines are noisy; ratios are what count).
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from ._version import __version__

__all__ = ["TARGETS", "format_table", "run_benchmark"]

TARGETS: dict[str, dict[str, Any]] = {
    "nonlinear_simulation": {"speedup": 30.0, "realtime_factor": 20.0},
    "ga_evaluation": {"speedup": 100.0, "error": 0.01},
    "paper_ga": {"seconds": 30.0},
    "scaling": {"scaling_exponent": 1.1},
    "frequency_response": {"speedup": 10.0},
    "engineering_ga": {"seconds": 60.0, "error": 1e-4},
    "moving_vehicle": {"realtime_factor": 10.0, "error": 0.01, "long_track_realtime_factor": 3.0},
}
"""Targets per case: lower bounds on speed-ups and real-time factor, upper bounds on
seconds, error and exponent."""

_UPPER = ("seconds", "error", "scaling_exponent")


_PROGRESS = {"on": True}


def _log(message: str) -> None:
    if _PROGRESS["on"]:
        print(f"[bench] {message}", file=sys.stderr, flush=True)


def _best_time(function: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Best wall time of ``repeats`` calls [s], and the last result."""
    best, result = np.inf, None
    for _ in range(max(1, repeats)):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result


def _targets_met(name: str, case: dict[str, Any]) -> dict[str, bool]:
    met = {}
    for key, target in TARGETS[name].items():
        value = case.get(key)
        if value is None:
            continue
        met[key] = bool(value <= target) if key in _UPPER else bool(value >= target)
    return met


def _timing(
    seconds: float, baseline: float, error: float | None, simulated: float | None = None
) -> dict[str, Any]:
    """The figures every case reports: its time and its baseline's [s], the speedup and the
    error against the baseline; a simulator case also the real-time factor and the simulated
    time [s]."""
    out = {
        "seconds": seconds,
        "baseline_seconds": baseline,
        "speedup": baseline / seconds,
        "error": error,
    }
    if simulated is not None:
        out.update(realtime_factor=simulated / seconds, simulated_s=simulated)
    return out


# --------------------------------------------------------------------------------------------
# case 1


def _case_simulation(params, quick: bool) -> dict[str, Any]:
    from .excitation import surface_irregularity
    from .model import build_model
    from .simulate import choose_time_step, simulate

    model = build_model(params)
    excitation = surface_irregularity()
    speed, duration = 7.5, (0.3 if quick else 3.0)
    common = {"speed": speed, "contact": "nonlinear"}
    simulate(model, excitation, duration=0.01, **common)  # compile
    seconds, run = _best_time(
        lambda: simulate(model, excitation, duration=duration, **common), 1 if quick else 5
    )
    dt = float(run.provenance["dt_s"])
    peak = run.peak["carbody.acc_z"]
    t_peak = float(run.time[int(np.argmax(np.abs(run.signals["carbody.acc_z"])))])
    half = simulate(model, excitation, duration=duration, dt=dt / 2, **common)
    step_change = abs(half.peak["carbody.acc_z"] - peak) / peak
    # This dip has a continuous slope: the automatic step is the smooth-profile one, four times
    # the step that resolves the wheel-on-rail resonance; the run at that step, beside it.
    fine_dt = choose_time_step(model, excitation, speed, contact_resonance=True)
    fine_s, fine = _best_time(
        lambda: simulate(model, excitation, duration=duration, dt=fine_dt, **common),
        1 if quick else 3,
    )
    forces = [f"contact{w}.force" for w in range(1, 5)]
    fine_change = max(
        abs(run.peak[name] - fine.peak[name]) / fine.peak[name]
        for name in ("carbody.acc_z", *forces)
    )

    # Radau: the window [0, t_peak + 0.1 s] holds the peak; the loosest tolerance within 1 %.
    # Its wheel inputs are linear between the points of its grid: on the contact-resonance
    # step's grid their kinks are smaller, and Radau's error control steps across them faster.
    window = 0.03 if quick else min(duration, t_peak + 0.1)
    ladder = (1e-2, 1e-3, 1e-4) if not quick else (1e-2,)
    reference = simulate(model, excitation, duration=window, **common).peak["carbody.acc_z"]
    chosen = None
    for rtol in ladder:
        _log(f"case 1: Radau over {window:.3g} s at rtol {rtol:g}")
        options = {"method": "Radau", "rtol": rtol, "atol": rtol * 1e-4, "max_step": np.inf}
        start = time.perf_counter()
        ref = simulate(
            model,
            excitation,
            duration=window,
            integrator="solve_ivp",
            dt=fine_dt,
            options=options,
            **common,
        )
        elapsed = time.perf_counter() - start
        error = abs(ref.peak["carbody.acc_z"] - reference) / reference
        chosen = (rtol, elapsed, error, ref.peak["carbody.acc_z"])
        if error <= 0.01:
            break
    rtol, elapsed, error, ref_peak = chosen
    baseline = elapsed * duration / window
    return {
        "name": "nonlinear_simulation",
        **_timing(seconds, baseline, error, duration),
        "dt_s": dt,
        "n_dof": model.n_dof,
        "peak_acc_z": peak,
        "peak_time_s": t_peak,
        "dt_rule": run.provenance["dt_rule"],
        "step_halving_change": step_change,
        "contact_resonance_step": {
            "dt_s": fine_dt,
            "seconds": fine_s,
            "realtime_factor": duration / fine_s,
            "max_peak_change": fine_change,
            "note": "the step resolving the wheel-on-rail contact resonance (the automatic one "
            "over a profile with a corner); largest change of the car-body acceleration and "
            "contact-force peaks of the automatic step against it",
        },
        "baseline": "scipy solve_ivp Radau, analytic Jacobian (dense: M^-1 K of the consistent "
        "mass is full), rtol the loosest of "
        + ", ".join(f"{r:g}" for r in ladder)
        + " reaching the Newmark peak within 1 %",
        "baseline_rtol": rtol,
        "baseline_peak_acc_z": ref_peak,
        "baseline_window_s": window,
        "baseline_window_seconds": elapsed,
        "baseline_extrapolated": window < duration,
    }


# --------------------------------------------------------------------------------------------
# case 2


def _full_order_cost(problem, full_plant, gains) -> tuple[float, Callable[[], float]]:
    """The cost on the full-order sampled closed loop through ``control.forced_response``."""
    import control as ct

    controller = problem.controller(gains)
    if controller.actuator_time_constant or controller.force_limit:
        raise NotImplementedError("the benchmark's baseline has no actuator lag or saturation")
    ac, bc, cc, dc = (np.atleast_2d(np.asarray(m, float)) for m in controller.discretize(0.001))
    p = full_plant
    n_c = ac.shape[0]
    c_m, d_m = p.c[:2], p.d_eta[:2]
    a = np.block([[p.a + p.b_u @ dc @ c_m, p.b_u @ cc], [bc @ c_m, ac.reshape(n_c, n_c)]])
    b = np.vstack([p.b_eta + p.b_u @ dc @ d_m, bc @ d_m])
    c = np.hstack([c_m, np.zeros((2, n_c))])
    sys = ct.ss(a, b, c, d_m, p.dt)
    timepts = np.arange(problem.eta.shape[1]) * p.dt
    row = 0 if problem.channel == "u1" else 1

    def cost() -> float:
        resp = ct.forced_response(sys, timepts, problem.eta)
        e = -np.asarray(resp.outputs)[row]
        return float(np.max(np.abs(e)) + np.sum(np.abs(e)) * p.dt)

    return cost(), cost


def _case_ga_evaluation(params, quick: bool) -> dict[str, Any]:
    from threadpoolctl import threadpool_limits

    from .controllers import PIDGains
    from .excitation import surface_irregularity
    from .model import build_model
    from .tuning.problem import reduced_plant
    from .tuning.tune import TuneSettings, _wheel_midpoints, build_problem

    settings = TuneSettings(duration=1.0 if quick else 3.0)
    model = build_model(params)
    eta = _wheel_midpoints(
        model, surface_irregularity(), settings.speed, settings.sample_time, settings.duration
    )
    gains = PIDGains(kp=1e6, ki=1e6, kd=3e4)  # mid-range, stable gains of the paper's bounds
    with threadpool_limits(1):
        plant = reduced_plant(model, dt=settings.sample_time, f_max=settings.f_max)
        problem = build_problem(plant, eta, "u1", None, settings)
        problem.cost_of(gains)  # compile
        seconds, value = _best_time(lambda: problem.cost_of(gains), 20 if quick else 200)
        full = reduced_plant(model, dt=settings.sample_time, f_max=None)
    reference, baseline_cost = _full_order_cost(problem, full, gains)
    baseline, _ = _best_time(baseline_cost, 1 if quick else 3)
    return {
        "name": "ga_evaluation",
        **_timing(seconds, baseline, abs(value - reference) / abs(reference)),
        "cost": value,
        "baseline_cost": reference,
        "reduced_states": int(plant.a.shape[0]),
        "full_states": int(full.a.shape[0]),
        "samples": int(eta.shape[1]),
        "gains": dataclasses.asdict(gains),
        "baseline": "control.forced_response of the full-order sampled closed loop",
    }


# --------------------------------------------------------------------------------------------
# case 3


def _case_paper_ga(params, quick: bool, workers: int, scheduler: Any) -> dict[str, Any]:
    from .tuning import GASettings
    from .tuning.tune import TuneSettings, tune

    if quick:
        settings = TuneSettings(
            duration=1.0,
            ga=GASettings(population_size=8, generations=3, mutation="adaptive_feasible"),
        )
    else:
        settings = TuneSettings()  # the paper's Table 1: population 20, 100 generations
    warm = GASettings(population_size=4, generations=1, mutation="adaptive_feasible")
    tune(params, settings=TuneSettings(duration=0.2, ga=warm), check=False)  # compile
    _log("case 3: the paper's GA, serial")
    start = time.perf_counter()
    serial = tune(params, settings=settings, seed=0, workers=1)
    serial_s = time.perf_counter() - start
    where = {"scheduler": scheduler} if scheduler else {"workers": workers}
    _log(f"case 3: the paper's GA, {'Dask' if scheduler else f'{workers} workers'}")
    start = time.perf_counter()
    parallel = tune(params, settings=settings, seed=0, **where)
    parallel_s = time.perf_counter() - start
    same = all(serial.channels[c].gains == parallel.channels[c].gains for c in serial.channels)
    cost_gap = max(
        abs(serial.channels[c].cost - parallel.channels[c].cost) / abs(serial.channels[c].cost)
        for c in serial.channels
    )
    evaluations = sum(ch.ga.n_evaluations for ch in serial.channels.values())
    return {
        "name": "paper_ga",
        **_timing(parallel_s, serial_s, 0.0 if same else cost_gap),
        "workers": "dask" if scheduler else workers,
        "identical": same,
        "evaluations": evaluations,
        "population": settings.ga.population_size,
        "generations": settings.ga.generations,
        "nonlinear_check": True,
        "baseline": "the same GA, serial",
    }


def _case_engineering_ga(params, quick: bool, workers: int, scheduler: Any) -> dict[str, Any]:
    from .model import build_model
    from .ridecost import reference_ride_cost
    from .tuning import GASettings
    from .tuning.engineering import (
        INFEASIBLE,
        UNSTABLE,
        EngineeringProblem,
        EngineeringSettings,
        design_plant,
        tune_engineering,
    )

    settings = EngineeringSettings()  # the design's defaults; a small GA in quick mode
    if quick:
        ga = GASettings(
            population_size=6, generations=3, mutation="adaptive_feasible", penalty=INFEASIBLE
        )
        settings = EngineeringSettings(ga=ga, refine_evaluations=100)
    where = {"scheduler": scheduler} if scheduler else {"workers": workers}
    _log(f"case 6: the engineering GA, {'Dask' if scheduler else f'{workers} workers'}")
    start = time.perf_counter()
    parallel = tune_engineering(params, settings=settings, seed=0, **where)
    parallel_s = time.perf_counter() - start
    _log("case 6: the engineering GA, serial")
    start = time.perf_counter()
    serial = tune_engineering(params, settings=settings, seed=0, workers=1)
    serial_s = time.perf_counter() - start
    same = all(serial.channels[c].gains == parallel.channels[c].gains for c in serial.channels)
    # accuracy: the fast ride cost of the design and of the best stable candidates of the
    # final population (feasible or not: the cost is defined for every stable loop) against
    # the reference
    model = build_model(params)
    plant, passive = design_plant(model, settings)
    wheels = params.vehicle.wheel_positions
    problem = EngineeringProblem(
        plant, settings, wheel_positions=wheels, channel="u2", passive=passive
    )
    ga = parallel.channels["u2"].ga  # the six genes of both channels
    order = np.argsort(ga.costs)
    picked = [ga.population[i] for i in order if ga.costs[i] < UNSTABLE]  # stable ones
    design = np.log10([getattr(parallel.channels[c].gains, k) for c in ("u1", "u2")
                       for k in ("kp", "ki", "kd")]
                      + [parallel.as_dict()["highpass_hz"]])  # fmt: skip
    picked = [design, *picked][: 2 if quick else 5]  # the refined design first
    errors = []
    for x in picked:
        pair = problem.gains(x[:3]), problem.gains(x[3:6])
        a, b, c, d = problem.closed_loop(*problem.basis_for(10.0 ** x[6]).matrices(*pair))
        fast = problem.ride.evaluate(a, b, c, d)
        ref = reference_ride_cost(
            settings.profile, settings.speeds, a, b, c, d, outputs=problem.ride.outputs,
            wheel_positions=wheels, dt=plant.dt, kinds=problem.ride.kinds,
        )  # fmt: skip
        keep = ref.mean_square > 0.0
        errors.append(float(np.max(np.abs(fast.mean_square[keep] / ref.mean_square[keep] - 1))))
    evaluations = ga.n_evaluations + (
        parallel.refinement.total_evaluations if parallel.refinement else 0
    )
    return {
        "name": "engineering_ga",
        **_timing(parallel_s, serial_s, max(errors) if errors else None),
        "workers": "dask" if scheduler else workers,
        "identical": same,
        "evaluations": evaluations,
        "penalised": {c: ch.ga.n_penalised for c, ch in parallel.channels.items()},
        "population": settings.ga.population_size,
        "generations": settings.ga.generations,
        "candidates_checked": len(errors),
        "feasible": parallel.report["feasible"],
        "baseline": "the same GA, serial; error: fast ride cost vs the brute-force reference",
    }


# --------------------------------------------------------------------------------------------
# case 4


def _case_scaling(params, quick: bool) -> dict[str, Any]:
    import scipy.linalg as sla

    from .excitation import surface_irregularity
    from .model import build_model
    from .simulate import simulate
    from .simulate.core import _prepare, choose_time_step

    counts = (20, 40, 80) if quick else (20, 40, 80, 160, 320)
    duration = 0.05 if quick else 0.5
    excitation = surface_irregularity()
    rows = []
    for n_sleepers in counts:
        p = dataclasses.replace(
            params, track=dataclasses.replace(params.track, n_sleepers=n_sleepers)
        )
        model = build_model(p)
        _log(f"case 4: {n_sleepers} sleepers ({model.n_dof} DOF)")
        simulate(model, excitation, speed=7.5, duration=0.005)
        seconds, _ = _best_time(
            lambda model=model: simulate(model, excitation, speed=7.5, duration=duration),
            1 if quick else 3,
        )
        # baseline: one dense factorised solve per step (LU reused), the least a dense
        # implicit integrator does
        dt = choose_time_step(model, excitation, 7.5)
        prep = _prepare(model)
        keff = (prep.stiffness + 2.0 / dt * prep.damping + 4.0 / dt**2 * prep.mass).toarray()
        factor = sla.lu_factor(keff)
        rhs = np.ones(model.n_dof)
        n_rep = 200 if quick else 2000
        start = time.perf_counter()
        for _ in range(n_rep):
            sla.lu_solve(factor, rhs)
        dense_per_step = (time.perf_counter() - start) / n_rep
        rows.append(
            {
                "n_sleepers": n_sleepers,
                "n_dof": model.n_dof,
                "seconds_per_simulated_s": seconds / duration,
                "dense_solve_seconds_per_simulated_s": dense_per_step / dt,
            }
        )
    n = np.array([r["n_sleepers"] for r in rows], float)
    t = np.array([r["seconds_per_simulated_s"] for r in rows])
    tb = np.array([r["dense_solve_seconds_per_simulated_s"] for r in rows])
    exponent = float(np.polyfit(np.log(n), np.log(t), 1)[0])
    base_exponent = float(np.polyfit(np.log(n), np.log(tb), 1)[0])
    return {
        "name": "scaling",
        **_timing(float(t[-1]), float(tb[-1]), None),
        "scaling_exponent": exponent,
        "baseline_scaling_exponent": base_exponent,
        "simulated_s": duration,
        "points": rows,
        "note": "seconds are per simulated second at the largest sleeper count; error: not "
        "applicable (the baseline is a cost model, one dense LU solve per step)",
        "baseline": "one dense lu_solve of K_eff per step (factorisation excluded)",
    }


# --------------------------------------------------------------------------------------------
# case 5


def _case_frequency(params, quick: bool) -> dict[str, Any]:
    import control as ct

    from .frequency import frequency_response
    from .linear import linearize
    from .model import build_model

    model = build_model(params)
    outputs = ["carbody.acc_z", "carbody.acc_pitch", "carbody.z", "contact1.force"]
    omega = 2 * np.pi * np.geomspace(0.1, 200.0, 10 if quick else 1000)
    frequency_response(model, omega[:2], outputs=outputs)
    seconds, ours = _best_time(
        lambda: frequency_response(model, omega, outputs=outputs), 1 if quick else 3
    )
    sys = linearize(model, outputs=outputs)
    # Each frequency costs the dense solver the same: time every 10th and scale up.
    every = 1 if quick else 10
    subset = omega[::every]
    _log(
        f"case 5: control.frequency_response on the dense {sys.nstates}-state StateSpace, "
        f"{subset.size} frequencies"
    )
    timed, theirs = _best_time(lambda: ct.frequency_response(sys, subset), 1)
    baseline = timed * omega.size / subset.size
    a, b = np.asarray(ours.frdata)[..., ::every], np.asarray(theirs.frdata)
    error = float(np.max(np.abs(a - b)) / np.max(np.abs(b)))
    return {
        "name": "frequency_response",
        **_timing(seconds, baseline, error),
        "n_frequencies": int(omega.size),
        "n_states": int(sys.nstates),
        "shape": [*a.shape[:2], int(omega.size)],
        "baseline_frequencies_timed": int(subset.size),
        "baseline_extrapolated": subset.size < omega.size,
        "baseline": "control.frequency_response of the dense linearised StateSpace",
    }


# --------------------------------------------------------------------------------------------
# memory

_MEMORY_SCRIPT = """
import json, os, resource, sys, threading, time
import numpy as np
import rrvctl
from rrvctl.excitation import RandomProfile
from rrvctl.simulate import simulate
from rrvctl.simulate.core import CHUNK_STEPS, choose_time_step

PAGE = os.sysconf("SC_PAGE_SIZE") / 2**20


def resident():
    with open("/proc/self/statm") as handle:
        return int(handle.read().split()[1]) * PAGE


duration = float(sys.argv[1])
model = rrvctl.build_model(rrvctl.load_preset())
profile = RandomProfile.fra(5, seed=0)
dt = choose_time_step(model, profile, 20.0)
every = max(1, round(1e-3 / dt))
simulate(model, profile, speed=20.0, duration=0.05, output_dt=every * dt)  # compile, warm up
before = resident()
samples = [before]
done = threading.Event()


def sample():
    while not done.is_set():
        samples.append(resident())
        time.sleep(0.005)


watcher = threading.Thread(target=sample)
watcher.start()
start = time.perf_counter()
run = simulate(model, profile, speed=20.0, duration=duration, output_dt=every * dt)
seconds = time.perf_counter() - start
done.set()
watcher.join()
samples.append(resident())
recorded = sum(v.nbytes for v in run.signals.values()) / 2**20
print(json.dumps({"simulated_s": duration, "seconds": seconds, "dt_s": dt,
                  "output_dt_s": every * dt, "records": int(run.time.size),
                  "steps": int(round(duration / dt)), "rss_before_mb": before,
                  "peak_rss_mb": max(samples), "run_mb": max(samples) - before,
                  "process_max_rss_mb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  "recorded_signals_mb": recorded,
                  "wheel_inputs_mb": 4 * 8 * (min(round(duration / dt), CHUNK_STEPS) + 1) / 2**20}))
"""


def _memory(quick: bool) -> dict[str, Any]:
    duration = 5.0 if quick else 60.0
    _log(f"memory: a {duration:g} s FRA class-5 run at 20 m/s in a subprocess")
    out = subprocess.run(
        [sys.executable, "-c", _MEMORY_SCRIPT, str(duration)],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"},
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


# --------------------------------------------------------------------------------------------
# the whole benchmark


def _case_moving(params, quick: bool) -> dict[str, Any]:
    from .excitation import CosineDip, surface_irregularity
    from .model import build_model
    from .simulate import moving_parameters, simulate

    speed, duration = 20.0, (0.3 if quick else 3.0)
    excitation = surface_irregularity()
    window = build_model(params)
    long = build_model(moving_parameters(params, speed=speed, duration=duration))
    common = {"speed": speed, "contact": "nonlinear"}
    simulate(window, excitation, duration=0.01, frame="window", **common)  # compile
    seconds, run = _best_time(
        lambda: simulate(window, excitation, duration=duration, frame="window", **common),
        1 if quick else 3,
    )
    baseline, ref = _best_time(
        lambda: simulate(long, excitation, duration=duration, frame="moving", **common), 1
    )
    names = ("carbody.acc_z", *(f"contact{w}.force" for w in range(1, 5)))
    error = max(abs(run.peak[n] - ref.peak[n]) / ref.peak[n] for n in names)
    fast, fast_duration = 120.0 / 3.6, (0.2 if quick else 2.0)
    fast_model = build_model(moving_parameters(params, speed=fast, duration=fast_duration))
    fast_common = {"speed": fast, "contact": "nonlinear", "frame": "moving"}
    fast_dip = CosineDip(length=2.0, depth=0.002, start=1.0)
    fast_seconds, fast_run = _best_time(
        lambda: simulate(fast_model, fast_dip, duration=fast_duration, **fast_common),
        1 if quick else 2,
    )
    return {
        "name": "moving_vehicle",
        **_timing(seconds, baseline, error, duration),
        "long_track_realtime_factor": fast_duration / fast_seconds,
        "long_track": {
            "speed_m_s": fast,
            "simulated_s": fast_duration,
            "seconds": fast_seconds,
            "n_dof": fast_model.n_dof,
            "n_sleepers": fast_model.params.track.n_sleepers,
            "excitation": fast_dip.describe(),
            "dt_s": float(fast_run.provenance["dt_s"]),
            "dt_rule": fast_run.provenance["dt_rule"],
        },
        "distance_m": speed * duration,
        "dt_s": float(run.provenance["dt_s"]),
        "dt_rule": run.provenance["dt_rule"],
        "n_dof": window.n_dof,
        "baseline_n_dof": long.n_dof,
        "baseline": f"frame='moving' on a {long.params.track.n_sleepers}-sleeper track long "
        "enough for the run",
    }


def run_benchmark(
    *, quick: bool = False, workers: int = 2, scheduler: Any = None, progress: bool = True
) -> dict[str, Any]:
    """Run the seven cases in order and the memory measurement.

    Parameters
    ----------
    quick : bool
        Shorter windows, fewer repeats, a small GA and three sleeper counts (for tests).
    workers : int
        Worker processes of cases 3 and 6.
    scheduler : str or distributed.Client, optional
        Run the parallel GAs of cases 3 and 6 on a Dask cluster instead.
    progress : bool
        Progress lines on stderr.

    Returns
    -------
    dict
        ``{"cases": [...], "memory": {...}, "machine": {...}, "quick": bool, "version"}``; each
        case has ``name``, ``seconds``, ``baseline_seconds``, ``speedup``, ``error``,
        ``targets``, ``met`` and its own figures.
    """
    from .presets import load_preset

    _PROGRESS["on"] = progress
    params = load_preset()
    steps = [
        ("nonlinear_simulation", lambda: _case_simulation(params, quick)),
        ("ga_evaluation", lambda: _case_ga_evaluation(params, quick)),
        ("paper_ga", lambda: _case_paper_ga(params, quick, workers, scheduler)),
        ("scaling", lambda: _case_scaling(params, quick)),
        ("frequency_response", lambda: _case_frequency(params, quick)),
        ("engineering_ga", lambda: _case_engineering_ga(params, quick, workers, scheduler)),
        ("moving_vehicle", lambda: _case_moving(params, quick)),
    ]
    cases = []
    for name, step in steps:
        _log(f"{name} ...")
        start = time.perf_counter()
        case = step()
        case["targets"] = TARGETS[name]
        case["met"] = _targets_met(name, case)
        _log(f"{name}: done in {time.perf_counter() - start:.1f} s")
        cases.append(case)
    memory = _memory(quick)
    cases[0]["peak_memory_60s_mb" if not quick else "peak_memory_mb"] = memory["peak_rss_mb"]
    return {
        "cases": cases,
        "memory": memory,
        "quick": quick,
        "machine": {"cpus": os.cpu_count(), "python": sys.version.split()[0]},
        "version": __version__,
    }


def _fmt(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, bool):
        return str(value)
    value = float(value)
    if value == 0.0:
        return "0"
    return f"{value:.3g}"


def format_table(result: dict[str, Any]) -> str:
    """Human-readable table: each case, its baseline, speed-up, error, target and achieved."""
    lines = [
        f"rrvctl {result['version']} benchmark{' (quick)' if result['quick'] else ''}, "
        f"{result['machine']['cpus']} cores",
        f"{'case':<22}{'seconds':>10}{'baseline':>11}{'speed-up':>10}{'error':>10}  targets",
    ]
    for case in result["cases"]:
        goals = []
        for key, target in case["targets"].items():
            sign = "<=" if key in _UPPER else ">="
            ok = case["met"].get(key)
            mark = "ok" if ok else ("MISSED" if ok is not None else "n/a")
            goals.append(f"{key} {_fmt(case.get(key))} ({sign} {target:g}: {mark})")
        lines.append(
            f"{case['name']:<22}{_fmt(case['seconds']):>10}{_fmt(case['baseline_seconds']):>11}"
            f"{_fmt(case['speedup']):>10}{_fmt(case['error']):>10}  " + "; ".join(goals)
        )
    sim = result["cases"][0]
    if sim.get("baseline_extrapolated"):
        lines.append(
            f"  case 1 baseline: Radau over {sim['baseline_window_s']:.3g} s "
            f"({sim['baseline_window_seconds']:.3g} s wall), extrapolated per simulated second"
        )
    fine = sim["contact_resonance_step"]
    lines.append(
        f"  case 1 at the contact-resonance step ({fine['dt_s']:.3g} s): real-time factor "
        f"{fine['realtime_factor']:.3g}; the automatic step's peaks within "
        f"{fine['max_peak_change']:.2g} of it"
    )
    scaling = result["cases"][3]
    lines.append(
        "  case 4: "
        + ", ".join(
            f"N={p['n_sleepers']}: {p['seconds_per_simulated_s']:.3g} s/s"
            for p in scaling["points"]
        )
    )
    long_track = result["cases"][6]["long_track"]
    lines.append(
        f"  case 7 at {long_track['speed_m_s'] * 3.6:.0f} km/h on a {long_track['n_sleepers']}-"
        f"sleeper track ({long_track['n_dof']} DOF): {long_track['seconds']:.3g} s for "
        f"{long_track['simulated_s']:g} s simulated"
    )
    mem = result["memory"]
    lines.append(
        f"memory: {mem['simulated_s']:g} s random-track run, {mem['steps']} steps, "
        f"{mem['records']} records every {mem['output_dt_s'] * 1e3:.3g} ms: peak RSS "
        f"{mem['peak_rss_mb']:.0f} MB, of which {mem['run_mb']:.0f} MB for the run (recorded "
        f"signals {mem['recorded_signals_mb']:.0f} MB, wheel inputs {mem['wheel_inputs_mb']:.0f} "
        "MB, one chunk of steps at a time)"
    )
    return "\n".join(lines) + "\n"
