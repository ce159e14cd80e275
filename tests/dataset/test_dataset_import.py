"""Import of the RoCS layout: the real dataset, round trips, and bad input."""

from __future__ import annotations

import filecmp
import shutil

import pytest

from rocs_testing import REAL_DATASET
from rocs.config import KnowledgeConfig
from rocs.dataset import import_rocs, read_rocs_dir, write_rocs_dir
from rocs.core.errors import RocsError
from rocs.knowledge import build_kb
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset


def _import(src, run_dir):
    with Store(run_dir, create=True) as store:
        return import_rocs(src, store, config_json={}, config_hash="test")


def test_real_dataset_import_report(real_run):
    result = read_rocs_dir(REAL_DATASET)
    report = result.report()
    assert (report["classes"], report["instances"], report["observations"]) == (11, 110, 1100)
    assert len(result.warnings) == 3
    assert "containment.csv: header names 3 value columns" in result.warnings[0]
    assert any("movability.csv: 70 rows differ" in w for w in result.warnings)
    with Store(real_run) as store:
        counts = store.counts()
    # 4 physical experiments + the functional files, per instance and repetition
    assert counts["observations"] == 1100 * 5
    assert counts["instances"] == 110 and counts["classes"] == 11
    # 8 physical dimensions + 4 + 5 + 2 + 2 functional ones, per observation pair
    assert counts["measurements"] == 1100 * (8 + 13)


def test_real_kb_has_four_qualities_per_property(real_run):
    from rocs.knowledge import load_kb

    with Store(real_run) as store:
        kb = load_kb(store)
    assert len(kb.properties) == 10
    assert all(len(kb.qualities_of(p)) == 4 for p in kb.properties)
    for cls in kb.classes:
        for prop, dist in kb.class_knowledge(cls).items():
            assert sum(dist.values()) == pytest.approx(1.0), (cls, prop)
    # Every real box was measured closed: hollowness is the lowest quality for all of them.
    for cls in ("metal_box", "paper_box", "plastic_box"):
        assert kb.class_knowledge(cls)["hollowness"] == {"hollowness_0": 1.0}


def test_reimport_adds_nothing(tmp_path):
    src = generate_rocs_dataset(tmp_path / "src", ["cup", "metal_box"], 3, 2, seed=1)
    first = _import(src, tmp_path / "run")
    second = _import(src, tmp_path / "run")
    assert first["inserted"] == 3 * 2 * 2 * 4 and first["already_stored"] == 0
    assert second["inserted"] == 0 and second["already_stored"] == first["inserted"]
    with Store(tmp_path / "run") as store:
        assert store.counts()["observations"] == first["inserted"]


def test_round_trip_import_export_import_loses_nothing(tmp_path):
    shutil.copytree(REAL_DATASET, tmp_path / "src")
    _import(tmp_path / "src", tmp_path / "a")
    with Store(tmp_path / "a") as store:
        written = write_rocs_dir(store, tmp_path / "out1")
        before = store.measurements()
    assert written["containment.csv"] == 1100
    _import(tmp_path / "out1", tmp_path / "b")
    with Store(tmp_path / "b") as store:
        after = store.measurements()
        write_rocs_dir(store, tmp_path / "out2")
    assert before == after
    for name in written:
        assert filecmp.cmp(tmp_path / "out1" / name, tmp_path / "out2" / name, shallow=False), name


def test_same_seed_gives_identical_exports(tmp_path):
    from kb_exporters import EXPORTERS, ExportOptions, ExportSource

    src = generate_rocs_dataset(tmp_path / "src", ["bowl", "cup", "tray"], 5, 3, seed=7)
    for name in ("a", "b"):
        _import(src, tmp_path / name)
        with Store(tmp_path / name) as store:
            build_kb(store, KnowledgeConfig(seed=3, n_init=20), config_hash="same")
            source = ExportSource(store)
            EXPORTERS["tuples"].export(source, tmp_path / f"{name}.csv", ExportOptions())
            EXPORTERS["rocs-json"].export(source, tmp_path / f"{name}_json", ExportOptions())
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    for f in ("object_concept_knowledge.json", "object_instance_knowledge.json", "provenance.json"):
        assert (tmp_path / "a_json" / f).read_bytes() == (tmp_path / "b_json" / f).read_bytes(), f


def test_headerless_files_and_any_row_order(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    (src / "size.csv").write_text("cup_2_1,0.5,1,0.25\ncup_1_1,1,0.5,0.5\n")
    _import(src, tmp_path / "run")
    with Store(tmp_path / "run") as store:
        rows = {(r.instance, r.dimension): r.value for r in store.measurements()}
    assert rows[("cup_2", "height")] == 0.25 and rows[("cup_1", "length")] == 1.0


def test_header_names_choose_the_column_order(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    (src / "movability.csv").write_text("instance_name,roughness,weight\nball_1_1,0.2,0.05\n")
    (src / "weight.csv").write_text("instance_name,weight\nball_1_1,0.05\n")
    (src / "roughness.csv").write_text("instance_name,roughness\nball_1_1,0.2\n")
    report = _import(src, tmp_path / "run")
    assert report["warnings"] == []  # the reordered file agrees with the composition


def test_files_disagreeing_on_observations_are_an_error(tmp_path):
    src = generate_rocs_dataset(tmp_path / "src", ["cup"], 2, 2, seed=0)
    lines = (src / "rigidity.csv").read_text().splitlines()
    (src / "rigidity.csv").write_text("\n".join(line for line in lines if not line.startswith("cup_2_2")) + "\n")
    with pytest.raises(RocsError, match="cup_2 repetition 2 missing from rigidity.csv"):
        read_rocs_dir(src)


def test_a_file_leaving_an_instance_out_is_a_partial_dataset_with_a_warning(tmp_path):
    src = generate_rocs_dataset(tmp_path / "src", ["cup"], 2, 2, seed=0)
    lines = (src / "rigidity.csv").read_text().splitlines()
    (src / "rigidity.csv").write_text("\n".join(line for line in lines if not line.startswith("cup_2_")) + "\n")
    result = read_rocs_dir(src)
    assert any("rigidity.csv: no values for 1 instance(s) other files hold (cup_2)" in w for w in result.warnings)
    rigidity = {(r.instance, r.repetition) for r in result.records if r.experiment == "rigidity"}
    assert rigidity == {("cup_1", 1), ("cup_1", 2)}


def test_changed_values_for_a_stored_observation_are_refused(tmp_path):
    src = generate_rocs_dataset(tmp_path / "src", ["cup"], 1, 1, seed=0)
    _import(src, tmp_path / "run")
    (src / "flatness.csv").write_text("instance_name,flatness\ncup_1_1,0.123\n")
    with pytest.raises(RocsError, match="already stored with different values"):
        _import(src, tmp_path / "run")
