"""Knowledge generation (paper section 3): sub-categorization, attribution, conceptualization.

Reads measured values from a store, aggregates an instance's repetitions, composes the
functional properties, clusters each property, and writes qualities, ``holds`` and
memberships back in one transaction.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.dataset import instance_sort_key
from rocs.core.errors import RocsError
from rocs.knowledge.kb import KnowledgeBase, load_kb
from rocs.knowledge.subcategorization import SubCategorizer
from rocs.properties import KNOWLEDGE, PHYSICAL, compose
from rocs.store import Store


@dataclass(frozen=True)
class PropertyTable:
    """Per-instance values of one property.

    Attributes:
        property: the property name.
        instances: instance names, shape (n,).
        values: array of shape (n, d), in the property's dimension order.
    """

    property: str
    instances: list[str]
    values: np.ndarray


def instance_values(store: Store, aggregation: str = "mean") -> tuple[dict[str, str], dict[str, PropertyTable]]:
    """Aggregate every instance's repetitions into one value per property.

    Failed measurements are left out of the aggregate. Functional properties take the
    source's functional values where they were stored (an import of functional files),
    and are composed from the aggregated physical values otherwise; composition is linear
    per dimension, so composing aggregates equals aggregating compositions.

    Returns:
        ``({instance: class}, {property: PropertyTable})``.
    """
    reduce = {"mean": np.mean, "median": np.median}[aggregation]
    samples: dict[str, dict[str, dict[str, list[float]]]] = defaultdict(lambda: defaultdict(lambda: defaultdict(list)))
    classes: dict[str, str] = {}
    for row in store.measurements():
        if row.value is None:
            continue
        classes[row.instance] = row.class_name
        samples[row.instance][row.property][row.dimension].append(row.value)
    instances = sorted(samples, key=instance_sort_key)
    aggregated = {
        i: {p: {d: float(reduce(v)) for d, v in dims.items()} for p, dims in samples[i].items()}
        for i in instances
    }
    tables: dict[str, PropertyTable] = {}
    # The absolute extensions are measured like physical properties; a store without them
    # (the published dataset) gives the ten tables alone.
    for prop in KNOWLEDGE.values():
        names, rows = [], []
        for i in instances:
            stored = aggregated[i].get(prop.name, {})
            if len(stored) == len(prop.dimensions):
                vector = [stored[d] for d in prop.dimensions]
            elif prop.composition:
                vector = compose(prop, {p: aggregated[i][p] for p in PHYSICAL if p in aggregated[i]})
            else:
                vector = None
            if vector is not None:
                names.append(i)
                rows.append(vector)
        if names:
            tables[prop.name] = PropertyTable(prop.name, names, np.asarray(rows, dtype=float))
    return {i: classes[i] for i in instances}, tables


def subcategorizer(config: KnowledgeConfig, k: int, *, seed: int | None = None) -> SubCategorizer:
    """The sub-categorizer the configuration asks for, making ``k`` qualities (seed: the config's unless given)."""
    return SubCategorizer(k, seed=config.seed if seed is None else seed, n_init=config.n_init, scaling=config.scaling,
                          method=config.method, restart_sample=config.restart_sample)


def generate_with_fits(classes: dict[str, str], tables: dict[str, PropertyTable], config: KnowledgeConfig, k: int | None = None):
    """Cluster each property and derive holds, memberships and the fits (no store involved).

    Args:
        classes: ``{instance: class}``.
        tables: per-instance values per property, from :func:`instance_values`.
        config: knowledge-generation parameters.
        k: when given, the number of qualities for every property (overrides the config).

    Returns:
        ``(qualities, holds, memberships, fits)`` as lists of store rows.
    """
    qualities, holds, memberships, fits = [], [], [], []
    for prop_name in KNOWLEDGE:
        table = tables.get(prop_name)
        if table is None:
            continue
        model = subcategorizer(config, k or config.k_for(prop_name)).fit(table.values)
        labels = [f"{prop_name}_{i}" for i in range(model.k_)]
        fits.append({"property": prop_name, **model.fit_record()})
        for idx, label in enumerate(labels):
            qualities.append({"label": label, "property": prop_name, "idx": idx, "centroid": [float(x) for x in model.centroids_[idx]]})
        class_size: dict[str, int] = defaultdict(int)
        counts: dict[tuple[str, str], int] = defaultdict(int)
        for instance, idx in zip(table.instances, model.labels_):
            holds.append({"instance": instance, "property": prop_name, "quality": labels[idx]})
            class_size[classes[instance]] += 1
            counts[(classes[instance], labels[idx])] += 1
        for (cls, label), count in sorted(counts.items()):
            memberships.append({"class_name": cls, "quality": label, "proportion": count / class_size[cls], "count": count, "class_size": class_size[cls]})
    return qualities, holds, memberships, fits


def generate(classes: dict[str, str], tables: dict[str, PropertyTable], config: KnowledgeConfig, k: int | None = None):
    """:func:`generate_with_fits` without the fits: ``(qualities, holds, memberships)``."""
    return generate_with_fits(classes, tables, config, k)[:3]


def build_kb(store: Store, config: KnowledgeConfig, *, k: int | None = None, config_json: dict | None = None, config_hash: str = "",
             values: tuple[dict[str, str], dict[str, PropertyTable]] | None = None) -> KnowledgeBase:
    """Generate the knowledge base from the store's measurements and store it.

    The previous knowledge is replaced in the same transaction that records the run, so
    an interrupted build leaves the previous knowledge intact. ``values`` is
    :func:`instance_values` of the store for ``config.aggregation`` when the caller has
    it already (the main job hands the same values to the report).
    """
    classes, tables = values if values is not None else instance_values(store, config.aggregation)
    if not tables:
        raise RocsError(f"{store.location}: no measured values to build knowledge from")
    qualities, holds, memberships, fits = generate_with_fits(classes, tables, config, k)
    parameters = {**config.recorded(), "k_override": k}
    with store.transaction() as conn:
        run_id = store.begin_run(conn, "build-kb", config=config_json or {}, config_hash=config_hash, seeds={"kmeans": config.seed}, details={"parameters": parameters})
        store.replace_knowledge(conn, run_id=run_id, qualities=qualities, holds=holds, memberships=memberships, fits=fits)
    return load_kb(store)
