"""Tables 2 and 3 from the real RoCS data, against the paper's printed numbers."""

from __future__ import annotations

import numpy as np
import pytest

from rocs.evaluation import comparison
from rocs.evaluation.correlation import correlation_table
from rocs.evaluation.paper_tables import TABLE2, TABLE3
from rocs.evaluation.samples import COLUMNS, physical_samples
from rocs.evaluation.stability import stability_table
from rocs.store import Store

PRINTED_CLASSES = ["ball", "book", "bowl", "metal_box", "paper_box", "plastic_box", "plate", "sponge", "to_go_cup", "tray"]


@pytest.fixture(scope="module")
def samples(real_run):
    with Store(real_run) as store:
        return physical_samples(store)


def test_stability_equals_table2_for_the_ten_printed_classes(samples):
    table = stability_table(samples)
    assert table.columns == (*COLUMNS, "class_mean")
    assert table.rows[-1] == "prop_mean"
    cmp = comparison.at_printed_precision(table, TABLE2)
    assert [r for r in cmp.rows_agreeing() if r != "prop_mean"] == PRINTED_CLASSES
    # Every printed digit, at the table's five decimals, cell by cell.
    for cls in PRINTED_CLASSES:
        i = TABLE2.rows.index(cls)
        for j, column in enumerate(TABLE2.columns):
            assert round(table.cell(cls, column), 5) == pytest.approx(float(TABLE2.printed[i][j]), abs=1e-12), (cls, column)
    assert table.cell("ball", "size_length") == pytest.approx(0.00538, abs=5e-6)
    assert table.cell("tray", "flatness") == pytest.approx(0.03486, abs=5e-6)
    assert table.cell("book", "hollowness") == pytest.approx(0.00200, abs=5e-6)
    # Heaviness repetitions on a 1 g scale are identical: exactly 0, as printed.
    assert all(table.cell(c, "heaviness") == 0.0 for c in PRINTED_CLASSES)


def test_the_public_cup_data_is_not_the_printed_cup_row(samples):
    table = stability_table(samples)
    cmp = comparison.at_printed_precision(table, TABLE2)
    differing = {(r, c) for r, c, _, _ in cmp.disagreements() if r == "cup"}
    assert ("cup", "size_length") in differing and ("cup", "size_height") in differing
    assert round(table.cell("cup", "size_length"), 5) == 0.00021  # printed: 0.00098
    assert round(table.cell("cup", "class_mean"), 5) == 0.00014  # printed: 0.00033
    # cup flatness and heaviness happen to agree.
    assert ("cup", "flatness") not in differing and ("cup", "heaviness") not in differing


def test_pearson_within_008_of_table3(samples):
    table = correlation_table(samples)
    assert table.rows == table.columns == COLUMNS
    assert np.allclose(table.values, table.values.T)
    assert np.allclose(np.diag(table.values), 1.0)
    cmp = comparison.within(table, TABLE3, 0.08)
    assert cmp.compared.sum() == 28
    assert cmp.disagreements() == []
    # The largest gap is the one the data README names: hollowness x size_width, -0.18 printed as -0.10.
    i, j = np.unravel_index(np.nanargmax(np.abs(cmp.difference)), cmp.difference.shape)
    assert (TABLE3.rows[i], TABLE3.columns[j]) == ("hollowness", "size_width")
    assert table.cell("hollowness", "size_width") == pytest.approx(-0.1792, abs=5e-4)
    assert abs(cmp.difference[i, j]) == pytest.approx(0.0792, abs=5e-4)
    assert table.cell("flatness", "hollowness") == pytest.approx(-0.72, abs=5e-3)
    assert table.cell("flatness", "size_width") == pytest.approx(0.22, abs=5e-3)  # printed 0.16
    lower = cmp.compared
    assert (np.sign(cmp.computed_values()[lower]) == np.sign(TABLE3.values[lower])).all()


def test_pyramid_row_k4_is_the_knowledge_bases_partition(real_run, rocs_config, samples):
    from rocs.evaluation import semantics
    from rocs.knowledge import instance_values, load_kb

    with Store(real_run) as store:
        classes, tables = instance_values(store)
        kb = load_kb(store)
    instances, X = semantics.set_values("containment", samples, tables)
    p = semantics.pyramid("containment", instances, X, classes, [4], rocs_config.knowledge, rocs_config.knowledge.seed)
    assert [kb.holds[i]["containment"] for i in p.instances] == [f"containment_{label}" for label in p.levels[4]]
    # The paper's plate/bowl/cup/to_go_cup containment concept: at k = 4, concepts made of
    # those classes alone hold 38 of their 40 instances (one cup and one to_go_cup join the balls).
    names = sorted(set(classes.values()))
    vessels = [names.index(c) for c in ("bowl", "cup", "plate", "to_go_cup")]
    counts = p.concept_counts(4, names)
    only_vessels = [row for row in counts if row[vessels].sum() == row.sum()]
    assert sum(row.sum() for row in only_vessels) == 38
