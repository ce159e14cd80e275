"""``rocs transfer`` and ``rocs evaluate transfer`` as a user runs them: the pinned
interface, exit codes, the CSV, and clear errors on hostile input."""

from __future__ import annotations

import csv
import json

from typer.testing import CliRunner

from rocs.cli import app
from rocs.dataset import import_rocs
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset

from rocs_testing import DEFAULT_CONFIG

runner = CliRunner()


def _run(*args):
    return runner.invoke(app, [*map(str, args), "--config", str(DEFAULT_CONFIG)])


def test_transfer_writes_a_kb_in_the_sources_terms(robot_a, robot_b, tmp_path):
    out = tmp_path / "b_in_a"
    result = _run("transfer", "--source", robot_a, "--target", robot_b, "--shared", "cup_1,cup_2,plate_1,plate_2,sponge_1,sponge_2,tray_1,tray_2",
                  "--out", out, "--source-robot", "arm A", "--target-robot", "arm B", "--json")
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["shared"][:2] == ["cup_1", "cup_2"] and report["instances"] == 24
    assert report["terms"]["robot"] == "arm A" and report["measured_by"]["robot"] == "arm B"
    stored = json.loads((out / "transfer.json").read_text())
    assert stored["mapping"]["method"] == "isotonic" and set(stored["mapping"]["maps"]) >= {"rigidity", "support"}
    # The transferred KB is a run directory like any other: substitution and exports read it.
    sub = _run("substitute", out, "--missing", "tray", "--available", "plate_3,cup_4,sponge_5", "--json")
    assert sub.exit_code == 0, sub.output
    assert json.loads(sub.output)["missing"] == "tray"
    assert _run("export", "asp", out, "-o", tmp_path / "kb.lp").exit_code == 0
    facts = (tmp_path / "kb.lp").read_text()
    assert 'provenance(terms_robot,"arm A").' in facts and 'provenance(measured_by_robot,"arm B").' in facts
    assert _run("export", "ttl", out, "-o", tmp_path / "kb.ttl").exit_code == 0
    assert "in the terms of robot 'arm A'" in (tmp_path / "kb.ttl").read_text()
    # Again: the previous transfer's knowledge is replaced, not added to.
    again = _run("transfer", "--source", robot_a, "--target", robot_b, "--out", out, "--seed", "4")
    assert again.exit_code == 0, again.output
    with Store(out) as store:
        assert store.counts()["holds"] == 24 * 10
    # A transferred KB is in another robot's terms: it is no robot's own to transfer from.
    chained = _run("transfer", "--source", out, "--target", robot_b, "--out", tmp_path / "chained")
    assert chained.exit_code == 2 and "not built from its own measurements" in chained.output


def test_evaluate_transfer_writes_the_pinned_csv(robot_a, robot_b, tmp_path):
    out = tmp_path / "eval"
    result = _run("evaluate", "transfer", robot_a, robot_b, "--out", out, "--seeds", "1", "--json")
    assert result.exit_code == 0, result.output
    with open(out / "transfer_agreement.csv", newline="") as f:
        lines = f.read().splitlines()
    assert lines[0] == "property,shared_per_class,method,agreement"
    rows = list(csv.DictReader(lines))
    assert len(rows) == 11 * 3 * 3
    assert {r["method"] for r in rows} == {"transfer", "no_mapping", "own_kb"}
    assert {r["shared_per_class"] for r in rows} == {"1", "2", "5"}
    assert all(0.0 <= float(r["agreement"]) <= 1.0 for r in rows)
    mean = {(r["shared_per_class"], r["method"]): float(r["agreement"]) for r in rows if r["property"] == "all"}
    assert mean[("2", "transfer")] >= 0.9 and mean[("2", "transfer")] > mean[("2", "no_mapping")] + 0.1
    per_prop = [float(r["agreement"]) for r in rows if r["property"] != "all" and r["shared_per_class"] == "2" and r["method"] == "transfer"]
    assert abs(sum(per_prop) / 10 - mean[("2", "transfer")]) < 1e-12
    report = json.loads(result.output)
    assert report["forward"]["substitution_scenarios"] == 4 and report["reverse"]["target"]
    for name in ("transfer.html", "transfer.md", "figures/transfer_agreement.png", "transfer_agreement_reverse.csv", "transfer_substitution.csv"):
        assert (out / name).exists(), name


def test_hostile_input_gives_clear_errors(robot_a, robot_b, tmp_path):
    unknown = _run("transfer", "--source", robot_a, "--target", robot_b, "--shared", "cup_1,mug_7", "--out", tmp_path / "x")
    assert unknown.exit_code == 2 and "unknown instance 'mug_7'" in unknown.output and "Traceback" not in unknown.output
    # Robots that measured different objects share nothing to fit a map on.
    other = tmp_path / "other"
    data = generate_rocs_dataset(tmp_path / "other_data", ["ball", "bowl"], 3, 1, seed=1)
    with Store(other, create=True) as store:
        import_rocs(data, store, config_json={}, config_hash="other")
    no_kb = _run("transfer", "--source", robot_a, "--target", other, "--out", tmp_path / "y")
    assert no_kb.exit_code == 2 and "no knowledge base yet" in no_kb.output
    assert _run("build-kb", other).exit_code == 0
    disjoint = _run("transfer", "--source", robot_a, "--target", other, "--out", tmp_path / "z")
    assert disjoint.exit_code == 2 and "measured no instance in common" in disjoint.output
    disjoint_shared = _run("transfer", "--source", robot_a, "--target", other, "--shared", "ball_1,ball_2", "--out", tmp_path / "z")
    assert disjoint_shared.exit_code == 2 and "no instance in common" in disjoint_shared.output
    evaluate = _run("evaluate", "transfer", robot_a, other, "--out", tmp_path / "e")
    assert evaluate.exit_code == 2 and "measured no instance in common" in evaluate.output
    own = _run("transfer", "--source", robot_a, "--target", robot_b, "--out", robot_b)
    assert own.exit_code == 2 and "holds a robot's own observations" in own.output
    method = _run("transfer", "--source", robot_a, "--target", robot_b, "--method", "cubic", "--out", tmp_path / "w")
    assert method.exit_code == 2 and "--method 'cubic'" in method.output
