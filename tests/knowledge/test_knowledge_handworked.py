"""Knowledge generation on tiny datasets whose answers are worked out by hand."""

from __future__ import annotations

import math

import pytest

from rocs.config import KnowledgeConfig
from rocs.dataset import import_rocs
from rocs.knowledge import SubCategorizer, build_kb, class_quality_table, pair_table
from rocs.store import Store

# flatness per repetition. Means: cup_1 0.0, cup_2 0.1, cup_3 0.9, plate_1 1.0, plate_2 0.8
FLATNESS = """instance_name,flatness
cup_1_1,0.0
cup_1_2,0.0
cup_2_1,0.05
cup_2_2,0.15
cup_3_1,0.9
cup_3_2,0.9
plate_1_1,1.0
plate_1_2,1.0
plate_2_1,0.7
plate_2_2,0.9
"""
# rigidity means: cup_1 0.1, cup_2 0.1, cup_3 0.5, plate_1 0.5, plate_2 0.5
RIGIDITY = """instance_name,rigidity
cup_1_1,0.1
cup_1_2,0.1
cup_2_1,0.1
cup_2_2,0.1
cup_3_1,0.5
cup_3_2,0.5
plate_1_1,0.5
plate_1_2,0.5
plate_2_1,0.4
plate_2_2,0.6
"""


@pytest.fixture
def tiny_kb(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    (src / "flatness.csv").write_text(FLATNESS)
    (src / "rigidity.csv").write_text(RIGIDITY)
    with Store(tmp_path / "run", create=True) as store:
        import_rocs(src, store, config_json={}, config_hash="test")
        yield build_kb(store, KnowledgeConfig(k_default=2, n_init=10))


def test_memberships_equal_hand_computed_proportions(tiny_kb):
    kb = tiny_kb
    # flatness: {cup_1, cup_2} low, {cup_3, plate_1, plate_2} high
    assert kb.class_knowledge("cup")["flatness"] == {"flatness_0": pytest.approx(2 / 3), "flatness_1": pytest.approx(1 / 3)}
    assert kb.class_knowledge("plate")["flatness"] == {"flatness_1": 1.0}
    # rigidity: {cup_1, cup_2} at 0.1, the rest at 0.5
    assert kb.class_knowledge("cup")["rigidity"] == {"rigidity_0": pytest.approx(2 / 3), "rigidity_1": pytest.approx(1 / 3)}
    m = kb.memberships["cup"]["flatness_0"]
    assert (m.count, m.class_size) == (2, 3)


def test_labels_are_ordered_by_centroid(tiny_kb):
    low, high = tiny_kb.qualities_of("flatness")
    assert (low.label, high.label) == ("flatness_0", "flatness_1")
    assert low.centroid[0] == pytest.approx(0.05)
    assert high.centroid[0] == pytest.approx(0.9)
    assert tiny_kb.instance_knowledge("cup_3") == {"flatness": "flatness_1", "rigidity": "rigidity_1"}


def test_functional_properties_need_their_physical_parts(tiny_kb):
    # support needs size too, which this dataset lacks: it must not be invented.
    assert tiny_kb.properties == ["flatness", "rigidity"]


def test_joint_tables_count_instances(tiny_kb):
    classes, qualities, counts = class_quality_table(tiny_kb, "flatness")
    assert classes == ["cup", "plate"]
    assert qualities == ["flatness_0", "flatness_1"]
    assert counts.tolist() == [[2, 1], [0, 2]]
    qa, qb, pair = pair_table(tiny_kb, "cup", "flatness", "rigidity")
    # cup_1, cup_2: (flat_0, rig_0); cup_3: (flat_1, rig_1)
    assert pair.tolist() == [[2, 0], [0, 1]]


def test_subcategorizer_orders_labels_and_transforms_new_values():
    X = [[5.0], [5.1], [0.0], [0.2], [9.9], [10.0]]
    model = SubCategorizer(3, seed=1, n_init=5).fit(X)
    assert model.labels_.tolist() == [1, 1, 0, 0, 2, 2]
    assert model.transform([[0.1], [4.0], [8.0]]).tolist() == [0, 1, 2]
    assert model.centroids_[:, 0] == pytest.approx([0.1, 5.05, 9.95])


def test_subcategorizer_breaks_centroid_mean_ties_lexicographically():
    # Centroids (0, 1) and (1, 0) have the same mean; (0, 1) sorts first.
    X = [[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]
    model = SubCategorizer(2, seed=0, n_init=3).fit(X)
    assert model.centroids_.tolist() == [[0.0, 1.0], [1.0, 0.0]]
    assert model.labels_.tolist() == [1, 1, 0, 0]


def test_subcategorizer_makes_fewer_qualities_than_distinct_values_allow():
    model = SubCategorizer(4, n_init=2).fit([[1.0], [1.0], [2.0]])
    assert model.k_ == 2


def test_scaling_changes_the_clustered_space_not_the_reported_units():
    # Dimension 0 spans 1000 units, dimension 1 spans 1: unscaled, dimension 0 decides.
    X = [[0.0, 0.0], [1000.0, 0.0], [0.0, 1.0], [1000.0, 1.0]]
    unscaled = SubCategorizer(2, n_init=5).fit(X)
    assert unscaled.labels_.tolist() == [0, 1, 0, 1]
    assert unscaled.centroids_[:, 0].tolist() == [0.0, 1000.0]
    scaled = SubCategorizer(2, n_init=20, scaling="minmax").fit([[0.0, 0.0], [0.1, 0.0], [0.0, 1.0], [0.1, 1.0], [0.05, 0.0], [0.05, 1.0]])
    # minmax puts both dimensions on [0, 1]; dimension 1's gap (1.0) beats dimension 0's spread.
    assert scaled.labels_.tolist() == [0, 0, 1, 1, 0, 1]
    assert math.isclose(scaled.centroids_[1, 1], 1.0)
