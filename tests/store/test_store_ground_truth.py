"""Ground truth in the store: written in batches, skipped when repeated, never changed."""

from __future__ import annotations

import pytest

from rocs.core.errors import RocsError
from rocs.core.records import ObservationRecord
from rocs.store import GroundTruthRow, Store


def _truth(instance: str, repetition: int, **values: float) -> list[GroundTruthRow]:
    return [GroundTruthRow(instance, repetition, q, v) for q, v in values.items()]


def test_ground_truth_is_added_once_and_a_changed_value_is_refused(tmp_path):
    with Store(tmp_path, create=True) as store:
        with store.transaction() as conn:
            assert store.add_ground_truth(_truth("cup_1", 1, mass=0.2, height=0.1) + _truth("cup_1", 1, mass=0.2), conn=conn) == 2
        with store.transaction() as conn:
            # Repeated rows are skipped; rows of another instance and repetition are new.
            assert store.add_ground_truth(_truth("cup_1", 1, mass=0.2) + _truth("cup_1", 2, mass=0.2) + _truth("ball_1", 1, mass=0.5), conn=conn) == 2
        before = store.ground_truth()
        with pytest.raises(RocsError, match="ground truth mass of cup_1 repetition 1 is stored as 0.2, not 0.3"):
            with store.transaction() as conn:
                store.add_ground_truth(_truth("ball_1", 2, mass=0.5) + _truth("cup_1", 1, mass=0.3), conn=conn)
        assert store.ground_truth() == before  # the failed batch left nothing behind
        with pytest.raises(RocsError, match="stored as 0.5, not 0.6"):
            with store.transaction() as conn:
                store.add_ground_truth(_truth("tray_1", 1, mass=0.5) + _truth("tray_1", 1, mass=0.6), conn=conn)
    assert len(before) == 4


def test_observations_are_checked_against_their_own_instance_only(tmp_path):
    """add_observations reads only the batch's instances: one stored elsewhere with the
    same key parts must neither be skipped nor clash."""

    def rec(instance: str, value: float) -> ObservationRecord:
        return ObservationRecord(instance, instance.rsplit("_", 1)[0], 1, "weight", "twin", 0, "ok", "", {("heaviness", "weight"): (value, "ok", "")})

    with Store(tmp_path, create=True) as store:
        with store.transaction() as conn:
            run = store.begin_run(conn, "acquire", config={}, config_hash="x", seeds={}, details={})
            assert store.add_observations([rec("cup_1", 0.2)], run_id=run, conn=conn) == (1, 0)
        with store.transaction() as conn:
            assert store.add_observations([rec("ball_1", 0.5), rec("cup_1", 0.2)], run_id=run, conn=conn) == (1, 1)
        with pytest.raises(RocsError, match="cup_1 repetition 1 \\(weight\\) is already stored with different values"):
            with store.transaction() as conn:
                store.add_observations([rec("cup_1", 0.3)], run_id=run, conn=conn)
        with pytest.raises(RocsError, match="stored as class 'cup'"):
            with store.transaction() as conn:
                store.add_observations([ObservationRecord("cup_1", "bowl", 2, "weight", "twin", 0, "ok", "", {})], run_id=run, conn=conn)
        assert len(store.observations()) == 2
