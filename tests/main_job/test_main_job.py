"""The main job end to end on a two-object profile of the real twin, and its resume."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from rocs.cli import app
from rocs.config import load_config
from rocs.knowledge import load_kb
from rocs.store import Store
from rocs_testing import DEFAULT_CONFIG

runner = CliRunner()


def test_run_writes_store_exports_and_report_and_resumes(tmp_path):
    text = DEFAULT_CONFIG.read_text().replace(
        "    quick: {instances: 2, repetitions: 2}",
        "    quick: {instances: 2, repetitions: 2}\n    tiny: {classes: [cup, tray], instances: 1, repetitions: 1}",
    )
    assert "tiny:" in text
    config = tmp_path / "rocs.yaml"
    config.write_text(text)
    load_config(config)  # the edited file is still valid
    run_dir = tmp_path / "run"
    result = runner.invoke(app, ["run", "--profile", "tiny", "--out", str(run_dir), "--config", str(config), "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["acquisition"]["inserted"] == 2 * 4  # two instances, four experiments each
    for name, path in report["exports"].items():
        assert Path(path).exists(), name
    assert set(report["exports"]) >= {"asp", "ttl", "owl", "tuples", "rocs-json", "rocs-csv"}
    assert (run_dir / "report" / "report.html").stat().st_size > 1000
    with Store(run_dir) as store:
        kb = load_kb(store)
        observations = store.counts()["observations"]
    assert sorted(kb.instances) == ["cup_1", "tray_1"]
    # started again, the job finds everything acquired and redoes only the cheap steps
    again = runner.invoke(app, ["run", "--profile", "tiny", "--out", str(run_dir), "--config", str(config), "--json"])
    assert again.exit_code == 0, again.output
    assert json.loads(again.output)["acquisition"]["inserted"] == 0
    with Store(run_dir) as store:
        assert store.counts()["observations"] == observations


def test_unknown_profile_is_a_clear_error(tmp_path):
    result = runner.invoke(app, ["run", "--profile", "huge", "--out", str(tmp_path / "r"), "--config", str(DEFAULT_CONFIG)])
    assert result.exit_code == 2
    assert "unknown profile 'huge'" in result.output
