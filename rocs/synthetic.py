"""Generated property data in the RoCS layout, for tests and benchmarks.

Each class gets a centre per physical property dimension; instances scatter around it and
repetitions scatter around the instance, with a seeded generator. The values are not a
model of any real object: they exist to exercise import, knowledge generation and export
at sizes the real dataset does not reach (10^5 instances); :func:`store_generated` writes
straight into a store, for sizes (10^6 instances) where writing CSV files first would cost
more than what is measured.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rocs.core.status import Status
from rocs.dataset import IMPORT_BACKEND, INSTANCE_COLUMN, file_name, write_csv
from rocs.properties import PHYSICAL
from rocs.core.records import ObservationRecord
from rocs.store import Store


def generate_values(classes: list[str], instances: int, repetitions: int, seed: int = 0) -> dict[str, dict[tuple[str, int], list[float]]]:
    """Per-property values ``{property: {(instance, repetition): [values]}}``.

    Args:
        classes: class names.
        instances: instances per class, named ``<class>_<1..instances>``.
        repetitions: repetitions per instance, numbered from 1.
        seed: seed of the generator.
    """
    rng = np.random.default_rng(seed)
    out: dict[str, dict[tuple[str, int], list[float]]] = {p: {} for p in PHYSICAL}
    for cls in classes:
        centres = {p: rng.uniform(0.05, 0.95, len(d.dimensions)) for p, d in PHYSICAL.items()}
        for n in range(1, instances + 1):
            instance = f"{cls}_{n}"
            inst = {p: np.clip(c + rng.normal(0, 0.05, len(c)), 0, 1) for p, c in centres.items()}
            for r in range(1, repetitions + 1):
                for p, base in inst.items():
                    v = np.clip(base + rng.normal(0, 0.01, len(base)), 0, 1)
                    if p == "size":
                        v = v / v.max()  # size is normalised by its largest dimension
                    if p == "heaviness":
                        # kilograms at the scale's 1 g resolution; an object weighs at least that
                        v = np.maximum(np.round(v * 2.0, 3), 0.001)
                    out[p][(instance, r)] = [float(x) for x in v]
    return out


def write_rocs_layout(out: Path, values: dict[str, dict[tuple[str, int], list[float]]]) -> Path:
    """Write values from :func:`generate_values` as one CSV per physical property."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    for prop, rows in values.items():
        lines = [[f"{instance}_{repetition}", *map(repr, vector)] for (instance, repetition), vector in rows.items()]
        write_csv(out / file_name(prop), [INSTANCE_COLUMN, *PHYSICAL[prop].dimensions], lines)
    return out


def generate_rocs_dataset(out: Path, classes: list[str], instances: int, repetitions: int, seed: int = 0) -> Path:
    """Generate and write a dataset in the RoCS layout; return its directory."""
    return write_rocs_layout(out, generate_values(classes, instances, repetitions, seed))


def store_generated(store: Store, classes: list[str], instances: int, repetitions: int = 1, seed: int = 0, *, batch: int = 20_000) -> int:
    """Store generated observations for ``instances`` per class in one import run.

    The same model as :func:`generate_values` (class centres, instance and repetition
    scatter, size normalised, heaviness at 1 g), drawn array-wise, so the numbers differ
    from it for the same seed. One transaction: an interrupted generation stores nothing.

    Returns:
        The number of observations stored (instances x repetitions x 4 experiments).
    """
    rng = np.random.default_rng(seed)
    names = [f"{cls}_{n}" for cls in classes for n in range(1, instances + 1)]
    class_of = np.repeat(np.arange(len(classes)), instances)
    stored = 0
    with store.transaction() as conn:
        run_id = store.begin_run(conn, "import-rocs", config={}, config_hash="generated", seeds={"synthetic": seed},
                                 details={"source": f"generated: {len(classes)} classes x {instances} instances x {repetitions} repetitions"})
        values = {}
        for prop, d in PHYSICAL.items():
            centres = rng.uniform(0.05, 0.95, (len(classes), len(d.dimensions)))
            base = np.clip(centres[class_of] + rng.normal(0, 0.05, (len(names), len(d.dimensions))), 0, 1)
            reps = np.clip(base[:, None, :] + rng.normal(0, 0.01, (len(names), repetitions, len(d.dimensions))), 0, 1)
            if prop == "size":
                reps = reps / reps.max(axis=2, keepdims=True)
            if prop == "heaviness":
                reps = np.round(reps * 2.0, 3)
            values[prop] = reps
        for start in range(0, len(names), batch):
            records = []
            for i in range(start, min(start + batch, len(names))):
                for r in range(repetitions):
                    for experiment in ("rigidity", "roughness", "visual", "weight"):
                        measured = {
                            (prop, dim): (float(values[prop][i, r, j]), Status.OK, "")
                            for prop, d in PHYSICAL.items() if d.experiment == experiment
                            for j, dim in enumerate(d.dimensions)
                        }
                        records.append(ObservationRecord(names[i], classes[class_of[i]], r + 1, experiment, IMPORT_BACKEND, None, Status.OK, "", measured))
            stored += store.add_observations(records, run_id=run_id, conn=conn)[0]
    return stored

