"""The accuracy report on a tiny store with hand-written truths, and the fidelity report."""

import csv
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from rocs.cli import app
from rocs.core.errors import RocsError
from rocs.evaluation.accuracy import comparisons, summarise, write_accuracy_report
from rocs.evaluation.fidelity import write_fidelity_report
from rocs.core.status import Status
from rocs.core.records import ObservationRecord
from rocs.store import GroundTruthRow, Store


def _record(instance, cls, rep, experiment, values):
    return ObservationRecord(instance, cls, rep, experiment, "twin", rep, Status.OK, "", values)


@pytest.fixture()
def twin_run(tmp_path):
    catalog = tmp_path / "catalog.yaml"
    catalog.write_text(
        "classes:\n"
        "  cup:\n    shape: round_vessel\n    instances:\n"
        "      - {name: cup_1, size: [0.1, 0.1, 0.1], mass: 0.2, friction: 0.5, stiffness: 5000, wall: 0.004, floor: 0.01}\n"
        "  box:\n    shape: box\n    instances:\n"
        "      - {name: box_1, size: [0.1, 0.1, 0.05], mass: 0.3, friction: 0.5, stiffness: 5000}\n",
        encoding="utf-8",
    )
    store = Store(tmp_path / "run", create=True)
    records, truth = [], []
    for inst, cls, true_h, measured_h in (("cup_1", "cup", 0.10, 0.101), ("box_1", "box", 0.05, 0.0535)):
        for rep in (1, 2):
            records.append(_record(inst, cls, rep, "visual", {
                ("extent", "length"): (0.05, Status.OK, ""), ("extent", "width"): (0.1 + 0.001 * rep, Status.OK, ""), ("extent", "height"): (measured_h, Status.OK, ""),
                ("size", "length"): (0.5, Status.OK, ""), ("size", "width"): (1.0, Status.OK, ""), ("size", "height"): (measured_h / 0.1, Status.OK, ""),
                ("flatness", "flatness"): (0.9 if cls == "box" else 0.0, Status.OK if cls == "box" else Status.SANITIZED, ""),
                ("hollowness", "hollowness"): (0.85 if cls == "cup" else 0.0, Status.OK if cls == "cup" else Status.SANITIZED, ""),
            }))
            records.append(_record(inst, cls, rep, "weight", {("heaviness", "weight"): (0.2 if cls == "cup" else 0.3, Status.OK, "")}))
            records.append(_record(inst, cls, rep, "rigidity", {("rigidity", "rigidity"): (0.11, Status.OK, "")}))
            records.append(_record(inst, cls, rep, "roughness", {("roughness", "roughness"): (None, Status.FAILED, "marker never seen") if rep == 2 else (0.26, Status.OK, "")}))
            yaw = 0.1 if cls == "box" else 0.5
            truth += [GroundTruthRow(inst, rep, q, v) for q, v in {
                "length": 0.1, "width": 0.1, "height": true_h, "yaw": yaw, "mass": 0.2 if cls == "cup" else 0.3,
                "cavity_depth": 0.09 if cls == "cup" else 0.0, "oracle_flatness": 0.95 if cls == "box" else 0.0,
                "deformation": 0.001 * true_h / 0.05, "pad_compression": 0.005 * true_h / 0.05, "onset_angle": 0.25 * math.pi / 2, "onset_mode": 0,
            }.items()]
    with store.transaction() as conn:
        run = store.begin_run(conn, "acquire", config={}, config_hash="", seeds={})
        store.add_observations(records, run_id=run, conn=conn)
        store.add_ground_truth(truth, conn=conn)
    return store, catalog


def test_hand_computed_errors(twin_run):
    store, catalog = twin_run
    from rocs.evaluation.accuracy import class_shapes

    items, failures = comparisons(store, class_shapes(catalog))
    assert failures == {"roughness": 2}
    by = {(s.class_name, s.quantity): s for s in summarise(items)}
    assert by[("all", "heaviness")].mae == 0.0 and by[("all", "heaviness")].within == 1.0
    assert by[("cup", "extent_height")].mae == pytest.approx(1.0)  # mm
    assert by[("box", "extent_height")].mae == pytest.approx(3.5)
    assert by[("all", "extent_height")].within == 0.5 and by[("all", "extent_height")].worst_instance.startswith("box_1/")
    # A round cup's width ignores yaw; a box's footprint grows with it: 0.1 (cos + sin) of 0.1.
    assert by[("cup", "extent_width")].bias == pytest.approx(1.5)
    assert by[("box", "extent_width")].bias == pytest.approx(1000 * (0.1015 - 0.1 * (math.cos(0.1) + math.sin(0.1))))
    assert by[("cup", "hollowness")].mae == pytest.approx(0.05)
    assert by[("box", "hollowness")].mae == 0.0  # closed box: 0 on both sides
    assert by[("cup", "rigidity")].mae == pytest.approx(0.11 - 0.02)
    assert by[("cup", "rigidity_tool")].mae == pytest.approx(abs(0.11 - 0.12))
    assert by[("all", "roughness_slide")].n == 2 and by[("all", "roughness_slide")].mae == pytest.approx(0.01)
    assert by[("box", "flatness")].mae == pytest.approx(0.05)


def test_report_files_and_cli(twin_run, tmp_path):
    store, catalog = twin_run
    report = write_accuracy_report(store, tmp_path / "out", catalog=catalog)
    md = (tmp_path / "out" / "accuracy.md").read_text()
    assert "Size length is short by design" in md and "Rigidity includes the pad" in md
    reader = csv.DictReader((tmp_path / "out" / "accuracy.csv").open())
    rows = list(reader)
    # The columns users' scripts read; numbers at full precision.
    assert reader.fieldnames == ["class", "quantity", "unit", "n", "mae", "bias", "worst", "worst_instance", "target", "within_target"]
    assert {r["quantity"] for r in rows} >= {"heaviness", "extent_width", "hollowness", "rigidity_tool", "flatness"}
    box_height = next(r for r in rows if (r["class"], r["quantity"]) == ("box", "extent_height"))
    assert float(box_height["mae"]) == report.summaries[[(s.class_name, s.quantity) for s in report.summaries].index(("box", "extent_height"))].mae
    assert (box_height["unit"], box_height["n"], box_height["target"], box_height["within_target"]) == ("mm", "2", "3.0", "0.0")
    assert report.overall("heaviness").n == 4
    # The same section as a page of its own: the notes and both tables.
    page = (tmp_path / "out" / "accuracy.html").read_text()
    assert "Size length is short by design" in page and "Errors per class and quantity" in page and "box_1/" in page
    assert {p.name for p in report.paths} == {"accuracy.csv", "accuracy.md", "accuracy.html", "accuracy_overall.csv", "accuracy_overall.md"}
    result = CliRunner().invoke(app, ["evaluate", "accuracy", store.location, "--out", str(tmp_path / "cli"), "--catalog", str(catalog)])
    assert result.exit_code == 0, result.output
    assert "extent_height" in result.output and (tmp_path / "cli" / "accuracy.csv").exists()


def test_run_without_truth_is_refused(tmp_path):
    store = Store(tmp_path / "real", create=True)
    with pytest.raises(RocsError, match="no ground truth"):
        write_accuracy_report(store, tmp_path / "out", catalog=tmp_path / "missing.yaml")
    result = CliRunner().invoke(app, ["evaluate", "accuracy", str(tmp_path / "real"), "--out", str(tmp_path / "o"), "--catalog", str(tmp_path / "c.yaml")])
    assert result.exit_code == 2


def test_fidelity_sees_a_known_shift_in_one_class(tmp_path):
    from rocs.evaluation.samples import COLUMNS
    from rocs.synthetic import generate_values, write_rocs_layout

    values = generate_values(["cup", "box", "ball", "tray"], instances=4, repetitions=3, seed=1)
    shift = 0.25  # kg, on every heaviness value of the real side's cups
    shifted = {**values, "heaviness": {key: [v + shift if key[0].startswith("cup_") else v for v in vector] for key, vector in values["heaviness"].items()}}
    for name, data in (("a", values), ("b", shifted)):
        src = write_rocs_layout(tmp_path / f"csv_{name}", data)
        assert CliRunner().invoke(app, ["import-rocs", str(src), str(tmp_path / name)]).exit_code == 0
    report = write_fidelity_report(tmp_path / "a", tmp_path / "b", tmp_path / "fid")
    assert report.classes == ["ball", "box", "cup", "tray"]
    cup, heaviness = report.classes.index("cup"), COLUMNS.index("heaviness")
    untouched = np.ones(report.mean_diff.shape, dtype=bool)
    untouched[cup, heaviness] = False
    assert abs(report.mean_diff[untouched]).max() == 0.0 and abs(report.spread_diff[untouched]).max() == 0.0
    assert report.mean_diff[cup, heaviness] == pytest.approx(-shift, abs=1e-12)  # twin minus real
    # A shift moves the class mean, never its spread (up to rounding).
    assert report.spread_diff[cup, heaviness] == pytest.approx(0.0, abs=1e-12)
    rows = {r["class"]: r for r in csv.DictReader((tmp_path / "fid" / "fidelity_mean_diff.csv").open())}
    assert float(rows["cup"]["heaviness"]) == pytest.approx(-shift, abs=1e-12)
    assert all(float(rows[c]["heaviness"]) == 0.0 for c in ("ball", "box", "tray"))
    # With this seed the shifted cups (0.82 -> 1.07 kg) stay between the boxes and the balls:
    # no correlation sign and no class pair's shared dominant quality changes.
    assert report.sign_agreement == 1.0
    assert set(report.kb_agreement.values()) == {1.0}
    assert (tmp_path / "fid" / "fidelity.md").read_text().startswith("# Twin fidelity")
    headers = {name: next(csv.reader((tmp_path / "fid" / f"{name}.csv").open())) for name in (
        "fidelity_mean_diff", "fidelity_spread_diff", "fidelity_correlation_signs", "fidelity_kb_agreement")}
    assert headers == {"fidelity_mean_diff": ["class", *COLUMNS], "fidelity_spread_diff": ["class", *COLUMNS],
                       "fidelity_correlation_signs": ["column_a", "column_b", "r_twin", "r_real", "signs_agree"],
                       "fidelity_kb_agreement": ["property", "class_pairs_agreeing"]}
    kb = {r["property"]: float(r["class_pairs_agreeing"]) for r in csv.DictReader((tmp_path / "fid" / "fidelity_kb_agreement.csv").open())}
    assert kb == report.kb_agreement
    page = (tmp_path / "fid" / "fidelity.html").read_text()
    assert page.count("<section id=") == 5 and "Difference of class means (twin - real)" in page


def test_fidelity_with_one_repetition_notes_that_stability_needs_more(tmp_path):
    from rocs.synthetic import generate_values, write_rocs_layout

    one = write_rocs_layout(tmp_path / "one", generate_values(["cup", "box", "ball"], instances=3, repetitions=1, seed=2))
    many = write_rocs_layout(tmp_path / "many", generate_values(["cup", "box", "ball"], instances=3, repetitions=3, seed=3))
    for src, name in ((one, "a"), (many, "b")):
        assert CliRunner().invoke(app, ["import-rocs", str(src), str(tmp_path / name)]).exit_code == 0
    result = CliRunner().invoke(app, ["evaluate", "fidelity", str(tmp_path / "a"), str(tmp_path / "b"), "--out", str(tmp_path / "fid")])
    assert result.exit_code == 0, result.output
    text = (tmp_path / "fid" / "fidelity.md").read_text()
    assert "stability needs repetitions" in text  # the twin side, one repetition
    assert "**Mean variance" in text  # the real side's table
    assert (tmp_path / "fid" / "fidelity_stability_real.csv").is_file() and not (tmp_path / "fid" / "fidelity_stability_twin.csv").exists()
    assert "KB agreement" in result.output
