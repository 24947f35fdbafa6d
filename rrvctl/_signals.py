"""SIGINT and SIGTERM: a clean stop of the command line and of the worker processes.

- The command line (:func:`handling_signals`): the first SIGINT raises :class:`KeyboardInterrupt`
  and the first SIGTERM :class:`Terminated` in the main thread, so every ``with`` and ``finally``
  on the way out runs (a process pool is terminated, an atomic write removes its temporary
  file, a checkpoint stays the last complete one); ``main`` turns them into one line and the
  exit codes 130 and 143. A second signal while that clean-up runs exits at once
  (:func:`os._exit`), so nothing can hang on a stuck clean-up; the same signal again within
  :data:`REPEAT_WINDOW` of the first is taken for the same one delivered twice (GNU
  ``timeout`` sends its signal to the command, then to the command's whole process group).
- Worker processes (:func:`quiet_worker`, a pool initializer): SIGINT ignored (a Ctrl-C in a
  terminal goes to the whole process group; the parent decides), SIGTERM the system's default,
  an immediate exit without a traceback. Not a Python handler: a pool's ``terminate`` holds
  the task queue's lock while it sends SIGTERM to a worker that may be about to wait on that
  lock, and a Python handler runs only between bytecodes, so a signal that lands just before
  the wait would never be acted on (measured: a hang in about one run in ten).
- :func:`blocked_for_fork`: the two signals are blocked while a pool starts its workers, so a
  worker never runs the parent's handlers before its initializer has installed its own; a
  signal that arrives meanwhile is delivered to the parent when the block is lifted.
"""

from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from types import FrameType

__all__ = [
    "EXIT_SIGINT",
    "EXIT_SIGTERM",
    "Terminated",
    "blocked_for_fork",
    "handling_signals",
    "quiet_worker",
]

EXIT_SIGINT = 128 + signal.SIGINT
"""Exit code after SIGINT (130), the shells' convention ``128 + signal number``."""

EXIT_SIGTERM = 128 + signal.SIGTERM
"""Exit code after SIGTERM (143)."""

_SIGNALS = (signal.SIGINT, signal.SIGTERM)

REPEAT_WINDOW = 0.5
"""Seconds after a signal within which the same signal again is the same one delivered twice,
not a second request to stop at once [s]."""


class Terminated(BaseException):
    """SIGTERM received (a :class:`BaseException`, like :class:`KeyboardInterrupt`, so that no
    ``except Exception`` swallows it)."""


def _in_main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def handling_signals() -> Iterator[None]:
    """Within the block, SIGINT and SIGTERM raise once, then force the exit (module docstring).

    Outside the main thread (where handlers cannot be installed) it does nothing. The previous
    handlers are restored on exit.
    """
    if not _in_main_thread():
        yield
        return
    received: list[tuple[int, float]] = []

    def handler(signum: int, frame: FrameType | None) -> None:
        now = time.monotonic()
        if received:  # a second signal during the clean-up of the first
            first, at = received[0]
            if signum == first and now - at < REPEAT_WINDOW:
                return  # the first one again (to the process, then to its group)
            os._exit(128 + signum)
        received.append((signum, now))
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Terminated

    previous = {s: signal.signal(s, handler) for s in _SIGNALS}
    try:
        yield
    finally:
        for s, old in previous.items():
            signal.signal(s, old)


def quiet_worker() -> None:
    """In a worker process: SIGINT ignored, SIGTERM the default (exit); then unblock both."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if hasattr(signal, "pthread_sigmask"):
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)


@contextlib.contextmanager
def blocked_for_fork() -> Iterator[None]:
    """SIGINT and SIGTERM blocked in the calling thread while workers are started (POSIX)."""
    if not hasattr(signal, "pthread_sigmask") or sys.platform == "win32":
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)
