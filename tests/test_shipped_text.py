"""What a user reads carries no internal words: no "shared/" paths, no "issue <number>", no
names of the project's internal notes (physics.md, control.md, STYLE.md): cite the published
sources instead.

Every text file of the repository's public parts (the package with its presets, the docs, the
README, the examples, the tests but this one, which spells the words out) is scanned; the
quick report is scanned in tests/test_reproduce.py with :func:`internal_words`.
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SHIPPED = ("rrvctl", "docs", "examples", "tests", "README.md")
SUFFIXES = {".py", ".toml", ".md", ".txt", ".ipynb", ".yml", ".yaml", ".json", ".html", ".cfg"}
INTERNAL = re.compile(
    r"shared/|\bissues?\s*#?\s*\d+|\b(physics|control|STYLE)\.md\b", re.IGNORECASE
)


def internal_words(text: str) -> list[str]:
    """The internal words in ``text``, each with a little context."""
    return [text[max(0, m.start() - 30) : m.end() + 30] for m in INTERNAL.finditer(text)]


def _shipped_files() -> list[Path]:
    files = []
    for name in SHIPPED:
        path = ROOT / name
        if path.is_file():
            files.append(path)
        else:
            files += [
                p
                for p in path.rglob("*")
                if p.is_file()
                and p.suffix in SUFFIXES
                and not any(part.startswith(".") or part == "__pycache__" for part in p.parts)
                and p != Path(__file__).resolve()
            ]
    return files


def test_the_pattern_catches_what_it_should():
    assert internal_words("see shared/reference/physics.md section 4")
    assert internal_words("Beyond the paper (issue 7): comfort")
    assert internal_words("fixed in Issue #12")
    assert internal_words("(physics.md section 7)") and internal_words("see STYLE.md")
    assert not internal_words("an issue of the paper's Table 3; shared by both wheels")


def test_no_internal_words_in_shipped_files():
    files = _shipped_files()
    assert len(files) > 50 and any(p.suffix == ".toml" for p in files)
    found = {
        str(p.relative_to(ROOT)): words
        for p in files
        if (words := internal_words(p.read_text(encoding="utf-8", errors="replace")))
    }
    assert not found
