"""``rrvctl reproduce``: the quick run end to end, its cache, its report and its errors.

One quick run of every registered study (``rrvctl reproduce --quick --workers 2``, in-process
as the console script runs it) is shared by the module; the cache and failure tests use small
stand-in studies through the API, so they cost nothing.
"""

import html
import json
import time
from pathlib import Path

import pytest

from rrvctl.cli import main
from rrvctl.exceptions import ParameterError
from rrvctl.reproduce import Comparison, Study, StudyResult, Table, input_hash, reproduce
from rrvctl.reproduce import runner as runner_module
from rrvctl.reproduce.report import MISSING, format_value
from rrvctl.reproduce.runner import registered_studies

PNG = b"\x89PNG\r\n\x1a\n"
PAPER_STUDIES = {
    "fig3_sleepers": "fig3_sleepers.png",
    "fig5_stiff_vs_rigid": "fig5_stiff_vs_rigid.png",
    "fig6_7_wheel_flat": "fig6_7_wheel_flat.png",
    "fig8_rigid_vs_coupled": "fig8_rigid_vs_coupled.png",
}
RUN_FIELDS = {"cached", "seconds", "compute_seconds"}


def _run_cli(out, *extra):
    start = time.perf_counter()
    code = main(["reproduce", "--quick", "--out", str(out), "--workers", "2", *extra])
    return code, time.perf_counter() - start


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce") / "report"
    code, seconds = _run_cli(out)
    assert code == 0
    results = json.loads((out / "results.json").read_text())
    return out, results, seconds


def _numbers(results):
    return {
        key: {k: v for k, v in study.items() if k not in RUN_FIELDS}
        for key, study in results["studies"].items()
    }


def test_results_json_header(quick_run):
    _, results, _ = quick_run
    assert results["preset"] == "talebitooti2017_road_rail"
    assert results["track_preset"] == "zhai2004_ballasted_track"
    assert results["seed"] == 0 and results["quick"] is True
    assert results["workers"] == 2 and results["scheduler"] is None
    assert results["run_time_s"] > 0
    assert {"python", "rrvctl", "numpy", "scipy", "control", "deap", "matplotlib", "numba"} <= set(
        results["versions"]
    )
    assert results["rrvctl"] == results["versions"]["rrvctl"]


def test_every_registered_study_reports_paper_linear_and_nonlinear(quick_run):
    _, results, _ = quick_run
    keys = [s.key for s in registered_studies()]
    assert list(results["studies"]) == keys
    assert set(PAPER_STUDIES) <= set(keys)
    for key, study in results["studies"].items():
        assert study["key"] == key and study["title"] and study["summary"]
        assert study["cached"] is False and study["seconds"] > 0
        assert study["comparisons"], key
        for c in study["comparisons"]:
            assert {"quantity", "unit", "paper", "linear", "nonlinear"} <= set(c), key
        values = [(c["linear"], c["nonlinear"]) for c in study["comparisons"]]
        assert any(v is not None for pair in values for v in pair), key
    for key in ("fig3_sleepers", "fig6_7_wheel_flat"):  # the paper states numbers here
        assert any(c["paper"] is not None for c in results["studies"][key]["comparisons"])


def test_every_figure_exists_and_is_a_png(quick_run):
    out, results, _ = quick_run
    for key, name in PAPER_STUDIES.items():
        assert name in results["studies"][key]["figures"]
    for study in results["studies"].values():
        assert study["figures"], study["key"]
        for name in study["figures"]:
            assert (out / "figures" / name).read_bytes()[:8] == PNG, name


def test_reports_mention_every_study(quick_run):
    out, results, _ = quick_run
    md = (out / "report.md").read_text()
    page = (out / "report.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    for study in results["studies"].values():
        assert study["title"] in md
        assert html.escape(study["title"]) in page
        for name in study["figures"]:
            assert f"(figures/{name})" in md and f'src="figures/{name}"' in page
    assert "| Quantity | Unit | Paper | Linear | Nonlinear | Note |" in md
    for word in ("seed", "preset", "numba", "run time"):
        assert word in md and word in page
    assert not list(out.glob(".rrvctl-tmp-*"))  # no temporary file left behind


def test_paper_study_values_are_physical(quick_run):
    _, results, _ = quick_run
    studies = results["studies"]
    fig3 = {c["quantity"].split(" within")[0]: c for c in studies["fig3_sleepers"]["comparisons"]}
    converged = fig3["sleepers for car-body peaks"]
    assert converged["paper"] == 40 and converged["nonlinear"] <= 40
    flat = {c["quantity"]: c for c in studies["fig6_7_wheel_flat"]["comparisons"]}
    assert flat["static wheel load P0"]["nonlinear"] == pytest.approx(82.0, rel=1e-9)
    assert flat["minimum wheel-rail force"]["nonlinear"] == 0.0
    assert flat["minimum wheel-rail force"]["linear"] < 0.0  # the linear contact pulls
    assert 2.0 < flat["impact factor peak / P0"]["nonlinear"] < 5.0
    fig8 = {c["quantity"]: c for c in studies["fig8_rigid_vs_coupled"]["comparisons"]}
    gap = fig8["difference of the peak car-body displacement, coupled vs rigid"]
    assert abs(gap["nonlinear"]) < 3.0  # [%]: the track is ~100 x stiffer than the suspension
    assert fig8["difference of the peak wheel 1 force, coupled vs rigid"]["nonlinear"] < 0.0


def test_notes_common_to_a_table_are_said_once_above_it(quick_run):
    """No note repeated down a table: what holds for every row is the study's
    ``comparison_note``, printed once above the table."""
    from collections import Counter

    out, results, _ = quick_run
    md = (out / "report.md").read_text()
    for key, study in results["studies"].items():
        notes = Counter(c["note"] for c in study["comparisons"] if c["note"])
        assert max(notes.values(), default=0) <= 4, (key, notes.most_common(1))
        if study["comparison_note"]:
            assert md.count(study["comparison_note"].strip()) == 1, key
            note_at = md.index(study["comparison_note"].strip())
            assert md.index("| Quantity |", note_at) > note_at
    table = results["studies"]["controller_comparison"]
    assert not any(c["note"] for c in table["comparisons"])
    assert "Peak:" in table["comparison_note"] and "rms:" in table["comparison_note"]


def test_the_report_carries_no_internal_words(quick_run):
    from tests.test_shipped_text import internal_words

    out, _, _ = quick_run
    for name in ("report.md", "report.html", "results.json"):
        assert not internal_words((out / name).read_text()), name


def test_second_run_is_served_from_the_cache(quick_run, capsys):
    out, first, first_seconds = quick_run
    before = (out / "report.md").read_text()
    code, seconds = _run_cli(out)
    assert code == 0
    assert "report.md" in capsys.readouterr().out
    second = json.loads((out / "results.json").read_text())
    assert all(s["cached"] for s in second["studies"].values())
    assert seconds < 0.25 * first_seconds
    assert _numbers(second) == _numbers(first)
    assert (out / "report.md").read_text() != before  # the header says "from the cache"


# --------------------------------------------------------------------------------------------
# the cache and failures, on stand-in studies


def _figure(context, name):
    from rrvctl.plots import new_figure, save_figure

    fig, axes = new_figure(1, 1, height=1.0, width=1.5)
    axes[0, 0].plot([0, 1], [context.seed, 1])
    save_figure(fig, context.figures_dir / name)
    return name


def _stand_in(key, *, fail=False, calls=None):
    """``(compute, render)`` of a small study."""

    def compute(context):
        if calls is not None:
            calls.append(key)
        if fail:
            raise RuntimeError("interrupted")
        return {k: r.comparisons[0].linear for k, r in context.upstream.items()}

    def render(up, context):
        return StudyResult(
            key=key,
            title=f"Study {key} <&>",
            summary="A *stand-in* with `code` and **bold**.\n\n- one\n- two",
            comparisons=(
                Comparison("x", "m", None, float(context.seed), 2.0, "note <b>"),
                Comparison("y", "", 1.5, None, 3.0),
            ),
            tables=(Table("t", ("a", "b"), (("1", "2"),)),),
            figures=(_figure(context, f"{key}.png"),),
            data={"upstream": up, "quick": context.quick},
        )

    return compute, render


@pytest.fixture
def stand_ins(monkeypatch):
    calls = []
    registry = [
        Study("a", *_stand_in("a", calls=calls)),
        Study("b", *_stand_in("b", calls=calls), requires=("a",)),
        Study("c", *_stand_in("c", calls=calls)),
    ]
    monkeypatch.setattr(runner_module, "registered_studies", lambda: tuple(registry))
    return registry, calls


def test_cache_is_keyed_by_seed_and_quick_not_workers(tmp_path, stand_ins):
    _, calls = stand_ins
    out = tmp_path / "r"
    report = reproduce(out, studies=["b"], progress=False)  # b requires a
    assert list(report.studies) == ["a", "b"] and calls == ["a", "b"]
    assert not any(r.cached for r in report.studies.values())
    assert report.studies["b"].result.data["upstream"] == {"a": 0.0}
    calls.clear()
    report = reproduce(out, studies=["b"], workers=3, progress=False)
    assert calls == [] and all(r.cached for r in report.studies.values())
    report = reproduce(out, studies=["b"], seed=1, progress=False)
    assert calls == ["a", "b"] and report.studies["a"].result.comparisons[0].linear == 1.0
    calls.clear()
    reproduce(out, studies=["a"], seed=1, quick=True, progress=False)
    assert calls == ["a"]
    calls.clear()
    reproduce(out, studies=["a"], seed=1, quick=True, progress=False)
    assert calls == []
    (out / "figures" / "a.png").unlink()  # a cached result needs its figures
    reproduce(out, studies=["a"], seed=1, quick=True, progress=False)
    assert calls == ["a"]


def test_cache_key_ignores_where_the_studies_ran(tmp_path, stand_ins, dask_cluster):
    """A run on a Dask cluster reuses what a local run cached, and the other way round; a
    study computed there sees the scheduler in its context (and ``workers`` 1)."""
    registry, calls = stand_ins
    seen = []

    def where(context):
        seen.append((context.workers, context.scheduler))
        return StudyResult("where", "Where", "ran", (Comparison("x", "", None, 1.0, 1.0),))

    registry.append(Study("where", where, lambda result, context: result))
    out = tmp_path / "r"
    reproduce(out, studies=["a"], workers=2, progress=False)
    calls.clear()
    address = dask_cluster.scheduler_address
    report = reproduce(out, studies=["b", "where"], scheduler=address, progress=False)
    assert calls == ["b"] and report.studies["a"].cached and not report.studies["b"].cached
    assert seen == [(1, address)]
    assert report.scheduler == address
    assert json.loads(report.results_json.read_text())["scheduler"] == address
    assert f"on the Dask cluster at {address}" in report.report_md.read_text()
    calls.clear()
    report = reproduce(out, studies=["b", "where"], workers=3, progress=False)
    assert calls == [] and len(seen) == 1 and all(r.cached for r in report.studies.values())


def test_upstream_hash_enters_the_key(params):
    a, b = Study("a", *_stand_in("a")), Study("b", *_stand_in("b"), requires=("a",))
    h1 = input_hash(b, params, quick=True, seed=0, upstream={"a": "1"})
    assert h1 == input_hash(b, params, quick=True, seed=0, upstream={"a": "1"})
    assert h1 != input_hash(b, params, quick=True, seed=0, upstream={"a": "2"})
    assert input_hash(a, params, quick=True, seed=0, upstream={}) != input_hash(
        a, params, quick=False, seed=0, upstream={}
    )


def test_the_library_enters_the_key_and_the_study_modules_only_their_own(
    tmp_path, params, monkeypatch
):
    from rrvctl.reproduce import runner

    root = tmp_path / "pkg"
    files = {
        "model.py": "K = 1\n",
        "presets/p.toml": "a = 1\n",
        "reproduce/studies/fig.py": "X = 1\n",
        "notes.txt": "text\n",
    }
    for name, text in files.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    runner.library_source_hash.cache_clear()
    base = runner.library_source_hash(root)
    changed = {}
    for name in files:
        (root / name).write_text(files[name] + "# edited\n")
        runner.library_source_hash.cache_clear()
        changed[name] = runner.library_source_hash(root) != base
        (root / name).write_text(files[name])
    # the study modules are keyed one by one (study_source_hash); other files are not code
    assert changed == {
        "model.py": True,
        "presets/p.toml": True,
        "reproduce/studies/fig.py": False,
        "notes.txt": False,
    }
    # by default the installed package itself (computed anew: the cache is keyed by the root)
    import rrvctl

    package = Path(rrvctl.__file__).resolve().parent
    runner.library_source_hash.cache_clear()
    assert runner.library_source_hash() == runner.library_source_hash(package)
    assert runner.library_source_hash() != runner.library_source_hash(package / "model")

    a = Study("a", *_stand_in("a"))
    before = input_hash(a, params, quick=True, seed=0, upstream={})
    monkeypatch.setattr(runner, "library_source_hash", lambda: "another library")
    assert input_hash(a, params, quick=True, seed=0, upstream={}) != before


def test_an_interrupted_run_keeps_the_old_report_and_the_finished_studies(
    tmp_path, monkeypatch, stand_ins
):
    registry, calls = stand_ins
    out = tmp_path / "r"
    reproduce(out, studies=["a"], progress=False)
    old = {name: (out / name).read_text() for name in ("report.md", "report.html", "results.json")}
    registry.append(Study("d", *_stand_in("d", fail=True)))
    calls.clear()
    with pytest.raises(RuntimeError, match="interrupted"):
        reproduce(out, seed=5, progress=False)
    for name, text in old.items():
        assert (out / name).read_text() == text
    registry.pop()
    calls.clear()
    report = reproduce(out, seed=5, progress=False)
    assert calls == []  # a, b and c finished before d failed
    assert all(r.cached for r in report.studies.values())


def test_report_rendering_escapes_and_formats(tmp_path, stand_ins):
    report = reproduce(tmp_path / "r", studies=["c"], progress=False)
    page = report.report_html.read_text()
    md = report.report_md.read_text()
    assert "Study c &lt;&amp;&gt;" in page and "note &lt;b&gt;" in page
    assert "<em>stand-in</em>" in page and "<code>code</code>" in page
    assert "<ul>\n<li>one</li>\n<li>two</li>\n</ul>" in page
    assert "| y | - | 1.5 | — | 3 |  |" in md
    assert format_value(None) == MISSING == "—"
    assert [format_value(v) for v in (40.0, 0.0, 0.13303, 232429.1, 3.2e-4, 2.5e7)] == [
        "40",
        "0",
        "0.133",
        "2.324e+05",
        "3.200e-04",
        "2.500e+07",
    ]


def test_progress_is_off_in_ci(monkeypatch):
    monkeypatch.setenv("CI", "true")
    assert runner_module._show_progress(None) is False
    assert runner_module._show_progress(True) is True


def test_api_rejects_bad_input_before_writing(tmp_path, stand_ins):
    out = tmp_path / "r"
    for kwargs, match in (
        ({"workers": 0}, "`workers`"),
        ({"seed": -1}, "`seed`"),
        ({"preset": "nope"}, "`preset`"),
        ({"studies": ["nope"]}, "`studies`"),
        ({"scheduler": "nonsense"}, "`scheduler` 'nonsense'"),
        ({"scheduler": 8786}, "`scheduler` must be an address 'tcp://host:port'; got 8786"),
        (
            {"scheduler": "tcp://127.0.0.1:8786", "workers": 2},
            "give `workers` or `scheduler`, not both",
        ),
    ):
        with pytest.raises(ParameterError, match=match):
            reproduce(out, progress=False, **kwargs)
    assert not out.exists()


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--preset", "nope"], "`--preset` must be one of"),
        (["--workers", "0"], "--workers"),
        (["--seed", "-1"], "--seed"),
        (["--seed", "x"], "--seed"),
        (["--scheduler", "nonsense"], "`--scheduler` 'nonsense'"),
    ],
)
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, capsys, argv, message):
    out = tmp_path / "report"
    try:
        code = main(["reproduce", "--out", str(out), *argv])
    except SystemExit as exit_info:  # argparse's own errors
        code = exit_info.code
    err = capsys.readouterr().err
    assert code == 2 and message in err and "Traceback" not in err
    assert not out.exists()


def test_cli_out_must_be_a_writable_folder(tmp_path, capsys):
    target = tmp_path / "file.txt"
    target.write_text("not a folder")
    assert main(["reproduce", "--out", str(target)]) == 2
    assert "`--out` must be a folder" in capsys.readouterr().err
    assert main(["reproduce", "--out", str(target / "sub")]) == 2
    assert "cannot be written" in capsys.readouterr().err
    assert target.read_text() == "not a folder"


def test_cli_logs_one_line_per_study_off_a_terminal(tmp_path, capsys, stand_ins):
    """stderr is not a terminal here (captured): no bar, one time-stamped line per study."""
    out = tmp_path / "r"
    assert main(["reproduce", "--out", str(out), "--workers", "1"]) == 0
    lines = [line.split(" ", 1)[1] for line in capsys.readouterr().err.splitlines()]
    assert [line.rsplit(" in ", 1)[0] for line in lines] == [
        "reproduce: study 1 of 3, a: computed",
        "reproduce: study 2 of 3, b: computed",
        "reproduce: study 3 of 3, c: computed",
    ]
    assert main(["reproduce", "--out", str(out), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert err.count(": from the cache in ") == 3 and "\r" not in err


def test_cli_reproduce_log_shows_studies_not_the_ga_blocks_inside(tmp_path, capsys, monkeypatch):
    import logging

    compute, render = _stand_in("g")

    def noisy(context):
        logging.getLogger("rrvctl.tuning.ga").info("GA: generation 1 of at most 1")
        return compute(context)

    monkeypatch.setattr(runner_module, "registered_studies", lambda: (Study("g", noisy, render),))
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert "reproduce: study 1 of 1, g: computed" in err and "GA:" not in err


def test_cli_reproduce_log_shows_the_timed_progress_inside_a_study(tmp_path, capsys, monkeypatch):
    """Off a terminal, a long study's timed records (:mod:`rrvctl.progress`: fraction done,
    time left) are lines of the log, on a fake clock."""
    from rrvctl.progress import Progress

    compute, render = _stand_in("g")
    clock = iter([0.0, 20.0, 40.0]).__next__

    def sweeping(context):
        with Progress(3, "sweep", unit="points", clock=clock) as progress:
            progress.update()
            progress.update()
        return compute(context)

    monkeypatch.setattr(
        runner_module, "registered_studies", lambda: (Study("g", sweeping, render),)
    )
    assert main(["reproduce", "--out", str(tmp_path / "r"), "--workers", "1"]) == 0
    err = capsys.readouterr().err
    assert "sweep: 1 of 3 points (33 %), about 40 s left" in err
    assert "sweep: 2 of 3 points (67 %), about 20 s left" in err
