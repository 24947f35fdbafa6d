"""Named parameter sets shipped as TOML files in ``rrvctl/presets/``.

A *vehicle* preset holds ``[vehicle]`` and ``[contact]`` tables and names the track preset it runs
on (``preset.track``); a *track* preset holds a ``[track]`` table. :func:`load_preset` joins them
into one :class:`~rrvctl.parameters.Parameters`. A path to a user's TOML file with the same layout
(optionally with its own ``[track]`` table) works wherever a preset name does.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from ._io import read_toml
from .exceptions import ParameterError
from .excitation import WheelFlat
from .parameters import (
    Contact,
    Parameters,
    Track,
    from_dict,
    hertz_constant,
    replace_path,
    track_from_dict,
)

__all__ = [
    "DEFAULT_PRESET",
    "PresetInfo",
    "WheelFlatCase",
    "is_track_file",
    "list_presets",
    "load_preset",
    "load_track",
    "newton_clark",
    "preset_name",
    "track_file",
]

DEFAULT_PRESET = "talebitooti2017_road_rail"
"""The preset used when none is named: the paper's road-rail vehicle (an estimate)."""

_PRESET_KEYS = {"kind", "name", "track", "citation", "notes"}


@dataclass(frozen=True)
class PresetInfo:
    """What ``rrvctl presets`` lists: name, kind (vehicle or track), citation, notes."""

    name: str
    kind: str
    citation: str
    notes: str
    track: str | None = None


def _preset_dir() -> Path:
    return Path(str(resources.files("rrvctl") / "presets"))


def _read(path: Path) -> dict[str, Any]:
    data = read_toml(path, what="preset file")
    meta = data.get("preset", {})
    if not isinstance(meta, dict):
        raise ParameterError(f"{path.name}: `preset` must be a table")
    unknown = sorted(set(meta) - _PRESET_KEYS)
    if unknown:
        raise ParameterError(
            f"{path.name}: unknown key `preset.{unknown[0]}`; valid keys here: "
            f"{', '.join(sorted(_PRESET_KEYS))}"
        )
    return data


def _resolve(name: str, what: str = "preset") -> Path:
    """The file of preset ``name`` (a name of the package's presets or a path); ``what`` is the
    parameter a refusal names."""
    if name.endswith(".toml") or "/" in name or "\\" in name:
        return Path(name)
    path = _preset_dir() / f"{name}.toml"
    if not path.exists():
        valid = ", ".join(info.name for info in list_presets())
        raise ParameterError(f"`{what}` must be one of {valid} or a .toml file; got {name!r}")
    return path


def list_presets() -> list[PresetInfo]:
    """The shipped presets, vehicles first, each alphabetically."""
    infos = []
    for path in sorted(_preset_dir().glob("*.toml")):
        meta = _read(path).get("preset", {})
        infos.append(
            PresetInfo(
                name=path.stem,
                kind=meta.get("kind", "vehicle"),
                citation=" ".join(meta.get("citation", "").split()),
                notes=meta.get("notes", "").strip(),
                track=meta.get("track"),
            )
        )
    return sorted(infos, key=lambda info: (info.kind != "vehicle", info.name))


def _track_of(path: Path, data: dict[str, Any]) -> Track:
    """The track of a file's ``[track]`` table; errors name the file and the key."""
    if "track" not in data:
        raise ParameterError(f"{path.name}: no [track] table")
    try:
        return track_from_dict(data["track"])
    except ParameterError as err:
        raise ParameterError(f"{path.name}: {err}") from None


def load_track(name: str) -> Track:
    """Load the track of a track preset, or the ``[track]`` table of any parameter file.

    Parameters
    ----------
    name : str
        A track preset name (see :func:`list_presets`) or a path to a ``.toml`` file with a
        ``[track]`` table (a track file, or a vehicle file carrying its own track).

    Returns
    -------
    Track

    Raises
    ------
    ParameterError
        Unknown preset, no ``[track]`` table, unknown keys or values that break a rule; the
        message names the file and the key path.
    """
    path = _resolve(name)
    data = _read(path)
    if "track" not in data and data.get("preset", {}).get("track"):
        return load_track(data["preset"]["track"])  # a vehicle file naming its track
    return _track_of(path, data)


def preset_name(name: str) -> str:
    """The ``[preset] name`` of a preset or parameter file, the file's stem where it has none.

    Parameters
    ----------
    name : str
        A preset name (see :func:`list_presets`) or a path to a ``.toml`` file.

    Returns
    -------
    str
        The name results carry in their provenance (``Parameters.name`` for a vehicle).
    """
    path = _resolve(name)
    return str(_read(path).get("preset", {}).get("name", path.stem))


def track_file(name: str = DEFAULT_PRESET, *, track: str | None = None) -> Path:
    """The file that holds the track of a vehicle preset.

    Parameters
    ----------
    name, track : str
        The vehicle preset and the track overriding its own, as :func:`load_preset` takes them.

    Returns
    -------
    pathlib.Path
        ``track``'s file where given; else the track preset ``name`` names
        (``[preset] track``), or ``name``'s own file where it carries a ``[track]`` table.
    """
    if track is not None:
        return _resolve(track, "track")
    path = _resolve(name)
    data = _read(path)
    if "track" in data:
        return path
    named = data.get("preset", {}).get("track")
    if named is None:
        raise ParameterError(f"{path.name}: no [track] table and no `preset.track` named")
    return _resolve(named, "preset.track")


def is_track_file(name: str) -> bool:
    """True if ``name`` is a track preset or a TOML file with a ``[track]`` table and no
    ``[vehicle]`` table."""
    data = _read(_resolve(name))
    kind = data.get("preset", {}).get("kind")
    return kind == "track" or (kind is None and "track" in data and "vehicle" not in data)


def load_preset(name: str = DEFAULT_PRESET, *, track: str | None = None) -> Parameters:
    """Load a complete parameter set.

    Parameters
    ----------
    name : str
        A vehicle preset name (see :func:`list_presets`) or a path to a ``.toml`` file.
    track : str, optional
        A track preset name or file overriding the track the vehicle preset names.

    Returns
    -------
    Parameters

    Raises
    ------
    ParameterError
        Unknown preset, unknown keys or values that break a rule. The message names the file
        that holds the key (the track file for the track's keys) and the key path.

    See Also
    --------
    load_track : the track alone, from a track file (what the receptance needs).
    """
    path = _resolve(name)
    data = _read(path)
    meta = dict(data.pop("preset", {}))
    if meta.get("kind", "vehicle") == "track":
        raise ParameterError(
            f"`preset` {name!r} is a track preset; name a vehicle preset and pass this one as "
            "the track (or load it alone with load_track)"
        )
    track_path = track_file(name, track=track)
    own_track = track_path == path
    track_data = data if own_track else _read(track_path)
    data["track"] = _track_of(track_path, track_data)
    data["name"] = meta.get("name", path.stem)
    track_meta = meta if own_track else track_data.get("preset", {})
    data["track_name"] = str(track_meta.get("name", track_path.stem))
    data["citation"] = " ".join(meta.get("citation", "").split())
    data["notes"] = meta.get("notes", "").strip()
    try:
        return from_dict(data)
    except ParameterError as err:
        # the one rule across both files, the sleeper count, is the track file's key
        where = track_path if str(err).startswith("`track.") else path
        raise ParameterError(f"{where.name}: {err}") from None


# --------------------------------------------------------------------------------------------
# verification cases built on the presets


@dataclass(frozen=True)
class WheelFlatCase:
    """A wheel-flat impact case: the vehicle and track, the flat and the speed.

    Parameters
    ----------
    params : Parameters
    flat : WheelFlat
    speed : float
        Vehicle speed [m/s].
    static_load : float
        Static wheel load the case is built for [N].
    citation : str
        Where the inputs come from.
    """

    params: Parameters
    flat: WheelFlat
    speed: float
    static_load: float
    citation: str


NEWTON_CLARK_LOAD = 82e3
"""Static wheel load of Newton & Clark's wheel-flat tests [N]."""


def newton_clark() -> WheelFlatCase:
    """Newton & Clark's wheel-flat test (J. Mech. Eng. Sci. 21 (1979)), the paper's Fig. 7
    comparison.

    The inputs are the ones open codes reproduce: 82 kN static wheel load, 500 kg unsprung mass
    per wheel, 117 km/h, and a 50 mm long, 0.3 mm deep cosine (rounded, haversine) flat on the
    leading wheel. Newton & Clark's vehicle is not given, so the Zhai 2009 coach on the Zhai 2004
    track carries it: its wheelset mass becomes 500 kg and its car-body mass is set so that the
    determinate static load ``(M_c/4 + M_b/2 + M_w) g`` is 82 kN; the Hertz constant is the
    new-tread one of a 0.46 m wheel. The flat's equivalent radius ``L^2 / (16 d) = 0.521 m``
    gives the stated depth ``d = 0.3 mm`` for ``L = 50 mm``.

    Returns
    -------
    WheelFlatCase
    """
    params = load_preset("zhai2009_double_deck_coach")
    g = params.gravity
    m_w = 500.0  # unsprung mass per wheel [kg]
    params = replace_path(params, "vehicle.wheelset_mass", m_w)
    # (M_c/4 + M_b/2 + M_w) g = P0  ->  M_c = 4 (P0/g - M_w - M_b/2)
    m_c = 4.0 * (NEWTON_CLARK_LOAD / g - m_w - params.vehicle.bogie.mass / 2.0)
    params = replace_path(params, "vehicle.carbody.mass", m_c)
    params = replace_path(
        params, "contact", Contact(formula=None, hertz_constant=hertz_constant(0.46))
    )
    length, depth = 0.05, 3e-4  # [m]
    flat = WheelFlat(
        length=length, wheel=1, shape="rounded", wheel_radius=length**2 / (16 * depth), start=0.5
    )
    return WheelFlatCase(
        params=params,
        flat=flat,
        speed=117 / 3.6,
        static_load=NEWTON_CLARK_LOAD,
        citation="Newton, S.G., Clark, R.A. (1979). An investigation into the dynamic effects on "
        "the track of wheelflats on railway vehicles. J. Mech. Eng. Sci. 21; inputs as "
        "reproduced in open codes.",
    )
