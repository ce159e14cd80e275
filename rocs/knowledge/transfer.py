"""Knowledge transfer between robots: robot B's measurements in robot A's terms.

Robot-centric qualities mean what one robot measured: ``rigidity_2`` of a KUKA arm pressing
until 8 N m is not ``rigidity_2`` of a youBot. From the objects both robots measured (the
*shared set*), :func:`fit_mapping` learns per property and dimension a monotone map from
B's measurement space into A's, fitted on the shared objects' per-instance means.
:func:`transfer` then attributes every object B measured to A's qualities (nearest of A's
centroids in the space A clustered in), and pairs those ``holds`` with A's class
memberships: B can use A's class knowledge, classes it never measured included, and
substitute with it.

Why isotonic regression (scikit-learn's ``IsotonicRegression``, increasing, with
``out_of_bounds="clip"``): two robots measuring one quantity by the same definition order
objects alike, but their sensors distort the scale monotonically, not linearly (an arm's
effort limit saturates how far a soft object gives; depth noise widens small extents more
than large ones; a ramp's tilt rate shifts every onset angle by the controller's reaction
time). A monotone piecewise-linear fit follows such a distortion where a straight line
cannot; clipping keeps a value outside the shared objects' range at the nearest value A
has seen instead of extrapolating a line into values A never measured. The fitted map is
kept as its knots and applied with linear interpolation (:func:`numpy.interp`, which
clips at the ends), so a stored map reproduces its values without scikit-learn.
``method="linear"`` (least squares) is the comparison the evaluation reports;
``method="auto"`` chooses per dimension between the identity, the line and the isotonic map
by leave-one-out error on the shared objects, for robots whose scales already agree (the
twin, calibrated from the real data, against the real robot).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rocs.core.errors import RocsError
from rocs.dataset import instance_sort_key
from rocs.knowledge.attribution import robot_of, stored_models
from rocs.knowledge.generation import PropertyTable, instance_values
from rocs.knowledge.kb import KnowledgeBase, load_kb
from rocs.knowledge.mapping import AUTO, IDENTITY, ISOTONIC, LINEAR, METHODS, DimensionMap, Mapping, fit_dimension, stored_mapping
from rocs.knowledge.subcategorization import SubCategorizer
from rocs.properties import KNOWLEDGE
from rocs.store import Store


@dataclass(frozen=True)
class Attributor:
    """One property's qualities as the stored sub-categorizer fit: the nearest centroid in
    the space the qualities were clustered in.

    Attributes:
        labels: quality labels in index order.
        model: the fitted :class:`SubCategorizer` (:meth:`SubCategorizer.from_fit`).
    """

    labels: tuple[str, ...]
    model: SubCategorizer

    def attribute(self, values: np.ndarray) -> list[str]:
        """The label of the nearest centroid for each row of ``values`` (shape (n, d))."""
        return [self.labels[i] for i in self.model.transform(values)]


@dataclass
class Robot:
    """What a transfer needs of one robot's store: its KB and its per-instance values.

    Attributes:
        location: the store's location.
        name: the robot's name, as exports state it.
        kb: the knowledge base last built in the store.
        classes: ``{instance: class}`` of the instances with values.
        tables: per-instance values per property, aggregated as the KB's build did.
        attributors: ``{property: Attributor}``, the KB's qualities as attribution rules.
        source_runs: ids of the runs that acquired or imported the measurements.
        observed_as: the robot its observations record (:func:`robot_of`), whatever
            ``name`` it was given.
    """

    location: str
    name: str
    kb: KnowledgeBase
    classes: dict[str, str]
    tables: dict[str, PropertyTable]
    attributors: dict[str, Attributor] = field(default_factory=dict)
    source_runs: list[str] = field(default_factory=list)
    observed_as: str = ""

    def values_of(self, prop: str, instances: list[str]) -> np.ndarray:
        """Rows of ``prop`` for ``instances`` (each must have a value), shape (n, d)."""
        table = self.tables[prop]
        row = {name: i for i, name in enumerate(table.instances)}
        return table.values[[row[i] for i in instances]]

    def has_value(self, prop: str) -> set[str]:
        return set(self.tables[prop].instances) if prop in self.tables else set()


def robot_name(store: Store) -> str:
    """A default name for the robot behind a store: the robots its observations record
    (``xtion_iiwa``, ``youBot + Xtion``, ...), else their backends (``twin``, ``rosbag``, ...)
    where no robot was recorded. Name robots explicitly where it matters (``--source-robot``).
    """
    return robot_of(store.observations())


def load_robot(store: Store, name: str | None = None) -> Robot:
    """The KB, per-instance values and attribution rules of the robot behind ``store``.

    The values are aggregated as the KB's build aggregated them (its recorded parameters);
    the qualities attribute with the build's stored fit (:func:`stored_models`).

    Raises:
        RocsError: when the store has no knowledge base, or none built by ``rocs build-kb``.
    """
    kb = load_kb(store)
    parameters = kb.provenance.get("parameters", {})
    if kb.provenance.get("kind", "build-kb") != "build-kb":
        raise RocsError(f"{store.location}: its knowledge base was not built from its own measurements by `rocs build-kb`; "
                        "a transfer needs a robot's own knowledge base")
    # The values of the robot the KB was built for (rocs build-kb --robot), as it built them.
    classes, tables = instance_values(store, parameters.get("aggregation", "mean"), parameters.get("robot"))
    models = stored_models(store, kb)
    attributors = {prop: Attributor(tuple(q.label for q in kb.qualities_of(prop)), models[prop]) for prop in kb.properties}
    observed_as = robot_name(store)
    return Robot(store.location, name or observed_as, kb, classes, tables, attributors, list(kb.provenance.get("source_runs", [])), observed_as)


def common_instances(source: Robot, target: Robot) -> list[str]:
    """Instances both robots hold with values, of the same class in both, sorted."""
    both = [i for i in source.classes if i in target.classes and source.classes[i] == target.classes[i]]
    return sorted(both, key=instance_sort_key)


def draw_shared(source: Robot, target: Robot, per_class: int, seed: int) -> list[str]:
    """The default shared set: ``per_class`` instances of each class drawn (seeded, without
    replacement) among the instances both robots measured; all of a class when it has fewer.

    Raises:
        RocsError: when the robots measured no instance in common.
    """
    common = common_instances(source, target)
    if not common:
        raise RocsError(f"{source.location} and {target.location} measured no instance in common (by name and class); "
                        "a transfer needs objects both robots measured")
    rng = np.random.default_rng(seed)
    out = []
    for cls in sorted({source.classes[i] for i in common}):
        members = [i for i in common if source.classes[i] == cls]
        picked = rng.choice(len(members), size=min(per_class, len(members)), replace=False)
        out += [members[j] for j in sorted(picked)]
    return sorted(out, key=instance_sort_key)


def check_shared(source: Robot, target: Robot, names: list[str]) -> list[str]:
    """Validate a shared set given by name.

    Raises:
        RocsError: an instance listed twice, unknown to either robot, of different classes in
            the two, or fewer than two shared instances.
    """
    seen: set[str] = set()
    for name in names:
        if name in seen:
            raise RocsError(f"--shared: {name!r} is listed twice")
        seen.add(name)
        missing = [r.location for r in (source, target) if name not in r.classes]
        if missing:
            common = common_instances(source, target)
            hint = f"instances both measured: {', '.join(common[:5])}{', ...' if len(common) > 5 else ''}" if common else "the two robots measured no instance in common"
            raise RocsError(f"--shared: unknown instance {name!r} in {' and '.join(missing)}; {hint}")
        if source.classes[name] != target.classes[name]:
            raise RocsError(f"--shared: {name!r} is a {source.classes[name]!r} in {source.location} but a {target.classes[name]!r} in {target.location}")
    if len(names) < 2:
        raise RocsError(f"--shared: {len(names)} shared instance(s); a monotone map needs at least two objects both robots measured")
    return sorted(names, key=instance_sort_key)


def fit_mapping(source: Robot, target: Robot, shared: list[str], method: str = ISOTONIC) -> Mapping:
    """Fit, per property the source's KB has and dimension, the map from the target's values
    into the source's, on the shared instances that both measured in that property.

    Raises:
        RocsError: when a property has fewer than two shared objects with values in both.
    """
    maps: dict[str, tuple[DimensionMap, ...]] = {}
    for prop in source.kb.properties:
        if prop not in target.tables:
            continue
        usable = [i for i in shared if i in source.has_value(prop) and i in target.has_value(prop)]
        if len(usable) < 2:
            raise RocsError(f"{prop}: {len(usable)} shared object(s) have values in both robots; a map needs at least two")
        x, y = target.values_of(prop, usable), source.values_of(prop, usable)
        maps[prop] = tuple(fit_dimension(prop, dim, x[:, j], y[:, j], method) for j, dim in enumerate(KNOWLEDGE[prop].dimensions))
    return Mapping(method, tuple(sorted(shared, key=instance_sort_key)), maps)


def attribute(source: Robot, target: Robot, mapping: Mapping | None) -> dict[str, dict[str, str]]:
    """``{instance: {property: source quality}}`` for every instance the target measured,
    its values mapped into the source's space (taken as they are when ``mapping`` is None)."""
    holds: dict[str, dict[str, str]] = {}
    for prop, attributor in source.attributors.items():
        if prop not in target.tables or (mapping is not None and prop not in mapping.maps):
            continue
        table = target.tables[prop]
        values = mapping.apply(prop, table.values) if mapping is not None else table.values
        for instance, label in zip(table.instances, attributor.attribute(values)):
            holds.setdefault(instance, {})[prop] = label
    return holds


@dataclass(frozen=True)
class Transfer:
    """The target robot's objects in the source robot's terms.

    Attributes:
        mapping: the fitted maps.
        holds: ``{instance: {property: source quality}}`` for every instance the target measured.
        kb: a knowledge base of the source's qualities and class memberships (every class the
            source knows) with the target's instances and ``holds``; its provenance says whose
            terms it is in (``terms``) and who measured (``measured_by``).
        fits: ``{property: fit record}``, the source's sub-categorizer fits
            (:meth:`SubCategorizer.fit_record`): stored with the KB, so that objects met
            later are attributed with the source's clustering, scaled or not.
    """

    mapping: Mapping
    holds: dict[str, dict[str, str]]
    kb: KnowledgeBase
    fits: dict[str, dict] = field(default_factory=dict)


def terms_provenance(source: Robot, target: Robot, mapping: Mapping, seed: int | None) -> dict:
    """The provenance of a transferred KB: whose terms, who measured, how it was mapped."""
    return {
        "kind": "transfer",
        "terms": {"robot": source.name, "observed_as": source.observed_as, "store": source.location, "knowledge_run": source.kb.provenance.get("run_id")},
        "measured_by": {"robot": target.name, "observed_as": target.observed_as, "store": target.location,
                        "knowledge_run": target.kb.provenance.get("run_id")},
        "parameters": {"method": mapping.method, "shared": list(mapping.shared), "shared_seed": seed},
        "source_runs": list(source.source_runs) + [r for r in target.source_runs if r not in source.source_runs],
    }


def transfer(source: Robot, target: Robot, shared: list[str], method: str = ISOTONIC, *, seed: int | None = None) -> Transfer:
    """Map the target's measurements into the source's space and attribute them to the
    source's qualities.

    Args:
        source: robot A, whose terms the result is in.
        target: robot B, whose measurements are attributed.
        shared: instances both measured, to fit the maps on (validated by the caller).
        method: ``"isotonic"``, ``"linear"`` or ``"auto"``.
        seed: the seed the shared set was drawn with, recorded in the provenance (None
            when it was given by name).
    """
    mapping = fit_mapping(source, target, shared, method)
    holds = attribute(source, target, mapping)
    provenance = {**source.kb.provenance, **terms_provenance(source, target, mapping, seed)}
    kb = KnowledgeBase(
        instances={i: target.classes[i] for i in sorted(holds, key=instance_sort_key)},
        qualities=dict(source.kb.qualities),
        holds=holds,
        memberships={c: dict(ms) for c, ms in source.kb.memberships.items()},
        provenance=provenance,
    )
    fits = {prop: attributor.model.fit_record() for prop, attributor in source.attributors.items()}
    return Transfer(mapping, holds, kb, fits)


def write_transfer(result: Transfer, store: Store, *, config_json: dict | None = None, config_hash: str = "") -> str:
    """Store a transfer's KB (and its map, with its provenance) in ``store``, replacing the
    knowledge there; returns the run id.

    The map and the provenance go in the run's ``details`` (the runs table already keeps
    every run's configuration and seeds): no schema change, the same on SQLite and on a
    server store, and the map travels with the knowledge it produced.
    """
    kb = result.kb
    qualities = [{"label": q.label, "property": q.property, "idx": q.index, "centroid": list(q.centroid)} for q in kb.qualities.values()]
    memberships = [{"class_name": m.class_name, "quality": m.quality, "proportion": m.proportion, "count": m.count, "class_size": m.class_size}
                   for ms in kb.memberships.values() for m in ms.values()]
    prov = kb.provenance
    details = {key: prov[key] for key in ("terms", "measured_by", "parameters", "source_runs")}
    details["mapping"] = result.mapping.to_json()
    seeds = {"shared": prov["parameters"]["shared_seed"]} if prov["parameters"].get("shared_seed") is not None else {}
    with store.transaction(bulk=True) as conn:
        run_id = store.begin_run(conn, "transfer", config=config_json or {}, config_hash=config_hash, seeds=seeds, details=details)
        store.add_instances(conn, kb.instances)
        store.replace_knowledge(conn, run_id=run_id, qualities=qualities, holds=kb.holds, memberships=memberships,
                                fits=[{"property": prop, **record} for prop, record in result.fits.items()])
    return run_id


__all__ = [
    "AUTO", "IDENTITY", "ISOTONIC", "LINEAR", "METHODS", "Attributor", "DimensionMap", "Mapping", "Robot", "Transfer", "attribute", "check_shared",
    "common_instances", "draw_shared", "fit_dimension", "fit_mapping", "load_robot", "robot_name", "stored_mapping",
    "terms_provenance", "transfer", "write_transfer",
]
