"""Progress of a long loop: a bar on a terminal, a timed line in a log.

Owns the progress of the GA's generations and of a study's points: a tqdm bar on stderr when
asked (``bar=True``; tqdm draws nothing off a terminal) and, whatever the bar, an INFO record
of the ``rrvctl.progress`` logger at most every :data:`PROGRESS_INTERVAL` seconds with the
fraction done and an estimate of the time left (the command line shows these records when
stderr is not a terminal: a log, CI). Must not: know what is iterated, or write to stderr
itself. The clock is a parameter, so the records can be tested without waiting.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterable, Iterator
from typing import Any

__all__ = ["PROGRESS_INTERVAL", "Progress", "format_duration", "track"]

PROGRESS_INTERVAL = 15.0
"""Shortest time between two progress records of one loop [s]."""

LOGGER = "rrvctl.progress"
"""Name of the logger of the timed progress records."""


def format_duration(seconds: float) -> str:
    """``75.2`` -> ``"1 min 15 s"``, ``3725`` -> ``"1 h 02 min"``, ``8.4`` -> ``"8 s"``."""
    s = max(0, round(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class Progress:
    """Progress of ``total`` steps of a loop named ``desc``.

    Parameters
    ----------
    total : int
        Steps of the loop (generations, points).
    desc : str
        What runs, e.g. ``"GA u1"``, ``"comfort sweep"``.
    unit : str
        Name of a step, e.g. ``"gen"``, ``"point"``.
    bar : bool
        Draw a tqdm bar on stderr (on a terminal only: tqdm's ``disable=None``).
    initial : int
        Steps already done (a resumed run); the estimate counts only the steps done here.
    interval : float
        Shortest time between two records [s].
    clock : callable
        Monotonic time [s] (``time.monotonic``; a fake one in tests).
    logger : logging.Logger, optional
        Default the ``rrvctl.progress`` logger.
    at_most : bool
        ``total`` is an upper bound (a GA that may stop early): the record says "of at most".

    Notes
    -----
    The time left is the mean time of the steps done so far times the steps left: the
    generations of a GA or the points of a sweep take similar times.
    """

    def __init__(
        self,
        total: int,
        desc: str,
        *,
        unit: str = "step",
        bar: bool = False,
        initial: int = 0,
        interval: float = PROGRESS_INTERVAL,
        clock: Callable[[], float] = time.monotonic,
        logger: logging.Logger | None = None,
        at_most: bool = False,
    ) -> None:
        self.total = int(total)
        self.desc = desc
        self.unit = unit
        self.done = int(initial)
        self._initial = int(initial)
        self._interval = float(interval)
        self._clock = clock
        self._start = self._last = clock()
        self._logger = logger or logging.getLogger(LOGGER)
        self._of = "of at most" if at_most else "of"
        self._bar: Any = None
        if bar:
            from tqdm import tqdm

            self._bar = tqdm(
                total=self.total, initial=self.done, desc=desc, unit=unit, leave=False,
                disable=None,
            )  # fmt: skip

    def message(self, now: float | None = None) -> str:
        """``"GA u1: 12 of 100 gen (12 %), about 3 min 20 s left"`` at time ``now`` [s]
        (default the clock's)."""
        fraction = self.done / self.total if self.total else 1.0
        text = (
            f"{self.desc}: {self.done} {self._of} {self.total} {self.unit} ({100 * fraction:.0f} %)"
        )
        here = self.done - self._initial
        if 0 < here and self.done < self.total:
            now = self._clock() if now is None else now
            left = (now - self._start) / here * (self.total - self.done)
            text += f", about {format_duration(left)} left"
        return text

    def update(self, n: int = 1, **postfix: Any) -> None:
        """``n`` more steps done: the bar moves; a record when :data:`PROGRESS_INTERVAL` has
        passed since the last one (or the start)."""
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
            if postfix:
                self._bar.set_postfix(postfix, refresh=False)
        now = self._clock()
        if now - self._last >= self._interval and self.done < self.total:
            self._last = now
            self._logger.info("%s", self.message(now))

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def track(
    items: Iterable[Any], desc: str, *, total: int | None = None, **kwargs: Any
) -> Iterator[Any]:
    """``items``, one at a time, with a :class:`Progress` of their count (``total``, default
    ``len(items)``) moved after each; ``kwargs`` go to :class:`Progress`."""
    items = list(items) if total is None else items
    count = len(items) if total is None else total  # type: ignore[arg-type]
    with Progress(count, desc, **kwargs) as progress:
        for item in items:
            yield item
            progress.update()
