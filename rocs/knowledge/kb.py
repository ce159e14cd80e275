"""The attribute-value knowledge base as a plain value, loaded from a store."""

from __future__ import annotations

from dataclasses import dataclass, field

from rocs.core.errors import RocsError
from rocs.properties import KNOWLEDGE
from rocs.store import MembershipRow, QualityRow, RunInfo, Store


@dataclass(frozen=True)
class Quality:
    """A robot-centric symbol for a range of a property's values.

    Attributes:
        label: ``<property>_<index>``.
        property: the property it is a quality of.
        index: its rank among the property's qualities (0 = lowest centroid).
        centroid: the cluster centre in the property's units, one value per dimension.
    """

    label: str
    property: str
    index: int
    centroid: tuple[float, ...]


@dataclass(frozen=True)
class Membership:
    """``proportion = count / class_size`` of a class's instances that hold a quality."""

    class_name: str
    quality: str
    proportion: float
    count: int
    class_size: int


@dataclass
class KnowledgeBase:
    """Instance knowledge ``{instance: {property: quality}}`` and class knowledge
    ``{class: {property: {quality: proportion}}}``, with provenance.

    Attributes:
        instances: ``{instance: class}``.
        qualities: ``{label: Quality}`` in property and index order.
        holds: ``{instance: {property: quality label}}``.
        memberships: ``{class: {quality label: Membership}}``; qualities no instance of the
            class holds are absent (membership 0).
        provenance: run id, config hash, versions and seeds of the build.
    """

    instances: dict[str, str]
    qualities: dict[str, Quality]
    holds: dict[str, dict[str, str]]
    memberships: dict[str, dict[str, Membership]]
    provenance: dict = field(default_factory=dict)

    @property
    def classes(self) -> list[str]:
        return sorted(set(self.instances.values()))

    @property
    def properties(self) -> list[str]:
        """Properties with qualities, in the canonical order of :data:`rocs.properties.KNOWLEDGE`
        (the paper's ten, then the absolute extensions)."""
        present = {q.property for q in self.qualities.values()}
        return [p for p in KNOWLEDGE if p in present]

    def qualities_of(self, prop: str) -> list[Quality]:
        return sorted((q for q in self.qualities.values() if q.property == prop), key=lambda q: q.index)

    def instances_of(self, cls: str) -> list[str]:
        return [i for i, c in self.instances.items() if c == cls]

    def class_knowledge(self, cls: str) -> dict[str, dict[str, float]]:
        """``{property: {quality: proportion}}`` of a class."""
        if cls not in self.memberships:
            raise RocsError(f"unknown class {cls!r}; known classes: {', '.join(self.classes)}")
        out: dict[str, dict[str, float]] = {}
        for label, m in self.memberships[cls].items():
            out.setdefault(self.qualities[label].property, {})[label] = m.proportion
        return out

    def instance_knowledge(self, instance: str) -> dict[str, str]:
        """``{property: quality}`` of an instance."""
        if instance not in self.holds:
            raise RocsError(f"unknown instance {instance!r}")
        return dict(self.holds[instance])

    def concept_json(self) -> dict[str, dict[str, float]]:
        """``{class: {quality: proportion}}``, the published ``object_concept_knowledge.json``."""
        return {cls: {label: m.proportion for label, m in sorted(qs.items(), key=lambda kv: _quality_key(self, kv[0]))} for cls, qs in sorted(self.memberships.items())}

    def instance_json(self) -> dict[str, dict[str, str]]:
        """``{instance: {property: quality}}``, the published ``object_instance_knowledge.json``."""
        return {i: {p: self.holds[i][p] for p in KNOWLEDGE if p in self.holds[i]} for i in sorted(self.holds)}


def _quality_key(kb: KnowledgeBase, label: str) -> tuple[int, int]:
    q = kb.qualities[label]
    return (list(KNOWLEDGE).index(q.property), q.index)


def load_kb(store: Store) -> KnowledgeBase:
    """The knowledge base last built into ``store``.

    Raises:
        RocsError: when no knowledge has been built yet.
    """
    return knowledge_base(store.instances(), store.qualities(), store.holds_by_instance(), store.memberships(), store.runs(), store.location)


def knowledge_base(classes: dict[str, str], qualities: list[QualityRow], holds: dict[str, dict[str, str]], memberships: list[MembershipRow],
                   runs: list[RunInfo], location: str) -> KnowledgeBase:
    """The knowledge base of a store's rows: what :func:`load_kb` reads, and what a build
    makes of the rows it has just written.

    Args:
        classes: ``{instance: class}``, at least of every instance in ``holds``.
        qualities: in property and index order.
        holds: ``{instance: {property: quality}}``, both sorted by name.
        memberships: in class and quality order.
        runs: every run of the store, oldest first (the provenance is the last build's).
        location: the store, for messages.
    """
    if not qualities:
        raise RocsError(f"{location}: no knowledge base yet; run `rocs build-kb` first")
    by_label = {q.label: Quality(q.label, q.property, q.idx, tuple(q.centroid)) for q in qualities}
    by_class: dict[str, dict[str, Membership]] = {}
    for m in memberships:
        by_class.setdefault(m.class_name, {})[m.quality] = Membership(m.class_name, m.quality, m.proportion, m.count, m.class_size)
    # A transfer writes knowledge too: the source robot's qualities, the target's holds.
    builds = [r for r in runs if r.kind in ("build-kb", "transfer")]
    provenance = {}
    if builds:
        run = builds[-1]
        provenance = {
            "run_id": run.id,
            "config_hash": run.config_hash,
            "rocs_version": run.versions.get("rocs", "unknown"),
            "versions": run.versions,
            "seeds": run.seeds,
            "parameters": run.details.get("parameters", {}),
            "source_runs": [r.id for r in runs if r.kind in ("import-rocs", "acquire")],
        }
        if run.kind == "transfer":
            # Whose terms the qualities are in and which robot measured the objects: the
            # keys exist only here, so a robot's own KB keeps its provenance (and exports)
            # as they were.
            provenance.update(kind="transfer", terms=run.details["terms"], measured_by=run.details["measured_by"],
                              source_runs=run.details.get("source_runs", []))
    instances = {i: classes[i] for i in sorted(holds) if i in classes}
    return KnowledgeBase(instances, by_label, holds, by_class, provenance)
