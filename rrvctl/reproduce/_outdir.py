"""The output folder of ``rrvctl reproduce``: one run at a time, what it wrote, what it left.

- :class:`OutDirLock`: an exclusive lock on ``<out>/.lock`` (``flock`` on POSIX, ``msvcrt``
  on Windows) held for the whole run. A second run into the same folder is refused at once,
  with the holder's process id, host, start time and command (written into the lock file): two
  runs would otherwise mix their results (one run's ``results.json`` beside the other's
  figures). The operating system releases the lock when the holder exits, however it exits,
  so a killed run never leaves a stale lock. Advisory locks may not work across hosts on a
  network file system.
- :func:`remove_leftovers`: the temporary files of a killed run
  (``figures/.rrvctl-tmp-NAME.png-<16 hex>.partial.png`` and the like, names no user file has),
  removed under the lock at the next start; any other file stays.
- The marker ``<out>/.rrvctl-report.json`` records the SHA-256 of each report file rrvctl
  wrote: :func:`foreign_reports` names the report files in the folder that rrvctl did not
  write (a user's own ``report.md``), or that were edited since, which a run does not overwrite
  without ``force``.
"""

from __future__ import annotations

import hashlib
import json
import os
import platform
import sys
import time
from pathlib import Path
from typing import IO

from .._io import remove_stale_temporaries, write_text_atomic
from ..exceptions import ParameterError

__all__ = [
    "LOCK_FILE",
    "MARKER_FILE",
    "OutDirLock",
    "foreign_reports",
    "remove_leftovers",
    "write_marker",
]

LOCK_FILE = ".lock"
MARKER_FILE = ".rrvctl-report.json"
_MARKER_FORMAT = "rrvctl reproduce report files"


def _try_lock(handle: IO[str]) -> bool:
    if sys.platform == "win32":  # pragma: no cover - exercised on Windows only
        import msvcrt

        try:
            handle.seek(0)
            msvcrt.locking(handle.fileno(), msvcrt.LK_NBLCK, 1)
        except OSError:
            return False
        return True
    import fcntl

    try:
        fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return False
    return True


class OutDirLock:
    """Exclusive use of a report folder for one run (a context manager); see the module notes.

    Parameters
    ----------
    out_dir : Path
        The report folder (it must exist).
    """

    def __init__(self, out_dir: Path) -> None:
        self.path = Path(out_dir) / LOCK_FILE
        self._handle: IO[str] | None = None

    def __enter__(self) -> OutDirLock:
        handle = open(self.path, "a+", encoding="utf-8")  # held for the whole run
        if not _try_lock(handle):
            try:
                handle.seek(0)
                holder = handle.read().strip()
            except OSError:  # Windows: the holder's locked byte cannot be read
                holder = ""
            handle.close()
            try:
                info = json.loads(holder)
                who = (
                    f"pid {info['pid']} on {info['host']}, started {info['started']}: "
                    f"{info['command']}"
                )
            except (ValueError, KeyError, TypeError):
                who = "a process that has not said who it is yet"
            raise ParameterError(
                f"`out` folder {str(self.path.parent)!r} is in use by another rrvctl reproduce "
                f"({who}); wait for it to finish or choose another --out"
            )
        try:
            handle.seek(0)
            handle.truncate()
            handle.write(
                json.dumps(
                    {
                        "pid": os.getpid(),
                        "host": platform.node(),
                        "started": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
                        "command": " ".join(sys.argv) or "python",
                    }
                )
            )
            handle.flush()
        except OSError as err:  # a full disk: named by the lock file (a write error names none)
            handle.close()
            raise OSError(err.errno, err.strerror, str(self.path)) from err
        self._handle = handle
        return self

    def __exit__(self, *exc: object) -> None:
        handle, self._handle = self._handle, None
        if handle is not None:
            handle.seek(0)
            handle.truncate()  # the file stays (removing it would race with a waiting run)
            handle.close()  # releases the lock


def remove_leftovers(out_dir: Path, folders: tuple[str, ...]) -> list[Path]:
    """Temporary files of a killed run in ``out_dir`` and its ``folders``, removed (call it
    holding the :class:`OutDirLock`)."""
    removed = []
    for folder in (out_dir, *(out_dir / f for f in folders)):
        removed += remove_stale_temporaries(folder)
    return removed


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _legacy_signature(path: Path) -> bool:
    """A report file of an rrvctl run from before the marker existed (its closing line)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return False
    if path.name == "report.md":
        lines = text.rstrip().splitlines()
        return bool(lines) and lines[-1].startswith("*Generated by rrvctl ")
    if path.name == "report.html":
        return '<p class="provenance">Generated by rrvctl ' in text
    try:
        data = json.loads(text)
    except ValueError:
        return False
    return isinstance(data, dict) and "rrvctl" in data and "studies" in data


def _read_marker(out_dir: Path) -> dict[str, str] | None:
    try:
        data = json.loads((out_dir / MARKER_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("format") != _MARKER_FORMAT:
        return None
    files = data.get("files")
    return files if isinstance(files, dict) else None


def foreign_reports(out_dir: Path, names: tuple[str, ...]) -> list[str]:
    """The files among ``names`` in ``out_dir`` that rrvctl did not write or that changed
    since it wrote them."""
    marker = _read_marker(out_dir)
    foreign = []
    for name in names:
        path = out_dir / name
        if not path.exists():
            continue
        if marker is not None:
            ours = path.is_file() and marker.get(name) == _sha256(path)
        else:
            ours = path.is_file() and _legacy_signature(path)
        if not ours:
            foreign.append(name)
    return foreign


def write_marker(out_dir: Path, names: tuple[str, ...]) -> None:
    """Record the SHA-256 of the report files ``names`` just written."""
    files = {name: _sha256(out_dir / name) for name in names}
    write_text_atomic(
        out_dir / MARKER_FILE, json.dumps({"format": _MARKER_FORMAT, "files": files}) + "\n"
    )
