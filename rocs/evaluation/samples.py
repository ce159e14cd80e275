"""The physical measurements the evaluation works on, as the paper's eight columns.

Section 4 of the paper looks at the six physical properties with size split into its three
dimensions: eight columns, in the order of its Tables 2 and 3. This module is the one place
that maps store rows onto those columns.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from rocs.dataset import instance_sort_key
from rocs.properties import PHYSICAL
from rocs.store import Store

# The paper's column order (Table 2, rows and columns of Table 3).
COLUMNS: tuple[str, ...] = (
    "flatness",
    "rigidity",
    "roughness",
    "size_length",
    "size_width",
    "size_height",
    "heaviness",
    "hollowness",
)


def column_of(prop: str, dimension: str) -> str | None:
    """The evaluation column of a physical ``(property, dimension)``, ``None`` for a functional one."""
    if prop not in PHYSICAL:
        return None
    return f"{prop}_{dimension}" if len(PHYSICAL[prop].dimensions) > 1 else prop


@dataclass(frozen=True)
class PhysicalSamples:
    """Every physical value of a store, by instance and column.

    Attributes:
        classes: ``{instance: class}``, instances in natural order (``cup_2`` before ``cup_10``).
        values: ``{instance: {column: values}}``, one value per successful repetition, in
            repetition order; a failed measurement is absent, never a 0.
    """

    classes: dict[str, str]
    values: dict[str, dict[str, list[float]]]

    @property
    def class_names(self) -> list[str]:
        return sorted(set(self.classes.values()))

    def repetitions(self) -> int:
        """The largest number of values any instance has in any column (0 when empty)."""
        return max((len(v) for cols in self.values.values() for v in cols.values()), default=0)

    def means(self) -> tuple[list[str], np.ndarray]:
        """Per-instance means over repetitions.

        Returns:
            ``(instances, X)`` with ``X`` of shape (n_instances, 8) in :data:`COLUMNS` order;
            NaN where an instance has no value in a column.
        """
        instances = list(self.classes)
        X = np.full((len(instances), len(COLUMNS)), np.nan)
        for r, instance in enumerate(instances):
            for c, column in enumerate(COLUMNS):
                values = self.values[instance].get(column)
                if values:
                    X[r, c] = float(np.mean(values))
        return instances, X


def physical_samples(store: Store) -> PhysicalSamples:
    """Read the physical values of ``store`` (failed measurements left out)."""
    by_instance: dict[str, dict[str, list[tuple[int, float]]]] = defaultdict(lambda: defaultdict(list))
    classes: dict[str, str] = {}
    for row in store.measurements():
        column = column_of(row.property, row.dimension)
        if column is None or row.value is None:
            continue
        classes[row.instance] = row.class_name
        by_instance[row.instance][column].append((row.repetition, row.value))
    ordered = sorted(classes, key=instance_sort_key)
    values = {i: {c: [v for _, v in sorted(pairs)] for c, pairs in by_instance[i].items()} for i in ordered}
    return PhysicalSamples({i: classes[i] for i in ordered}, values)
