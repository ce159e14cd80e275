"""The paper's own Tables 2 and 3, as printed, so the report can set its numbers beside them.

Source: M. Thosar, C. A. Mueller, G. Jaeger, J. Schleiss, N. Pulugu, R. Mallikarjun
Chennaboina, S. V. Rao Jeevangekar, A. Birk, M. Pfingsthorn, S. Zug, "From Multi-modal
Property Dataset to Robot-centric Conceptual Knowledge About Household Objects",
Frontiers in Robotics and AI 8 (2021), doi:10.3389/frobt.2021.476084; Table 2 ("Mean
variance for each physical property") and Table 3 ("Pearson Correlation on the mean
values of physical properties").

Values are kept as the printed strings: the number of decimals printed is the precision
a comparison can claim (the paper drops trailing zeros, so ``0.002`` is 0.00200 and ``0``
is 0.00000 at the table's five decimals).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.evaluation.samples import COLUMNS

CITATION = (
    "Thosar, Mueller, Jaeger, Schleiss, Pulugu, Chennaboina, Jeevangekar, Birk, Pfingsthorn, Zug: "
    "From Multi-modal Property Dataset to Robot-centric Conceptual Knowledge About Household Objects. "
    "Frontiers in Robotics and AI 8 (2021), doi:10.3389/frobt.2021.476084"
)
DOI_URL = "https://doi.org/10.3389/frobt.2021.476084"

# Table 2, columns as COLUMNS plus class_mean; the table prints five decimals and drops trailing zeros.
TABLE2_DECIMALS = 5
_TABLE2 = """
ball         0       0.00053 0.00032 0.00538 0.00001 0.00083 0 0.00023 0.00091
book         0.02554 0.00583 0.00015 0.00001 0.00001 0.00002 0 0.002   0.00419
bowl         0       0.00037 0.00025 0.00038 0.00006 0.00012 0 0.00003 0.00015
cup          0.00026 0.00015 0.00017 0.00098 0.0003  0.00079 0 0.00001 0.00033
metal_box    0.01939 0.00074 0.0039  0.00028 0.00002 0.00007 0 0       0.00305
paper_box    0.00747 0.00115 0.00021 0.00011 0.00002 0.00017 0 0.0035  0.00158
plastic_box  0.00015 0.00071 0.00016 0.00056 0.00021 0.0003  0 0.00013 0.00028
plate        0.00971 0.00481 0.00022 0.0003  0.00003 0.00017 0 0.0005  0.00197
sponge       0.02503 0.00705 0.00313 0.0001  0.00001 0.00008 0 0       0.00443
to_go_cup    0       0.00016 0.00031 0.00061 0.00044 0.00013 0 0.00001 0.00021
tray         0.03486 0.00569 0.00024 0.00005 0.00001 0.00004 0 0.00206 0.00537
prop_mean    0.01113 0.00247 0.00082 0.0008  0.0001  0.00025 0 0.00077 0.00204
"""

# Table 3, lower triangle (row below column); "-" on the diagonal, nothing above it.
TABLE3_DECIMALS = 2
_TABLE3 = """
flatness     -
rigidity     0.45  -
roughness    0.45  0.35  -
size_length  0.03  0.12  0.15  -
size_width   0.16  0.34  0.02  0.21  -
size_height  -0.65 -0.59 -0.38 -0.26 -0.45 -
heaviness    0.09  -0.04 -0.13 0.19  0.02  -0.37 -
hollowness   -0.71 -0.36 -0.08 0.24  -0.1  0.24  0.13
"""


@dataclass(frozen=True)
class PrintedTable:
    """A table as the paper prints it.

    Attributes:
        name: ``"table2"`` or ``"table3"``.
        caption: the paper's caption.
        rows: row labels.
        columns: column labels.
        printed: ``printed[r][c]`` the printed string, ``None`` for an empty cell.
        decimals: the precision the table is printed at (trailing zeros dropped).
    """

    name: str
    caption: str
    rows: tuple[str, ...]
    columns: tuple[str, ...]
    printed: tuple[tuple[str | None, ...], ...]
    decimals: int

    @property
    def values(self) -> np.ndarray:
        """Shape (rows, columns); NaN for empty cells."""
        return np.array([[float(s) if s is not None else np.nan for s in row] for row in self.printed])


def _table2() -> PrintedTable:
    columns = (*COLUMNS, "class_mean")
    rows, printed = [], []
    for line in _TABLE2.strip().splitlines():
        label, *cells = line.split()
        assert len(cells) == len(columns), line
        rows.append(label)
        printed.append(tuple(cells))
    return PrintedTable("table2", "Mean variance for each physical property.", tuple(rows), columns, tuple(printed), TABLE2_DECIMALS)


def _table3() -> PrintedTable:
    rows, printed = [], []
    for r, line in enumerate(_TABLE3.strip().splitlines()):
        label, *cells = line.split()
        row: list[str | None] = [None] * len(COLUMNS)
        for c, cell in enumerate(cells):
            if c < r:
                row[c] = cell
        rows.append(label)
        printed.append(tuple(row))
    assert tuple(rows) == COLUMNS
    return PrintedTable("table3", "Pearson Correlation on the mean values of physical properties", COLUMNS, COLUMNS, tuple(printed), TABLE3_DECIMALS)


TABLE2 = _table2()
TABLE3 = _table3()
