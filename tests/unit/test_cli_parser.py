"""The ``rrvctl`` parser itself: help on everything, one meaning per option name, one error form."""

import argparse

import pytest

from rrvctl.cli import COMMANDS, INTEGRATOR_CHOICES, build_parser, main


def _subparsers(parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return action
    raise AssertionError("no sub-commands")


def _options(parser):
    """(option string, action) of every option but --help."""
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        for flag in action.option_strings:
            yield flag, action


SUBCOMMANDS = [c.name for c in COMMANDS]


def test_every_subcommand_has_a_summary_and_a_description():
    sub = _subparsers(build_parser())
    summaries = {a.dest: a.help for a in sub._choices_actions}
    assert set(sub.choices) == set(SUBCOMMANDS)
    for name, parser in sub.choices.items():
        assert summaries[name] and len(summaries[name]) > 15, name
        assert parser.description and len(parser.description) > 40, name
        assert parser.description != summaries[name], name


@pytest.mark.parametrize("name", SUBCOMMANDS)
def test_every_option_has_help_text(name):
    parser = _subparsers(build_parser()).choices[name]
    for flag, action in _options(parser):
        assert action.help and action.help != argparse.SUPPRESS, f"{name} {flag}"
        assert len(action.help) >= 15, f"{name} {flag}: {action.help!r}"
        if action.choices:  # the choices are listed in the usage, and explained in the help
            assert action.metavar is None, f"{name} {flag} hides its choices"


def _meaning(action):
    """What an option is, independently of its default and wording: its destination, kind,
    value type, number of values and choices."""
    kind = type(action).__name__
    type_name = getattr(action.type, "__name__", None)
    return (action.dest, kind, type_name, action.nargs, tuple(action.choices or ()))


def test_no_option_name_means_two_things():
    meanings: dict[str, dict[tuple, list[str]]] = {}
    for name, parser in _subparsers(build_parser()).choices.items():
        for flag, action in _options(parser):
            meanings.setdefault(flag, {}).setdefault(_meaning(action), []).append(name)
    clashes = {flag: m for flag, m in meanings.items() if len(m) > 1}
    assert not clashes, clashes


def test_track_is_the_track_model_and_irregularity_the_rail_input_everywhere():
    for name, parser in _subparsers(build_parser()).choices.items():
        options = dict(_options(parser))
        if "--track" in options:
            assert options["--track"].choices == ("elastic", "rigid"), name
        assert "--track-model" not in options, name
        if "--irregularity" in options:
            assert "irregularity" in options["--irregularity"].help, name
    comfort = _subparsers(build_parser()).choices["comfort"]
    assert {"--track", "--irregularity"} <= dict(_options(comfort)).keys()


def test_integrator_choices_are_the_simulators_table():
    from rrvctl.simulate import INTEGRATORS

    assert tuple(INTEGRATORS) == INTEGRATOR_CHOICES
    simulate = _subparsers(build_parser()).choices["simulate"]
    assert dict(_options(simulate))["--integrator"].choices == INTEGRATOR_CHOICES


@pytest.mark.parametrize(
    "argv",
    [
        ["simulate", "--speed", "-1", "--duration", "1", "--irregularity", "dip"],  # argparse
        ["simulate", "--speed", "1", "--duration", "1", "--irregularity", "wave:x=1"],  # library
        ["bode", "--input", "track.profile"],  # a required option missing
        ["modes", "--preset", "nothing"],  # a preset
    ],
)
def test_one_error_form_for_argparse_and_library_errors(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert len(err.splitlines()) == 1
    assert err.startswith(f"rrvctl {argv[0]}: error: ")


def test_help_and_version_exit_0(capsys):
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.startswith("rrvctl ")
    for name in SUBCOMMANDS:
        assert main([name, "--help"]) == 0
        out = capsys.readouterr().out
        assert out.startswith(f"usage: rrvctl {name}")


def test_tune_defaults_differ_between_api_and_cli_and_both_say_so():
    """``rrvctl.tune()`` keeps the paper's formulation (its ``settings``, ``excitation`` and
    ``check`` are the paper's), ``rrvctl tune`` runs the engineering design: each text names
    the other's default."""
    import inspect

    import rrvctl
    from rrvctl.cli import build_parser

    default = inspect.signature(rrvctl.tune).parameters["formulation"].default
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices["tune"]
    option = next(a for a in sub._actions if a.dest == "formulation")
    assert (default, option.default) == ("paper", "engineering")
    assert "rrvctl.tune() defaults to paper" in option.help
    doc = " ".join(rrvctl.tune.__doc__.split())
    assert "``rrvctl tune`` defaults to ``--formulation engineering``" in doc


_SHORT_GA = ["--population", "30", "--generations", "50"]


def _tune_designs(*options: str):
    """The design settings ``rrvctl tune`` builds with ``options``, and without them."""
    from rrvctl import load_preset
    from rrvctl.cli.tune import _design

    parser, params = build_parser(), load_preset()
    chosen = _design(parser.parse_args(["tune", *_SHORT_GA, *options]), params)
    return chosen, _design(parser.parse_args(["tune", *_SHORT_GA]), params)


def test_tune_sensor_bias_options_reach_the_design_settings():
    """``--accelerometer-bias`` and ``--bias-fraction`` set the budget; left out, the
    settings' defaults (5 mg, 10 %) hold."""
    from rrvctl.tuning.engineering import EngineeringSettings

    settings, default = _tune_designs("--accelerometer-bias", "0.02", "--bias-fraction", "0.25")
    assert (settings.accelerometer_bias, settings.bias_fraction) == (0.02, 0.25)
    ref = EngineeringSettings()
    assert (default.accelerometer_bias, default.bias_fraction) == (
        ref.accelerometer_bias,
        ref.bias_fraction,
    )
    assert ref.accelerometer_bias == pytest.approx(5 * 9.80665e-3)


def test_tune_design_track_reaches_half_a_metre_unless_the_spec_says_otherwise():
    """The design spectrum of ``tune`` runs down to a 0.5 m wavelength, as the settings'
    default does, for any class or spectrum; a spec that sets ``wavelength_min`` keeps it."""
    from rrvctl import load_preset
    from rrvctl.cli.tune import _design
    from rrvctl.tuning.engineering import DESIGN_WAVELENGTH_MIN, EngineeringSettings

    parser = build_parser()
    params = load_preset()
    assert DESIGN_WAVELENGTH_MIN == 0.5
    assert EngineeringSettings().profile.wavelength_min == 0.5
    ga = ["--population", "30", "--generations", "50"]
    for spec in (None, "fra:class=5", "german:low"):
        extra = [] if spec is None else ["--irregularity", spec]
        profile = _design(parser.parse_args(["tune", *ga, *extra]), params).profile
        assert profile.wavelength_min == 0.5, spec
        assert profile.wavelength_max == 304.8, spec
    given = "fra:class=4,wavelength_min=1.524"
    profile = _design(parser.parse_args(["tune", *ga, "--irregularity", given]), params).profile
    assert profile.wavelength_min == 1.524


@pytest.mark.parametrize("structure", ["skyhook", "lqg"])
def test_tune_structure_reaches_the_design_settings_and_is_refused_where_it_cannot_apply(
    capsys, structure
):
    """``--structure skyhook`` or ``lqg`` sets the design's law; it needs both channels and
    the engineering formulation, and says so in one line with exit code 2."""
    from rrvctl import load_preset
    from rrvctl.cli.tune import _design

    parser = build_parser()
    params = load_preset()
    ga = ["--population", "30", "--generations", "50"]
    args = parser.parse_args(["tune", *ga, "--structure", structure])
    assert _design(args, params).structure == structure
    assert _design(parser.parse_args(["tune", *ga]), params).structure == "pid"
    for extra, named in (
        (["--channel", "u1"], "--channel"),
        (["--formulation", "paper"], "--structure"),
    ):
        code = main(["tune", *ga, "--structure", structure, *extra])
        out, err = capsys.readouterr()
        assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
        assert named in err and structure in err


def test_tune_sensor_noise_reaches_the_design_and_bad_values_are_refused(capsys):
    """``--sensor-noise A,S`` and ``--noise-fraction F`` set the noise budget; a single level
    or a negative one is refused in one line naming the option, exit code 2."""

    design, default = _tune_designs("--sensor-noise", "0.02,1e-4", "--noise-fraction", "0.2")
    assert design.sensor_noise == (0.02, 1e-4) and design.noise_fraction == 0.2
    assert default.sensor_noise == (0.01, 5e-5) and default.noise_fraction == 0.1
    for bad in (["--sensor-noise", "0.02"], ["--sensor-noise", "-1,0"], ["--noise-fraction", "2"]):
        code = main(["tune", *_SHORT_GA, *bad])
        out, err = capsys.readouterr()
        assert code == 2 and out == "" and len(err.strip().splitlines()) == 1, err
        assert bad[0] in err


def test_integer_options_accept_both_ends_of_their_range():
    """An integer option's range is closed: ``--seed`` takes 0 and 2**63 - 1, ``--n`` 1 and
    the largest count."""
    from rrvctl.limits import MAX_FREQUENCIES

    parser = build_parser()
    for seed in (0, 2**63 - 1):
        assert parser.parse_args(["tune", "--seed", str(seed)]).seed == seed
    for n in (1, MAX_FREQUENCIES):
        assert parser.parse_args(["receptance", "--n", str(n)]).n == n


@pytest.mark.parametrize("bad", ["0.01,5e-5,0", "0.01,5e-5,", "0.01"])
def test_sensor_noise_takes_exactly_two_levels(capsys, bad):
    """``--sensor-noise`` with other than two levels is refused naming the option, exit 2."""
    with pytest.raises(SystemExit) as exit_:
        build_parser().parse_args(["tune", "--sensor-noise", bad])
    assert exit_.value.code == 2
    assert "--sensor-noise" in capsys.readouterr().err


def test_rigid_track_refuses_the_options_of_the_elastic_track(capsys):
    """``--track rigid`` with ``--sleepers`` or ``--track-preset`` is refused in one line naming
    each option given, exit 2."""
    for extra, named in (
        (["--sleepers", "30"], ["`--sleepers`"]),
        (["--track-preset", "zhai2004_ballasted_track"], ["`--track-preset`"]),
        (
            ["--sleepers", "30", "--track-preset", "zhai2004_ballasted_track"],
            ["`--sleepers`", "`--track-preset`"],
        ),
    ):
        code = main(["modes", "--track", "rigid", *extra])
        out, err = capsys.readouterr()
        assert code == 2 and out == "" and len(err.splitlines()) == 1, err
        assert "`--track rigid`" in err and all(name in err for name in named), err


def test_a_refusal_names_the_option_and_keeps_the_rest_of_the_message(capsys):
    """A preset refusal names the option, ``--track-preset``, and lists the preset names
    unchanged: ``track`` inside ``zhai2004_ballasted_track`` is no option name."""
    code = main(["modes", "--track-preset", "nope"])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""
    assert err.startswith("rrvctl modes: error: `--track-preset` must be one of ")
    assert "zhai2004_ballasted_track or a .toml file; got 'nope'" in err


def test_a_sleeper_count_from_a_track_file_is_named_as_the_files_key(capsys, tmp_path):
    """A track file's ``n_sleepers`` too large to build is refused naming the file and
    ``track.n_sleepers``, not ``--sleepers``, which the command line did not set."""
    from pathlib import Path

    import rrvctl

    text = (Path(rrvctl.__file__).parent / "presets" / "zhai2004_ballasted_track.toml").read_text()
    assert "n_sleepers = 40 " in text
    track = tmp_path / "long.toml"
    track.write_text(text.replace("n_sleepers = 40 ", "n_sleepers = 100000 ", 1))
    code = main(["modes", "--track-preset", str(track)])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and len(err.splitlines()) == 1, err
    assert "`track.n_sleepers` = 100000" in err and "--sleepers" not in err, err
    assert err.startswith("rrvctl modes: error: long.toml: `track.n_sleepers`"), err
