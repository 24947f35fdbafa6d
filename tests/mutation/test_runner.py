"""The mutation runner's bookkeeping (fast, in the default run): a missing or ambiguous snippet
makes a mutant broken, never skipped; equivalent survivors are not counted; the 95 % rule."""

import re
from pathlib import Path

from .mutants import Mutant
from .run import Outcome, run_mutant, summary, table


def _mutant(original: str, **kw) -> Mutant:
    return Mutant("m", "pkg/mod.py", original, "x = 2", "an error", ("tests/none.py",), **kw)


def test_missing_or_repeated_snippet_is_broken(tmp_path: Path):
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "mod.py").write_text("x = 1\ny = 1\ny = 1\n")
    missing = run_mutant(_mutant("z = 1"), tmp_path, timeout=5)
    assert missing.status == "broken" and missing.killed_by == "snippet not found"
    repeated = run_mutant(_mutant("y = 1"), tmp_path, timeout=5)
    assert repeated.status == "broken" and repeated.killed_by == "snippet found 2 times"
    absent = run_mutant(Mutant("m", "pkg/no.py", "a", "b", "e", ("t",)), tmp_path, timeout=5)
    assert absent.status == "broken"
    assert (tmp_path / "pkg" / "mod.py").read_text() == "x = 1\ny = 1\ny = 1\n"


def test_summary_counts_equivalent_apart_and_fails_below_95_percent():
    def outcome(status, **kw):
        return Outcome(_mutant("x = 1", **kw), status, "t" if status == "killed" else "", 1.0)

    killed = [outcome("killed") for _ in range(19)]
    text, ok = summary([*killed, outcome("equivalent", equivalent="why")])
    assert ok and text.startswith("19 of 19 mutants killed (100.0 %)")
    text, ok = summary([*killed, outcome("survived")])
    assert ok and "19 of 20" in text  # exactly 95 %
    assert not summary([*killed[:18], outcome("survived"), outcome("survived")])[1]
    assert not summary([*killed, outcome("broken")])[1]
    assert "survives as it must: why" in table([outcome("equivalent", equivalent="why")])


def test_an_absolute_value_in_a_description_stays_in_its_table_cell():
    mutant = Mutant("m", "pkg/mod.py", "x", "y", "weighted by |W|, not |W|^2", ("t.py",))
    row = table([Outcome(mutant, "killed", "t.py", 1.0)]).splitlines()[-1]
    cells = re.split(r"(?<!\\)\|", row)[1:-1]
    assert len(cells) == 6 and cells[3].strip() == r"weighted by \|W\|, not \|W\|^2"
