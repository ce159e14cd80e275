"""Generated property data in the RoCS layout, for tests and benchmarks.

Each class gets a centre per physical property dimension; instances scatter around it and
repetitions scatter around the instance, with a seeded generator. The values are not a
model of any real object: they exist to exercise import, knowledge generation and export
at sizes the real dataset does not reach (10^5 instances).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from rocs.dataset import INSTANCE_COLUMN, file_name, write_csv
from rocs.properties import PHYSICAL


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
                        v = np.round(v * 2.0, 3)  # kilograms at the scale's 1 g resolution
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
