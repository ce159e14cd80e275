"""The default restarts find the lowest-inertia partition of the real data.

For one-dimensional properties the optimum is computed exactly (k-means in 1-D has
contiguous clusters, so dynamic programming over sorted values finds it); for the others,
the partition must not change when k-means gets ten times the restarts and other seeds.
The knowledge generator's exact 1-D method therefore reproduces the published KB: the same
labels, the same centroid bytes, the same stored knowledge as 100 k-means restarts.
"""

from __future__ import annotations

import numpy as np
import pytest

from rocs.config import KnowledgeConfig
from rocs.dataset import import_rocs
from rocs.knowledge import SubCategorizer, build_kb, instance_values
from rocs.store import Store

from rocs_testing import REAL_DATASET

ONE_DIMENSIONAL = ["flatness", "hollowness", "heaviness", "rigidity", "roughness"]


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


@pytest.mark.parametrize("prop", ONE_DIMENSIONAL)
def test_one_dimensional_partitions_are_optimal(real_tables, prop):
    values = real_tables[prop].values
    model = SubCategorizer(4, seed=0, n_init=100, method="kmeans").fit(values)
    assert model.inertia_ == pytest.approx(optimal_1d_inertia(values[:, 0], 4), rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("prop", ONE_DIMENSIONAL)
@pytest.mark.parametrize("k", [2, 4, 6])
def test_exact_partition_is_what_kmeans_restarts_give(real_tables, prop, k):
    values = real_tables[prop].values
    restarts = SubCategorizer(k, seed=0, n_init=100, method="kmeans").fit(values)
    exact = SubCategorizer(k, seed=0, n_init=100, method="exact_1d").fit(values)
    assert exact.labels_.tolist() == restarts.labels_.tolist()
    assert exact.centroids_.tobytes() == restarts.centroids_.tobytes()
    assert exact.inertia_ == restarts.inertia_


def test_the_real_kb_is_the_same_with_exact_1d_as_with_restarts(real_run, tmp_path):
    # real_run is built with the defaults (method auto); this one with restarts everywhere
    with Store(tmp_path / "restarts", create=True) as store:
        import_rocs(REAL_DATASET, store, config_json={}, config_hash="restarts")
        build_kb(store, KnowledgeConfig(method="kmeans"))
        restarts = _knowledge(store)
    with Store(real_run) as store:
        assert store.runs("build-kb")[-1].details["parameters"]["method"] == "auto"
        assert _knowledge(store) == restarts


def _knowledge(store: Store):
    """What a build stored, without the id of the run that stored it."""
    qualities = [(q.label, q.property, q.idx, q.centroid) for q in store.qualities()]
    return qualities, store.holds(), store.memberships()


@pytest.mark.parametrize("prop", ["size", "containment", "support", "movability", "blockage"])
def test_multidimensional_partitions_are_stable_under_more_restarts(real_tables, prop):
    values = real_tables[prop].values
    default = SubCategorizer(4, seed=0, n_init=100).fit(values)
    thorough = SubCategorizer(4, seed=12345, n_init=1000).fit(values)
    assert default.inertia_ == pytest.approx(thorough.inertia_, rel=1e-9)
    assert default.labels_.tolist() == thorough.labels_.tolist()
