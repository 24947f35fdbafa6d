"""The example notebooks: each jupytext script has its paired notebook, committed without outputs
and with the same code, and the notebook runs top to bottom (in quick mode)."""

from pathlib import Path

import pytest

from tests._hang import hang_guard

jupytext = pytest.importorskip("jupytext")
nbformat = pytest.importorskip("nbformat")
nbclient = pytest.importorskip("nbclient")

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SCRIPTS = sorted(EXAMPLES.glob("[0-9][0-9]_*.py"))


def _code_cells(notebook) -> list[str]:
    return [cell.source for cell in notebook.cells if cell.cell_type == "code"]


def test_examples_exist():
    assert len(SCRIPTS) >= 5


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_notebook_is_paired_and_clean(script):
    notebook_path = script.with_suffix(".ipynb")
    assert notebook_path.exists(), f"run `jupytext --to ipynb {script.name}`"
    raw = nbformat.read(notebook_path, as_version=4)
    for cell in raw.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [], f"{notebook_path.name} has outputs: clear them"
            assert cell.execution_count is None, f"{notebook_path.name} has execution counts"
    formats = raw.metadata.get("jupytext", {}).get("formats", "")
    assert set(formats.split(",")) == {"ipynb", "py:percent"}
    from_script = jupytext.read(script)
    from_notebook = jupytext.read(notebook_path)
    assert _code_cells(from_script) == _code_cells(from_notebook), (
        f"{notebook_path.name} is out of date: run `jupytext --to ipynb {script.name}`"
    )


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_notebook_runs(script, tmp_path, monkeypatch):
    monkeypatch.setenv("RRVCTL_EXAMPLES_QUICK", "1")
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = nbformat.read(script.with_suffix(".ipynb"), as_version=4)
    client = nbclient.NotebookClient(
        notebook,
        timeout=hang_guard(600),
        kernel_name="python3",
        resources={"metadata": {"path": str(tmp_path)}},
    )
    client.execute()  # raises CellExecutionError on the first failing cell
    assert list(tmp_path.iterdir()) == []  # the examples leave nothing behind
