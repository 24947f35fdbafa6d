"""Crossover-fraction and seed studies of the GA tuning, and the comfort/force Pareto front.

Tiny GA settings (population 8, 2-4 generations): the tests check the bookkeeping, not the
paper's numbers (those need Table 1's 20 x 100 runs).
"""

import json
from dataclasses import replace

import numpy as np
import pytest
from threadpoolctl import threadpool_limits

from rrvctl.controllers import PIDGains
from rrvctl.exceptions import ParameterError
from rrvctl.tuning import GASettings
from rrvctl.tuning.ga import run_nsga2
from rrvctl.tuning.problem import PLANT_OUTPUTS
from rrvctl.tuning.result import _channel_seeds
from rrvctl.tuning.studies import (
    DEFAULT_FRACTIONS,
    ComfortForceObjectives,
    CrossoverStudy,
    ParetoFront,
    SeedStudy,
    Spread,
    crossover_study,
    pareto_front,
    seed_study,
)
from rrvctl.tuning.tune import TuneSettings, _plant_and_inputs, build_problem, tune

TINY = TuneSettings(ga=GASettings(population_size=8, generations=3, mutation="adaptive_feasible"))
FRACTIONS = (0.4, 0.8)
SEEDS = (0, 1)


@pytest.fixture(scope="module")
def crossover_u2(params):
    return crossover_study(params, channel="u2", fractions=FRACTIONS, seeds=SEEDS, settings=TINY)


@pytest.fixture(scope="module")
def seeds_both(params):
    return seed_study(params, seeds=SEEDS, settings=TINY)


@pytest.fixture(scope="module")
def front(params):
    return pareto_front(params, channel="u1", population_size=8, generations=3, settings=TINY)


@pytest.fixture(scope="module")
def u2_problem(params, seeds_both):
    """The u2 tuning problem with seed 0's u1 gains held, built by hand as tune builds it (one
    BLAS thread, as the studies)."""
    from rrvctl.excitation import surface_irregularity
    from rrvctl.model import build_model

    with threadpool_limits(1):
        plant, eta = _plant_and_inputs(build_model(params), surface_irregularity(), TINY)
    return build_problem(plant, eta, "u2", seeds_both.gains("u1")[0], TINY)


@pytest.fixture(scope="module")
def front_u2(params, u2_problem):
    """A u2 front with the u1 gains of ``u2_problem`` held and seed 1 (not the default 0)."""
    return pareto_front(
        params,
        channel="u2",
        population_size=8,
        generations=3,
        seed=1,
        settings=TINY,
        fixed=u2_problem.fixed,
    )


def test_crossover_study_shapes_and_json(crossover_u2):
    study = crossover_u2
    assert isinstance(study, CrossoverStudy)
    assert study.fractions == FRACTIONS and study.seeds == SEEDS
    assert study.costs.shape == (2, 2)
    assert study.median.shape == study.minimum.shape == study.maximum.shape == (2,)
    assert study.best_fraction in FRACTIONS
    assert isinstance(study.held, PIDGains)  # u2 is tuned with u1 held
    data = json.loads(json.dumps(study.as_dict()))
    assert data["preset"] == "talebitooti2017_road_rail"
    assert data["track_preset"] == "zhai2004_ballasted_track"
    assert {
        "channel",
        "fractions",
        "seeds",
        "cost",
        "median",
        "min",
        "max",
        "best_fraction",
        "spread",
        "gains",
        "n_evaluations",
        "history",
        "held",
        "settings",
        "preset",
        "version",
    } <= set(data)
    assert np.shape(data["cost"]) == (2, 2)
    assert np.shape(data["history"]) == (2, 2, 3)
    assert set(data["gains"][0][0]) == {"kp", "ki", "kd"}
    # population 8, 1 elite: crossover children round(f * 7) = 3 and 6, the total is the same
    assert data["n_evaluations"] == [[8 + 3 * 7] * 2] * 2
    # runs[i][j] is the run at fractions[i] with seeds[j] (u2's GA seed, as tune derives it from
    # the run's seed), every cell, not only runs[0][0]
    for i, fraction in enumerate(FRACTIONS):
        for j, seed in enumerate(SEEDS):
            ga = study.runs[i][j].ga
            assert ga.settings.crossover_fraction == fraction, (i, j)
            assert ga.seed == _channel_seeds(seed)["u2"], (i, j)


def test_crossover_study_statistics_match_the_table(crossover_u2):
    study = crossover_u2
    costs = np.array([[run.cost for run in row] for row in study.runs])
    np.testing.assert_array_equal(study.costs, costs)
    np.testing.assert_allclose(study.median, np.median(costs, axis=1), rtol=1e-15, atol=0)
    np.testing.assert_array_equal(study.minimum, costs.min(axis=1))
    np.testing.assert_array_equal(study.maximum, costs.max(axis=1))
    assert study.best_fraction == FRACTIONS[int(np.argmin(np.median(costs, axis=1)))]
    assert np.all(study.minimum <= study.median) and np.all(study.median <= study.maximum)


def test_studies_repeat_the_runs_of_tune(params, crossover_u2, seeds_both):
    """A study's run for seed s is tune(seed=s)'s: the crossover study's held u1 gains (first
    seed, the paper's 0.8) and its u2 run at the paper's 0.4, and the seed study's runs.

    The studies build the reduced plant with one BLAS thread; so must tune here, since a
    different thread count changes the plant at round-off and the GA runs then part ways."""
    with threadpool_limits(1):
        result = tune(params, settings=TINY, seed=SEEDS[0], check=False)
    u1, u2 = result.channels["u1"], result.channels["u2"]
    assert u1.ga.settings.crossover_fraction == 0.8 and u2.ga.settings.crossover_fraction == 0.4
    assert crossover_u2.held == u1.gains
    assert crossover_u2.runs[FRACTIONS.index(0.4)][0].gains == u2.gains
    assert crossover_u2.costs[FRACTIONS.index(0.4), 0] == u2.cost
    assert seeds_both.gains("u1")[0] == u1.gains
    assert seeds_both.gains("u2")[0] == u2.gains
    # the cost too: the gains alone can coincide for a u2 run made without the u1 gains held
    assert seeds_both.costs("u1")[0] == u1.cost and seeds_both.costs("u2")[0] == u2.cost
    np.testing.assert_array_equal(seeds_both.channels["u2"][0].ga.history, u2.ga.history)


def test_seed_study_tunes_u2_with_the_seeds_own_u1_gains_held(params):
    """Each seed's u2 run is tune's for that seed, u1 gains held, under a 1 kN force limit.

    Without a limit the bounce and pitch loops of this symmetric vehicle are decoupled, so the
    held u1 gains change the u2 cost at round-off only; the saturation of each actuator's
    command couples them (here it triples the u2 cost of these gains), and the u2 run must be
    the one made with the u1 gains of its own seed (the second seed, not the first)."""
    settings = replace(TINY, force_limit=1000.0)
    study = seed_study(params, seeds=SEEDS, settings=settings)
    with threadpool_limits(1):
        result = tune(params, settings=settings, seed=SEEDS[1], check=False)
    for name in ("u1", "u2"):
        run, ref = study.channels[name][1], result.channels[name]
        assert run.gains == ref.gains and run.cost == ref.cost, name
        np.testing.assert_array_equal(run.ga.history, ref.ga.history)


def test_crossover_study_accepts_fig10_fractions_zero_included(params):
    """Fig. 10's fractions, 0 and 1 included, are accepted and run; the run at 0 (mutation
    children only) is tune's u1 run with its crossover fraction set to 0."""
    study = crossover_study(
        params, channel="u1", fractions=DEFAULT_FRACTIONS, seeds=(0,), settings=TINY
    )
    assert study.fractions == DEFAULT_FRACTIONS == (0.0, 0.2, 0.4, 0.6, 0.8, 1.0)
    fractions = [row[0].ga.settings.crossover_fraction for row in study.runs]
    assert fractions == list(DEFAULT_FRACTIONS)
    at_zero = replace(TINY, crossover_fractions={"u1": 0.0, "u2": 0.4})
    with threadpool_limits(1):
        u1 = tune(params, channels=["u1"], settings=at_zero, seed=0, check=False).channels["u1"]
    assert u1.ga.settings.crossover_fraction == 0.0
    assert study.runs[0][0].gains == u1.gains and study.costs[0, 0] == u1.cost


def test_seed_study_not_sequential_runs_u2_at_its_own_fraction(params):
    """With ``sequential=False`` the u2 runs (u1 passive) are at u2's crossover fraction (0.4,
    not u1's 0.8) and are those of tune(..., sequential=False) with the same seed."""
    settings = replace(TINY, sequential=False)
    assert settings.crossover_fractions == {"u1": 0.8, "u2": 0.4}
    study = seed_study(params, seeds=SEEDS, settings=settings)
    for j, seed in enumerate(SEEDS):
        with threadpool_limits(1):
            result = tune(params, settings=settings, seed=seed, check=False)
        for name, fraction in settings.crossover_fractions.items():
            run, ref = study.channels[name][j], result.channels[name]
            assert run.ga.settings.crossover_fraction == fraction, (name, seed)
            assert ref.ga.settings.crossover_fraction == fraction, (name, seed)
            assert run.gains == ref.gains and run.cost == ref.cost, (name, seed)
            np.testing.assert_array_equal(run.ga.history, ref.ga.history)


def test_seed_study_spread_and_histories(seeds_both):
    study = seeds_both
    assert isinstance(study, SeedStudy)
    assert set(study.channels) == {"u1", "u2"}
    for name in ("u1", "u2"):
        costs = study.costs(name)
        assert costs.shape == (2,)
        spread = study.spread(name)
        assert spread.minimum <= spread.q1 <= spread.median <= spread.q3 <= spread.maximum
        assert spread.iqr == pytest.approx(spread.q3 - spread.q1, rel=1e-15, abs=0)
        assert spread.minimum == costs.min() and spread.maximum == costs.max()
        assert len(study.gains(name)) == 2
        first, second = (run.ga.history for run in study.channels[name])
        assert not np.array_equal(first, second)
    data = json.loads(json.dumps(study.as_dict()))
    assert data["seeds"] == list(SEEDS)
    assert data["track_preset"] == "zhai2004_ballasted_track"
    for channel in data["channels"].values():
        assert {"cost", "spread", "gains", "n_evaluations", "history"} <= set(channel)
        assert {"median", "min", "max", "q1", "q3", "iqr"} == set(channel["spread"])
        assert np.shape(channel["history"]) == (2, 3)


def test_pareto_front_is_non_dominated_and_sorted(front):
    assert isinstance(front, ParetoFront)
    n = front.force.size
    assert n >= 2
    assert front.x.shape == (n, 3) and front.acceleration.shape == (n,) and len(front.gains) == n
    assert front.signal == "carbody.acc_z" and front.held is None
    assert np.all(np.diff(front.force) >= 0)
    assert np.all(np.diff(front.acceleration) <= 0)  # less force, no better comfort
    points = np.column_stack([front.acceleration, front.force])
    for i in range(n):
        for j in range(n):
            dominates = np.all(points[j] <= points[i]) and np.any(points[j] < points[i])
            assert not dominates, (i, j)
    assert np.all(front.force < TINY.ga.penalty)
    assert front.n_evaluations == 8 * (1 + 3)
    data = json.loads(json.dumps(front.as_dict()))
    assert len(data["points"]) == n
    assert set(data["points"][0]) == {"kp", "ki", "kd", "peak_acc", "peak_force_n"}
    assert {"channel", "signal", "n_evaluations", "seed", "held", "settings"} <= set(data)
    assert data["track_preset"] == "zhai2004_ballasted_track"


def test_objectives_definition_and_penalty(front, params):
    """The objectives are the peaks of the reduced closed loop; unstable gains are penalised."""
    from rrvctl.controllers import PAPER_GAINS
    from rrvctl.excitation import surface_irregularity
    from rrvctl.model import build_model
    from rrvctl.tuning.problem import TuningProblem, reduced_plant
    from rrvctl.tuning.tune import _wheel_midpoints

    model = build_model(params)
    with threadpool_limits(1):  # as the studies: BLAS threads only slow these small problems
        plant = reduced_plant(model, dt=1e-3, f_max=100.0)
    problem = TuningProblem(
        plant=plant,
        eta=_wheel_midpoints(model, surface_irregularity(), 7.5, 1e-3, 3.0),
        channel="u1",
    )
    objectives = ComfortForceObjectives(problem)
    gains = front.gains[0]
    out, status = problem.response(gains)
    assert status == 0
    acc, force = objectives(np.log10([gains.kp, gains.ki, gains.kd]))
    assert acc == pytest.approx(front.acceleration[0], rel=1e-12)
    assert acc == pytest.approx(np.max(np.abs(out[2])), rel=1e-12)
    assert force == pytest.approx(np.max(np.abs(out[4:6])), rel=1e-12)
    # the paper's Table 2 gains destabilise this estimated vehicle's bounce loop
    assert objectives.of(PAPER_GAINS["u1"]) == (problem.penalty, problem.penalty)


def test_pareto_front_u2_objectives_are_peak_pitch_and_both_forces(front_u2, u2_problem):
    """With u1 gains held the two actuator forces differ in size: each point's effort is the peak
    of both (front and rear) and its comfort the peak pitch acceleration, of the response
    re-simulated on the hand-built u2 problem."""
    front = front_u2
    assert front.channel == "u2" and front.signal == "carbody.acc_pitch"
    assert front.held == u2_problem.fixed
    assert front.force.size >= 2
    pitch = PLANT_OUTPUTS.index("carbody.acc_pitch")
    forces = [PLANT_OUTPUTS.index("actuator.front"), PLANT_OUTPUTS.index("actuator.rear")]
    rear_larger = 0
    for k, gains in enumerate(front.gains):
        out, status = u2_problem.response(gains)
        assert status == 0
        assert front.acceleration[k] == pytest.approx(np.max(np.abs(out[pitch])), rel=1e-12)
        peaks = np.max(np.abs(out[forces]), axis=1)
        assert front.force[k] == pytest.approx(np.max(peaks), rel=1e-12), k
        rear_larger += bool(peaks[1] > peaks[0] * (1 + 1e-9))
    assert rear_larger  # the rear force sets the effort of some point: it is not left out


def test_pareto_front_is_nsga2_with_the_requested_seed(front_u2, u2_problem):
    """The front for seed 1 records seed 1 and is the non-dominated set of an NSGA-II run made
    by hand with seed 1 on the same objectives (penalised points dropped, sorted by force)."""
    front = front_u2
    assert front.seed == 1
    lower, upper = TINY.bounds()
    with threadpool_limits(1):
        ref = run_nsga2(
            ComfortForceObjectives(u2_problem),
            lower,
            upper,
            population_size=8,
            generations=3,
            seed=1,
            penalty=TINY.ga.penalty,
        )
    assert ref.seed == 1 and front.n_evaluations == ref.n_evaluations
    acc, force = ref.objectives[:, 0], ref.objectives[:, 1]
    keep = (acc < TINY.ga.penalty) & (force < TINY.ga.penalty)
    order = np.lexsort((acc[keep], force[keep]))
    np.testing.assert_array_equal(front.x, ref.x[keep][order])
    np.testing.assert_array_equal(front.acceleration, acc[keep][order])
    np.testing.assert_array_equal(front.force, force[keep][order])


def test_serial_equals_parallel(params, front, seeds_both):
    parallel = pareto_front(
        params, channel="u1", population_size=8, generations=3, settings=TINY, workers=2
    )
    np.testing.assert_array_equal(parallel.x, front.x)
    np.testing.assert_array_equal(parallel.acceleration, front.acceleration)
    np.testing.assert_array_equal(parallel.force, front.force)
    study = seed_study(params, seeds=SEEDS, settings=TINY, workers=2)
    for name in ("u1", "u2"):
        assert study.gains(name) == seeds_both.gains(name)
        for a, b in zip(study.channels[name], seeds_both.channels[name], strict=True):
            np.testing.assert_array_equal(a.ga.history, b.ga.history)


def test_spread_of_a_known_sample():
    spread = Spread.of([4.0, 1.0, 3.0, 2.0])
    assert (spread.minimum, spread.median, spread.maximum) == (1.0, 2.5, 4.0)
    assert (spread.q1, spread.q3, spread.iqr) == (1.75, 3.25, 1.5)


def test_bad_arguments(params):
    with pytest.raises(ParameterError, match=r"`channel` must be one of u1, u2; got 'u3'"):
        crossover_study(params, channel="u3")
    with pytest.raises(ParameterError, match=r"`fractions` must be numbers in \[0, 1\]; got 1.5"):
        crossover_study(params, fractions=(0.2, 1.5))
    with pytest.raises(ParameterError, match=r"`seeds` must be distinct"):
        seed_study(params, seeds=(1, 1))
    with pytest.raises(ParameterError, match=r"`seeds` must hold at least one seed"):
        seed_study(params, seeds=())
    with pytest.raises(ParameterError, match=r"give `workers` or `map`, not both"):
        seed_study(params, seeds=(0,), workers=2, map=map)
    with pytest.raises(ParameterError, match=r"`workers` must be an integer >= 1; got 0"):
        pareto_front(params, workers=0)
    with pytest.raises(ParameterError, match=r"`population_size` must be a multiple of 4"):
        pareto_front(params, population_size=10)
    with pytest.raises(ParameterError, match=r"`settings` must be a TuneSettings"):
        pareto_front(params, settings=GASettings())
