"""Property-based round trips of the RoCS CSV reader and writer."""

from __future__ import annotations

import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rocs.dataset import read_rocs_dir, write_rocs_dir
from rocs.store import Store
from rocs.synthetic import write_rocs_layout

# Class names: any name the one name rule (rocs.core.names) admits, underscores and
# trailing digits included ("a_1" is class a_1 of instance a_1_2).
class_names = st.from_regex(r"\A[A-Za-z][A-Za-z0-9_\-]{0,11}\Z").filter(lambda s: s != "instance_name")
# Any double in the physical range of a normalised property (rocs.core.ranges).
finite = st.floats(min_value=-0.25, max_value=1.25, allow_nan=False, allow_infinity=False, width=64)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    classes=st.lists(class_names, min_size=1, max_size=3, unique=True),
    instances=st.integers(1, 3),
    repetitions=st.integers(1, 3),
    data=st.data(),
)
def test_written_values_read_back_exactly(classes, instances, repetitions, data):
    keys = [(f"{c}_{n}", r) for c in classes for n in range(1, instances + 1) for r in range(1, repetitions + 1)]
    values = {
        "flatness": {k: [data.draw(finite)] for k in keys},
        "size": {k: data.draw(st.lists(finite, min_size=3, max_size=3)) for k in keys},
    }
    with tempfile.TemporaryDirectory() as tmp:
        src = write_rocs_layout(Path(tmp) / "src", values)
        result = read_rocs_dir(src)
        got = {}
        for rec in result.records:
            for (prop, dim), (value, _, _) in rec.values.items():
                got[(prop, dim, rec.instance, rec.repetition)] = value
        for prop, dims in (("flatness", ["flatness"]), ("size", ["length", "width", "height"])):
            for (instance, rep), vector in values[prop].items():
                for dim, v in zip(dims, vector):
                    assert got[(prop, dim, instance, rep)] == v
        assert {r.class_name for r in result.records} == set(classes)
        # and through a store and the writer again, byte for byte
        with Store(Path(tmp) / "run", create=True) as store:
            store_records = result.records
            with store.transaction() as conn:
                run_id = store.begin_run(conn, "import-rocs", config={}, config_hash="t", seeds={})
                store.add_observations(store_records, run_id=run_id, conn=conn)
            write_rocs_dir(store, Path(tmp) / "out")
        again = read_rocs_dir(Path(tmp) / "out")
        assert sorted((r.instance, r.repetition, r.experiment, sorted(r.values.items())) for r in again.records) == sorted(
            (r.instance, r.repetition, r.experiment, sorted(r.values.items())) for r in result.records
        )
