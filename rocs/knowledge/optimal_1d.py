"""Exact k-means in one dimension: the partition of lowest inertia, by dynamic programming.

In one dimension the clusters of an optimal k-means partition are contiguous runs of the
sorted values, so the optimum is a choice of k - 1 boundaries, found exactly by dynamic
programming over the sorted values (Wang and Song, "Ckmeans.1d.dp: Optimal k-means
clustering in one dimension by dynamic programming", The R Journal 3(2), 2011):

    D[c][j] = min over i < j of D[c-1][i] + cost(i, j),

where ``D[c][j]`` is the least within-cluster sum of squares of the first ``j`` sorted
values in ``c`` clusters and ``cost(i, j)`` that of values ``i..j-1`` in one cluster, from
prefix sums in O(1). The optimal ``i`` does not decrease with ``j`` (the cost satisfies the
quadrangle inequality), so each layer is solved by divide and conquer in O(n log n): the
middle ``j`` of a range is solved by scanning its allowed ``i``, and that ``i`` bounds the
search on either side (compiled with numba; the first and the last layer are one numpy
pass each).

Ties and duplicates:
    - Identical values are never split: the dynamic programme runs over the distinct
      values weighted by their counts, so a duplicate cannot straddle a boundary (as in
      k-means, where identical points are always nearest to the same centroid).
    - Among boundaries of equal cost (to the last bit of the computed sums), the leftmost
      is kept at every step, so of several equally good partitions the one whose last
      cluster starts earliest wins, recursively. ``[0, 1, 2]`` in two clusters, where
      ``{0 | 1, 2}`` and ``{0, 1 | 2}`` both have inertia 0.5, gives ``{0 | 1, 2}``.
"""

from __future__ import annotations

import numpy as np
from numba import njit


def optimal_boundaries(values: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """The lowest-inertia partition of one-dimensional values into ``k`` clusters.

    Args:
        values: array of shape (n,), any order, finite.
        k: number of clusters, 1 <= k <= the number of distinct values.

    Returns:
        ``(distinct, counts, starts, inertia)``: the sorted distinct values (shape (m,)),
        how often each occurs (shape (m,)), the index into ``distinct`` where each cluster
        starts (shape (k,), ``starts[0] == 0``, increasing), and the partition's
        within-cluster sum of squares.
    """
    distinct, counts = np.unique(np.asarray(values, dtype=float), return_counts=True)
    m = len(distinct)
    if not 1 <= k <= m:
        raise ValueError(f"k must be between 1 and the number of distinct values ({m}), got {k}")
    weights = counts.astype(float)
    # Centred values: the prefix sums of squares then stay small, so the subtraction in the
    # cost loses fewer digits at 10^6 values.
    centred = distinct - np.average(distinct, weights=weights)
    cum_w = np.concatenate([[0.0], np.cumsum(weights)])
    cum_s = np.concatenate([[0.0], np.cumsum(weights * centred)])
    cum_q = np.concatenate([[0.0], np.cumsum(weights * centred * centred)])

    def cost(i: np.ndarray, j: np.ndarray) -> np.ndarray:
        """Sum of squared deviations of distinct values i..j-1 (weighted), for i < j."""
        return _segment_cost(cum_w[j] - cum_w[i], cum_s[j] - cum_s[i], cum_q[j] - cum_q[i])

    best = np.concatenate([[np.inf], cost(np.zeros(m, dtype=np.int64), np.arange(1, m + 1))])  # best[j] = D[1][j]
    split: list[np.ndarray] = []  # split[c-2][j]: where cluster c starts in the best D[c][j]
    for c in range(2, k + 1):
        if c == k:
            # Only D[k][m] is needed: one scan over the last cluster's possible starts.
            candidates = np.arange(k - 1, m)
            totals = best[candidates] + cost(candidates, np.full(len(candidates), m))
            layer_split = np.zeros(m + 1, dtype=np.int64)
            layer_split[m] = candidates[int(np.argmin(totals))]
            best_m = float(totals.min())
            split.append(layer_split)
            break
        best, layer_split = _layer(best, (cum_w, cum_s, cum_q), c, m)
        split.append(layer_split)
    else:
        best_m = float(best[m])
    starts = [0] * k
    j = m
    for c in range(k, 1, -1):
        j = int(split[c - 2][j])
        starts[c - 1] = j
    return distinct, counts, np.asarray(starts, dtype=np.int64), best_m


def _segment_cost(weight: np.ndarray, total: np.ndarray, squares: np.ndarray) -> np.ndarray:
    """Within-cluster sum of squares of segments from their weight, sum and sum of squares."""
    # Clipped at 0: a run of identical values can come out a rounding error below it.
    return np.maximum(squares - total * total / weight, 0.0)


@njit(cache=True)
def _layer_into(previous: np.ndarray, cum_w: np.ndarray, cum_s: np.ndarray, cum_q: np.ndarray, c: int, m: int,
                current: np.ndarray, argbest: np.ndarray) -> None:  # pragma: no cover - compiled
    # Depth first over the tasks (j range, allowed i range); the stack never holds more
    # than two tasks per halving, and there are at most 64 halvings of an int64 range.
    stack = np.empty((130, 4), dtype=np.int64)
    stack[0, 0], stack[0, 1], stack[0, 2], stack[0, 3] = c, m, c - 1, m - 1
    size = 1
    while size > 0:
        size -= 1
        j_lo, j_hi, i_lo, i_hi = stack[size, 0], stack[size, 1], stack[size, 2], stack[size, 3]
        mid = (j_lo + j_hi) // 2
        best = np.inf
        chosen = i_lo
        for i in range(i_lo, min(i_hi, mid - 1) + 1):
            weight = cum_w[mid] - cum_w[i]
            total = cum_s[mid] - cum_s[i]
            cost = (cum_q[mid] - cum_q[i]) - total * total / weight
            if cost < 0.0:  # a run of identical values can come out a rounding error below 0
                cost = 0.0
            cost += previous[i]
            if cost < best:  # strictly: of equal costs the leftmost start is kept
                best = cost
                chosen = i
        current[mid] = best
        argbest[mid] = chosen
        if mid + 1 <= j_hi:
            stack[size, 0], stack[size, 1], stack[size, 2], stack[size, 3] = mid + 1, j_hi, chosen, i_hi
            size += 1
        if mid - 1 >= j_lo:
            stack[size, 0], stack[size, 1], stack[size, 2], stack[size, 3] = j_lo, mid - 1, i_lo, chosen
            size += 1


def _layer(previous: np.ndarray, prefix: tuple[np.ndarray, np.ndarray, np.ndarray], c: int, m: int) -> tuple[np.ndarray, np.ndarray]:
    """D[c][j] for every j in c..m from D[c-1], by divide and conquer over j, and the
    cluster start that reaches each.

    The middle j of a range is solved by scanning the starts i allowed for it; that i bounds
    both halves. Compiled (numba): as numpy passes over every recursion level it took 3 s
    per layer at 10^6 values, scalar loops take a tenth of that.

    Args:
        previous: D[c-1], shape (m + 1,).
        prefix: cumulative weight, sum and sum of squares of the first j distinct values,
            each of shape (m + 1,).
    """
    current = np.full(m + 1, np.inf)
    argbest = np.zeros(m + 1, dtype=np.int64)
    _layer_into(previous, *prefix, c, m, current, argbest)
    return current, argbest
