"""rrvctl.executors: one interface, the same results from serial, processes and Dask."""

from __future__ import annotations

import multiprocessing
import os
import warnings

import numpy as np
import pytest
from threadpoolctl import threadpool_info, threadpool_limits

from rrvctl import build_model, load_preset
from rrvctl.exceptions import ParameterError
from rrvctl.excitation import RandomProfile
from rrvctl.executors import (
    Executor,
    MapExecutor,
    ProcessExecutor,
    SerialExecutor,
    resolve_executor,
)
from rrvctl.stochastic import montecarlo
from rrvctl.tuning import GASettings
from rrvctl.tuning.tune import TuneSettings, tune


def _square(x: float) -> float:
    return x * x


def _pid(_: object) -> int:
    return os.getpid()


def _blas_threads(_: object) -> list[int]:
    return sorted({p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"})


@pytest.fixture(scope="module")
def params():
    return load_preset()


@pytest.fixture(scope="module")
def small_settings():
    return TuneSettings(
        duration=1.0, ga=GASettings(population_size=8, generations=3, mutation="adaptive_feasible")
    )


@pytest.fixture(scope="module")
def dask_client(dask_cluster):
    """A client of the shared LocalCluster (tests/conftest.py)."""
    import distributed

    client = distributed.Client(dask_cluster, set_as_default=False)
    yield client
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        client.close()


def test_map_keeps_input_order():
    items = list(range(17))
    expected = [x * x for x in items]
    assert SerialExecutor().map(_square, items) == expected
    with ProcessExecutor(2) as pool:
        assert pool.map(_square, items) == expected
    assert MapExecutor(map).map(_square, items) == expected
    assert SerialExecutor().map(_square, []) == []


def test_resolve_executor_choices():
    assert isinstance(resolve_executor(workers=1), SerialExecutor)
    assert isinstance(resolve_executor(workers=2), ProcessExecutor)
    assert resolve_executor("processes", workers=3).workers == 3
    assert isinstance(resolve_executor(map=map), MapExecutor)
    mine = SerialExecutor()
    with resolve_executor(mine) as chosen:
        assert chosen.map(_square, [3]) == [9]


def test_resolve_executor_rejects_bad_input():
    with pytest.raises(ParameterError, match=r"give `workers` or `map`, not both"):
        resolve_executor(workers=2, map=map)
    with pytest.raises(ParameterError, match=r"`executor` must be one of serial, processes"):
        resolve_executor("threads")
    with pytest.raises(ParameterError, match=r"`workers` must be an integer >= 1; got 0"):
        resolve_executor(workers=0)
    with pytest.raises(ParameterError, match=r"needs `scheduler`"):
        resolve_executor("dask")
    with pytest.raises(ParameterError, match=r"give one of `executor`, `scheduler`, `map`"):
        resolve_executor("serial", map=map)


@pytest.mark.parametrize("workers", [True, False, 1.0, "2", -1])
def test_workers_must_be_a_true_integer(workers):
    with pytest.raises(ParameterError, match=r"`workers` must be an integer >= 1"):
        resolve_executor(workers=workers)


def test_workers_as_a_numpy_integer_or_none():
    assert isinstance(resolve_executor(workers=np.int64(1)), SerialExecutor)
    assert resolve_executor(workers=np.int64(2)).workers == 2
    assert resolve_executor(workers=None).workers == (os.cpu_count() or 1)  # all cores
    assert resolve_executor("processes", workers=None).workers == (os.cpu_count() or 1)


def test_workers_with_another_choice_is_refused():
    with pytest.raises(ParameterError, match=r"give `workers` or `executor`, not both"):
        resolve_executor("serial", workers=2)
    with pytest.raises(ParameterError, match=r"give `workers` or `executor`, not both"):
        resolve_executor(SerialExecutor(), workers=2)
    with pytest.raises(ParameterError, match=r"give one of `executor`, `scheduler`, `map`"):
        resolve_executor(SerialExecutor(), map=map)
    with pytest.raises(ParameterError, match=r"`executor` must be an Executor or one of"):
        resolve_executor(3)
    with pytest.raises(ParameterError, match=r"`start_method` must be one of"):
        ProcessExecutor(2, start_method="threads")
    with pytest.raises(ParameterError, match=r"`map` must be a map-like callable"):
        resolve_executor(map=3)


def test_a_callers_executor_is_used_and_left_open():
    class Recording(SerialExecutor):
        closed = False

        def close(self) -> None:
            self.closed = True

    mine = Recording()
    with resolve_executor(mine) as chosen:
        assert chosen.map(_square, [2, 3]) == [4, 9]
        assert chosen.describe() == mine.describe()
    assert not mine.closed
    with resolve_executor("serial") as owned:
        assert isinstance(owned, Executor)


def test_one_process_runs_in_the_caller_and_a_pool_is_gone_after_its_job():
    assert ProcessExecutor(1).map(_pid, range(3)) == [os.getpid()] * 3
    with ProcessExecutor(2) as pool:
        pids = pool.map(_pid, range(4))
    assert os.getpid() not in pids
    alive = [p for p in multiprocessing.active_children() if p.pid in pids]
    assert alive == []  # the workers were stopped and reaped


def test_serial_evaluations_run_blas_single_threaded():
    if not _blas_threads(None):
        pytest.skip("no BLAS library that threadpoolctl controls")
    with threadpool_limits(2, user_api="blas"):
        caller = _blas_threads(None)  # a BLAS built for one core may keep 1
        if caller == [1]:
            pytest.skip("BLAS runs one thread here: a limit to one cannot be told apart")
        assert SerialExecutor().map(_blas_threads, [0]) == [[1]]
        assert MapExecutor(map).map(_blas_threads, [0]) == [[1]]
        assert _blas_threads(None) == caller  # the caller's setting is back after the job


def test_unreachable_scheduler_is_a_parameter_error():
    pytest.importorskip("distributed")
    from rrvctl.executors import DaskExecutor

    with pytest.raises(ParameterError, match=r"no Dask scheduler reachable"):
        DaskExecutor("tcp://127.0.0.1:1", timeout=1.0)


@pytest.mark.parametrize(
    ("address", "match"),
    [
        ("nonsense", r"`scheduler` 'nonsense': missing port number"),
        ("tcp://localhost", r"missing port number"),
        ("foo://host:1", r"unknown address scheme 'foo'"),
        ("tcp://host:port", r"`scheduler` 'tcp://host:port'"),
    ],
)
def test_malformed_scheduler_address_is_a_parameter_error(address, match):
    """Checked before a Client is made (a Client failing on its address blocks the exit)."""
    pytest.importorskip("distributed")
    from rrvctl.executors import DaskExecutor

    with pytest.raises(ParameterError, match=match):
        DaskExecutor(address)


def test_dask_map_keeps_input_order(dask_client):
    with resolve_executor(scheduler=dask_client) as pool:
        assert pool.workers == 2
        assert pool.map(_square, list(range(11))) == [x * x for x in range(11)]
    assert dask_client.status == "running"  # a caller's client is left open


def test_tune_identical_on_every_executor(params, small_settings, dask_client):
    def run(**where):
        result = tune(params, settings=small_settings, seed=3, check=False, **where)
        return [
            (ch.gains, ch.cost, ch.ga.history.tolist(), ch.ga.population.tolist())
            for ch in result.channels.values()
        ]

    serial = run(workers=1)
    assert run(workers=2) == serial
    assert run(executor="processes", workers=2) == serial
    assert run(scheduler=dask_client) == serial


def test_montecarlo_identical_on_every_executor(dask_client):
    model = build_model(load_preset())
    profile = RandomProfile.fra(5, seed=0)

    def table(**where):
        result = montecarlo(
            model, profile, 10.0, seeds=3, duration=0.4, discard=0.1, dt=1e-4, **where
        )
        return np.array([[s.rms, s.weighted_rms, *s.output_rms.values()] for s in result.per_seed])

    serial = table()
    np.testing.assert_array_equal(table(workers=2), serial)
    np.testing.assert_array_equal(table(scheduler=dask_client), serial)
