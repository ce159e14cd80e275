"""Small exact cases: comparison rules, the stability and correlation formulas, scenario drawing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rocs.core.errors import RocsError
from rocs.evaluation import comparison
from rocs.evaluation.correlation import correlation_table, pearson
from rocs.evaluation.paper_tables import TABLE2, TABLE3, PrintedTable
from rocs.evaluation.samples import COLUMNS, PhysicalSamples
from rocs.evaluation.stability import stability_table
from rocs.evaluation.substitution import scenarios
from rocs.evaluation.table import Table


def _printed(*cells: str) -> PrintedTable:
    return PrintedTable("t", "t", ("a",), tuple(f"c{i}" for i in range(len(cells))), (tuple(cells),), 5)


def _table(*values: float) -> Table:
    return Table("t", "t", "row", ("a",), tuple(f"c{i}" for i in range(len(values))), np.array([values]))


def test_printed_precision_is_the_tables_five_decimals():
    paper = _printed("0.002", "0.0001", "0.00002", "0")
    cmp = comparison.at_printed_precision(_table(0.002004, 0.0000909, 0.000015, 0.0000049), paper)
    # 0.0020040 -> 0.00200 agrees; 0.0000909 -> 0.00009 is not the printed 0.00010; a half
    # rounds away from zero; 0.0000049 -> 0.00000.
    assert cmp.agree.tolist() == [[True, False, True, True]]
    assert cmp.difference[0, 1] == pytest.approx(0.0000909 - 0.0001)


def test_within_tolerance_and_empty_cells():
    paper = PrintedTable("t", "t", ("a",), ("c0", "c1", "c2"), (("0.10", None, "-0.5"),), 2)
    cmp = comparison.within(_table(0.18, 0.9, -0.3), paper, 0.08)
    assert cmp.compared.tolist() == [[True, False, True]]
    assert cmp.agree.tolist() == [[True, False, False]]
    assert cmp.disagreements() == [("a", "c2", -0.3, -0.5)]


def test_paper_tables_are_shipped_as_printed():
    assert TABLE2.printed[TABLE2.rows.index("book")][TABLE2.columns.index("hollowness")] == "0.002"
    assert TABLE2.values[-1, -1] == 0.00204
    assert TABLE3.values[TABLE3.rows.index("hollowness"), TABLE3.columns.index("size_width")] == -0.1
    assert np.isnan(TABLE3.values[0, 1]) and np.isnan(TABLE3.values[3, 3])


def _samples(values: dict[str, dict[str, list[float]]]) -> PhysicalSamples:
    return PhysicalSamples({i: i.rsplit("_", 1)[0] for i in values}, values)


def test_stability_by_hand():
    full = {c: [0.5, 0.5] for c in COLUMNS}
    s = _samples({
        "a_1": {**full, "rigidity": [1.0, 2.0, 3.0]},  # sample variance 1
        "a_2": {**full, "rigidity": [0.0, 2.0]},  # sample variance 2
        "b_1": {**full, "rigidity": [4.0]},  # one repetition: no variance
    })
    table = stability_table(s)
    assert table.cell("a", "rigidity") == pytest.approx(1.5)
    assert math.isnan(table.cell("b", "rigidity"))
    assert table.cell("a", "class_mean") == pytest.approx(1.5 / 8)
    assert table.cell("prop_mean", "rigidity") == pytest.approx(1.5)  # b has none to average
    with pytest.raises(RocsError, match="repetitions"):
        stability_table(_samples({"a_1": {"rigidity": [1.0]}}))


def test_correlation_by_hand():
    base = {c: [0.0] for c in COLUMNS}
    s = _samples({f"a_{n}": {**base, "flatness": [x], "hollowness": [y], "heaviness": [1.0]} for n, (x, y) in enumerate([(0, 1), (1, 3), (2, 5), (4, 3)])})
    table = correlation_table(s)
    assert table.cell("flatness", "hollowness") == pytest.approx(pearson([0, 1, 2, 4], [1, 3, 5, 3]))
    assert pearson([0, 1, 2, 4], [1, 3, 5, 3]) == pytest.approx(4 / math.sqrt(70), rel=1e-12)  # 4 / sqrt(8.75 * 8)
    assert math.isnan(table.cell("heaviness", "flatness"))  # constant: no correlation


def test_scenarios_are_seeded_and_exclude_the_missing_tool():
    classes = [f"c{i}" for i in range(11)]
    first, again, other = scenarios(classes, 5, 0), scenarios(classes, 5, 0), scenarios(classes, 5, 1)
    assert first == again and first != other
    for sc in first:
        assert len(set(sc.available)) == 5 and sc.missing not in sc.available
    assert [len(s.available) for s in scenarios(["a", "b", "c"], 5, 0)] == [2, 2, 2]
    with pytest.raises(RocsError):
        scenarios(["a"], 5, 0)
