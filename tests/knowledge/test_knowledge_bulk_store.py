"""The bulk paths of knowledge generation (the store read column-wise, the holds written as
JSON unpacked by SQLite with the per-row foreign-key checks off) give the rows the typed
row API gives, and a build that fails while writing leaves the previous knowledge whole."""

from __future__ import annotations

import numpy as np
import pytest
import sqlalchemy as sa

import rocs.store
from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.core.records import ObservationRecord
from rocs.core.status import Status
from rocs.knowledge import build_kb, generate_with_fits, instance_values, load_kb, subcategorizer, write_kb
from rocs.properties import KNOWLEDGE
from rocs.store import Store
from rocs.synthetic import store_generated

CONFIG = KnowledgeConfig(k_default=3, n_init=2)
CLASSES = ["cup", "plate", "tray_b"]


@pytest.fixture
def store(tmp_path):
    with Store(tmp_path / "run", create=True) as s:
        store_generated(s, CLASSES, 5, repetitions=3, seed=4)
        # A failed weighing and one of another robot: both left out of the aggregate.
        with s.transaction() as conn:
            run_id = s.begin_run(conn, "acquire", config={}, config_hash="t", seeds={})
            failed = {("heaviness", "weight"): (None, Status.FAILED, "scale timed out")}
            s.add_observations([ObservationRecord("cup_1", "cup", 4, "weight", "test", None, Status.FAILED, "", failed)], run_id=run_id, conn=conn)
            other = {("heaviness", "weight"): (9.0, Status.OK, "")}
            s.add_observations([ObservationRecord("cup_2", "cup", 5, "weight", "twin", 1, Status.OK, "", other, robot="other_robot")],
                               run_id=run_id, conn=conn)
        yield s


def _reference_values(store: Store, reduce, robot: str | None = None) -> dict[tuple[str, str, str], float]:
    """``{(instance, property, dimension): aggregate}`` from the typed rows, a list per key
    in repetition order (how instance_values aggregated before the bulk read)."""
    lists: dict[tuple[str, str, str], list[float]] = {}
    for row in store.measurements(robot=robot):
        if row.value is not None:
            lists.setdefault((row.instance, row.property, row.dimension), []).append(row.value)
    return {key: reduce(values) for key, values in lists.items()}


@pytest.mark.parametrize("aggregation, reduce", [("mean", np.mean), ("median", np.median)])
@pytest.mark.parametrize("robot", [None, "other_robot"])
def test_the_bulk_read_aggregates_the_values_the_typed_rows_hold(store, aggregation, reduce, robot):
    classes, tables = instance_values(store, aggregation, robot)
    expected = _reference_values(store, reduce, robot)
    assert sorted(classes) == sorted({instance for instance, _, _ in expected})
    assert classes == {i: c for i, c in store.instances().items() if i in classes}
    checked = 0
    for prop, table in tables.items():
        if not KNOWLEDGE[prop].is_physical:
            continue
        for instance, row in zip(table.instances, table.values):
            want = [expected[(instance, prop, dim)] for dim in KNOWLEDGE[prop].dimensions]
            assert row.tolist() == want  # the same floats, not approximately
            checked += 1
    # Six physical properties of 15 instances; the other robot weighed one instance (and
    # its weight is in the aggregate of every robot's observations).
    assert checked == (1 if robot else 6 * 15)


def test_build_kb_stores_the_rows_the_clustering_gives_and_returns_what_load_kb_reads(store):
    classes, tables = instance_values(store)
    kb = build_kb(store, CONFIG)
    expected = set()
    for prop, table in tables.items():
        model = subcategorizer(CONFIG, CONFIG.k_for(prop)).fit(table.values)
        expected.update((i, prop, f"{prop}_{label}") for i, label in zip(table.instances, model.labels_))
    held = [(h.instance, h.property, h.quality) for h in store.holds()]
    assert held == sorted(expected)
    loaded = load_kb(store)
    for field in ("instances", "qualities", "holds", "memberships", "provenance"):
        assert getattr(kb, field) == getattr(loaded, field), field
        assert list(getattr(kb, field)) == list(getattr(loaded, field)), f"{field}: same order"
    assert [list(ps) for ps in kb.holds.values()] == [list(ps) for ps in loaded.holds.values()]
    memberships = {(m.class_name, m.quality): (m.count, m.class_size) for m in store.memberships()}
    for cls in CLASSES:
        members = [i for i, c in classes.items() if c == cls]
        for prop in tables:
            for label in {kb.holds[i][prop] for i in members}:
                assert memberships[(cls, label)] == (sum(kb.holds[i][prop] == label for i in members), len(members))


def _snapshot(store: Store):
    kb = load_kb(store)
    return kb.instances, kb.qualities, kb.holds, kb.memberships, kb.provenance, store.quality_fits(), [r.id for r in store.runs()]


def _foreign_keys_on(store: Store) -> bool:
    with store.engine.connect() as conn:
        return conn.exec_driver_sql("PRAGMA foreign_keys").scalar_one() == 1


@pytest.mark.parametrize("case", ["unknown instance", "quality of another property", "unknown quality"])
def test_a_refused_holds_row_late_in_the_bulk_write_leaves_the_previous_kb_whole(store, monkeypatch, case):
    build_kb(store, CONFIG)
    before = _snapshot(store)
    classes, tables = instance_values(store)
    qualities, holds, memberships, fits = generate_with_fits(classes, tables, KnowledgeConfig(k_default=2, n_init=1))
    monkeypatch.setattr(rocs.store, "_HOLDS_PER_STATEMENT", 4)  # several statements; the bad row in the last one
    last = list(holds)[-1]
    if case == "unknown instance":
        holds["zz_unknown_9"] = dict(holds[last])
        message = "'zz_unknown_9', 'blockage', 'blockage_.'. is of an instance not stored"
    elif case == "quality of another property":
        holds[last]["size"] = "flatness_1"
        message = f"'{last}', 'size', 'flatness_1'.: 'flatness_1' is a quality of flatness, not of size"
    else:
        holds[last]["size"] = "size_7"
        message = f"'{last}', 'size', 'size_7'. is of a quality not stored$"
    with pytest.raises(RocsError, match=f"the previous one is kept: holds row .{message}"):
        write_kb(store, (qualities, holds, memberships, fits), classes, CONFIG)
    assert _snapshot(store) == before
    assert _foreign_keys_on(store)


def test_an_error_while_the_holds_stream_in_leaves_the_previous_kb_whole(store, monkeypatch):
    build_kb(store, CONFIG)
    before = _snapshot(store)
    classes, tables = instance_values(store)
    qualities, holds, memberships, fits = generate_with_fits(classes, tables, KnowledgeConfig(k_default=2, n_init=1))

    class Failing(dict):
        """Holds whose source fails after the first statements were executed."""

        def items(self):
            for n, item in enumerate(super().items()):
                if n == 10:
                    raise OSError("the generator's source went away")
                yield item

    monkeypatch.setattr(rocs.store, "_HOLDS_PER_STATEMENT", 4)
    with pytest.raises(OSError, match="went away"):
        write_kb(store, (qualities, Failing(holds), memberships, fits), classes, CONFIG)
    assert _snapshot(store) == before
    assert _foreign_keys_on(store)
    # The store takes a correct build afterwards, with the database's checks back on.
    build_kb(store, CONFIG)
    with store.transaction() as conn, pytest.raises(sa.exc.IntegrityError):
        conn.execute(rocs.store.holds_table.insert().values(instance="nobody", property="size", quality="size_0"))


def test_a_membership_of_a_quality_not_stored_is_refused_in_a_bulk_write(store):
    build_kb(store, CONFIG)
    before = _snapshot(store)
    classes, tables = instance_values(store)
    qualities, holds, memberships, fits = generate_with_fits(classes, tables, CONFIG)
    memberships.append({"class_name": "cup", "quality": "size_9", "proportion": 0.5, "count": 1, "class_size": 2})
    with pytest.raises(RocsError, match="1 memberships row.s. refer to rows not stored .in qualities."):
        write_kb(store, (qualities, holds, memberships, fits), classes, CONFIG)
    assert _snapshot(store) == before


def test_holds_read_back_per_instance_are_the_typed_rows_in_their_order(store):
    build_kb(store, CONFIG)
    # Rows added after the build (an attribution's) sort before and among the built ones.
    with store.transaction() as conn:
        store.add_instances(conn, {"aa_new_1": "cup", "cup_10b": "cup"})
        store.add_holds(conn, [{"instance": "cup_10b", "property": "size", "quality": "size_1"},
                               {"instance": "aa_new_1", "property": "size", "quality": "size_0"},
                               {"instance": "aa_new_1", "property": "flatness", "quality": "flatness_2"}])
    expected: dict[str, dict[str, str]] = {}
    for row in store.holds():
        expected.setdefault(row.instance, {})[row.property] = row.quality
    got = store.holds_by_instance()
    assert got == expected
    assert list(got) == list(expected) and [list(ps) for ps in got.values()] == [list(ps) for ps in expected.values()]
    assert list(got)[0] == "aa_new_1" and list(got["aa_new_1"]) == ["flatness", "size"]
