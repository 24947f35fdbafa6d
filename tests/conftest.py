"""Shared fixtures: presets and models are built once per session (they are immutable); one Dask
LocalCluster serves every test of the Dask path."""

import logging
import warnings

import numpy as np
import pytest

from rrvctl.model import build_model
from rrvctl.presets import DEFAULT_PRESET, load_preset

VEHICLE_PRESETS = (
    "talebitooti2017_road_rail",
    "zhai2009_double_deck_coach",
    "iwnicki1998_manchester_benchmark",
)


def linear_ideal_run(model, profile, controller, *, dt, duration):
    """The simulator's run over ``profile`` at 7.5 m/s, linear contact and an ideal actuator
    force, with its time points and wheel inputs, for a ``forced_response`` reference.

    Returns
    -------
    run : SimulationResult
    timepts : ndarray, shape (n,)
        The run's steps [s].
    eta : ndarray, shape (4, n)
        The wheel irregularities at ``timepts`` [m].
    """
    from rrvctl.simulate import simulate

    run = simulate(
        model,
        profile,
        speed=7.5,
        duration=duration,
        dt=dt,
        contact="linear",
        controller=controller,
        actuator="ideal",
    )
    timepts = np.arange(round(duration / dt) + 1) * dt
    return run, timepts, profile.wheel_inputs(timepts, 7.5, model.params.vehicle.wheel_positions)


@pytest.fixture(scope="session")
def params():
    return load_preset(DEFAULT_PRESET)


@pytest.fixture(scope="session")
def model(params):
    return build_model(params)


@pytest.fixture(scope="session")
def rigid_model(params):
    return build_model(params, track="rigid")


@pytest.fixture(scope="session")
def dask_cluster():
    """A LocalCluster of two single-threaded workers, started and closed by the tests."""
    distributed = pytest.importorskip("distributed")
    for name in ("distributed", "tornado", "bokeh"):
        logging.getLogger(name).setLevel(logging.ERROR)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cluster = distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=False,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
    yield cluster
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cluster.close()


@pytest.fixture
def corner_ga():
    """A paper-formulation GA study result (``fig10_11_ga``): gains near the corner of its search
    box (Table 2's size), for the studies that take the paper's tuned PID as upstream."""
    from rrvctl.reproduce._study import StudyResult

    data = {
        "gains": {
            "u1": {"kp": 8.2e7, "ki": 1e6, "kd": 9.2e5},
            "u2": {"kp": 8e7, "ki": 1e6, "kd": 9e5},
        },
        "controller": {
            "derivative_time_constant_s": 1e-3,
            "sample_time_s": 1e-3,
            "actuator_time_constant_s": None,
            "force_limit_n": None,
            "measured": "displacement",
        },
        "settings": {"speed": 7.5, "duration": 2.0},
    }
    return StudyResult("fig10_11_ga", "t", "s", data=data)
