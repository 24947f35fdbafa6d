"""The tutorial session (docs/tutorial.md), as one script.

Each ``# --- N`` section is the code block of section N of the tutorial, verbatim; the docs build
(``docs/hooks.py``) fails if a Python block of the tutorial is not found here. Run it from a
scratch directory to re-check the outputs the tutorial shows (about 30 s; it writes
``my_vehicle.toml`` in the current directory)::

    python /path/to/docs/tutorial_session.py
"""

# ruff: noqa: E402 - each section imports what it introduces, as in the tutorial
# --- 1
import numpy as np

import rrvctl

for info in rrvctl.list_presets():
    print(f"{info.name:<36} {info.kind}")
params = rrvctl.load_preset()  # the default, talebitooti2017_road_rail (an estimate)
print(params.name, "on", params.track.n_sleepers, "sleepers")
print(params.vehicle.carbody)
# --- 2
model = rrvctl.build_model(params)  # track="rigid" for the 10-DOF vehicle on rigid rails
print(model.n_dof, "DOF:", model.dof_names[:3], "...", model.dof_names[-1])
eq = model.equilibrium  # Newton on the nonlinear Hertz contact
print("wheel loads [N]:", eq.wheel_loads.round(1))
print(
    f"compression {eq.compression[0] * 1e6:.2f} um, k_H {eq.contact_stiffness[0] / 1e6:.1f} MN/m, "
    f"{eq.iterations} Newton iterations"
)
# --- 3
modes = rrvctl.modal_analysis(model)
for mode in list(modes)[:8]:
    print(f"{mode.label:<18}{mode.freq_hz:9.3f} Hz   damping ratio {mode.damping_ratio:.3f}")
print(modes.find("carbody.pitch").freq_hz)
# --- 4
sys = rrvctl.linearize(model)
print(sys.nstates, "states,", sys.ninputs, "inputs,", sys.noutputs, "outputs")
print(sys.input_labels)
print(sys.output_labels[:6])
small = rrvctl.linearize(
    model, actuators="bounce_pitch", outputs=["carbody.acc_z", "carbody_pitch"]
)
print(small.input_labels[4:], small.output_labels)
# --- 5
from rrvctl.frequency import wheel_delays

freq_hz = np.geomspace(0.1, 100, 400)
omega = 2 * np.pi * freq_hz
resp = rrvctl.frequency_response(
    model, omega, inputs=["track.profile"], outputs=["carbody.acc_z"], speed=7.5
)
print(resp.input_labels, resp.output_labels)
print("delays [s]:", wheel_delays(model, 7.5))
h = np.abs(np.ravel(resp.complex))  # SISO: python-control squeezes the response
transmissibility = h / omega**2  # car-body displacement per metre of profile
k = np.argmax(transmissibility)
print(f"peak {transmissibility[k]:.2f} at {freq_hz[k]:.2f} Hz")
# --- 6
from rrvctl.excitation import surface_irregularity
from rrvctl.simulate import simulate_both

dip = surface_irregularity()
print(dip)
runs = simulate_both(model, dip, speed=7.5, duration=3.0)
for law, run in runs.items():
    print(
        f"{law:<9} peak carbody.acc_z {run.peak['carbody.acc_z']:.4f} m/s^2, "
        f"carbody.acc_pitch {run.peak['carbody.acc_pitch']:.4f} rad/s^2, "
        f"contact1.force {run.peak['contact1.force'] / 1e3:.2f} kN"
    )
print(
    f"time step {runs['nonlinear'].provenance['dt_s']:.2e} s "
    f"({runs['nonlinear'].provenance['dt_rule']}), contact loss",
    runs["nonlinear"].contact_loss_s,
)
# --- 7
from rrvctl.excitation import WheelFlat

flat = WheelFlat(length=0.06, shape="new", wheel_radius=params.vehicle.wheel_radius)
runs = simulate_both(model, flat, speed=20.0, duration=0.2)
for start, end in runs["nonlinear"].contact_loss[0]:
    print(f"wheel 1 out of contact {start * 1e3:.2f} - {end * 1e3:.2f} ms")
for law, run in runs.items():
    force = run["contact1.force"]
    print(
        f"{law:<9} contact1.force max {force.max() / 1e3:6.1f} kN, min {force.min() / 1e3:6.1f} kN"
    )
# --- 8
from rrvctl.tuning.tune import TuneSettings, tune

settings = TuneSettings()  # the paper's Table 1: 20 individuals, 100 generations
result = tune(params, settings=settings, seed=0, workers=2)
for name, channel in result.channels.items():
    print(f"{name}: {channel.summary()}")
print("upper bounds:", settings.upper)
print(f"closed loop: {result.stability.summary()}")
# --- 9
from rrvctl.tuning.tune import evaluate_controller

summary = result.as_dict()
print("linear   ", {k: round(v, 1) for k, v in summary["reduction_pct"].items()})
print("nonlinear", {k: round(v, 1) for k, v in summary["nonlinear_check"]["reduction_pct"].items()})
for factor in (0.8, 1.0, 1.2):
    pa = evaluate_controller(
        model, result.controller, excitation=dip, speed=7.5 * factor, duration=3.0
    )
    pct = pa["nonlinear"].reduction_pct()
    force = pa["nonlinear"].active.peak["actuator.front"]
    print(
        f"{factor:.1f} V: vertical {pct['carbody.acc_z']:.1f} %, "
        f"pitch {pct['carbody.acc_pitch']:.1f} %, peak actuator force {force / 1e3:.2f} kN"
    )
# --- 10
from rrvctl.controllers import Skyhook
from rrvctl.excitation import RandomProfile
from rrvctl.stochastic import montecarlo, spectral_response

track = RandomProfile.german("low")
controllers = {"passive": None, "pid": result.controller, "skyhook": Skyhook(3e4, 1e5)}
for label, controller in controllers.items():
    # the paper's loop (ideal actuator); without ideal=True the sampled loop on the preset's
    # servo and delay, where the paper-tuned PID is unstable and refused
    m = spectral_response(model, track, 15.0, controller=controller, ideal=True).metrics()
    print(
        f"{label:<8} r.m.s. {m.rms:.4f} m/s^2, Wk {m.weighted_rms:.4f} m/s^2, "
        f"Sperling Wz {m.sperling_wz:.2f}"
    )
runs = montecarlo(model, track, 15.0, seeds=3, duration=20.0)  # nonlinear contact
print(
    f"Monte Carlo, passive, 3 x 20 s: Wk {runs.mean.weighted_rms:.4f} "
    f"+- {runs.std.weighted_rms:.4f} m/s^2, contact loss {runs.contact_loss_total_s} s"
)
# --- 11
import importlib.resources
from pathlib import Path

shipped = importlib.resources.files("rrvctl") / "presets" / "talebitooti2017_road_rail.toml"
text = shipped.read_text(encoding="utf-8")
mine = (
    text.replace('name = "talebitooti2017_road_rail"', 'name = "my_vehicle"')
    .replace("mass = 10000.0", "mass = 13000.0")  # the car body
    .replace("stiffness = 2.8e5", "stiffness = 2.24e5")  # the secondary springs
)
path = Path("my_vehicle.toml")
path.write_text(mine, encoding="utf-8")
mine_params = rrvctl.load_preset(str(path))  # the CLI's --preset takes the same path
print(mine_params.name, mine_params.vehicle.carbody.mass, mine_params.vehicle.secondary.stiffness)
mine_modes = rrvctl.modal_analysis(rrvctl.build_model(mine_params))
print(f"car-body bounce {mine_modes.find('carbody.bounce').freq_hz:.3f} Hz")
# --- 12
path.write_text(mine.replace("mass = 13000.0", "mass = -13000.0"), encoding="utf-8")
try:
    rrvctl.load_preset(str(path))
except rrvctl.ParameterError as error:
    print("ParameterError:", error)
path.write_text(mine.replace("[vehicle]", "[vehicle]\nwheel_radiu = 0.4"), encoding="utf-8")
try:
    rrvctl.load_preset(str(path))
except rrvctl.ParameterError as error:
    print("ParameterError:", error)
