"""Content hashes: what a checkpoint, a gains file or a cached result was made from.

A hash is the SHA-256 of a canonical JSON text of the object: dataclasses as their fields plus
their class name, numpy arrays and tuples as lists, dictionaries with sorted keys, floats by
``repr`` (exact). Two objects hash alike exactly when they describe the same inputs, whatever
process, machine or Python session made them.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from collections.abc import Callable, Mapping
from typing import Any

__all__ = [
    "canonical",
    "content_hash",
    "first_difference",
    "json_ready",
    "parameters_hash",
    "track_preset",
]

_DESCRIPTIVE_FIELDS = ("name", "citation", "notes", "track_name")
"""Fields of :class:`~rrvctl.parameters.Parameters` that describe a set, not its physics."""


def json_ready(value: Any, leaf: Callable[[Any], Any]) -> Any:
    """``value`` with its mappings rebuilt as dicts with string keys, its lists and tuples as
    lists and its numpy scalars and arrays as Python numbers and lists, each item in turn;
    every other value is ``leaf(value)``."""
    if isinstance(value, Mapping):
        return {str(k): json_ready(v, leaf) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v, leaf) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, str):  # numpy scalar or array
        return json_ready(value.tolist(), leaf)
    return leaf(value)


def canonical(value: Any) -> Any:
    """A JSON-ready copy of ``value`` that determines it (see the module docstring).

    Non-finite floats become the strings ``"nan"``, ``"inf"`` and ``"-inf"``; an object that
    is neither a dataclass, a container nor a number is represented by its class name and
    ``vars()`` (or its ``repr`` when it has none).
    """
    return json_ready(value, _canonical_leaf)


def _canonical_leaf(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        fields = {f.name: canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
        return {"__type__": type(value).__qualname__, **fields}
    if isinstance(value, bool) or value is None or isinstance(value, int | str):
        return value
    if isinstance(value, float):
        return value if math.isfinite(value) else repr(value)
    if isinstance(value, complex):
        return {"real": canonical(value.real), "imag": canonical(value.imag)}
    if hasattr(value, "__dict__"):
        return {"__type__": type(value).__qualname__, **canonical(vars(value))}
    return repr(value)


def content_hash(value: Any) -> str:
    """SHA-256 (hex) of the canonical JSON of ``value``."""
    text = json.dumps(canonical(value), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


def parameters_hash(params: Any) -> str:
    """SHA-256 of the physics of a :class:`~rrvctl.parameters.Parameters`: every value but
    the descriptive ``name``, ``citation``, ``notes`` and ``track_name`` (a renamed copy of a
    preset hashes like the preset)."""
    data = canonical(params)
    for name in _DESCRIPTIVE_FIELDS:
        data.pop(name, None)
    return content_hash(data)


def track_preset(params: Any, track: str = "elastic") -> str | None:
    """The ``track_preset`` a result records: the name of the track preset its track came from.

    Parameters
    ----------
    params : Parameters
    track : {"elastic", "rigid"}
        The track model that ran.

    Returns
    -------
    str or None
        ``params.track_name``; None on rigid rails (no track ran) or for a parameter set built
        in code (it has no track preset).
    """
    return (params.track_name or None) if track == "elastic" else None


def first_difference(saved: Any, now: Any, prefix: str = "") -> tuple[str, Any, Any] | None:
    """The first dotted key where two canonical values differ: ``(key, saved, now)``, or None.

    Mappings are compared key by key (the keys of ``now`` first, in their order), lists as
    wholes.
    """
    if isinstance(saved, Mapping) and isinstance(now, Mapping):
        keys = list(now) + [k for k in saved if k not in now]
        for key in keys:
            found = first_difference(
                saved.get(key), now.get(key), f"{prefix}.{key}" if prefix else str(key)
            )
            if found is not None:
                return found
        return None
    return None if saved == now else (prefix, saved, now)
