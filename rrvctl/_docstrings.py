"""Parameter descriptions shared by several public functions, written once.

The pattern of scipy's ``scipy._lib.doccer``: a docstring holds a placeholder ``%(name)s`` alone
on a line, and :func:`fill` replaces it with the text of ``name``, every line indented like the
placeholder, so that ``help()`` and ``__doc__`` show the complete numpydoc text. The API pages
of the documentation read the filled ``__doc__`` as well.
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Callable
from typing import TypeVar

__all__ = ["PLACEHOLDER", "fill", "fill_text"]

_F = TypeVar("_F", bound=Callable)

PLACEHOLDER = re.compile(r"^(?P<indent>[ \t]*)%\((?P<name>\w+)\)s[ \t]*$", re.MULTILINE)
"""A placeholder line: indentation, then ``%(name)s`` and nothing else."""


def fill_text(doc: str, snippets: dict[str, str]) -> str:
    """``doc`` with every placeholder line replaced by its snippet, indented like the line.

    Raises
    ------
    KeyError
        A placeholder names no snippet (a typo must not reach the rendered docs).
    """

    def replace(match: re.Match[str]) -> str:
        text = textwrap.dedent(snippets[match["name"]]).strip("\n")
        return textwrap.indent(text, match["indent"], lambda line: bool(line.strip()))

    return PLACEHOLDER.sub(replace, doc)


def fill(**snippets: str) -> Callable[[_F], _F]:
    """Decorator filling the placeholders of the decorated object's docstring with ``snippets``.

    A docstring stripped by ``python -OO`` (None) stays None.
    """

    def decorate(obj: _F) -> _F:
        if obj.__doc__ is not None:
            obj.__doc__ = fill_text(obj.__doc__, snippets)
        return obj

    return decorate
