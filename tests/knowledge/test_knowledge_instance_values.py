"""Per-instance values read from a store: repetitions aggregated, failures left out,
functional properties composed where the store has none."""

from __future__ import annotations

import numpy as np
import pytest

from rocs.core.status import Status
from rocs.knowledge import instance_values
from rocs.core.records import ObservationRecord
from rocs.store import Store

# (instance, repetition) -> weight in kg; cup_1's third weighing failed
WEIGHTS = {("cup_1", 1): 0.1, ("cup_1", 2): 0.2, ("cup_1", 3): None, ("cup_2", 1): 0.3, ("cup_2", 2): 0.7, ("cup_2", 3): 0.8,
           ("plate_1", 1): 0.5, ("plate_1", 2): 0.5, ("plate_1", 3): 0.6}
ROUGHNESS = {("cup_1", r): 0.1 * r for r in (1, 2, 3)} | {("cup_2", r): 0.2 for r in (1, 2, 3)} | {("plate_1", r): 0.9 - 0.1 * r for r in (1, 2, 3)}


@pytest.fixture
def store(tmp_path):
    records = []
    for (instance, rep), weight in WEIGHTS.items():
        cls = instance.split("_")[0]
        status = Status.FAILED if weight is None else Status.OK
        records.append(ObservationRecord(instance, cls, rep, "weight", "test", None, status, "", {("heaviness", "weight"): (weight, status, "")}))
        records.append(ObservationRecord(instance, cls, rep, "roughness", "test", None, Status.OK, "", {("roughness", "roughness"): (ROUGHNESS[(instance, rep)], Status.OK, "")}))
    with Store(tmp_path / "run", create=True) as s:
        with s.transaction() as conn:
            run_id = s.begin_run(conn, "import-rocs", config={}, config_hash="t", seeds={})
            s.add_observations(records, run_id=run_id, conn=conn)
        yield s


@pytest.mark.parametrize("aggregation, reduce", [("mean", np.mean), ("median", np.median)])
def test_values_are_aggregated_per_instance_in_repetition_order(store, aggregation, reduce):
    classes, tables = instance_values(store, aggregation)
    assert classes == {"cup_1": "cup", "cup_2": "cup", "plate_1": "plate"}
    assert set(tables) == {"heaviness", "roughness", "movability", "blockage"}
    for instance_row, instance in enumerate(["cup_1", "cup_2", "plate_1"]):
        weight = reduce([w for (i, _), w in WEIGHTS.items() if i == instance and w is not None])
        rough = reduce([v for (i, _), v in ROUGHNESS.items() if i == instance])
        assert tables["heaviness"].values[instance_row].tolist() == [weight]
        assert tables["roughness"].values[instance_row].tolist() == [rough]
        # movability = [he, ro] and blockage = -movability, composed from the aggregates
        assert tables["movability"].values[instance_row].tolist() == [weight, rough]
        assert tables["blockage"].values[instance_row].tolist() == [-weight, -rough]
    assert tables["heaviness"].values[0, 0] == pytest.approx(0.15)  # the failed weighing is left out
