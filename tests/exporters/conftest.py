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
from export_kbs import HOSTILE_CLASSES, PLAIN_CLASSES, SMALL_KNOWLEDGE, hostile_instance, store_values

from rocs.dataset import import_rocs, instance_sort_key
from rocs.knowledge import build_kb
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset, generate_values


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
