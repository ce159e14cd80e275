"""Property semantics (paper section 4.3, the pyramid figure): k-means for k = 2..11 over
one property set, each concept described by the classes of the instances it gathers.

The clustering is the knowledge generator's own :class:`~rocs.knowledge.SubCategorizer`
with its restarts and scaling, and concepts in a row are ordered as qualities are: when the
evaluation seed is the knowledge seed (both 0 by default), the row k = 4 of a functional
property is the default knowledge base's partition of it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.evaluation.samples import PhysicalSamples
from rocs.evaluation.table import Table
from rocs.knowledge import subcategorizer
from rocs.knowledge.generation import PropertyTable

# The paper's five panels: the four functional properties and all physical ones together.
PROPERTY_SETS: tuple[str, ...] = ("containment", "support", "movability", "blockage", "physical")


@dataclass(frozen=True)
class Pyramid:
    """The partitions of one property set for each k.

    Attributes:
        property_set: ``"containment"`` … ``"physical"``.
        instances: the clustered instances, shape (n,).
        classes: their classes, shape (n,).
        levels: ``{k: labels}``, labels of shape (n,), concept indices ordered as qualities.
    """

    property_set: str
    instances: tuple[str, ...]
    classes: tuple[str, ...]
    levels: dict[int, np.ndarray]

    def concept_counts(self, k: int, class_names: list[str]) -> np.ndarray:
        """Counts of shape (k_made, len(class_names)): instances of each class in each concept."""
        labels = self.levels[k]
        counts = np.zeros((int(labels.max()) + 1, len(class_names)), dtype=int)
        col = {c: j for j, c in enumerate(class_names)}
        for label, cls in zip(labels, self.classes):
            counts[label, col[cls]] += 1
        return counts


def set_values(property_set: str, samples: PhysicalSamples, tables: dict[str, PropertyTable]) -> tuple[list[str], np.ndarray]:
    """The per-instance vectors clustered for a property set.

    ``physical`` is the eight physical columns (instances missing any are left out); a
    functional set is the knowledge generator's per-instance table of that property.
    """
    if property_set == "physical":
        instances, X = samples.means()
        keep = ~np.isnan(X).any(axis=1)
        return [i for i, k in zip(instances, keep) if k], X[keep]
    if property_set not in tables:
        raise RocsError(f"no values for {property_set!r}; the run has {', '.join(sorted(tables)) or 'none'}")
    table = tables[property_set]
    return list(table.instances), table.values


def pyramid(property_set: str, instances: list[str], X: np.ndarray, classes: dict[str, str], ks: list[int], knowledge: KnowledgeConfig, seed: int) -> Pyramid:
    """Cluster ``X`` (shape (n, d)) for each k in ``ks``.

    A k above the number of distinct vectors makes as many concepts as there are vectors
    (the sub-categorizer's rule), so the row has fewer pies than k.
    """
    if len(instances) < 2:
        raise RocsError(f"{property_set}: {len(instances)} instance(s), nothing to partition")
    levels = {}
    for k in ks:
        levels[k] = subcategorizer(knowledge, k, seed=seed).fit(X).labels_
    return Pyramid(property_set, tuple(instances), tuple(classes[i] for i in instances), levels)


def pyramids(samples: PhysicalSamples, tables: dict[str, PropertyTable], classes: dict[str, str], ks: list[int], knowledge: KnowledgeConfig, seed: int) -> dict[str, Pyramid]:
    """A pyramid for every property set the run has values for.

    Args:
        classes: ``{instance: class}`` of every instance in ``samples`` or ``tables``.
    """
    out = {}
    for name in PROPERTY_SETS:
        if name != "physical" and name not in tables:
            continue
        instances, X = set_values(name, samples, tables)
        if len(instances) >= 2:
            out[name] = pyramid(name, instances, X, classes, ks, knowledge, seed)
    return out


def semantics_table(pyramids_: dict[str, Pyramid], class_names: list[str]) -> Table:
    """Long table: one row per property set, k and concept; one column per class (counts)."""
    rows, body = [], []
    for name, p in pyramids_.items():
        for k in p.levels:
            for concept, counts in enumerate(p.concept_counts(k, class_names)):
                rows.append(f"{name} k={k} concept {concept}")
                body.append(counts)
    return Table("semantics", "Instances of each class in each concept of the semantics pyramids", "set k concept", tuple(rows), tuple(class_names), np.array(body, dtype=float), digits=0)


__all__ = ["PROPERTY_SETS", "Pyramid", "pyramid", "pyramids", "semantics_table", "set_values"]
