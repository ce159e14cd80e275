"""Acquisition on a Ray cluster into a PostgreSQL store gives the local run's numbers."""

from __future__ import annotations

from pathlib import Path

import pytest

from acquisition.catalog_generate import generate_catalog, write_catalog
from acquisition.twin.catalog import load_catalog
from rocs.config import RocsConfig, load_config
from rocs.errors import RocsError
from rocs.pipeline import acquire
from rocs.store import Store
from scale_postgres import pg_url, postgres_server  # noqa: F401 (fixtures)
from scale_ray import ray_cluster  # noqa: F401 (fixture)

ROOT = Path(__file__).resolve().parents[2]


def _config(tmp_path: Path) -> RocsConfig:
    """The default configuration on a generated catalog, with smaller images and fewer
    RANSAC iterations: both runs use it, and the comparison needs no more."""
    catalog = tmp_path / "generated.yaml"
    write_catalog(generate_catalog(load_catalog(ROOT / "config" / "catalog" / "household.yaml"), classes=2, instances=2, seed=4), catalog)
    data = load_config(ROOT / "config" / "rocs.yaml").model_dump(mode="json")
    data["acquisition"]["catalog"] = str(catalog)
    data["acquisition"]["twin"] = {"width": 320, "height": 240, "ramp_width": 120, "ramp_height": 90}
    data["extraction"]["ransac_iterations"] = 500
    return RocsConfig.model_validate(data)


def _comparable(store: Store) -> tuple:
    observations = [{k: v for k, v in o.items() if k not in ("id", "run_id")} for o in store.observations()]
    return observations, store.measurements(include_failed=True), store.ground_truth()


def test_scale_ray_acquisition_into_postgres_equals_the_local_run(ray_cluster, pg_url, tmp_path):
    cfg = _config(tmp_path)
    local = acquire(cfg, tmp_path / "local", repetitions=1, workers=1)
    assert local["stored"] == 4 and local["inserted"] == 16

    remote = acquire(cfg, tmp_path / "ray", repetitions=1, workers=2, executor="ray", address=ray_cluster.address, store=pg_url)
    assert remote["stored"] == 4 and remote["inserted"] == 16
    with Store(tmp_path / "local") as a, Store(pg_url) as b:
        observations, measurements, truth = _comparable(a)
        assert len(measurements) > 16 and truth
        assert _comparable(b) == (observations, measurements, truth)
        run = b.runs("acquire")[0]
        assert run.details["executor"] == "ray" and run.id == a.runs("acquire")[0].id

    # Resuming on the cluster finds everything stored and runs nothing.
    again = acquire(cfg, tmp_path / "ray", repetitions=1, workers=2, executor="ray", address=ray_cluster.address, store=pg_url)
    assert (again["planned"], again["stored"], again["inserted"]) == (0, 0, 0)


def test_scale_ray_refuses_what_it_cannot_do(ray_cluster, tmp_path):
    cfg = _config(tmp_path)
    with pytest.raises(RocsError, match="has 2 CPUs"):
        acquire(cfg, tmp_path / "a", repetitions=1, workers=3, executor="ray", address=ray_cluster.address)
    with pytest.raises(RocsError, match="no Ray head node answers"):
        acquire(cfg, tmp_path / "b", repetitions=1, workers=1, executor="ray", address="127.0.0.1:1")
    with pytest.raises(RocsError, match="expected local or ray"):
        acquire(cfg, tmp_path / "c", repetitions=1, executor="spark")
