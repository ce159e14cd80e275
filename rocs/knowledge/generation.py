"""Knowledge generation (paper section 3): sub-categorization, attribution, conceptualization.

Reads measured values from a store, aggregates an instance's repetitions, composes the
functional properties, clusters each property, and writes qualities, ``holds`` and
memberships back in one transaction.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import repeat

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.dataset import instance_sort_key
from rocs.core.errors import RocsError
from rocs.knowledge.kb import KnowledgeBase, knowledge_base
from rocs.knowledge.subcategorization import SubCategorizer
from rocs.properties import KNOWLEDGE
from rocs.store import MembershipRow, QualityRow, Store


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


def instance_values(store: Store, aggregation: str = "mean", robot: str | None = None) -> tuple[dict[str, str], dict[str, PropertyTable]]:
    """Aggregate every instance's repetitions (``robot``'s observations only, when given)
    into one value per property.

    Failed measurements are left out of the aggregate. Functional properties take the
    source's functional values where they were stored (an import of functional files),
    and are composed from the aggregated physical values otherwise; composition is linear
    per dimension, so composing aggregates equals aggregating compositions.

    Returns:
        ``({instance: class}, {property: PropertyTable})``.
    """
    reduce = {"mean": np.mean, "median": np.median}[aggregation]
    columns = [(p.name, d) for p in KNOWLEDGE.values() for d in p.dimensions]
    column_of = {pd: n for n, pd in enumerate(columns)}
    measured = store.measured_columns(columns, robot=robot)
    # Rows in instance order; a property this RoCS does not know has nothing to cluster, but
    # its instance is still one of the store's.
    by_name = measured.instances
    sort_keys = list(map(instance_sort_key, by_name))
    order = sorted(range(len(by_name)), key=sort_keys.__getitem__)
    instances = [by_name[n] for n in order]
    rank = np.empty(len(order), dtype=np.int64)  # an instance's row, from its index in by_name
    rank[order] = np.arange(len(order))
    known = measured.column >= 0
    keys = rank[measured.instance[known]] * len(columns) + measured.column[known]
    # Each key's values in repetition order (then in the store's order, for two experiments
    # that measured the same dimension in one repetition): the order the aggregate sums in.
    repetition = measured.repetition[known]
    low, span = int(repetition.min(initial=0)), int(repetition.max(initial=0) - repetition.min(initial=0)) + 1
    if span * (int(keys.max(initial=0)) + 1) < 2**62:
        order = np.argsort(keys * span + (repetition - low), kind="stable")
    else:  # repetition numbers too far apart for one integer key
        order = np.lexsort((repetition, keys))
    aggregated = _aggregate(keys[order], measured.value[known][order], len(instances), len(columns), reduce)
    tables: dict[str, PropertyTable] = {}
    # The absolute extensions are measured like physical properties; a store without them
    # (the published dataset) gives the ten tables alone.
    for prop in KNOWLEDGE.values():
        stored = aggregated[:, [column_of[(prop.name, d)] for d in prop.dimensions]]
        vectors = np.where(np.isnan(stored).any(axis=1, keepdims=True), np.nan, stored)
        if prop.composition:
            composed = np.column_stack([sign * aggregated[:, column_of[(p, d)]] for p, d, sign in prop.composition])
            vectors = np.where(np.isnan(vectors), composed, vectors)
        keep = ~np.isnan(vectors).any(axis=1)
        if keep.any():
            kept = instances if keep.all() else [i for i, k in zip(instances, keep) if k]  # shared: generate looks each list up once
            tables[prop.name] = PropertyTable(prop.name, kept, vectors[keep])
    class_of = dict(zip(measured.instances, measured.classes))
    return {i: class_of[i] for i in instances}, tables


def _aggregate(keys: np.ndarray, values: np.ndarray, n_instances: int, n_columns: int, reduce) -> np.ndarray:
    """Reduce the values of each ``instance * n_columns + column`` key, shape (n_instances, n_columns).

    ``keys`` is sorted, and each key's values come in the order they are reduced in. The
    keys with the same number of values are reduced together along a row, which sums the
    way ``reduce`` of each key's list does: the same floats as one list at a time.
    """
    out = np.full(n_instances * n_columns, np.nan)
    if len(keys):
        starts = np.flatnonzero(np.r_[True, keys[1:] != keys[:-1]])
        counts = np.diff(np.r_[starts, len(keys)])
        unique = keys[starts]
        for count in np.unique(counts):
            group = counts == count
            rows = values[starts[group][:, None] + np.arange(count)]
            out[unique[group]] = reduce(rows, axis=1)
    return out.reshape(n_instances, n_columns)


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
        ``(qualities, holds, memberships, fits)``: qualities, memberships and fits as lists
        of store rows (dicts), holds as ``{instance: {property: quality}}`` (both in name
        order; 10^7 of them at 10^6 instances, where a tuple each cost gigabytes).
    """
    qualities, memberships, fits = [], [], []
    # Counted array-wise, with class codes looked up once per instance list (the tables
    # share theirs when every instance has every property): at 10^6 instances a loop per
    # instance and property took longer than the clustering.
    class_names = sorted(set(classes.values()))
    code = {c: n for n, c in enumerate(class_names)}
    class_code = {instance: code[c] for instance, c in classes.items()}
    codes_of: dict[int, np.ndarray] = {}
    labelled: list[tuple[str, list[str], np.ndarray, list[str]]] = []  # property, labels, label per row, its instances
    for prop_name in KNOWLEDGE:
        table = tables.get(prop_name)
        if table is None:
            continue
        model = subcategorizer(config, k or config.k_for(prop_name)).fit(table.values)
        labels = [f"{prop_name}_{i}" for i in range(model.k_)]
        fits.append({"property": prop_name, **model.fit_record()})
        for idx, label in enumerate(labels):
            qualities.append({"label": label, "property": prop_name, "idx": idx, "centroid": [float(x) for x in model.centroids_[idx]]})
        labelled.append((prop_name, labels, model.labels_, table.instances))
        if id(table.instances) not in codes_of:
            codes_of[id(table.instances)] = np.fromiter(map(class_code.__getitem__, table.instances), dtype=np.int64, count=len(table.instances))
        class_of = codes_of[id(table.instances)]
        class_size = np.bincount(class_of, minlength=len(class_names))
        pairs, counts = np.unique(class_of * model.k_ + model.labels_, return_counts=True)
        rows = sorted((class_names[pair // model.k_], labels[pair % model.k_], int(count)) for pair, count in zip(pairs.tolist(), counts))
        for cls, label, count in rows:
            size = int(class_size[code[cls]])
            memberships.append({"class_name": cls, "quality": label, "proportion": count / size, "count": count, "class_size": size})
    holds = _holds_by_instance(labelled)
    return qualities, holds, memberships, fits


def _holds_by_instance(labelled: list[tuple[str, list[str], np.ndarray, list[str]]]) -> dict[str, dict[str, str]]:
    """``{instance: {property: quality}}``, both sorted by name (as :func:`load_kb` reads
    them), from each property's labels, label index per row and instances: a column of
    labels per property made array-wise, then one dict per instance."""
    if not labelled:
        return {}
    by_name = sorted(labelled, key=lambda entry: entry[0])
    props = [entry[0] for entry in by_name]
    lists = list({id(instances): instances for _, _, _, instances in labelled}.values())
    if len(lists) == 1:  # every instance has every property: the columns line up
        instances = lists[0]
        order = sorted(range(len(instances)), key=instances.__getitem__)
        names = [instances[n] for n in order]
        columns = [np.array(labels, dtype=object)[label_index[order]].tolist() for _, labels, label_index, _ in by_name]
        return dict(zip(names, map(dict, map(zip, repeat(props), zip(*columns)))))
    holds: dict[str, dict[str, str]] = {name: {} for name in sorted(set().union(*lists))}
    for prop, labels, label_index, instances in by_name:
        for name, label in zip(instances, np.array(labels, dtype=object)[label_index].tolist()):
            holds[name][prop] = label
    return holds


def generate(classes: dict[str, str], tables: dict[str, PropertyTable], config: KnowledgeConfig, k: int | None = None):
    """:func:`generate_with_fits` without the fits: ``(qualities, holds, memberships)``."""
    return generate_with_fits(classes, tables, config, k)[:3]


def build_kb(store: Store, config: KnowledgeConfig, *, k: int | None = None, config_json: dict | None = None, config_hash: str = "",
             values: tuple[dict[str, str], dict[str, PropertyTable]] | None = None, robot: str | None = None) -> KnowledgeBase:
    """Generate the knowledge base from the store's measurements and store it.

    The previous knowledge is replaced in the same transaction that records the run, so
    an interrupted build leaves the previous knowledge intact. Returns the KB as
    :func:`load_kb` would read it back. ``values`` is
    :func:`instance_values` of the store for ``config.aggregation`` when the caller has
    it already (the main job hands the same values to the report). With ``robot``, only
    that robot's observations are used (knowledge is in one robot's terms).
    """
    classes, tables = values if values is not None else instance_values(store, config.aggregation, robot)
    if not tables:
        if robot is not None:
            raise RocsError(f"{store.location}: no measured values of robot {robot!r} (robots here: {', '.join(repr(r) for r in store.robots()) or 'none'})")
        raise RocsError(f"{store.location}: no measured values to build knowledge from")
    return write_kb(store, generate_with_fits(classes, tables, config, k), classes, config, k=k, config_json=config_json,
                    config_hash=config_hash, robot=robot)


def write_kb(store: Store, generated: tuple[list[dict], dict[str, dict[str, str]], list[dict], list[dict]], classes: dict[str, str],
             config: KnowledgeConfig, *, k: int | None = None, config_json: dict | None = None, config_hash: str = "",
             robot: str | None = None) -> KnowledgeBase:
    """Store what :func:`generate_with_fits` made, replacing the knowledge in one transaction
    with the build's run, and return the KB as :func:`load_kb` would read it back (the last
    step of :func:`build_kb`; the arguments are its)."""
    qualities, holds, memberships, fits = generated
    parameters = {**config.recorded(), "k_override": k}
    if robot is not None:  # recorded only when chosen: the paper's builds record what they did
        parameters["robot"] = robot
    with store.transaction(bulk=True) as conn:
        run_id = store.begin_run(conn, "build-kb", config=config_json or {}, config_hash=config_hash, seeds={"kmeans": config.seed}, details={"parameters": parameters})
        store.replace_knowledge(conn, run_id=run_id, qualities=qualities, holds=holds, memberships=memberships, fits=fits)
    # The KB just stored, from memory: reading 10^7 holds rows back took as long as writing them.
    return knowledge_base(
        classes,
        sorted((QualityRow(q["label"], q["property"], q["idx"], q["centroid"], run_id) for q in qualities), key=lambda q: (q.property, q.idx)),
        holds,
        sorted((MembershipRow(**m) for m in memberships), key=lambda m: (m.class_name, m.quality)),
        store.runs(),
        store.location,
    )
