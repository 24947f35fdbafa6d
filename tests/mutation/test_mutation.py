"""The mutation check as a pytest run: ``pytest -m mutation`` (not in the default run nor in
``-m slow``; several minutes). See tests/mutation/run.py."""

from pathlib import Path

import pytest

from .mutants import MUTANTS
from .run import REQUIRED_KILL_RATE, ROOT, main


@pytest.mark.mutation
def test_every_snippet_is_in_the_source():
    """A mutant whose snippet moved is broken, never silently skipped."""
    for mutant in MUTANTS:
        text = (ROOT / mutant.file).read_text()
        assert text.count(mutant.original) == 1, (mutant.name, mutant.file)
    assert len(MUTANTS) >= 30
    assert len({m.name for m in MUTANTS}) == len(MUTANTS)


@pytest.mark.mutation
def test_mutation_check(tmp_path: Path):
    """At least 95 % of the mutants killed, none broken (the runner's exit status)."""
    assert REQUIRED_KILL_RATE == 0.95
    assert main(["--jobs", "2", "--markdown", str(tmp_path / "table.md")]) == 0
