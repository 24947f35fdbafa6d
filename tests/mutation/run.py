"""Mutation check: put each deliberate error of ``mutants.py`` into a copy of the package, run
the tests that must catch it, and report which test killed it.

Usage (from the repository root)::

    python tests/mutation/run.py                 # every mutant, one at a time
    python tests/mutation/run.py --jobs 2        # two copies in parallel
    python tests/mutation/run.py --only hertz-exponent ki-x3
    python tests/mutation/run.py --markdown table.md

The package and its tests are copied once into a temporary folder (per job); each mutant edits
its file there, runs its targeted tests (``pytest -x``: the first failure kills it) and the
file is restored. First the targeted tests run on the unmutated copy (the baseline): a test
that fails without a mutation would kill every mutant, so the check stops. A mutant whose
snippet is missing or not unique is reported as *broken*; the exit status is 1 if any mutant is
broken or fewer than 95 % are killed.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import os
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from tests.mutation.mutants import MUTANTS, Mutant  # noqa: E402

REQUIRED_KILL_RATE = 0.95
COPIED = ("rrvctl", "tests", "pyproject.toml")


@dataclass(frozen=True)
class Outcome:
    """What happened to one mutant.

    Attributes
    ----------
    mutant : Mutant
    status : {"killed", "survived", "equivalent", "broken"}
        ``"equivalent"``: a mutant declared equivalent survived, as it must.
    killed_by : str
        The failing test id (or ``timeout``, ``collection error ...``); the reason for a
        broken mutant; empty for a survivor.
    seconds : float
    """

    mutant: Mutant
    status: str
    killed_by: str
    seconds: float


def _copy_tree(dest: Path) -> Path:
    for name in COPIED:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        else:
            shutil.copy2(src, dest / name)
    return dest


def _pytest(workdir: Path, tests: tuple[str, ...], timeout: float) -> tuple[int | None, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(workdir)
    env["NUMBA_CACHE_DIR"] = str(workdir / ".numba_cache")
    env.setdefault("OMP_NUM_THREADS", "1")
    env.setdefault("OPENBLAS_NUM_THREADS", "1")
    cmd = [
        sys.executable, "-m", "pytest", "-x", "-q", "--no-header", "-rfE",
        "-p", "no:cacheprovider", "-m", "not mutation", *tests,
    ]  # fmt: skip
    try:
        proc = subprocess.run(
            cmd, cwd=workdir, env=env, capture_output=True, text=True, timeout=timeout
        )
    except subprocess.TimeoutExpired:
        return None, ""
    return proc.returncode, proc.stdout + proc.stderr


def _first_failure(output: str) -> str:
    for line in output.splitlines():
        for tag in ("FAILED ", "ERROR "):
            if line.startswith(tag):
                test = line[len(tag) :].split(" - ")[0].strip()
                return test if tag == "FAILED " else f"error in {test}"
    return "pytest failed (no test id in the output)"


def run_mutant(mutant: Mutant, workdir: Path, timeout: float) -> Outcome:
    """Apply ``mutant`` in ``workdir``, run its tests, restore the file."""
    start = time.perf_counter()
    path = workdir / mutant.file
    if not path.is_file():
        return Outcome(mutant, "broken", f"file {mutant.file} not found", 0.0)
    text = path.read_text()
    count = text.count(mutant.original)
    if count != 1:
        reason = "snippet not found" if count == 0 else f"snippet found {count} times"
        return Outcome(mutant, "broken", reason, 0.0)
    path.write_text(text.replace(mutant.original, mutant.replacement))
    try:
        code, output = _pytest(workdir, mutant.tests, timeout)
    finally:
        path.write_text(text)
    seconds = time.perf_counter() - start
    if code is None:
        return Outcome(mutant, "killed", f"timeout after {timeout:g} s", seconds)
    if code == 0:
        if mutant.equivalent:
            return Outcome(mutant, "equivalent", "", seconds)
        return Outcome(mutant, "survived", "", seconds)
    if code in (4, 5):  # usage error (a test id that does not exist) or nothing collected
        return Outcome(mutant, "broken", f"pytest exit {code}: bad test selection", seconds)
    return Outcome(mutant, "killed", _first_failure(output), seconds)


def baseline(workdir: Path, mutants: list[Mutant], timeout: float) -> None:
    """Run every targeted test once on the unmutated copy; exit if one fails."""
    tests = tuple(dict.fromkeys(t for m in mutants for t in m.tests))
    code, output = _pytest(workdir, tests, timeout * 4)
    if code != 0:
        print(output[-4000:])
        sys.exit(
            "baseline failed: the targeted tests do not pass on the unmutated package "
            f"({_first_failure(output) if code else 'timeout'})"
        )


def _cell(text: str) -> str:
    """``text`` in a table cell: a ``|`` (an absolute value) must not end the cell."""
    return text.replace("|", "\\|")


def table(outcomes: list[Outcome]) -> str:
    """Markdown table: mutant, file, error, result, killed by."""
    lines = [
        "| # | mutant | file | deliberate error | result | killed by |",
        "|---|---|---|---|---|---|",
    ]
    for i, o in enumerate(outcomes, 1):
        who = f"`{o.killed_by}`" if o.killed_by else "-"
        if o.status == "equivalent":
            who = f"survives as it must: {_cell(o.mutant.equivalent)}"
        lines.append(
            f"| {i} | `{o.mutant.name}` | `{o.mutant.file}` | {_cell(o.mutant.description)} | "
            f"{o.status} | {who} |"
        )
    return "\n".join(lines)


def summary(outcomes: list[Outcome]) -> tuple[str, bool]:
    killed = sum(o.status == "killed" for o in outcomes)
    broken = [o.mutant.name for o in outcomes if o.status == "broken"]
    survived = [o.mutant.name for o in outcomes if o.status == "survived"]
    equivalent = [o.mutant.name for o in outcomes if o.status == "equivalent"]
    valid = len(outcomes) - len(broken) - len(equivalent)
    rate = killed / valid if valid else 0.0
    text = (
        f"{killed} of {valid} mutants killed ({100 * rate:.1f} %); "
        f"survived: {', '.join(survived) or 'none'}; "
        f"equivalent (survived, not counted): {', '.join(equivalent) or 'none'}; "
        f"broken: {', '.join(broken) or 'none'}"
    )
    return text, not broken and rate >= REQUIRED_KILL_RATE


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--only", nargs="+", metavar="NAME", help="run only these mutants")
    parser.add_argument("--jobs", type=int, default=1, help="copies run in parallel (default 1)")
    parser.add_argument(
        "--timeout", type=float, default=300.0, help="seconds per mutant (default 300)"
    )
    parser.add_argument("--no-baseline", action="store_true", help="skip the unmutated run")
    parser.add_argument("--markdown", type=Path, help="also write the table to this file")
    args = parser.parse_args(argv)
    mutants = list(MUTANTS)
    if args.only:
        unknown = sorted(set(args.only) - {m.name for m in mutants})
        if unknown:
            parser.error(f"unknown mutant(s): {', '.join(unknown)}")
        mutants = [m for m in mutants if m.name in args.only]
    jobs = max(1, min(args.jobs, len(mutants)))
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="rrvctl-mutation-") as tmp:
        dirs = [_copy_tree(Path(tmp) / f"copy{j}") for j in range(jobs)]
        if not args.no_baseline:
            baseline(dirs[0], mutants, args.timeout)
            print(f"baseline passed ({time.perf_counter() - start:.0f} s)", flush=True)
        outcomes: list[Outcome | None] = [None] * len(mutants)
        free = list(dirs)

        def work(i: int) -> Outcome:
            workdir = free.pop()
            try:
                return run_mutant(mutants[i], workdir, args.timeout)
            finally:
                free.append(workdir)

        with cf.ThreadPoolExecutor(jobs) as pool:
            futures = {pool.submit(work, i): i for i in range(len(mutants))}
            for future in cf.as_completed(futures):
                i = futures[future]
                o = future.result()
                outcomes[i] = o
                print(
                    f"[{sum(x is not None for x in outcomes)}/{len(mutants)}] {o.mutant.name}: "
                    f"{o.status} {o.killed_by} ({o.seconds:.0f} s)",
                    flush=True,
                )
    done = [o for o in outcomes if o is not None]
    text = table(done)
    line, ok = summary(done)
    print()
    print(text)
    print()
    print(f"{line} in {time.perf_counter() - start:.0f} s")
    if args.markdown:
        args.markdown.write_text(text + "\n\n" + line + "\n")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
