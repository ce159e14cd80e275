"""The substitute and query commands, end to end on a real run directory."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from rocs.cli import app

runner = CliRunner()


def test_substitute_json_has_the_documented_shape(real_run):
    result = runner.invoke(app, ["substitute", str(real_run), "--missing", "tray", "--available", "plate,book,ball", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert {"missing", "task", "substitute", "adequate", "ties", "ranking"} <= set(report)
    assert (report["missing"], report["task"], report["substitute"], report["adequate"], report["ties"]) == ("tray", None, "book", True, ["book"])
    assert [r["candidate"] for r in report["ranking"]] == ["book", "plate", "ball"]
    top = report["ranking"][0]
    # the fields of before, and the task's requirements (none without a task)
    assert set(top) == {"candidate", "score", "contributions", "shared", "eligible", "meets", "misses"}
    assert (top["eligible"], top["meets"], top["misses"]) == (True, [], [])
    assert sum(top["contributions"].values()) == top["score"] == sum(s["contribution"] for s in top["shared"])


def test_substitute_with_a_task_and_an_observed_instance(real_run):
    result = runner.invoke(app, ["substitute", str(real_run), "-m", "tray", "-a", "plate,book_3,ball", "--task", "serve", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["task"] == "serve" and "book_3" in [r["candidate"] for r in report["ranking"]]


def test_substitute_human_output_names_the_substitute(real_run):
    result = runner.invoke(app, ["substitute", str(real_run), "-m", "cup", "-a", "to_go_cup,plate"])
    assert result.exit_code == 0, result.output
    assert "substitute: to_go_cup" in result.output


def test_substitute_errors_exit_2_with_a_message(real_run):
    unknown = runner.invoke(app, ["substitute", str(real_run), "-m", "tray", "-a", "plate,spoon"])
    assert unknown.exit_code == 2 and "unknown object 'spoon'" in unknown.output
    empty = runner.invoke(app, ["substitute", str(real_run), "-m", "tray", "-a", ""])
    assert empty.exit_code == 2 and "empty name" in empty.output


def test_query_runs_a_shipped_example(real_run):
    from importlib import resources

    program = str(resources.files("reasoning") / "queries" / "classes_above.lp")
    result = runner.invoke(app, ["query", str(real_run), program, "--const", "q=hollowness_3", "-c", "threshold=450", "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.output)
    assert report["count"] == 1
    assert {tuple(a["args"]) for a in report["answer_sets"][0]} == {("bowl", 500), ("cup", 500), ("to_go_cup", 500)}


def test_query_syntax_error_exits_2(real_run, tmp_path):
    bad = tmp_path / "bad.lp"
    bad.write_text("p(.\n")
    result = runner.invoke(app, ["query", str(real_run), str(bad)])
    assert result.exit_code == 2 and "bad.lp:1:" in result.output


def test_substitute_declines_under_a_stricter_config(real_run, tmp_path):
    strict = tmp_path / "strict.yaml"
    strict.write_text("substitution:\n  adequacy: 0.99\n")
    human = runner.invoke(app, ["substitute", str(real_run), "-m", "tray", "-a", "plate,ball", "--config", str(strict)])
    assert human.exit_code == 0, human.output
    assert "no adequate substitute: the best, plate, scores 6500" in human.output
    report = json.loads(runner.invoke(app, ["substitute", str(real_run), "-m", "tray", "-a", "plate,ball", "-c", str(strict), "--json"]).output)
    assert (report["substitute"], report["adequate"], report["best_score"]) == (None, False, 6500)


def test_substitute_takes_a_run_directory_or_a_store_url_not_both(real_run):
    both = runner.invoke(app, ["substitute", str(real_run), "--store", "sqlite:///x.sqlite", "-m", "tray", "-a", "plate"])
    assert both.exit_code == 2 and "not both" in both.output
    url = runner.invoke(app, ["substitute", "--store", f"sqlite:///{real_run / 'store.sqlite'}", "-m", "tray", "-a", "plate,book", "--json"])
    assert url.exit_code == 0, url.output
    assert json.loads(url.output)["substitute"] == "book"
