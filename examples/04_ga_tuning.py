# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 4. Tuning the PID gains with a genetic algorithm
#
# The paper tunes the gains `(Kp, Ki, Kd)` of each channel with MATLAB's `ga`: 20 individuals,
# 100 generations, adaptive-feasible mutation (the default `TuneSettings`), minimising
# `CF = MO + ∫|e| dt`, the maximum overshoot plus the integrated absolute car-body displacement
# (bounce for `u1`, then pitch for `u2` with the tuned `u1` in the loop) over the paper's surface
# irregularity at 7.5 m/s. Each evaluation is a ~2 ms closed-loop run of a modal reduction of the
# coupled model; the best gains are then checked on the full linear and nonlinear models.
#
# Two things to know before reading the numbers (see `docs/active-suspension.md`):
#
# - With an ideal actuator and a cost on displacement only, stiffer control is always better, so
#   the GA drives `Kp` and `Kd` to the upper bounds of the search (1e8 N/m, 1e6 N s/m). The
#   interior optimum of the paper's Table 2 cannot come out of the problem as stated.
# - The paper's own Table 2 gains destabilise the estimated vehicle (a 4.2 Hz bounce pole pair in
#   the right half plane); the last cell checks this.
#
# The full run makes 1 920 evaluations per channel; `RRVCTL_EXAMPLES_QUICK=1` runs 8 individuals
# for 4 generations instead (and will not reach the bounds).

# %%
# %matplotlib inline
import os

import numpy as np
from matplotlib.figure import Figure

import rrvctl
from rrvctl.excitation import surface_irregularity
from rrvctl.plots import plot_time_histories
from rrvctl.simulate import simulate_both
from rrvctl.tuning.ga import GASettings
from rrvctl.tuning.tune import TuneSettings, tune

QUICK = os.environ.get("RRVCTL_EXAMPLES_QUICK") == "1"

params = rrvctl.load_preset()
if QUICK:
    settings = TuneSettings(
        ga=GASettings(population_size=8, generations=4, mutation="adaptive_feasible")
    )
else:
    settings = TuneSettings()  # the paper's Table 1: 20 individuals, 100 generations
print(settings.ga)

# %%
result = tune(params, settings=settings, seed=0, workers=1)

for name, channel in result.channels.items():
    print(f"{name}: {channel.summary()}")
print(f"upper bounds of the search: {settings.upper}")

# %% [markdown]
# ## Convergence
#
# The best cost after each generation (non-increasing: the elite individual is kept).

# %%
fig = Figure(figsize=(7.5, 3.2), layout="constrained")
ax = fig.subplots()
for name, channel in result.channels.items():
    history = channel.ga.history
    ax.semilogy(np.arange(1, len(history) + 1), history, marker="o", label=name)
ax.set_xlabel("generation")
ax.set_ylabel("best cost CF")
ax.grid(True, which="both", alpha=0.3)
ax.legend()
fig

# %% [markdown]
# ## Passive against active
#
# Percent reductions of the peak car-body accelerations on the linear model, and the same check
# on the nonlinear contact.

# %%
summary = result.as_dict()
print("linear model, reduction of the peaks [%]:")
for signal, pct in summary["reduction_pct"].items():
    print(f"  {signal:<18} {pct:6.1f}")
nonlinear_check = summary["nonlinear_check"]
print("nonlinear model, reduction of the peaks [%]:")
for signal, pct in nonlinear_check["reduction_pct"].items():
    print(f"  {signal:<18} {pct:6.1f}")
for side, force in nonlinear_check["actuator_peak_n"].items():
    print(f"peak actuator force, {side}: {force / 1e3:.2f} kN")

# %%
duration = 1.5 if QUICK else 3.0
irregularity = surface_irregularity()
model = rrvctl.build_model(params)
passive = simulate_both(model, irregularity, speed=7.5, duration=duration)
# the paper's formulation runs on its ideal actuator (an ideal force, no servo, no delay);
# without actuator="ideal" the simulator uses the preset's servo, delay and force rating
active = simulate_both(
    model,
    irregularity,
    speed=7.5,
    duration=duration,
    controller=result.controller,
    actuator="ideal",
)
artists = plot_time_histories(
    {"passive": passive["nonlinear"], "active": active["nonlinear"]},
    ["carbody.acc_z", "carbody.acc_pitch", "actuator.front"],
)
artists[0].figure

# %% [markdown]
# ## The paper's Table 2 gains on this vehicle
#
# The estimated vehicle has a heavier car body than the paper's gains tolerate: the bounce loop
# closes with a pole pair in the right half plane.

# %%
from rrvctl.controllers import PAPER_GAINS, PIDSuspension, closed_loop

paper = PIDSuspension.from_gains(**PAPER_GAINS)
loop = closed_loop(rrvctl.linearize(model, outputs=list(paper.measurements)), paper)
stability = rrvctl.classify_stability(loop)
print("paper gains:", dict(PAPER_GAINS))
print("closed loop:", stability.summary())
for p in stability.unstable:
    print(f"unstable pole {p.pole.real:+.3f} {p.pole.imag:+.3f}j 1/s  ({p.freq_hz:.2f} Hz)")
