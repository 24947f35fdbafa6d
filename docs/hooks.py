"""MkDocs hooks: keep the generated parts of the docs in step with the code.

- A page containing the marker ``<!-- rrvctl-cli-help -->`` gets, in its place, the top-level
  help of :func:`rrvctl.cli.build_parser` and one section per sub-command with that sub-command's
  ``--help`` text. The CLI reference is generated from the parser itself and cannot drift from
  the code; new sub-commands appear without editing the docs.
- ``tutorial.md``: every Python block must appear verbatim in ``docs/tutorial_session.py``, the
  script whose run produced the outputs the tutorial shows; the build fails otherwise.
- API pages: the docstrings follow numpydoc and use Sphinx roles (``:func:`simulate```), which
  Markdown renders literally. Each role becomes a cross-reference to the object's entry in the
  API reference (through mkdocs-autorefs, optional: a name outside rrvctl, say
  ``:mod:`random```, stays plain code); the reST ``::`` before a literal block becomes ``:``.
"""

from __future__ import annotations

import argparse
import os
import re
from functools import cache
from pathlib import Path

from mkdocs.exceptions import PluginError

MARKER = "<!-- rrvctl-cli-help -->"
SESSION = Path(__file__).resolve().parent / "tutorial_session.py"
ROOT = Path(__file__).resolve().parent.parent
ROLE = re.compile(r":(?:func|class|meth|attr|mod|data|exc|obj|py:\w+):<code>(~?)\.?([\w.]+)</code>")


def _subcommands(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _help(parser: argparse.ArgumentParser) -> str:
    return parser.format_help().rstrip()


def render_cli() -> str:
    """Markdown of the top-level help and each sub-command's help."""
    os.environ["COLUMNS"] = "100"  # argparse wraps to the terminal; fix it for a stable page
    from rrvctl.cli import build_parser

    parser = build_parser()
    parser.prog = "rrvctl"
    parts = ["```text", _help(parser), "```", ""]
    for name, sub in _subcommands(parser).items():
        parts += [f"### `rrvctl {name}`", "", "```text", _help(sub), "```", ""]
    return "\n".join(parts)


def check_tutorial(markdown: str) -> None:
    """Raise if a Python block of the tutorial is not part of ``tutorial_session.py``."""
    session = SESSION.read_text(encoding="utf-8")
    for block in re.findall(r"^```python\n(.*?)^```", markdown, flags=re.M | re.S):
        if block.strip() not in session:
            first = block.strip().splitlines()[0]
            raise PluginError(
                f"tutorial.md: the Python block starting {first!r} is not in {SESSION.name}; "
                "edit the session script, re-run it and copy block and output"
            )


@cache
def _api_paths() -> tuple[frozenset[str], dict[str, tuple[str, ...]], dict[str, str]]:
    """Canonical paths of every rrvctl object, the paths by dotted suffix, the re-exports."""
    import griffe

    package = griffe.load("rrvctl", search_paths=[str(ROOT)], resolve_aliases=False)
    paths: set[str] = set()
    aliases: dict[str, str] = {}

    def walk(obj) -> None:
        if obj.is_alias:  # re-exports are documented where they are defined
            aliases[obj.path] = obj.target_path
            return
        paths.add(obj.path)
        for member in obj.members.values():
            walk(member)

    walk(package)
    by_suffix: dict[str, set[str]] = {}
    for path in paths:
        parts = path.split(".")
        for i in range(1, len(parts)):
            by_suffix.setdefault(".".join(parts[i:]), set()).add(path)
    return frozenset(paths), {k: tuple(sorted(v)) for k, v in by_suffix.items()}, aliases


def _resolve(name: str) -> str | None:
    paths, by_suffix, aliases = _api_paths()
    name = aliases.get(name, name)
    if name in paths:
        return name
    candidates = by_suffix.get(name, ())
    if len(candidates) > 1:  # e.g. a module and its package's re-export: the shortest
        candidates = sorted(candidates, key=len)[:1]
    return candidates[0] if candidates else None


def link_roles(html: str) -> str:
    """Sphinx roles in rendered docstrings -> optional autorefs cross-references."""

    def replace(match: re.Match) -> str:
        short, name = match.group(1), match.group(2)
        title = f"<code>{name.rsplit('.', 1)[-1] if short else name}</code>"
        target = _resolve(name)
        if target is None:
            return title
        return f'<autoref identifier="{target}" optional>{title}</autoref>'

    html = ROLE.sub(replace, html)
    # reST's "reads::" before a literal block: Markdown shows the block as code already
    return re.sub(r"::(</p>\s*<div class=\"(?:language-\w+ )?highlight)", r":\1", html)


def on_page_content(html: str, page, config, files) -> str:
    """Turn the docstrings' Sphinx roles into links on the API pages."""
    if page.file.src_uri.startswith("api/"):
        html = link_roles(html)
    return html


def on_page_markdown(markdown: str, page, config, files) -> str:
    """Replace the CLI marker with the generated reference; check the tutorial's code."""
    if MARKER in markdown:
        markdown = markdown.replace(MARKER, render_cli())
    if page.file.src_uri == "tutorial.md":
        check_tutorial(markdown)
    return markdown
