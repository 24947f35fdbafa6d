"""Shared docstring text: the placeholders are filled, indented, and none is left behind."""

import importlib
import inspect
import pkgutil
import sys
from pathlib import Path

import pytest

import rrvctl
import rrvctl.plots
from rrvctl._docstrings import PLACEHOLDER, fill, fill_text

DOCS = Path(__file__).resolve().parents[2] / "docs"


def test_fill_text_indents_the_snippet_like_the_placeholder():
    doc = "Summary.\n\n    Parameters\n    ----------\n    %(xy)s\n    z : int\n"
    snippet = "\n    x : float\n        [m]\n\n    y : float\n"
    assert fill_text(doc, {"xy": snippet}) == (
        "Summary.\n\n    Parameters\n    ----------\n    x : float\n        [m]\n\n"
        "    y : float\n    z : int\n"
    )


def test_fill_text_leaves_other_percent_signs_and_refuses_unknown_names():
    assert fill_text("a 58 % cut, %(inline)s stays", {}) == "a 58 % cut, %(inline)s stays"
    with pytest.raises(KeyError, match="typo"):
        fill_text("Summary.\n\n    %(typo)s\n", {"xy": "x"})


def test_fill_keeps_a_stripped_docstring_none():
    def f():
        pass

    assert fill(xy="x")(f) is f and f.__doc__ is None


def test_no_public_docstring_keeps_a_placeholder():
    names = [m.name for m in pkgutil.walk_packages(rrvctl.__path__, "rrvctl.")]
    checked = 0
    for name in names:
        if ".cli" in name or name.endswith("__main__"):
            continue
        module = importlib.import_module(name)
        for obj in vars(module).values():
            if getattr(obj, "__module__", None) == name and inspect.getdoc(obj):
                checked += 1
                assert not PLACEHOLDER.search(inspect.getdoc(obj)), f"{name}.{obj.__name__}"
    assert checked > 100


def test_the_docs_extension_shows_the_filled_docstring():
    griffe = pytest.importorskip("griffe")
    sys.path.insert(0, str(DOCS))
    try:
        from griffe_filled_docstrings import FilledDocstrings
    finally:
        sys.path.remove(str(DOCS))
    plots = griffe.load("rrvctl.plots", extensions=griffe.load_extensions(FilledDocstrings))
    doc = plots["plot_bode"].docstring.value
    assert "%(" not in doc
    assert doc == inspect.cleandoc(rrvctl.plots.plot_bode.__doc__)
