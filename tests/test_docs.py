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
