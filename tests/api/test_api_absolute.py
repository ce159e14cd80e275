"""The Python API on a twin KB, which has the absolute-scale properties beside the ten."""

from __future__ import annotations

import pytest

from rocs import api
from rocs.config import load_config
from rocs.knowledge import build_kb
from rocs.pipeline import acquire
from rocs.properties import ABSOLUTE, ALL
from rocs.store import Store

from rocs_testing import CATALOG, DEFAULT_CONFIG


@pytest.fixture(scope="module")
def twin_kb(tmp_path_factory):
    cfg = load_config(DEFAULT_CONFIG)
    cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": CATALOG})})
    run = tmp_path_factory.mktemp("twin") / "run"
    acquire(cfg, run, classes=["cup", "tray"], instances=2, repetitions=1)
    with Store(run) as store:
        build_kb(store, cfg.knowledge, k=2, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
    with api.open(run, config=cfg) as handle:
        yield handle


def test_every_quality_has_its_property_dimensions(twin_kb):
    qualities = twin_kb.qualities()
    props = {q.property for q in qualities}
    assert set(ABSOLUTE) <= props and "flatness" in props
    extent = [q for q in qualities if q.property == "extent"]
    assert extent and all(q.dimensions == tuple(ABSOLUTE["extent"].dimensions) and len(q.centroid) == 3 for q in extent)
    assert all(q.dimensions == tuple(ALL["size"].dimensions) for q in qualities if q.property == "size")


def test_memberships_and_instances_include_the_absolute_properties(twin_kb):
    memberships = twin_kb.memberships("cup")
    assert {m.property for m in memberships} >= {"capacity", "hollowness"}
    assert sum(m.proportion for m in memberships if m.property == "capacity") == pytest.approx(1.0)
    cup = twin_kb.instance("cup_1")
    assert "capacity" in cup.qualities and "hollowness" in cup.qualities
    assert cup.qualities["capacity"] in {q.label for q in twin_kb.qualities("capacity")}
