"""The docs' tutorial runs as written: every Python block of docs/tutorial.md is in
docs/tutorial_session.py (the docs build checks that), and this test runs that script."""

import os
import subprocess
import sys
from pathlib import Path

from tests._hang import hang_guard

SESSION = Path(__file__).resolve().parent.parent / "docs" / "tutorial_session.py"


def _python(*args: str, cwd) -> subprocess.CompletedProcess:
    """This interpreter on ``args`` in ``cwd``, with a non-interactive matplotlib backend."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    return subprocess.run(
        [sys.executable, *args],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=hang_guard(600),
    )


def test_tutorial_session_runs(tmp_path):
    done = _python(str(SESSION), cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "carbody.bounce" in done.stdout


def test_the_python_control_check_of_the_exported_controller_runs(tmp_path):
    """The block of docs/cli.md that checks ``controller_ss`` with python-control alone, run
    as written on a fresh (small) design: it prints the margins ``tune`` reported."""
    import json
    import re

    text = (SESSION.parent / "cli.md").read_text(encoding="utf-8")
    section = text.split("{#check-controller-ss}", 1)[1]
    code = re.search(r"```python\n(.*?)```", section, re.S).group(1)
    argv = ["tune", "--population", "4", "--generations", "1", "--speeds", "5,20"]
    argv += ["--refine-evaluations", "300", "--json"]  # both loops cross 0 dB
    env = {**os.environ, "MPLBACKEND": "Agg"}
    run = {
        "cwd": tmp_path,
        "env": env,
        "capture_output": True,
        "text": True,
        "timeout": hang_guard(600),
    }
    made = subprocess.run([sys.executable, "-m", "rrvctl", *argv], **run)
    assert made.returncode == 0, made.stderr[-2000:]
    (tmp_path / "design.json").write_text(made.stdout)
    done = subprocess.run([sys.executable, "-c", code], **run)
    assert done.returncode == 0, done.stderr[-2000:]
    margins = json.loads(made.stdout)["margins"]
    printed = dict(line.split(": ", 1) for line in done.stdout.strip().splitlines())

    def num(value, spec):  # null in the JSON: an infinite margin (no crossover), inf here
        return format(float("inf") if value is None else value, spec)

    for channel in ("u1", "u2"):
        m = margins[channel]
        assert printed[channel] == (
            f"{num(m['gain_margin_db'], '.2f')} dB, {num(m['phase_margin_deg'], '.1f')} deg, "
            f"Ms {num(m['sensitivity_peak'], '.2f')}"
        )


README = SESSION.parent.parent / "README.md"
README_MAX_LINES = 220  # a page a newcomer reads in five minutes; the detail lives in docs/


def _anchors(markdown: str) -> set[str]:
    """The heading anchors of a Markdown page: explicit ``{#id}`` or Python-Markdown's slug."""
    import re
    import unicodedata

    found = set()
    for heading in re.findall(r"^#{1,6} +(.+?) *$", markdown, flags=re.M):
        explicit = re.search(r"\{#([\w-]+)\}$", heading)
        if explicit:
            found.add(explicit.group(1))
            continue
        text = unicodedata.normalize("NFKD", heading).encode("ascii", "ignore").decode()
        text = re.sub(r"[^\w\s-]", "", text).strip().lower()
        found.add(re.sub(r"[-\s]+", "-", text))
    return found


def test_readme_stays_short():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= README_MAX_LINES, (
        f"README.md has {len(lines)} lines (at most {README_MAX_LINES}): move detail into docs/"
    )


def test_readme_links_resolve():
    """The docs build checks the links of docs/ but not the README's: every relative link of
    the README names an existing file and, with ``#anchor``, a heading of that page."""
    import re

    text = README.read_text(encoding="utf-8")
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    local = [link for link in links if "://" not in link]
    assert len(local) >= 10
    for link in local:
        path, _, anchor = link.partition("#")
        target = README.parent / path
        assert target.is_file(), f"README.md links to {path}, which does not exist"
        if anchor:
            assert anchor in _anchors(target.read_text(encoding="utf-8")), (
                f"README.md links to {link}: no such heading in {path}"
            )


def test_readme_test_command_is_what_ci_runs():
    """The README tells a newcomer to run the suite as CI does: ``pip install ".[test]"``, then
    ``python -m pytest -n auto`` (the long runs with ``-m slow`` added)."""
    readme = README.read_text(encoding="utf-8")
    ci = (README.parent / ".ci" / "run").read_text(encoding="utf-8")
    assert 'pip install ".[test]" && python -m pytest -n auto\n' in readme
    assert 'pip install --quiet ".[test]"' in ci
    assert "\npython -m pytest -n auto\n" in ci
    assert "python -m pytest -m slow -n auto" in readme and "python -m pytest -m slow -n auto" in ci


def test_readme_python_example_runs(tmp_path):
    """The README's Python example runs as written."""
    import re

    blocks = re.findall(r"^```python\n(.*?)^```", README.read_text(encoding="utf-8"), re.M | re.S)
    assert len(blocks) == 1
    done = _python("-c", blocks[0], cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    loads, bounce_hz = done.stdout.strip().splitlines()[-2:]
    assert "[" in loads and float(bounce_hz) > 0
    assert list(tmp_path.iterdir()) == []
