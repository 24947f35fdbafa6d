"""Signal names shared by models, results, JSON output and plots.

Signals are named ``"<body>.<quantity>"``: ``carbody.acc_z``, ``contact2.force``,
``rail.w[12]``. python-control forbids dots in signal names, so on its systems the dot becomes an
underscore (``carbody_acc_z``); :func:`control_name` and :func:`canonical_name` convert, and every
rrvctl function that takes a signal name accepts either form.
"""

from __future__ import annotations

from collections.abc import Iterable

from .exceptions import ParameterError

__all__ = ["canonical_name", "control_name", "control_names", "signal_unit"]


def control_name(name: str) -> str:
    """The python-control spelling of a signal name (dots become underscores)."""
    return name.replace(".", "_")


def control_names(names: Iterable[str]) -> list[str]:
    """:func:`control_name` of each name."""
    return [control_name(name) for name in names]


def canonical_name(name: str, valid: Iterable[str], *, what: str = "signal") -> str:
    """The canonical (dotted) name among ``valid`` that ``name`` stands for, in either spelling.

    Raises
    ------
    ParameterError
        If ``name`` is none of them; the message lists the valid names.
    """
    valid = list(valid)
    if name in valid:
        return name
    for candidate in valid:
        if control_name(candidate) == name:
            return candidate
    raise ParameterError(f"unknown {what} {name!r}; valid names: {', '.join(valid)}")


_SI_UNITS = {
    "z": "m",
    "vel_z": "m/s",
    "acc_z": "m/s^2",
    "pitch": "rad",
    "vel_pitch": "rad/s",
    "acc_pitch": "rad/s^2",
    "acc_front": "m/s^2",
    "acc_rear": "m/s^2",
    "acc_front_end": "m/s^2",
    "acc_rear_end": "m/s^2",
    "force": "N",
    "stroke": "m",
    "irregularity": "m",
    "profile": "m",
    "front": "N",
    "rear": "N",
}


def signal_unit(name: str) -> str:
    """The SI unit of a signal, from its quantity: ``"carbody.acc_z"`` -> ``"m/s^2"``.

    Either spelling (``carbody.acc_z``, ``carbody_acc_z``); ``rail.w[12]`` is a displacement
    [m], ``actuator.front`` a force [N].

    Raises
    ------
    ParameterError
        If the quantity is not one of rrvctl's signals.
    """
    _, dot, quantity = name.partition(".")
    if not dot:  # python-control's spelling: the quantity after the body's name
        _, _, quantity = name.partition("_")
    if quantity.startswith("w[") or quantity == "w":
        return "m"
    unit = _SI_UNITS.get(quantity)
    if unit is None:
        raise ParameterError(f"no unit known for signal {name!r}")
    return unit
