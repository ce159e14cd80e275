"""One way to write a report: sections described once, written as HTML, Markdown and CSV.

A :class:`Section` says what one experiment found: a title, an introduction, notes, its
tables (:mod:`rocs.evaluation.table`), its comparisons with the paper's printed tables and
its figures (PNG files beside the page). A :class:`Page` is a titled list of sections;
:func:`write_page` writes every table as CSV and Markdown, then the page as one
self-contained ``<name>.html`` (figures embedded) and ``<name>.md``. The evaluation report
(``rocs evaluate report``), the accuracy report and the fidelity report are pages; none
of them writes a file by hand.
"""

from __future__ import annotations

import base64
import datetime as _dt
import math
import re
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import jinja2
from markupsafe import Markup, escape

from rocs.evaluation import comparison as compare
from rocs.evaluation.paper_tables import CITATION
from rocs.evaluation.table import RecordTable, Table, TextTable

OK = "ok"
UNAVAILABLE = "unavailable"


@dataclass
class Figure:
    """A PNG beside the page (``file`` relative to the page's directory) and its caption."""

    file: str
    caption: str


@dataclass
class Section:
    """One experiment's results; ``status`` is ``"unavailable"`` with a ``reason`` when the
    run lacks what it needs.

    Attributes:
        key: anchor of the section in the HTML page and its key in a summary.
        title: heading.
        intro: what the section shows and where it comes from (one paragraph).
        notes: findings, one sentence or a few each.
        comparisons: this run's tables beside the paper's printed ones.
        tables: the tables, each also written as CSV and Markdown.
        figures: PNG files already written beside the page.
        summary: key numbers for a machine-readable summary (not rendered).
    """

    key: str
    title: str
    intro: str = ""
    status: str = OK
    reason: str = ""
    notes: list[str] = field(default_factory=list)
    comparisons: list[compare.Comparison] = field(default_factory=list)
    tables: list[Table | TextTable | RecordTable] = field(default_factory=list)
    figures: list[Figure] = field(default_factory=list)
    summary: dict = field(default_factory=dict)


@dataclass
class Page:
    """Sections under one title, written as ``<name>.html`` and ``<name>.md``.

    Attributes:
        name: file stem of the page.
        title: the page's heading.
        lines: paragraphs under the title, Markdown with at most inline ``code``.
        sections: the sections, in order.
        template: the HTML template (``page.html.j2`` or one extending it).
        context: further values the template uses.
    """

    name: str
    title: str
    lines: list[str]
    sections: list[Section]
    template: str = "page.html.j2"
    context: dict = field(default_factory=dict)


def tables_of(section: Section) -> list[Table | TextTable | RecordTable]:
    """Every table a section writes: its own, then the paper's side of each comparison."""
    return list(section.tables) + [t for cmp in section.comparisons for t in comparison_tables(cmp)]


def write_page(page: Page, out_dir: Path | str, generated: str | None = None) -> list[Path]:
    """Write a page's tables, its HTML and its Markdown into ``out_dir`` (created).

    Every table is written as ``<table>.csv`` and ``<table>.md``, except that a table named
    like the page has no Markdown copy of its own: the page's Markdown is ``<name>.md``.
    Figures must already be in ``out_dir`` (the HTML embeds them).

    Args:
        page: what to write.
        out_dir: the directory.
        generated: the time shown as the page's making (default: now, UTC).

    Returns:
        The paths written: the tables' copies, then the HTML and the Markdown page.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    generated = generated or _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    written: list[Path] = []
    for section in page.sections:
        for table in tables_of(section):
            copies = table.write(out_dir)
            if table.name == page.name:
                copies = [p for p in copies if p.suffix != ".md"]
            written += copies
    html_path, md_path = out_dir / f"{page.name}.html", out_dir / f"{page.name}.md"
    html_path.write_text(render_html(page, out_dir, generated), encoding="utf-8")
    md_path.write_text(render_markdown(page), encoding="utf-8")
    return written + [html_path, md_path]


# -- rendering --------------------------------------------------------------------------


def comparison_tables(cmp: compare.Comparison) -> list[Table]:
    """The paper's printed table and this run minus the paper, as tables of their own."""
    name = cmp.computed.name
    paper = Table(f"{name}_paper", f"The paper's {_paper_name(cmp)} as printed ({CITATION})", cmp.computed.index,
                  cmp.paper.rows, cmp.paper.columns, cmp.paper.values, digits=cmp.paper.decimals)
    diff = Table(f"{name}_difference", f"This run minus the paper ({cmp.rule}); empty where the paper prints nothing", cmp.computed.index,
                 cmp.paper.rows, cmp.paper.columns, cmp.difference, digits=cmp.paper.decimals)
    return [paper, diff]


def _paper_name(cmp: compare.Comparison) -> str:
    return "Table 2" if cmp.paper.name == "table2" else "Table 3"


def _fmt(value: float, digits: int, sign: bool = False) -> str:
    if math.isnan(value):
        return ""
    if round(value, digits) == 0:
        value = 0.0  # no "-0.00000": a sign on a zero says nothing
    return f"{value:+.{digits}f}" if sign else f"{value:.{digits}f}"


def comparison_cells(cmp: compare.Comparison) -> list[dict]:
    """Rows of cells for the side-by-side HTML table: computed, printed, difference, verdict."""
    values = cmp.computed_values()
    digits = cmp.paper.decimals
    rows = []
    for i, label in enumerate(cmp.paper.rows):
        cells = []
        for j in range(len(cmp.paper.columns)):
            printed = cmp.paper.printed[i][j]
            v = values[i, j]
            if not cmp.compared[i, j]:
                # Shown but not compared (an excluded row): the value without a verdict.
                shown = _fmt(v, digits) if printed is not None else ""
                cells.append({"state": "none", "computed": shown, "paper": printed or "", "diff": "", "title": ""})
                continue
            cells.append({
                "state": "agree" if cmp.agree[i, j] else "differ",
                "computed": _fmt(v, digits),
                "paper": printed,
                # A difference that rounds to nothing at the table's precision reads as "=".
                "diff": "=" if round(float(cmp.difference[i, j]), digits) == 0 else _fmt(float(cmp.difference[i, j]), digits, sign=True),
                "title": f"computed {v!r}, paper {printed}, difference {cmp.difference[i, j]:+.6g}",
            })
        rows.append({"label": label, "cells": cells})
    return rows


def _inline_code(text: str, style: str = "") -> Markup:
    """Markdown's inline ``code`` as HTML, everything else escaped as Jinja escapes it."""
    tag = f'<code style="{escape(style)}">' if style else "<code>"
    return Markup(re.sub(r"`([^`]*)`", lambda m: f"{tag}{m.group(1)}</code>", str(escape(text))))


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FunctionLoader(lambda name: resources.files("rocs.evaluation").joinpath("templates", name).read_text(encoding="utf-8")),
        autoescape=jinja2.select_autoescape(default=True, default_for_string=True),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
    )
    env.filters["inline_code"] = _inline_code
    return env


def _section_view(s: Section, out_dir: Path) -> dict:
    tables = []
    for t in s.tables:
        header, body = t.display()
        # Long or wide tables fold away: the figures above them say the same at a glance.
        # A mixed table's text columns read from the left, like a text table's.
        left = t.text_columns() if isinstance(t, RecordTable) else [False] * len(header)
        tables.append({"name": t.name, "title": t.title, "header": header, "body": body, "text": isinstance(t, TextTable),
                       "collapsed": len(body) > 25 or len(header) > 14, "left": left})
    return {
        "key": s.key, "title": s.title, "intro": s.intro, "status": s.status, "reason": s.reason, "notes": s.notes,
        "comparisons": [{
            "name": c.computed.name,
            "paper_name": _paper_name(c),
            "caption": c.paper.caption, "rule": c.rule, "columns": list(c.paper.columns), "index": c.computed.index,
            "rows": comparison_cells(c), "agree": int((c.agree & c.compared).sum()), "compared": int(c.compared.sum()),
        } for c in s.comparisons],
        "tables": tables,
        "figures": [{"file": f.file, "caption": f.caption, "data": base64.b64encode((out_dir / f.file).read_bytes()).decode("ascii")} for f in s.figures],
    }


def render_html(page: Page, out_dir: Path, generated: str) -> str:
    """The page as one HTML document; figures are embedded as base64 PNG so it travels alone."""
    return _environment().get_template(page.template).render(
        title=page.title, lines=page.lines, sections=[_section_view(s, out_dir) for s in page.sections], generated=generated, **page.context,
    )


def render_markdown(page: Page) -> str:
    """The page as Markdown: every section with its notes, tables and figure links."""
    lines = [f"# {page.title}", ""]
    for line in page.lines:
        lines += [line, ""]
    for s in page.sections:
        lines += [f"## {s.title}", ""]
        if s.intro:
            lines += [s.intro, ""]
        if s.status != OK:
            lines += [f"**Not available:** {s.reason}", ""]
            continue
        lines += [f"- {n}" for n in s.notes] + ([""] if s.notes else [])
        for c in s.comparisons:
            for table in (c.computed, *comparison_tables(c)):
                lines += [table.to_markdown()]
            lines += [f"Disagreeing cells ({c.rule}): " + (", ".join(f"{r} / {col}" for r, col, _, _ in c.disagreements()) or "none"), ""]
        shown = {c.computed.name for c in s.comparisons}
        for t in s.tables:
            if t.name not in shown:
                lines += [t.to_markdown()]
        for f in s.figures:
            lines += [f"![{f.caption}]({f.file})", ""]
    return "\n".join(lines)


__all__ = ["OK", "UNAVAILABLE", "Figure", "Page", "Section", "comparison_tables", "render_html", "render_markdown", "tables_of", "write_page"]
