"""Where independent evaluations run: one interface over serial, local processes and Dask.

Every parallel piece of rrvctl (the GA's generations, the tuning studies, Monte Carlo seeds,
speed sweeps) evaluates one function, fixed for the whole job, on many small items. An
:class:`Executor` therefore ships the function once and then only the items::

    with resolve_executor(workers=2) as executor:
        with executor.bind(problem) as (function, map_):
            costs = map_(function, candidates)      # a list, in input order

``bind`` yields the pair a DEAP-style ``map`` takes (``run_ga(function, ..., map=map_)``);
:meth:`Executor.map` is the one-shot form. Results are the same whichever executor ran them:
the function is deterministic, every worker runs its BLAS single-threaded (multithreaded
LAPACK changes the last bits of small eigen-decompositions with the thread count) and the
results come back in input order.

- :class:`SerialExecutor`: the calling process.
- :class:`ProcessExecutor`: a local process pool per bound function (fork where the platform
  has it, else spawn), the function installed once in each worker by the pool initializer.
- :class:`DaskExecutor`: a Dask distributed cluster (``distributed.Client(address)`` or a
  client you pass); the function is installed once in every worker (``Client.run``) and the
  items go in one chunk per worker thread; the global :mod:`random` stream (a GA's) is left
  as it was by every map call. Dask is optional (``pip install rrvctl[dask]``): the
  rest of rrvctl never imports it.
- :class:`MapExecutor`: any map-like callable (the ``map=`` keyword kept by the older API).
"""

from __future__ import annotations

import builtins
import contextlib
import itertools
import multiprocessing
import multiprocessing.pool
import os
import random
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from ._signals import blocked_for_fork, quiet_worker
from .exceptions import ParameterError

__all__ = [
    "EXECUTORS",
    "DaskExecutor",
    "Executor",
    "MapExecutor",
    "ProcessExecutor",
    "SerialExecutor",
    "resolve_executor",
]

DEFAULT_CONNECT_TIMEOUT = 10.0
"""Seconds :class:`DaskExecutor` waits for a scheduler before giving up."""


class Executor:
    """Runs one function over many items, results in input order; a context manager.

    Subclasses implement :meth:`bind`. ``workers`` is the number of evaluations that run at
    once (1 for serial).
    """

    name = "executor"
    workers = 1

    @contextlib.contextmanager
    def bind(self, function: Callable) -> Iterator[tuple[Callable, Callable[..., list]]]:
        """``(handle, map_)``: ``map_(handle, items)`` is ``[function(x) for x in items]``.

        The function is shipped to the workers once, on entry; ``handle`` is what to pass
        on (it may be a light proxy of ``function``).
        """
        raise NotImplementedError  # pragma: no cover
        yield  # pragma: no cover

    def map(self, function: Callable, items: Iterable[Any]) -> list:
        """``[function(x) for x in items]``, in parallel where the executor allows."""
        items = list(items)
        if not items:
            return []
        with self.bind(function) as (handle, map_):
            return list(map_(handle, items))

    def close(self) -> None:
        """Release the workers (a no-op unless the executor owns some)."""

    def describe(self) -> dict[str, Any]:
        """JSON-friendly description (provenance)."""
        return {"executor": self.name, "workers": self.workers}

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def _list_map(function: Callable, items: Iterable[Any]) -> list:
    return list(builtins.map(function, items))


class SerialExecutor(Executor):
    """Everything in the calling process, one item after the other."""

    name = "serial"

    @contextlib.contextmanager
    def bind(self, function: Callable) -> Iterator[tuple[Callable, Callable[..., list]]]:
        with threadpool_limits(1):
            yield function, _list_map


@dataclass(frozen=True)
class MapExecutor(Executor):
    """Any map-like callable ``map_(function, items)``, e.g. a pool's or a Dask client's.

    The function is passed to it on every call: prefer :class:`ProcessExecutor` or
    :class:`DaskExecutor`, which ship it once.
    """

    map_: Callable[..., Iterable[Any]]
    name = "map"

    def __post_init__(self) -> None:
        if not callable(self.map_):
            raise ParameterError(
                f"`map` must be a map-like callable, map(f, items); got {self.map_!r}"
            )

    @contextlib.contextmanager
    def bind(self, function: Callable) -> Iterator[tuple[Callable, Callable[..., list]]]:
        with threadpool_limits(1):
            yield function, lambda f, items: list(self.map_(f, items))

    def describe(self) -> dict[str, Any]:
        return {"executor": self.name, "map": repr(self.map_)}


# --------------------------------------------------------------------------------------------
# local processes

_WORKER_FUNCTIONS: dict[str, Callable] = {}


def _install(key: str, function: Callable) -> None:
    """Pool initializer: keep ``function`` in the worker under ``key``, BLAS single-threaded,
    SIGINT ignored and SIGTERM the default (:func:`rrvctl._signals.quiet_worker`)."""
    quiet_worker()
    threadpool_limits(1)
    _WORKER_FUNCTIONS[key] = function


def _install_only(key: str, function: Callable) -> None:
    """Keep ``function`` under ``key`` (Dask workers: their tasks limit BLAS themselves, and an
    in-process worker must not change the caller's thread pools)."""
    _WORKER_FUNCTIONS[key] = function


def _uninstall(key: str) -> None:
    _WORKER_FUNCTIONS.pop(key, None)


@dataclass(frozen=True)
class _Installed:
    """A picklable handle on a function installed in every worker by :func:`_install`."""

    key: str

    def __call__(self, x: Any) -> Any:
        return _WORKER_FUNCTIONS[self.key](x)


class ProcessExecutor(Executor):
    """A pool of ``workers`` local processes per bound function.

    Each task then ships only its item, not the function (for the GA, a reduced plant and the
    wheel inputs, some 100 kB). Workers run their BLAS single-threaded: each evaluation works on
    matrices of a few dozen rows, and BLAS threads in two workers on two cores only fight each
    other (measured: the paper's GA three times slower). One worker runs in the calling process.
    Workers ignore SIGINT (a Ctrl-C in a terminal reaches the whole process group: the parent
    stops them); leaving :meth:`bind` by an exception, a Ctrl-C or a SIGTERM included, kills
    them before the pool is terminated (:func:`_kill_workers`).

    Parameters
    ----------
    workers : int
        Processes, >= 1 (default: the number of cores).
    start_method : str, optional
        ``"fork"`` (the default where the platform has it) or ``"spawn"``.
    """

    name = "processes"

    def __init__(self, workers: int | None = None, *, start_method: str | None = None) -> None:
        self.workers = _check_workers(os.cpu_count() or 1 if workers is None else workers)
        methods = multiprocessing.get_all_start_methods()
        if start_method is None:
            start_method = "fork" if "fork" in methods else "spawn"
        if start_method not in methods:
            raise ParameterError(
                f"`start_method` must be one of {', '.join(methods)}; got {start_method!r}"
            )
        self.start_method = start_method

    @contextlib.contextmanager
    def bind(self, function: Callable) -> Iterator[tuple[Callable, Callable[..., list]]]:
        with threadpool_limits(1):
            if self.workers <= 1:
                yield function, _list_map
                return
            context = multiprocessing.get_context(self.start_method)
            key = f"{os.getpid()}-{id(function)}"
            with blocked_for_fork():  # no signal reaches a worker before its initializer
                pool = context.Pool(self.workers, initializer=_install, initargs=(key, function))
            try:

                def map_(f: Callable, items: Iterable[Any]) -> list:
                    items = list(items)  # one chunk per worker: a GA evaluation is ~1 ms
                    chunk = max(1, -(-len(items) // self.workers))
                    return _timed_get(pool.map_async(f, items, chunksize=chunk))

                yield _Installed(key), map_
            except BaseException:  # an error, a Ctrl-C or a SIGTERM: stop the workers first
                _kill_workers(pool)
                raise
            finally:
                pool.terminate()


_POLL_S = 0.05
"""Longest untimed wait of the calling thread on a pool's results [s]."""


def _timed_get(result: multiprocessing.pool.AsyncResult) -> Any:
    """``result.get()`` in waits of :data:`_POLL_S`, so that a signal is acted on at once.

    A signal sent to the process may be delivered to any thread that does not block it (a
    progress bar's monitor thread, say); Python then runs its handler in the main thread at
    the next bytecode, which an untimed wait on a lock never reaches. With the workers killed
    by the same signal (a process group's SIGTERM), their results never come and an untimed
    ``pool.map`` would wait for ever (seen in about one run in fifteen).
    """
    while not result.ready():
        result.wait(_POLL_S)
    return result.get()


_LOCK_WAIT_S = 0.2
"""Longest wait for the result queue's lock, which the pool's task thread holds for a moment [s]."""


def _kill_workers(pool: Any) -> None:
    """Kill a pool's workers and free the queue locks they held, before ``pool.terminate()``.

    ``Pool.terminate`` alone can hang when workers are busy: it sends SIGTERM to each worker,
    and one killed while writing its result holds the result queue's lock for ever, which the
    pool's task thread then waits on (seen in about one interrupted run in ten); a worker
    killed by a signal sent to the whole process group while it waits for tasks holds the task
    queue's lock, which ``terminate`` itself waits on. So: no replacement workers, every worker
    killed and reaped, then the two locks only workers take released if a dead one held them.
    Uses the pool's private attributes, stable since Python 3.3; without them it does nothing.
    """
    handler = getattr(pool, "_worker_handler", None)
    if handler is not None:  # the thread that replaces exited workers: no more of them
        handler._state = multiprocessing.pool.TERMINATE
    for _ in range(2):  # again, for a worker started just before the flag was seen
        for p in list(getattr(pool, "_pool", ())):
            if p.exitcode is None:
                p.kill()
            p.join(timeout=5)
        if handler is not None:
            handler.join(timeout=1)
    # the task queue's read lock is taken by workers only; the result queue's write lock also
    # by the pool's own task thread, for a moment (its last ``put``): a timed wait tells that
    # from a dead worker's hold for ever (an immediate release would free the task thread's
    # hold under it: "semaphore or lock released too many times" in that thread)
    for queue, name, wait in (
        (getattr(pool, "_inqueue", None), "_rlock", 0.0),
        (getattr(pool, "_outqueue", None), "_wlock", _LOCK_WAIT_S),
    ):
        lock = getattr(queue, name, None)
        if lock is not None:
            lock.acquire(timeout=wait)  # free, or held by a dead worker: released below
            lock.release()


# --------------------------------------------------------------------------------------------
# Dask


def _run_chunk(function: Callable, items: Sequence[Any]) -> list:
    """A Dask task: one chunk of items through the (installed) function."""
    with threadpool_limits(1):
        return [function(x) for x in items]


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise ParameterError(
            "the Dask executor (`scheduler`) needs dask distributed: pip install 'rrvctl[dask]'"
        ) from None
    return distributed


def _check_address(address: str) -> None:
    """Reject a malformed scheduler address before a Client is made of it: a Client that fails
    on its address is left half-built and blocks the interpreter's exit for 20 s."""
    from distributed.comm import get_address_host_port, parse_address
    from distributed.comm.registry import get_backend

    try:
        scheme, _ = parse_address(address)
        get_backend(scheme)
        if scheme in ("tcp", "tls", "ws", "wss"):
            get_address_host_port(address)
    except ValueError as err:
        raise ParameterError(f"`scheduler` {address!r}: {err}") from None


class DaskExecutor(Executor):
    """A Dask distributed cluster.

    Parameters
    ----------
    client : distributed.Client or str
        A client, or the scheduler address (``"tcp://host:8786"``) to connect to (then the
        executor owns the connection and closes it).
    timeout : float
        Seconds to wait for the scheduler [s].

    Notes
    -----
    The function is installed in every worker once per :meth:`bind` (``Client.run``, as a pool
    initializer would), and tasks carry a light handle on it; the items of each ``map_`` call
    are cut into one contiguous chunk per worker thread and the chunks' results are
    concatenated in input order. Workers run BLAS single-threaded inside each task. Workers
    that join the cluster during a bound job do not have the function: keep the cluster fixed.
    """

    name = "dask"

    def __init__(self, client: Any, *, timeout: float = DEFAULT_CONNECT_TIMEOUT) -> None:
        distributed = _import_distributed()
        self._owned = isinstance(client, str)
        if self._owned:
            address = client
            _check_address(address)
            try:
                client = distributed.Client(address, timeout=timeout, set_as_default=False)
            except (OSError, TimeoutError) as err:
                raise ParameterError(
                    f"`scheduler` {address!r}: no Dask scheduler reachable within {timeout:g} s "
                    f"({type(err).__name__})"
                ) from None
            except ValueError as err:
                raise ParameterError(f"`scheduler` {address!r}: {err}") from None
        elif not isinstance(client, distributed.Client):
            raise ParameterError(
                f"`scheduler` must be an address 'tcp://host:port' or a distributed.Client; "
                f"got {client!r}"
            )
        self.client = client

    @property
    def workers(self) -> int:  # type: ignore[override]
        return max(1, sum(self.client.nthreads().values()))

    @contextlib.contextmanager
    def bind(self, function: Callable) -> Iterator[tuple[Callable, Callable[..., list]]]:
        client = self.client
        key = f"dask-{os.getpid()}-{id(function)}"
        state = random.getstate()  # see map_ below
        try:
            client.run(_install_only, key, function)  # once per worker, as an initializer
        finally:
            random.setstate(state)
        handle = _Installed(key)

        def map_(f: Callable, items: Iterable[Any]) -> list:
            items = list(items)
            if not items:
                return []
            n_chunks = min(len(items), self.workers)
            bounds = [round(i * len(items) / n_chunks) for i in range(n_chunks + 1)]
            # distributed draws from the global `random` (message compression, worker
            # choice), the stream a GA run owns between its calls to map: keep it untouched
            state = random.getstate()
            try:
                futures = [
                    client.submit(_run_chunk, f, items[lo:hi], pure=False)
                    for lo, hi in itertools.pairwise(bounds)
                ]
                try:
                    chunks = client.gather(futures)
                finally:
                    client.cancel(futures)
            finally:
                random.setstate(state)
            return [y for chunk in chunks for y in chunk]

        try:
            yield handle, map_
        finally:
            state = random.getstate()
            try:
                client.run(_uninstall, key)
            finally:
                random.setstate(state)

    def close(self) -> None:
        if self._owned:
            self.client.close()

    def describe(self) -> dict[str, Any]:
        address = self.client.scheduler.address
        return {"executor": self.name, "workers": self.workers, "scheduler": address}


EXECUTORS = {"serial": SerialExecutor, "processes": ProcessExecutor, "dask": DaskExecutor}
"""Executor name -> class."""


# --------------------------------------------------------------------------------------------
# choosing one


def _check_workers(workers: Any) -> int:
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise ParameterError(f"`workers` must be an integer >= 1; got {workers!r}")
    return int(workers)


class _Borrowed(Executor):
    """A caller's executor: used, not closed."""

    def __init__(self, inner: Executor) -> None:
        self.inner = inner
        self.name = inner.name

    @property
    def workers(self) -> int:  # type: ignore[override]
        return self.inner.workers

    def bind(self, function: Callable):
        return self.inner.bind(function)

    def describe(self) -> dict[str, Any]:
        return self.inner.describe()


def resolve_executor(
    executor: Executor | str | None = None,
    *,
    workers: int | None = 1,
    scheduler: Any = None,
    map: Callable | None = None,
) -> Executor:
    """The executor for a job from the keywords of the public functions.

    Parameters
    ----------
    executor : Executor or {"serial", "processes", "dask"}, optional
        An executor (used and left open: the caller closes it) or a name.
    workers : int, optional
        Local processes (1: serial); with ``executor="processes"`` None means all cores.
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:port"``) or client: the Dask executor.
    map : callable, optional
        A map-like used as is (:class:`MapExecutor`; the older keyword).

    Returns
    -------
    Executor
        A context manager; leaving it releases what this call opened.

    Raises
    ------
    ParameterError
        Conflicting keywords, an unknown name, Dask not installed or the scheduler unreachable.
    """
    if executor == "dask":
        if scheduler is None:
            raise ParameterError("`executor='dask'` needs `scheduler` (an address or a Client)")
        executor = None
    given = [
        name
        for name, value in (("executor", executor), ("scheduler", scheduler), ("map", map))
        if value is not None
    ]
    if len(given) > 1:
        raise ParameterError(f"give one of `executor`, `scheduler`, `map`; got {', '.join(given)}")
    if given and workers not in (None, 1) and executor != "processes":
        raise ParameterError(
            f"give `workers` or `{given[0]}`, not both; got workers={workers} and {given[0]}"
        )
    if isinstance(executor, Executor):
        return _Borrowed(executor)
    if isinstance(executor, str):
        if executor not in EXECUTORS:
            raise ParameterError(
                f"`executor` must be one of {', '.join(EXECUTORS)}; got {executor!r}"
            )
        if executor == "serial":
            return SerialExecutor()
        return ProcessExecutor(workers)
    if executor is not None:
        raise ParameterError(
            f"`executor` must be an Executor or one of {', '.join(EXECUTORS)}; got {executor!r}"
        )
    if scheduler is not None:
        return DaskExecutor(scheduler)
    if map is not None:
        return MapExecutor(map)
    n = _check_workers(os.cpu_count() or 1 if workers is None else workers)
    return SerialExecutor() if n == 1 else ProcessExecutor(n)
