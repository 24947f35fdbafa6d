"""Where numba keeps the compiled kernels: a writable place, or no on-disk cache at all.

The kernels are compiled with ``cache=True``, so a process loads them from disk in well under a
second instead of compiling them again (tens of seconds). Numba looks for a cache directory in
this order: ``NUMBA_CACHE_DIR``, the ``__pycache__`` folder next to the source, the user-wide
cache (``$XDG_CACHE_HOME/numba`` or ``~/.cache/numba``; ``~/Library/Caches`` on macOS,
``%LOCALAPPDATA%`` on Windows), and raises ``RuntimeError: cannot cache function ...: no
locator available`` at import when none is writable: in a read-only installation (a system
package, a container image) run with a read-only or missing home folder (a service account),
every simulation would fail.

:func:`jit_cache` checks the same places first and leaves numba's choice alone when one of them
works. Otherwise it points numba's cache at a private folder of the temporary directory,
``<tmp>/rrvctl-<user id>/numba`` (created with mode 0700 and used only if it belongs to the user
and nobody else can write to it: numba's cache index is a pickle, which a hostile writer could
abuse), and when that fails too it disables the on-disk cache with one note on stderr: the
kernels are then compiled in each process. Never an error.
"""

from __future__ import annotations

import functools
import os
import stat
import sys
import tempfile
from pathlib import Path

__all__ = ["jit_cache"]

_NOTE = (
    "rrvctl: note: no writable cache folder for the compiled kernels (the package folder, "
    "NUMBA_CACHE_DIR, the user cache and the temporary folder are read-only); they are compiled "
    "in each process, which adds tens of seconds to the first simulation. Set NUMBA_CACHE_DIR "
    "to a writable folder to avoid it."
)


def _writable(folder: Path) -> bool:
    """``folder`` exists or can be made, and a file can be created in it (numba's own test)."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _numba_would_find_one(source: Path) -> bool:
    """One of numba's own cache locations is writable for a kernel defined in ``source``."""
    from numba.core import config
    from numba.misc.appdirs import AppDirs

    candidates = [source.parent / "__pycache__"]
    if config.CACHE_DIR:
        candidates.insert(0, Path(config.CACHE_DIR))
    try:
        candidates.append(Path(AppDirs(appname="numba", appauthor=False).user_cache_dir))
    except (KeyError, OSError, RuntimeError):  # no home folder at all
        pass
    return any(_writable(folder) for folder in candidates)


def _private_temporary_cache() -> Path | None:
    """``<tmp>/rrvctl-<uid>/numba``, owned by the user and writable by nobody else, or None."""
    try:
        base = Path(tempfile.gettempdir()) / f"rrvctl-{os.getuid() if hasattr(os, 'getuid') else 0}"
        base.mkdir(mode=0o700, exist_ok=True)
        info = base.lstat()
        mine = not hasattr(os, "getuid") or info.st_uid == os.getuid()
        if not stat.S_ISDIR(info.st_mode) or not mine or info.st_mode & 0o022:
            return None
        folder = base / "numba"
        folder.mkdir(mode=0o700, exist_ok=True)
    except OSError:
        return None
    return folder if _writable(folder) else None


@functools.cache
def jit_cache(source: str | None = None) -> bool:
    """Whether to compile with ``cache=True``; points numba at a writable folder if needed.

    Parameters
    ----------
    source : str, optional
        A source file of the kernels (default: this package's ``simulate/_kernels.py``); its
        folder's ``__pycache__`` is numba's first choice.

    Returns
    -------
    bool
        True when numba has (now) a writable cache folder; False when there is none (a note was
        printed on stderr, once per process), and under ``NUMBA_OPT=0``, whose unoptimised
        kernels numba cannot cache.

    Notes
    -----
    Called when the kernel modules are imported, before their functions are decorated. When
    it sets ``numba.config.CACHE_DIR`` it does so for the whole process, as ``NUMBA_CACHE_DIR``
    would: there was no other place where numba could cache anything.
    """
    from numba.core import config

    if config.OPT == 0:
        # NUMBA_OPT=0 (a debugging build): the unoptimised code holds runtime addresses, which
        # numba cannot cache ("Cannot cache compiled function ... dynamic globals", a
        # NumbaWarning per kernel); compiled in each process instead, without a warning
        return False
    path = Path(source) if source else Path(__file__).parent / "simulate" / "_kernels.py"
    if _numba_would_find_one(path):
        return True
    folder = _private_temporary_cache()
    if folder is not None:
        config.CACHE_DIR = str(folder)
        return True
    print(_NOTE, file=sys.stderr)
    return False
