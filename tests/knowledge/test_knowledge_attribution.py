"""New objects attributed with the stored fit: holds added, qualities and memberships kept."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from reasoning.substitution import substitute
from rocs.cli import app
from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.dataset import import_rocs
from rocs.knowledge import SubCategorizer, attribute, build_kb, instance_values, load_kb
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset

CONFIG = KnowledgeConfig(n_init=5, scaling="standard")


def _store(path, classes, seed):
    data = generate_rocs_dataset(path / "csv", classes, instances=3, repetitions=2, seed=seed)
    store = Store(path / "run", create=True)
    import_rocs(data, store, config_json={}, config_hash="")
    return store


@pytest.fixture()
def stores(tmp_path):
    built = _store(tmp_path / "a", ["mug", "dish"], seed=1)
    build_kb(built, CONFIG)
    other = _store(tmp_path / "b", ["mug", "dish"], seed=2)
    yield built, other
    built.close()
    other.close()


def test_a_new_object_gets_the_stored_fits_qualities_and_memberships_stay(stores):
    built, other = stores
    before = load_kb(built)
    fits = built.quality_fits()
    assert fits["size"].scaling == "standard" and len(fits["size"].centers) == len(before.qualities_of("size"))
    result = attribute(built, source=other, instances=["mug_1"], prefix="new_")
    after = load_kb(built)
    assert after.memberships == before.memberships and after.qualities == before.qualities
    assert {i: h for i, h in after.holds.items() if i in before.holds} == before.holds
    # 2 repetitions x 4 experiments copied
    assert result.copied == 8 and set(after.holds["new_mug_1"]) == set(before.properties)
    # the same answer as the fitted model itself on the same values (its scaling included)
    build_tables = instance_values(built)[1]
    for prop in ("size", "heaviness", "support"):
        table = build_tables[prop]
        rows = [j for j, name in enumerate(table.instances) if name in before.holds]
        model = SubCategorizer(CONFIG.k_for(prop), seed=CONFIG.seed, n_init=CONFIG.n_init, scaling="standard").fit(table.values[rows])
        new = table.values[table.instances.index("new_mug_1")][None]
        assert after.holds["new_mug_1"][prop] == f"{prop}_{int(model.transform(new)[0])}"
    # a candidate at once
    answer = substitute(after, "dish", ["new_mug_1", "mug"])
    assert "new_mug_1" in [c.candidate for c in answer.ranking]


def test_attributing_twice_or_an_instance_of_the_kb_is_refused(stores):
    built, other = stores
    with pytest.raises(RocsError, match="in the knowledge base already"):
        attribute(built, source=other, instances=["mug_1"])
    attribute(built, source=other, instances=["dish_2"], prefix="new_")
    with pytest.raises(RocsError, match="in the knowledge base already"):
        attribute(built, source=other, instances=["dish_2"], prefix="new_")
    with pytest.raises(RocsError, match="no instance 'cup_9'"):
        attribute(built, source=other, instances=["cup_9"], prefix="new_")


def test_a_rebuild_takes_the_attributed_object_in(stores):
    built, other = stores
    attribute(built, source=other, instances=["mug_2"], prefix="new_")
    kb = build_kb(built, CONFIG)
    assert kb.memberships["mug"][next(iter(kb.memberships["mug"]))].class_size == 4


def test_attribute_command(stores, tmp_path):
    built, other = stores
    result = CliRunner().invoke(app, ["attribute", str(built.location).removesuffix("/store.sqlite"), "--from", str(tmp_path / "b" / "run"), "-i", "dish_3", "--prefix", "new_", "--json"])
    assert result.exit_code == 0, result.output
    assert '"new_dish_3"' in result.output


def test_an_unscaled_store_without_fits_attributes_by_its_centroids(tmp_path):
    store = _store(tmp_path / "a", ["mug", "dish"], seed=3)
    build_kb(store, KnowledgeConfig(n_init=5))
    with store.transaction() as conn:
        conn.exec_driver_sql("DELETE FROM quality_fits")
    other = _store(tmp_path / "b", ["mug"], seed=4)
    result = attribute(store, source=other, instances=["mug_1"], prefix="x_")
    kb = load_kb(store)
    value = instance_values(store)[1]["heaviness"]
    v = value.values[value.instances.index("x_mug_1")][0]
    nearest = min(kb.qualities_of("heaviness"), key=lambda q: abs(q.centroid[0] - v))
    assert result.holds["x_mug_1"]["heaviness"] == nearest.label
    assert np.isfinite(v)
