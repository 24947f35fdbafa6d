"""File input and output: the one place where rrvctl reads an input file and writes a file.

Input files (presets, track files, gains, measured profiles, GA checkpoints) are read and decoded
by :func:`read_text`, :func:`read_json` and :func:`read_toml`: a missing file, a directory, an
unreadable, binary, oversized or non-UTF-8 file is one :class:`~rrvctl.exceptions.ParameterError`
naming the file. Output paths are checked by :func:`check_output_path` before any work, and
:func:`output_format` maps an extension (case-insensitively) to a format.

Every file the package produces (figures, simulation results, GA checkpoints, report and cache
files) is written to a temporary file in the target's folder and then renamed onto the target
with :func:`os.replace`, which is atomic on POSIX and Windows when both are on one file system.
An interrupted or failed write leaves the previous file as it was, never half a file.

The temporary file is created with mode ``0o666`` and the kernel applies the umask, so the
result has the permissions a plain ``open(path, "w")`` of a new file would give
(``0o666 & ~umask``); :func:`tempfile.mkstemp` would make it ``0o600``, private to the owner,
which is wrong for shared reports and figures. The umask is never read or changed (changing it,
even briefly, races with other threads creating files). Replacing an existing file keeps its
permission bits (a 0600 report stays private): they are copied onto the temporary file before
the rename. Its owner and group are those of the writing process, as for any new file.

A killed process (SIGKILL, a power cut) can leave its temporary file behind. They are named
``.rrvctl-tmp-<name>-<16 hex digits>.partial<suffix>``, a prefix and an ending no user's file
has, and :func:`remove_stale_temporaries` removes those names, and only those, from a folder no
other process is writing to (optionally only those of one target file).

Input files must be regular files: a FIFO (which would block the reader until a writer comes),
a device (``/dev/zero``) or a directory is refused at once, before any byte is read.
"""

from __future__ import annotations

import errno
import os
import re
import secrets
import stat
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from .exceptions import ParameterError

__all__ = [
    "atomic_path",
    "is_temporary_name",
    "probe_folder",
    "remove_stale_temporaries",
    "write_text_atomic",
]

_ATTEMPTS = 100  # unique names to try before giving up, as tempfile's TMP_MAX


_TEMPORARY_PREFIX = ".rrvctl-tmp-"
_TEMPORARY_MARK = ".partial"


_TARGET_KEPT = 200
"""Characters of the target's name kept in its temporary's name: with the prefix, the random
part and a suffix it stays within the 255 bytes of a file name on common file systems."""


def _temporary_name(target: str, suffix: str) -> str:
    """``.rrvctl-tmp-<target>-<16 hex digits>.partial<suffix>`` (``target`` cut to 200
    characters)."""
    kept = target[:_TARGET_KEPT]
    return f"{_TEMPORARY_PREFIX}{kept}-{secrets.token_hex(8)}{_TEMPORARY_MARK}{suffix}"


def _create_temporary(path: Path, suffix: str, made: list[Path]) -> Path:
    """A new, empty file ``.rrvctl-tmp-<name>-<random>.partial<suffix>`` next to ``path``,
    mode 0o666 & ~umask.

    Its name goes into ``made`` before the file exists, so that an interruption (a signal's
    exception, which may come between any two bytecodes) once it does exist is cleaned up by
    the caller; a name that turns out to be another's file is taken out again.
    """
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0)
    for _ in range(_ATTEMPTS):
        tmp = path.with_name(_temporary_name(path.name, suffix))
        made.append(tmp)
        try:
            os.close(os.open(tmp, flags, 0o666))
        except FileExistsError:
            made.pop()
            continue
        return tmp
    raise FileExistsError(
        errno.EEXIST, f"no unused temporary name after {_ATTEMPTS} tries", str(path)
    )


@contextmanager
def atomic_path(
    path: str | os.PathLike, *, suffix: str = "", fsync: bool = False
) -> Iterator[Path]:
    """Yield a temporary path to write; on success it is renamed onto ``path``.

    Parameters
    ----------
    path : str or path-like
        The file to write. Its parent folders are created if missing.
    suffix : str, default ``""``
        Ending of the temporary file's name after ``.partial``. Pass the target's extension
        when the writer infers the format from the name (matplotlib's ``savefig``) or appends
        one when it is missing (``np.savez`` given a name without ``.npz``).
    fsync : bool, default False
        Flush the temporary file to disk before the rename, so that after a power failure
        ``path`` holds either the old or the new content in full (for checkpoints).

    Yields
    ------
    pathlib.Path
        A new, empty file in ``path``'s folder, named
        ``.rrvctl-tmp-<name>-<random>.partial<suffix>``, with mode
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
    made: list[Path] = []  # the temporary file, named before it exists (see _create_temporary)
    try:
        tmp = _create_temporary(path, suffix, made)
        yield tmp
        if fsync:
            handle = os.open(tmp, os.O_RDWR)  # write access: Windows' fsync needs it
            try:
                os.fsync(handle)
            finally:
                os.close(handle)
        try:
            os.chmod(tmp, stat.S_IMODE(os.stat(path).st_mode))  # keep an existing file's mode
        except FileNotFoundError:
            pass
        os.replace(tmp, path)
    except OSError as err:  # named by the target, not by the temporary file
        for tmp in made:
            tmp.unlink(missing_ok=True)
        if err.filename is None or err.filename in (*made, *map(str, made)):
            raise OSError(err.errno, err.strerror, str(path)) from err
        raise
    except BaseException:
        for tmp in made:
            tmp.unlink(missing_ok=True)
        raise


def probe_folder(folder: str | os.PathLike) -> None:
    """Create and remove a temporary file in ``folder``: raises the :class:`OSError` of a
    folder that does not accept a new file (read-only, full, no permission)."""
    made: list[Path] = []
    try:
        _create_temporary(Path(folder) / "probe", ".probe", made)
    finally:
        for probe in made:
            probe.unlink(missing_ok=True)


def write_text_atomic(
    path: str | os.PathLike, text: str, *, encoding: str = "utf-8", fsync: bool = False
) -> Path:
    """Write ``text`` to ``path`` atomically (see :func:`atomic_path`); return ``path``."""
    path = Path(path)
    with atomic_path(path, fsync=fsync) as tmp:
        with open(tmp, "w", encoding=encoding) as handle:
            handle.write(text)
    return path


_TEMPORARY = re.compile(r"^\.rrvctl-tmp-(?P<target>.+)-[0-9a-f]{16}\.partial(\.[A-Za-z0-9]+)?$")
"""Names :func:`_create_temporary` gives: ``.rrvctl-tmp-<name>-<16 hex digits>.partial<suffix>``."""


def is_temporary_name(name: str, target: str | None = None) -> bool:
    """Whether ``name`` is that of a temporary file of :func:`atomic_path` (of ``target``)."""
    match = _TEMPORARY.match(name)
    return match is not None and (target is None or match["target"] == target[:_TARGET_KEPT])


def remove_stale_temporaries(folder: str | os.PathLike, *, target: str | None = None) -> list[Path]:
    """Remove the temporary files of interrupted atomic writes from ``folder`` (not recursive).

    Only names :func:`atomic_path` gives are removed (``.rrvctl-tmp-<name>-<16 hex
    digits>.partial<suffix>``, regular files, not symbolic links): a user's ``.notes.20241231.txt``
    or ``.draft.12345678`` stays. Call it only while no other process writes into ``folder``
    (e.g. holding a lock on it): a temporary file being written is indistinguishable from a
    stale one.

    Parameters
    ----------
    folder : str or path-like
    target : str, optional
        Only the temporaries of the file of this name in ``folder`` (e.g. a checkpoint's).

    Returns
    -------
    list of Path
        The files removed.
    """
    removed = []
    try:
        entries = list(os.scandir(folder))
    except FileNotFoundError:
        return removed
    for entry in entries:
        if is_temporary_name(entry.name, target) and entry.is_file(follow_symlinks=False):
            Path(entry.path).unlink(missing_ok=True)
            removed.append(Path(entry.path))
    return removed


# --------------------------------------------------------------------------------------------
# reading input files: one place, one kind of error

__all__ += ["INPUT_LIMIT_BYTES", "check_input_file", "read_json", "read_text", "read_toml"]

INPUT_LIMIT_BYTES = 256 * 2**20
"""Largest input file read [bytes]: a measured profile of ~10 million rows fits; reading
``/dev/zero`` or a wrong, huge file stops here instead of filling the memory."""


def _describe(what: str, path: str | os.PathLike) -> str:
    return f"{what} {str(path)!r}"


def _not_regular(mode: int) -> str:
    """What a file of ``mode`` is when it is not a regular file (``""`` when it is)."""
    for test, kind in (
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return kind
    return "" if stat.S_ISREG(mode) else "a special file"


def _refusal(where: str, kind: str) -> str:
    if kind == "a directory":
        return f"{where} is a directory, not a file"
    return f"{where} is {kind}, not a regular file (read from a file, not a pipe or a device)"


def check_input_file(path: str | os.PathLike, *, what: str) -> Path:
    """Check that ``path`` is an existing regular file (symbolic links followed); return it.

    For readers that open the file themselves (``numpy.load``); :func:`read_text` and the
    others check it as they read.

    Raises
    ------
    rrvctl.exceptions.ParameterError
        Missing, or a directory, a FIFO, a device or a socket, naming ``what`` and the path.
    """
    where = _describe(what, path)
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise ParameterError(f"{where} does not exist") from None
    except OSError as err:
        raise ParameterError(f"{where} cannot be read: {err.strerror or err}") from None
    kind = _not_regular(mode)
    if kind:
        raise ParameterError(_refusal(where, kind))
    return Path(path)


def _read_bytes(path: str | os.PathLike, what: str) -> bytes:
    """The bytes of ``path``; every failure a :class:`ParameterError` naming ``what`` and path."""
    where = _describe(what, path)
    try:
        # O_NONBLOCK: opening a FIFO does not wait for a writer; it is refused below
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
        with open(fd, "rb", closefd=True) as handle:
            kind = _not_regular(os.fstat(fd).st_mode)
            if kind:
                raise ParameterError(_refusal(where, kind))
            data = handle.read(INPUT_LIMIT_BYTES + 1)
    except FileNotFoundError:
        parent = Path(path).parent
        reason = "does not exist"
        if not parent.is_dir():
            reason += f" (no folder {str(parent)!r})"
        raise ParameterError(f"{where} {reason}") from None
    except IsADirectoryError:
        raise ParameterError(f"{where} is a directory, not a file") from None
    except PermissionError:
        raise ParameterError(f"{where} cannot be read: permission denied") from None
    except OSError as err:
        raise ParameterError(f"{where} cannot be read: {err.strerror or err}") from None
    if len(data) > INPUT_LIMIT_BYTES:
        raise ParameterError(
            f"{where} is larger than {INPUT_LIMIT_BYTES // 2**20} MiB, the limit of an input "
            "file (is it the right file?)"
        )
    return data


def read_text(path: str | os.PathLike, *, what: str, encoding: str = "utf-8") -> str:
    """The text of an input file, decoded; every failure one clear :class:`ParameterError`.

    Parameters
    ----------
    path : str or path-like
    what : str
        How the message names the file, e.g. ``"`--gains` file"`` or ``"preset file"``.
    encoding : str, default ``"utf-8"``
        ``"utf-8-sig"`` also accepts (and drops) a byte-order mark.

    Raises
    ------
    rrvctl.exceptions.ParameterError
        Missing, a directory, unreadable, larger than :data:`INPUT_LIMIT_BYTES`, binary (a NUL
        byte) or not valid text in ``encoding`` (e.g. Latin-1): the message names ``what``,
        the path and the first bad byte with its line.
    """
    data = _read_bytes(path, what)
    where = _describe(what, path)
    nul = data.find(b"\0")
    if nul >= 0:
        raise ParameterError(f"{where} is a binary file, not text (a NUL byte at offset {nul})")
    try:
        return data.decode(encoding)
    except UnicodeDecodeError as err:
        line = data.count(b"\n", 0, err.start) + 1
        raise ParameterError(
            f"{where} is not {encoding.split('-sig')[0].upper()} text (byte "
            f"0x{data[err.start]:02x} on line {line}); save it as UTF-8"
        ) from None


def read_json(path: str | os.PathLike, *, what: str) -> object:
    """An input JSON file, parsed (see :func:`read_text` for the errors)."""
    import json

    return _read_parsed(path, what, json.loads, json.JSONDecodeError, "JSON")


def read_toml(path: str | os.PathLike, *, what: str) -> dict:
    """An input TOML file, parsed (see :func:`read_text` for the errors)."""
    import tomllib

    return _read_parsed(path, what, tomllib.loads, tomllib.TOMLDecodeError, "TOML")


def _read_parsed(
    path: str | os.PathLike,
    what: str,
    loads: Callable[[str], Any],
    decode_error: type[Exception],
    language: str,
) -> Any:
    """``loads`` of the text of ``path``; a syntax error or too deep a nesting is a
    :class:`ParameterError` naming the file (``language`` names the format in the message)."""
    text = read_text(path, what=what)
    try:
        return loads(text)
    except decode_error as err:
        raise ParameterError(f"{_describe(what, path)} is not valid {language}: {err}") from None
    except RecursionError:
        raise ParameterError(f"{_describe(what, path)} is nested too deeply") from None


# --------------------------------------------------------------------------------------------
# output paths: format from the extension, checked writable before any work

__all__ += ["OUTPUT_FORMATS", "check_output_path", "output_format"]

OUTPUT_FORMATS = {
    ".npz": "npz",
    ".csv": "csv",
    ".json": "json",
    ".png": "png",
    ".pdf": "pdf",
    ".svg": "svg",
}
"""File extension (lower case) -> output format; the extension is matched case-insensitively."""


def output_format(path: str | os.PathLike, allowed: tuple[str, ...], *, what: str) -> str:
    """The format ``path`` names by its extension (case-insensitive), one of ``allowed``.

    Raises
    ------
    rrvctl.exceptions.ParameterError
        No extension, or one that is not among ``allowed``.
    """
    suffix = Path(path).suffix.lower()
    fmt = OUTPUT_FORMATS.get(suffix)
    if fmt not in allowed:
        valid = ", ".join(f".{f}" for f in allowed)
        got = f"{suffix!r}" if suffix else "no extension"
        raise ParameterError(
            f"{what} must end in {valid} (the format comes from the extension); got "
            f"{str(path)!r} ({got})"
        )
    return fmt


def _name_max(folder: Path) -> int:
    """Longest file name in ``folder`` [bytes] (``NAME_MAX``; 255 where it cannot be asked)."""
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (AttributeError, OSError, ValueError):
        return 255


def check_output_path(path: str | os.PathLike, *, what: str) -> Path:
    """Check, before any work, that ``path`` can be written atomically; return it.

    The folder must exist and accept a new file (a probe file is created and removed at
    once: the only test that is right for read-only mounts, ACLs and root alike); ``path`` must
    not be a directory nor an existing special file (a device such as ``/dev/full``, a pipe),
    which the atomic rename would replace, and its name must fit the folder's file-name limit.

    Raises
    ------
    rrvctl.exceptions.ParameterError
        Naming ``what``, the path and what is wrong.
    """
    path = Path(path)
    where = _describe(what, path)
    parent = path.parent
    try:
        mode = os.stat(path).st_mode
    except (FileNotFoundError, NotADirectoryError):
        mode = None
    except OSError as err:  # a name too long, a loop of symbolic links, ...
        raise ParameterError(f"{where} cannot be written: {err.strerror or err}") from None
    if mode is not None and stat.S_ISDIR(mode):
        raise ParameterError(f"{where} is an existing directory; give a file name")
    if mode is not None and not stat.S_ISREG(mode):
        raise ParameterError(
            f"{where} exists and is not a regular file (a device or a pipe); give a file name"
        )
    if not parent.exists():
        raise ParameterError(f"{where}: the folder {str(parent)!r} does not exist")
    if not parent.is_dir():
        raise ParameterError(f"{where}: {str(parent)!r} is not a folder")
    name_max = _name_max(parent)
    if len(os.fsencode(path.name)) > name_max:
        raise ParameterError(
            f"{where} cannot be written: its file name is {len(os.fsencode(path.name))} bytes "
            f"long, above the {name_max} bytes of a file name in {str(parent)!r}"
        )
    made: list[Path] = []
    try:
        _create_temporary(path, ".probe", made)
    except OSError as err:
        if isinstance(err, PermissionError):
            reason = "permission denied"
        elif isinstance(err, FileNotFoundError):  # the folder is there: /proc, a dead mount
            reason = "it takes no new files"
        else:
            reason = err.strerror
        raise ParameterError(
            f"{where} cannot be written: the folder {str(parent)!r}: {reason or err}"
        ) from None
    finally:
        for probe in made:
            probe.unlink(missing_ok=True)
    return path
