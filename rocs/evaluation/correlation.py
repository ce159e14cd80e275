"""Property correlation (paper section 4.2.3, Table 3): Pearson's r among the eight
physical columns, over the per-instance means of the repetitions."""

from __future__ import annotations

import numpy as np

from rocs.core.errors import RocsError
from rocs.evaluation.samples import COLUMNS, PhysicalSamples
from rocs.evaluation.table import Table


def pearson(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson's r of two equally long vectors; NaN when either is constant."""
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    dx, dy = x - x.mean(), y - y.mean()
    denominator = np.sqrt((dx * dx).sum() * (dy * dy).sum())
    return float((dx * dy).sum() / denominator) if denominator > 0 else float("nan")


def correlation_table(samples: PhysicalSamples) -> Table:
    """The square Pearson matrix of the per-instance means.

    Each pair uses the instances that have both columns (a failed measurement drops the
    instance from the pairs it is in, not from the whole table). A constant column, as
    heaviness is when every object weighs the same, has no correlation: NaN.

    Raises:
        RocsError: when fewer than three instances have values.
    """
    _, X = samples.means()
    if len(X) < 3:
        raise RocsError(f"Pearson correlation needs at least 3 instances, the run has {len(X)}")
    n = len(COLUMNS)
    R = np.full((n, n), np.nan)
    for a in range(n):
        for b in range(n):
            both = ~np.isnan(X[:, a]) & ~np.isnan(X[:, b])
            if both.sum() >= 3:
                R[a, b] = pearson(X[both, a], X[both, b])
    return Table(
        name="correlation",
        title="Pearson correlation of the per-instance means of the physical properties",
        index="property",
        rows=COLUMNS,
        columns=COLUMNS,
        values=R,
        digits=2,
    )
