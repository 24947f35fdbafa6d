"""Griffe extension: the API pages show the docstrings rrvctl fills when it is imported.

A docstring with a ``%(name)s`` placeholder line (:mod:`rrvctl._docstrings`) is read from the
source with the placeholder; this extension replaces it by the imported object's ``__doc__``,
where the shared text is filled in.
"""

from __future__ import annotations

import importlib
import inspect
from typing import Any

import griffe

from rrvctl._docstrings import PLACEHOLDER


class FilledDocstrings(griffe.Extension):
    """Replace a docstring holding a placeholder by the runtime ``__doc__``."""

    def on_object(self, *, obj: griffe.Object, loader: griffe.GriffeLoader, **kwargs: Any) -> None:
        if obj.docstring is None or not PLACEHOLDER.search(obj.docstring.value):
            return
        runtime: Any = importlib.import_module(obj.module.path)
        for part in obj.path.removeprefix(obj.module.path).lstrip(".").split("."):
            if part:
                runtime = getattr(runtime, part)
        obj.docstring.value = inspect.cleandoc(runtime.__doc__)
