"""A labelled numeric table and its CSV and Markdown copies.

Every table of the report is one :class:`Table`: CSV keeps full precision (so that a
reader can recompute and compare), Markdown and HTML round to the table's ``digits``.
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rocs.core.errors import RocsError


@dataclass(frozen=True)
class Table:
    """Rows by columns of numbers, NaN where there is no value.

    Attributes:
        name: file stem of its copies (``"stability"`` → ``stability.csv``, ``stability.md``).
        title: one line saying what it is.
        index: header of the row-label column (``"class"``).
        rows: row labels.
        columns: column labels.
        values: array of shape (len(rows), len(columns)).
        digits: decimals shown in Markdown and HTML.
        counts: columns holding counts, shown without decimals.
    """

    name: str
    title: str
    index: str
    rows: tuple[str, ...]
    columns: tuple[str, ...]
    values: np.ndarray
    digits: int = 5
    counts: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        values = np.asarray(self.values, dtype=float)
        if values.shape != (len(self.rows), len(self.columns)):
            raise RocsError(f"table {self.name}: values of shape {values.shape} for {len(self.rows)} rows and {len(self.columns)} columns")
        object.__setattr__(self, "values", values)

    def cell(self, row: str, column: str) -> float:
        try:
            return float(self.values[self.rows.index(row), self.columns.index(column)])
        except ValueError:
            raise RocsError(f"table {self.name} has no cell ({row!r}, {column!r})") from None

    def format(self, value: float, column: str | None = None) -> str:
        if math.isnan(value):
            return ""
        return f"{value:.0f}" if column in self.counts else f"{value:.{self.digits}f}"

    def to_csv(self) -> str:
        """Header ``index,columns...``, one line per row, values at full precision (``repr``)."""
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow([self.index, *self.columns])
        for label, row in zip(self.rows, self.values):
            writer.writerow([label, *("" if math.isnan(v) else repr(float(v)) for v in row)])
        return buf.getvalue()

    def to_markdown(self) -> str:
        lines = [f"**{self.title}**", "", "| " + " | ".join((self.index, *self.columns)) + " |"]
        lines.append("|" + "---|" + "---:|" * len(self.columns))
        for label, row in zip(self.rows, self.values):
            lines.append("| " + " | ".join((label, *(self.format(v, c) for v, c in zip(row, self.columns)))) + " |")
        return "\n".join(lines) + "\n"

    def write(self, out_dir: Path) -> list[Path]:
        """Write ``<name>.csv`` and ``<name>.md`` into ``out_dir``; returns their paths."""
        return _write_copies(self, out_dir)


def _write_copies(table: "Table | TextTable", out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    csv_path, md_path = out_dir / f"{table.name}.csv", out_dir / f"{table.name}.md"
    csv_path.write_text(table.to_csv(), encoding="utf-8")
    md_path.write_text(table.to_markdown(), encoding="utf-8")
    return [csv_path, md_path]


@dataclass(frozen=True)
class TextTable:
    """A table of strings (selections, explanations) with the same copies as :class:`Table`."""

    name: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]

    def to_csv(self) -> str:
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.columns)
        writer.writerows(self.rows)
        return buf.getvalue()

    def to_markdown(self) -> str:
        def cell(text: str) -> str:
            return text.replace("|", "\\|")

        lines = [f"**{self.title}**", "", "| " + " | ".join(self.columns) + " |", "|" + "---|" * len(self.columns)]
        lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in self.rows]
        return "\n".join(lines) + "\n"

    def write(self, out_dir: Path) -> list[Path]:
        """Write ``<name>.csv`` and ``<name>.md`` into ``out_dir``; returns their paths."""
        return _write_copies(self, out_dir)
