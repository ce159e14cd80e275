"""One writer for every report page: a section described once, as HTML, Markdown and CSV."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from rocs.core.errors import RocsError
from rocs.evaluation.section import UNAVAILABLE, Page, Section, write_page
from rocs.evaluation.table import RecordTable, Table, TextTable


def _records() -> RecordTable:
    return RecordTable(
        "errors", "Errors <per> quantity", ("quantity", "n", "mae", "share"),
        (("height", 3, 1 / 3, 0.5), ("width | depth", 2, math.nan, None)),
        {"mae": ".3f", "share": ".0%"},
    )


def test_record_table_keeps_full_precision_in_csv_and_rounds_on_the_page():
    table = _records()
    rows = list(csv.reader(table.to_csv().splitlines()))
    assert rows == [["quantity", "n", "mae", "share"], ["height", "3", repr(1 / 3), "0.5"], ["width | depth", "2", "", ""]]
    assert table.display() == (["quantity", "n", "mae", "share"], [["height", "3", "0.333", "50%"], ["width | depth", "2", "", ""]])
    md = table.to_markdown()
    assert "|---|---:|---:|---:|" in md and "| width \\| depth | 2 |  |  |" in md
    with pytest.raises(RocsError, match="row 0 has 2 cells for 4 columns"):
        RecordTable("bad", "bad", ("a", "b", "c", "d"), (("x", 1),))


def test_signed_table_shows_every_sign():
    table = Table("d", "d", "class", ("cup",), ("a", "b"), np.array([[0.25, -0.125]]), digits=2, signed=True)
    assert table.display()[1] == [["cup", "+0.25", "-0.12"]]
    assert table.to_csv() == "class,a,b\ncup,0.25,-0.125\n"


def test_one_page_in_three_forms(tmp_path):
    matrix = Table("means", "Class means", "class", ("cup", "box"), ("weight",), np.array([[0.2], [0.3]]))
    sections = [
        Section("first", "First finding", "What it shows.", notes=["A note with `code` & <markup>."],
                tables=[_records(), matrix, RecordTable("mixed", "Mixed", ("class", "n", "worst"), (("cup", 1, "cup_1/2"),))]),
        Section("second", "Second finding", "Needs more data.", status=UNAVAILABLE, reason="no repetitions"),
        Section("page", "Main table", tables=[TextTable("page", "The page's own table", ("a", "b"), (("x", "y"),))]),
    ]
    paths = write_page(Page("page", "A <test> page", ["Run: `/runs/<one>`"], sections), tmp_path / "out", "2026-01-01T00:00:00+00:00")
    names = [p.name for p in paths]
    # Every table as CSV and Markdown, except the page's own table, whose Markdown is the page.
    assert names == ["errors.csv", "errors.md", "means.csv", "means.md", "mixed.csv", "mixed.md", "page.csv", "page.html", "page.md"]
    assert (tmp_path / "out" / "means.csv").read_text() == "class,weight\ncup,0.2\nbox,0.3\n"
    md = (tmp_path / "out" / "page.md").read_text()
    assert md.startswith("# A <test> page\n\nRun: `/runs/<one>`\n\n## First finding\n\nWhat it shows.\n\n- A note with `code` & <markup>.\n")
    assert "**Not available:** no repetitions" in md and "**The page's own table**" in md
    page = (tmp_path / "out" / "page.html").read_text()
    # Markup in text is escaped; inline code becomes <code>.
    assert "<title>A &lt;test&gt; page</title>" in page and "<p>Run: <code style=\"background:#2c3446;color:#e6ebf3\">/runs/&lt;one&gt;</code></p>" in page
    assert "<li>A note with <code>code</code> &amp; &lt;markup&gt;.</li>" in page and "<markup>" not in page
    assert "Not available for this run.</b> no repetitions" in page
    assert '<td class="label">height</td><td>3</td><td>0.333</td><td>50%</td>' in page
    # A mixed table's text columns read from the left, its numbers from the right.
    assert '<td class="label">cup</td><td>1</td><td style="text-align:left">cup_1/2</td>' in page
    assert '<td class="label">x</td><td>y</td>' in page  # a text table is left-aligned as a whole
    assert page.count("<section id=") == 3 and "Generated 2026-01-01T00:00:00+00:00" in page
