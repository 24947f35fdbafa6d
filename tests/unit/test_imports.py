"""The package's import graph: no cycle, and the layers import only the layers below them.

The graph is read from the source with :mod:`ast` (nothing is imported): every ``import`` and
``from ... import`` of every module, the lazy ones inside functions included, relative imports
resolved against the module's package. ``from package import name`` is an edge to the
sub-module ``package.name`` when there is one, else to ``package``. Imports under
``if TYPE_CHECKING:`` never run and are left out.
"""

from __future__ import annotations

import ast
import textwrap
from pathlib import Path

import pytest

import rrvctl

ROOT = Path(rrvctl.__file__).parent


def module_names(root: Path) -> dict[str, Path]:
    """Dotted name -> file of every module of the package at ``root``."""
    modules = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        if parts[-1] == "__init__":
            parts = parts[:-1]
        modules[".".join(parts)] = path
    return modules


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST):
    """Import nodes of ``tree`` at any depth, without the ``if TYPE_CHECKING:`` blocks."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the modules of the same package it imports (see the module docstring)."""
    modules = module_names(root)
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in _imports(ast.parse(path.read_text(encoding="utf-8"), str(path))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    source = ".".join(base + ([node.module] if node.module else []))
                else:
                    source = node.module or ""
                targets = [
                    f"{source}.{alias.name}" if f"{source}.{alias.name}" in modules else source
                    for alias in node.names
                ]
            graph[name].update(t for t in targets if t in modules and t != name)
    return graph


def import_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle ``[a, b, ..., a]`` per strongly connected group of modules (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in sorted(graph[node]):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            group = []
            while True:
                member = stack.pop()
                on_stack.discard(member)
                group.append(member)
                if member == node:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return [_cycle_through(graph, set(group)) for group in groups]


def _cycle_through(graph: dict[str, set[str]], group: set[str]) -> list[str]:
    """A shortest path from the group's first module back to it, inside the group."""
    start = min(group)
    previous: dict[str, str] = {}
    frontier = [start]
    while frontier:
        following = []
        for node in frontier:
            for nxt in sorted(graph[node] & group):
                if nxt == start:
                    path = [node]
                    while path[-1] != start:
                        path.append(previous[path[-1]])
                    return [start, *reversed(path[:-1]), start]
                if nxt not in previous:
                    previous[nxt] = node
                    following.append(nxt)
        frontier = following
    raise AssertionError(f"no cycle through {sorted(group)}")  # pragma: no cover


@pytest.fixture(scope="module")
def graph():
    return import_graph(ROOT)


def test_the_package_has_no_import_cycle(graph):
    cycles = import_cycles(graph)
    assert not cycles, "import cycles: " + "; ".join(" -> ".join(c) for c in cycles)


def test_the_walker_reports_a_planted_cycle(tmp_path):
    """A tiny package with a lazy relative import closing a cycle of three modules, a cycle of
    two and a ``TYPE_CHECKING`` import that must not count."""
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    files = {
        "__init__.py": "from .a import f\n",
        "a.py": "from .sub import b\n\ndef f():\n    return b\n",
        "sub/__init__.py": "",
        "sub/b.py": "import pkg.sub.c\n",
        "sub/c.py": textwrap.dedent(
            """
            from typing import TYPE_CHECKING
            if TYPE_CHECKING:
                from .. import d
            def g():
                from ..a import f
                return f
            """
        ),
        "d.py": "from .sub.c import g\n",
        "e.py": "from . import f\n",
        "f.py": "def h():\n    import pkg.e\n",
    }
    for name, text in files.items():
        (pkg / name).write_text(text, encoding="utf-8")
    graph = import_graph(pkg)
    assert graph["pkg.sub.c"] == {"pkg.a"}  # the lazy import counts, TYPE_CHECKING does not
    assert sorted(import_cycles(graph)) == [
        ["pkg.a", "pkg.sub.b", "pkg.sub.c", "pkg.a"],
        ["pkg.e", "pkg.f", "pkg.e"],
    ]
    (pkg / "sub" / "c.py").write_text("def g():\n    return 1\n", encoding="utf-8")
    (pkg / "f.py").write_text("", encoding="utf-8")
    assert import_cycles(import_graph(pkg)) == []


# The documented layering, where a rule is a one-line check: a layer imports no layer above it.
# (A result's ``.plot()`` delegates to ``plots`` lazily: the one arrow up the layers, by design.)
LOWER_LAYERS = {
    "rrvctl.parameters": ("model", "linear", "simulate", "controllers", "tuning", "reproduce"),
    "rrvctl.model": ("linear", "simulate", "controllers", "tuning", "plots", "cli", "reproduce"),
    "rrvctl.simulate": ("controllers", "tuning", "cli", "reproduce"),
    "rrvctl.tuning": ("plots", "cli", "reproduce"),
}


@pytest.mark.parametrize("layer", sorted(LOWER_LAYERS))
def test_a_layer_imports_no_layer_above_it(graph, layer):
    above = tuple(f"rrvctl.{name}" for name in LOWER_LAYERS[layer])
    wrong = sorted(
        f"{module} -> {target}"
        for module, targets in graph.items()
        if module == layer or module.startswith(layer + ".")
        for target in targets
        if any(target == a or target.startswith(a + ".") for a in above)
    )
    assert not wrong, f"{layer} imports a layer above it: {', '.join(wrong)}"


def test_only_plots_imports_matplotlib():
    wrong = []
    for name, path in module_names(ROOT).items():
        for node in _imports(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module]
            if any((n or "").split(".")[0] == "matplotlib" for n in names):
                wrong.append(name)
    assert sorted(set(wrong)) == ["rrvctl.plots"]
