"""Knowledge bases for the exporter tests, built from small generated data.

``generated_run`` goes the whole way a user goes: generated CSVs in the RoCS layout,
``import_rocs``, ``build_kb``. ``named_runs`` builds two stores from the same values, one
with plain names and one with hostile names (quotes, spaces, ``:-``, ``#``, newlines,
non-ASCII), straight through the store (the CSV layout cannot carry a newline in a name),
so that every export of one must be the export of the other with names swapped.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from rocs.config import KnowledgeConfig
from rocs.dataset import import_rocs, instance_sort_key
from rocs.knowledge import build_kb
from rocs.properties import PHYSICAL
from rocs.store import OK, ObservationRecord, Store
from rocs.synthetic import generate_rocs_dataset, generate_values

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


def store_values(run_dir: Path, values: dict, class_of: dict[str, str], rename: dict[str, str]) -> None:
    """Store generated values as an acquisition would: one observation per instance,
    repetition and experiment, instances renamed by ``rename``."""
    experiments: dict[str, list[str]] = {}
    for prop, d in PHYSICAL.items():
        experiments.setdefault(d.experiment, []).append(prop)
    keys = sorted(next(iter(values.values())))
    records = []
    for instance, repetition in keys:
        for experiment, props in sorted(experiments.items()):
            vals = {(p, dim): (v, OK, "") for p in props for dim, v in zip(PHYSICAL[p].dimensions, values[p][(instance, repetition)])}
            records.append(ObservationRecord(rename[instance], rename[class_of[instance]], repetition, experiment, "test", None, OK, "", vals))
    with Store(run_dir, create=True) as store:
        with store.transaction() as conn:
            run_id = store.begin_run(conn, "acquire", config={}, config_hash="exporttest", seeds={"data": 7})
            store.add_observations(records, run_id=run_id, conn=conn)
        build_kb(store, SMALL_KNOWLEDGE, config_hash="exporttest")


@pytest.fixture(scope="session")
def generated_run(tmp_path_factory) -> Path:
    """3 classes x 4 instances x 2 repetitions in the RoCS layout, imported and built."""
    root = tmp_path_factory.mktemp("generated")
    src = generate_rocs_dataset(root / "src", ["cup", "metal_box", "tray"], instances=4, repetitions=2, seed=3)
    run = root / "run"
    with Store(run, create=True) as store:
        import_rocs(src, store, config_json={}, config_hash="exporttest")
        build_kb(store, SMALL_KNOWLEDGE, config_hash="exporttest")
    return run


@pytest.fixture(scope="session")
def named_runs(tmp_path_factory) -> tuple[Path, Path, dict[str, str]]:
    """``(plain run, hostile run, {plain name: hostile name})`` from the same values.

    Plain instance names are chosen to sort as their hostile twins do, so k-means sees the
    same rows in the same order in both stores and finds the same qualities.
    """
    root = tmp_path_factory.mktemp("named")
    values = generate_values(PLAIN_CLASSES, instances=4, repetitions=2, seed=11)
    class_of = {i: i.rsplit("_", 1)[0] for i, _ in next(iter(values.values()))}
    hostile = dict(zip(PLAIN_CLASSES, HOSTILE_CLASSES))
    for instance, cls in class_of.items():
        hostile[instance] = hostile_instance(hostile[cls], int(instance.rsplit("_", 1)[1]))
    ranked = sorted(class_of, key=lambda i: instance_sort_key(hostile[i]))
    plain = {cls: cls for cls in PLAIN_CLASSES} | {i: f"obj{rank:03d}" for rank, i in enumerate(ranked)}
    store_values(root / "plain", values, class_of, plain)
    store_values(root / "hostile", values, class_of, hostile)
    return root / "plain", root / "hostile", {plain[name]: hostile[name] for name in hostile}
