"""The report of ``rrvctl reproduce``: Markdown and a self-contained HTML page.

Both are rendered from the :class:`Report` of a run: a header with the settings and versions,
then per study its title, summary, the paper / linear / nonlinear table, further tables and
figures (linked as ``figures/<name>``). The HTML page needs nothing but its ``figures/``
folder. Its text (the studies' summaries and notes, Markdown) is rendered by markdown-it-py
with raw HTML off and unsafe links refused; everything else is escaped.
"""

from __future__ import annotations

import functools
import html
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .._version import __version__
from ._study import Comparison, StudyResult, Table

__all__ = [
    "COMPARISON_HEADER",
    "FIGURES_DIR",
    "Report",
    "StudyRecord",
    "format_value",
    "render_html",
    "render_markdown",
]

FIGURES_DIR = "figures"
"""Folder of the figures inside the report folder."""

# --------------------------------------------------------------------------------------------
# the report of a run


@dataclass(frozen=True)
class StudyRecord:
    """One study of a run: its result and how it was obtained.

    Parameters
    ----------
    result : StudyResult
    cached : bool
        Served from the cache (not recomputed in this run).
    seconds : float
        Wall time spent on it in this run [s].
    compute_seconds : float
        Wall time it took when it was computed [s] (equals ``seconds`` unless cached).
    input_hash : str
        SHA-256 of its inputs (the cache key).
    note : str
        Why it was recomputed although it had a cache entry (a modified entry or figure), or
        ``""``.
    """

    result: StudyResult
    cached: bool
    seconds: float
    compute_seconds: float
    input_hash: str
    note: str = ""

    def as_dict(self) -> dict[str, Any]:
        """The result's dict and how it was obtained (the ``note`` is for the report's text)."""
        kept = ("cached", "seconds", "compute_seconds", "input_hash")
        return {**self.result.as_dict(), **{key: getattr(self, key) for key in kept}}


@dataclass(frozen=True)
class Report:
    """What :func:`reproduce` returns: the run's settings and every study's record.

    Parameters
    ----------
    out_dir : Path
        Folder of ``report.md``, ``report.html``, ``results.json`` and ``figures/``.
    preset : str
        The preset name or file given.
    params_name : str
        Name of the parameter set it loaded.
    track_preset : str or None
        Name of the track preset of that set (None for a set built in code).
    seed : int
    quick : bool
    workers : int
    versions : dict of str to str
        Python and package versions.
    run_time_s : float
        Wall time of the run [s].
    date : str
        UTC time the run finished, ISO 8601.
    platform : str
    studies : dict of str to StudyRecord
        By key, in report order.
    scheduler : str or None
        The Dask scheduler the studies ran on (None: ``workers`` local processes).
    """

    out_dir: Path
    preset: str
    params_name: str
    seed: int
    quick: bool
    workers: int
    versions: dict[str, str]
    run_time_s: float
    date: str
    platform: str
    studies: dict[str, StudyRecord] = field(default_factory=dict)
    scheduler: str | None = None
    track_preset: str | None = None

    @property
    def report_md(self) -> Path:
        return self.out_dir / "report.md"

    @property
    def report_html(self) -> Path:
        return self.out_dir / "report.html"

    @property
    def results_json(self) -> Path:
        return self.out_dir / "results.json"

    @property
    def figures_dir(self) -> Path:
        return self.out_dir / FIGURES_DIR

    def as_dict(self) -> dict[str, Any]:
        """The content of ``results.json``."""
        return {
            "rrvctl": __version__,
            "preset": self.preset,
            "params_name": self.params_name,
            "track_preset": self.track_preset,
            "seed": self.seed,
            "quick": self.quick,
            "workers": self.workers,
            "scheduler": self.scheduler,
            "versions": dict(self.versions),
            "run_time_s": self.run_time_s,
            "date": self.date,
            "platform": self.platform,
            "studies": {key: record.as_dict() for key, record in self.studies.items()},
        }


TITLE = "rrvctl reproduce: Talebitooti & Bayat (2017), active suspension of a road-rail vehicle"
COMPARISON_HEADER = ("Quantity", "Unit", "Paper", "Linear", "Nonlinear", "Note")
MISSING = "—"


def format_value(value: Any) -> str:
    """A number as a table cell: 4 significant digits, exponent form only when very large or
    small, whole numbers without a decimal point, :data:`MISSING` for None."""
    if value is None:
        return MISSING
    if isinstance(value, bool):
        return "yes" if value else "no"
    if not isinstance(value, int | float):
        return str(value)
    value = float(value)
    if not math.isfinite(value):
        return str(value)
    if value == 0.0:
        return "0"
    magnitude = abs(value)
    if value.is_integer() and magnitude < 1e6:
        return str(int(value))
    if magnitude >= 1e6 or magnitude < 1e-3:
        return f"{value:.3e}"
    return f"{value:.4g}"


def _unit(unit: str) -> str:
    return unit or "-"


def _comparison_cells(c: Comparison) -> tuple[str, ...]:
    return (
        c.quantity,
        _unit(c.unit),
        format_value(c.paper),
        format_value(c.linear),
        format_value(c.nonlinear),
        c.note,
    )


def _versions_text(versions: dict[str, str]) -> str:
    return ", ".join(f"{name} {version}" for name, version in versions.items())


def _header_rows(report: Report) -> list[tuple[str, str]]:
    computed = sum(not r.cached for r in report.studies.values())
    cached = len(report.studies) - computed
    return [
        (
            "preset",
            report.preset
            if report.preset == report.params_name
            else f"{report.preset} ({report.params_name})",
        ),
        ("track", report.track_preset or "built in code"),
        ("seed", str(report.seed)),
        ("mode", "quick (fewer generations, coarser sweeps)" if report.quick else "full"),
        (
            "run time",
            f"{report.run_time_s:.1f} s ({computed} studies computed, {cached} from the cache; "
            + (
                f"on the Dask cluster at {report.scheduler})"
                if report.scheduler
                else f"{report.workers} workers)"
            ),
        ),
        ("date", report.date),
        ("platform", report.platform),
        ("versions", _versions_text(report.versions)),
    ]


def _provenance(record: StudyRecord) -> str:
    if record.cached:
        return f"From the cache (computed in {record.compute_seconds:.1f} s)."
    note = f"{record.note} " if record.note else ""
    return f"{note}Computed in {record.seconds:.1f} s."


# --------------------------------------------------------------------------------------------
# Markdown


def _md_cell(text: str) -> str:
    return " ".join(str(text).split()).replace("|", "\\|")


_MD_PUNCTUATION = re.compile(r"([\\`*_{}\[\]()<>#+\-.!~$&])")


def md_literal(text: str) -> str:
    """``text`` (a user string: a preset's name or file) shown as typed in Markdown: every
    ASCII punctuation character that CommonMark could read as markup backslash-escaped
    (``|`` is escaped by the table cell)."""
    return _MD_PUNCTUATION.sub(r"\\\1", " ".join(str(text).split()))


def _md_table(header: tuple[str, ...], rows: list[tuple[str, ...]]) -> list[str]:
    lines = ["| " + " | ".join(_md_cell(h) for h in header) + " |"]
    lines.append("|" + "|".join("---" for _ in header) + "|")
    lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
    return lines


def _md_study(record: StudyRecord) -> list[str]:
    r: StudyResult = record.result
    lines = [f'<a id="{r.key}"></a>', "", f"## {r.title}", "", r.summary.strip(), ""]
    if r.comparisons:
        if r.comparison_note:
            lines += [f"*{r.comparison_note.strip()}*", ""]
        lines += _md_table(COMPARISON_HEADER, [_comparison_cells(c) for c in r.comparisons])
        lines.append("")
    for table in r.tables:
        lines += [f"**{table.title}**", ""]
        lines += _md_table(table.header, list(table.rows))
        lines.append("")
    for name in r.figures:
        lines += [f"![{r.title}: {name}](figures/{name})", ""]
    lines += [f"*{_provenance(record)}*", ""]
    return lines


def render_markdown(report: Report) -> str:
    """``report.md``: header, contents, then every study."""
    lines = [f"# {TITLE}", ""]
    rows = _header_rows(report)
    rows[0] = (rows[0][0], md_literal(rows[0][1]))  # the preset: the user's name or file
    lines += _md_table(("", ""), rows)
    lines += [
        "",
        "Every table gives the paper's value (where its text states one), this project's linear "
        "model (the contact linearised at the static equilibrium) and its nonlinear simulator "
        "(Hertz contact with loss of contact) side by side; the notes explain large "
        f"differences. {MISSING}: no value (the paper gives none, or it does not apply).",
        "",
        "## Contents",
        "",
    ]
    lines += [f"- [{rec.result.title}](#{key})" for key, rec in report.studies.items()]
    lines.append("")
    for record in report.studies.values():
        lines += _md_study(record)
    lines.append(f"*Generated by rrvctl {__version__}.*")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# HTML

_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; max-width: 72rem;
       margin: 2rem auto; padding: 0 1rem; line-height: 1.45; color: #1d1d1f; }
h1 { font-size: 1.6rem; } h2 { margin-top: 2.5rem; border-bottom: 1px solid #ddd; }
table { border-collapse: collapse; margin: 0.8rem 0 1.2rem; font-size: 0.9rem; }
th, td { border: 1px solid #d0d0d0; padding: 0.3rem 0.55rem; vertical-align: top; }
th { background: #f3f3f3; text-align: left; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.note { max-width: 32rem; color: #444; }
table.header th { width: 8rem; }
figure { margin: 1rem 0; } figure img { max-width: 100%; border: 1px solid #eee; }
figcaption { font-size: 0.85rem; color: #555; }
code { background: #f3f3f3; padding: 0 0.2rem; border-radius: 3px; }
p.provenance { font-size: 0.85rem; color: #666; font-style: italic; }
p.table-note { font-size: 0.9rem; color: #444; margin-bottom: 0.2rem; }
"""


@functools.cache
def _markdown() -> Any:
    """The Markdown renderer of the report page: markdown-it-py's CommonMark, raw HTML off
    (``<b>`` in a text shows as text), its default link validation on (``javascript:``,
    ``vbscript:``, ``file:`` and non-image ``data:`` links are left as plain text)."""
    from markdown_it import MarkdownIt

    return MarkdownIt("commonmark", {"html": False})


def markdown_to_html(text: str) -> str:
    """Blocks of Markdown (a study's summary) as HTML."""
    return _markdown().render(text.strip())


def _inline(text: str) -> str:
    """One line of Markdown (a note) as inline HTML."""
    return _markdown().renderInline(text)


def _html_table(
    header: tuple[str, ...],
    rows: list[tuple[str, ...]],
    *,
    numeric: tuple[int, ...] = (),
    note: int | None = None,
    css: str = "",
) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = []
        for i, cell in enumerate(row):
            cls = ' class="num"' if i in numeric else ' class="note"' if i == note else ""
            cells.append(f"<td{cls}>{html.escape(str(cell))}</td>")
        body.append("<tr>" + "".join(cells) + "</tr>")
    klass = f' class="{css}"' if css else ""
    return f"<table{klass}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _html_free_table(table: Table) -> str:
    return f"<h3>{html.escape(table.title)}</h3>\n" + _html_table(table.header, list(table.rows))


def _html_study(record: StudyRecord) -> str:
    r = record.result
    parts = [
        f'<section id="{html.escape(r.key)}">',
        f"<h2>{html.escape(r.title)}</h2>",
        markdown_to_html(r.summary),
    ]
    if r.comparisons and r.comparison_note:
        parts.append(f'<p class="table-note">{_inline(r.comparison_note.strip())}</p>')
    if r.comparisons:
        parts.append(
            _html_table(
                COMPARISON_HEADER,
                [_comparison_cells(c) for c in r.comparisons],
                numeric=(2, 3, 4),
                note=5,
            )
        )
    parts += [_html_free_table(t) for t in r.tables]
    for name in r.figures:
        src = html.escape(f"figures/{name}")
        parts.append(
            f'<figure><a href="{src}"><img src="{src}" alt="{html.escape(r.title)}"></a>'
            f"<figcaption>{html.escape(name)}</figcaption></figure>"
        )
    parts.append(f'<p class="provenance">{html.escape(_provenance(record))}</p>')
    parts.append("</section>")
    return "\n".join(parts)


def render_html(report: Report) -> str:
    """``report.html``: the same content as :func:`render_markdown`, one page, inline CSS."""
    header = "".join(
        f"<tr><th>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>"
        for k, v in _header_rows(report)
    )
    contents = "".join(
        f'<li><a href="#{html.escape(key)}">{html.escape(rec.result.title)}</a></li>'
        for key, rec in report.studies.items()
    )
    studies = "\n".join(_html_study(rec) for rec in report.studies.values())
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{html.escape(TITLE)}</title>\n<style>{_CSS}</style>\n</head>\n<body>\n"
        f"<h1>{html.escape(TITLE)}</h1>\n"
        f'<table class="header"><tbody>{header}</tbody></table>\n'
        "<p>Every table gives the paper's value (where its text states one), this project's "
        "linear model (the contact linearised at the static equilibrium) and its nonlinear "
        "simulator (Hertz contact with loss of contact) side by side; the notes explain large "
        f"differences. {MISSING}: no value (the paper gives none, or it does not apply).</p>\n"
        f"<h2>Contents</h2>\n<ul>{contents}</ul>\n{studies}\n"
        f'<p class="provenance">Generated by rrvctl {html.escape(__version__)}.</p>\n'
        "</body>\n</html>\n"
    )
