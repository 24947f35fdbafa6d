"""The layout of ``rrvctl.reproduce``: one module per study, compute apart from render, every
module importable on its own, no import cycle, a cache key per study module."""

import ast
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import rrvctl.reproduce
from rrvctl.reproduce import Study, StudyResult
from rrvctl.reproduce.runner import registered_studies, study_source_hash, to_json
from tests._hang import hang_guard

PACKAGE = Path(rrvctl.reproduce.__file__).parent
ROOT = PACKAGE.parent.parent


def _modules() -> dict[str, Path]:
    """Every module of rrvctl.reproduce by dotted name."""
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(ROOT).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        found[name] = path
    return found


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """Modules of rrvctl.reproduce that ``name`` imports anywhere in its source (module level,
    functions, TYPE_CHECKING blocks alike)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    edges = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package
            for _ in range(node.level - 1):
                base = base.rpartition(".")[0]
            if node.level:
                base = f"{base}.{node.module}" if node.module else base
            else:
                base = node.module or ""
            # "from pkg import sub" imports the submodule when there is one
            targets = [
                f"{base}.{alias.name}" if f"{base}.{alias.name}" in MODULES else base
                for alias in node.names
            ]
        else:
            continue
        edges.update(t for t in targets if t in MODULES and t != name)
    return edges


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, str] = {}

    def visit(node: str, chain: list[str]) -> list[str] | None:
        if state.get(node) == "done":
            return None
        if state.get(node) == "visiting":
            return [*chain[chain.index(node) :], node]
        state[node] = "visiting"
        for nxt in sorted(graph[node]):
            found = visit(nxt, [*chain, node])
            if found:
                return found
        state[node] = "done"
        return None

    for node in sorted(graph):
        found = visit(node, [])
        if found:
            return found
    return None


def test_no_import_cycle_inside_reproduce():
    graph = {name: _imports(name, path) for name, path in MODULES.items()}
    assert "rrvctl.reproduce.report" in graph["rrvctl.reproduce.runner"]
    assert _cycle(graph) is None, " -> ".join(_cycle(graph))


def test_the_cycle_check_finds_a_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}
    assert _cycle(graph) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


_FORKED_IMPORTS = """
import importlib, os, sys, traceback
# the third-party packages once (rrvctl not yet): each child then imports one rrvctl module
import numpy, scipy.linalg, scipy.signal, scipy.sparse, control, deap, numba, tqdm
assert not any(m.startswith("rrvctl") for m in sys.modules)
failed = []
for name in sys.argv[1:]:
    pid = os.fork()
    if pid == 0:
        try:
            importlib.import_module(name)
        except BaseException:
            traceback.print_exc()
            os._exit(1)
        os._exit(0)
    _, status = os.waitpid(pid, 0)
    if status:
        failed.append(name)
print(" ".join(failed))
"""


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
def test_every_reproduce_module_imports_alone():
    """Each module alone in a fresh process (forked after the third-party imports, so that
    this costs seconds); the package, the report and the runner without matplotlib."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run(
        [sys.executable, "-c", _FORKED_IMPORTS, *MODULES],
        capture_output=True,
        text=True,
        env=env,
        timeout=hang_guard(300),
    )
    assert out.returncode == 0 and out.stdout.strip() == "", out.stdout + out.stderr[-2000:]
    light = ["rrvctl.reproduce", "rrvctl.reproduce.report", "rrvctl.reproduce.runner"]
    code = "import sys; [__import__(n) for n in sys.argv[1:]]; print('matplotlib' in sys.modules)"
    out = subprocess.run(
        [sys.executable, "-c", code, *light], capture_output=True, text=True, env=env, check=True
    )
    assert out.stdout.strip() == "False"


def test_one_module_per_study_with_compute_and_render():
    studies = registered_studies()
    assert len(studies) == len({s.key for s in studies}) >= 11
    for study in studies:
        module = sys.modules[study.compute.__module__]
        assert module.__name__ == f"rrvctl.reproduce.studies.{study.key}"
        assert study.render.__module__ == module.__name__
        assert module.STUDY is study and module.KEY == study.key
        assert module.__doc__ and study.compute.__doc__ and study.render.__doc__
        source = Path(module.__file__).read_text(encoding="utf-8")
        # the numerics never draw: matplotlib and rrvctl.plots only inside render
        compute_src = ast.get_source_segment(
            source,
            next(
                n
                for n in ast.parse(source).body
                if isinstance(n, ast.FunctionDef) and n.name == "compute"
            ),
        )
        assert "plots" not in compute_src and "matplotlib" not in compute_src, study.key
        assert "import matplotlib" not in source.split("def render")[0], study.key


def test_the_cache_key_covers_the_study_module_and_its_helpers():
    studies = {s.key: s for s in registered_studies()}
    own = studies["fig12_active_passive"]
    module = sys.modules[own.compute.__module__]
    helpers = [PACKAGE / "studies" / "_common.py", PACKAGE / "studies" / "_control.py"]
    digests = [
        hashlib.sha256(Path(p).read_bytes()).hexdigest() for p in [module.__file__, *helpers]
    ]
    assert study_source_hash(own) == hashlib.sha256("".join(digests).encode()).hexdigest()
    hashes = {study_source_hash(s) for s in studies.values()}
    assert len(hashes) == len(studies)  # one module each


def test_study_run_is_render_of_compute(context_stub=None):
    calls = []

    def compute(context):
        calls.append(("compute", context))
        return {"x": 1.5}

    def render(result, context):
        calls.append(("render", result["x"]))
        return StudyResult("k", "t", "s")

    assert Study("k", compute, render).run("ctx").key == "k"
    assert calls == [("compute", "ctx"), ("render", 1.5)]


@pytest.mark.parametrize("word", ["compute(context)", "render(result, context)", "STUDIES"])
def test_the_study_docstring_says_how_to_add_one(word):
    assert "How to add a study" in Study.__doc__ and word in Study.__doc__


def test_to_json_is_strict_json_with_null_for_non_finite_numbers():
    payload = {"x": np.array([1.0, np.nan]), "t": (np.inf, np.int64(2)), 1: "a"}
    assert json.loads(to_json(payload)) == {"x": [1.0, None], "t": [None, 2], "1": "a"}
