"""The tables of a report section and their CSV and Markdown copies.

Three kinds: :class:`Table` (a labelled numeric matrix), :class:`TextTable` (strings) and
:class:`RecordTable` (rows mixing text, counts and numbers, such as one row per class and
quantity). Every kind keeps full precision in CSV (so that a reader can recompute and
compare) and rounds in Markdown and HTML; :meth:`display` gives the rounded header and
rows that a page shows.
"""

from __future__ import annotations

import csv
import io
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rocs.core.errors import RocsError
from rocs.core.names import escape_controls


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
        signed: show a sign on every value (differences).
    """

    name: str
    title: str
    index: str
    rows: tuple[str, ...]
    columns: tuple[str, ...]
    values: np.ndarray
    digits: int = 5
    counts: tuple[str, ...] = ()
    signed: bool = False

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
        if column in self.counts:
            return f"{value:.0f}"
        return f"{value:+.{self.digits}f}" if self.signed else f"{value:.{self.digits}f}"

    def display(self) -> tuple[list[str], list[list[str]]]:
        """Header and rows as shown (rounded), the row labels first."""
        return [self.index, *self.columns], [[label, *(self.format(v, c) for v, c in zip(row, self.columns))] for label, row in zip(self.rows, self.values)]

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
            lines.append("| " + " | ".join((md_cell(label), *(self.format(v, c) for v, c in zip(row, self.columns)))) + " |")
        return "\n".join(lines) + "\n"

    def write(self, out_dir: Path) -> list[Path]:
        """Write ``<name>.csv`` and ``<name>.md`` into ``out_dir``; returns their paths."""
        return _write_copies(self, out_dir)


_MD_SPECIAL = re.compile(r"([\\`*\[\]<>|])")


def md_cell(text: str) -> str:
    """``text`` safe in one Markdown table cell: the characters that end a cell, start a
    link, emphasis, code or HTML are escaped, and line breaks and other control characters
    (which would end the table) become escapes too. Names that follow the name rule pass
    through unchanged."""
    return escape_controls(_MD_SPECIAL.sub(r"\\\1", str(text))).replace("\n", "\\n").replace("\t", " ")


def _write_copies(table: "Table | TextTable | RecordTable", out_dir: Path) -> list[Path]:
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
        lines = [f"**{self.title}**", "", "| " + " | ".join(self.columns) + " |", "|" + "---|" * len(self.columns)]
        lines += ["| " + " | ".join(md_cell(c) for c in row) + " |" for row in self.rows]
        return "\n".join(lines) + "\n"

    def display(self) -> tuple[list[str], list[list[str]]]:
        """Header and rows as shown."""
        return list(self.columns), [list(r) for r in self.rows]

    def write(self, out_dir: Path) -> list[Path]:
        """Write ``<name>.csv`` and ``<name>.md`` into ``out_dir``; returns their paths."""
        return _write_copies(self, out_dir)


Cell = str | int | float | None


@dataclass(frozen=True)
class RecordTable:
    """Rows of cells that mix text, counts and numbers, under named columns.

    CSV writes text as it is, integers as integers, floats at full precision (``repr``)
    and NaN or None as an empty cell; Markdown and HTML show a float by its column's format
    specification in ``formats`` (``".4g"`` when the column has none).

    Attributes:
        name: file stem of its copies.
        title: one line saying what it is.
        columns: column headers.
        rows: one tuple of cells per row, as long as ``columns``.
        formats: ``{column: format spec}`` for the floats of a column (``"+.2f"``, ``".0%"``).
    """

    name: str
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[Cell, ...], ...]
    formats: dict[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for i, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise RocsError(f"table {self.name}: row {i} has {len(row)} cells for {len(self.columns)} columns")

    @staticmethod
    def _csv_cell(value: Cell) -> str:
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return ""
        return repr(float(value)) if isinstance(value, float) else str(value)

    def _shown(self, value: Cell, column: str) -> str:
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return ""
        return format(value, self.formats.get(column, ".4g")) if isinstance(value, float) else str(value)

    def to_csv(self) -> str:
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(self.columns)
        writer.writerows([self._csv_cell(v) for v in row] for row in self.rows)
        return buf.getvalue()

    def display(self) -> tuple[list[str], list[list[str]]]:
        """Header and rows as shown (floats by their column's format)."""
        return list(self.columns), [[self._shown(v, c) for v, c in zip(row, self.columns)] for row in self.rows]

    def text_columns(self) -> list[bool]:
        """For each column, whether it holds no number (it is aligned left)."""
        return [not any(isinstance(row[j], (int, float)) for row in self.rows) for j in range(len(self.columns))]

    def to_markdown(self) -> str:
        header, body = self.display()
        lines = [f"**{self.title}**", "", "| " + " | ".join(header) + " |", "|" + "".join("---|" if text else "---:|" for text in self.text_columns())]
        lines += ["| " + " | ".join(md_cell(c) for c in row) + " |" for row in body]
        return "\n".join(lines) + "\n"

    def write(self, out_dir: Path) -> list[Path]:
        """Write ``<name>.csv`` and ``<name>.md`` into ``out_dir``; returns their paths."""
        return _write_copies(self, out_dir)
