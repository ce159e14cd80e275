"""The same schema and the same knowledge on PostgreSQL as on SQLite, through the CLI."""

from __future__ import annotations

from dataclasses import replace

import filecmp
import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rocs.cli import app
from rocs.core.errors import RocsError
from rocs.store import SCHEMA_VERSION, Store
from scale_postgres import pg_url, postgres_server  # noqa: F401 (fixtures)

ROOT = Path(__file__).resolve().parents[2]
REAL_DATASET = ROOT / "data" / "rocs-dataset"
CONFIG = ROOT / "config" / "rocs.yaml"

runner = CliRunner()


def _rocs(*args: str):
    result = runner.invoke(app, [*args, "--config", str(CONFIG)] if args[0] != "info" else list(args))
    return result


def test_scale_real_dataset_on_postgres_gives_the_sqlite_knowledge_byte_for_byte(real_run, pg_url, tmp_path):
    result = _rocs("import-rocs", str(REAL_DATASET), "--store", pg_url, "--json")
    assert result.exit_code == 0, result.output
    assert json.loads(result.output)["inserted"] == 5500
    result = _rocs("build-kb", "--store", pg_url)
    assert result.exit_code == 0, result.output

    with Store(real_run) as lite, Store(pg_url) as pg:
        # Same rows in the same order (names compare byte-wise on both), same floats.
        assert pg.measurements(include_failed=True) == lite.measurements(include_failed=True)
        assert [replace(o, run_id="") for o in pg.observations()] == [replace(o, run_id="") for o in lite.observations()]
        # Same run ids too: the same steps with the same configuration, in any store.
        assert pg.qualities() == lite.qualities()
        assert pg.memberships() == lite.memberships()
        assert pg.holds() == lite.holds()

    for fmt, name in (("asp", "kb.lp"), ("tuples", "tuples.csv"), ("ttl", "kb.ttl")):
        for where, source in (("lite", [str(real_run)]), ("pg", ["--store", pg_url])):
            result = _rocs("export", fmt, *source, "-o", str(tmp_path / where / name))
            assert result.exit_code == 0, result.output
        assert filecmp.cmp(tmp_path / "lite" / name, tmp_path / "pg" / name, shallow=False), f"{fmt} export differs"

    result = _rocs("info", "--store", pg_url, "--json")
    assert result.exit_code == 0, result.output
    info = json.loads(result.output)
    assert info["counts"]["observations"] == 5500 and info["counts"]["memberships"] > 0
    assert [r["kind"] for r in info["runs"]] == ["import-rocs", "build-kb"]


def test_scale_config_store_url_is_used_when_no_store_is_given(pg_url, tmp_path):
    cfg = tmp_path / "rocs.yaml"
    cfg.write_text(CONFIG.read_text().replace("  url: null", f"  url: {pg_url}"))
    src = tmp_path / "small"
    from rocs.synthetic import generate_rocs_dataset

    generate_rocs_dataset(src, ["jar", "metal_box"], instances=2, repetitions=2, seed=3)
    result = runner.invoke(app, ["import-rocs", str(src), "--config", str(cfg), "--json"])
    assert result.exit_code == 0, result.output
    with Store(pg_url) as store:
        assert store.counts()["observations"] == 2 * 2 * 2 * 4
        # The URL is where the data went, not a parameter of it: no run records it.
        assert all("store" not in r.config for r in store.runs())


def test_scale_store_option_errors_are_readable(postgres_server, tmp_path):
    result = _rocs("import-rocs", str(REAL_DATASET), str(tmp_path / "run"), "--store", postgres_server.url("x"))
    assert result.exit_code == 2 and "not both" in result.output
    result = _rocs("build-kb", "--store", str(tmp_path / "run"))
    assert result.exit_code == 2 and "expected a database URL" in result.output
    result = _rocs("build-kb", "--store", postgres_server.url("no_such_db"))
    assert result.exit_code == 2 and 'database "no_such_db" does not exist' in result.output
    result = runner.invoke(app, ["build-kb", "--config", str(CONFIG)])
    assert result.exit_code == 2 and "no store" in result.output


def test_scale_password_is_hidden_in_errors(postgres_server):
    url = f"postgresql://postgres:s3cret@127.0.0.1:{postgres_server.port}/no_such_db"
    with pytest.raises(RocsError) as err:
        Store(url)
    assert "s3cret" not in str(err.value) and "***" in str(err.value)


def test_scale_empty_postgres_database_is_not_a_store_without_create(pg_url):
    with pytest.raises(RocsError, match="empty database"):
        Store(pg_url)
    with Store(pg_url, create=True) as store:
        assert store.schema_version == SCHEMA_VERSION
    # Opening it again finds the schema the first opening made.
    with Store(pg_url, create=True) as store:
        assert store.counts()["runs"] == 0
