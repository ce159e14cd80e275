"""The contract every registered exporter keeps, and the ``rocs export`` command over it."""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from rdflib import OWL, RDF, Graph, URIRef
from typer.testing import CliRunner

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from rocs.cli import app
from rocs.core.errors import RocsError
from rocs.store import Store

# The file name each format is written to; directory formats get a directory.
TARGET = {"asp": "kb.lp", "ttl": "kb.ttl", "nt": "kb.nt", "jsonld": "kb.jsonld", "owl": "kb.owl", "tuples": "kb.csv", "rocs-json": "rocs-json", "rocs-csv": "rocs-csv"}


def digest(path: Path) -> str:
    """A hash of a file, or of every file (names and bytes) under a directory."""
    h = hashlib.sha256()
    files = sorted(p for p in path.rglob("*") if p.is_file()) if path.is_dir() else [path]
    for f in files:
        h.update(str(f.relative_to(path) if path.is_dir() else f.name).encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def test_every_registered_exporter_is_covered_here():
    assert set(EXPORTERS) == set(TARGET)
    for name, exporter in EXPORTERS.items():
        assert exporter.name == name and exporter.description


@pytest.mark.parametrize("name", sorted(TARGET))
def test_exporter_writes_the_same_bytes_twice_and_reports_what_it_wrote(generated_run, tmp_path, name):
    exporter = EXPORTERS[name]
    outs = []
    for attempt in ("a", "b"):
        out = tmp_path / attempt / TARGET[name]
        with Store(generated_run) as store:
            # a fresh source each time: nothing cached may leak between exports
            report = exporter.export(ExportSource(store), out, ExportOptions(measurements=True, fuzzy=True))
        assert isinstance(report, dict) and report
        json.dumps(report)  # the CLI prints it with --json
        assert out.exists()
        outs.append(out)
    assert digest(outs[0]) == digest(outs[1])
    size = sum(p.stat().st_size for p in outs[0].rglob("*")) if outs[0].is_dir() else outs[0].stat().st_size
    assert size > 100


# One process per hash seed exports every format; rdflib iterates sets, so output that
# depended on iteration order would differ between the two.
EXPORT_ALL = """
import sys
from pathlib import Path
from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from rocs.store import Store
run, out, targets = sys.argv[1], Path(sys.argv[2]), dict(a.split("=") for a in sys.argv[3:])
with Store(run) as store:
    source = ExportSource(store)
    for name, target in sorted(targets.items()):
        EXPORTERS[name].export(source, out / target, ExportOptions(measurements=True, fuzzy=True))
"""


def test_exports_are_byte_identical_across_processes_and_hash_seeds(generated_run, tmp_path):
    here = tmp_path / "here"
    with Store(generated_run) as store:
        source = ExportSource(store)
        for name, target in TARGET.items():
            EXPORTERS[name].export(source, here / target, ExportOptions(measurements=True, fuzzy=True))
    # another process with a hash seed surely not this one's
    seed = "1" if os.environ.get("PYTHONHASHSEED") != "1" else "2"
    there = tmp_path / "there"
    result = subprocess.run(
        [sys.executable, "-c", EXPORT_ALL, str(generated_run), str(there), *(f"{k}={v}" for k, v in TARGET.items())],
        env={**os.environ, "PYTHONHASHSEED": seed}, capture_output=True, text=True, timeout=120,
    )
    assert result.returncode == 0, result.stderr
    for name, target in TARGET.items():
        assert digest(here / target) == digest(there / target), name


@pytest.mark.parametrize("name", sorted(TARGET))
def test_every_export_carries_its_provenance(generated_run, tmp_path, name):
    out = tmp_path / "out" / TARGET[name]
    with Store(generated_run) as store:
        EXPORTERS[name].export(ExportSource(store), out, ExportOptions())
        build, source_run = store.runs("build-kb")[-1], store.runs("import-rocs")[-1]
    text = "".join(p.read_text(encoding="utf-8") for p in sorted((tmp_path / "out").rglob("*")) if p.is_file())
    # rocs-csv holds measurements, so it cites the runs that made them, not the build
    wanted = [source_run.id, source_run.config_hash] if name == "rocs-csv" else [build.id, build.config_hash, build.versions["rocs"], "kmeans"]
    for value in wanted:
        assert value in text, value


def test_the_rocs_csv_export_stays_importable(generated_run, tmp_path):
    from rocs.dataset import read_rocs_dir

    with Store(generated_run) as store:
        EXPORTERS["rocs-csv"].export(ExportSource(store), tmp_path / "csv", ExportOptions())
        stored = {(o.instance, o.repetition) for o in store.observations()}
    assert (tmp_path / "csv" / "provenance.json").exists()
    assert {(r.instance, r.repetition) for r in read_rocs_dir(tmp_path / "csv").records} == stored


@pytest.mark.parametrize("name, wrong", [("ttl", "kb.owl"), ("owl", "kb.ttl"), ("nt", "kb"), ("jsonld", "kb.nt")])
def test_an_rdf_file_named_for_another_format_is_refused(generated_run, tmp_path, name, wrong):
    with Store(generated_run) as store:
        with pytest.raises(RocsError, match="tools choose their parser by the suffix"):
            EXPORTERS[name].export(ExportSource(store), tmp_path / wrong, ExportOptions())
    assert not (tmp_path / wrong).exists()


def test_exporters_need_a_built_knowledge_base(tmp_path):
    with Store(tmp_path / "empty", create=True) as store:
        for name in sorted(set(EXPORTERS) - {"rocs-csv"}):  # rocs-csv exports measurements
            with pytest.raises(RocsError, match="no knowledge base yet"):
                EXPORTERS[name].export(ExportSource(store), tmp_path / TARGET[name], ExportOptions())


runner = CliRunner()


def test_cli_exports_every_format_with_options(generated_run, tmp_path):
    for name, target in sorted(TARGET.items()):
        out = tmp_path / target
        result = runner.invoke(app, ["export", name, str(generated_run), "-o", str(out), "--measurements", "--fuzzy", "--base-iri", "https://robot.example.net/kb/", "--json"])
        assert result.exit_code == 0, result.output
        assert json.loads(result.output)["format"] == name
        assert out.exists()
    g = Graph().parse(tmp_path / "kb.ttl")
    assert (URIRef("https://robot.example.net/kb/instance/cup_1"), RDF.type, OWL.NamedIndividual) in g
    result = runner.invoke(app, ["export", "ttl", str(generated_run), "-o", str(tmp_path / "c.ttl"), "--classes-only"])
    assert result.exit_code == 0, result.output
    assert "instance/" not in (tmp_path / "c.ttl").read_text(encoding="utf-8")


def test_cli_reports_an_unknown_format_and_a_bad_base_iri_as_errors(generated_run, tmp_path):
    result = runner.invoke(app, ["export", "rdfxml", str(generated_run), "-o", str(tmp_path / "x")])
    assert result.exit_code != 0
    assert "unknown export format 'rdfxml'" in result.output and "ttl" in result.output
    result = runner.invoke(app, ["export", "ttl", str(generated_run), "-o", str(tmp_path / "x.ttl"), "--base-iri", "https://x/kb"])
    assert result.exit_code != 0
    assert "base IRI" in result.output
    assert not (tmp_path / "x.ttl").exists()
