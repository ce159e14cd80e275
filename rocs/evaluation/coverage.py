"""Property coverage (paper section 4.2.2): the spread of per-instance means within each class."""

from __future__ import annotations

import numpy as np

from rocs.core.errors import RocsError
from rocs.evaluation.samples import COLUMNS, PhysicalSamples
from rocs.evaluation.table import Table

STATISTICS = ("instances", "min", "q1", "median", "q3", "max")


def coverage_values(samples: PhysicalSamples) -> dict[str, dict[str, np.ndarray]]:
    """``{column: {class: per-instance means}}`` (instances without a value left out)."""
    instances, X = samples.means()
    of_class = np.array([samples.classes[i] for i in instances])
    out: dict[str, dict[str, np.ndarray]] = {}
    for c, column in enumerate(COLUMNS):
        out[column] = {}
        for cls in samples.class_names:
            x = X[of_class == cls, c]
            out[column][cls] = x[~np.isnan(x)]
    return out


def coverage_table(samples: PhysicalSamples) -> Table:
    """Five-number summary of each class's per-instance means, one row per class and property
    (row label ``class/property``), the numbers behind the coverage box plots."""
    values = coverage_values(samples)
    rows, body = [], []
    for column in COLUMNS:
        for cls, x in values[column].items():
            rows.append(f"{cls}/{column}")
            if len(x):
                q = np.percentile(x, [0, 25, 50, 75, 100])
                body.append([len(x), *q])
            else:
                body.append([0, *[np.nan] * 5])
    if not rows:
        raise RocsError("no physical values to summarise")
    return Table("coverage", "Per-instance means within each class: count and five-number summary", "class/property", tuple(rows), STATISTICS, np.array(body), digits=3, counts=("instances",))
