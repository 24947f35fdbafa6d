"""Progress of long loops: a record every interval with the fraction done and the time left,
on a fake clock (no test waits)."""

import logging

import pytest

from rrvctl.progress import Progress, format_duration, track


class FakeClock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


@pytest.mark.parametrize(
    ("seconds", "text"), [(8.4, "8 s"), (75.2, "1 min 15 s"), (3725, "1 h 02 min"), (-1, "0 s")]
)
def test_durations_read_as_minutes_and_seconds(seconds, text):
    assert format_duration(seconds) == text


def test_a_record_every_interval_with_fraction_and_time_left(caplog):
    clock = FakeClock()
    caplog.set_level(logging.INFO, logger="rrvctl.progress")
    with Progress(100, "GA", unit="generations", clock=clock, interval=15.0) as p:
        for _ in range(10):  # 10 generations of 1 s: no record before 15 s
            clock.now += 1.0
            p.update()
        assert caplog.messages == []
        for _ in range(10):  # 10 more: at 15 s the first record, then none until 30 s
            clock.now += 1.0
            p.update()
    assert caplog.messages == ["GA: 15 of 100 generations (15 %), about 1 min 25 s left"]


def test_a_resumed_run_estimates_from_the_steps_it_ran(caplog):
    clock = FakeClock()
    caplog.set_level(logging.INFO, logger="rrvctl.progress")
    p = Progress(100, "GA", unit="generations", initial=50, clock=clock, at_most=True)
    clock.now += 20.0  # 10 generations in 20 s: 2 s each, 40 left
    p.update(10)
    assert caplog.messages == ["GA: 60 of at most 100 generations (60 %), about 1 min 20 s left"]


def test_track_yields_every_item_and_records_the_points(caplog):
    clock = FakeClock()
    caplog.set_level(logging.INFO, logger="rrvctl.progress")
    seen = []
    for item in track(["a", "b", "c", "d"], "sweep", unit="points", clock=clock, interval=10):
        seen.append(item)
        clock.now += 6.0
    assert seen == ["a", "b", "c", "d"]
    # after b (12 s): a record; after d the loop is done: no record
    assert caplog.messages == ["sweep: 2 of 4 points (50 %), about 12 s left"]


def test_the_comfort_sweep_maps_in_batches_with_the_same_results(caplog):
    """The sweep's points mapped a batch of ``workers`` at a time: the results of one map, in
    order, and the progress moved after each batch."""
    from types import SimpleNamespace

    from rrvctl.reproduce.studies.comfort_speed_sweep import _map_with_progress

    calls = []

    class TwoWorkers:
        workers = 2

        def map(self, f, items):
            calls.append(list(items))
            return [f(x) for x in items]

    items = list(range(5))
    cells = _map_with_progress(
        TwoWorkers(), lambda x: x * x, items, SimpleNamespace(progress=False)
    )
    assert cells == [x * x for x in items]
    assert calls == [[0, 1], [2, 3], [4]]
