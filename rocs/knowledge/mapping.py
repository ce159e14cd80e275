"""Maps between two robots' measurement spaces, one monotone map per property dimension.

Fitted by :func:`rocs.knowledge.transfer.fit_mapping` on the objects both robots measured
(why isotonic: :mod:`rocs.knowledge.transfer`); stored with a transfer's knowledge
(:func:`stored_mapping`), so that objects the measuring robot meets later are attributed in
the same terms (:mod:`rocs.knowledge.attribution`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.core.errors import RocsError
from rocs.store import Store

ISOTONIC = "isotonic"
LINEAR = "linear"
IDENTITY = "identity"
# Per dimension, the one of identity, line and isotonic map that predicts the shared objects
# best when each is left out in turn (leave-one-out squared error in the source's units).
AUTO = "auto"
METHODS = (ISOTONIC, LINEAR, AUTO)


@dataclass(frozen=True)
class DimensionMap:
    """A monotone map of one dimension from the target robot's values into the source's.

    Attributes:
        property: the property.
        dimension: the dimension of the property's value vector.
        method: ``"isotonic"`` (knots, linear between them, clipped outside),
            ``"linear"`` (``knots_y = (intercept, slope)``, no clipping) or ``"identity"``
            (the values as they are).
        knots_x: for isotonic, the target robot's values at the knots, increasing.
        knots_y: for isotonic, the source robot's values there (non-decreasing); for
            linear, ``(intercept, slope)``.
        n: the number of shared objects it was fitted on.
    """

    property: str
    dimension: str
    method: str
    knots_x: tuple[float, ...]
    knots_y: tuple[float, ...]
    n: int

    def apply(self, values: np.ndarray) -> np.ndarray:
        """The source robot's value for each target value, shape as ``values``."""
        values = np.asarray(values, dtype=float)
        if self.method == IDENTITY:
            return values.copy()
        if self.method == LINEAR:
            intercept, slope = self.knots_y
            return intercept + slope * values
        return np.interp(values, self.knots_x, self.knots_y)

    def to_json(self) -> dict:
        return {"property": self.property, "dimension": self.dimension, "method": self.method,
                "knots_x": list(self.knots_x), "knots_y": list(self.knots_y), "n": self.n}

    @classmethod
    def from_json(cls, data: dict) -> "DimensionMap":
        return cls(data["property"], data["dimension"], data["method"], tuple(data["knots_x"]), tuple(data["knots_y"]), int(data["n"]))


def fit_dimension(prop: str, dimension: str, x: np.ndarray, y: np.ndarray, method: str = ISOTONIC) -> DimensionMap:
    """Fit one dimension's map on paired values.

    Args:
        x: the target robot's per-instance values of the shared objects, shape (n,).
        y: the source robot's values of the same objects, shape (n,).
        method: ``"isotonic"``, ``"linear"`` or ``"auto"`` (the best of identity, line and
            isotonic map by leave-one-out squared error; with fewer than three objects the
            isotonic map).
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if method == AUTO:
        return _chosen_by_leave_one_out(prop, dimension, x, y)
    if method == LINEAR:
        if len(np.unique(x)) < 2:
            # One distinct value has no slope: map it to the mean of what A measured there.
            return DimensionMap(prop, dimension, LINEAR, (), (float(y.mean()), 0.0), len(x))
        slope, intercept = np.polyfit(x, y, 1)
        return DimensionMap(prop, dimension, LINEAR, (), (float(intercept), float(slope)), len(x))
    if method != ISOTONIC:
        raise RocsError(f"unknown mapping method {method!r}; expected one of {', '.join(METHODS)}")
    from sklearn.isotonic import IsotonicRegression

    model = IsotonicRegression(increasing=True, out_of_bounds="clip").fit(x, y)
    return DimensionMap(prop, dimension, ISOTONIC, tuple(float(v) for v in model.X_thresholds_), tuple(float(v) for v in model.y_thresholds_), len(x))


def _chosen_by_leave_one_out(prop: str, dimension: str, x: np.ndarray, y: np.ndarray) -> DimensionMap:
    if len(x) < 3:
        return fit_dimension(prop, dimension, x, y, ISOTONIC)
    errors = {IDENTITY: float(np.mean((x - y) ** 2))}
    for method in (LINEAR, ISOTONIC):
        keep = np.ones(len(x), dtype=bool)
        squared = []
        for k in range(len(x)):
            keep[k] = False
            squared.append((fit_dimension(prop, dimension, x[keep], y[keep], method).apply(x[k : k + 1])[0] - y[k]) ** 2)
            keep[k] = True
        errors[method] = float(np.mean(squared))
    # Ties go to the simpler map: identity, then the line.
    best = min((IDENTITY, LINEAR, ISOTONIC), key=lambda m: errors[m])
    if best == IDENTITY:
        return DimensionMap(prop, dimension, IDENTITY, (), (), len(x))
    return fit_dimension(prop, dimension, x, y, best)


@dataclass(frozen=True)
class Mapping:
    """Per property, one :class:`DimensionMap` per dimension, in the property's order.

    Attributes:
        method: how the maps were fitted.
        shared: the shared objects the maps were fitted on, sorted.
        maps: ``{property: (DimensionMap, ...)}``.
    """

    method: str
    shared: tuple[str, ...]
    maps: dict[str, tuple[DimensionMap, ...]]

    def apply(self, prop: str, values: np.ndarray) -> np.ndarray:
        """Map rows of the target's values of ``prop`` (shape (n, d)) into the source's space."""
        values = np.asarray(values, dtype=float)
        return np.column_stack([m.apply(values[:, j]) for j, m in enumerate(self.maps[prop])])

    def to_json(self) -> dict:
        return {"method": self.method, "shared": list(self.shared),
                "maps": {p: [m.to_json() for m in ms] for p, ms in self.maps.items()}}

    @classmethod
    def from_json(cls, data: dict) -> "Mapping":
        return cls(data["method"], tuple(data["shared"]), {p: tuple(DimensionMap.from_json(m) for m in ms) for p, ms in data["maps"].items()})


def stored_mapping(store: Store) -> Mapping:
    """The map of the last transfer written into ``store``.

    Raises:
        RocsError: when no transfer was written there.
    """
    runs = store.runs("transfer")
    if not runs:
        raise RocsError(f"{store.location}: no transfer stored here (run `rocs transfer` first)")
    return Mapping.from_json(runs[-1].details["mapping"])


__all__ = ["AUTO", "IDENTITY", "ISOTONIC", "LINEAR", "METHODS", "DimensionMap", "Mapping", "fit_dimension", "stored_mapping"]
