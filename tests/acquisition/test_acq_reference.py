"""A fixed-seed twin acquisition stores exactly the values it stored before the
acquisition layers were reorganised (``tests/data/twin_reference.json``, made at commit
54fc479 by ``twin_reference.py``)."""

from __future__ import annotations

import json
from pathlib import Path

from twin_reference import acquire_reference

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "twin_reference.json"


def test_twin_acquisition_stores_the_reference_values(tmp_path):
    expected = json.loads(REFERENCE.read_text())
    got = json.loads(json.dumps(acquire_reference(tmp_path / "run")))  # the same float round trip as the file
    assert len(expected["measurements"]) >= 20 and len(expected["ground_truth"]) >= 20
    for table in ("observations", "measurements", "ground_truth"):
        assert got[table] == expected[table], table
