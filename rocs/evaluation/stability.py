"""Extraction stability (paper section 4.2.1, Table 2): how much repetitions of one instance vary.

For each instance and column, the sample variance (n - 1) of its repetitions; per class
and column, the mean of its instances' variances; ``class_mean`` is a row's mean over the
eight columns and the last row ``prop_mean`` the mean over the classes, as in Table 2.
"""

from __future__ import annotations

import numpy as np

from rocs.core.errors import RocsError
from rocs.evaluation.samples import COLUMNS, PhysicalSamples
from rocs.evaluation.table import Table

MEAN_ROW = "prop_mean"
MEAN_COLUMN = "class_mean"


def instance_variances(samples: PhysicalSamples) -> tuple[list[str], np.ndarray]:
    """Sample variance over repetitions of every instance and column.

    Returns:
        ``(instances, V)`` with ``V`` of shape (n_instances, 8) in :data:`COLUMNS` order;
        NaN where an instance has fewer than two values in a column (no variance to take).
    """
    instances = list(samples.classes)
    V = np.full((len(instances), len(COLUMNS)), np.nan)
    for r, instance in enumerate(instances):
        for c, column in enumerate(COLUMNS):
            values = samples.values[instance].get(column, [])
            if len(values) >= 2:
                # Identical repetitions (a 1 g scale) vary by exactly 0, not by the 1e-32 of
                # a mean that binary floats cannot hold exactly.
                V[r, c] = 0.0 if min(values) == max(values) else float(np.var(values, ddof=1))
    return instances, V


def stability_table(samples: PhysicalSamples) -> Table:
    """The paper's Table 2 for ``samples``: mean variance per class and column.

    Raises:
        RocsError: when no instance has two repetitions of anything.
    """
    instances, V = instance_variances(samples)
    if np.isnan(V).all():
        raise RocsError("no instance has two or more repetitions of a physical property; stability needs repetitions")
    classes = samples.class_names
    of_class = np.array([samples.classes[i] for i in instances])
    rows = []
    for cls in classes:
        block = V[of_class == cls]
        rows.append([_nanmean(block[:, c]) for c in range(len(COLUMNS))])
    body = np.array(rows)
    body = np.column_stack([body, [_nanmean(r) for r in body]])
    prop_mean = np.array([_nanmean(body[:, c]) for c in range(body.shape[1])])
    values = np.vstack([body, prop_mean])
    return Table(
        name="stability",
        title="Mean variance (sample variance, n - 1) of repetitions per class and physical property",
        index="class",
        rows=(*classes, MEAN_ROW),
        columns=(*COLUMNS, MEAN_COLUMN),
        values=values,
        digits=5,
    )


def _nanmean(x: np.ndarray) -> float:
    x = np.asarray(x, dtype=float)
    x = x[~np.isnan(x)]
    return float(x.mean()) if len(x) else float("nan")
