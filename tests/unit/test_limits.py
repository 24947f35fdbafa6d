"""Size and range limits: the counts they rest on are exact, the boundaries where they say."""

import dataclasses
import os
import re

import pytest

from rrvctl import build_model, load_preset
from rrvctl.exceptions import ParameterError
from rrvctl.limits import (
    MAX_MODEL_DOFS,
    MAX_STEPS,
    MIN_STEPS,
    MODEL_FREQUENCY_LIMIT,
    STEPS_PER_FEATURE,
    check_model_size,
    check_time_grid,
    frequency_range_warning,
    max_workers,
    memory_limit_bytes,
    model_dofs,
)
from rrvctl.parameters import replace_path


@pytest.mark.parametrize("n", [16, 23, 40])
def test_model_dofs_counts_the_built_model_exactly(n):
    params = replace_path(load_preset(), "track.n_sleepers", n)
    assert model_dofs(params) == build_model(params).n_dof
    assert model_dofs(params, track="rigid") == build_model(params, track="rigid").n_dof == 10


def test_dense_memory_estimate_against_the_limit(monkeypatch):
    params = load_preset()  # 254 DOF: 508 states, 40 * 508^2 bytes = 9.85 MiB
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", str(9.9 / 1024))
    assert check_model_size(params, dense="the dense modal analysis") == 254
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", str(9.8 / 1024))
    with pytest.raises(ParameterError, match=r"needs about 9.8\d MiB of memory"):
        check_model_size(params, dense="the dense modal analysis")
    assert check_model_size(params) == 254  # no dense analysis: only the size limit
    monkeypatch.delenv("RRVCTL_MEMORY_LIMIT")
    assert memory_limit_bytes() > 2**28


def test_time_grid_boundaries():
    assert check_time_grid(MIN_STEPS * 1e-3, 1e-3) == MIN_STEPS
    with pytest.raises(ParameterError, match=r"`duration` = 0.009 s is 9 time step"):
        check_time_grid((MIN_STEPS - 1) * 1e-3, 1e-3)
    assert check_time_grid(MAX_STEPS * 1e-6, 1e-6) == MAX_STEPS
    with pytest.raises(ParameterError, match="more than 5e\\+07"):
        check_time_grid((MAX_STEPS + 1) * 1e-6, 1e-6)
    # the shortest feature passes in 4 ms: 1 ms steps resolve it in 4, 1.1 ms do not
    assert check_time_grid(1.0, 1e-3, feature_time=STEPS_PER_FEATURE * 1e-3) == 1000
    with pytest.raises(ParameterError, match=r"`dt` = 0\.0011 s is too large for the excitation"):
        check_time_grid(1.0, 1.1e-3, feature_time=STEPS_PER_FEATURE * 1e-3)
    with pytest.raises(ParameterError, match="DOF-steps"):
        check_time_grid(10.0, 1e-6, n_dof=3000)


def test_model_size_limit_is_exact_on_both_sides():
    """The preset's track alone: pinned ends, 2 elements per bay, end distance one spacing, so
    the rail has 2 (N + 1) elements, 2 N + 3 nodes, 2 (2 N + 3) - 2 free nodal values; with a
    sleeper and a ballast mass per sleeper, 6 N + 4 DOFs: N = 41 666 gives 250 000."""
    track = load_preset().track
    assert (track.boundary, track.elements_per_span) == ("pinned", 2)
    assert track.end_distance == track.sleeper_spacing
    at = dataclasses.replace(track, n_sleepers=41_666)
    assert MAX_MODEL_DOFS == 250_000
    assert check_model_size(at) == model_dofs(at) == 6 * 41_666 + 4 == MAX_MODEL_DOFS
    over = dataclasses.replace(track, n_sleepers=41_667)
    with pytest.raises(ParameterError, match=r"`track.n_sleepers` = 41667 gives 250006 degrees"):
        check_model_size(over)


def test_dense_memory_limit_is_exact_on_both_sides(monkeypatch):
    need = 40 * (2 * 254) ** 2  # bytes of the dense analysis of the preset's 508 states
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", repr(need / 2**30))
    assert memory_limit_bytes() == need
    assert check_model_size(load_preset(), dense="the dense modal analysis") == 254
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", repr((need - 1) / 2**30))
    assert memory_limit_bytes() == need - 1
    with pytest.raises(ParameterError, match="more than the"):
        check_model_size(load_preset(), dense="the dense modal analysis")


def test_advised_sleeper_count_fits_the_dense_memory_limit(monkeypatch):
    """9.8 MiB hold 40 (2 n)^2 bytes for n <= 253.4 DOFs: 6 N + 14 <= 253.4 gives N = 39."""
    params = load_preset()
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", str(9.8 / 1024))
    with pytest.raises(ParameterError, match=r"use at most about \d+ sleepers") as refused:
        check_model_size(params, dense="the dense modal analysis")
    most = int(re.search(r"at most about (\d+) sleepers", str(refused.value))[1])
    assert most == 39
    fits = dataclasses.replace(params, track=dataclasses.replace(params.track, n_sleepers=most))
    assert check_model_size(fits, dense="the dense modal analysis") == 6 * most + 14


@pytest.mark.skipif(not hasattr(os, "sysconf"), reason="POSIX sysconf")
def test_default_memory_limit_is_half_the_physical_memory(monkeypatch):
    monkeypatch.delenv("RRVCTL_MEMORY_LIMIT", raising=False)
    physical = os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    assert memory_limit_bytes() == physical // 2


@pytest.mark.parametrize("text", ["0", "-1", "inf", "nan", "lots"])
def test_memory_limit_must_be_a_finite_positive_number(monkeypatch, text):
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", text)
    with pytest.raises(ParameterError, match="RRVCTL_MEMORY_LIMIT must be a number of GiB > 0"):
        memory_limit_bytes()


def test_work_limit_is_exact_on_both_sides():
    """10 s in 1 us steps is 1e7 steps: 2000 DOFs make exactly the 2e10 DOF-steps allowed."""
    assert check_time_grid(10.0, 1e-6, n_dof=2000) == 10_000_000
    with pytest.raises(ParameterError, match="DOF-steps, more than 2e\\+10"):
        check_time_grid(10.0, 1e-6, n_dof=2001)


def test_frequency_warning_starts_above_the_model_limit():
    assert frequency_range_warning(MODEL_FREQUENCY_LIMIT) == ""
    assert "above 5000 Hz" in frequency_range_warning(5000.5)


def test_at_most_four_workers_per_core():
    assert max_workers() == 4 * (os.cpu_count() or 1)
