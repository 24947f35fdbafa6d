"""The docs' tutorial runs as written: every Python block of docs/tutorial.md is in
docs/tutorial_session.py (the docs build checks that), and this test runs that script."""

import os
import subprocess
import sys
from pathlib import Path

SESSION = Path(__file__).resolve().parent.parent / "docs" / "tutorial_session.py"


def test_tutorial_session_runs(tmp_path):
    env = {**os.environ, "MPLBACKEND": "Agg"}
    done = subprocess.run(
        [sys.executable, str(SESSION)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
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
    run = {"cwd": tmp_path, "env": env, "capture_output": True, "text": True, "timeout": 600}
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
