"""Parameters, presets and their validation rules."""

import dataclasses
import json
import math
import re
from importlib import resources
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rrvctl.exceptions import ParameterError
from rrvctl.parameters import (
    ActuatorParameters,
    Contact,
    Parameters,
    Rail,
    RigidBody,
    SpringDamper,
    from_dict,
    hertz_constant,
    minimum_sleepers,
    replace_path,
    scale_carbody_mass,
    scale_track_stiffness,
    to_dict,
)
from rrvctl.presets import (
    DEFAULT_PRESET,
    is_track_file,
    list_presets,
    load_preset,
    newton_clark,
    track_file,
)

from ..conftest import VEHICLE_PRESETS


def test_presets_listed_with_kinds_and_citations():
    infos = {info.name: info for info in list_presets()}
    assert set(VEHICLE_PRESETS) <= set(infos)
    assert infos["zhai2004_ballasted_track"].kind == "track"
    assert DEFAULT_PRESET in infos
    for info in infos.values():
        assert info.citation, info.name
    assert "ESTIMATE" in infos["talebitooti2017_road_rail"].notes


@pytest.mark.parametrize("name", VEHICLE_PRESETS)
def test_vehicle_presets_load_on_the_zhai_track(name):
    params = load_preset(name)
    assert params.name == name
    assert params.track.n_sleepers == 40
    assert params.track.rail.bending_stiffness == pytest.approx(2.059e11 * 3.217e-5)


SHIPPED = Path(str(resources.files("rrvctl") / "presets"))


def _vehicle_with_its_own_track(tmp_path):
    """The default vehicle's file with the default track's ``[track]`` table in it."""
    vehicle = (SHIPPED / f"{DEFAULT_PRESET}.toml").read_text(encoding="utf-8")
    track = (SHIPPED / "zhai2004_ballasted_track.toml").read_text(encoding="utf-8")
    assert 'track = "zhai2004_ballasted_track"\n' in vehicle and "\n[track]\n" in track
    own_track = tmp_path / "own.toml"
    own_track.write_text(
        vehicle.replace('track = "zhai2004_ballasted_track"\n', "")
        + "\n[track]\n"
        + track.split("\n[track]\n", 1)[1],
        encoding="utf-8",
    )
    return own_track


def test_track_file_is_the_file_load_preset_reads_the_track_from(tmp_path):
    """The track preset a vehicle names, the override where given, or the vehicle's own file
    where it carries a ``[track]`` table; a vehicle with neither is refused."""
    assert track_file() == SHIPPED / "zhai2004_ballasted_track.toml"
    own_track = _vehicle_with_its_own_track(tmp_path)
    assert track_file(str(own_track)) == own_track
    assert load_preset(str(own_track)).track == load_preset().track
    override = tmp_path / "t.toml"
    assert track_file(track=str(override)) == override
    bare = tmp_path / "bare.toml"
    bare.write_text("[vehicle]\n", encoding="utf-8")
    with pytest.raises(ParameterError, match=r"bare.toml: no \[track\] table"):
        track_file(str(bare))


def test_track_name_is_the_name_of_the_file_the_track_came_from(tmp_path):
    """``Parameters.track_name``: the named track preset's ``[preset] name``, a track file's
    stem where it has none, the vehicle's own name where its file carries the track."""
    assert load_preset().track_name == "zhai2004_ballasted_track"
    track = (SHIPPED / "zhai2004_ballasted_track.toml").read_text(encoding="utf-8")
    assert 'name = "zhai2004_ballasted_track"' in track
    renamed = tmp_path / "renamed.toml"
    renamed.write_text(track.replace('name = "zhai2004_ballasted_track"', 'name = "my_track"'))
    assert load_preset(track=str(renamed)).track_name == "my_track"
    unnamed = tmp_path / "ballast_2026.toml"
    unnamed.write_text("[track]\n" + track.split("\n[track]\n", 1)[1], encoding="utf-8")
    params = load_preset(track=str(unnamed))
    assert params.track_name == "ballast_2026" and params.track == load_preset().track
    own_track = _vehicle_with_its_own_track(tmp_path)
    assert load_preset(str(own_track)).track_name == DEFAULT_PRESET  # the vehicle's [preset] name


def test_halved_values_of_the_zhai_coach():
    """Zhai, Wang & Cai (2009) Table 1: whole-vehicle 29 600 kg and 2.139e6 kg m^2 are halved."""
    vehicle = load_preset("zhai2009_double_deck_coach").vehicle
    assert vehicle.carbody.mass == 14800.0
    assert vehicle.carbody.pitch_inertia == pytest.approx(2.139e6 / 2)
    assert vehicle.wheelset_mass == 950.0
    assert vehicle.wheel_positions == pytest.approx((10.2, 7.8, -7.8, -10.2))


def test_hertz_constant_formula():
    """Zhai's new-tread law G = 4.57e-8 R^-0.149: R = 0.42 m gives G = 5.20e-8 m/N^(2/3)."""
    assert hertz_constant(0.42) == pytest.approx(5.20e-8, rel=2e-3)
    assert hertz_constant(0.42, "worn") == pytest.approx(3.86e-8 * 0.42**-0.115)
    assert Contact(formula=None, hertz_constant=9e-8).constant(0.42) == 9e-8


def test_round_trip_through_dict(params):
    assert from_dict(to_dict(params)) == params


@pytest.mark.parametrize(
    ("path", "value", "match"),
    [
        ("vehicle.carbody.mass", -1.0, r"`vehicle.carbody.mass` must be > 0 \[kg\]; got -1"),
        ("vehicle.carbody.pitch_inertia", 0.0, r"`vehicle.carbody.pitch_inertia` must be > 0"),
        ("vehicle.primary.stiffness", -2e5, r"`vehicle.primary.stiffness` must be > 0 \[N/m\]"),
        ("vehicle.secondary.damping", -1.0, r"`vehicle.secondary.damping` must be >= 0"),
        ("vehicle.wheelset_mass", math.nan, r"`vehicle.wheelset_mass` must be finite"),
        ("vehicle.wheel_radius", "big", r"`vehicle.wheel_radius` must be a number"),
        ("vehicle.wheelset_semi_spacing", 5.0, r"`vehicle.wheelset_semi_spacing` must be <"),
        ("track.rail.youngs_modulus", 0.0, r"`track.rail.youngs_modulus` must be > 0 \[Pa\]"),
        ("track.pad.stiffness", math.inf, r"`track.pad.stiffness` must be finite"),
        ("track.ballast_shear.damping", -5.0, r"`track.ballast_shear.damping` must be >= 0"),
        ("track.rail.rayleigh_beta", -1e-6, r"`track.rail.rayleigh_beta` must be >= 0"),
        ("track.sleeper_mass", -125.5, r"`track.sleeper_mass` must be > 0 \[kg\]"),
        ("track.sleeper_spacing", 0.0, r"`track.sleeper_spacing` must be > 0 \[m\]"),
        ("track.n_sleepers", 2.5, r"`track.n_sleepers` must be an integer"),
        ("track.n_sleepers", 10, r"`track.n_sleepers` must be >= 16 to carry the vehicle"),
        ("track.boundary", "hinged", r"`track.boundary` must be one of pinned, clamped, free"),
        ("track.end_distance", -0.1, r"`track.end_distance` must be >= 0 \[m\]"),
        ("track.ballast_mass", -1.0, r"`track.ballast_mass` must be >= 0 \[kg\]"),
        ("track.elements_per_span", 0, r"`track.elements_per_span` must be >= 1"),
        ("contact.hertz_constant", -1.0, r"exactly one of"),
        ("gravity", -9.81, r"`gravity` must be > 0"),
        ("vehicle.carbody_length", 5.9, r"`vehicle.carbody_length` must be >= the bogie spac"),
        ("vehicle.carbody_length", 36.5, r"`vehicle.carbody_length` must be <= 3 times the bo"),
        ("vehicle.carbody_length", -10.0, r"`vehicle.carbody_length` must be > 0 \[m\]"),
    ],
)
def test_bad_values_name_field_rule_and_value(params, path, value, match):
    data = to_dict(params)
    node = data
    *parents, leaf = path.split(".")
    for key in parents:
        node = node[key]
    node[leaf] = value
    with pytest.raises(ParameterError, match=match):
        from_dict(data)


def test_unknown_and_missing_keys_are_named(params):
    data = to_dict(params)
    data["vehicle"]["primary"]["stifness"] = 1.0
    with pytest.raises(ParameterError, match=r"unknown key `vehicle.primary.stifness`"):
        from_dict(data)
    data = to_dict(params)
    del data["track"]["pad"]
    with pytest.raises(ParameterError, match=r"missing key `track.pad`"):
        from_dict(data)


def test_unknown_preset_and_bad_files(tmp_path):
    with pytest.raises(ParameterError, match=r"`preset` must be one of .*got 'nope'"):
        load_preset("nope")
    with pytest.raises(ParameterError, match=r"is a track preset"):
        load_preset("zhai2004_ballasted_track")
    bad = tmp_path / "bad.toml"
    bad.write_text("[vehicle\n")
    with pytest.raises(ParameterError, match=r"is not valid TOML"):
        load_preset(str(bad))
    with pytest.raises(ParameterError, match=r"does not exist"):
        load_preset(str(tmp_path / "missing.toml"))


def test_user_toml_file_with_its_own_values(tmp_path):
    preset_dir = Path(str(resources.files("rrvctl") / "presets"))
    source = (preset_dir / "talebitooti2017_road_rail.toml").read_text()
    user = tmp_path / "my_vehicle.toml"
    user.write_text(source.replace("mass = 10000.0", "mass = 12000.0"))
    params = load_preset(str(user))
    assert params.vehicle.carbody.mass == 12000.0
    user.write_text(source.replace("[vehicle.carbody]", "[vehicle.carbody]\ncolour = 1"))
    message = r"my_vehicle.toml: unknown key `vehicle.carbody.colour`"
    with pytest.raises(ParameterError, match=message):
        load_preset(str(user))


def test_replace_path_revalidates(params):
    stiff = replace_path(params, "track.pad.stiffness", 1e10)
    assert stiff.track.pad.stiffness == 1e10
    assert params.track.pad.stiffness == 6.5e7
    with pytest.raises(ParameterError, match=r"unknown parameter `track.pads.stiffness`"):
        replace_path(params, "track.pads.stiffness", 1.0)
    with pytest.raises(dataclasses.FrozenInstanceError):
        params.gravity = 1.0  # type: ignore[misc]


def test_minimum_sleepers_counts_the_wheelbase(params):
    needed = minimum_sleepers(params.vehicle, params.track.sleeper_spacing)
    # 7.8 m over wheels at 0.6 m: 13 spacings, plus one sleeper beyond each end wheel and the
    # two fixed rail-end spans.
    assert needed == 16
    replace_path(params, "track.n_sleepers", needed)  # accepted
    with pytest.raises(ParameterError, match=r"must be >= 16"):
        replace_path(params, "track.n_sleepers", needed - 1)


positive = st.floats(min_value=1e-3, max_value=1e9, allow_nan=False)
masses = st.floats(min_value=1.0, max_value=1e6, allow_nan=False)
inertias = st.floats(min_value=0.1, max_value=1e8, allow_nan=False)


@settings(max_examples=40, deadline=None)
@given(mass=masses, inertia=inertias, k=positive, c=st.floats(0, 1e7))
def test_valid_values_are_accepted_unchanged(mass, inertia, k, c):
    assert RigidBody(mass, inertia).mass == mass
    element = SpringDamper(k, c)
    assert (element.stiffness, element.damping) == (k, c)
    assert Rail(2e11, 3e-5, min(mass, 1e4)).mass_per_length == min(mass, 1e4)


@pytest.mark.parametrize(
    ("build", "message"),
    [
        (
            lambda: RigidBody(1e-300, 450.0),
            r"`mass` must be within \[1, 1e\+06\] \[kg\]; got 1e-300",
        ),
        (lambda: RigidBody(0.99, 450.0), r"`mass` must be within"),
        (lambda: RigidBody(1.01e6, 450.0), r"`mass` must be within"),
        (lambda: RigidBody(800.0, 1e-3), r"`pitch_inertia` must be within"),
        (lambda: SpringDamper(1e15, 0.0), r"`stiffness` must be within .*Hertz"),
        (lambda: SpringDamper(1e6, 1e13), r"`damping` must be within"),
        (lambda: Rail(2e11, 3e-5, 1e5), r"`mass_per_length` must be within"),
    ],
)
def test_values_outside_the_physical_ranges_are_refused(build, message):
    with pytest.raises(ParameterError, match=message):
        build()
    SpringDamper(1e14, 1e12)  # the limits themselves are allowed
    RigidBody(1.0, 0.1)


def test_parameters_need_track_and_vehicle(params):
    with pytest.raises(TypeError):
        Parameters(vehicle=params.vehicle)  # type: ignore[call-arg]


def test_scale_track_stiffness_scales_the_five_stiffnesses_only(params):
    stiff = scale_track_stiffness(params, 10.0)
    track, base = stiff.track, params.track
    assert track.rail.youngs_modulus == pytest.approx(10 * base.rail.youngs_modulus)
    for name in ("pad", "ballast", "ballast_shear", "subgrade"):
        assert getattr(track, name).stiffness == pytest.approx(10 * getattr(base, name).stiffness)
        assert getattr(track, name).damping == getattr(base, name).damping
    assert (track.sleeper_mass, track.ballast_mass) == (base.sleeper_mass, base.ballast_mass)
    assert stiff.vehicle == params.vehicle
    with pytest.raises(ParameterError, match="`factor` must be > 0"):
        scale_track_stiffness(params, 0.0)


def test_newton_clark_case_gives_the_82_kn_wheel_load():
    case = newton_clark()
    v = case.params.vehicle
    p0 = (v.carbody.mass / 4 + v.bogie.mass / 2 + v.wheelset_mass) * case.params.gravity
    assert p0 == pytest.approx(82e3, rel=1e-12) and v.wheelset_mass == 500.0
    assert case.flat.depth == pytest.approx(3e-4) and case.flat.length == 0.05
    assert case.speed == pytest.approx(117 / 3.6)
    # on the leading wheel; G of Zhai's new-tread law for a 0.46 m wheel, 4.57e-8 R^-0.149
    assert case.flat.wheel == 1
    assert case.params.hertz_constant == pytest.approx(4.57e-8 * 0.46**-0.149, rel=1e-12)


@pytest.mark.parametrize("name", VEHICLE_PRESETS)
def test_carbody_length_of_each_preset_overhangs_the_bogies(name):
    vehicle = load_preset(name).vehicle
    length = {"talebitooti2017_road_rail": 10.0, "zhai2009_double_deck_coach": 25.5,
              "iwnicki1998_manchester_benchmark": 26.4}[name]  # fmt: skip
    assert vehicle.carbody_length == length
    assert vehicle.carbody_half_length == length / 2 > vehicle.bogie_semi_spacing
    # a set that does not give it: the ends above the bogie centres (no overhang)
    bare = dataclasses.replace(vehicle, carbody_length=None)
    assert bare.carbody_half_length == vehicle.bogie_semi_spacing
    assert dataclasses.replace(vehicle, carbody_length=2 * vehicle.bogie_semi_spacing)


@pytest.mark.parametrize(
    ("build", "low", "high"),
    [
        (lambda v: RigidBody(v, 450.0), 1.0, 1e6),  # [kg]
        (lambda v: RigidBody(800.0, v), 0.1, 1e8),  # [kg m^2]
        (lambda v: Rail(2e11, 3e-5, v), 1.0, 1e4),  # [kg/m]
        (lambda v: SpringDamper(v, 0.0), None, 1e14),  # [N/m]: any value > 0 up to 1e14
        (lambda v: SpringDamper(1e6, v), None, 1e12),  # [N s/m]
    ],
)
def test_physical_ranges_hold_exactly_at_both_bounds(build, low, high):
    """The documented ranges of PHYSICAL_RANGES: each bound is allowed, a value 1e-9 beyond
    it is refused with a message that states the range."""
    message = re.escape(f"must be within [{low or 0:g}, {high:g}]")
    build(high)
    with pytest.raises(ParameterError, match=message):
        build(high * (1 + 1e-9))
    if low is None:
        build(1e-300)  # no lower bound but > 0
        return
    build(low)
    with pytest.raises(ParameterError, match=message):
        build(low * (1 - 1e-9))


def test_validated_numbers_are_stored_as_python_floats(params):
    """``number`` turns ints and numpy scalars into ``float``: a TOML ``800`` or a
    ``numpy.float32`` is the same stored value as ``800.0``."""
    body = RigidBody(np.float32(800.0), 450)
    assert type(body.mass) is float and type(body.pitch_inertia) is float
    shifted = replace_path(params, "vehicle_offset", 1)
    assert type(shifted.vehicle_offset) is float


def test_vehicle_offset_must_be_a_finite_number(params):
    with pytest.raises(ParameterError, match=r"`vehicle_offset` must be finite; got nan"):
        replace_path(params, "vehicle_offset", math.nan)
    with pytest.raises(ParameterError, match=r"`vehicle_offset` must be a number; got '1'"):
        replace_path(params, "vehicle_offset", "1")


def test_wheelset_spacing_equal_to_the_bogie_spacing_is_refused(params):
    """l2 = l1 puts the two inner wheelsets on one point (the bogies overlap)."""
    with pytest.raises(ParameterError, match=r"`vehicle.wheelset_semi_spacing` must be <.*3 >= 3"):
        replace_path(params, "vehicle.wheelset_semi_spacing", 3.0)
    assert replace_path(params, "vehicle.wheelset_semi_spacing", 2.999).vehicle


def test_carbody_length_bounds_are_two_and_six_bogie_semi_spacings(params):
    """``L`` in ``[2 l_1, 6 l_1]``: with l1 = 3 m, 6 m and 18 m are allowed, just beyond not."""
    for length in (6.0, 18.0):
        assert replace_path(params, "vehicle.carbody_length", length).vehicle.carbody_length == (
            length
        )
    with pytest.raises(ParameterError, match=r"must be >= the bogie spacing"):
        replace_path(params, "vehicle.carbody_length", 6.0 * (1 - 1e-9))
    with pytest.raises(ParameterError, match=r"must be <= 3 times the bogie spacing = 18 \[m\]"):
        replace_path(params, "vehicle.carbody_length", 18.0 * (1 + 1e-9))


@pytest.mark.parametrize(
    ("name", "value", "match"),
    [
        ("n_sleepers", 1, r"`track.n_sleepers` must be >= 2; got 1"),
        ("elements_per_span", 0, r"`track.elements_per_span` must be >= 1; got 0"),
        ("elements_per_span", 9, r"`track.elements_per_span` must be <= 8; got 9"),
        ("elements_per_span", True, r"`track.elements_per_span` must be an integer; got True"),
        ("n_sleepers", 40.0, r"`track.n_sleepers` must be an integer; got 40.0"),
    ],
)
def test_track_integer_rules_refuse_just_beyond_their_bounds(params, name, value, match):
    with pytest.raises(ParameterError, match=match):
        dataclasses.replace(params.track, **{name: value})


def test_track_integer_rules_accept_their_bounds_and_numpy_integers(params):
    """2 sleepers and 1 to 8 elements per span are allowed (the track alone: the vehicle's
    sleeper count is a rule of the whole set); a numpy integer (a sweep over ``np.arange``)
    is taken and stored as ``int``."""
    track = params.track
    assert dataclasses.replace(track, n_sleepers=2).n_sleepers == 2
    for n in (1, 8):
        assert dataclasses.replace(track, elements_per_span=n).elements_per_span == n
    swept = replace_path(params, "track.n_sleepers", np.int64(30))
    assert swept.track.n_sleepers == 30 and type(swept.track.n_sleepers) is int
    json.dumps(to_dict(swept))


def test_contact_formula_is_checked_when_the_contact_is_built():
    with pytest.raises(ParameterError, match=r"`contact.formula` must be one of new, worn; got"):
        Contact(formula="old")


def test_zero_bump_stop_stiffness_is_no_bump_stop():
    """``bump_stop_stiffness`` >= 0, 0 meaning no bump stop."""
    assert ActuatorParameters(bump_stop_stiffness=0.0).bump_stop_stiffness == 0.0
    with pytest.raises(ParameterError, match=r"`actuator.bump_stop_stiffness` must be >= 0"):
        ActuatorParameters(bump_stop_stiffness=-1.0)


def test_default_gravity_is_the_9_81_of_zhais_papers(params):
    assert params.gravity == 9.81
    assert Parameters(vehicle=params.vehicle, track=params.track).gravity == 9.81


@pytest.mark.parametrize(
    ("offset", "needed"),
    # smallest N with (N - 1) d / 2 >= 3.9 + |offset| + d, d = 0.6 m
    [(0.1, 17), (0.3, 17), (-0.3, 17), (1.2, 20), (-1.2, 20)],
)
def test_minimum_sleepers_with_an_offset_by_hand(params, offset, needed):
    """A shift either way moves one outer wheel towards a rail end; a reach that falls exactly
    on a sleeper (0.3 m: 2 reach / d is 14 + 2e-15 in floating point) needs no extra one."""
    assert minimum_sleepers(params.vehicle, 0.6, offset) == needed
    shifted = replace_path(params, "vehicle_offset", offset)
    replace_path(shifted, "track.n_sleepers", needed)  # accepted
    with pytest.raises(ParameterError, match=rf"`track.n_sleepers` must be >= {needed} to carry"):
        replace_path(shifted, "track.n_sleepers", needed - 1)


def test_to_dict_drops_none_and_holds_plain_values(params):
    """Nested dicts of str, int and float only (JSON- and TOML-friendly), ``None`` dropped."""
    data = to_dict(params)
    assert "hertz_constant" not in data["contact"] and "shear_modulus" in data["track"]["rail"]
    bare = to_dict(dataclasses.replace(params.vehicle, carbody_length=None))
    assert "carbody_length" not in bare

    def leaves(node):
        for value in node.values():
            yield from leaves(value) if isinstance(value, dict) else [value]

    assert all(type(v) in (str, int, float) for v in leaves(data))
    assert from_dict(json.loads(json.dumps(data))) == params


def test_scale_carbody_mass_keeps_the_radius_of_gyration(params):
    """Payload x 1.5 on the default vehicle: 10 000 -> 15 000 kg, 8.4e4 -> 1.26e5 kg m^2."""
    heavy = scale_carbody_mass(params, 1.5)
    assert heavy.vehicle.carbody.mass == pytest.approx(15000.0, rel=1e-15)
    assert heavy.vehicle.carbody.pitch_inertia == pytest.approx(1.26e5, rel=1e-15)
    assert heavy.vehicle.bogie == params.vehicle.bogie and heavy.track == params.track
    with pytest.raises(ParameterError, match="`factor` must be > 0"):
        scale_carbody_mass(params, -1.0)


def test_presets_are_listed_vehicles_first_each_alphabetically():
    assert [(info.kind, info.name) for info in list_presets()] == [
        ("vehicle", "iwnicki1998_manchester_benchmark"),
        ("vehicle", "talebitooti2017_road_rail"),
        ("vehicle", "zhai2009_double_deck_coach"),
        ("track", "zhai2004_ballasted_track"),
    ]


def test_a_loaded_file_carries_its_preset_name_citation_and_notes(tmp_path):
    """``Parameters.name`` is the file's ``[preset] name`` (its stem where it has none); the
    citation and the notes are the ones ``list_presets`` shows."""
    source = (SHIPPED / f"{DEFAULT_PRESET}.toml").read_text(encoding="utf-8")
    copy = tmp_path / "my_vehicle.toml"
    copy.write_text(source, encoding="utf-8")
    params = load_preset(str(copy))
    info = {i.name: i for i in list_presets()}[DEFAULT_PRESET]
    assert params.name == DEFAULT_PRESET
    assert params.citation == info.citation and params.citation.startswith("ESTIMATE for")
    assert params.notes == info.notes and params.notes.startswith("ESTIMATE. The paper")
    copy.write_text(source.replace(f'name = "{DEFAULT_PRESET}"\n', ""), encoding="utf-8")
    assert load_preset(str(copy)).name == "my_vehicle"


def test_a_track_given_overrides_the_vehicle_files_own_track(tmp_path):
    own = _vehicle_with_its_own_track(tmp_path)
    track = (SHIPPED / "zhai2004_ballasted_track.toml").read_text(encoding="utf-8")
    short = tmp_path / "short.toml"
    short.write_text(track.replace("n_sleepers = 40", "n_sleepers = 30"), encoding="utf-8")
    assert track_file(str(own), track=str(short)) == short
    assert load_preset(str(own), track=str(short)).track.n_sleepers == 30
    assert load_preset(str(own)).track.n_sleepers == 40


def test_is_track_file_tells_a_track_from_a_vehicle_carrying_its_own(tmp_path):
    assert is_track_file("zhai2004_ballasted_track") and not is_track_file(DEFAULT_PRESET)
    # no `[preset] kind`: the tables decide
    own = _vehicle_with_its_own_track(tmp_path)
    text = own.read_text(encoding="utf-8")
    assert 'kind = "vehicle"\n' in text
    own.write_text(text.replace('kind = "vehicle"\n', ""), encoding="utf-8")
    assert not is_track_file(str(own))
    bare = tmp_path / "bare_track.toml"
    bare.write_text("[track]\n" + own.read_text().split("\n[track]\n", 1)[1], encoding="utf-8")
    assert is_track_file(str(bare))
