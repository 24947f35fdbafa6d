"""How long a test waits for a child process before calling it hung.

These are guards against a hang, not speed checks: a run with numba's optimiser off
(``NUMBA_OPT=0``, the portability check of the kernels) is several times slower, so the guard
is scaled for it.
"""

import os

SLOWDOWN = 4 if os.environ.get("NUMBA_OPT") == "0" else 1


def hang_guard(seconds: float) -> float:
    """``seconds`` [s], the guard on an optimised build, scaled for an unoptimised one."""
    return seconds * SLOWDOWN
