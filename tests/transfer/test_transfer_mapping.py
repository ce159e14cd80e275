"""The map and the attribution: exact small cases, and round trips on toy distortions."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.knowledge import build_kb, load_kb
from rocs.knowledge.attribution import attribute as attribute_later
from rocs.knowledge.transfer import (DimensionMap, Mapping, attribute, check_shared, common_instances, draw_shared, fit_dimension, fit_mapping,
                                     load_robot, robot_name, stored_mapping, transfer, write_transfer)
from rocs.store import Store
from reasoning.substitution import substitute

from transfer_toy import distorted_copy


def _robots(a, b):
    with Store(a) as sa_, Store(b) as sb:
        return load_robot(sa_, "A"), load_robot(sb, "B")


def test_isotonic_map_interpolates_pools_and_clips():
    m = fit_dimension("rigidity", "rigidity", [0.0, 1.0, 2.0], [0.0, 10.0, 20.0])
    assert m.apply(np.array([0.5, 1.5, -1.0, 5.0])).tolist() == [5.0, 15.0, 0.0, 20.0]
    # A violation of the order is pooled (mean of 2 and 1), as isotonic regression does.
    pooled = fit_dimension("rigidity", "rigidity", [0.0, 1.0, 2.0], [0.0, 2.0, 1.0])
    assert pooled.apply(np.array([0.0, 1.0, 2.0])).tolist() == [0.0, 1.5, 1.5]
    assert DimensionMap.from_json(pooled.to_json()) == pooled
    line = fit_dimension("rigidity", "rigidity", [0.0, 1.0, 2.0], [1.0, 3.0, 5.0], "linear")
    assert line.apply(np.array([10.0])).tolist() == pytest.approx([21.0])
    with pytest.raises(RocsError, match="unknown mapping method"):
        fit_dimension("rigidity", "rigidity", [0.0, 1.0], [0.0, 1.0], "cubic")


def test_attribution_reproduces_a_robots_own_holds(robot_a, tmp_path):
    a, _ = _robots(robot_a, robot_a)
    assert attribute(a, a, None) == a.kb.holds
    # With a scaled clustering the attribution must work in the scaled space too.
    copy = distorted_copy(robot_a, tmp_path / "scaled", {})
    with Store(copy) as store:
        build_kb(store, KnowledgeConfig(scaling="standard", n_init=10), config_json={}, config_hash="scaled")
        scaled = load_robot(store)
    assert attribute(scaled, scaled, None) == scaled.kb.holds


def test_round_trip_with_every_object_shared_recovers_a_exactly(robot_a, robot_b):
    a, b = _robots(robot_a, robot_b)
    raw = attribute(a, b, None)
    assert sum(raw[i][p] != a.kb.holds[i][p] for i in a.kb.holds for p in a.kb.holds[i]) > 20, "the toy distortion must matter"
    result = transfer(a, b, common_instances(a, b))
    # A strictly monotone distortion is undone exactly at every knot: the same qualities.
    assert result.holds == a.kb.holds


def test_round_trip_on_held_out_objects(robot_a, robot_b):
    a, b = _robots(robot_a, robot_b)
    shared = draw_shared(a, b, 2, seed=0)
    assert len(shared) == 8 and len({a.classes[i] for i in shared}) == 4
    held_out = [i for i in common_instances(a, b) if i not in shared]
    result = transfer(a, b, shared)
    pairs = [(i, p) for i in held_out for p in a.kb.holds[i]]
    same = sum(result.holds[i][p] == a.kb.holds[i][p] for i, p in pairs)
    raw = attribute(a, b, None)
    same_raw = sum(raw[i][p] == a.kb.holds[i][p] for i, p in pairs)
    assert same / len(pairs) >= 0.9
    assert same - same_raw >= 0.2 * len(pairs)


def test_the_reverse_direction_puts_a_in_bs_terms(robot_a, robot_b):
    a, b = _robots(robot_a, robot_b)
    back = transfer(b, a, common_instances(a, b))
    assert back.holds == b.kb.holds
    assert back.kb.provenance["terms"]["robot"] == "B" and back.kb.provenance["measured_by"]["robot"] == "A"


def test_b_uses_class_knowledge_of_a_class_it_never_measured(robot_a, robot_b_without_trays):
    a, b = _robots(robot_a, robot_b_without_trays)
    assert "tray" not in set(b.classes.values())
    result = transfer(a, b, draw_shared(a, b, 2, seed=1))
    assert "tray" in result.kb.memberships and not any(c == "tray" for c in result.kb.instances.values())
    answer = substitute(result.kb, "tray", ["plate_1", "cup_2", "sponge_3"])
    own = substitute(a.kb, "tray", ["plate_1", "cup_2", "sponge_3"])
    assert answer.ranking[0].candidate == own.ranking[0].candidate


def test_stored_transfer_keeps_its_map_and_says_whose_terms(robot_a, robot_b, tmp_path):
    a, b = _robots(robot_a, robot_b)
    result = transfer(a, b, draw_shared(a, b, 2, seed=0), seed=0)
    with Store(tmp_path / "t", create=True) as store:
        write_transfer(result, store)
        kb = load_kb(store)
        assert stored_mapping(store) == result.mapping
    assert kb.holds == result.holds and kb.memberships.keys() == a.kb.memberships.keys()
    assert kb.provenance["kind"] == "transfer"
    assert kb.provenance["terms"] == {"robot": "A", "observed_as": robot_name(Store(robot_a)), "store": a.location,
                                      "knowledge_run": a.kb.provenance["run_id"]}
    assert kb.provenance["measured_by"]["store"] == b.location
    assert Mapping.from_json(result.mapping.to_json()) == result.mapping
    # A robot's own KB carries none of it.
    assert "terms" not in a.kb.provenance and "kind" not in a.kb.provenance


def test_hostile_shared_sets(robot_a, robot_b, tmp_path):
    a, b = _robots(robot_a, robot_b)
    with pytest.raises(RocsError, match="unknown instance 'mug_1'"):
        check_shared(a, b, ["cup_1", "mug_1"])
    with pytest.raises(RocsError, match="listed twice"):
        check_shared(a, b, ["cup_1", "cup_1"])
    with pytest.raises(RocsError, match="at least two"):
        check_shared(a, b, ["cup_1"])
    with Store(tmp_path / "empty", create=True) as store:
        with pytest.raises(RocsError, match="no knowledge base yet"):
            load_robot(store)


def test_auto_keeps_the_identity_where_the_robots_agree_and_maps_where_they_do_not(robot_a, robot_b):
    a, b = _robots(robot_a, robot_b)
    same = fit_mapping(a, a, common_instances(a, a), "auto")
    assert {m.method for ms in same.maps.values() for m in ms} == {"identity"}
    mapped = fit_mapping(a, b, draw_shared(a, b, 2, seed=0), "auto")
    assert mapped.maps["rigidity"][0].method != "identity" and mapped.maps["hollowness"][0].method == "identity"
    assert Mapping.from_json(mapped.to_json()) == mapped


def _differences(holds, truth):
    return sum(holds[i][p] != truth[i][p] for i in truth for p in truth[i])


def test_objects_met_later_are_attributed_through_the_stored_map(robot_a, robot_b, robot_b_without_trays, tmp_path):
    """B meets trays after the transfer: `rocs attribute` maps them with the stored map,
    exactly as the transfer would have had B measured them before."""
    a, b = _robots(robot_a, robot_b_without_trays)
    trays = [f"tray_{n}" for n in range(1, 7)]
    shared = common_instances(a, b)
    with Store(robot_b) as full:
        b_with_trays = load_robot(full)
    expected = {t: transfer(a, b_with_trays, shared).holds[t] for t in trays}
    raw = attribute(a, b_with_trays, None)
    assert _differences(raw, expected) >= 6, "without the map the toy distortion must matter for trays"
    with Store(tmp_path / "t", create=True) as store:
        write_transfer(transfer(a, b, shared), store)
        with Store(robot_b) as later:
            mapped = attribute_later(store, source=later, instances=trays, prefix="b_")
        with Store(robot_a) as own:
            as_a = attribute_later(store, source=own, instances=trays, prefix="a_")
    assert {n.removeprefix("b_"): h for n, h in mapped.holds.items()} == expected
    # A's own trays need no map: A's fit on A's values gives A's qualities exactly.
    assert {n.removeprefix("a_"): h for n, h in as_a.holds.items()} == {t: a.kb.holds[t] for t in trays}


def test_attribution_into_a_transfer_refuses_a_third_robot(robot_a, robot_b, tmp_path):
    a, b = _robots(robot_a, robot_b)
    third = tmp_path / "third"
    with Store(robot_a) as src, Store(third, create=True) as out, out.transaction() as conn:
        run_id = out.begin_run(conn, "import-rocs", config={}, config_hash="third", seeds={})
        records = [dataclasses.replace(r, robot="third_robot") for r in src.observation_records(["cup_1"])]
        out.add_observations(records, run_id=run_id, conn=conn)
    with Store(tmp_path / "t", create=True) as store:
        write_transfer(transfer(a, b, common_instances(a, b)), store)
        with Store(third) as later, pytest.raises(RocsError, match="measured by third_robot, for which no map is stored"):
            attribute_later(store, source=later, instances=["cup_1"], prefix="c_")
        # Nothing was written: the KB holds what the transfer wrote.
        assert not any(i.startswith("c_") for i in load_kb(store).holds)
