"""The exact one-dimensional k-means: hand-computed cases, brute force, and k-means itself."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from sklearn.cluster import KMeans
from threadpoolctl import threadpool_limits

from rocs.knowledge import SubCategorizer
from rocs.knowledge.optimal_1d import optimal_boundaries


def brute_force(values: np.ndarray, k: int) -> float:
    """The least within-cluster sum of squares over every way to cut the distinct values."""
    distinct = np.unique(values)
    best = np.inf
    for cuts in itertools.combinations(range(1, len(distinct)), k - 1):
        bounds = [0, *cuts, len(distinct)]
        total = 0.0
        for lo, hi in zip(bounds, bounds[1:]):
            members = values[(values >= distinct[lo]) & (values <= distinct[hi - 1])]
            total += float(((members - members.mean()) ** 2).sum())
        best = min(best, total)
    return best


def clusters(values, k):
    distinct, _, starts, inertia = optimal_boundaries(np.asarray(values, dtype=float), k)
    bounds = [*starts.tolist(), len(distinct)]
    return [distinct[lo:hi].tolist() for lo, hi in zip(bounds, bounds[1:])], inertia


def test_two_obvious_groups():
    groups, inertia = clusters([10, 1, 11, 2], 2)
    assert groups == [[1, 2], [10, 11]]
    assert inertia == pytest.approx(1.0)  # 0.25 * 4


def test_three_groups_of_different_sizes():
    # {0, 1, 2}: 2, {10}: 0, {20, 22}: 2
    groups, inertia = clusters([0, 1, 2, 10, 20, 22], 3)
    assert groups == [[0, 1, 2], [10], [20, 22]]
    assert inertia == pytest.approx(4.0)


def test_a_tie_keeps_the_leftmost_boundary():
    # {0 | 1, 2} and {0, 1 | 2} both have inertia 0.5; the last cluster starts earliest
    groups, inertia = clusters([2, 0, 1], 2)
    assert groups == [[0], [1, 2]]
    assert inertia == pytest.approx(0.5)


def test_duplicates_are_never_split_and_weigh_by_their_count():
    # three 5s pull the centroid: {1} | {5, 5, 5, 6} costs 0.75, {1, 5, 5, 5} | {6} costs 12
    groups, inertia = clusters([5, 1, 5, 6, 5], 2)
    assert groups == [[1], [5, 6]]
    assert inertia == pytest.approx(0.75)
    distinct, counts, _, _ = optimal_boundaries(np.array([5, 1, 5, 6, 5.0]), 2)
    assert distinct.tolist() == [1, 5, 6] and counts.tolist() == [1, 3, 1]


def test_one_cluster_per_distinct_value_costs_nothing():
    groups, inertia = clusters([3, 3, 1, 2], 3)
    assert groups == [[1], [2], [3]] and inertia == 0.0


def test_more_clusters_than_distinct_values_is_refused():
    with pytest.raises(ValueError, match="number of distinct values"):
        optimal_boundaries(np.array([1.0, 1.0, 2.0]), 3)


def test_equals_brute_force_on_seeded_small_data():
    rng = np.random.default_rng(7)
    for _ in range(150):
        n = int(rng.integers(1, 11))
        # rounded, so that many draws hold duplicates
        values = np.round(rng.normal(0, 1, n) * rng.choice([1, 10]), 1)
        for k in range(1, len(np.unique(values)) + 1):
            _, _, starts, inertia = optimal_boundaries(values, k)
            assert len(starts) == k and starts[0] == 0 and (np.diff(starts) > 0).all()
            assert inertia == pytest.approx(brute_force(values, k), rel=1e-9, abs=1e-12), (values.tolist(), k)


@pytest.mark.parametrize("seed", range(6))
def test_never_worse_than_kmeans_restarts(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(20, 300))
    values = np.concatenate([rng.normal(c, s, n) for c, s in zip(rng.uniform(0, 10, 3), rng.uniform(0.1, 2, 3))])
    for k in (2, 4, 7):
        _, _, _, exact = optimal_boundaries(values, k)
        # one thread: OpenMP threads on a shared 2-core machine make tiny runs crawl
        with threadpool_limits(limits=1):
            km = KMeans(n_clusters=k, n_init=10, random_state=seed).fit(values[:, None])
        assert exact <= km.inertia_ * (1 + 1e-9)


def test_subcategorizer_exact_labels_are_ordered_and_match_transform():
    rng = np.random.default_rng(3)
    values = np.concatenate([rng.normal(5, 0.1, 40), rng.normal(0, 0.1, 30), rng.normal(9, 0.1, 20)])
    model = SubCategorizer(3, method="exact_1d").fit(values)
    assert model.method_ == "exact_1d" and model.k_ == 3
    assert np.all(np.diff(model.centroids_[:, 0]) > 0)
    assert np.bincount(model.labels_).tolist() == [30, 40, 20]
    assert model.transform(values).tolist() == model.labels_.tolist()
    _, _, _, best = optimal_boundaries(values, 3)
    assert model.inertia_ == pytest.approx(best, rel=1e-9)


def test_auto_is_exact_in_one_dimension_and_kmeans_in_several():
    X = np.random.default_rng(0).random((60, 2))
    assert SubCategorizer(3).fit(X[:, :1]).method_ == "exact_1d"
    assert SubCategorizer(3, n_init=2).fit(X).method_ == "kmeans"
    assert SubCategorizer(3, n_init=2, method="kmeans").fit(X[:, :1]).method_ == "kmeans"


def test_bad_methods_are_refused():
    X = np.zeros((4, 2))
    with pytest.raises(ValueError, match="exact_1d needs one-dimensional values, got 2"):
        SubCategorizer(2, method="exact_1d").fit(X)
    with pytest.raises(ValueError, match="unknown method 'fastest'"):
        SubCategorizer(2, method="fastest").fit(X[:, 0])


def test_sampled_restarts_are_seeded_and_find_well_separated_groups():
    rng = np.random.default_rng(5)
    centres = np.array([[0, 0], [5, 0], [0, 5], [5, 5]])
    X = np.concatenate([c + rng.normal(0, 0.3, (500, 2)) for c in centres])
    full = SubCategorizer(4, n_init=10, restart_sample=None).fit(X)
    a = SubCategorizer(4, n_init=10, restart_sample=200, seed=1).fit(X)
    b = SubCategorizer(4, n_init=10, restart_sample=200, seed=1).fit(X)
    assert a.labels_.tolist() == b.labels_.tolist() and a.inertia_ == b.inertia_
    assert a.labels_.tolist() == full.labels_.tolist()
    assert a.inertia_ == pytest.approx(full.inertia_, rel=1e-12)
