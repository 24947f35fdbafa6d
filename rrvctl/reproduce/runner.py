"""Run every study of the paper, cache each result by its inputs, and write the report.

:func:`reproduce` runs the studies of :func:`registered_studies` in order (a study after those
it ``requires``), each on the same :class:`~rrvctl.reproduce._study.Context`. A finished study
is kept in ``out_dir/.cache/<key>.json`` under a SHA-256 of its inputs; a rerun with the same
inputs reuses it, as long as its figures are still there and the entry and its figures are
unchanged (the entry holds a SHA-256 of its own content and of each figure: an edited entry or
figure is recomputed, and the run says so). The report files (``report.md``, ``report.html``,
``results.json``) are written only once every study has finished, each through a temporary
file and a rename: an interrupted run leaves the previous report as it was and the finished
studies cached. One run at a time uses a folder (:mod:`rrvctl.reproduce._outdir`).
"""

from __future__ import annotations

import ast
import functools
import hashlib
import inspect
import json
import logging
import math
import os
import platform
import re
import sys
import time
from collections.abc import Iterable, Sequence
from datetime import UTC, datetime
from importlib import metadata
from pathlib import Path
from types import ModuleType
from typing import Any

from .._io import probe_folder, write_text_atomic
from .._provenance import content_hash, json_ready, track_preset
from .._version import __version__
from ..exceptions import ParameterError
from ..parameters import Parameters, to_dict
from ..presets import DEFAULT_PRESET, load_preset
from ._outdir import OutDirLock, foreign_reports, remove_leftovers, write_marker
from ._study import Context, Study, StudyResult
from .report import FIGURES_DIR, Report, StudyRecord, render_html, render_markdown

_log = logging.getLogger(__name__)

__all__ = ["CACHE_DIR", "FIGURES_DIR", "Report", "StudyRecord", "registered_studies", "reproduce"]

_log = logging.getLogger(__name__)

CACHE_DIR = ".cache"
REPORT_FILES = ("report.md", "report.html", "results.json")

VERSION_PACKAGES = ("rrvctl", "numpy", "scipy", "control", "deap", "matplotlib", "numba", "tqdm")
"""Distributions whose versions the report records (with Python's)."""


def registered_studies() -> tuple[Study, ...]:
    """Every study of ``rrvctl reproduce``, in report order: the paper's model verification
    (Figs. 3-8), then the control studies (Figs. 10-14, Tables 2-3 and beyond): the
    :data:`rrvctl.reproduce.registry.STUDIES`."""
    from .registry import STUDIES

    return tuple(STUDIES)


def package_versions() -> dict[str, str]:
    """Versions of Python and of :data:`VERSION_PACKAGES` (``"not installed"`` if missing)."""
    versions = {"python": platform.python_version()}
    for name in VERSION_PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = __version__ if name == "rrvctl" else "not installed"
    return versions


# --------------------------------------------------------------------------------------------
# files


def _prepare_out_dir(out_dir: Path) -> None:
    too_long = [part for part in out_dir.parts if len(os.fsencode(part)) > 255]
    if too_long:  # refused before any folder of the path is made
        raise ParameterError(
            f"`out` folder {str(out_dir)!r} cannot be written: a name in it is "
            f"{len(os.fsencode(too_long[0]))} bytes long, above the 255 bytes of a file name"
        )
    if out_dir.exists() and not out_dir.is_dir():
        raise ParameterError(f"`out` must be a folder; {str(out_dir)!r} is an existing file")
    try:
        for sub in (out_dir, out_dir / FIGURES_DIR, out_dir / CACHE_DIR):
            sub.mkdir(parents=True, exist_ok=True)
        probe_folder(out_dir)
    except OSError as err:
        reason = err.strerror or type(err).__name__
        raise ParameterError(f"`out` folder {str(out_dir)!r} cannot be written: {reason}") from None


# --------------------------------------------------------------------------------------------
# selection, hashing, cache


def _select(registry: Sequence[Study], keys: Iterable[str] | None) -> list[Study]:
    """The studies to run in a valid order: those asked for, the ones they require, registry
    order otherwise."""
    by_key: dict[str, Study] = {}
    for study in registry:
        if study.key in by_key:
            raise ParameterError(f"study key {study.key!r} is registered twice")
        by_key[study.key] = study
    if keys is None:
        wanted = list(by_key)
    else:
        wanted = [keys] if isinstance(keys, str) else list(keys)
        for key in wanted:
            if key not in by_key:
                raise ParameterError(
                    f"`studies` must name registered studies ({', '.join(by_key)}); got {key!r}"
                )
    ordered: list[Study] = []
    state: dict[str, str] = {}

    def visit(key: str, chain: tuple[str, ...]) -> None:
        if state.get(key) == "done":
            return
        if state.get(key) == "visiting":
            raise ParameterError(f"studies require each other in a cycle: {' -> '.join(chain)}")
        if key not in by_key:
            raise ParameterError(f"study {chain[-2]!r} requires {key!r}, which is not registered")
        state[key] = "visiting"
        for upstream in by_key[key].requires:
            visit(upstream, (*chain, upstream))
        state[key] = "done"
        ordered.append(by_key[key])

    wanted_set = set(wanted)
    for key in by_key:  # registry order, not the order the keys were given in
        if key in wanted_set:
            visit(key, (key,))
    return ordered


def _file_hash(path: str | None) -> str:
    """SHA-256 of a regular file; ``""`` for none, a FIFO or a device (never read: a FIFO
    would block), which then counts as a changed file."""
    try:
        if not path or not os.path.isfile(path):
            return ""
        return hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return ""


def _helper_modules(module: ModuleType) -> list[ModuleType]:
    """The private sibling modules (``_name``) that ``module`` imports relatively."""
    try:
        tree = ast.parse(inspect.getsource(module))
    except (OSError, TypeError, SyntaxError):
        return []
    package = module.__name__.rpartition(".")[0]
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1 and node.module:
            if node.module.startswith("_"):
                helper = sys.modules.get(f"{package}.{node.module}")
                if helper is not None and helper not in found:
                    found.append(helper)
    return found


def study_source_hash(study: Study) -> str:
    """SHA-256 of the code of ``study``: the source of the module defining its ``compute``
    and of the private sibling modules it imports (a study's code is one of its inputs)."""
    func = inspect.unwrap(study.compute)
    module = sys.modules.get(getattr(func, "__module__", ""), None)
    try:
        path = inspect.getsourcefile(func)
    except TypeError:
        path = None
    digests = [_file_hash(path)]
    if module is not None:
        digests += [_file_hash(getattr(m, "__file__", None)) for m in _helper_modules(module)]
    return hashlib.sha256("".join(digests).encode()).hexdigest()


LIBRARY_SUFFIXES = (".py", ".toml")
"""Files of the installed package that :func:`library_source_hash` reads: its code and the
presets."""


@functools.cache
def library_source_hash(root: Path | None = None) -> str:
    """SHA-256 of the library a study runs on: every code and preset file of the package.

    The study modules themselves (``reproduce/studies/``) are left out: each study's key
    covers its own module and helpers (:func:`study_source_hash`), so that editing one study
    reruns that study alone, while a change anywhere else in rrvctl (a model, the simulator,
    the tuning) reruns every study, as it may change any of their numbers. Computed once a
    process.

    Parameters
    ----------
    root : Path, optional
        The package folder (default: the installed ``rrvctl``).
    """
    root = Path(__file__).resolve().parents[1] if root is None else Path(root)
    studies = root / "reproduce" / "studies"
    digest = hashlib.sha256()
    for path in sorted(p for p in root.rglob("*") if p.suffix in LIBRARY_SUFFIXES):
        if studies in path.parents or "__pycache__" in path.parts:
            continue
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(_file_hash(str(path)).encode())
    return digest.hexdigest()


def input_hash(
    study: Study, params: Parameters, *, quick: bool, seed: int, upstream: dict[str, str]
) -> str:
    """The cache key of ``study``: SHA-256 of everything its result depends on.

    Parameters
    ----------
    study : Study
    params : Parameters
    quick : bool
    seed : int
    upstream : dict of str to str
        Input hashes of the studies it requires, by key.

    Notes
    -----
    The key covers the study's key, every parameter (``to_dict(params)``), ``quick``,
    ``seed``, the rrvctl version, the required studies' hashes, the source of the study's
    module with the private helper modules it imports (:func:`study_source_hash`) and the rest
    of the package's code and presets (:func:`library_source_hash`). Not ``workers`` nor
    ``scheduler``: results do not depend on where they ran.
    """
    payload = {
        "key": study.key,
        "params": to_dict(params),
        "quick": bool(quick),
        "seed": int(seed),
        "rrvctl": __version__,
        "upstream": {key: upstream[key] for key in study.requires},
        "code": study_source_hash(study),
        "library": library_source_hash(),
    }
    text = json.dumps(payload, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()


def _plain(value: Any) -> Any:
    """JSON-ready copy (:func:`rrvctl._provenance.json_ready`), non-finite floats as None
    (strict JSON has no NaN)."""
    return json_ready(value, _finite_or_none)


def _finite_or_none(value: Any) -> Any:
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    return value


def to_json(payload: Any) -> str:
    """Strict JSON text of ``payload`` (see :func:`_plain`)."""
    return json.dumps(_plain(payload), indent=1, allow_nan=False)


def _cache_path(out_dir: Path, key: str) -> Path:
    return out_dir / CACHE_DIR / f"{key}.json"


_FIGURE_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*\.(png|svg|pdf)$")
"""A figure's file name: a plain name inside ``figures/`` (no folder, no ``..``)."""


def safe_figure_name(name: Any) -> bool:
    """``name`` is a plain file name ending in .png, .svg or .pdf, confined to ``figures/``."""
    return isinstance(name, str) and bool(_FIGURE_NAME.match(name)) and ".." not in name


def _entry_hash(entry: dict[str, Any]) -> str:
    return content_hash({k: v for k, v in entry.items() if k != "content_sha256"})


def _figure_hashes(out_dir: Path, names: Sequence[str]) -> dict[str, str]:
    return {name: _file_hash(str(out_dir / FIGURES_DIR / name)) for name in names}


def _load_cached(
    out_dir: Path, key: str, digest: str
) -> tuple[tuple[StudyResult, float] | None, str]:
    """``((result, compute_seconds), "")`` for a valid cache entry of ``key`` with hash
    ``digest``; ``(None, reason)`` otherwise, ``reason`` empty when there is simply no entry for
    these inputs (none, or one of other inputs) and saying what is wrong when the entry or a
    figure was modified, or a figure is missing."""
    path = _cache_path(out_dir, key)
    try:
        entry = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None, ""
    except (OSError, ValueError):
        return None, "its cache entry could not be read"
    if not isinstance(entry, dict) or entry.get("input_hash") != digest:
        return None, ""
    if entry.get("content_sha256") != _entry_hash(entry):
        return None, "its cache entry had been modified (content hash mismatch)"
    try:
        result = StudyResult.from_dict(entry["result"])
        seconds = float(entry["compute_seconds"])
        figures = dict(entry["figures"])
    except (ValueError, KeyError, TypeError):
        return None, "its cache entry is malformed"
    if result.key != key or not all(safe_figure_name(name) for name in result.figures):
        return None, "its cache entry names a figure outside figures/ or another study"
    for name in result.figures:
        if not (out_dir / FIGURES_DIR / name).is_file():
            return None, f"its figure {name} is missing"
    if _figure_hashes(out_dir, result.figures) != figures:
        return None, "a figure had been modified since it was made"
    return (result, seconds), ""


def _store(
    out_dir: Path, key: str, digest: str, result: StudyResult, seconds: float
) -> StudyResult:
    """Cache ``result``; return it as read back (so fresh and cached results are alike)."""
    bad = [name for name in result.figures if not safe_figure_name(name)]
    if bad:
        raise RuntimeError(
            f"study {key!r} names figure {bad[0]!r}: figures must be plain .png, .svg or .pdf "
            "file names in figures/"
        )
    entry = json.loads(
        to_json(
            {
                "input_hash": digest,
                "compute_seconds": seconds,
                "result": result.as_dict(),
                "figures": _figure_hashes(out_dir, result.figures),
            }
        )
    )
    entry["content_sha256"] = _entry_hash(entry)
    write_text_atomic(_cache_path(out_dir, key), to_json(entry))
    return StudyResult.from_dict(entry["result"])


# --------------------------------------------------------------------------------------------
# the run


def _show_progress(progress: bool | None) -> bool:
    if progress is not None:
        return bool(progress)
    isatty = getattr(sys.stderr, "isatty", None)
    return bool(isatty and isatty()) and not os.environ.get("CI")


def _check_int(name: str, value: Any, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParameterError(f"`{name}` must be an integer >= {low}; got {value!r}")
    if value < low:
        raise ParameterError(f"`{name}` must be an integer >= {low}; got {value}")
    return value


def _check_scheduler(scheduler: Any, workers: int) -> str | None:
    """``scheduler`` checked by connecting to it once (and closing): a bad address, or one
    given with ``workers`` > 1, fails before anything is written."""
    if scheduler is None:
        return None
    if not isinstance(scheduler, str):
        raise ParameterError(f"`scheduler` must be an address 'tcp://host:port'; got {scheduler!r}")
    from ..executors import resolve_executor

    with resolve_executor(workers=workers, scheduler=scheduler):
        pass
    return scheduler


def reproduce(
    out_dir: str | os.PathLike = "rrvctl-report",
    *,
    preset: str | Parameters = DEFAULT_PRESET,
    quick: bool = False,
    seed: int = 0,
    workers: int = 1,
    scheduler: str | None = None,
    progress: bool | None = None,
    studies: Iterable[str] | None = None,
    force: bool = False,
) -> Report:
    """Run the paper's studies and write ``report.md``, ``report.html``, ``results.json``.

    Parameters
    ----------
    out_dir : str or path
        Output folder (created if needed): the report files, ``figures/*.png`` and the cache
        ``.cache/``.
    preset : str or Parameters
        Vehicle preset name or ``.toml`` file (or a parameter set).
    quick : bool
        Fewer GA generations and coarser sweeps: a few minutes on 2 cores.
    seed : int
        Seed of every random choice (GA, random track), >= 0.
    workers : int
        Processes for the GA and the sweeps, >= 1; the results do not depend on it.
    scheduler : str, optional
        Address ``"tcp://host:port"`` of a Dask scheduler: run the GA and the sweeps on that
        cluster (needs ``rrvctl[dask]``; ``workers`` must then stay 1). The results do not
        depend on it and it does not enter the cache key: a run on a cluster reuses the
        studies a local run cached, and the other way round.
    progress : bool, optional
        Progress bars on stderr; default: when stderr is a terminal and ``CI`` is not set.
    studies : iterable of str, optional
        Keys of the studies to run (with the studies they require); default all of
        :func:`registered_studies`.
    force : bool
        Overwrite report files in ``out_dir`` that rrvctl did not write (or that were edited
        since): without it such a folder is refused.

    Returns
    -------
    Report

    Raises
    ------
    ParameterError
        Unknown preset or study, ``workers < 1``, ``seed < 0``, an ``out_dir`` that is a file
        or cannot be written, a ``scheduler`` that cannot be reached (or Dask not installed),
        ``scheduler`` with ``workers`` > 1, a folder holding a ``report.md``,
        ``report.html`` or ``results.json`` rrvctl did not write (without ``force``), a folder
        another run is using. Raised before anything is written.

    Notes
    -----
    Each finished study is cached in ``out_dir/.cache/<key>.json`` under
    :func:`input_hash`; a cached result is reused only if its figures exist and neither the
    entry nor a figure changed since (a changed one is recomputed, with a warning in the log
    and a note in the report). The three report files are written after the last study, each
    atomically, and recorded in ``out_dir/.rrvctl-report.json``. The run holds a lock on
    ``out_dir/.lock``: a second run into the same folder is refused at once, naming the first;
    temporary files a killed run left behind are removed at the start.
    """
    started = time.perf_counter()
    seed = _check_int("seed", seed, 0)
    workers = _check_int("workers", workers, 1)
    if not isinstance(quick, bool):
        raise ParameterError(f"`quick` must be True or False; got {quick!r}")
    if isinstance(preset, Parameters):
        params, preset_label = preset, preset.name
    else:
        params, preset_label = load_preset(str(preset)), str(preset)
    selected = _select(registered_studies(), studies)
    scheduler = _check_scheduler(scheduler, workers)
    if not isinstance(force, bool):
        raise ParameterError(f"`force` must be True or False; got {force!r}")
    out = Path(out_dir)
    _refuse_foreign_reports(out, force)
    _prepare_out_dir(out)
    with OutDirLock(out):
        _refuse_foreign_reports(out, force)  # again: a run may have finished meanwhile
        for path in remove_leftovers(out, (FIGURES_DIR, CACHE_DIR)):
            _log.info("removed %s, left by an interrupted run", path)
        return _run(
            out, selected, params, preset_label, quick, seed, workers, scheduler, progress, started
        )


def _refuse_foreign_reports(out: Path, force: bool) -> None:
    if not out.is_dir():
        return
    foreign = foreign_reports(out, REPORT_FILES)
    if foreign and force:
        _log.warning("overwriting %s in %s (--force)", ", ".join(foreign), out)
    elif foreign:
        raise ParameterError(
            f"`out` folder {str(out)!r} holds {', '.join(foreign)} that rrvctl did not write "
            "(or that was edited since): pass --force to overwrite, or choose another --out"
        )


def _run(
    out: Path,
    selected: list[Study],
    params: Parameters,
    preset_label: str,
    quick: bool,
    seed: int,
    workers: int,
    scheduler: str | None,
    progress: bool | None,
    started: float,
) -> Report:
    """The studies in order, then the report files (holding the folder's lock)."""
    show = _show_progress(progress)
    hashes: dict[str, str] = {}
    results: dict[str, StudyResult] = {}
    records: dict[str, StudyRecord] = {}
    from tqdm import tqdm

    with tqdm(
        total=len(selected), desc="reproduce", unit="study", disable=not show, leave=True
    ) as bar:
        for number, study in enumerate(selected, start=1):
            bar.set_postfix_str(study.key)
            tick = time.perf_counter()
            digest = input_hash(study, params, quick=quick, seed=seed, upstream=hashes)
            hashes[study.key] = digest
            cached, reason = _load_cached(out, study.key, digest)
            if reason:
                _log.warning("%s: recomputed, %s", study.key, reason)
            if cached is not None:
                result, compute_seconds = cached
                seconds = time.perf_counter() - tick
            else:
                _cache_path(out, study.key).unlink(missing_ok=True)  # its figures change now
                context = Context(
                    params=params,
                    preset=preset_label,
                    quick=quick,
                    seed=seed,
                    workers=workers,
                    figures_dir=out / FIGURES_DIR,
                    progress=show,
                    scheduler=scheduler,
                    upstream={key: results[key] for key in study.requires},
                )
                result = study.run(context)
                if result.key != study.key:
                    raise RuntimeError(
                        f"study {study.key!r} returned a result with key {result.key!r}"
                    )
                seconds = compute_seconds = time.perf_counter() - tick
                result = _store(out, study.key, digest, result, seconds)
            results[study.key] = result
            records[study.key] = StudyRecord(
                result=result,
                cached=cached is not None,
                seconds=seconds,
                compute_seconds=compute_seconds,
                input_hash=digest,
                note=f"Recomputed: {reason}." if reason else "",
            )
            bar.update(1)
            _log.info(  # a line per study where no bar is drawn (a log, CI)
                "reproduce: study %d of %d, %s: %s in %.0f s",
                number,
                len(selected),
                study.key,
                "from the cache" if cached is not None else "computed",
                seconds,
            )

    report = Report(
        out_dir=out,
        preset=preset_label,
        params_name=params.name,
        track_preset=track_preset(params),
        seed=seed,
        quick=quick,
        workers=workers,
        versions=package_versions(),
        run_time_s=time.perf_counter() - started,
        date=datetime.now(UTC).isoformat(timespec="seconds"),
        platform=platform.platform(),
        studies=records,
        scheduler=scheduler,
    )
    texts = {
        "results.json": to_json(report.as_dict()) + "\n",
        "report.md": render_markdown(report),
        "report.html": render_html(report),
    }
    for name in REPORT_FILES:
        write_text_atomic(out / name, texts[name])
    write_marker(out, REPORT_FILES)
    return report
