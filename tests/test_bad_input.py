"""Bad input across every command and input file: refused in one line, no traceback, no file.

Each case runs ``rrvctl.cli.main`` in-process (as the console script does) in an empty working
folder holding only the fixture files below, and asserts

- the exit code (2: refused before any work; 1: the run failed),
- one line on stderr, ``rrvctl <command>: error: ...``, naming the parameter,
- no traceback and nothing on stdout,
- no file left behind: the folder holds exactly the fixture files afterwards.

A few cases run in a real process, to prove that nothing reaches the interpreter's own error
printing (``--json > /dev/full``, an environment variable read at import).
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from rrvctl.cli import main
from tests._hang import hang_guard

ROOT = Path(__file__).resolve().parent.parent
PRESET = (ROOT / "rrvctl" / "presets" / "talebitooti2017_road_rail.toml").read_text()
TRACK = (ROOT / "rrvctl" / "presets" / "zhai2004_ballasted_track.toml").read_text()

GOOD_GAINS = {"channels": {"u1": {"kp": 1e5, "ki": 1e5, "kd": 1e4}}}
DESIGN = {
    "formulation": "engineering",
    "controller_ss": {
        "A": [], "B": [], "C": [], "D": [[0.0] * 4] * 2, "dt": 1e-3,
        "inputs": ["sensor.acc_front", "sensor.acc_rear", "sensor.stroke_front",
                   "sensor.stroke_rear"],
        "outputs": ["actuator.u1", "actuator.u2"],
    },
    "force_limit_n": 1e4,
}  # fmt: skip


def _preset(old: str, new: str) -> str:
    assert old in PRESET, old
    return PRESET.replace(old, new, 1)


FIXTURES = {
    "binary.toml": b"\x00\x01\x02rrvctl\xff\xfe",
    "binary.json": b"\x89PNG\r\n\x1a\n\x00\x00",
    "binary.csv": b"0,0\n\x00\x00\x00",
    "latin1.toml": PRESET.replace("[preset]", "# caf\u00e9 Z\u00fcrich\n[preset]").encode(
        "latin-1"
    ),
    "latin1.json": '{"channels": {"u1": {"kp": 1, "ki": 1, "kd": 1}}, "note": "\u00e9"}'.encode(
        "latin-1"
    ),
    "latin1.csv": "# mesur\u00e9\n0,0\n1,0.001\n".encode("latin-1"),
    "broken.toml": b"[vehicle\nmass = ",
    "unknown_key.toml": PRESET.replace("[preset]", "[preset]\ncolour = 'red'").encode(),
    "light_bogie.toml": _preset("mass = 800.0", "mass = 1e-300").encode(),
    "heavy_body.toml": _preset("mass = 10000.0", "mass = 1e300").encode(),
    "string_mass.toml": _preset("mass = 800.0", "mass = '800'").encode(),
    "negative_damping.toml": _preset("damping = 1.5e4", "damping = -1.5e4").encode(),
    "huge_stiffness.toml": _preset("stiffness = 1.0e6", "stiffness = 1e300").encode(),
    "bad_track.toml": TRACK.replace("stiffness = 6.5e7", "stiffness = -6.5e7", 1).encode(),
    "broken.json": b'{"channels": {"u1": ',
    "list.json": b"[1, 2, 3]",
    "empty.json": b"",
    "bool_gain.json": json.dumps({"channels": {"u1": {"kp": True, "ki": 1e5, "kd": 1e4}}}).encode(),
    "string_gain.json": json.dumps({"channels": {"u1": {"kp": "1e5", "ki": 1, "kd": 1}}}).encode(),
    "nan_gain.json": b'{"channels": {"u1": {"kp": NaN, "ki": 1, "kd": 1}}}',
    "inf_gain.json": b'{"channels": {"u1": {"kp": Infinity, "ki": 1, "kd": 1}}}',
    "no_kd.json": json.dumps({"channels": {"u1": {"kp": 1, "ki": 1}}}).encode(),
    "u3.json": json.dumps({"channels": {"u3": {"kp": 1, "ki": 1, "kd": 1}}}).encode(),
    "no_channels.json": json.dumps({"channels": {}}).encode(),
    "gains.json": json.dumps(GOOD_GAINS).encode(),
    # `rrvctl tune --json` of the engineering formulation: its discrete controller (here a
    # static zero gain), the settings it was designed for
    "design.json": json.dumps(DESIGN).encode(),
    # the ideal-actuator optimum: unstable behind the preset's servo and delay
    "corner.json": json.dumps({"channels": {"u1": {"kp": 8.2e7, "ki": 1e6, "kd": 9.2e5}}}).encode(),
    "design_noss.json": json.dumps({"formulation": "engineering", **GOOD_GAINS}).encode(),
    "design_5hz.json": json.dumps(
        {**DESIGN, "settings": {"actuator": {"bandwidth_hz": 5.0}, "damper_scale": 1.0}}
    ).encode(),
    "design_bad_d.json": json.dumps(
        {**DESIGN, "controller_ss": {**DESIGN["controller_ss"], "D": [[0.0] * 4] * 3}}
    ).encode(),
    "design_nan.json": json.dumps(
        {**DESIGN, "controller_ss": {**DESIGN["controller_ss"], "dt": "nan"}}
    ).encode(),
    "design_input.json": json.dumps(
        {**DESIGN, "controller_ss": {**DESIGN["controller_ss"], "inputs": ["carbody.z"] * 4}}
    ).encode(),
    "deep.json": b"[" * 100_000 + b"]" * 100_000,
    "one_row.csv": b"0,0\n",
    "three_columns.csv": b"0,0,0\n1,0,0\n",
    "text_value.csv": b"0,0\n1,high\n",
    "decreasing.csv": b"0,0\n1,0.001\n0.5,0\n",
    "nan.csv": b"0,0\n1,nan\n",
    "empty.csv": b"",
    "ckpt.u1.json": b"\x00binary checkpoint",
    "latin_ckpt.u1.json": '{"format": "\u00e9"}'.encode("latin-1"),
    "dir_ckpt.u1.json/": None,
    "folder/": None,
    "out_dir.npz/": None,
    "out_dir.png/": None,
    "out_dir.json/": None,
    "report_file": b"a file where a folder is wanted",
}


def _make_fixtures(root: Path) -> None:
    for name, content in FIXTURES.items():
        path = root / name.rstrip("/")
        if content is None:
            path.mkdir()
        else:
            path.write_bytes(content)
    for name in ("pipe.csv", "pipe.svg"):  # special files the atomic rename would replace
        os.mkfifo(root / name)
    for name in ("fifo.toml", "fifo.csv", "fifo.json"):  # inputs that would block a reader
        os.mkfifo(root / name)


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


def _simulate(speed: str, duration: str) -> list[str]:
    """``rrvctl simulate`` over the dip at ``speed`` [m/s] for ``duration`` [s], as typed."""
    return ["simulate", "--irregularity", "dip", "--speed", speed, "--duration", duration]


def _comfort(irregularity: str) -> list[str]:
    """``rrvctl comfort`` over ``irregularity`` at 10 m/s, as typed."""
    return ["comfort", "--irregularity", irregularity, "--speed", "10"]


SIM = _simulate("7.5", "0.1")
BODE = ["bode", "--input", "track.profile", "--output", "carbody.acc_z", "--n", "20"]
COMFORT = ["comfort", "--irregularity", "fra:class=6", "--speed", "10", "--method", "spectral"]
TUNE = ["tune", "--population", "4", "--generations", "1"]
PAPER_TUNE = [*TUNE, "--formulation", "paper"]

# (id, argv, exit code, words the message must contain)
CASES = [
    # --- the command line itself
    ("no-command", [], 2, ["COMMAND"]),
    ("unknown-command", ["fly"], 2, ["invalid choice"]),
    ("presets-unknown-option", ["presets", "--bogus"], 2, ["--bogus"]),
    ("modes-positional", ["modes", "extra"], 2, ["extra"]),
    ("comfort-old-track-model", [*COMFORT, "--track-model", "rigid"], 2, ["--track-model"]),
    # --- --preset and --track-preset files
    ("preset-unknown-name", ["modes", "--preset", "nope"], 2, ["preset", "nope"]),
    ("preset-missing-file", ["modes", "--preset", "missing.toml"], 2, ["missing.toml", "exist"]),
    ("preset-missing-folder", ["modes", "--preset", "no/where.toml"], 2, ["where.toml", "exist"]),
    ("preset-directory", ["modes", "--preset", "folder/"], 2, ["folder", "directory"]),
    ("preset-binary", ["modes", "--preset", "binary.toml"], 2, ["binary.toml", "binary"]),
    ("preset-latin1", ["modes", "--preset", "latin1.toml"], 2, ["latin1.toml", "UTF-8"]),
    ("preset-broken", ["static", "--preset", "broken.toml"], 2, ["broken.toml", "TOML"]),
    ("preset-unknown-key", ["static", "--preset", "unknown_key.toml"], 2, ["preset.colour"]),
    ("preset-light-bogie", ["modes", "--preset", "light_bogie.toml"], 2, ["bogie.mass", "1e-300"]),
    ("preset-heavy-body", ["modes", "--preset", "heavy_body.toml"], 2, ["carbody.mass", "kg"]),
    ("preset-string-mass", ["modes", "--preset", "string_mass.toml"], 2, ["bogie.mass", "number"]),
    ("preset-neg-damping", ["static", "--preset", "negative_damping.toml"], 2, ["damping"]),
    ("preset-huge-stiffness", ["static", "--preset", "huge_stiffness.toml"], 2, ["stiffness"]),
    ("preset-dev-zero", ["modes", "--preset", "/dev/null/x.toml"], 2, ["x.toml"]),
    ("track-preset-unknown", ["modes", "--track-preset", "nope"], 2, ["nope"]),
    ("track-preset-directory", ["modes", "--track-preset", "folder/"], 2, ["directory"]),
    ("track-preset-binary", ["modes", "--track-preset", "binary.toml"], 2, ["binary"]),
    ("track-preset-latin1", ["modes", "--track-preset", "latin1.toml"], 2, ["UTF-8"]),
    ("track-preset-bad-value", ["modes", "--track-preset", "bad_track.toml"], 2, ["stiffness"]),
    ("receptance-preset-dir", ["receptance", "--preset", "folder/"], 2, ["directory"]),
    ("receptance-preset-binary", ["receptance", "--preset", "binary.toml"], 2, ["binary"]),
    ("tune-preset-latin1", [*TUNE, "--preset", "latin1.toml"], 2, ["UTF-8"]),
    ("simulate-preset-missing", [*SIM, "--preset", "missing.toml"], 2, ["missing.toml"]),
    ("comfort-preset-dir", [*COMFORT, "--preset", "folder/"], 2, ["directory"]),
    ("reproduce-preset-unknown", ["reproduce", "--out", "r", "--preset", "nope"], 2, ["preset"]),
    # --- model size
    ("sleepers-zero", ["modes", "--sleepers", "0"], 2, ["--sleepers", "> 0"]),
    ("sleepers-negative", ["modes", "--sleepers", "-3"], 2, ["--sleepers"]),
    ("sleepers-text", ["modes", "--sleepers", "many"], 2, ["--sleepers", "integer"]),
    ("sleepers-float", ["modes", "--sleepers", "1e5"], 2, ["--sleepers", "integer"]),
    ("sleepers-too-few", ["modes", "--sleepers", "5"], 2, ["`--sleepers`", "16"]),
    ("sleepers-100000-modes", ["modes", "--sleepers", "100000"], 2, ["`--sleepers` = 100000"]),
    ("sleepers-dense-modes", ["modes", "--sleepers", "3000", "--all"], 2, ["sleepers", "memory"]),
    ("sleepers-100000-static", ["static", "--sleepers", "100000"], 2, ["`--sleepers` = 100000"]),
    ("sleepers-100000-simulate", [*SIM, "--sleepers", "100000"], 2, ["`--sleepers` = 100000"]),
    (
        "sleepers-100000-receptance",
        ["receptance", "--sleepers", "100000"],
        2,
        ["`--sleepers` = 100000"],
    ),
    ("sleepers-dense-tune", [*TUNE, "--sleepers", "3000"], 2, ["`--sleepers` = 3000", "memory"]),
    ("sleepers-dense-bode-pid", [*BODE, "--sleepers", "3000", "--control", "pid"], 2, ["memory"]),
    ("sleepers-dense-comfort", [*COMFORT, "--sleepers", "3000", "--control", "lqr"], 2, ["memory"]),
    ("track-invalid", ["modes", "--track", "soft"], 2, ["--track", "soft"]),
    ("static-track-invalid", ["static", "--track", "ballasted"], 2, ["--track"]),
    # --- modes and receptance options
    ("modes-fmax-negative", ["modes", "--fmax", "-1"], 2, ["--fmax"]),
    ("modes-fmax-text", ["modes", "--fmax", "high"], 2, ["--fmax", "number"]),
    ("modes-fmax-nan", ["modes", "--fmax", "nan"], 2, ["--fmax", "finite"]),
    ("modes-fmax-inf", ["modes", "--fmax", "inf"], 2, ["--fmax", "finite"]),
    ("modes-all-value", ["modes", "--all=yes"], 2, ["--all"]),
    ("receptance-at", ["receptance", "--at", "top"], 2, ["--at"]),
    ("receptance-fmin-zero", ["receptance", "--fmin", "0"], 2, ["--fmin", "> 0"]),
    ("receptance-fmin-negative", ["receptance", "--fmin", "-5"], 2, ["--fmin"]),
    ("receptance-fmax-text", ["receptance", "--fmax", "x"], 2, ["--fmax"]),
    ("receptance-fmin-above-fmax", ["receptance", "--fmin", "100", "--fmax", "10"], 2, ["--fmin"]),
    ("receptance-fmin-equal-fmax", ["receptance", "--fmin", "10", "--fmax", "10"], 2, ["--fmin"]),
    ("receptance-n-zero", ["receptance", "--n", "0"], 2, ["--n"]),
    ("receptance-n-float", ["receptance", "--n", "1e8"], 2, ["--n", "integer"]),
    ("receptance-n-huge", ["receptance", "--n", "100000000"], 2, ["--n", "100000"]),
    # --- bode
    ("bode-no-input", ["bode", "--output", "carbody.acc_z"], 2, ["--input"]),
    ("bode-no-output", ["bode", "--input", "track.profile"], 2, ["--output"]),
    ("bode-input-unknown", ["bode", "--input", "foo", "--output", "carbody.acc_z"], 2, ["foo"]),
    ("bode-output-unknown", ["bode", "--input", "track.profile", "--output", "bar"], 2, ["bar"]),
    ("bode-n-huge", [*BODE, "--n", "100000000"], 2, ["--n"]),
    (
        "bode-n-1e8",
        ["bode", "--input", "track.profile", "--output", "carbody.z", "--n", "1e8"],
        2,
        ["--n"],
    ),
    ("bode-fmin-above-fmax", [*BODE, "--fmin", "50", "--fmax", "5"], 2, ["--fmin"]),
    ("bode-speed-zero", [*BODE, "--speed", "0"], 2, ["--speed"]),
    ("bode-speed-huge", [*BODE, "--speed", "1e6"], 2, ["--speed", "150"]),
    ("bode-speed-nan", [*BODE, "--speed", "nan"], 2, ["--speed", "finite"]),
    ("bode-control-unknown", [*BODE, "--control", "magic"], 2, ["--control"]),
    ("bode-gains-without-pid", [*BODE, "--gains", "gains.json"], 2, ["--gains", "--control pid"]),
    (
        "bode-gains-skyhook",
        [*BODE, "--control", "skyhook", "--gains", "gains.json"],
        2,
        ["--gains"],
    ),
    (
        "bode-control-actuator-input",
        ["bode", "--input", "actuator.front", "--output", "carbody.z", "--control", "skyhook"],
        2,
        ["input with --control"],
    ),
    ("bode-skyhook-one-value", [*BODE, "--control", "skyhook", "--skyhook", "1"], 2, ["--skyhook"]),
    (
        "bode-skyhook-negative",
        [*BODE, "--control", "skyhook", "--skyhook", "-1", "2"],
        2,
        ["--skyhook"],
    ),
    (
        "bode-sample-time-zero",
        [*BODE, "--control", "pid", "--sample-time", "0"],
        2,
        ["--sample-time"],
    ),
    (
        "bode-sample-time-1s",
        [*BODE, "--control", "pid", "--sample-time", "1"],
        2,
        ["--sample-time", "0.1"],
    ),
    (
        "bode-ideal-actuator-passive",
        [*BODE, "--ideal-actuator"],
        2,
        ["--ideal-actuator", "--control"],
    ),
    (
        "bode-fmax-above-nyquist",
        [*BODE, "--control", "skyhook", "--fmax", "600"],
        2,
        ["--fmax", "Nyquist", "500"],
    ),
    (
        "simulate-ideal-actuator-passive",
        [*SIM, "--ideal-actuator"],
        2,
        ["--ideal-actuator", "--control"],
    ),
    ("comfort-ideal-actuator-passive", [*COMFORT, "--ideal-actuator"], 2, ["--ideal-actuator"]),
    # --- --gains files
    *[
        (f"gains-{name}-{cmd[0]}", [*cmd, "--control", "pid", "--gains", name], 2, words)
        for cmd in (SIM, BODE, COMFORT)
        for name, words in (
            ("missing.json", ["--gains", "missing.json", "exist"]),
            ("folder", ["--gains", "directory"]),
            ("binary.json", ["--gains", "binary"]),
            ("latin1.json", ["--gains", "UTF-8"]),
            ("broken.json", ["--gains", "JSON"]),
            ("bool_gain.json", ["--gains", "u1.kp", "number"]),
        )
    ],
    ("gains-empty", [*SIM, "--control", "pid", "--gains", "empty.json"], 2, ["--gains", "JSON"]),
    ("gains-list", [*SIM, "--control", "pid", "--gains", "list.json"], 2, ["--gains", "channels"]),
    ("gains-string", [*SIM, "--control", "pid", "--gains", "string_gain.json"], 2, ["u1.kp"]),
    ("gains-nan", [*SIM, "--control", "pid", "--gains", "nan_gain.json"], 2, ["u1.kp", "finite"]),
    ("gains-inf", [*SIM, "--control", "pid", "--gains", "inf_gain.json"], 2, ["u1.kp", "finite"]),
    ("gains-no-kd", [*SIM, "--control", "pid", "--gains", "no_kd.json"], 2, ["--gains", "kd"]),
    ("gains-u3", [*SIM, "--control", "pid", "--gains", "u3.json"], 2, ["--gains", "u1"]),
    (
        "gains-no-channels",
        [*SIM, "--control", "pid", "--gains", "no_channels.json"],
        2,
        ["--gains"],
    ),
    ("gains-deep", [*SIM, "--control", "pid", "--gains", "deep.json"], 2, ["--gains", "deep"]),
    (
        "gains-dev-null-dir",
        [*SIM, "--control", "pid", "--gains", "/dev/null/g.json"],
        2,
        ["--gains"],
    ),
    # --- simulate
    (
        "simulate-no-irregularity",
        ["simulate", "--speed", "7.5", "--duration", "1"],
        2,
        ["--irregularity"],
    ),
    ("simulate-no-speed", ["simulate", "--irregularity", "dip", "--duration", "1"], 2, ["--speed"]),
    (
        "simulate-no-duration",
        ["simulate", "--irregularity", "dip", "--speed", "7.5"],
        2,
        ["--duration"],
    ),
    ("simulate-speed-zero", _simulate("0", "1"), 2, ["--speed"]),
    ("simulate-speed-negative", _simulate("-7", "1"), 2, ["--speed"]),
    ("simulate-speed-1e6", _simulate("1e6", "1"), 2, ["--speed", "150"]),
    ("simulate-speed-text", _simulate("fast", "1"), 2, ["--speed"]),
    ("simulate-duration-zero", _simulate("7", "0"), 2, ["--duration"]),
    ("simulate-duration-negative", _simulate("7", "-1"), 2, ["--duration"]),
    ("simulate-duration-inf", _simulate("7", "inf"), 2, ["--duration"]),
    ("simulate-duration-1e-300", _simulate("7", "1e-300"), 2, ["duration", "10"]),
    ("simulate-duration-1e9", _simulate("7", "1e9"), 2, ["duration", "steps"]),
    ("simulate-dt-zero", [*SIM, "--dt", "0"], 2, ["--dt"]),
    ("simulate-dt-text", [*SIM, "--dt", "small"], 2, ["--dt"]),
    ("simulate-dt-1e300", [*SIM, "--dt", "1e300"], 2, ["dt", "10"]),
    ("simulate-dt-above-duration", [*SIM, "--dt", "0.5"], 2, ["dt"]),
    ("simulate-dt-few-steps", [*SIM, "--dt", "0.02"], 2, ["dt", "10"]),
    (
        "simulate-dt-coarse-for-flat",
        [
            "simulate",
            "--irregularity",
            "flat:length=0.06",
            "--speed",
            "20",
            "--duration",
            "0.2",
            "--dt",
            "0.002",
        ],
        2,
        ["dt", "excitation"],
    ),
    ("simulate-dt-tiny", [*SIM, "--dt", "1e-12"], 2, ["dt", "steps"]),
    ("simulate-integrator", [*SIM, "--integrator", "euler"], 2, ["--integrator"]),
    ("simulate-zhai-unstable-dt", [*SIM, "--integrator", "zhai", "--dt", "1e-3"], 2, ["dt"]),
    ("simulate-model", [*SIM, "--model", "hertz"], 2, ["--model"]),
    ("simulate-control", [*SIM, "--control", "fuzzy"], 2, ["--control"]),
    ("simulate-gains-without-pid", [*SIM, "--gains", "gains.json"], 2, ["--gains"]),
    (
        "simulate-sample-time-text",
        [*SIM, "--control", "pid", "--sample-time", "x"],
        2,
        ["--sample-time"],
    ),
    # --- irregularity specs
    *[
        (
            f"irregularity-{i}",
            ["simulate", "--irregularity", spec, "--speed", "7.5", "--duration", "0.1"],
            2,
            words,
        )
        for i, (spec, words) in enumerate(
            [
                ("wave:length=1", ["wave"]),
                ("", ["irregularity"]),
                ("dip:length=-1", ["dip.length"]),
                ("dip:length=0", ["dip.length"]),
                ("dip:length=x", ["length"]),
                ("dip:depth=1e300", ["dip.depth", "0.1"]),
                ("dip:depth=0.5", ["dip.depth", "0.1"]),
                ("dip:depth=nan", ["depth"]),
                ("dip:colour=red", ["colour"]),
                ("dip:length", ["length"]),
                ("bump:height=1e300", ["bump.height"]),
                ("joint:depth=-0.01", ["joint.depth"]),
                ("hump:radius=0", ["hump.radius"]),
                ("hump:radius=-2000", ["hump.radius"]),
                ("hump:height=0.8", ["hump.height", "0.5"]),
                ("hump:height=nan", ["hump.height"]),
                ("hump:start=-1", ["hump.start"]),
                ("hump:length=20", ["length", "radius"]),
                ("grade:change=0.3", ["grade.change", "0.1"]),
                ("grade:change=0", ["grade.change"]),
                ("grade:radius=x", ["radius"]),
                ("joint:shape=square", ["shape"]),
                ("sine:wavelength=2", ["sine.amplitude"]),
                ("sine:wavelength=2,amplitude=1e300", ["sine.amplitude"]),
                ("sine:wavelength=-2,amplitude=0.001", ["sine.wavelength"]),
                ("flat:length=-0.05", ["flat.length"]),
                ("flat:length=0.06,wheel=9", ["wheel"]),
                ("flat:length=0.06,shape=square", ["shape"]),
                ("fra:class=9", ["`fra.class`", "1, 2, 3, 4, 5, 6"]),
                ("fra:class=x", ["class"]),
                ("german:medium", ["german.level"]),
                ("fra:class=6,seed=-1", ["seed"]),
                ("file:missing.csv", ["missing.csv", "exist"]),
                ("file:folder", ["folder", "directory"]),
                ("file:binary.csv", ["binary.csv", "binary"]),
                ("file:latin1.csv", ["latin1.csv", "UTF-8"]),
                ("file:one_row.csv", ["one_row.csv", "2"]),
                ("file:three_columns.csv", ["three_columns.csv", "columns"]),
                ("file:text_value.csv", ["text_value.csv", "height"]),
                ("file:decreasing.csv", ["decreasing.csv", "distance"]),
                ("file:nan.csv", ["nan.csv", "finite"]),
                ("file:empty.csv", ["empty.csv"]),
            ]
        )
    ],
    # --- output files: extension, folder, directory, device; checked before any work
    *[
        (f"out-{i}", [*cmd, flag, path], 2, [flag, *words])
        for i, (cmd, flag, path, words) in enumerate(
            [
                (SIM, "--out", "run.txt", [".npz"]),
                (SIM, "--out", "run", ["extension"]),
                (SIM, "--out", "run.npz.bak", [".npz"]),
                (SIM, "--out", "out_dir.npz", ["directory"]),
                (SIM, "--out", "no/folder/run.npz", ["does not exist"]),
                (SIM, "--out", "report_file/run.npz", ["not a folder"]),
                (SIM, "--out", "/dev/full", [".npz"]),
                (SIM, "--out", "/dev/null/x.csv", ["not a folder"]),
                (SIM, "--plot", "run.jpg", [".png"]),
                (SIM, "--plot", "out_dir.png", ["directory"]),
                (SIM, "--plot", "no/folder/run.png", ["does not exist"]),
                (BODE, "--plot", "bode.txt", [".png"]),
                (BODE, "--plot", "bode", ["extension"]),
                (BODE, "--plot", "out_dir.png", ["directory"]),
                (BODE, "--plot", "no/bode.png", ["does not exist"]),
                (["receptance"], "--plot", "r.gif", [".png"]),
                (["receptance"], "--plot", "out_dir.png", ["directory"]),
                (["receptance"], "--plot", "missing/r.svg", ["does not exist"]),
                (["bench"], "--out", "bench.txt", [".json"]),
                (["bench"], "--out", "out_dir.json", ["directory"]),
                (["bench"], "--out", "no/bench.json", ["does not exist"]),
                (PAPER_TUNE, "--checkpoint", "no/folder/ck", ["does not exist"]),
                (PAPER_TUNE, "--checkpoint", "dir_ckpt", ["directory"]),
            ]
        )
    ],
    ("out-existing-pipe", [*SIM, "--out", "pipe.csv"], 2, ["--out", "not a regular file"]),
    ("receptance-track-preset", ["receptance", "--track-preset", "nope"], 2, ["`--track-preset`"]),
    ("dt-one-step", [*SIM[:-2], "--duration", "0.1", "--dt", "0.5"], 2, ["`--duration`", "`--dt`"]),
    (
        "pid-sample-time-below-the-filters",
        [*SIM, "--control", "pid", "--sample-time", "0.1"],
        2,
        ["`--sample-time` must be < 0.0025 s", "anti-aliasing"],
    ),
    *(
        # a folder that is there but takes no file (procfs): not "no such file or directory"
        [("out-in-proc", [*SIM, "--out", "/proc/run.npz"], 2, ["'/proc'", "takes no new files"])]
        if Path("/proc/self").is_dir()
        else []
    ),
    ("plot-existing-pipe", [*BODE, "--plot", "pipe.svg"], 2, ["--plot", "not a regular file"]),
    ("reproduce-out-file", ["reproduce", "--out", "report_file"], 2, ["out"]),
    ("reproduce-out-missing-parent", ["reproduce", "--out", "report_file/sub"], 2, ["out"]),
    # --- tune
    ("tune-population-zero", ["tune", "--population", "0"], 2, ["--population"]),
    ("tune-population-small", ["tune", "--population", "2"], 2, ["--population", "4"]),
    ("tune-population-huge", ["tune", "--population", "100000"], 2, ["--population"]),
    ("tune-population-text", ["tune", "--population", "many"], 2, ["--population"]),
    ("tune-generations-zero", ["tune", "--generations", "0"], 2, ["--generations"]),
    ("tune-generations-float", ["tune", "--generations", "1e9"], 2, ["--generations"]),
    (
        "tune-evaluations",
        ["tune", "--population", "1000", "--generations", "10000"],
        2,
        ["--population", "--generations"],
    ),
    ("tune-seed-negative", ["tune", "--seed", "-1"], 2, ["--seed", ">= 0"]),
    ("tune-seed-text", ["tune", "--seed", "x"], 2, ["--seed"]),
    ("tune-seed-huge", ["tune", "--seed", str(2**64)], 2, ["--seed"]),
    ("tune-duration-1e9", ["tune", "--duration", "1e9"], 2, ["--duration", "60"]),
    ("tune-duration-1e-6", ["tune", "--duration", "1e-6"], 2, ["--duration", "0.5"]),
    ("tune-duration-zero", ["tune", "--duration", "0"], 2, ["--duration"]),
    ("tune-speed-1e6", ["tune", "--speed", "1e6"], 2, ["--speed"]),
    ("tune-workers-zero", ["tune", "--workers", "0"], 2, ["--workers"]),
    ("tune-workers-huge", ["tune", "--workers", "100000"], 2, ["--workers", "per core"]),
    ("tune-crossover-above-1", ["tune", "--crossover-fraction", "2"], 2, ["--crossover-fraction"]),
    (
        "tune-crossover-negative",
        ["tune", "--crossover-fraction", "-0.1"],
        2,
        ["--crossover-fraction"],
    ),
    ("tune-crossover-text", ["tune", "--crossover-fraction", "half"], 2, ["--crossover-fraction"]),
    ("tune-channel", ["tune", "--channel", "u3"], 2, ["--channel"]),
    ("tune-formulation", ["tune", "--formulation", "best"], 2, ["--formulation"]),
    (
        "tune-resume-missing-engineering",
        [*TUNE, "--resume", "--checkpoint", "nothing"],
        2,
        ["--checkpoint", "exist"],
    ),
    ("tune-speeds-empty", ["tune", "--speeds", "5,,10"], 2, ["--speeds"]),
    ("tune-mass-scales-high", ["tune", "--mass-scales", "0.8,3"], 2, ["--mass-scales", "<= 2"]),
    ("tune-mass-scales-low", ["tune", "--mass-scales", "0.1"], 2, ["--mass-scales", ">= 0.5"]),
    ("tune-mass-scales-empty", ["tune", "--mass-scales", "0.8,,1.2"], 2, ["--mass-scales"]),
    ("tune-mass-scales-text", ["tune", "--mass-scales", "heavy"], 2, ["--mass-scales"]),
    (
        "tune-mass-scales-paper",
        ["tune", "--formulation", "paper", "--mass-scales", "0.8"],
        2,
        ["--mass-scales", "engineering"],
    ),
    ("tune-speeds-huge", ["tune", "--speeds", "5,1e6"], 2, ["--speeds", "150"]),
    ("tune-speeds-negative", ["tune", "--speeds", "-5"], 2, ["--speeds"]),
    ("tune-irregularity-local", [*TUNE, "--irregularity", "dip"], 2, ["--irregularity", "random"]),
    ("tune-force-limit", ["tune", "--force-limit", "-1"], 2, ["--force-limit"]),
    ("tune-bias-negative", ["tune", "--accelerometer-bias", "-0.1"], 2, ["--accelerometer-bias"]),
    ("tune-bias-huge", ["tune", "--accelerometer-bias", "5"], 2, ["--accelerometer-bias", "<= 1"]),
    ("tune-bias-fraction", ["tune", "--bias-fraction", "1.5"], 2, ["--bias-fraction", "<= 1"]),
    (
        "tune-bias-paper",
        ["tune", "--formulation", "paper", "--bias-fraction", "0.2"],
        2,
        ["--bias-fraction", "engineering"],
    ),
    ("tune-stroke-limit", ["tune", "--stroke-limit", "0"], 2, ["--stroke-limit"]),
    ("tune-actuator-bandwidth", ["tune", "--actuator-bandwidth", "x"], 2, ["--actuator-bandwidth"]),
    ("tune-resume-no-checkpoint", ["tune", "--resume"], 2, ["--resume", "--checkpoint"]),
    (
        "tune-actuator-bandwidth-negative",
        ["tune", "--actuator-bandwidth", "-3"],
        2,
        ["--actuator-bandwidth", "> 0"],
    ),
    ("tune-force-limit-zero", ["tune", "--force-limit", "0"], 2, ["--force-limit", "> 0"]),
    ("tune-force-limit-huge", ["tune", "--force-limit", "1e7"], 2, ["--force-limit", "<= 500000"]),
    ("tune-stroke-limit-huge", ["tune", "--stroke-limit", "10"], 2, ["--stroke-limit", "<= 0.3"]),
    (
        "tune-actuator-bandwidth-huge",
        ["tune", "--actuator-bandwidth", "1e9"],
        2,
        ["--actuator-bandwidth", "<= 250", "Nyquist"],
    ),
    ("tune-stroke-limit-text", ["tune", "--stroke-limit", "abc"], 2, ["--stroke-limit", "abc"]),
    ("tune-speeds-text", ["tune", "--speeds", "5,fast"], 2, ["--speeds"]),
    (
        "tune-irregularity-fra-class",
        [*TUNE, "--irregularity", "fra:class=9"],
        2,
        ["--irregularity", "`fra.class`"],
    ),
    (
        "tune-irregularity-german-level",
        [*TUNE, "--irregularity", "german:medium"],
        2,
        ["--irregularity", "german.level"],
    ),
    # the paper formulation's dip run: refused, not ignored, by the engineering design
    ("tune-engineering-speed", [*TUNE, "--speed", "10"], 2, ["--speed", "--speeds", "paper"]),
    ("tune-engineering-duration", [*TUNE, "--duration", "5"], 2, ["--duration", "paper"]),
    (
        "tune-checkpoint-missing-folder",
        [*TUNE, "--checkpoint", "missing/run"],
        2,
        ["--checkpoint", "missing", "does not exist"],
    ),
    (
        "tune-resume-missing-folder",
        [*TUNE, "--checkpoint", "missing/run", "--resume"],
        2,
        ["--checkpoint", "missing"],
    ),
    (
        "comfort-unstable-sampled-loop",
        [*COMFORT, "--track", "rigid", "--control", "pid", "--gains", "corner.json"],
        2,
        ["`--control pid --gains corner.json` gives an unstable sampled closed loop"],
    ),
    # the engineering design as --gains: its discrete controller, on the preset's actuator only
    *[
        (
            f"{argv[0]}-ideal-actuator-with-the-engineering-design",
            [*argv, "--control", "pid", "--gains", "design.json", "--ideal-actuator"],
            2,
            ["--ideal-actuator", "design.json", "engineering"],
        )
        for argv in (SIM, BODE, COMFORT)
    ],
    (
        "bode-engineering-design-sample-time",
        [*BODE, "--control", "pid", "--gains", "design.json", "--sample-time", "0.002"],
        2,
        ["--sample-time", "0.002", "0.001", "design.json"],
    ),
    *[
        (
            f"bode-engineering-design-{name}",
            [*BODE, "--control", "pid", "--gains", f"design_{name}.json"],
            2,
            ["--gains", f"design_{name}.json", *words],
        )
        for name, words in (
            ("noss", ["controller_ss"]),
            ("5hz", ["actuator.bandwidth_hz", "--force"]),
            ("bad_d", ["controller_ss.D", "2 x 4"]),
            ("nan", ["controller_ss.dt"]),
            ("input", ["controller_ss.inputs", "carbody.z"]),
        )
    ],
    (
        "tune-resume-missing",
        [*PAPER_TUNE, "--resume", "--checkpoint", "nothing"],
        2,
        ["--checkpoint", "exist"],
    ),
    (
        "tune-resume-binary",
        [*PAPER_TUNE, "--resume", "--checkpoint", "ckpt"],
        2,
        ["--checkpoint", "binary"],
    ),
    (
        "tune-resume-latin1",
        [*PAPER_TUNE, "--resume", "--checkpoint", "latin_ckpt"],
        2,
        ["--checkpoint", "UTF-8"],
    ),
    (
        "tune-resume-directory",
        [*PAPER_TUNE, "--resume", "--checkpoint", "dir_ckpt"],
        2,
        ["--checkpoint", "directory"],
    ),
    # --- comfort
    ("comfort-no-irregularity", ["comfort", "--speed", "10"], 2, ["--irregularity"]),
    ("comfort-no-speed", ["comfort", "--irregularity", "fra:class=6"], 2, ["--speed"]),
    ("comfort-local-irregularity", _comfort("dip"), 2, ["--irregularity", "random"]),
    ("comfort-file-irregularity", _comfort("file:latin1.csv"), 2, ["--irregularity", "random"]),
    ("comfort-fra-class", _comfort("fra:class=9"), 2, ["--irregularity", "`fra.class`"]),
    ("comfort-german-level", _comfort("german:medium"), 2, ["--irregularity", "german.level"]),
    ("comfort-unknown-key", _comfort("fra:class=6,depth=1"), 2, ["--irregularity", "depth"]),
    ("comfort-speed-1e6", [*COMFORT[:3], "--speed", "1e6"], 2, ["--speed"]),
    ("comfort-seeds-zero", [*COMFORT, "--seeds", "0"], 2, ["--seeds"]),
    ("comfort-seeds-huge", [*COMFORT, "--seeds", "100000"], 2, ["--seeds", "1000"]),
    ("comfort-duration-zero", [*COMFORT, "--duration", "0"], 2, ["--duration"]),
    (
        "comfort-duration-in-start-up",
        [*COMFORT[:-1], "montecarlo", "--duration", "2"],
        2,
        ["`--duration` must be > 4.28 s", "start-up"],
    ),
    ("comfort-method", [*COMFORT[:5], "--method", "exact"], 2, ["--method"]),
    ("comfort-contact", [*COMFORT, "--contact", "soft"], 2, ["--contact"]),
    ("comfort-track", [*COMFORT, "--track", "soft"], 2, ["--track"]),
    ("comfort-workers", [*COMFORT, "--workers", "0"], 2, ["--workers"]),
    ("comfort-paper-gains-unstable", [*COMFORT, "--control", "pid"], 2, ["unstable"]),
    # --- reproduce and bench
    ("reproduce-workers-zero", ["reproduce", "--out", "r", "--workers", "0"], 2, ["--workers"]),
    ("reproduce-seed-negative", ["reproduce", "--out", "r", "--seed", "-1"], 2, ["--seed"]),
    ("reproduce-seed-text", ["reproduce", "--out", "r", "--seed", "one"], 2, ["--seed"]),
    ("reproduce-quick-value", ["reproduce", "--out", "r", "--quick=yes"], 2, ["--quick"]),
    ("bench-workers-zero", ["bench", "--workers", "0"], 2, ["--workers"]),
    ("bench-workers-huge", ["bench", "--workers", "100000"], 2, ["--workers"]),
    # --- inputs that are not regular files: refused at once, never read (a FIFO would block)
    ("preset-fifo", ["static", "--preset", "./fifo.toml"], 2, ["fifo.toml", "FIFO"]),
    ("preset-device", ["static", "--preset", "/dev/zero"], 2, ["/dev/zero", "device"]),
    (
        "irregularity-fifo",
        ["simulate", "--irregularity", "file:fifo.csv", "--speed", "7.5", "--duration", "0.1"],
        2,
        ["fifo.csv", "FIFO"],
    ),
    ("gains-fifo", [*SIM, "--control", "pid", "--gains", "fifo.json"], 2, ["fifo.json", "FIFO"]),
    # --- gains that overflow the loop (PID gains of an unstable loop are warned of)
    (
        "skyhook-overflow",
        [*SIM, "--control", "skyhook", "--skyhook", "1e300", "1e300"],
        2,
        ["--skyhook", "1e300"],
    ),
    # --- file names beyond the file system's limit: refused before any work, exit 2
    ("out-name-300", [*SIM, "--out", "x" * 300 + ".npz"], 2, ["--out", "too long"]),
    ("plot-name-300", [*SIM, "--plot", "x" * 300 + ".png"], 2, ["--plot", "too long"]),
    ("out-name-256", [*SIM, "--out", "x" * 252 + ".npz"], 2, ["--out", "too long"]),
    (
        "checkpoint-name-300",
        [*TUNE, "--channel", "u1", "--checkpoint", "x" * 300],
        2,
        ["--checkpoint", "too long"],
    ),
    ("reproduce-out-300", ["reproduce", "--out", "d/" + "x" * 300], 2, ["`--out` folder", "255"]),
    # --- options that do nothing with the others given: refused, not ignored
    ("frame-and-moving", [*SIM, "--moving", "--frame", "fixed"], 2, ["--frame", "--moving"]),
    ("modes-all-and-fmax", ["modes", "--all", "--fmax", "50"], 2, ["--all", "--fmax"]),
    ("bode-skyhook-passive", [*BODE, "--skyhook", "1", "5"], 2, ["--skyhook", "--control skyhook"]),
    (
        "bode-sample-time-passive",
        [*BODE, "--sample-time", "0.01"],
        2,
        ["--sample-time", "--control pid"],
    ),
    (
        "simulate-sample-time-skyhook",
        [*SIM, "--control", "skyhook", "--sample-time", "0.002"],
        2,
        ["--sample-time", "--control pid"],
    ),
    ("comfort-spectral-seeds", [*COMFORT, "--seeds", "50"], 2, ["--seeds", "--method spectral"]),
    ("comfort-spectral-contact", [*COMFORT, "--contact", "linear"], 2, ["--contact"]),
    ("comfort-spectral-duration", [*COMFORT, "--duration", "5"], 2, ["--duration"]),
    (
        "rigid-track-sleepers",
        ["modes", "--track", "rigid", "--sleepers", "50"],
        2,
        ["--sleepers", "--track rigid"],
    ),
    (
        "smooth-rail-with-keys",
        ["simulate", "--irregularity", "none:depth=1", "--speed", "5", "--duration", "0.1"],
        2,
        ["smooth rail", "no parameters"],
    ),
    # --- a negative number in exponent form reaches its range check
    ("dt-negative-exponent", [*SIM, "--dt", "-1e-4"], 2, ["--dt", "> 0"]),
    ("speed-negative-no-upper-reason", [*_simulate("-5", "0.1")], 2, ["--speed", "> 0 [m/s]; got"]),
]


@pytest.fixture
def folder(tmp_path, monkeypatch):
    _make_fixtures(tmp_path)
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize(
    ("argv", "code", "words"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_input_is_refused_in_one_line(folder, capsys, argv, code, words):
    before = _tree(folder)
    result = main(argv)
    out, err = capsys.readouterr()
    lines = err.splitlines()
    assert result == code, err
    assert out == ""
    assert "Traceback" not in err
    errors = [line for line in lines if ": error: " in line]
    assert len(errors) == 1 and lines[-1] == errors[0], err  # notes may come first
    command = argv[0] if argv and not argv[0].startswith("-") and argv[0] != "fly" else None
    prefix = f"rrvctl {command}: error: " if command else "rrvctl: error: "
    assert errors[0].startswith(prefix), err
    for word in words:
        assert word in errors[0], (word, err)
    assert _tree(folder) == before


def test_case_ids_are_unique_and_many():
    ids = [c[0] for c in CASES]
    assert len(set(ids)) == len(ids)
    assert len(ids) >= 150


ENVIRONMENT_CASES = [
    ("NUMBA_NUM_THREADS", "0", ["NUMBA_NUM_THREADS", ">= 1"]),
    ("NUMBA_NUM_THREADS", "two", ["NUMBA_NUM_THREADS"]),
    ("RRVCTL_MEMORY_LIMIT", "lots", ["RRVCTL_MEMORY_LIMIT", "GiB"]),
    ("RRVCTL_MEMORY_LIMIT", "-1", ["RRVCTL_MEMORY_LIMIT"]),
]


@pytest.mark.parametrize(("name", "value", "words"), ENVIRONMENT_CASES)
def test_bad_environment_is_refused_in_one_line(folder, capsys, monkeypatch, name, value, words):
    monkeypatch.setenv(name, value)
    before = _tree(folder)
    assert main([*SIM, "--out", "run.npz"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.splitlines()) == 1 and "Traceback" not in err
    assert all(word in err for word in words)
    assert _tree(folder) == before


def test_memory_limit_can_be_lowered(folder, capsys, monkeypatch):
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", "0.001")  # 1 MiB: even 40 sleepers are too many
    assert main(["modes", "--all"]) == 2  # every mode: the dense analysis
    err = capsys.readouterr().err
    assert "254 DOF" in err and "`--sleepers`" in err
    assert "1.02 MiB memory limit (RRVCTL_MEMORY_LIMIT in GiB sets it)" in err
    monkeypatch.setenv("RRVCTL_MEMORY_LIMIT", "0.01")  # 10 MiB: 40 sleepers need ~9.8 MiB
    assert main(["modes", "--track", "rigid", "--json"]) == 0
    assert main(["modes", "--sleepers", "50", "--all"]) == 2
    assert "314 DOF" in capsys.readouterr().err
    # without --all, the default leaves the dense analysis too big for the limit for the
    # sparse one of the modes it lists, and says so
    assert main(["modes", "--sleepers", "50"]) == 0
    assert "by the sparse path instead" in capsys.readouterr().err


@pytest.fixture
def readonly_folder(tmp_path):
    """A folder no new file can be made in (for root, who ignores permissions: /sys)."""
    if os.geteuid() != 0:
        path = tmp_path / "readonly"
        path.mkdir()
        path.chmod(0o555)
        yield path
        path.chmod(0o755)
        return
    if not os.path.isdir("/sys") or (os.access("/sys", os.W_OK) and _can_create("/sys")):
        pytest.skip("no read-only folder for root")
    yield Path("/sys")


def _can_create(folder):
    try:
        fd = os.open(os.path.join(folder, ".rrvctl-probe"), os.O_WRONLY | os.O_CREAT | os.O_EXCL)
    except OSError:
        return False
    os.close(fd)
    os.unlink(os.path.join(folder, ".rrvctl-probe"))
    return True


@pytest.mark.parametrize(
    "argv",
    [
        [*SIM, "--out", "{ro}/run.npz"],
        [*SIM, "--plot", "{ro}/run.png"],
        [*BODE, "--plot", "{ro}/bode.pdf"],
        ["bench", "--out", "{ro}/bench.json"],
        [*PAPER_TUNE, "--checkpoint", "{ro}/ck"],
    ],
)
def test_read_only_output_folder_is_refused_before_work(capsys, readonly_folder, argv):
    argv = [a.replace("{ro}", str(readonly_folder)) for a in argv]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "cannot be written" in err and "Traceback" not in err


# --------------------------------------------------------------------------------------------
# in a real process: nothing reaches the interpreter's own error printing


def _rrvctl(*argv, stdout=subprocess.PIPE, env=None, cwd=None):
    environment = {**os.environ, "PYTHONPATH": str(ROOT), **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "rrvctl", *argv],
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        env=environment,
        cwd=cwd,
        timeout=hang_guard(120),
        check=False,
    )


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full")
def test_json_to_a_full_disk_is_one_line_exit_1():
    with open("/dev/full", "w") as full:
        proc = _rrvctl("presets", "--json", stdout=full)
    assert proc.returncode == 1, proc.stderr
    assert proc.stderr.splitlines() == [
        "rrvctl presets: error: cannot write to standard output: No space left on device"
    ]


def test_numba_threads_zero_in_a_real_process(tmp_path):
    proc = _rrvctl(*SIM, env={"NUMBA_NUM_THREADS": "0"}, cwd=tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.splitlines()) == 1 and "NUMBA_NUM_THREADS" in proc.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "argv",
    [
        ["modes", "--preset", "{tmp}"],
        ["simulate", "--irregularity", "dip", "--speed", "7", "--duration", "1", "--out", "{tmp}"],
        [
            "bode",
            "--input",
            "track.profile",
            "--output",
            "carbody.z",
            "--gains",
            "{tmp}/g.json",
            "--control",
            "pid",
        ],
    ],
)
def test_no_traceback_in_a_real_process(tmp_path, argv):
    proc = _rrvctl(*[a.replace("{tmp}", str(tmp_path)) for a in argv], cwd=tmp_path)
    assert proc.returncode == 2 and proc.stdout == ""
    assert len(proc.stderr.splitlines()) == 1 and "Traceback" not in proc.stderr
    assert list(tmp_path.iterdir()) == []


def test_a_write_that_fails_late_is_one_line_exit_1(folder, capsys, monkeypatch):
    """The checks pass, the disk fills during the write: one line, exit 1, no partial file."""
    import rrvctl.simulate.result as result_module

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(result_module.np, "savez_compressed", full_disk)
    before = _tree(folder)
    assert main([*SIM, "--model", "linear", "--out", "run.npz"]) == 1
    out, err = capsys.readouterr()
    assert out == "" and "Traceback" not in err
    assert err.splitlines() == [
        "rrvctl simulate: error: cannot write 'run.npz': No space left on device"
    ]
    assert _tree(folder) == before


def test_out_extension_is_case_insensitive(folder, capsys):
    assert main([*SIM, "--model", "linear", "--out", "run.CSV"]) == 0
    text = (folder / "run.CSV").read_text()
    assert text.startswith("# rrvctl simulation") and "time," in text
    assert main([*SIM, "--model", "linear", "--out", "run.NpZ"]) == 0
    assert (folder / "run.NpZ").read_bytes()[:2] == b"PK"


# --------------------------------------------------------------------------------------------
# names that fit, names that look like markup, frequencies beyond the model


def test_a_long_name_that_fits_is_written(folder, capsys):
    """A 240-character file name is valid: its temporary's name must fit too."""
    name = "y" * 236 + ".npz"
    assert main([*SIM, "--model", "linear", "--out", name]) == 0
    assert (folder / name).read_bytes()[:2] == b"PK"
    assert not [p for p in folder.iterdir() if p.name.startswith(".rrvctl-tmp-")]


DOLLAR_NAME = "a$\\undefinedmacro{x}$b"


def test_a_preset_name_with_dollars_plots(folder, capsys):
    r"""A preset named ``a$\undefinedmacro{x}$b``: the figures are written, the name shown as
    typed (never parsed as mathtext)."""
    (folder / "dollar.toml").write_text(
        _preset('name = "talebitooti2017_road_rail"', f"name = '{DOLLAR_NAME}'")
    )
    assert main([*SIM, "--preset", "./dollar.toml", "--plot", "s.png"]) == 0
    assert main([*BODE, "--preset", "./dollar.toml", "--plot", "b.png"]) == 0
    _, err = capsys.readouterr()
    assert "Traceback" not in err and ": error: " not in err
    assert (folder / "s.png").stat().st_size > 0 and (folder / "b.png").stat().st_size > 0


def test_plain_text_is_shown_as_typed():
    from matplotlib.figure import Figure

    from rrvctl.plots import plain_text, show_literally

    fig = Figure()
    ax = fig.subplots()
    ax.set_title(f"{DOLLAR_NAME} at 10 m/s")
    ax.set_ylabel("acceleration [m/s$^2$]")  # the figure's own markup is kept
    show_literally(fig, [DOLLAR_NAME, "plain"])
    assert ax.get_title() == plain_text(DOLLAR_NAME) + " at 10 m/s"
    assert ax.get_ylabel() == "acceleration [m/s$^2$]"
    fig.canvas.draw()  # no mathtext error
    assert ax.title._preprocess_math(ax.get_title()) == (f"{DOLLAR_NAME} at 10 m/s", False)


def test_a_frequency_range_beyond_the_model_is_warned(folder, capsys):
    assert main([*BODE, "--fmax", "1e15", "--n", "5"]) == 0
    _, err = capsys.readouterr()
    warnings = [line for line in err.splitlines() if ": warning: " in line]
    assert len(warnings) == 1 and "`--fmax` 1e+15 Hz is above 5000 Hz" in warnings[0], err
    assert main([*BODE, "--fmax", "4000", "--n", "5"]) == 0
    assert ": warning: " not in capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# reproduce: a full disk at start, a user's files named like temporaries, a preset's name

STAND_IN = r"""
from rrvctl.reproduce import Comparison, Study, StudyResult
from rrvctl.reproduce.studies._common import save


def _figure(context, name):
    from rrvctl.plots import new_figure

    fig, axes = new_figure(1, 1, height=3.0, width=6.0)
    axes[0, 0].plot([0, 1], [0, 1])
    axes[0, 0].set_title(f"{context.params.name}, acceleration [m/s$^2$]")
    return save(context, fig, name)


def _compute(context):
    return 1.0


def _render(value, context):
    return StudyResult(key="s", title="Study s", summary="A stand-in.",
                       comparisons=(Comparison("x", "m", None, value, 1.0),),
                       figures=(_figure(context, "s.png"),))


STUDY = Study("s", _compute, _render)
"""


@pytest.fixture
def stand_in(tmp_path, monkeypatch):
    from rrvctl.reproduce import runner

    (tmp_path / "bad_input_stand_in.py").write_text(STAND_IN)
    monkeypatch.syspath_prepend(str(tmp_path))
    import bad_input_stand_in

    monkeypatch.setattr(runner, "registered_studies", lambda: (bad_input_stand_in.STUDY,))


def test_reproduce_keeps_a_users_files_named_like_old_temporaries(tmp_path, stand_in):
    """``.notes.20241231.txt`` or ``.draft.12345678`` are a user's; only names with rrvctl's
    temporary prefix and ending are a killed run's."""
    from rrvctl.reproduce import reproduce

    out = tmp_path / "r"
    reproduce(out, progress=False)
    mine = [out / d / n for d in ("", "figures", ".cache")
            for n in (".notes.20241231.txt", ".draft.12345678", ".a.png.1a2b3c4d.png")]  # fmt: skip
    for path in mine:
        path.write_text("mine")
    stale = out / "figures" / ".rrvctl-tmp-s.png-0123456789abcdef.partial.png"
    stale.write_bytes(b"")
    reproduce(out, progress=False)
    assert all(p.read_text() == "mine" for p in mine) and not stale.exists()


def test_reproduce_with_a_dollar_preset_name(tmp_path, stand_in, params):
    import dataclasses

    from rrvctl.reproduce import reproduce

    report = reproduce(
        tmp_path / "r", preset=dataclasses.replace(params, name=DOLLAR_NAME), progress=False
    )
    assert (tmp_path / "r" / "figures" / "s.png").stat().st_size > 0
    assert (tmp_path / "r" / ".cache" / "s.json").is_file()
    md = report.report_md.read_text()
    assert "a\\$\\\\undefinedmacro\\{x\\}\\$b" in md  # Markdown: shown as typed


def test_reproduce_on_a_full_disk_names_the_file(folder, capsys, monkeypatch):
    """The first write of a run (its lock) on a full disk: one line naming the file, exit 1."""
    import rrvctl.reproduce._outdir as outdir

    class FullDisk:
        def __init__(self, handle):
            self._handle = handle

        def __getattr__(self, name):
            return getattr(self._handle, name)

        def flush(self):
            raise OSError(28, "No space left on device")

    real_open = open
    monkeypatch.setattr(outdir, "open", lambda *a, **k: FullDisk(real_open(*a, **k)), raising=False)
    assert main(["reproduce", "--out", "r", "--quick"]) == 1
    out, err = capsys.readouterr()
    assert out == "" and "Traceback" not in err
    assert err.splitlines() == [
        "rrvctl reproduce: error: cannot write 'r/.lock': No space left on device"
    ]


# --------------------------------------------------------------------------------------------
# tune: a tampered checkpoint, in both formulations; a killed run's temporary


@pytest.mark.parametrize(
    "formulation",
    [["--formulation", "paper", "--duration", "0.5"], ["--speeds", "10"]],
    ids=["paper", "engineering"],
)
def test_a_tampered_checkpoint_is_refused_on_the_command_line(folder, capsys, formulation):
    argv = [*TUNE, "--channel", "u1", *formulation, "--checkpoint", "ck", "--seed", "1"]
    # a 4 x 1 GA's engineering design misses its constraints: exit 3, its checkpoint written
    assert main(argv) == (0 if "paper" in formulation else 3)
    capsys.readouterr()
    path = folder / "ck.u1.json"
    data = json.loads(path.read_text())
    worst = max(range(len(data["costs"])), key=data["costs"].__getitem__)
    data["costs"][worst] *= 1.001  # a non-best cost: every consistency rule still holds
    path.write_text(json.dumps(data))
    # a killed write's temporary beside it: the next run removes it
    stale = folder / ".rrvctl-tmp-ck.u1.json-0123456789abcdef.partial"
    stale.write_text("{")
    assert main([*argv, "--resume"]) == 2
    out, err = capsys.readouterr()
    errors = [line for line in err.splitlines() if ": error: " in line]
    assert out == "" and len(errors) == 1 and err.splitlines()[-1] == errors[0], err
    assert "ck.u1.json' fails its integrity check" in errors[0] and "Traceback" not in err
    assert not stale.exists()


def test_a_fifo_in_the_report_folder_is_never_read(tmp_path, stand_in):
    """A FIFO where a cached figure was: the cache check does not wait for a writer, the
    study is recomputed and its figure written over the FIFO."""
    from rrvctl.reproduce import reproduce

    out = tmp_path / "r"
    reproduce(out, progress=False)
    figure = out / "figures" / "s.png"
    figure.unlink()
    os.mkfifo(figure)
    assert not reproduce(out, progress=False).studies["s"].cached
    assert figure.is_file() and figure.stat().st_size > 0


def test_a_fifo_result_file_is_refused(tmp_path):
    from rrvctl.exceptions import ParameterError
    from rrvctl.simulate.result import SimulationResult

    os.mkfifo(tmp_path / "run.npz")
    with pytest.raises(ParameterError, match=r"result file .*run.npz' is a FIFO"):
        SimulationResult.from_npz(tmp_path / "run.npz")
