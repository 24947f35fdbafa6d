"""Tests of rrvctl.tuning.ga: MATLAB ga semantics, reproducibility, checkpoints, NSGA-II."""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
import random

import numpy as np
import pytest

from rrvctl.exceptions import ParameterError, SimulationError
from rrvctl.tuning import (
    GAResult,
    GASettings,
    GAState,
    generation_counts,
    rank_scaling,
    run_ga,
    run_nsga2,
)
from rrvctl.tuning import ga as ga_module

CENTRE = np.array([1.0, -2.0, 0.5])
LOWER3 = [-5.0, -5.0, -5.0]
UPPER3 = [5.0, 5.0, 5.0]


def shifted_sphere(x: np.ndarray) -> float:
    """Module-level (picklable) test cost, minimum 0 at CENTRE."""
    return float(np.sum((x - CENTRE) ** 2))


def rosenbrock(x: np.ndarray) -> float:
    return float(100.0 * (x[1] - x[0] ** 2) ** 2 + (1.0 - x[0]) ** 2)


def zdt1(x: np.ndarray) -> tuple[float, float]:
    """ZDT1 (Zitzler, Deb & Thiele 2000); Pareto front f2 = 1 - sqrt(f1), f1 in [0, 1]."""
    f1 = float(x[0])
    g = 1.0 + 9.0 * float(np.mean(x[1:]))
    return f1, g * (1.0 - math.sqrt(f1 / g))


def assert_same_result(a: GAResult, b: GAResult) -> None:
    np.testing.assert_array_equal(a.x, b.x)
    assert a.cost == b.cost
    np.testing.assert_array_equal(a.history, b.history)
    np.testing.assert_array_equal(a.mean_history, b.mean_history)
    np.testing.assert_array_equal(a.population, b.population)
    np.testing.assert_array_equal(a.costs, b.costs)
    assert (a.n_evaluations, a.n_generations, a.n_penalised) == (
        b.n_evaluations,
        b.n_generations,
        b.n_penalised,
    )
    assert a.stop_reason == b.stop_reason


# --------------------------------------------------------------------------------------------
# MATLAB counts and scaling


def test_generation_counts_match_mathworks_example():
    # MathWorks' doc: pop 20, elite 2, fraction 0.8 -> 14 crossover, 4 mutation, 32 parents
    assert generation_counts(GASettings(population_size=20, elite_count=2)) == (2, 14, 4, 32)


def test_default_elite_count_is_ceil_five_percent():
    assert GASettings().n_elite == 1  # ceil(0.05 * 20)
    assert GASettings(population_size=50).n_elite == 3  # ceil(2.5)
    assert GASettings(population_size=21).n_elite == 2  # ceil(1.05)
    assert generation_counts(GASettings()) == (1, 15, 4, 34)


def test_crossover_count_rounds_half_away_from_zero_like_matlab():
    # 0.5 * (22 - 1) = 10.5 -> MATLAB round gives 11 (Python's round would give 10)
    settings = GASettings(population_size=22, elite_count=1, crossover_fraction=0.5)
    assert generation_counts(settings) == (1, 11, 10, 32)


def test_crossover_fraction_extremes():
    assert generation_counts(GASettings(crossover_fraction=1.0, elite_count=2)) == (2, 18, 0, 36)
    assert generation_counts(GASettings(crossover_fraction=0.0, elite_count=2)) == (2, 0, 18, 18)


def test_rank_scaling_sums_to_parents_and_decreases_with_rank():
    costs = np.array([5.0, 1.0, 3.0, 10.0, 2.0])
    expectation = rank_scaling(costs, 32)
    assert expectation.sum() == pytest.approx(32.0, rel=1e-12)
    by_rank = expectation[np.argsort(costs)]
    assert np.all(np.diff(by_rank) < 0.0)
    # 1/sqrt(rank) ratios, independent of the cost values
    np.testing.assert_allclose(by_rank / by_rank[0], 1.0 / np.sqrt(np.arange(1, 6)), rtol=1e-12)
    np.testing.assert_allclose(rank_scaling(np.exp(costs), 32), expectation, rtol=1e-12)


def test_stochastic_uniform_selects_each_individual_floor_or_ceil_of_expectation():
    expectation = rank_scaling(np.arange(20.0), 34)
    random.seed(3)
    picks = ga_module._select_stochastic_uniform(expectation, 34, GASettings())
    counts = np.bincount(picks, minlength=20)
    assert counts.sum() == 34
    assert np.all(counts >= np.floor(expectation)) and np.all(counts <= np.ceil(expectation))


def test_roulette_selection_frequencies_follow_expectations():
    expectation = rank_scaling(np.arange(10.0), 10)
    random.seed(4)
    picks = np.concatenate(
        [ga_module._select_roulette(expectation, 10, GASettings()) for _ in range(2000)]
    )
    frequency = np.bincount(picks, minlength=10) / picks.size
    np.testing.assert_allclose(frequency, expectation / 10.0, atol=0.01)


# --------------------------------------------------------------------------------------------
# optimisation


@pytest.mark.parametrize(
    ("mutation", "atol"),
    [("adaptive_feasible", 1e-3), ("gaussian", 0.15)],
)
def test_finds_shifted_sphere_optimum(mutation, atol):
    result = run_ga(shifted_sphere, LOWER3, UPPER3, GASettings(mutation=mutation), seed=1)
    np.testing.assert_allclose(result.x, CENTRE, atol=atol)
    assert result.cost == pytest.approx(shifted_sphere(result.x), abs=0.0)
    assert result.n_generations == 100
    assert result.n_evaluations == 20 + 100 * 19  # elites are not re-evaluated
    assert result.history.shape == (100,) and result.mean_history.shape == (100,)
    assert np.all(np.diff(result.history) <= 0.0)  # elitism
    assert result.history[-1] == result.cost
    assert "maximum number of generations" in result.stop_reason


def test_rosenbrock_2d_loose():
    settings = GASettings(population_size=40, generations=200, mutation="adaptive_feasible")
    result = run_ga(rosenbrock, [-2.0, -2.0], [2.0, 2.0], settings, seed=3)
    assert result.cost < 0.05
    np.testing.assert_allclose(result.x, [1.0, 1.0], atol=0.25)


@pytest.mark.parametrize("selection", ["stochastic_uniform", "tournament"])
def test_other_selections_converge(selection):
    settings = GASettings(selection=selection, mutation="adaptive_feasible", generations=60)
    result = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=2)
    np.testing.assert_allclose(result.x, CENTRE, atol=0.05)


@pytest.mark.parametrize("mutation", ["gaussian", "adaptive_feasible"])
def test_children_stay_inside_bounds_with_optimum_outside(mutation):
    def far(x):
        return float(np.sum((x - 10.0) ** 2))

    result = run_ga(far, LOWER3, UPPER3, GASettings(mutation=mutation, generations=40), seed=5)
    assert np.all(result.population >= -5.0) and np.all(result.population <= 5.0)
    np.testing.assert_allclose(result.x, UPPER3, atol=0.05)


# --------------------------------------------------------------------------------------------
# reproducibility


def test_same_seed_same_result_and_different_seed_different_history():
    settings = GASettings(generations=15)
    a = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=11)
    b = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=11)
    c = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=12)
    assert_same_result(a, b)
    assert a.seed == 11
    assert not np.array_equal(a.history, c.history)


def test_seed_none_is_recorded_and_repeats_the_run():
    settings = GASettings(generations=5)
    first = run_ga(shifted_sphere, LOWER3, UPPER3, settings)
    again = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=first.seed)
    assert_same_result(first, again)


def test_caller_random_state_is_untouched():
    random.seed(123)
    expected = random.random()
    random.seed(123)
    run_ga(shifted_sphere, LOWER3, UPPER3, GASettings(generations=3), seed=1)
    assert random.random() == expected


def test_serial_equals_process_pool():
    settings = GASettings(population_size=12, generations=6, mutation="adaptive_feasible")
    serial = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=21)
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        parallel = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=21, map=pool.map)
    assert_same_result(serial, parallel)


# --------------------------------------------------------------------------------------------
# checkpoints


class _InterruptAt:
    def __init__(self, generation: int) -> None:
        self.generation = generation

    def __call__(self, state: GAState) -> None:
        random.random()  # a callback's own draws must not disturb the run
        if state.generation == self.generation:
            raise KeyboardInterrupt


@pytest.mark.parametrize("mutation", ["gaussian", "adaptive_feasible"])
def test_resume_equals_uninterrupted_run(tmp_path, mutation):
    settings = GASettings(generations=10, mutation=mutation)
    path = tmp_path / "ga.json"
    uninterrupted = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=7)
    with pytest.raises(KeyboardInterrupt):
        run_ga(
            shifted_sphere,
            LOWER3,
            UPPER3,
            settings,
            seed=7,
            checkpoint=path,
            callback=_InterruptAt(5),
        )
    saved = json.loads(path.read_text())
    assert saved["generation"] == 5 and len(saved["history"]) == 5
    assert not list(tmp_path.glob(".rrvctl-tmp-*"))  # atomic writes leave no temporary file
    resumed = run_ga(shifted_sphere, LOWER3, UPPER3, settings, checkpoint=path, resume=True)
    assert_same_result(resumed, uninterrupted)
    assert resumed.seed == 7
    # resuming a finished run returns the same result again
    assert_same_result(
        run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=7, checkpoint=path, resume=True),
        uninterrupted,
    )


def test_resume_refuses_a_different_run(tmp_path):
    settings = GASettings(generations=3)
    path = tmp_path / "ga.json"
    run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=7, checkpoint=path)
    with pytest.raises(ParameterError, match=r"`settings.population_size` differs"):
        run_ga(
            shifted_sphere,
            LOWER3,
            UPPER3,
            dataclasses.replace(settings, population_size=30),
            checkpoint=path,
            resume=True,
        )
    with pytest.raises(ParameterError, match=r"`seed` differs from the checkpoint's"):
        run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=8, checkpoint=path, resume=True)
    with pytest.raises(ParameterError, match=r"`upper` differs from the checkpoint's"):
        run_ga(shifted_sphere, LOWER3, [5.0, 5.0, 6.0], settings, checkpoint=path, resume=True)
    with pytest.raises(ParameterError, match=r"does not exist; cannot resume"):
        run_ga(
            shifted_sphere,
            LOWER3,
            UPPER3,
            settings,
            checkpoint=tmp_path / "no.json",
            resume=True,
        )
    with pytest.raises(ParameterError, match=r"`resume=True` needs a `checkpoint`"):
        run_ga(shifted_sphere, LOWER3, UPPER3, settings, resume=True)
    from rrvctl import __version__
    from rrvctl._provenance import content_hash

    cut = {"format": "rrvctl.tuning.ga checkpoint", "format_version": 2}
    (tmp_path / "cut.json").write_text(json.dumps(cut))
    with pytest.raises(ParameterError, match=r"fails its integrity check"):
        run_ga(
            shifted_sphere, LOWER3, UPPER3, settings, checkpoint=tmp_path / "cut.json", resume=True
        )
    cut["rrvctl_version"] = __version__  # sealed, as if written so: its entries are missing
    (tmp_path / "cut.json").write_text(json.dumps({**cut, "content_hash": content_hash(cut)}))
    with pytest.raises(ParameterError, match=r"is malformed \(KeyError"):
        run_ga(
            shifted_sphere,
            LOWER3,
            UPPER3,
            settings,
            checkpoint=tmp_path / "cut.json",
            resume=True,
        )
    (tmp_path / "other.json").write_text('{"format": "something else"}')
    with pytest.raises(ParameterError, match=r"is not an rrvctl GA checkpoint"):
        run_ga(
            shifted_sphere,
            LOWER3,
            UPPER3,
            settings,
            checkpoint=tmp_path / "other.json",
            resume=True,
        )


# --------------------------------------------------------------------------------------------
# penalties, stopping, callback, progress


class _Troublesome:
    """Fails in several penalised ways on the half-space x[0] > 0, where the true optimum is."""

    def __call__(self, x: np.ndarray) -> float:
        if x[0] > 2.0:
            return math.nan
        if x[0] > 1.0:
            return math.inf
        if x[0] > 0.5:
            raise SimulationError("diverged at t = 0.1 s")
        if x[0] > 0.25:
            raise np.linalg.LinAlgError("singular matrix")
        if x[0] > 0.0:
            raise ZeroDivisionError("unstable")
        return shifted_sphere(x)


def test_penalised_candidates_never_win():
    settings = GASettings(generations=30, mutation="adaptive_feasible", penalty=1e6)
    result = run_ga(_Troublesome(), LOWER3, UPPER3, settings, seed=3)
    assert result.n_penalised > 0
    assert result.x[0] <= 0.0
    assert result.cost < 1e6
    # the constrained optimum is on x[0] = 0: (0, -2, 0.5), cost 1
    np.testing.assert_allclose(result.x, [0.0, -2.0, 0.5], atol=0.05)


def test_programming_errors_in_the_cost_are_not_penalised():
    def broken(x):
        raise TypeError("bug")

    with pytest.raises(TypeError, match="bug"):
        run_ga(broken, LOWER3, UPPER3, GASettings(generations=2), seed=1)


def test_stall_test_stops_a_flat_cost():
    settings = GASettings(generations=50, stall_generations=5)
    result = run_ga(lambda x: 1.0, LOWER3, UPPER3, settings, seed=1)
    # first possible check is after generation W + 1 = 6; the change over the window is 0
    assert result.n_generations == 6
    assert "average relative change" in result.stop_reason


def test_stall_test_does_not_fire_while_improving():
    settings = GASettings(generations=30, stall_generations=5, mutation="adaptive_feasible")
    result = run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=1)
    assert result.n_generations == 30


def _state_after(history: list[float]) -> ga_module._RunState:
    return ga_module._RunState(
        generation=len(history), population=np.zeros((4, 3)), costs=np.zeros(4),
        history=list(history), mean_history=list(history), n_evaluations=0, n_penalised=0,
        best_x=np.zeros(3), best_cost=min(history), step=1.0,
    )  # fmt: skip


@pytest.mark.parametrize(
    ("history", "tolerance", "stops"),
    [
        ([1.1, 1.0, 1.0, 1.0, 1.0, 1.0], 0.01, False),  # (1.1 - 1) / 5 = 0.02 > 0.01
        ([1.1, 1.0, 1.0, 1.0, 1.0, 1.0], 0.021, True),  # 0.02 <= 0.021
        ([1.05, 1.0, 1.0, 1.0, 1.0, 1.0], 0.02, True),  # 0.01: the change per generation
        ([9.0, 1.1, 1.0, 1.0, 1.0, 1.0, 1.0], 0.01, False),  # the window is the last 5 steps
        ([1.0, 1.0, 1.0, 1.0, 1.0], 1.0, False),  # W + 1 generations needed first
    ],
)
def test_stall_test_is_the_average_relative_change_over_the_window(history, tolerance, stops):
    """MATLAB's stall test with W = 5: ``|f(g - W) - f(g)| / (W max(1, |f(g)|))`` of the best
    costs of the last W generations against ``function_tolerance``."""
    settings = GASettings(generations=100, stall_generations=5, function_tolerance=tolerance)
    reason = ga_module._stop_reason(_state_after(history), settings)
    assert bool(reason) is stops, reason


def test_gaussian_mutation_shrinks_linearly_to_the_last_generation(monkeypatch):
    """MATLAB's mutationgaussian: ``sigma = scale (1 - shrink g / G) (upper - lower)`` for the
    generation ``g = 1 .. G`` being made: 7.5, 5, 2.5 and 0 times the bounds' width 10 of a
    4-generation run with scale 1 and shrink 1."""
    seen = []
    original = ga_module.tools.mutGaussian

    def recording(individual, mu, sigma, indpb):
        seen.append(tuple(sigma))
        return original(individual, mu, sigma, indpb)

    monkeypatch.setattr(ga_module.tools, "mutGaussian", recording)
    settings = GASettings(
        population_size=8, generations=4, mutation="gaussian", mutation_scale=1.0,
        mutation_shrink=1.0, stall_generations=100,
    )  # fmt: skip
    run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=1)
    _, _, n_mutants, _ = generation_counts(settings)
    assert n_mutants > 0 and len(seen) == 4 * n_mutants
    for g in range(4):
        expected = 10.0 * (1.0 - (g + 1) / 4)
        for sigma in seen[g * n_mutants : (g + 1) * n_mutants]:
            assert sigma == pytest.approx((expected,) * 3, abs=1e-12), g


def test_callback_can_stop_the_run():
    seen = []

    def callback(state):
        seen.append(state.generation)
        return state.generation == 3

    result = run_ga(
        shifted_sphere, LOWER3, UPPER3, GASettings(generations=10), seed=1, callback=callback
    )
    assert seen == [1, 2, 3]
    assert result.n_generations == 3
    assert "stopped by the callback" in result.stop_reason


def test_progress_bar_is_silent_without_a_terminal(capsys):
    run_ga(shifted_sphere, LOWER3, UPPER3, GASettings(generations=3), seed=1, progress=True)
    run_ga(shifted_sphere, LOWER3, UPPER3, GASettings(generations=3), seed=1)
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err == ""


# --------------------------------------------------------------------------------------------
# validation


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"population_size": 1}, r"`population_size` must be >= 2; got 1"),
        ({"population_size": 20.0}, r"`population_size` must be an integer"),
        ({"generations": 0}, r"`generations` must be >= 1"),
        ({"crossover_fraction": 1.5}, r"`crossover_fraction` must be <= 1"),
        ({"elite_count": 20}, r"`elite_count` must be < `population_size` \(20\); got 20"),
        ({"elite_count": -1}, r"`elite_count` must be >= 0"),
        ({"stall_generations": 0}, r"`stall_generations` must be >= 1"),
        ({"function_tolerance": -1e-3}, r"`function_tolerance` must be >= 0"),
        ({"selection": "best"}, r"`selection` must be one of roulette, stochastic_uniform"),
        ({"tournament_size": 3}, r"`tournament_size` applies to selection='tournament' only"),
        ({"crossover": "arithmetic"}, r"`crossover` must be one of scattered"),
        ({"mutation": "uniform"}, r"`mutation` must be one of gaussian, adaptive_feasible"),
        ({"mutation_scale": 0.0}, r"`mutation_scale` must be > 0"),
        ({"mutation_shrink": 2.0}, r"`mutation_shrink` must be <= 1"),
        (
            {"mutation": "adaptive_feasible", "mutation_shrink": 0.5},
            r"`mutation_shrink` applies to mutation='gaussian' only",
        ),
        ({"penalty": math.inf}, r"`penalty` must be finite"),
    ],
)
def test_settings_validation(changes, match):
    with pytest.raises(ParameterError, match=match):
        GASettings(**changes)


def test_tournament_size_accepted_for_tournament():
    assert GASettings(selection="tournament", tournament_size=2).tournament_size == 2


@pytest.mark.parametrize(
    ("lower", "upper", "match"),
    [
        ([0.0, 0.0], [1.0], r"`lower` and `upper` must have the same length"),
        ([0.0, 1.0], [1.0, 1.0], r"`upper\[1\]` must be > `lower\[1\]`"),
        ([[0.0]], [[1.0]], r"`lower` must be a non-empty 1-D array"),
        ([0.0, 0.0], ["a", 1.0], r"`upper` must be an array of numbers; got \['a', 1.0\]"),
        ([0.0, -math.inf], [1.0, 1.0], r"`lower` must be finite"),
    ],
)
def test_bounds_validation(lower, upper, match):
    with pytest.raises(ParameterError, match=match):
        run_ga(shifted_sphere, lower, upper, GASettings(generations=1))


def test_run_ga_argument_validation():
    with pytest.raises(ParameterError, match=r"`cost` must be callable"):
        run_ga(None, LOWER3, UPPER3)
    with pytest.raises(ParameterError, match=r"`settings` must be a GASettings"):
        run_ga(shifted_sphere, LOWER3, UPPER3, {"generations": 3})
    with pytest.raises(ParameterError, match=r"`seed` must be None, a non-negative integer"):
        run_ga(shifted_sphere, LOWER3, UPPER3, seed=-1)
    with pytest.raises(ParameterError, match=r"`map` must be a map-like callable"):
        run_ga(shifted_sphere, LOWER3, UPPER3, map=3)


# --------------------------------------------------------------------------------------------
# NSGA-II


def test_nsga2_zdt1_front_is_non_dominated_and_near_analytic():
    result = run_nsga2(zdt1, [0.0] * 3, [1.0] * 3, generations=100, seed=2)
    f = result.objectives
    assert result.x.shape == (f.shape[0], 3) and f.shape[1] == 2
    assert f.shape[0] >= 30
    assert result.n_evaluations == 40 * 101
    assert np.all(np.diff(f[:, 0]) >= 0.0)  # sorted by the first objective
    for i in range(f.shape[0]):
        dominated = np.all(f <= f[i], axis=1) & np.any(f < f[i], axis=1)
        assert not np.any(dominated), f"front point {i} is dominated"
    np.testing.assert_allclose(f[:, 1], 1.0 - np.sqrt(f[:, 0]), atol=0.02)
    assert f[0, 0] < 0.05 and f[-1, 0] > 0.95  # spread over the whole front


def test_nsga2_same_seed_same_front():
    a = run_nsga2(zdt1, [0.0] * 3, [1.0] * 3, population_size=16, generations=5, seed=4)
    b = run_nsga2(zdt1, [0.0] * 3, [1.0] * 3, population_size=16, generations=5, seed=4)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.objectives, b.objectives)
    assert a.seed == 4


def test_nsga2_penalises_failed_evaluations():
    def objectives(x):
        if x[0] > 0.9:
            raise SimulationError("unstable")
        return zdt1(x)

    result = run_nsga2(objectives, [0.0] * 3, [1.0] * 3, population_size=16, generations=10, seed=1)
    assert result.n_penalised > 0
    assert np.all(result.objectives < 1e9)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"population_size": 30}, r"`population_size` must be a multiple of 4"),
        ({"population_size": 0}, r"`population_size` must be >= 4"),
        ({"generations": 0}, r"`generations` must be >= 1"),
        ({"crossover_eta": 0.0}, r"`crossover_eta` must be > 0"),
        ({"mutation_probability": 1.5}, r"`mutation_probability` must be <= 1"),
    ],
)
def test_nsga2_validation(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        run_nsga2(zdt1, [0.0] * 3, [1.0] * 3, **kwargs)


def test_every_recorded_cost_is_the_cost_of_its_individual():
    """After each generation the population's costs are those of its own rows (elites keep
    theirs without a new evaluation), and the best is the best of them."""
    seen = []

    def callback(state):
        seen.append((state.population.copy(), state.costs.copy(), state.cost))
        return False

    settings = GASettings(population_size=12, generations=6, elite_count=3)
    run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=4, callback=callback)
    assert len(seen) == 6
    best = math.inf
    for population, costs, cost in seen:
        assert costs.tolist() == [shifted_sphere(x) for x in population]
        best = min(best, costs.min())
        assert cost == best


def test_crossover_children_come_from_two_parents(monkeypatch):
    """Each crossover child is made of the pair ``parents[2 i], parents[2 i + 1]``: with the
    selection monkeypatched to give every individual in turn, the pairs are of two individuals
    but where the shuffle happens to pair one with itself (a child of one parent twice would
    make every pair so)."""
    pairs = []
    original = ga_module._crossover_scattered

    def recording(parent1, parent2):
        pairs.append((parent1.copy(), parent2.copy()))
        return original(parent1, parent2)

    def each_once(expectation, n_parents, settings):
        return [i % expectation.size for i in range(n_parents)]

    monkeypatch.setattr(ga_module, "_crossover_scattered", recording)
    monkeypatch.setitem(ga_module._SELECTION_FUNCTIONS, "stochastic_uniform", each_once)
    settings = GASettings(population_size=20, generations=2, selection="stochastic_uniform")
    run_ga(shifted_sphere, LOWER3, UPPER3, settings, seed=2)
    _, n_crossover, _, _ = generation_counts(settings)
    assert n_crossover > 0 and len(pairs) == 2 * n_crossover
    assert sum(not np.array_equal(p1, p2) for p1, p2 in pairs) >= 0.8 * len(pairs)


@pytest.mark.parametrize(
    ("generation", "history", "expected"),
    [
        (1, [], 1.0),  # the first two generations start from the full step
        (2, [5.0], 1.0),
        (3, [5.0, 4.0], 1.0),  # improved: min(1, 4 step) with step 0.5
        (3, [5.0, 5.0], 0.125),  # not improved: step / 4
    ],
)
def test_adaptive_feasible_step_follows_matlabs_rule(generation, history, expected):
    """mutationadaptfeasible's step: 1 for the first two generations, then four times larger
    (at most 1) after a generation that improved the best cost, four times smaller else."""
    assert ga_module._update_step(0.5, generation, history) == expected
