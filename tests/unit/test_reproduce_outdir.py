"""The report folder of ``rrvctl reproduce`` trusted no further than it can be checked: cache
entries and figures hashed, figure names confined, safe HTML, one run at a time, leftovers of a
killed run removed, permissions kept, a user's own report not overwritten."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from rrvctl._io import write_text_atomic
from rrvctl.cli import main
from rrvctl.exceptions import ParameterError
from rrvctl.reproduce import reproduce
from rrvctl.reproduce import runner as runner_module
from rrvctl.reproduce.report import markdown_to_html
from tests._hang import hang_guard

ROOT = Path(__file__).resolve().parents[2]

STAND_INS = textwrap.dedent(
    """
    import time
    from rrvctl.reproduce import Comparison, Study, StudyResult


    def figure(context, name):
        from rrvctl.plots import new_figure, save_figure

        fig, axes = new_figure(1, 1, height=1.0, width=1.5)
        axes[0, 0].plot([0, 1], [context.seed, 1])
        save_figure(fig, context.figures_dir / name)
        return name


    def study(key, summary="A *stand-in*.", pause=0.0):
        def compute(context):
            time.sleep(pause)
            return float(context.seed)

        def render(value, context):
            return StudyResult(
                key=key,
                title=f"Study {key}",
                summary=summary,
                comparisons=(Comparison("x", "m", None, value, 2.0),),
                figures=(figure(context, f"{key}.png"),),
            )

        return Study(key, compute, render)
    """
)


@pytest.fixture
def stand_ins(monkeypatch, tmp_path):
    (tmp_path / "stand_ins.py").write_text(STAND_INS)
    monkeypatch.syspath_prepend(str(tmp_path))
    import stand_ins as module

    registry = [
        module.study("a"),
        module.study("js", summary="[click](javascript:alert(1)) <script>x()</script> [ok](#a)"),
    ]
    monkeypatch.setattr(runner_module, "registered_studies", lambda: tuple(registry))
    return registry


def _entry(out, key):
    return out / ".cache" / f"{key}.json"


def test_a_tampered_cache_entry_is_recomputed(tmp_path, stand_ins, caplog):
    out = tmp_path / "r"
    first = reproduce(out, studies=["a"], progress=False)
    assert not first.studies["a"].cached
    assert reproduce(out, studies=["a"], progress=False).studies["a"].cached
    entry = json.loads(_entry(out, "a").read_text())
    entry["result"]["comparisons"][0]["linear"] = 123.0  # an edited value
    _entry(out, "a").write_text(json.dumps(entry))
    with caplog.at_level(logging.WARNING, logger="rrvctl"):
        again = reproduce(out, studies=["a"], progress=False)
    record = again.studies["a"]
    assert not record.cached and record.result.comparisons[0].linear == 0.0
    assert "a: recomputed, its cache entry had been modified" in caplog.text
    assert "Recomputed: its cache entry had been modified" in again.report_md.read_text()
    assert reproduce(out, studies=["a"], progress=False).studies["a"].cached  # repaired
    # an edited figure is recomputed too
    (out / "figures" / "a.png").write_bytes(b"\x89PNG\r\n\x1a\nnot the figure")
    record = reproduce(out, studies=["a"], progress=False).studies["a"]
    assert not record.cached and "a figure had been modified" in record.note


def test_figure_names_from_the_cache_are_confined_to_figures(tmp_path, stand_ins):
    out = tmp_path / "r"
    reproduce(out, studies=["a"], progress=False)
    entry = json.loads(_entry(out, "a").read_text())
    (tmp_path / "outside.png").write_bytes(b"x")
    entry["result"]["figures"] = ["../../outside.png"]
    entry["figures"] = {
        "../../outside.png": runner_module._file_hash(str(tmp_path / "outside.png"))
    }
    entry["content_sha256"] = runner_module._entry_hash(entry)  # even with a forged hash
    _entry(out, "a").write_text(json.dumps(entry))
    record = reproduce(out, studies=["a"], progress=False).studies["a"]
    assert not record.cached and "outside figures/" in record.note
    assert record.result.figures == ("a.png",)
    assert runner_module.safe_figure_name("fig3.png")
    for name in ("../x.png", "/etc/x.png", "a/b.png", ".hidden.png", "x.html", "x..png", 3):
        assert not runner_module.safe_figure_name(name)


def test_report_html_renders_no_script_and_no_javascript_link(tmp_path, stand_ins):
    page = reproduce(tmp_path / "r", studies=["js"], progress=False).report_html.read_text()
    assert "javascript:" not in page.replace("[click](javascript:alert(1))", "")
    assert 'href="javascript' not in page and "<script>" not in page
    assert "&lt;script&gt;x()&lt;/script&gt;" in page and '<a href="#a">ok</a>' in page
    assert "<em>x</em>" in markdown_to_html("*x*")


def test_leftovers_of_a_killed_run_are_removed(tmp_path, stand_ins):
    out = tmp_path / "r"
    reproduce(out, studies=["a"], progress=False)
    stale = [
        out / "figures" / ".rrvctl-tmp-a.png-1a2b3c4d1a2b3c4d.partial.png",  # a figure write
        out / ".cache" / ".rrvctl-tmp-a.json-0badf00d0badf00d.partial",  # killed (0 bytes)
        out / ".rrvctl-tmp-report.md-deadbeefdeadbeef.partial",
    ]
    for path in stale:
        path.write_bytes(b"")
    mine = out / "figures" / ".my.notes"
    mine.write_text("mine")
    reproduce(out, studies=["a"], progress=False)
    assert not any(path.exists() for path in stale)
    assert mine.read_text() == "mine"


def test_outputs_keep_an_existing_files_permissions(tmp_path, stand_ins):
    out = tmp_path / "r"
    reproduce(out, studies=["a"], progress=False)
    for name, mode in (("report.md", 0o600), ("results.json", 0o640)):
        (out / name).chmod(mode)
    reproduce(out, studies=["a"], seed=1, progress=False)
    assert json.loads((out / "results.json").read_text())["seed"] == 1
    assert (out / "report.md").stat().st_mode & 0o777 == 0o600
    assert (out / "results.json").stat().st_mode & 0o777 == 0o640
    plain = tmp_path / "plain.txt"
    write_text_atomic(plain, "a")
    plain.chmod(0o604)
    write_text_atomic(plain, "b")
    assert plain.read_text() == "b" and plain.stat().st_mode & 0o777 == 0o604


def test_a_users_own_report_is_not_overwritten(tmp_path, stand_ins, capsys):
    out = tmp_path / "r"
    out.mkdir()
    (out / "report.md").write_text("# my own notes\n")
    with pytest.raises(ParameterError, match=r"holds report.md that rrvctl did not write"):
        reproduce(out, studies=["a"], progress=False)
    assert (out / "report.md").read_text() == "# my own notes\n"
    assert sorted(p.name for p in out.iterdir()) == ["report.md"]  # nothing written
    reproduce(out, studies=["a"], progress=False, force=True)
    assert (out / "report.md").read_text().startswith("# rrvctl reproduce")
    reproduce(out, studies=["a"], progress=False)  # rrvctl's own now (the marker)
    (out / "report.md").write_text((out / "report.md").read_text() + "my addition\n")
    with pytest.raises(ParameterError, match=r"or that was edited since"):
        reproduce(out, studies=["a"], progress=False)


# --------------------------------------------------------------------------------------------
# one run at a time

HOLDER = textwrap.dedent(
    """
    import sys, time
    from pathlib import Path
    from rrvctl.reproduce._outdir import OutDirLock
    with OutDirLock(Path(sys.argv[1])):
        print("locked", flush=True)
        time.sleep(60)
    """
)

RUN = textwrap.dedent(
    """
    import sys
    sys.path.insert(0, sys.argv[3])
    import stand_ins
    from rrvctl.reproduce import runner
    runner.registered_studies = lambda: (stand_ins.study("a", pause=2.0),)
    from rrvctl.exceptions import ParameterError
    try:
        runner.reproduce(sys.argv[1], seed=int(sys.argv[2]), progress=False)
    except ParameterError as err:
        print("refused:", err)
    else:
        print("done")
    """
)


def test_a_second_run_into_a_busy_folder_is_refused_at_once(tmp_path, capsys):
    out = tmp_path / "r"
    out.mkdir()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    holder = subprocess.Popen(
        [sys.executable, "-c", HOLDER, str(out)], env=env, stdout=subprocess.PIPE, text=True
    )
    try:
        assert holder.stdout.readline().strip() == "locked"
        start = time.monotonic()
        code = main(["reproduce", "--quick", "--out", str(out)])
        assert time.monotonic() - start < 5
        err = capsys.readouterr().err
        assert code == 2 and err.count("\n") == 1
        assert f"is in use by another rrvctl reproduce (pid {holder.pid} on" in err
        assert not (out / "report.md").exists() and not (out / "results.json").exists()
    finally:
        holder.kill()
        holder.wait()
        holder.stdout.close()


def test_two_concurrent_runs_never_mix_their_seeds(tmp_path):
    (tmp_path / "stand_ins.py").write_text(STAND_INS)
    out = tmp_path / "r"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}

    def start(seed):
        return subprocess.Popen(
            [sys.executable, "-c", RUN, str(out), str(seed), str(tmp_path)],
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )

    runs = [start(0)]
    end = time.monotonic() + 60
    while not ((out / ".lock").exists() and (out / ".lock").read_text()):  # seed 0 is running
        assert time.monotonic() < end and runs[0].poll() is None
        time.sleep(0.02)
    runs.append(start(1))
    outcomes = [run.communicate(timeout=hang_guard(120)) for run in runs]
    said = [out_.strip() for out_, _ in outcomes]
    assert all(run.returncode == 0 for run in runs), [err for _, err in outcomes]
    assert said[0] == "done", said
    assert said[1].startswith("refused:") and f"(pid {runs[0].pid} on" in said[1], said
    winner = 0
    results = json.loads((out / "results.json").read_text())
    assert results["seed"] == winner
    assert results["studies"]["a"]["comparisons"][0]["linear"] == float(winner)
