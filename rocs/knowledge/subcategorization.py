"""Sub-categorization: k-means turns a property's numbers into robot-centric symbols.

:class:`SubCategorizer` behaves like a scikit-learn estimator: ``fit`` learns the
centroids and the label order, ``transform`` maps new values to quality indices, so a
new object can be attributed without re-clustering.

How the partition is found (``method``):

- one-dimensional values: the exact optimum by dynamic programming
  (:mod:`rocs.knowledge.optimal_1d`), the partition that k-means restarts look for;
- several dimensions: k-means with ``n_init`` restarts, the lowest inertia kept. Above
  ``restart_sample`` rows the restarts run on three seeded samples of that many rows and
  the best of each is refined by Lloyd iterations on every row, the lowest inertia kept,
  because each restart costs a pass over all rows per iteration and 100 of them on 10^6
  rows took minutes per property.

Either way the last step is scikit-learn's Lloyd iteration on all rows from the found
centroids, so centroids, labels and inertia are computed by the same arithmetic whichever
search found the partition (on the real dataset: the same bytes as 100 restarts).
"""

from __future__ import annotations

import numpy as np
from sklearn.cluster import KMeans
from threadpoolctl import threadpool_limits

from rocs.knowledge.optimal_1d import optimal_boundaries

METHODS = ("auto", "kmeans", "exact_1d")
# Sampled restarts: the restarts are shared among this many independent samples, and the
# best partition of each is refined on all rows. Two local optima whose inertia differs by
# 1e-4 can swap places on one sample (movability at 10^5 generated instances); the best of
# three refinements matched or beat 100 restarts on all rows there
# (benchmarks/bench_knowledge.py --quality).
SAMPLES = 3
# Rows whose distinct count is checked before the whole array is: k is capped by the
# number of distinct rows, and np.unique over 10^6 rows costs a second per property.
_DISTINCT_HEAD = 4096


class SubCategorizer:
    """Cluster one property's per-instance values into ``k`` ordered qualities.

    Qualities are numbered from 0 by their centroid's mean in the clustered (possibly
    scaled) space, ties broken by comparing centroids lexicographically, so that labels
    do not depend on k-means' arbitrary cluster numbering.

    Args:
        k: number of qualities wanted; fewer are made when there are fewer distinct values.
        seed: seed of the k-means initialisation (and of the restart sample).
        n_init: k-means restarts; the partition of lowest inertia is kept.
        scaling: ``"none"``, ``"standard"`` (zero mean, unit variance per dimension) or
            ``"minmax"`` (each dimension to [0, 1]).
        method: ``"auto"`` (exact for one dimension, k-means otherwise), ``"kmeans"``
            (restarts whatever the dimension) or ``"exact_1d"`` (one dimension only).
        restart_sample: above this many rows, k-means restarts run on a seeded sample of
            this many rows before the refinement on all rows; ``None`` never samples.

    Attributes:
        centroids_: array of shape (k_, d), centroids in the original units, in label order.
        labels_: array of shape (n,), the quality index of each fitted row.
        k_: the number of qualities actually made.
        inertia_: k-means inertia of the kept partition (in the clustered space).
        method_: the method that found the partition, ``"kmeans"`` or ``"exact_1d"``.
    """

    def __init__(self, k: int = 4, *, seed: int = 0, n_init: int = 100, scaling: str = "none", method: str = "auto",
                 restart_sample: int | None = 20_000):
        self.k = k
        self.seed = seed
        self.n_init = n_init
        self.scaling = scaling
        self.method = method
        self.restart_sample = restart_sample

    def _fit_scaler(self, X: np.ndarray) -> None:
        if self.scaling == "standard":
            self.offset_ = X.mean(axis=0)
            scale = X.std(axis=0)
        elif self.scaling == "minmax":
            self.offset_ = X.min(axis=0)
            scale = X.max(axis=0) - self.offset_
        elif self.scaling == "none":
            self.offset_ = np.zeros(X.shape[1])
            scale = np.ones(X.shape[1])
        else:
            raise ValueError(f"unknown scaling {self.scaling!r}; expected none, standard or minmax")
        # A constant dimension carries no information; leave it unscaled instead of dividing by 0.
        self.scale_ = np.where(scale > 0, scale, 1.0)

    def _scaled(self, X: np.ndarray) -> np.ndarray:
        return (X - self.offset_) / self.scale_

    def fit(self, X: np.ndarray) -> "SubCategorizer":
        """Learn centroids from ``X`` of shape (n, d), one row per instance."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[:, None]
        if len(X) == 0:
            raise ValueError("cannot sub-categorize an empty set of values")
        if self.method not in METHODS:
            raise ValueError(f"unknown method {self.method!r}; expected one of {', '.join(METHODS)}")
        if self.method == "exact_1d" and X.shape[1] != 1:
            raise ValueError(f"method exact_1d needs one-dimensional values, got {X.shape[1]} dimensions")
        self._fit_scaler(X)
        Z = self._scaled(X)
        k = min(self.k, _distinct_rows_up_to(Z, self.k))
        exact = self.method == "exact_1d" or (self.method == "auto" and Z.shape[1] == 1)
        # One thread: k-means here is many tiny runs, and OpenMP threads competing with
        # other work on a 2-core machine made them 10-70x slower (benchmarks/bench_knowledge.py).
        with threadpool_limits(limits=1):
            if exact:
                km = _refine(Z, _optimal_1d_centers(Z[:, 0], k))
            elif self.restart_sample is not None and len(Z) > self.restart_sample:
                km = _sampled_restarts(Z, k, self.n_init, self.restart_sample, self.seed)
            else:
                km = KMeans(n_clusters=k, n_init=self.n_init, random_state=self.seed, algorithm="lloyd").fit(Z)
        centers = km.cluster_centers_
        order = sorted(range(k), key=lambda c: (float(centers[c].mean()), tuple(centers[c])))
        rank = np.empty(k, dtype=int)
        rank[order] = np.arange(k)
        self.k_ = k
        self.method_ = "exact_1d" if exact else "kmeans"
        self.labels_ = rank[km.labels_]
        self.centers_scaled_ = centers[order]
        self.centroids_ = self.centers_scaled_ * self.scale_ + self.offset_
        self.inertia_ = float(km.inertia_)
        return self

    def transform(self, X: np.ndarray) -> np.ndarray:
        """The quality index of each row of ``X`` (shape (n, d)): its nearest centroid."""
        X = np.asarray(X, dtype=float)
        if X.ndim == 1:
            X = X[:, None]
        Z = self._scaled(X)
        distances = ((Z[:, None, :] - self.centers_scaled_[None, :, :]) ** 2).sum(axis=2)
        return distances.argmin(axis=1)

    def fit_transform(self, X: np.ndarray) -> np.ndarray:
        return self.fit(X).labels_

    def fit_record(self) -> dict:
        """What :meth:`from_fit` needs to transform as this fitted model does (the store's
        ``quality_fits`` row, without the property)."""
        return {
            "scaling": self.scaling,
            "offset": [float(x) for x in self.offset_],
            "scale": [float(x) for x in self.scale_],
            "centers": [[float(x) for x in c] for c in self.centers_scaled_],
        }

    @classmethod
    def from_fit(cls, record: dict) -> "SubCategorizer":
        """A fitted model back from :meth:`fit_record`: it transforms new values exactly as
        the model that was fitted (no re-clustering)."""
        model = cls(len(record["centers"]), scaling=record["scaling"])
        model.offset_ = np.asarray(record["offset"], dtype=float)
        model.scale_ = np.asarray(record["scale"], dtype=float)
        model.centers_scaled_ = np.asarray(record["centers"], dtype=float)
        model.centroids_ = model.centers_scaled_ * model.scale_ + model.offset_
        model.k_ = len(model.centers_scaled_)
        return model

def _distinct_rows_up_to(Z: np.ndarray, k: int) -> int:
    """The number of distinct rows of ``Z`` (shape (n, d)) when below ``k``, else ``k``."""
    found = len(np.unique(Z[:_DISTINCT_HEAD], axis=0))
    if found < k and len(Z) > _DISTINCT_HEAD:
        found = len(np.unique(Z, axis=0))
    return min(found, k)


def _optimal_1d_centers(values: np.ndarray, k: int) -> np.ndarray:
    """The centroids of the lowest-inertia partition of ``values`` (shape (n,)), shape (k, 1)."""
    distinct, counts, starts, _ = optimal_boundaries(values, k)
    sums = np.add.reduceat(distinct * counts, starts)
    return (sums / np.add.reduceat(counts, starts))[:, None]


def _sampled_restarts(Z: np.ndarray, k: int, n_init: int, size: int, seed: int) -> KMeans:
    """k-means restarts on :data:`SAMPLES` seeded samples of ``size`` rows of ``Z`` (shape
    (n, d)), ``n_init`` in all; each sample's best refined on all rows, the lowest inertia kept."""
    rng = np.random.default_rng(seed)
    refined = []
    for part in range(SAMPLES):
        rows = np.sort(rng.choice(len(Z), size, replace=False))
        restarts = max(1, (n_init + SAMPLES - 1 - part) // SAMPLES)
        best = KMeans(n_clusters=k, n_init=restarts, random_state=seed + part, algorithm="lloyd").fit(Z[rows])
        refined.append(_refine(Z, best.cluster_centers_))
    return min(refined, key=lambda km: km.inertia_)


def _refine(Z: np.ndarray, centers: np.ndarray) -> KMeans:
    """Lloyd iterations on all of ``Z`` from ``centers`` (shape (k, d)) until they settle."""
    return KMeans(n_clusters=len(centers), init=centers, n_init=1, algorithm="lloyd").fit(Z)
