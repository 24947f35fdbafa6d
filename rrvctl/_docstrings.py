"""Parameter descriptions shared by several numpydoc docstrings.

A docstring holds a line ``{name}`` alone where a shared block goes; :func:`fill_doc` puts the
block there, indented like the placeholder (the pattern of scipy's ``doccer`` and
matplotlib's ``_docstring.interpd``).
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable
from typing import TypeVar

F = TypeVar("F", bound=Callable)

__all__ = ["fill_doc"]


def fill_doc(**blocks: str) -> Callable[[F], F]:
    """Decorator replacing each placeholder line ``{name}`` of a docstring by ``blocks[name]``.

    Parameters
    ----------
    **blocks : str
        Docstring fragments (e.g. numpydoc parameter entries) by placeholder name, written
        without a common indentation (``textwrap.dedent`` is applied).

    Returns
    -------
    callable
        A decorator that edits ``func.__doc__`` in place and returns ``func``.

    Raises
    ------
    KeyError
        If the docstring has a placeholder line that names no block (a programming error,
        raised at import).
    """
    texts = {name: textwrap.dedent(text).strip("\n") for name, text in blocks.items()}

    def decorate(func: F) -> F:
        if func.__doc__ is None:  # python -OO
            return func
        lines = []
        for line in func.__doc__.split("\n"):
            name = line.strip()[1:-1]
            if line.strip() == f"{{{name}}}" and name.isidentifier():
                indent = line[: len(line) - len(line.lstrip())]
                lines.append(textwrap.indent(texts[name], indent))
            else:
                lines.append(line)
        func.__doc__ = "\n".join(lines)
        return func

    return decorate
