"""A store written before the robot columns and the stored fits (schema 1, as 0.1.0 wrote
it) opens, is migrated, answers substitutions and gets its fits at the next build."""

from __future__ import annotations

import shutil

import sqlalchemy as sa

from reasoning.substitution import substitute
from rocs.knowledge import build_kb, load_kb
from rocs.store import SCHEMA_VERSION, Store, meta_table


def _as_schema_1(run) -> None:
    with Store(run) as store, store.engine.begin() as conn:
        conn.execute(sa.text("DROP TABLE quality_fits"))
        conn.execute(sa.text("DROP INDEX IF EXISTS ix_observations_robot"))
        conn.execute(sa.text("ALTER TABLE observations DROP COLUMN robot_hash"))
        conn.execute(sa.text("ALTER TABLE observations DROP COLUMN robot"))
        conn.execute(sa.update(meta_table).where(meta_table.c.key == "schema_version").values(value="1"))


def test_a_store_written_before_robots_and_fits_still_answers(real_run, rocs_config, tmp_path):
    run = tmp_path / "old"
    shutil.copytree(real_run, run)
    with Store(real_run) as store:
        expected = substitute(load_kb(store), "tray", ["plate", "book", "ball"], config=rocs_config.substitution).to_json()
    _as_schema_1(run)
    with Store(run) as store:
        assert store.schema_version == SCHEMA_VERSION
        assert store.quality_fits() == {}
        got = substitute(load_kb(store), "tray", ["plate", "book", "ball"], config=rocs_config.substitution).to_json()
        assert got == expected
        build_kb(store, rocs_config.knowledge, config_json=rocs_config.model_dump(mode="json"), config_hash=rocs_config.digest())
        assert set(store.quality_fits()) >= {"size", "rigidity"}
