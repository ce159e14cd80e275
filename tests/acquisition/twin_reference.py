"""The stored values of a small fixed-seed twin acquisition, as JSON.

``python tests/acquisition/twin_reference.py OUT.json [--variation]`` (from the repository
root, with the code to be recorded first on the path) acquires two classes x one instance x one
repetition on the twin with the default configuration and writes every stored
observation, measurement and ground-truth row. ``tests/data/twin_reference.json`` was
made this way at commit ab8af25 and ``twin_reference_54fc479.json`` at 54fc479 (before
the acquisition layers were reorganised); ``test_acq_reference.py`` acquires again and
compares, so a refactoring that changes one stored number fails.

The objects are those of ``tests/data/twin_reference_catalog.yaml``, the household catalog
as it was identified when the references were made (from real medians, before the
per-class rig corrections of rocs.calibrate's fourth step): the references pin the twin's
code, and a new identification of the catalog is not a refactoring. That catalog has no
variation file beside it, so the twin varies as it did before variation files existed;
``--variation`` acquires with ``tests/data/twin_reference_variation.yaml`` beside a copy
of it instead (``twin_reference_variation.json``): the variation file first shipped
(b448d4c), frozen for the same reason, since calibration refits the shipped one. Its
JSON was made again when the object's own sources stopped disturbing the table pixels
around the object (``ABOVE_TABLE`` in acquisition/twin/backend.py; a fix, not a refactoring).
"""

from __future__ import annotations

import json
import sqlite3
import sys
import tempfile
from pathlib import Path

REFERENCE_CLASSES = ["cup", "plate"]
ROOT = Path(__file__).resolve().parents[2]


def stored_values(run_dir: Path) -> dict:
    """Observations, measurements and ground truth of ``run_dir``'s store, in a stable
    order, read with SQL (so the reading does not depend on the store's Python API)."""
    conn = sqlite3.connect(Path(run_dir) / "store.sqlite")
    try:
        observations = conn.execute(
            "SELECT o.instance, o.repetition, o.experiment, o.backend, o.seed, o.status, o.reason "
            "FROM observations o ORDER BY o.instance, o.repetition, o.experiment"
        ).fetchall()
        measurements = conn.execute(
            "SELECT o.instance, o.repetition, o.experiment, m.property, m.dimension, m.value, m.status, m.reason "
            "FROM measurements m JOIN observations o ON m.observation_id = o.id "
            "ORDER BY o.instance, o.repetition, m.property, m.dimension"
        ).fetchall()
        truth = conn.execute("SELECT instance, repetition, quantity, value FROM ground_truth ORDER BY instance, repetition, quantity").fetchall()
    finally:
        conn.close()
    return {"observations": [list(r) for r in observations], "measurements": [list(r) for r in measurements], "ground_truth": [list(r) for r in truth]}


def acquire_reference(run_dir: Path, variation: bool = False) -> dict:
    """Acquire the reference selection into ``run_dir`` and return its stored values; with
    ``variation``, with the reference variation file beside a copy of the reference catalog."""
    import shutil

    from acquisition.twin.variation import variation_path
    from rocs.config import load_config
    from rocs.pipeline import acquire

    catalog = ROOT / "tests" / "data" / "twin_reference_catalog.yaml"
    if variation:
        beside = Path(run_dir).parent / f"{Path(run_dir).name}-catalog"
        beside.mkdir(parents=True, exist_ok=True)
        catalog = Path(shutil.copy(catalog, beside / catalog.name))
        shutil.copy(ROOT / "tests" / "data" / "twin_reference_variation.yaml", variation_path(catalog))
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": catalog})})
    acquire(cfg, run_dir, classes=REFERENCE_CLASSES, instances=1, repetitions=1)
    return stored_values(run_dir)


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        values = acquire_reference(Path(tmp) / "run", variation="--variation" in sys.argv[2:])
    Path(sys.argv[1]).write_text(json.dumps(values, indent=1) + "\n")
