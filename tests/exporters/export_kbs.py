"""Small generated knowledge bases for the exporter tests (fixtures in conftest.py)."""

from __future__ import annotations

from pathlib import Path

from rocs.config import KnowledgeConfig
from rocs.knowledge import build_kb
from rocs.properties import PHYSICAL
from rocs.core.status import Status
from rocs.core.records import ObservationRecord
from rocs.store import Store


SMALL_KNOWLEDGE = KnowledgeConfig(k_default=3, n_init=5, seed=0)

# Hostile names, each hitting a different escape path. None holds a character XML 1.0
# cannot carry, so RDF/XML can take them too (see test_export_adversarial.py for those).
HOSTILE_CLASSES = ['Box "A"', "tasse à café :- evil.", "cup#1\nnot x.", "杯子 / %20"]
PLAIN_CLASSES = ["class_a", "class_b", "class_c", "class_d"]


def hostile_instance(cls: str, n: int) -> str:
    return {
        1: f"{cls} 'one'",
        2: f"{cls}\\{n}\t#",
        3: f"{cls}_{n}. holds(x,y).",
        4: f"{cls}_🍵{n}",
    }[n]


def store_values(run_dir: Path, values: dict, class_of: dict[str, str], rename: dict[str, str], knowledge: KnowledgeConfig = SMALL_KNOWLEDGE) -> None:
    """Store generated values as an acquisition would: one observation per instance,
    repetition and experiment, instances renamed by ``rename``."""
    experiments: dict[str, list[str]] = {}
    for prop, d in PHYSICAL.items():
        experiments.setdefault(d.experiment, []).append(prop)
    keys = sorted(next(iter(values.values())))
    records = []
    for instance, repetition in keys:
        for experiment, props in sorted(experiments.items()):
            vals = {(p, dim): (v, Status.OK, "") for p in props for dim, v in zip(PHYSICAL[p].dimensions, values[p][(instance, repetition)])}
            records.append(ObservationRecord(rename[instance], rename[class_of[instance]], repetition, experiment, "test", None, Status.OK, "", vals))
    with Store(run_dir, create=True) as store:
        with store.transaction() as conn:
            run_id = store.begin_run(conn, "acquire", config={}, config_hash="exporttest", seeds={"data": 7})
            store.add_observations(records, run_id=run_id, conn=conn)
        build_kb(store, knowledge, config_hash="exporttest")
