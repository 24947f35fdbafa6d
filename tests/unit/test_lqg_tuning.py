"""The LQG baseline tuned like the engineering PID: its track model against the closed form,
its genes reaching the design, its cost the PID's judge of its controller, the CLI."""

import json
import math

import numpy as np
import pytest

from rrvctl.baselines import _with_track_model, lqg_suspension
from rrvctl.cli import main
from rrvctl.tuning.engineering import (
    COMFORT_SIGNALS,
    UNSTABLE,
    EngineeringProblem,
    EngineeringSettings,
    design_plant,
    loop_report,
)
from rrvctl.tuning.lqg import LQG_BOUNDS, LQG_FORCE, LQG_GENES, LQGProblem, lqg_design_plant

# a point inside the box, away from its bounds (log10 of LQG_GENES)
X = np.log10([0.8, 0.02, 1e-4, 1.0, 3e5, 1e-4])


@pytest.fixture(scope="module")
def setup(model):
    # the random-track constraints and the margins (the vertical curves, the disk margin and
    # the tolerance set are the PID's, tested with it)
    settings = EngineeringSettings(alignment=None, disk_margin_db=None, structure="lqg")
    plant, passive = design_plant(model, settings)
    problem = EngineeringProblem(
        plant, settings, wheel_positions=model.params.vehicle.wheel_positions, channel="u2",
        passive=passive,
    )  # fmt: skip
    lqg = LQGProblem(problem, lqg_design_plant(model, plant))
    return settings, plant, passive, lqg


def test_the_track_model_is_a_unit_low_pass_ahead_of_the_plant(setup):
    """Each irregularity of the augmented design model is ``(1 - phi) / (z - phi)`` of its
    input, ``phi = exp(-2 pi f_c dt)``, ahead of the plant's own irregularity response; the
    commands reach the outputs as before."""
    _, _, _, lqg = setup
    plant = lqg.design
    f_c = 0.7
    a, b, c, d = _with_track_model(plant, f_c)
    irr, com = plant.input_slice("irregularity"), plant.input_slice("command")
    phi = math.exp(-2 * math.pi * f_c * plant.dt)
    n = a.shape[0]
    for f in (0.0, 0.3, 2.0, 11.0):
        z = np.exp(2j * np.pi * f * plant.dt)
        aug = c @ np.linalg.solve(z * np.eye(n) - a, b) + d
        own = plant.c @ np.linalg.solve(z * np.eye(plant.n_states) - plant.a, plant.b) + plant.d
        scale = np.max(np.abs(own[:, irr]))
        np.testing.assert_allclose(
            aug[:, irr], own[:, irr] * (1 - phi) / (z - phi), rtol=0, atol=1e-9 * scale
        )
        np.testing.assert_allclose(
            aug[:, com], own[:, com], rtol=0, atol=1e-9 * np.max(np.abs(own[:, com]))
        )


def test_bias_states_make_the_lqg_blind_to_a_constant_accelerometer_offset(setup):
    """With the accelerometers' biases in the filter's model, the controller's DC gain from
    each accelerometer to the commands is zero (a constant reading is learnt as offset), so an
    offset holds no steady force; without them it is tens of kN per m/s^2."""
    _, _, _, lqg = setup
    acc = [0, 1]  # MEASUREMENTS: the accelerometers first

    def dc_gain(ctrl):
        sys = ctrl.system
        return sys.C @ np.linalg.solve(np.eye(sys.nstates) - sys.A, sys.B) + sys.D

    kw = {"track_corner_hz": 0.5, "recovery": 1e5}
    blind = dc_gain(lqg_suspension(lqg.design, bias_drift=1e-4, **kw))
    naive = dc_gain(lqg_suspension(lqg.design, **kw))
    assert np.max(np.abs(naive[:, acc])) > 1e4  # N per m/s^2
    assert np.max(np.abs(blind[:, acc])) < 1e-6 * np.max(np.abs(naive[:, acc]))
    # the strokes still count at DC (the filter does not discard them)
    assert np.min(np.abs(blind[:, 2:])) > 0.5 * np.min(np.abs(naive[:, 2:]))


def test_the_genes_reach_the_lqg_design(setup):
    """Bryson's weights of the first two genes (the commands at :data:`LQG_FORCE`), the filter's
    track noise and corner, the recovery: each where :func:`lqg_suspension` uses it, so the
    searched controller is the one designed by hand from the same numbers."""
    _, _, _, lqg = setup
    g = lqg.genes(X)
    assert list(g) == list(LQG_GENES)
    ctrl = lqg.controller(X)
    desc = ctrl.description
    assert desc["q_weights"]["carbody.acc_front"] == pytest.approx(1 / 0.8**2, rel=1e-12)
    assert desc["q_weights"]["secondary2.stroke"] == pytest.approx(1 / 0.02**2, rel=1e-12)
    assert desc["r_weight"] == pytest.approx(1 / LQG_FORCE**2, rel=1e-12)
    assert desc["track_noise_m"] == pytest.approx(1e-4, rel=1e-12)
    assert desc["track_corner_hz"] == pytest.approx(1.0, rel=1e-12)
    assert desc["recovery_N"] == pytest.approx(3e5, rel=1e-12)
    assert desc["bias_drift_m_per_s2"] == pytest.approx(1e-4, rel=1e-12)
    by_hand = lqg_suspension(
        lqg.design, q_weights=desc["q_weights"], r_weight=1 / LQG_FORCE**2, track_noise=1e-4,
        track_corner_hz=1.0, recovery=3e5, bias_drift=1e-4,
        measurement_noise=[0.01, 0.01, 5e-5, 5e-5],  # the settings' sensor noise
    )  # fmt: skip
    # the Riccati equations amplify the last bits of the weights (1e-16 -> 1e-7): equal to a
    # tolerance that any other weight or noise level exceeds by orders of magnitude
    np.testing.assert_allclose(ctrl.system.D, by_hand.system.D, rtol=1e-5)
    # the four wheels' track states and the two accelerometers' biases
    assert ctrl.system.nstates == lqg.design.n_states + 4 + 2
    lo, hi = lqg.box()
    np.testing.assert_allclose(lo, np.log10(LQG_BOUNDS[0]))
    assert np.all((X > lo + 1) & (X < hi - 0.3))


def test_the_lqg_cost_is_the_pid_judge_of_its_controller(setup, model):
    """The LQG's cost is the engineering problem's evaluation of its controller: the same
    comfort ratio, stroke, force and feasibility as :func:`loop_report` of that controller."""
    settings, plant, passive, lqg = setup
    ev = lqg.evaluate(X)
    report = loop_report(
        plant, lqg.controller(X), settings=settings,
        wheel_positions=model.params.vehicle.wheel_positions, passive=passive,
    )  # fmt: skip
    assert ev.active_wb is not None, ev.violations  # the point reaches the ride (margins met)
    ratio = np.max(
        [
            np.asarray(report["comfort"]["active"][n]) / np.asarray(report["comfort"]["passive"][n])
            for n in COMFORT_SIGNALS
        ],
        axis=0,
    )
    np.testing.assert_allclose(ev.ratio, ratio, rtol=1e-8)
    np.testing.assert_allclose(ev.stroke_3sigma, report["stroke_3sigma_m"], rtol=1e-8)
    np.testing.assert_allclose(ev.force_peak, report["force_peak_n"], rtol=1e-8)
    assert ev.feasible == report["feasible"]
    if ev.feasible:
        assert lqg(X) == pytest.approx(float(np.max(ratio)), rel=1e-8)


def test_an_lqg_with_no_design_is_penalised_not_raised(setup):
    """A point whose Riccati equation fails costs twice the unstable offset (the GA goes on)."""
    _, _, _, lqg = setup

    class Broken(LQGProblem):
        def controller(self, x):
            from rrvctl.exceptions import RrvctlError

            raise RrvctlError("no stabilising solution")

    broken = Broken(lqg.problem, lqg.design)
    assert broken(X) == 2 * UNSTABLE


def test_cli_tune_lqg_json_and_text(capsys, tmp_path):
    """``rrvctl tune --structure lqg``: the genes under ``lqg``, the loop's keys as the PID's,
    the law named in the text's first line, and the file read back by ``rrvctl bode --gains``."""
    ga = ["--population", "8", "--generations", "2", "--refine-evaluations", "10"]
    code = main(["tune", *ga, "--structure", "lqg", "--json"])
    out, err = capsys.readouterr()
    assert code in (0, 3), err  # an 8 x 2 GA need not meet every constraint
    out_json = tmp_path / "lqg.json"
    out_json.write_text(out)
    p = json.loads(out)
    assert p["settings"]["structure"] == "lqg" and p["channels"] == {}
    assert set(p["lqg"]["genes"]) == set(LQG_GENES)
    assert set(p["lqg"]["bound_distance_decades"]) == set(LQG_GENES)
    assert {"margins", "disk_margin", "tolerance_worst", "vertical_curves", "checks"} <= set(p)
    assert p["lqg"]["design_states"] == len(p["controller_ss"]["A"])
    from rrvctl.cli.tune import _text

    first, *rest = _text(p, result=None).splitlines()
    assert ": LQG weights (Kalman filter + LQR on the sampled plant) tuned by the GA" in first
    text = "\n".join(rest)
    assert "acceptable acceleration" in text and "track model" in text
    assert "sensor noise" in text and "accelerometer bias" in text
    code = main([
        "bode", "--input", "track.profile", "--output", "carbody.acc_z", "--n", "20",
        "--control", "pid", "--gains", str(out_json), "--json",
    ])  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    loop = json.loads(out)["loop"]
    # the loop that runs is the tuned LQG's: its margins those of the tune's report
    for ch in ("u1", "u2"):
        assert loop["margins"][ch]["gain_margin_db"] == pytest.approx(
            p["margins"][ch]["gain_margin_db"], rel=1e-6
        )
