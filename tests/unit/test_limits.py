"""Size and range limits: the counts they rest on are exact, the boundaries where they say."""

import pytest

from rrvctl import build_model, load_preset
from rrvctl.exceptions import ParameterError
from rrvctl.limits import (
    MAX_STEPS,
    MIN_STEPS,
    STEPS_PER_FEATURE,
    check_model_size,
    check_time_grid,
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
