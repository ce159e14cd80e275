"""The report on a tiny generated run: files, numbers, seeds, and what it says when data is missing."""

from __future__ import annotations

import base64
import csv
import json
import statistics
from collections import defaultdict
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from rocs.cli import app
from rocs.config import EvaluationConfig, KnowledgeConfig, RocsConfig
from rocs.dataset import import_rocs
from rocs.core.errors import RocsError
from rocs.evaluation.report import write_report
from rocs.evaluation.samples import COLUMNS
from rocs.knowledge import build_kb
from rocs.store import GroundTruthRow, Store
from rocs.synthetic import generate_rocs_dataset

CLASSES = ["ball", "cup", "tray"]
CONFIG = RocsConfig(
    knowledge=KnowledgeConfig(n_init=10),
    evaluation=EvaluationConfig(seed=3, semantics_k=[2, 3, 4], substitution_choices=2),
)


def _make_run(root: Path, *, repetitions: int = 3, build: bool = True) -> tuple[Path, Path]:
    data = generate_rocs_dataset(root / "data", CLASSES, instances=4, repetitions=repetitions, seed=11)
    run = root / "run"
    with Store(run, create=True) as store:
        import_rocs(data, store, config_json=CONFIG.model_dump(mode="json"), config_hash=CONFIG.digest())
        if build:
            build_kb(store, CONFIG.knowledge, config_json=CONFIG.model_dump(mode="json"), config_hash=CONFIG.digest())
    return data, run


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny")
    data, run = _make_run(root)
    out = root / "report"
    summary = write_report(run, out, CONFIG)
    return data, run, out, summary


def _source_values(data: Path, stem: str, column: str) -> dict[str, list[float]]:
    """``{instance: values over repetitions}`` read straight from a generated CSV."""
    out: dict[str, list[tuple[int, float]]] = defaultdict(list)
    with open(data / f"{stem}.csv", newline="") as fh:
        for row in csv.DictReader(fh):
            instance, repetition = row["instance_name"].rsplit("_", 1)
            out[instance].append((int(repetition), float(row[column])))
    return {i: [v for _, v in sorted(vs)] for i, vs in out.items()}


def _read(path: Path) -> list[list[str]]:
    with open(path, newline="") as fh:
        return list(csv.reader(fh))


def test_html_and_every_figure_are_written_and_embedded(tiny):
    _, _, out, summary = tiny
    html = (out / "report.html").read_text()
    assert summary["figures"], "the report drew no figure"
    for figure in summary["figures"]:
        data = Path(figure).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n"
        assert base64.b64encode(data).decode() in html  # self-contained: embedded, not linked
    names = {Path(f).name for f in summary["figures"]}
    assert {"stability_boxplots.png", "coverage_boxplots.png", "correlation_heatmaps.png", "substitution_heatmap.png",
            "conceptual_physical.png", "conceptual_functional.png"} <= names
    assert {f"semantics_{s}.png" for s in ("containment", "support", "movability", "blockage", "physical")} <= names
    for section in ("stability", "coverage", "correlation", "semantics", "conceptual", "substitution"):
        assert summary["sections"][section]["status"] == "ok", summary["sections"][section]
    assert json.loads((out / "summary.json").read_text())["sections"].keys() == summary["sections"].keys()
    assert "# RoCS evaluation report" in (out / "report.md").read_text()


def test_stability_csv_holds_the_computed_variances(tiny):
    data, _, out, _ = tiny
    rows = _read(out / "stability.csv")
    assert rows[0] == ["class", *COLUMNS, "class_mean"]
    assert [r[0] for r in rows[1:]] == [*CLASSES, "prop_mean"]
    cell = {r[0]: dict(zip(rows[0][1:], map(float, r[1:]))) for r in rows[1:]}
    # cup rigidity, recomputed from the generated CSV: mean of the instances' sample variances.
    rigidity = _source_values(data, "rigidity", "rigidity")
    expected = statistics.fmean(statistics.variance(v) for i, v in rigidity.items() if i.startswith("cup_"))
    assert cell["cup"]["rigidity"] == pytest.approx(expected, rel=1e-12)
    assert cell["cup"]["class_mean"] == pytest.approx(statistics.fmean(cell["cup"][c] for c in COLUMNS), rel=1e-12)
    assert cell["prop_mean"]["rigidity"] == pytest.approx(statistics.fmean(cell[c]["rigidity"] for c in CLASSES), rel=1e-12)
    # prop_mean averages over three classes here, not the paper's eleven: shown, never compared.
    paper = json.loads((out / "summary.json").read_text())["sections"]["stability"]["paper"]
    assert paper["compared_cells"] == len(CLASSES) * (len(COLUMNS) + 1)
    assert all(d["row"] in CLASSES for d in paper["disagreements"])
    # Beside the paper: the difference CSV is this run minus the printed value.
    diff = {r[0]: r[1:] for r in _read(out / "stability_difference.csv")[1:]}
    assert float(diff["cup"][1]) == pytest.approx(cell["cup"]["rigidity"] - 0.00015, abs=1e-12)


def test_correlation_csv_is_the_square_pearson_matrix(tiny):
    data, _, out, _ = tiny
    rows = _read(out / "correlation.csv")
    assert rows[0] == ["property", *COLUMNS]
    assert [r[0] for r in rows[1:]] == list(COLUMNS)
    assert all(len(r) == len(COLUMNS) + 1 for r in rows)
    matrix = {r[0]: dict(zip(COLUMNS, map(float, r[1:]))) for r in rows[1:]}
    flat = _source_values(data, "flatness", "flatness")
    hollow = _source_values(data, "hollowness", "hollowness")
    instances = sorted(flat)
    r = statistics.correlation([statistics.fmean(flat[i]) for i in instances], [statistics.fmean(hollow[i]) for i in instances])
    assert matrix["flatness"]["hollowness"] == pytest.approx(r, rel=1e-9)
    assert matrix["hollowness"]["flatness"] == matrix["flatness"]["hollowness"]
    assert matrix["size_width"]["size_width"] == pytest.approx(1.0)


def test_every_table_has_csv_and_markdown_copies(tiny):
    _, _, out, summary = tiny
    stems = {Path(p).stem for p in summary["tables"]}
    for stem in ("stability", "stability_paper", "stability_difference", "correlation", "correlation_paper", "correlation_difference",
                 "coverage", "semantics", "conceptual_physical", "conceptual_functional", "substitution_scores", "substitution_selections"):
        assert stem in stems
        assert (out / f"{stem}.csv").is_file() and (out / f"{stem}.md").is_file()


def test_substitution_scenarios_come_from_the_reasoner(tiny):
    _, _, out, summary = tiny
    scenarios = summary["sections"]["substitution"]["scenarios"]
    assert [s["missing"] for s in scenarios] == CLASSES
    for s in scenarios:
        assert len(s["available"]) == 2 and s["missing"] not in s["available"]
        assert set(s["scores"]) == set(s["available"])
        if s["adequate"]:
            best = max(s["scores"].values())
            assert s["selected"] and all(s["scores"][c] == best for c in s["selected"])
    scores = {r[0]: r[1:] for r in _read(out / "substitution_scores.csv")[1:]}
    header = _read(out / "substitution_scores.csv")[0][1:]
    first = scenarios[0]
    for cls, value in zip(header, scores[first["missing"]]):
        assert (value == "") == (cls not in first["available"])


def test_sections_say_what_the_run_lacks(tmp_path):
    _, run = _make_run(tmp_path, repetitions=1, build=False)
    summary = write_report(run, tmp_path / "report", CONFIG)
    sections = summary["sections"]
    assert sections["stability"]["status"] == "unavailable" and "repetitions" in sections["stability"]["reason"]
    for key in ("conceptual", "substitution"):
        assert sections[key]["status"] == "unavailable" and "rocs build-kb" in sections[key]["reason"]
    assert sections["accuracy"]["status"] == "unavailable" and "no ground truth" in sections["accuracy"]["reason"]
    assert sections["correlation"]["status"] == "ok" and sections["coverage"]["status"] == "ok"
    html = (tmp_path / "report" / "report.html").read_text()
    assert "Not available for this run." in html and "no ground truth" in html


def test_bad_input_is_a_clear_error(tmp_path):
    with pytest.raises(RocsError, match="no RoCS store"):
        write_report(tmp_path / "nothing", tmp_path / "out", CONFIG)
    with Store(tmp_path / "empty", create=True):
        pass
    with pytest.raises(RocsError, match="no physical measurements"):
        write_report(tmp_path / "empty", tmp_path / "out", CONFIG)


def test_cli_report_with_the_same_seed_gives_the_same_numbers(tiny, tmp_path):
    _, run, out, _ = tiny
    config_file = tmp_path / "rocs.yaml"
    config_file.write_text(yaml.safe_dump(CONFIG.model_dump(mode="json")))
    runner = CliRunner()
    result = runner.invoke(app, ["evaluate", "report", str(run), "--out", str(tmp_path / "r"), "--config", str(config_file), "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.output)
    assert Path(summary["html"]).is_file()
    for name in ("semantics.csv", "substitution_scores.csv", "substitution_selections.csv", "stability.csv", "correlation.csv"):
        assert (tmp_path / "r" / name).read_text() == (out / name).read_text(), name
    result = runner.invoke(app, ["evaluate", "report", str(tmp_path / "missing"), "--out", str(tmp_path / "r2")])
    assert result.exit_code == 2 and "no RoCS store" in result.output


def test_accuracy_section_uses_the_runs_ground_truth(tmp_path):
    data, run = _make_run(tmp_path, build=False)
    catalog = tmp_path / "catalog.yaml"
    instance = {"size": [0.1, 0.1, 0.1], "mass": 0.1, "friction": 0.5, "stiffness": 1000.0}
    catalog.write_text(yaml.safe_dump({"classes": {c: {"shape": "box", "instances": [{"name": f"{c}_1", **instance}]} for c in CLASSES}}))
    weights = _source_values(data, "weight", "weight")
    # The scale is off by 2 g for cup_1 and exact otherwise.
    rows = [GroundTruthRow(i, r, "mass", w + (0.002 if i == "cup_1" else 0.0))
            for i, ws in weights.items() for r, w in enumerate(ws, start=1)]
    with Store(run) as store, store.transaction() as conn:
        store.add_ground_truth(rows, conn=conn)
    config = CONFIG.model_copy(update={"acquisition": CONFIG.acquisition.model_copy(update={"catalog": catalog})})
    summary = write_report(run, tmp_path / "report", config)
    section = summary["sections"]["accuracy"]
    assert section["status"] == "ok", section
    heaviness = section["overall"]["heaviness"]
    assert heaviness["n"] == len(rows)
    cup_1 = sum(1 for r in rows if r.instance == "cup_1")
    assert heaviness["mae"] == pytest.approx(2.0 * cup_1 / len(rows), rel=1e-6)  # grams
    assert heaviness["worst"] == pytest.approx(2.0, rel=1e-6)
    overall = _read(tmp_path / "report" / "accuracy_overall.csv")
    assert overall[0][0] == "quantity" and overall[1][0] == "heaviness"
