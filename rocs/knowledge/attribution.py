"""Attribution of new objects: an object the knowledge base was not built from gets the
stored qualities with the stored fit, without re-clustering (paper section 3, step 2, for
an object met later).

Its observations come from another run (copied into this store) or were acquired into this
store after the build. Each property's per-instance value (the mean over repetitions, as
the build aggregates) goes through the property's stored sub-categorizer fit
(:meth:`rocs.knowledge.SubCategorizer.from_fit`) to the nearest stored centroid; the
``holds`` rows are added and the qualities and class memberships stay as they are, so the
new object can be a candidate at once while the KB's classes are unchanged until the next
``rocs build-kb``.

A knowledge base written by ``rocs transfer`` is in robot A's terms with robot B's objects:
B's new objects are mapped into A's space with the stored map first, A's own objects are
attributed as they are, and a third robot's are refused (there is no map for it).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass

from rocs.core.errors import RocsError
from rocs.knowledge.generation import instance_values
from rocs.knowledge.kb import KnowledgeBase, load_kb
from rocs.knowledge.mapping import Mapping, stored_mapping
from rocs.knowledge.subcategorization import SubCategorizer
from rocs.store import ObservationRecord, Store


@dataclass(frozen=True)
class Attribution:
    """What an attribution did.

    Attributes:
        run_id: the store's run that recorded it.
        holds: ``{instance: {property: quality}}`` of the attributed instances.
        copied: observations copied from the other store (0 without one).
        skipped: properties with no stored fit (the KB has no qualities for them), by instance.
    """

    run_id: str
    holds: dict[str, dict[str, str]]
    copied: int
    skipped: dict[str, list[str]]

    def to_json(self) -> dict:
        return {"run_id": self.run_id, "holds": self.holds, "copied": self.copied, "skipped": self.skipped}


def stored_models(store: Store, kb: KnowledgeBase) -> dict[str, SubCategorizer]:
    """The fitted sub-categorizer of each property of the KB, from the store.

    A store built before fits were stored has its centroids only: with scaling ``none``
    (what the centroids were clustered in) they are the fit; otherwise it must be rebuilt.

    Raises:
        RocsError: a property has qualities but no stored fit, and the KB was scaled.
    """
    fits = store.quality_fits()
    scaling = kb.provenance.get("parameters", {}).get("scaling", "none")
    models = {}
    for prop in kb.properties:
        record = fits[prop].fit() if prop in fits else None
        if record is None:
            if scaling != "none":
                raise RocsError(f"{store.location}: the knowledge base was built with scaling {scaling!r} before fits were stored; run `rocs build-kb` again to attribute new objects")
            centroids = [list(q.centroid) for q in kb.qualities_of(prop)]
            dims = len(centroids[0])
            record = {"scaling": "none", "offset": [0.0] * dims, "scale": [1.0] * dims, "centers": centroids}
        models[prop] = SubCategorizer.from_fit(record)
    return models


def robot_of(observations: Iterable) -> str:
    """The robot behind observations (rows or records with ``robot`` and ``backend``): the
    robot profiles they record (``xtion_iiwa``, ``youBot + Xtion``, ...), else their
    backends (``twin``, ``rosbag``, ...) where no robot was recorded."""
    observations = list(observations)
    robots = sorted({o.robot for o in observations if o.robot})
    if robots:
        return "+".join(robots)
    return "+".join(sorted({o.backend for o in observations})) or "unknown"


def transfer_map_for(store: Store, kb: KnowledgeBase, robot: str) -> Mapping | None:
    """The map ``robot``'s values need before a transferred KB's fit attributes them: the
    stored map for the robot that measured the KB's objects, none for the robot whose terms
    it is in (and none for a KB that is not a transfer).

    Raises:
        RocsError: ``robot`` is neither of the two.
    """
    if kb.provenance.get("kind") != "transfer":
        return None
    # What the observations record, not the names given on the command line (``--source-robot``);
    # transfers written before that was kept have the names only.
    terms, measured_by = (kb.provenance[side].get("observed_as", kb.provenance[side]["robot"]) for side in ("terms", "measured_by"))
    if robot == measured_by:
        return stored_mapping(store)
    if robot == terms:
        return None
    raise RocsError(f"{store.location}: its knowledge base is {measured_by}'s objects in {terms}'s terms; the objects to attribute were "
                    f"measured by {robot}, for which no map is stored (run `rocs transfer` from {terms} to {robot})")


def attribute(store: Store, *, source: Store | None = None, instances: list[str] | None = None, prefix: str = "",
              config_json: dict | None = None, config_hash: str = "", aggregation: str = "mean") -> Attribution:
    """Attribute objects the KB was not built from to its stored qualities.

    Args:
        store: the store with the knowledge base.
        source: another store whose observations are copied in first; ``None`` attributes
            what ``store`` itself holds beyond the KB.
        instances: which instances (names in ``source``, or in ``store``); default: every
            one without qualities in the KB.
        prefix: prepended to the copied instances' names (``new_`` makes ``cup_1`` of
            another run ``new_cup_1``), so that they cannot collide with this store's.
        config_json, config_hash: recorded with the run.
        aggregation: how repetitions are aggregated (the build's, ``config.knowledge.aggregation``).

    Raises:
        RocsError: no knowledge base; an instance the KB already holds qualities for; no
            instance to attribute.
    """
    kb = load_kb(store)
    models = stored_models(store, kb)
    records: list[ObservationRecord] = []
    if source is not None:
        known = source.instances()
        wanted = instances if instances is not None else sorted(known)
        unknown = [i for i in wanted if i not in known]
        if unknown:
            raise RocsError(f"{source.location}: no instance {unknown[0]!r}; it holds {', '.join(sorted(known)[:5])}{', ...' if len(known) > 5 else ''}")
        records = [_renamed(r, prefix) for r in source.observation_records(wanted)]
        names = sorted({r.instance for r in records})
    else:
        names = instances if instances is not None else sorted(set(store.instances()) - set(kb.holds))
    already = [n for n in names if n in kb.holds]
    if already:
        raise RocsError(f"instance {already[0]!r} is in the knowledge base already; attribution is for objects it was not built from")
    if not names:
        raise RocsError(f"{store.location}: no instance to attribute (every stored instance is in the knowledge base)")
    wanted_names = set(names)
    observed = records if source is not None else [o for o in store.observations() if o.instance in wanted_names]
    mapping = transfer_map_for(store, kb, robot_of(observed))
    # Aggregated exactly as a build would, from the store the observations are in now.
    _, tables = instance_values(source if source is not None else store, aggregation)
    holds: dict[str, dict[str, str]] = {n: {} for n in names}
    skipped: dict[str, list[str]] = {}
    rows = []
    for prop, table in tables.items():
        rows_of = {prefix + name if source is not None else name: i for i, name in enumerate(table.instances)}
        picked = [n for n in names if n in rows_of]
        if not picked:
            continue
        if prop not in models or (mapping is not None and prop not in mapping.maps):
            for n in picked:
                skipped.setdefault(n, []).append(prop)
            continue
        values = table.values[[rows_of[n] for n in picked]]
        labels = models[prop].transform(mapping.apply(prop, values) if mapping is not None else values)
        for n, idx in zip(picked, labels):
            label = f"{prop}_{int(idx)}"
            holds[n][prop] = label
            rows.append({"instance": n, "property": prop, "quality": label})
    missing = [n for n in names if not holds[n]]
    if missing:
        raise RocsError(f"instance {missing[0]!r} has no measured value of any property the knowledge base has qualities for")
    # One transaction: the copied observations and their qualities arrive together or not at all.
    with store.transaction() as conn:
        run_id = store.begin_run(conn, "attribute", config=config_json or {}, config_hash=config_hash, seeds={},
                                 details={"instances": names, "source": str(source.location) if source is not None else None})
        copied = store.add_observations(records, run_id=run_id, conn=conn)[0] if records else 0
        store.add_holds(conn, rows)
    return Attribution(run_id, holds, copied, skipped)


def _renamed(record: ObservationRecord, prefix: str) -> ObservationRecord:
    # replace() keeps every field, the robot that measured it included.
    return dataclasses.replace(record, instance=prefix + record.instance) if prefix else record


__all__ = ["Attribution", "attribute", "robot_of", "stored_models", "transfer_map_for"]
