"""What a GA checkpoint and a gains file were made for, and their contents, checked on use."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from rrvctl._provenance import (
    canonical,
    content_hash,
    first_difference,
    json_ready,
    parameters_hash,
)
from rrvctl.cli import main
from rrvctl.exceptions import ParameterError
from rrvctl.parameters import replace_path
from rrvctl.presets import load_preset
from rrvctl.tuning import GASettings, run_ga
from rrvctl.tuning.tune import TuneSettings, check_gains_provenance, tune

CENTRE = np.array([1.0, -2.0, 0.5])
LOWER, UPPER = [-5.0, -5.0, -5.0], [5.0, 5.0, 5.0]
SETTINGS = GASettings(population_size=6, generations=4)
CONTEXT = {"preset": "a", "speed": 7.5}
TINY = TuneSettings(ga=GASettings(population_size=4, generations=1, mutation="adaptive_feasible"))


def sphere(x: np.ndarray) -> float:
    return float(np.sum((x - CENTRE) ** 2))


@pytest.fixture
def checkpoint(tmp_path):
    """A finished 4-generation run's checkpoint and its result."""
    path = tmp_path / "ga.json"
    result = run_ga(sphere, LOWER, UPPER, SETTINGS, seed=3, checkpoint=path, context=CONTEXT)
    return path, result


def resume(path, settings=SETTINGS, **kwargs):
    kwargs.setdefault("context", CONTEXT)
    return run_ga(sphere, LOWER, UPPER, settings, checkpoint=path, resume=True, **kwargs)


def edit(path, *, seal=True, **changes):
    """Change entries of a checkpoint; ``seal`` recomputes its content hash, so that the checks
    behind the hash (shapes, bounds, counters, the best cost evaluated again) are reached."""
    payload = json.loads(path.read_text())
    for key, value in changes.items():
        payload[key] = value(payload[key]) if callable(value) else value
    if seal:
        payload.pop("content_hash", None)
        payload["content_hash"] = content_hash(payload)
    path.write_text(json.dumps(payload))


# --------------------------------------------------------------------------------------------
# hashes


def test_content_hash_is_exact_and_canonical():
    a = TuneSettings()
    assert content_hash(a) == content_hash(TuneSettings())
    assert content_hash(a) != content_hash(dataclasses.replace(a, speed=7.5 + 1e-12))
    assert content_hash({"x": 1, "y": 2}) == content_hash({"y": 2, "x": 1})
    assert content_hash(np.arange(3.0)) == content_hash([0.0, 1.0, 2.0])
    # JSON round trip of the canonical form is exact (what a checkpoint stores)
    text = json.dumps(canonical(a))
    assert json.loads(text) == canonical(a)
    assert first_difference(json.loads(text), canonical(dataclasses.replace(a, duration=2.0))) == (
        "duration",
        3.0,
        2.0,
    )


def test_parameters_hash_ignores_the_name_only(params):
    renamed = dataclasses.replace(params, name="copy", notes="x", track_name="my_track")
    assert parameters_hash(renamed) == parameters_hash(params)
    heavier = dataclasses.replace(params, gravity=params.gravity * (1 + 1e-9))
    assert parameters_hash(heavier) != parameters_hash(params)
    assert parameters_hash(load_preset("zhai2009_double_deck_coach")) != parameters_hash(params)


# --------------------------------------------------------------------------------------------
# GA checkpoints: made for this run


def test_a_valid_checkpoint_resumes(checkpoint):
    path, result = checkpoint
    again = resume(path)
    np.testing.assert_array_equal(again.x, result.x)
    assert again.cost == result.cost


def test_checkpoint_of_another_context_refused(checkpoint):
    path, _ = checkpoint
    with pytest.raises(ParameterError, match=r"written for another run: `preset` is 'a' there"):
        resume(path, context={"preset": "b", "speed": 7.5})
    with pytest.raises(ParameterError, match=r"`speed` is 7.5 there and 10.0 here"):
        resume(path, context={"preset": "a", "speed": 10.0})
    with pytest.raises(ParameterError, match=r"`settings.population_size` differs"):
        resume(path, dataclasses.replace(SETTINGS, population_size=8))


# --------------------------------------------------------------------------------------------
# GA checkpoints: contents


@pytest.mark.parametrize(
    ("changes", "message"),
    [
        ({"best_x": [9.0, 1.0, 1.0]}, r"`best_x\[0\]` must lie within the bounds \[-5, 5\]; got 9"),
        (
            {"population": lambda p: [*p[:2], [0.0, 6.0, 0.0], *p[3:]]},
            r"`population\[2\]\[1\]` must lie within the bounds",
        ),
        (
            {"population": lambda p: [*p[:1], [float("nan")] * 3, *p[2:]]},
            r"`population\[1\]\[0\]` must be finite; got nan",
        ),
        ({"costs": lambda c: [*c[:-1], float("nan")]}, r"`costs\[5\]` must be finite"),
        ({"population": lambda p: p[:-1]}, r"`population` must have shape \(6, 3\); got \(5, 3\)"),
        ({"history": []}, r"`history` must have shape \(4,\); got \(0,\)"),
        ({"costs": lambda c: ["x"] * len(c)}, r"`costs` must be numbers; got \['x', 'x'"),
        ({"costs": True}, r"`costs` must be numbers; got True"),
        ({"generation": 9}, r"`generation` must be in \[0, 4\]; got 9"),
        ({"generation": 3}, r"`history` must have shape \(3,\)"),
        ({"n_evaluations": 7}, r"`n_evaluations` must be 26 after generation 4"),
        ({"best_cost": -1.0}, r"`best_x` and `best_cost` must be an individual of the population"),
        ({"best_cost": 1e3}, r"`best_cost` must be the lowest cost evaluated"),
        ({"history": lambda h: [*h[:-1], h[-1] - 1]}, r"`history\[-1\]` must be the best cost"),
        ({"step": 0.0}, r"`step` must be in"),
        ({"random_state": [3, [0] * 3, None]}, r"`random_state` must be \[3, 625 integers"),
        ({"random_state": "x"}, r"`random_state` must be"),
        (
            {"random_state": lambda r: [r[0], [*r[1][:-1], 700], r[2]]},
            r"`random_state` must be",
        ),
        ({"seed": -1}, r"`seed` must be an integer >= 0; got -1"),
        ({"context": [1]}, r"`context` must be a table"),
    ],
)
def test_checkpoint_contents_validated(checkpoint, changes, message):
    path, _ = checkpoint
    edit(path, **changes)
    with pytest.raises(ParameterError, match=message) as info:
        resume(path)
    assert str(path) in str(info.value) or "differs" in str(info.value)


# --------------------------------------------------------------------------------------------
# GA checkpoints: integrity (a content hash over the whole state), version, best cost


def _bump(values, i, factor=1.0, add=0.0):
    return [v * factor + add if k == i else v for k, v in enumerate(values)]


TAMPERED = {
    # each silently used before the content hash: an edit that keeps the shapes and the
    # consistency rules
    "a non-best cost x1.001": {
        "costs": lambda c: _bump(c, int(np.argmax(c)), factor=1.001),
    },
    "one gene +0.01": {  # of the last individual (the best is the first: elites lead)
        "population": lambda p: [*p[:-1], _bump(p[-1], 0, add=0.01)],
    },
    "one word of the random state +1": {
        "random_state": lambda r: [r[0], _bump(r[1], 5, add=1), r[2]],
    },
    "the history": {"history": lambda h: _bump(h, 0, factor=1.001)},
    "the mean history": {"mean_history": lambda h: _bump(h, 1, factor=0.999)},
    "n_penalised": {"n_penalised": lambda n: n + 1},
    "the step": {"step": lambda x: x / 2},
    "best_x never evaluated": {
        "best_x": lambda x: _bump(x, 0, add=0.5),
        "population": lambda p: [_bump(p[0], 0, add=0.5), *p[1:]],
    },
    "rrvctl_version": {"rrvctl_version": "0.0.1"},
}


@pytest.mark.parametrize("case", sorted(TAMPERED))
def test_a_tampered_checkpoint_is_refused(checkpoint, case):
    path, result = checkpoint
    assert np.array_equal(result.population[0], result.x)  # the edits above rely on it
    before = path.read_text()
    edit(path, seal=False, **TAMPERED[case])
    assert path.read_text() != before
    with pytest.raises(ParameterError, match=r"fails its integrity check") as info:
        resume(path)
    assert str(path) in str(info.value) and "\n" not in str(info.value)


def test_a_checkpoint_of_another_version_is_refused(checkpoint):
    """Sealed again (as a checkpoint written by that version would be): the version decides."""
    path, _ = checkpoint
    edit(path, rrvctl_version="0.0.1")
    with pytest.raises(ParameterError, match=r"written by rrvctl '0.0.1' and this is rrvctl '"):
        resume(path)


def test_best_x_is_evaluated_again_on_resume(checkpoint):
    """A best candidate that was never evaluated, sealed again: its cost is not the recorded
    one (``kp = 1e5`` beside cost 0.666723, in the paper's formulation)."""
    path, result = checkpoint
    moved = _bump(result.x.tolist(), 0, add=0.5)
    edit(path, best_x=moved, population=lambda p: [moved, *p[1:]])
    with pytest.raises(ParameterError, match=r"`best_x` \[.*\] evaluates to cost .*, not the "
                       r"recorded `best_cost`"):  # fmt: skip
        resume(path)


def test_a_checkpoint_of_format_1_is_refused(checkpoint):
    path, _ = checkpoint
    edit(path, format_version=1)
    with pytest.raises(ParameterError, match=r"has format version 1; this rrvctl reads version 2"):
        resume(path)


def test_stale_temporaries_of_the_checkpoint_are_removed(checkpoint):
    """A temporary of a killed write beside the checkpoint goes at the next run; a user's file
    named like the old temporaries, or another target's temporary, stays."""
    path, _ = checkpoint
    stale = path.with_name(f".rrvctl-tmp-{path.name}-0123456789abcdef.partial")
    other = path.with_name(".rrvctl-tmp-other.json-0123456789abcdef.partial")
    mine = [path.with_name(".ga.json.1a2b3c4d.tmp"), path.with_name(".notes.20241231.txt")]
    for p in (stale, other, *mine):
        p.write_text("x")
    resume(path)
    assert not stale.exists() and other.exists() and all(p.exists() for p in mine)


# --------------------------------------------------------------------------------------------
# tune: checkpoints per channel made for the preset, settings and excitation


def test_tune_checkpoint_of_another_preset_refused(params, tmp_path):
    base = tmp_path / "run"
    tune(params, channels=["u1"], settings=TINY, seed=1, checkpoint=base, check=False)
    saved = json.loads((tmp_path / "run.u1.json").read_text())["context"]
    assert saved["preset"] == params.name and saved["channel"] == "u1"
    assert saved["formulation"] == "paper"
    assert saved["parameters_sha256"] == parameters_hash(params)
    other = load_preset("zhai2009_double_deck_coach")
    with pytest.raises(ParameterError, match=r"`preset` is .talebitooti2017_road_rail. there"):
        tune(other, channels=["u1"], settings=TINY, seed=1, checkpoint=base, resume=True)
    renamed = dataclasses.replace(params, name="renamed")
    with pytest.raises(ParameterError, match=r"`preset` is"):
        tune(renamed, channels=["u1"], settings=TINY, seed=1, checkpoint=base, resume=True)
    faster = dataclasses.replace(TINY, speed=10.0)
    with pytest.raises(ParameterError, match=r"`settings_sha256` is"):
        tune(params, channels=["u1"], settings=faster, seed=1, checkpoint=base, resume=True)
    with pytest.raises(ParameterError, match=r"`seed` differs|`context`|another run"):
        tune(params, channels=["u1"], settings=TINY, seed=2, checkpoint=base, resume=True)


def test_tune_resume_needs_the_checkpoint(params, tmp_path):
    with pytest.raises(ParameterError, match=r"run.u1.json' does not exist; cannot resume"):
        tune(params, settings=TINY, checkpoint=tmp_path / "run", resume=True, check=False)
    with pytest.raises(ParameterError, match=r"`resume=True` needs a `checkpoint`"):
        tune(params, settings=TINY, resume=True, check=False)


# --------------------------------------------------------------------------------------------
# gains files


def test_check_gains_provenance(params):
    mine = {"preset": params.name, "parameters_sha256": parameters_hash(params)}
    assert check_gains_provenance(mine, params) == ""
    assert check_gains_provenance({"u1": {"kp": 1, "ki": 1, "kd": 1}}, params) == ""
    other = load_preset("zhai2009_double_deck_coach")
    with pytest.raises(ParameterError, match=r"tuned for the parameters of preset 'talebitooti"):
        check_gains_provenance(mine, other)
    warning = check_gains_provenance(mine, other, force=True)
    assert "applied anyway (--force)" in warning and "\n" not in warning
    old = {"preset": params.name}  # written before the hash was recorded: the name decides
    assert check_gains_provenance(old, params) == ""
    with pytest.raises(ParameterError, match=r"tuned for preset 'talebitooti"):
        check_gains_provenance(old, other)
    # a file that names its track: both tracks in the message (here the physics differ
    # by the sleeper count alone, the track preset's name being the same)
    named = {**mine, "track_preset": params.track_name}
    fewer = replace_path(params, "track.n_sleepers", params.track.n_sleepers - 2)
    with pytest.raises(
        ParameterError,
        match=r"preset 'talebitooti2017_road_rail' on track 'zhai2004_ballasted_track' "
        r"\(sha256 \w{12}\.\.\.\), not these of 'talebitooti2017_road_rail' on track "
        r"'zhai2004_ballasted_track' \(sha256",
    ):
        check_gains_provenance(named, fewer)


def _simulate(capsys, gains, *extra):
    code = main(
        [
            "simulate",
            "--preset",
            "zhai2009_double_deck_coach",
            "--irregularity",
            "dip",
            "--speed",
            "7.5",
            "--duration",
            "0.2",
            "--model",
            "linear",
            "--control",
            "pid",
            "--gains",
            str(gains),
            "--json",
            *extra,
        ]
    )
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_gains_of_another_preset_refused_without_force(capsys, tmp_path, params):
    gains = tmp_path / "gains.json"
    gains.write_text(
        json.dumps(
            {
                "preset": params.name,
                "parameters_sha256": parameters_hash(params),
                "channels": {"u1": {"kp": 1e5, "ki": 1e4, "kd": 1e4}},
            }
        )
    )
    code, out, err = _simulate(capsys, gains)
    assert code == 2 and out == "" and "Traceback" not in err
    # one error line (a note before it may say the preset's track was lengthened)
    errors = [line for line in err.splitlines() if ": error: " in line]
    assert len(errors) == 1 and err.splitlines()[-1] == errors[0]
    assert "pass --force to apply them anyway" in errors[0]
    code, out, err = _simulate(capsys, gains, "--force")
    assert code == 0 and json.loads(out)["linear"]["peak"]["actuator.front"] > 0
    warnings = [line for line in err.splitlines() if ": warning: " in line]
    assert len(warnings) == 1 and warnings[0].startswith("rrvctl simulate: warning: `--gains` file")


# --------------------------------------------------------------------------------------------
# the engineering formulation: the same checkpoints, made for its own settings


def _engineering_tiny():
    from rrvctl.tuning.engineering import INFEASIBLE, EngineeringSettings

    ga = GASettings(
        population_size=4, generations=2, mutation="adaptive_feasible", penalty=INFEASIBLE
    )
    return EngineeringSettings(
        speeds=(10.0,), ga=ga, strategy="sequential", refine_evaluations=0,
        confirm_nonlinear=False,
    )  # fmt: skip


class _Interrupter:
    """Records ``record(problem, x)`` of every call of ``problem_class`` and raises
    KeyboardInterrupt (as SIGINT does) at the call numbered ``stop_at`` (0: never)."""

    def __init__(self, monkeypatch, problem_class, record):
        self.calls, self.stop_at = [], 0
        cost = problem_class.__call__

        def counted(problem, x):
            self.calls.append(record(problem, x))
            if len(self.calls) == self.stop_at:
                raise KeyboardInterrupt
            return cost(problem, x)

        monkeypatch.setattr(problem_class, "__call__", counted)

    def restart(self, stop_at):
        """Forget the calls so far; interrupt at call ``stop_at`` from now (0: never)."""
        self.calls.clear()
        self.stop_at = stop_at


def test_engineering_joint_resume_is_the_uninterrupted_run(params, tmp_path, monkeypatch):
    """The default strategy, both channels in one seven-gene GA then the refinement: interrupted
    inside the GA's second generation and resumed from ``<base>.joint.json``, the same design
    bit for bit; the checkpoint says what it is made for."""
    from rrvctl.tuning.engineering import JointProblem

    tiny = dataclasses.replace(_engineering_tiny(), strategy="joint", refine_evaluations=20)
    kw = {"formulation": "engineering", "engineering": tiny, "seed": 4}
    counter = _Interrupter(monkeypatch, JointProblem, lambda problem, x: len(x))
    calls = counter.calls
    whole = tune(params, **kw)
    # seven genes: both channels' gains and the filter corner
    assert set(calls) == {7} and len(calls) == (4 + 2 * 3) + whole.refinement.total_evaluations
    counter.restart(4 + 3 + 1)  # the population, one generation, one child of the next
    with pytest.raises(KeyboardInterrupt):
        tune(params, checkpoint=tmp_path / "run", **kw)
    saved = json.loads((tmp_path / "run.joint.json").read_text())
    assert saved["generation"] == 1 and saved["context"]["channel"] == "joint"
    counter.restart(0)
    resumed = tune(params, checkpoint=tmp_path / "run", resume=True, **kw)
    # the checkpoint's best evaluated once more (its cost checked), the last generation, refined
    assert len(calls) == 1 + 3 + whole.refinement.total_evaluations
    for ch in ("u1", "u2"):
        a, b = resumed.channels[ch], whole.channels[ch]
        assert a.gains == b.gains and a.cost == b.cost
        np.testing.assert_array_equal(a.ga.history, b.ga.history)
    assert resumed.as_dict()["comfort"] == whole.as_dict()["comfort"]


def test_engineering_resume_is_the_uninterrupted_run(params, tmp_path, monkeypatch):
    """Both channels to the end; then the same run interrupted (KeyboardInterrupt, as SIGINT
    raises) inside the second generation of ``u2`` and resumed from its checkpoints: the
    same gains, costs and histories, bit for bit, with only the missing evaluations made."""
    from rrvctl.tuning.engineering import EngineeringProblem

    tiny = _engineering_tiny()
    tiny = dataclasses.replace(tiny, ga=dataclasses.replace(tiny.ga, generations=3))
    kw = {"formulation": "engineering", "engineering": tiny, "seed": 4}
    counter = _Interrupter(monkeypatch, EngineeringProblem, lambda problem, x: problem.channel)
    calls = counter.calls
    whole = tune(params, **kw)
    n_whole = len(calls)
    assert n_whole == 2 * (4 + 3 * 3)  # per channel, the population then 3 x (4 - 1 elite)
    counter.restart(13 + 4 + 2)  # u1 done, u2's population and one child of its next generation
    with pytest.raises(KeyboardInterrupt):
        tune(params, checkpoint=tmp_path / "run", **kw)
    assert json.loads((tmp_path / "run.u2.json").read_text())["generation"] == 0
    saved = json.loads((tmp_path / "run.u2.json").read_text())["context"]
    assert saved["formulation"] == "engineering" and saved["channel"] == "u2"
    u1 = whole.channels["u1"].gains
    assert saved["held_gains"] == [u1.kp, u1.ki, u1.kd]
    assert saved["parameters_sha256"] == parameters_hash(params)
    counter.restart(0)
    resumed = tune(params, checkpoint=tmp_path / "run", resume=True, **kw)
    # u1 finished: nothing redone but its best candidate evaluated again, as u2's; u2 from
    # its generation 0
    assert calls == ["u1", "u2", *["u2"] * (3 * 3)]
    for ch in ("u1", "u2"):
        a, b = resumed.channels[ch], whole.channels[ch]
        assert a.gains == b.gains and a.cost == b.cost
        np.testing.assert_array_equal(a.ga.history, b.ga.history)
        np.testing.assert_array_equal(a.ga.mean_history, b.ga.mean_history)
        assert a.ga.n_evaluations == b.ga.n_evaluations
    assert resumed.as_dict()["comfort"] == whole.as_dict()["comfort"]


def test_engineering_resume_on_the_command_line_without_a_track_seed(tmp_path, capsys):
    """``--irregularity fra:class=4`` draws a fresh phase seed each run; the design uses the
    spectrum only, so the checkpoint of one run resumes in the next (the command printed on
    an interrupt works), and a run on another track class is still refused."""
    base = str(tmp_path / "run")
    argv = ["tune", "--channel", "u1", "--population", "4", "--generations", "2"]
    argv += ["--speeds", "10", "--checkpoint", base, "--json"]
    assert main(argv) == 0
    whole = json.loads(capsys.readouterr().out)
    assert main([*argv, "--resume"]) == 0
    out, err = capsys.readouterr()
    assert json.loads(out)["channels"]["u1"]["kp"] == whole["channels"]["u1"]["kp"]
    assert ": error: " not in err
    assert main([*argv, "--resume", "--irregularity", "fra:class=5"]) == 2
    _, err = capsys.readouterr()
    assert "track_class` is 4 there and 5 here" in err


def test_engineering_checkpoint_of_another_run_refused(params, tmp_path, capsys):
    tiny = _engineering_tiny()
    base = tmp_path / "run"
    kw = {"formulation": "engineering", "channels": ["u1"], "checkpoint": base, "resume": True}
    tune(params, channels=["u1"], formulation="engineering", engineering=tiny, seed=1,
         checkpoint=base)  # fmt: skip
    with pytest.raises(ParameterError, match=r"`settings.speeds` is \[10.0\] there and \[5.0"):
        tune(params, engineering=dataclasses.replace(tiny, speeds=(5.0,)), seed=1, **kw)
    with pytest.raises(ParameterError, match=r"`settings.damper_scale` is 1.0 there and 0.8"):
        tune(params, engineering=dataclasses.replace(tiny, damper_scale=0.8), seed=1, **kw)
    with pytest.raises(ParameterError, match=r"`seed` differs from the checkpoint's"):
        tune(params, engineering=tiny, seed=2, **kw)
    other = load_preset("zhai2009_double_deck_coach")
    with pytest.raises(ParameterError, match=r"`preset` is .talebitooti2017_road_rail. there"):
        tune(other, engineering=tiny, seed=1, **kw)
    with pytest.raises(ParameterError, match=r"`resume=True` needs a `checkpoint`"):
        tune(params, formulation="engineering", engineering=tiny, resume=True)
    # the other formulation's checkpoint, on the command line: one line, exit 2
    paper = ["--population", "4", "--generations", "1", "--channel", "u1", "--speeds", "10"]
    assert main(["tune", "--formulation", "paper", *paper, "--checkpoint", str(base) + "p"]) == 0
    capsys.readouterr()
    code = main(["tune", *paper, "--checkpoint", str(base) + "p", "--resume"])
    _, err = capsys.readouterr()
    errors = [line for line in err.splitlines() if ": error: " in line]  # after progress notes
    assert code == 2 and len(errors) == 1 and err.splitlines()[-1] == errors[0]
    assert "Traceback" not in err
    assert "`formulation` is 'paper' there and 'engineering' here" in errors[0]
    code = main(["tune", *paper, "--checkpoint", str(base), "--resume", "--speeds", "12"])
    _, err = capsys.readouterr()
    assert code == 2 and "`settings.speeds` is [10.0] there and [12.0] here" in err


def test_json_ready_rebuilds_containers_and_hands_the_rest_to_leaf():
    value = {"a": (1, np.array([2.0, np.nan])), 3: np.float64(4.0), "s": "x", "n": None}
    assert json_ready(value, repr) == {
        "a": ["1", ["2.0", "nan"]],
        "3": "4.0",
        "s": "'x'",
        "n": "None",
    }
