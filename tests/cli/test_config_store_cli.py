"""Configuration errors, store schema checks, and the CLI as a user runs it."""

from __future__ import annotations

import json
import sqlite3

import pytest
import sqlalchemy as sa
from typer.testing import CliRunner

from rocs_testing import DEFAULT_CONFIG, REAL_DATASET
from rocs.cli import app
from rocs.config import load_config
from rocs.core.errors import RocsError
from rocs.store import SCHEMA_VERSION, Store, meta_table

runner = CliRunner()


def test_default_config_is_the_published_kb_parameters():
    cfg = load_config(DEFAULT_CONFIG)
    assert cfg.knowledge.k_default == 4 and cfg.knowledge.k == {}
    assert (cfg.knowledge.aggregation, cfg.knowledge.scaling) == ("mean", "none")


def test_not_a_store_and_newer_schema_are_refused(tmp_path):
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "store.sqlite").write_bytes(b"this is not sqlite at all" * 100)
    with pytest.raises(RocsError, match="not a RoCS store"):
        Store(tmp_path / "junk")
    other = tmp_path / "other"
    other.mkdir()
    con = sqlite3.connect(other / "store.sqlite")
    con.execute("create table notes (x text)")
    con.commit()
    con.close()
    with pytest.raises(RocsError, match="no meta table"):
        Store(other)
    store = Store(tmp_path / "new", create=True)
    with store.transaction() as conn:
        conn.execute(sa.update(meta_table).where(meta_table.c.key == "schema_version").values(value=str(SCHEMA_VERSION + 1)))
    store.close()
    with pytest.raises(RocsError, match=f"schema version {SCHEMA_VERSION + 1} is newer"):
        Store(tmp_path / "new")


def test_cli_import_build_export_on_the_real_dataset(tmp_path):
    run = tmp_path / "run"
    result = runner.invoke(app, ["import-rocs", str(REAL_DATASET), str(run), "--json", "--config", str(DEFAULT_CONFIG)])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert (report["classes"], report["instances"], report["observations"]) == (11, 110, 1100)
    result = runner.invoke(app, ["build-kb", str(run), "--k", "3", "--json", "--config", str(DEFAULT_CONFIG)])
    assert result.exit_code == 0, result.output
    assert set(json.loads(result.output)["qualities"].values()) == {3}
    tuples = tmp_path / "kb.json"
    result = runner.invoke(app, ["export", "tuples", str(run), "-o", str(tuples), "--config", str(DEFAULT_CONFIG)])
    assert result.exit_code == 0, result.output
    payload = json.loads(tuples.read_text())
    assert {t["class"] for t in payload["tuples"]} == {"ball", "book", "bowl", "cup", "metal_box", "paper_box", "plastic_box", "plate", "sponge", "to_go_cup", "tray"}
    assert payload["provenance"]["parameters"]["k_override"] == 3
    out = tmp_path / "json"
    assert runner.invoke(app, ["export", "rocs-json", str(run), "-o", str(out), "--config", str(DEFAULT_CONFIG)]).exit_code == 0
    concept = json.loads((out / "object_concept_knowledge.json").read_text())
    instance = json.loads((out / "object_instance_knowledge.json").read_text())
    assert len(instance) == 110 and set(instance["metal_box_3"]) == {
        "size", "flatness", "hollowness", "heaviness", "rigidity", "roughness", "containment", "support", "movability", "blockage"
    }
    assert sum(v for q, v in concept["tray"].items() if q.startswith("flatness_")) == pytest.approx(1.0)


def test_cli_errors_are_readable(tmp_path):
    result = runner.invoke(app, ["build-kb", str(tmp_path / "nowhere")])
    assert result.exit_code == 2
    assert "no RoCS store here" in result.output
    bad = tmp_path / "bad.yaml"
    bad.write_text("knowledge:\n  n_init: many\n")
    result = runner.invoke(app, ["import-rocs", str(REAL_DATASET), str(tmp_path / "r"), "--config", str(bad)])
    assert result.exit_code == 2 and "key knowledge.n_init" in result.output
    result = runner.invoke(app, ["export", "pdf", str(tmp_path / "r"), "-o", "x"])
    assert result.exit_code == 2 and "unknown export format 'pdf'" in result.output


@pytest.mark.parametrize("command", [[], ["import-rocs"], ["build-kb"], ["export"], ["info"]])
def test_every_command_has_help(command):
    result = runner.invoke(app, [*command, "--help"])
    assert result.exit_code == 0
    assert "Usage" in result.output


def test_the_cli_default_config_is_the_library_default():
    # The CLI writes the default out to start without importing rocs.config.
    from rocs.cli.common import DEFAULT_CONFIG as cli_default
    from rocs.config import DEFAULT_CONFIG as library_default

    assert cli_default == library_default


def test_starting_the_cli_imports_no_heavy_library():
    import subprocess
    import sys

    # What `rocs --help` pays for; each command imports what it uses (benchmarks/bench_cli.py times it).
    heavy = ("sklearn", "scipy", "matplotlib", "sqlalchemy", "rdflib", "clingo", "cv2", "pybullet", "pydantic", "numpy", "yaml")
    probe = f"import sys, rocs.cli; print(' '.join(m for m in {heavy!r} if m in sys.modules))"
    loaded = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, check=True).stdout.split()
    assert loaded == []
