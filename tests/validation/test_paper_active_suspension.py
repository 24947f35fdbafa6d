"""The paper's active-suspension result (Section 6.2, Table 2, Table 3, Figs. 12-14).

Paper, at V = 27 km/h on the surface irregularity: PID reduces the peak vertical and pitch
car-body accelerations by 58 % and 73 %; settling into +-0.02 m/s^2 and +-0.002 rad/s^2 takes
0.053 s / 0.051 s active against 1.3 s / 2.9 s passive; Table 3 (its two value columns
swapped, as the text's 58 % vertical and 73 % pitch at V show): vertical 65 / 58 / 53 % and
pitch 78 / 73 / 71 % at 0.8V / V / 1.2V.

Obtained on the estimated road-rail preset with the paper's GA (Table 1 settings, seed 0),
linear and nonlinear side by side (they agree to 0.01 %: no loss of contact on this input):
vertical 90 / 88 / 86 %, pitch 71 / 61 / 58 % at 0.8V / V / 1.2V; passive settling 1.8 s / 2.2 s.
The trend of Table 3 - the reduction falls as the speed rises - is reproduced; the magnitudes
are not, for reasons the paper leaves open: its vehicle data (our preset is an estimate), its
irregularity (ours a 1 m, 5 mm cosine dip) and its actuator model. With an ideal actuator and a
cost on displacement only, the GA drives Kp and Kd to the upper bounds of the search (1e8 N/m,
1e6 N s/m): stiffer is always better, so the paper's interior optimum (Table 2) cannot be
reproduced, and the paper's own gains destabilise the bounce loop of this vehicle.

The full GA (2 x 1 920 evaluations) runs in the slow step of CI.
"""

import pytest

from rrvctl.excitation import surface_irregularity
from rrvctl.model import build_model
from rrvctl.tuning.tune import evaluate_controller, tune

PAPER = {0.8: (65.0, 78.0), 1.0: (58.0, 73.0), 1.2: (53.0, 71.0)}


@pytest.mark.slow
def test_active_against_passive_at_three_speeds(params):
    result = tune(params, seed=0, workers=2, check=False)
    assert result.stability.kind in ("stable", "marginal")
    assert {p.label for p in result.stability.marginal} <= {"track.rail"}
    model = build_model(params)
    reductions = {}
    for factor in PAPER:
        runs = evaluate_controller(
            model,
            result.controller,
            excitation=surface_irregularity(),
            speed=7.5 * factor,
            duration=3.0,
        )
        lin, non = runs["linear"].reduction_pct(), runs["nonlinear"].reduction_pct()
        for name in lin:
            assert non[name] == pytest.approx(lin[name], abs=0.5)
        assert (
            runs["nonlinear"].active.success
            and runs["nonlinear"].active.contact_loss_s == [0.0] * 4
        )
        reductions[factor] = (lin["carbody.acc_z"], lin["carbody.acc_pitch"])
        settle = runs["linear"].settling_time_s()
        assert settle["active"]["carbody.acc_z"] < settle["passive"]["carbody.acc_z"]
    # Table 3's trend: both reductions fall as the speed rises
    assert reductions[0.8][0] > reductions[1.0][0] > reductions[1.2][0]
    assert reductions[0.8][1] > reductions[1.0][1] > reductions[1.2][1]
    # and the active suspension helps a lot at every speed (the paper: more than 50 %)
    assert all(v > 50.0 for pair in reductions.values() for v in pair)
