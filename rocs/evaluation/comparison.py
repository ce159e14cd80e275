"""A computed table set beside the paper's printed one: the difference and whether they agree."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.core.errors import RocsError
from rocs.evaluation.paper_tables import PrintedTable
from rocs.evaluation.table import Table


@dataclass(frozen=True)
class Comparison:
    """Cell by cell agreement of a computed table with a printed one.

    Attributes:
        computed: the computed table.
        paper: the paper's table.
        difference: computed minus printed, shape of ``paper``; NaN where the paper prints
            nothing or the run has no value.
        agree: True where the cell agrees by ``rule``, False where it does not; cells with
            no printed value or no computed value are never counted (``compared`` is False).
        compared: which cells were compared.
        rule: the agreement rule in words, for the report.
    """

    computed: Table
    paper: PrintedTable
    difference: np.ndarray
    agree: np.ndarray
    compared: np.ndarray
    rule: str

    def computed_values(self) -> np.ndarray:
        """The computed values aligned with the paper's rows and columns (NaN where absent)."""
        return _aligned(self.computed, self.paper)

    def rows_agreeing(self) -> list[str]:
        """Rows whose every compared cell agrees (rows with no compared cell are left out)."""
        return [r for i, r in enumerate(self.paper.rows) if self.compared[i].any() and self.agree[i][self.compared[i]].all()]

    def disagreements(self) -> list[tuple[str, str, float, float]]:
        """``(row, column, computed, printed)`` of every compared cell that does not agree."""
        out = []
        values, printed = self.computed_values(), self.paper.values
        for i, j in zip(*np.nonzero(self.compared & ~self.agree)):
            out.append((self.paper.rows[i], self.paper.columns[j], float(values[i, j]), float(printed[i, j])))
        return out

    def summary(self) -> dict:
        return {
            "rule": self.rule,
            "compared_cells": int(self.compared.sum()),
            "agreeing_cells": int((self.agree & self.compared).sum()),
            "rows_agreeing": self.rows_agreeing(),
            "disagreements": [
                {"row": r, "column": c, "computed": v, "paper": p, "difference": v - p} for r, c, v, p in self.disagreements()
            ],
            "max_abs_difference": float(np.nanmax(np.abs(self.difference))) if self.compared.any() else None,
        }


def _aligned(computed: Table, paper: PrintedTable) -> np.ndarray:
    out = np.full((len(paper.rows), len(paper.columns)), np.nan)
    for i, row in enumerate(paper.rows):
        if row not in computed.rows:
            continue
        for j, column in enumerate(paper.columns):
            if column in computed.columns:
                out[i, j] = computed.cell(row, column)
    return out


def _base(computed: Table, paper: PrintedTable, exclude_rows: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    if not set(paper.columns) & set(computed.columns):
        raise RocsError(f"table {computed.name} shares no column with the paper's {paper.name}")
    values = _aligned(computed, paper)
    printed = paper.values
    compared = ~np.isnan(values) & ~np.isnan(printed)
    compared[[r in exclude_rows for r in paper.rows]] = False
    return values, printed, compared


def at_printed_precision(computed: Table, paper: PrintedTable, exclude_rows: tuple[str, ...] = ()) -> Comparison:
    """Agree where the computed value, rounded to the table's decimals, is the printed number.

    The paper prints at a fixed number of decimals and drops trailing zeros (``0.002`` is
    0.00200 at five decimals), so every cell is compared at the table's precision, never
    at the fewer digits a dropped zero seems to claim: 0.00009 does not agree with ``0.0001``.
    Rows in ``exclude_rows`` are shown but not compared.
    """
    values, printed, compared = _base(computed, paper, exclude_rows)
    decimals = paper.decimals
    # Round half away from zero as a person printing a table would; the 1e-9 keeps a value
    # that is exactly a half in decimal from falling below it by binary noise.
    scaled = np.abs(np.nan_to_num(values)) * 10**decimals
    rounded = np.copysign(np.floor(scaled + 0.5 + 1e-9), np.nan_to_num(values)) / 10**decimals
    agree = compared & (np.abs(rounded - np.nan_to_num(printed)) < 0.5 * 10**-decimals)
    rule = f"equal when rounded to the table's {decimals} decimals (the paper drops trailing zeros: 0.002 is 0.00200)"
    return Comparison(computed, paper, np.where(compared, values - printed, np.nan), agree, compared, rule)


def within(computed: Table, paper: PrintedTable, tolerance: float, exclude_rows: tuple[str, ...] = ()) -> Comparison:
    """Agree where ``|computed - printed| <= tolerance``; rows in ``exclude_rows`` are not compared."""
    values, printed, compared = _base(computed, paper, exclude_rows)
    difference = np.where(compared, values - printed, np.nan)
    # A hair of slack so that a difference of exactly the tolerance in decimal is not lost to binary rounding.
    agree = compared & (np.abs(np.nan_to_num(difference)) <= tolerance + 1e-12)
    return Comparison(computed, paper, difference, agree, compared, f"within {tolerance:g} of the printed value")
