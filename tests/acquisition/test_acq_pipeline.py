"""Acquisition into the store on the real twin: resume, workers, raw data, re-extraction."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from acquisition.raw import raw_path
from rocs.experiments import load_raw, save_raw
from acquisition.twin.catalog import load_catalog
from rocs.cli import app
from rocs.config import load_config
from rocs.core.errors import RocsError
from rocs.pipeline import acquire
from rocs.store import Store

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def cfg():
    config = load_config(ROOT / "config" / "rocs.yaml")
    acq = config.acquisition.model_copy(update={"catalog": ROOT / "config" / "catalog" / "household.yaml"})
    return config.model_copy(update={"acquisition": acq})


def _values(store: Store) -> dict:
    return {(m.instance, m.repetition, m.property, m.dimension): (m.value, m.status) for m in store.measurements(include_failed=True)}


@pytest.fixture(scope="module")
def interrupted_then_resumed(cfg, tmp_path_factory):
    run = tmp_path_factory.mktemp("resume")
    first = acquire(cfg, run, classes=["metal_box"], instances=1, repetitions=2, keep_raw=True, preview=True, limit=1)
    second = acquire(cfg, run, classes=["metal_box"], instances=1, repetitions=2, keep_raw=True, preview=True)
    third = acquire(cfg, run, classes=["metal_box"], instances=1, repetitions=2)
    return run, first, second, third


def test_resume_does_not_redo_or_duplicate(interrupted_then_resumed):
    run, first, second, third = interrupted_then_resumed
    assert (first["planned"], first["stored"], first["inserted"]) == (2, 1, 4)
    assert (second["planned"], second["stored"], second["inserted"], second["skipped"]) == (1, 1, 4, 0)
    assert (third["planned"], third["stored"], third["inserted"]) == (0, 0, 0)
    with Store(run) as store:
        keys = [(o.instance, o.repetition, o.experiment) for o in store.observations()]
        assert len(keys) == len(set(keys)) == 8
        truth = store.ground_truth()
        assert len({(t.instance, t.repetition, t.quantity) for t in truth}) == len(truth)
        got = {(t.repetition, t.quantity): t.value for t in truth}
        mass = load_catalog(ROOT / "config" / "catalog" / "household.yaml").instance("metal_box_1")[2].mass
        assert got[(1, "mass")] == pytest.approx(mass) and (2, "onset_angle") in got
        assert [r.kind for r in store.runs()] == ["acquire"] * 3


def test_repetitions_differ_by_noise_and_placement(interrupted_then_resumed):
    run = interrupted_then_resumed[0]
    with Store(run) as store:
        values = _values(store)
    r1 = values[("metal_box_1", 1, "size", "height")]
    r2 = values[("metal_box_1", 2, "size", "height")]
    assert r1[1] == r2[1] == "ok" and r1[0] != r2[0]
    # The scale has no noise at 1 g: both repetitions read the same.
    assert values[("metal_box_1", 1, "heaviness", "weight")] == values[("metal_box_1", 2, "heaviness", "weight")]


def test_two_workers_give_the_numbers_of_one(cfg, interrupted_then_resumed, tmp_path):
    run_one = interrupted_then_resumed[0]
    report = acquire(cfg, tmp_path / "two", classes=["metal_box", "sponge"], instances=1, repetitions=1, workers=2)
    assert report["stored"] == 2 and report["failed_observations"] == 0
    with Store(run_one) as one, Store(tmp_path / "two") as two:
        a = {k: v for k, v in _values(one).items() if k[1] == 1}
        b = {k: v for k, v in _values(two).items() if k[0] == "metal_box_1"}
        assert a == b
        assert {r.instance for r in two.ground_truth()} == {"metal_box_1", "sponge_1"}


def test_raw_files_round_trip_and_reextract_to_the_same_values(interrupted_then_resumed, tmp_path):
    run = interrupted_then_resumed[0]
    for experiment in ("visual", "rigidity", "roughness", "weight"):
        path = raw_path(run, "metal_box_1", 2, experiment)
        obs = load_raw(path)
        assert (obs.instance, obs.repetition, obs.experiment, obs.status) == ("metal_box_1", 2, experiment, "ok")
        copy = tmp_path / f"{experiment}.npz"
        save_raw(copy, obs)
        again = load_raw(copy)
        assert again.seed == obs.seed and again.meta == obs.meta
        if experiment == "visual":
            assert np.array_equal(again.data.top.depth, obs.data.top.depth)
            assert np.array_equal(again.data.side.camera.world_from_camera, obs.data.side.camera.world_from_camera)
        elif experiment == "roughness":
            assert len(again.data.frames) == len(obs.data.frames) > 3
            assert np.array_equal(again.data.ramp_angle, obs.data.ramp_angle)
    assert len(list((run / "preview").glob("metal_box_1_r*_top_rgb.png"))) == 2
    result = CliRunner().invoke(app, ["extract", str(run), "--out", str(tmp_path / "again"), "--config", str(ROOT / "config" / "rocs.yaml")])
    assert result.exit_code == 0, result.output
    assert "re-extracted 2 instance x repetition" in result.output
    with Store(run) as a, Store(tmp_path / "again") as b:
        assert _values(a) == _values(b)
        # The new run directory carries the ground truth, for `rocs evaluate accuracy`.
        assert b.ground_truth() == a.ground_truth() != []


def test_bad_input_is_a_clear_error(cfg, tmp_path):
    with pytest.raises(RocsError, match="class 'teapot' is not in the catalog"):
        acquire(cfg, tmp_path / "x", classes=["teapot"], repetitions=1)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip")
    with pytest.raises(RocsError, match="not a raw observation file"):
        load_raw(bad)
    result = CliRunner().invoke(app, ["acquire", "--out", str(tmp_path / "y"), "--classes", "cup,teapot", "--repetitions", "1"])
    assert result.exit_code == 2 and "teapot" in result.output
    result = CliRunner().invoke(app, ["extract", str(tmp_path / "empty")])
    assert result.exit_code == 2 and "no raw observations" in result.output


def test_a_resume_with_another_catalog_or_variation_is_refused_and_keeps_the_store(cfg, tmp_path):
    """A resumed run must be the same twin: otherwise one store would hold two twins' numbers."""
    own = tmp_path / "catalog"
    own.mkdir()
    catalog = own / "household.yaml"
    catalog.write_bytes((ROOT / "config" / "catalog" / "household.yaml").read_bytes())
    variation = own / "household_variation.yaml"
    variation.write_bytes((ROOT / "config" / "catalog" / "household_variation.yaml").read_bytes())
    mine = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": catalog})})
    run = tmp_path / "run"
    acquire(mine, run, classes=["cup"], instances=1, repetitions=2, limit=1)
    with Store(run) as store:
        before = _values(store)
    # A comment changes no parameter: the resume goes on.
    variation.write_text("# a note\n" + variation.read_text())
    acquire(mine, run, classes=["cup"], instances=1, repetitions=2, limit=0)
    # Another parameter: refused, nothing stored.
    variation.write_text(variation.read_text().replace("edge_fattening: 3", "edge_fattening: 2"))
    with pytest.raises(RocsError, match="other variation parameters"):
        acquire(mine, run, classes=["cup"], instances=1, repetitions=2)
    variation.unlink()
    with pytest.raises(RocsError, match="none now"):
        acquire(mine, run, classes=["cup"], instances=1, repetitions=2)
    # Another catalog: refused too, and the CLI says so without a traceback.
    catalog.write_text(catalog.read_text() + "\n# edited\n")
    with pytest.raises(RocsError, match="another catalog"):
        acquire(mine, run, classes=["cup"], instances=1, repetitions=2)
    result = CliRunner().invoke(app, ["acquire", "--out", str(run), "--catalog", str(catalog), "--classes", "cup", "--instances", "1", "--repetitions", "2"])
    assert result.exit_code == 2 and "another catalog" in result.output and "Traceback" not in result.output
    with Store(run) as store:
        assert _values(store) == before
