"""The catalog identification reads the real dataset through rocs.dataset's checks."""

from __future__ import annotations

import csv
import shutil
import statistics

import pytest

from rocs.calibrate import _medians, calibrate
from rocs.core.errors import RocsError
from rocs_testing import REAL_DATASET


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
