"""Size and range limits checked before any work, each with the reason it exists.

A request beyond these limits is refused at once with a :class:`~rrvctl.exceptions.ParameterError`
that names the parameter, the limit and why, instead of an allocation of terabytes, a run of hours
or a silently meaningless result. The limits are generous: each lies far beyond what the paper's
studies and the validation tests need.
"""

from __future__ import annotations

import dataclasses
import math
import os
from typing import Any

from .exceptions import ParameterError

__all__ = [
    "MAX_EVALUATIONS",
    "MAX_FREQUENCIES",
    "MAX_MODEL_DOFS",
    "MAX_SEEDS",
    "MAX_SKYHOOK_GAIN",
    "MAX_SPEED",
    "MAX_STEPS",
    "MIN_STEPS",
    "MODEL_FREQUENCY_LIMIT",
    "STEPS_PER_FEATURE",
    "TUNE_DURATION",
    "check_model_size",
    "check_time_grid",
    "dense_bytes",
    "frequency_range_warning",
    "max_workers",
    "memory_limit_bytes",
    "model_dofs",
]

MAX_SPEED = 150.0
"""Highest vehicle speed [m/s] (540 km/h). The fastest rail vehicles in service run at about
100 m/s; beyond that the moving-load model on a finite track without wave radiation is not
meant to hold, and the time step that resolves the irregularity shrinks as 1/V."""

MAX_FREQUENCIES = 100_000
"""Most frequencies of one response [-]: each is one sparse solve of the coupled model; 1e5
log-spaced points put ~10 000 on every decade, far more than any resonance peak needs."""

MIN_STEPS = 10
"""Fewest time steps of a simulation [-]: with fewer, the run says nothing (one step prints the
initial state)."""

MAX_STEPS = 50_000_000
"""Most time steps of a simulation [-]: ~5 minutes at the measured ~5 us per step of the default
model, longer for a longer track."""

STEPS_PER_FEATURE = 4
"""Fewest time steps over the shortest feature of the excitation (its shortest length passed at
the speed): with fewer, the wheels step over a dip or a flat without feeling it."""

MAX_WORK = 2e10
"""Most (degrees of freedom x time steps) of a simulation: at the measured ~5e7 per second of
the banded Newmark kernel on one core, about 7 minutes."""

TUNE_DURATION = (0.5, 60.0)
"""Range of the simulated time of a GA evaluation [s]: at least half a period of the ~1 Hz
car-body bounce the PID acts on, at most 20 times the paper's 3 s (each of the thousands of
evaluations runs it)."""

MAX_ACTUATOR_BANDWIDTH = 250.0
"""Highest servo bandwidth of a design actuator [Hz]: half the Nyquist frequency of the 1 kHz
controller. Electro-hydraulic and electro-mechanical secondary actuators of a few tens of kN
reach some 10-30 Hz; a faster servo than this is a loop faster than the one that samples it."""

MAX_ACTUATOR_FORCE = 500e3
"""Highest force rating of a design actuator [N]: several times a car body's weight on one
bogie, beyond any secondary-suspension actuator (ratings are some 5-50 kN)."""

MAX_STROKE = 0.3
"""Largest secondary stroke to the bump stops [m]: air and coil secondary springs allow some
30-100 mm; 0.3 m is more than any secondary suspension travel."""

MAX_SKYHOOK_GAIN = 1e12
"""Largest skyhook damping gain [N s/m in bounce, N s/rad in pitch]: some 4 million times the
critical damping of a car body's bounce (``2 sqrt(k m)``, about 2.4e5 N s/m for 14.8 t on 1 MN/m
of secondary stiffness), far into an unstable sampled loop, which the commands warn of. Larger
gains overflow the loop's frequency response in double precision (from about 1e150) and make
nothing but overflow."""

MODEL_FREQUENCY_LIMIT = 5000.0
"""Highest frequency the model is meant for [Hz]. The rail is a beam in vertical bending;
above some 5 kHz its cross-section deforms (web and foot bending) and no beam model of it holds
(D. Thompson, *Railway Noise and Vibration*, Elsevier 2009, ch. 3; K. Knothe and S. Grassie,
Veh. Syst. Dyn. 22 (1993) 209-262). The vehicle's rigid bodies and the Hertz contact lose their
meaning well before. A frequency range beyond is computed, with a warning."""


def frequency_range_warning(fmax_hz: float) -> str:
    """A one-line warning when a frequency range reaches above :data:`MODEL_FREQUENCY_LIMIT`,
    ``""`` otherwise.

    Parameters
    ----------
    fmax_hz : float
        Highest frequency of the range [Hz].
    """
    if fmax_hz <= MODEL_FREQUENCY_LIMIT:
        return ""
    return (
        f"`--fmax` {fmax_hz:g} Hz is above {MODEL_FREQUENCY_LIMIT:g} Hz, where the model's rail "
        "(a beam) and rigid bodies stop describing the vehicle and track: the response there "
        "is computed but means nothing physical"
    )


MAX_EVALUATIONS = 1_000_000
"""Most GA evaluations per channel (population x generations) [-]: at ~2 ms each, about half an
hour on one core; the paper's GA makes 2 000."""

MAX_SEEDS = 1_000
"""Most Monte Carlo runs of one comfort estimate [-]: the spread of the mean falls as
1/sqrt(n); 1 000 runs give it to ~3 % of one run's."""

MAX_MODEL_DOFS = 250_000
"""Most degrees of freedom of a coupled model [-], about 40 000 sleepers: assembling it takes
~30 s here and grows with it; from 30 sleepers on the results change by less than 1e-4 (the
sleeper-convergence test)."""

_DENSE_BYTES_PER_STATE2 = 40
"""Memory of a dense eigen-analysis of ``n`` states [bytes / n^2]: the real state matrix and its
copy (2 x 8), the complex eigenvectors (16) and LAPACK's work (~8)."""


def dense_bytes(n_dof: int) -> int:
    """Memory estimate of a dense eigen-analysis of a model of ``n_dof`` DOFs (``2 n_dof``
    states) [bytes]."""
    return _DENSE_BYTES_PER_STATE2 * (2 * n_dof) ** 2


def memory_limit_bytes() -> int:
    """Memory one request may plan to use [bytes]: ``RRVCTL_MEMORY_LIMIT`` (in GiB) if set,
    else half of this machine's physical memory (8 GiB if it cannot be read)."""
    text = os.environ.get("RRVCTL_MEMORY_LIMIT")
    if text:
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value) or value <= 0:
            raise ParameterError(
                f"environment variable RRVCTL_MEMORY_LIMIT must be a number of GiB > 0; got "
                f"{text!r}"
            )
        return int(value * 2**30)
    try:
        return os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE") // 2
    except (AttributeError, ValueError, OSError):  # not POSIX
        return 8 * 2**30


def max_workers() -> int:
    """Most worker processes [-]: 4 per core. More only add memory (each process holds its own
    copy of the model) and start-up time, never speed."""
    return 4 * max(1, os.cpu_count() or 1)


def model_dofs(params: Any, *, track: str = "elastic") -> int:
    """Degrees of freedom of the coupled model of ``params``, counted without building it.

    ``params`` is a :class:`~rrvctl.parameters.Parameters`, or a
    :class:`~rrvctl.parameters.Track` alone (then the track's count).

    The track's count is exact: it grows linearly with the number of sleepers, so it is
    extrapolated from the assembly of two short tracks of the same make-up.
    """
    from .model.track import track_matrices

    alone = not hasattr(params, "track")
    rail = params if alone else params.track
    vehicle = 0 if alone else 10  # car body, two bogies (bounce, pitch), four wheelsets
    if track == "rigid":
        return vehicle
    short = [track_matrices(dataclasses.replace(rail, n_sleepers=n)).n_dof for n in (16, 32)]
    per_sleeper = (short[1] - short[0]) / 16
    return vehicle + round(short[0] + per_sleeper * (rail.n_sleepers - 16))


def _size(n_bytes: float) -> str:
    for unit, scale in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes:.0f} B"


def check_model_size(params: Any, *, track: str = "elastic", dense: str | None = None) -> int:
    """Refuse a model too large to build, or (``dense``: what the command does with it) too
    large for a dense analysis in the memory limit; return its degrees of freedom.

    ``params`` is a :class:`~rrvctl.parameters.Parameters`, or a
    :class:`~rrvctl.parameters.Track` alone.

    Raises
    ------
    ParameterError
        Naming ``track.n_sleepers``, the size, the limit and the reason.
    """
    n_dof = model_dofs(params, track=track)
    sleepers = getattr(params, "track", params).n_sleepers
    if n_dof > MAX_MODEL_DOFS:
        raise ParameterError(
            f"`track.n_sleepers` = {sleepers} gives {n_dof} degrees of freedom, more than "
            f"{MAX_MODEL_DOFS} (about 40 000 sleepers): the assembly alone would take minutes, "
            "and from 30 sleepers on the results change by less than 1e-4"
        )
    if dense:
        states = 2 * n_dof
        need = dense_bytes(n_dof)
        limit = memory_limit_bytes()
        if need > limit:
            per_sleeper = max(1.0, (n_dof - 10) / max(sleepers, 1))
            most = int((math.sqrt(limit / _DENSE_BYTES_PER_STATE2) / 2 - 10) / per_sleeper)
            source = (
                "set by RRVCTL_MEMORY_LIMIT"
                if os.environ.get("RRVCTL_MEMORY_LIMIT")
                else "half this machine's memory; RRVCTL_MEMORY_LIMIT in GiB sets it"
            )
            advice = f"use at most about {most} sleepers" if most >= 16 else "raise the limit"
            raise ParameterError(
                f"`track.n_sleepers` = {sleepers} gives {n_dof} degrees of freedom: {dense} "
                f"of its {states} states needs about {_size(need)} of memory, more than the "
                f"{_size(limit)} limit ({source}); {advice}"
            )
    return n_dof


def check_time_grid(
    duration: float,
    dt: float,
    *,
    feature_time: float | None = None,
    n_dof: int | None = None,
) -> int:
    """Refuse a time grid that says nothing or runs for hours; return its number of steps.

    Parameters
    ----------
    duration : float
        Simulated time [s].
    dt : float
        Time step [s].
    feature_time : float, optional
        Time the wheels take over the excitation's shortest feature [s]: ``dt`` must resolve it
        in :data:`STEPS_PER_FEATURE` steps.
    n_dof : int, optional
        Degrees of freedom of the model, for the work limit :data:`MAX_WORK`.

    Raises
    ------
    ParameterError
        Naming ``duration`` or ``dt``, the limit and why.
    """
    n_steps = math.ceil(duration / dt - 1e-9)
    if n_steps < MIN_STEPS:
        raise ParameterError(
            f"`duration` = {duration:g} s is {n_steps} time step(s) of `dt` = {dt:g} s; a run "
            f"needs at least {MIN_STEPS} (give a longer duration or a smaller dt)"
        )
    if n_steps > MAX_STEPS:
        raise ParameterError(
            f"`duration` / `dt` = {duration:g} s / {dt:g} s = {n_steps:.3g} time steps, more "
            f"than {MAX_STEPS:.0e} (minutes to hours of run time; give a shorter duration or, "
            "if accuracy allows, a larger dt)"
        )
    if feature_time is not None and dt * STEPS_PER_FEATURE > feature_time:
        raise ParameterError(
            f"`dt` = {dt:g} s is too large for the excitation: its shortest feature passes in "
            f"{feature_time:.3g} s and needs at least {STEPS_PER_FEATURE} steps (dt <= "
            f"{feature_time / STEPS_PER_FEATURE:.3g} s)"
        )
    if n_dof is not None and n_dof * n_steps > MAX_WORK:
        raise ParameterError(
            f"`duration` / `dt` = {n_steps:.3g} steps of a {n_dof}-DOF model is "
            f"{n_dof * n_steps:.2g} DOF-steps, more than {MAX_WORK:.0e} (about 7 minutes at "
            "~5e7 DOF-steps/s); shorten the run or the track"
        )
    return n_steps
