"""Atomic file writes: the one place where rrvctl writes a file it may be interrupted writing.

Every file the package produces (figures, simulation results, GA checkpoints, report and cache
files) is written to a temporary file in the target's folder and then renamed onto the target
with :func:`os.replace`, which is atomic on POSIX and Windows when both are on one file system.
An interrupted or failed write leaves the previous file as it was, never half a file.

The temporary file is created with mode ``0o666`` and the kernel applies the umask, so the
result has the permissions a plain ``open(path, "w")`` of a new file would give
(``0o666 & ~umask``); :func:`tempfile.mkstemp` would make it ``0o600``, private to the owner,
which is wrong for shared reports and figures. The umask is never read or changed (changing it,
even briefly, races with other threads creating files). Replacing an existing file gives it
these fresh permissions; it does not keep the old file's mode.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["atomic_path", "write_text_atomic"]

_ATTEMPTS = 100  # unique names to try before giving up, as tempfile's TMP_MAX


def _create_temporary(path: Path, suffix: str) -> Path:
    """A new, empty file ``.<name>.<random><suffix>`` next to ``path``, mode 0o666 & ~umask."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(_ATTEMPTS):
        tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}{suffix}")
        try:
            os.close(os.open(tmp, flags, 0o666))
        except FileExistsError:
            continue
        return tmp
    raise FileExistsError(f"no unused temporary name for {str(path)!r} after {_ATTEMPTS} tries")


@contextmanager
def atomic_path(
    path: str | os.PathLike, *, suffix: str = ".tmp", fsync: bool = False
) -> Iterator[Path]:
    """Yield a temporary path to write; on success it is renamed onto ``path``.

    Parameters
    ----------
    path : str or path-like
        The file to write. Its parent folders are created if missing.
    suffix : str, default ``".tmp"``
        Ending of the temporary file's name. Pass the target's extension when the writer infers
        the format from the name (matplotlib's ``savefig``) or appends one when it is missing
        (``np.savez`` given a name without ``.npz``).
    fsync : bool, default False
        Flush the temporary file to disk before the rename, so that after a power failure
        ``path`` holds either the old or the new content in full (for checkpoints).

    Yields
    ------
    pathlib.Path
        A new, empty file in ``path``'s folder, named ``.<name>.<random><suffix>``, with mode
        ``0o666 & ~umask``. Write it by name (opening it for writing truncates it and keeps the
        mode); do not delete or rename it.

    Notes
    -----
    If the block raises (including ``KeyboardInterrupt``), the temporary file is removed,
    ``path`` is left untouched and the exception propagates.

    Examples
    --------
    >>> with atomic_path("out/run.npz", suffix=".npz") as tmp:  # doctest: +SKIP
    ...     np.savez(tmp, time=time)
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = _create_temporary(path, suffix)
    try:
        yield tmp
        if fsync:
            handle = os.open(tmp, os.O_RDWR)  # write access: Windows' fsync needs it
            try:
                os.fsync(handle)
            finally:
                os.close(handle)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_text_atomic(
    path: str | os.PathLike, text: str, *, encoding: str = "utf-8", fsync: bool = False
) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_path`); return ``path``."""
    path = Path(path)
    with atomic_path(path, fsync=fsync) as tmp:
        with open(tmp, "w", encoding=encoding) as handle:
            handle.write(text)
    return path
