# ---
# jupyter:
#   jupytext:
#     formats: ipynb,py:percent
#     text_representation:
#       extension: .py
#       format_name: percent
#       format_version: '1.3'
#       jupytext_version: 1.19.8
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 3. A wheel flat: linear against nonlinear contact
#
# A wheel flat is a short chord ground on the tread by a locked, sliding wheel. As the flat turns
# under the wheel the wheel centre drops, by up to `d = L^2 / (8 R)` (the chord's sagitta) for a
# freshly ground flat and `L^2 / (16 R)` once its edges have worn round, and then hits the rail.
# Here a freshly ground ("new") 60 mm flat on the leading wheel runs at 20 m/s, once with the
# linearised contact (a spring at the static tangent stiffness, which can pull) and once with the
# nonlinear Hertz contact `P = (delta / G)^(3/2)`, which cannot pull and stiffens as it is
# compressed.
#
# Set `RRVCTL_EXAMPLES_QUICK=1` for a shorter run. The first simulation after installing compiles
# the time-step kernels (about 20 s, cached afterwards).

# %%
# %matplotlib inline
import os

import rrvctl
from rrvctl.excitation import WheelFlat
from rrvctl.plots import plot_time_histories
from rrvctl.simulate import simulate_both

QUICK = os.environ.get("RRVCTL_EXAMPLES_QUICK") == "1"

params = rrvctl.load_preset()
model = rrvctl.build_model(params)
flat = WheelFlat(length=0.06, shape="new", wheel_radius=params.vehicle.wheel_radius)
depth = 0.06**2 / (8 * params.vehicle.wheel_radius)  # new flat: the chord's sagitta
static = model.equilibrium.wheel_loads[0]
print(f"flat depth {depth * 1e3:.2f} mm, static wheel load {static / 1e3:.1f} kN")

# %%
duration = 0.08 if QUICK else 0.2
runs = simulate_both(model, flat, speed=20.0, duration=duration)
artists = plot_time_histories(
    {"linear": runs["linear"], "nonlinear": runs["nonlinear"]},
    ["contact1.force", "wheelset1.acc_z", "carbody.acc_z"],
)
artists[0].figure

# %% [markdown]
# ## Loss of contact and peaks
#
# Look at the first milliseconds of the flat. With the Hertz contact the wheel cannot follow the
# flat's drop: the force falls to zero, the wheel leaves the rail for about 1.7 ms, falls under its
# load and lands with an impact several times the static load. The linear contact cannot lose
# contact: it goes into tension (a negative force, physically impossible) and pulls the wheel
# down the flat, so the wheel is driven into the far edge harder and the linear impact is larger.
# The Hertz law also stiffens with load (tangent stiffness grows as `P^(1/3)`), which shortens the
# impact and raises its frequency, but here the loss of contact dominates. With a 2.64 m wheel
# circumference the flat comes round again every 132 ms. The car body, behind two suspension
# stages, hardly notices either.

# %%
nonlinear = runs["nonlinear"]
intervals = nonlinear.contact_loss[0]  # wheel 1; a list of (start, end) [s]
print(f"wheel 1 loses contact {len(intervals)} time(s):")
for start, end in intervals:
    print(f"  {start * 1e3:7.3f} - {end * 1e3:7.3f} ms  ({(end - start) * 1e3:.3f} ms)")

for law, run in runs.items():
    force = run["contact1.force"]
    print(
        f"{law:<9} contact force max {force.max() / 1e3:7.1f} kN "
        f"({force.max() / static:.2f} x static), min {force.min() / 1e3:7.1f} kN; "
        f"peak |wheelset1.acc_z| {run.peak['wheelset1.acc_z']:7.1f} m/s^2, "
        f"|carbody.acc_z| {run.peak['carbody.acc_z']:.3f} m/s^2"
    )
