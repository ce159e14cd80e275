"""A fixed-seed twin acquisition stores exactly the values it stored before.

``tests/data/twin_reference.json`` was made by ``twin_reference.py`` at commit ab8af25 (the
main line the reorganisation was rebased onto) and is compared exactly;
``twin_reference_54fc479.json`` was made at 54fc479, before the architecture work began:
every row of it is still stored, with the same value (the absolute-scale extensions that
landed in between only add rows). Both date from before the twin's variation file
(``config/catalog/household_variation.yaml``, issue 17); the reference catalog
(``twin_reference_catalog.yaml``) has none beside it, which is how the twin without that
file must still behave.
``twin_reference_variation.json`` holds the same acquisition with the variation file first
shipped (b448d4c, frozen as ``tests/data/twin_reference_variation.yaml``: calibration refits
the shipped one, which is not a refactoring): its values differ from the first file's in every
repetition-dependent quantity (placement-independent ones such as the scale's stay), on
purpose.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from twin_reference import acquire_reference

DATA = Path(__file__).resolve().parents[1] / "data"


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    return json.loads(json.dumps(acquire_reference(tmp_path_factory.mktemp("reference") / "run")))  # the file's float round trip


@pytest.fixture(scope="module")
def stored_with_variation(tmp_path_factory):
    return json.loads(json.dumps(acquire_reference(tmp_path_factory.mktemp("reference-variation") / "run", variation=True)))


def test_twin_acquisition_stores_the_reference_values(stored):
    expected = json.loads((DATA / "twin_reference.json").read_text())
    assert len(expected["measurements"]) >= 20 and len(expected["ground_truth"]) >= 20
    for table in ("observations", "measurements", "ground_truth"):
        assert stored[table] == expected[table], table


def test_the_values_stored_before_the_architecture_work_are_all_still_stored(stored):
    before = json.loads((DATA / "twin_reference_54fc479.json").read_text())
    for table in ("observations", "measurements", "ground_truth"):
        now = {tuple(row) for row in stored[table]}
        assert [row for row in before[table] if tuple(row) not in now] == [], table


def test_with_the_reference_variation_the_twin_stores_its_reference_values(stored, stored_with_variation):
    expected = json.loads((DATA / "twin_reference_variation.json").read_text())
    for table in ("observations", "measurements", "ground_truth"):
        assert stored_with_variation[table] == expected[table], table
    # The variation changes what the repetition measured, not what was measured.
    assert stored_with_variation["observations"] == stored["observations"]
    keys = lambda rows: [tuple(r[:5]) for r in rows]  # noqa: E731
    assert keys(stored_with_variation["measurements"]) == keys(stored["measurements"])
    assert stored_with_variation["measurements"] != stored["measurements"]
