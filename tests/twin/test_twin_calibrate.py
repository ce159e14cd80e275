"""The catalog identification reads the real dataset through rocs.dataset's checks, writes
the committed catalog, and measures a run's residuals against its targets."""

from __future__ import annotations

import csv
import shutil
import statistics

import pytest

from typer.testing import CliRunner

from acquisition.twin.catalog import load_catalog
from acquisition.twin.variation import load_variation, variation_path
from rocs.config import AcquisitionConfig
from rocs.calibrate import LID_DEPTH, MAX_STRAIN, MIN_RIM, ROUGHNESS_LAG, STOP_FORCE_RATIO, _locations, _medians, calibrate, main, press_force_limit, residuals, side_widening
from rocs.cli import app
from rocs.core.errors import RocsError
from rocs_testing import CATALOG, REAL_DATASET


def test_medians_are_those_of_the_files():
    with open(REAL_DATASET / "weight.csv", newline="") as fh:
        rows = [r for r in csv.reader(fh)][1:]
    cup_1 = [float(r[1]) for r in rows if r[0].rsplit("_", 1)[0] == "cup_1"]
    assert len(cup_1) == 10
    medians = _medians(REAL_DATASET)
    assert medians["cup_1"]["heaviness"] == [statistics.median(cup_1)]
    assert len(medians) == 110 and len(medians["cup_1"]["size"]) == 3


def test_a_malformed_dataset_is_refused_where_it_is_wrong(tmp_path):
    data = tmp_path / "data"
    shutil.copytree(REAL_DATASET, data)
    lines = (data / "rigidity.csv").read_text().splitlines()
    lines[5] = lines[5].split(",")[0] + ",stiff"
    (data / "rigidity.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(RocsError, match=r"rigidity\.csv:6: column rigidity of .* is 'stiff', not a number"):
        calibrate(data)


def test_locations_are_the_means_or_medians_of_the_files():
    with open(REAL_DATASET / "roughness.csv", newline="") as fh:
        rows = [r for r in csv.reader(fh)][1:]
    box = [float(r[1]) for r in rows if r[0].rsplit("_", 1)[0] == "metal_box_4"]
    assert len(box) == 10 and statistics.fmean(box) - statistics.median(box) > 0.03  # one repetition slid at 0.57
    assert _locations(REAL_DATASET)["metal_box_4"]["roughness"] == [statistics.fmean(box)]
    assert _locations(REAL_DATASET, "median")["metal_box_4"]["roughness"] == [statistics.median(box)]
    with pytest.raises(RocsError, match="location 'mode' is not one of mean, median"):
        _locations(REAL_DATASET, "mode")


def test_the_committed_catalog_is_what_the_calibration_writes(tmp_path):
    out = tmp_path / "household.yaml"
    main(["--out", str(out)])
    assert out.read_text() == CATALOG.read_text()
    catalog = load_catalog(out)
    # A closed cup whose real top plane was rejected has its lid LID_DEPTH under the rim;
    # the sponges are not capped below their real deformation.
    _, _, cup_4 = catalog.instance("cup_4")
    assert cup_4.size[2] - cup_4.floor == pytest.approx(LID_DEPTH, abs=1e-4)
    _, _, cup_1 = catalog.instance("cup_1")
    assert cup_1.size[2] - cup_1.floor > 0.05  # an open cup: its floor where the real marker was
    assert MAX_STRAIN > max(v["rigidity"][0] for i, v in _locations(REAL_DATASET).items() if i.startswith("sponge_"))


def test_an_instances_press_force_depends_on_its_height_alone():
    # Each instance's estimate once came from a solve started at the previous instance's
    # solution: one class's change moved every later class's stiffness.
    first = press_force_limit(0.05, 8.0)
    press_force_limit(0.21, 8.0)
    press_force_limit(0.012, 8.0)
    assert press_force_limit(0.05, 8.0) == first
    assert press_force_limit(0.21, 8.0) != first  # the force does depend on the height


def test_cups_keep_their_real_proportions_and_a_rim_for_the_cavity_marker():
    catalog = load_catalog(CATALOG)
    real = _locations(REAL_DATASET)
    widening = side_widening(load_variation(variation_path(CATALOG)), AcquisitionConfig())
    assert 0.005 < widening < 0.02  # metres: 3 px at each edge, about 1.1 m away
    shown = []
    for cls in ("cup", "to_go_cup"):
        for inst in catalog.classes[cls].instances:
            length, width, height = inst.size
            rim = length  # the rim's diameter; a handle adds to the width only
            assert rim >= MIN_RIM - 1e-4
            ln, wn, hn = real[inst.name]["size"]
            # What the side camera measures: the width plus the sensor's fattening.
            seen_width = width + widening
            assert seen_width / height == pytest.approx(max(ln, wn) / hn if cls == "to_go_cup" or not inst.handle else wn / hn, rel=0.02)
            shown.append(inst.handle)
    # Only cups whose real length is well short of their width show a handle.
    assert 0 < sum(shown) < 10


def test_residuals_of_a_run_that_is_the_real_data_are_nil(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    for path in REAL_DATASET.glob("*.csv"):
        lines = path.read_text().splitlines()
        data.joinpath(path.name).write_text("\n".join([lines[0], *[ln for ln in lines[1:] if ln.startswith(("cup_", "sponge_"))]]) + "\n")
    assert CliRunner().invoke(app, ["import-rocs", str(data), str(tmp_path / "run")]).exit_code == 0
    same = residuals(tmp_path / "run", REAL_DATASET, "mean")
    assert set(same) == {"cup", "sponge"} and same["cup"]["n"] == 10
    for cls, r in same.items():
        assert r["roughness_bias"] == pytest.approx(0.0, abs=1e-12) and r["rigidity_ratio"] == pytest.approx(1.0, abs=1e-12)
        assert r["roughness_lag"] == pytest.approx(ROUGHNESS_LAG[cls]) and r["stop_force_ratio"] == pytest.approx(STOP_FORCE_RATIO[cls])
    # Against medians the run's means miss by mean - median, instance by instance.
    medians, means = _locations(REAL_DATASET, "median"), _locations(REAL_DATASET, "mean")
    by_median = residuals(tmp_path / "run", REAL_DATASET, "median")
    sponges = [i for i in medians if i.startswith("sponge_")]
    expected = statistics.fmean(means[i]["roughness"][0] - medians[i]["roughness"][0] for i in sponges)
    assert by_median["sponge"]["roughness_bias"] == pytest.approx(expected, abs=1e-12)
