"""The default restarts find the lowest-inertia partition of the real data.

For one-dimensional properties the optimum is computed exactly (k-means in 1-D has
contiguous clusters, so dynamic programming over sorted values finds it); for the others,
the partition must not change when k-means gets ten times the restarts and other seeds.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocs.knowledge import SubCategorizer, instance_values
from rocs.store import Store


def optimal_1d_inertia(values: np.ndarray, k: int) -> float:
    x = np.sort(values)
    n = len(x)
    s1 = np.concatenate([[0.0], np.cumsum(x)])
    s2 = np.concatenate([[0.0], np.cumsum(x * x)])

    def cost(i: int, j: int) -> float:  # sum of squared deviations of x[i:j]
        m = j - i
        return s2[j] - s2[i] - (s1[j] - s1[i]) ** 2 / m

    best = np.full((k + 1, n + 1), np.inf)
    best[0, 0] = 0.0
    for c in range(1, k + 1):
        for j in range(c, n + 1):
            best[c, j] = min(best[c - 1, i] + cost(i, j) for i in range(c - 1, j))
    return float(best[k, n])


@pytest.fixture(scope="module")
def real_tables(real_run):
    with Store(real_run) as store:
        return instance_values(store)[1]


@pytest.mark.parametrize("prop", ["flatness", "hollowness", "heaviness", "rigidity", "roughness"])
def test_one_dimensional_partitions_are_optimal(real_tables, prop):
    values = real_tables[prop].values
    model = SubCategorizer(4, seed=0, n_init=100).fit(values)
    assert model.inertia_ == pytest.approx(optimal_1d_inertia(values[:, 0], 4), rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("prop", ["size", "containment", "support", "movability", "blockage"])
def test_multidimensional_partitions_are_stable_under_more_restarts(real_tables, prop):
    values = real_tables[prop].values
    default = SubCategorizer(4, seed=0, n_init=100).fit(values)
    thorough = SubCategorizer(4, seed=12345, n_init=1000).fit(values)
    assert default.inertia_ == pytest.approx(thorough.inertia_, rel=1e-9)
    assert default.labels_.tolist() == thorough.labels_.tolist()
