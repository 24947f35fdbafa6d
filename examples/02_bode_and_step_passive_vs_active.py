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
# # 2. Passive against active: Bode plots, loop margins, step responses, poles
#
# The active secondary suspension puts two actuators between the car body and the bogies; the
# controller's two channels are `u1` (bounce: front and rear together) and `u2` (pitch: in
# opposition). Here we compare the passive vehicle with a skyhook damper and a mild PID on the
# car-body displacement, all on the linearised coupled model:
#
# - the closed-loop frequency response from the track profile (seen by the four wheels with the
#   wheelbase delays of a vehicle at 7.5 m/s) to the car-body vertical acceleration, of the
#   sampled loop that runs (the preset's actuator servo and computation delay, 1 ms sampling);
# - gain, phase and delay margins of the PID loops, sampled and (the paper's view) ideal;
# - the car-body response to a unit step of the rail level;
# - the closed-loop poles.
#
# Set `RRVCTL_EXAMPLES_QUICK=1` for a coarser frequency grid and shorter step responses.

# %%
# %matplotlib inline
import os

import numpy as np

import rrvctl
from rrvctl.analysis import (
    closed_loop_frequency_response,
    continuous_loop_margins,
    loop_margins,
    step_analysis,
)
from rrvctl.controllers import PIDSuspension, Skyhook, closed_loop
from rrvctl.plots import plot_bode

QUICK = os.environ.get("RRVCTL_EXAMPLES_QUICK") == "1"

params = rrvctl.load_preset()
model = rrvctl.build_model(params)

controllers = {
    "passive": None,
    "skyhook": Skyhook(3e4, 1e5),  # sky-hook damping of bounce [N s/m] and pitch [N m s/rad]
    # (Kp, Ki, Kd) of u1 and of u2: mild gains, well inside the GA's search box
    "PID": PIDSuspension.from_gains((1e6, 1e5, 3e4), (1e6, 1e5, 3e4)),
}
pid = controllers["PID"]

# %% [markdown]
# ## Closed-loop Bode plot, track profile to car-body acceleration
#
# Look at the car-body resonance near 1.1 Hz: the skyhook damps it away, the PID on the absolute
# displacement holds the car body still at low frequency (a displacement transmissibility well
# below 1). Above 10 Hz the three curves merge: the wheelset-on-track resonance near 45 Hz is out
# of the controller's reach. The ripples are the wheelbase
# filtering: at some frequencies the profile seen by the leading and trailing wheels cancels.

# %%
freq_hz = np.geomspace(0.1, 100, 200 if QUICK else 800)
omega = 2 * np.pi * freq_hz
responses = {
    label: closed_loop_frequency_response(
        model, controller, omega, outputs=["carbody.acc_z"], speed=7.5
    )[:, 0]
    for label, controller in controllers.items()
}
artists = plot_bode(
    freq_hz,
    responses,
    title="track profile -> carbody.acc_z at 7.5 m/s",
    ylabel="|a / z| [1/s^2]",
)
artists[0].figure

# %%
# displacement transmissibility |a| / (omega^2 |profile|) in the car-body band
body = freq_hz < 5
for label, h in responses.items():
    t = np.abs(h[body]) / omega[body] ** 2
    k = np.argmax(t)
    print(f"{label:<8} transmissibility peak {t[k]:5.2f} at {freq_hz[body][k]:5.2f} Hz")

# %% [markdown]
# ## Loop margins of the PID
#
# Each channel's loop is broken at its command, the other channel closed: gain margin, phase
# margin, delay margin and sensitivity peak of the sampled loop that runs (the preset's 10 Hz
# servo, one sample of computation delay, zero-order hold, the digital PID). The curves above
# are that loop too. The paper's view, the continuous loop with an ideal actuator, is
# `continuous_loop_margins` (and `closed_loop_frequency_response(..., ideal=True)`): its gain
# margin is infinite, which no built loop has.

# %%
margins = loop_margins(model, pid)
for channel, m in margins.items():
    print(
        f"{channel}: gain margin {m['gain_margin_db']:.3g} dB, phase margin "
        f"{m['phase_margin_deg']:.1f} deg, delay margin {1e3 * m['delay_margin_s']:.3g} ms, "
        f"crossover {m['gain_crossover_hz']:.2f} Hz"
    )
ideal = continuous_loop_margins(model, pid)
for channel, m in ideal.items():
    print(
        f"{channel} (paper's ideal loop): gain margin {m['gain_margin']:.3g}, phase margin "
        f"{m['phase_margin_deg']:.1f} deg, crossover {m['crossover_hz']:.2f} Hz"
    )

# %% [markdown]
# ## Step responses
#
# A unit step of the rail level under all four wheels. The passive and skyhook car bodies follow
# the lift (final value 1); the PID on the absolute car-body height pulls it back towards 0, so
# its settling time is measured against an absolute band (see `StepAnalysis`).

# %%
duration = 4.0 if QUICK else 10.0
steps = {
    label: step_analysis(model, controller, duration=duration)
    for label, controller in controllers.items()
}
for label, step in steps.items():
    info = ", ".join(f"{key} {value:.3g}" for key, value in step.info.items())
    print(f"{label:<8} {info}")

# %%
from matplotlib.figure import Figure

fig = Figure(figsize=(7.5, 3.5), layout="constrained")
ax = fig.subplots()
for label, step in steps.items():
    ax.plot(step.time, step.response, label=label)
ax.set_xlabel("time [s]")
ax.set_ylabel("carbody.z per metre of step [-]")
ax.grid(alpha=0.3)
ax.legend()
fig

# %% [markdown]
# ## Closed-loop poles
#
# `closed_loop` connects the controller to a linearisation that carries the measurements it
# needs (`pid.measurements`). The least damped poles are the rail's undamped pinned-pinned
# modes (the rail has no damping of its own); the car-body poles are the ones the control moves.

# %%
plant = rrvctl.linearize(model, outputs=[*pid.measurements, "carbody.acc_z"])
loop = closed_loop(plant, pid)
poles = np.linalg.eigvals(loop.A)
poles = poles[poles.imag >= 0]
zeta = -poles.real / np.abs(poles)
# the undamped rail modes sit on the imaginary axis, up to rounding
print(f"{loop.nstates} states, max real part {poles.real.max():.3g} 1/s")
print(f"{'freq [Hz]':>10}{'damping':>10}")
for p, z in sorted(zip(poles, zeta, strict=True), key=lambda pz: pz[1])[:6]:
    print(f"{abs(p) / (2 * np.pi):>10.2f}{z:>10.4f}")

# %%
low = np.abs(poles) < 2 * np.pi * 15
print("closed-loop poles below 15 Hz (the vehicle body modes):")
for p in sorted(poles[low], key=abs):
    print(f"  {abs(p) / (2 * np.pi):6.2f} Hz, damping {-p.real / abs(p):.3f}")
