"""Checks of user values shared by every layer; the messages name the parameter, rule and value.

For example ``"`primary.stiffness` must be > 0 [N/m]; got -2e+05"``.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from .exceptions import ParameterError

_T = TypeVar("_T")

__all__ = [
    "choice",
    "entry",
    "float_array",
    "integer",
    "non_negative",
    "number",
    "optional_positive",
    "positive",
]


def number(path: str, value: Any) -> float:
    """A finite real number (Python or numpy), as ``float``; booleans are refused."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(f"`{path}` must be a number; got {value!r}")
    value = float(value)
    if not math.isfinite(value):
        raise ParameterError(f"`{path}` must be finite; got {value}")
    return value


def positive(path: str, value: Any, unit: str) -> float:
    """A finite number > 0 in ``unit``."""
    value = number(path, value)
    if value <= 0.0:
        raise ParameterError(f"`{path}` must be > 0 [{unit}]; got {value:g}")
    return value


def non_negative(path: str, value: Any, unit: str) -> float:
    """A finite number >= 0 in ``unit``."""
    value = number(path, value)
    if value < 0.0:
        raise ParameterError(f"`{path}` must be >= 0 [{unit}]; got {value:g}")
    return value


def optional_positive(path: str, value: Any, unit: str) -> float | None:
    """None, or a finite number > 0 in ``unit``."""
    return None if value is None else positive(path, value, unit)


def integer(path: str, value: Any) -> int:
    """An integer (Python or numpy); booleans are refused."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ParameterError(f"`{path}` must be an integer; got {value!r}")
    return int(value)


def choice(path: str, value: Any, choices: Sequence[str]) -> str:
    """One of ``choices``."""
    if value not in choices:
        raise ParameterError(f"`{path}` must be one of {', '.join(choices)}; got {value!r}")
    return value


def float_array(
    value: Any, message: str, *, copy: bool = False, **fields: Any
) -> NDArray[np.float64]:
    """``value`` as a float array (a new one with ``copy``, else a view where possible).

    ``message`` is the text of the ParameterError raised when ``value`` is not numeric, a
    :meth:`str.format` template of ``value`` and ``fields`` (``"... got {value!r}"``), filled
    only when the conversion fails.
    """
    try:
        return np.array(value, dtype=float) if copy else np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(message.format(value=value, **fields)) from None


def entry(
    table: Mapping[str, _T], name: str, what: str, *, valid: Iterable[str] | None = None
) -> _T:
    """``table[name]``, or a ParameterError naming ``what`` and listing the valid names
    (``valid``, by default the keys of ``table``)."""
    try:
        return table[name]
    except KeyError:
        names = table if valid is None else valid
        raise ParameterError(f"unknown {what} {name!r}; valid: {', '.join(names)}") from None
