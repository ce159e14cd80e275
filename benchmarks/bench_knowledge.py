"""Knowledge generation at 10^4, 10^5 and 10^6 generated instances: before and after.

``before`` is how every property was clustered until the exact 1-D method: 100 k-means
restarts on all rows (``method: kmeans``, ``restart_sample: null``); ``after`` is the
default (the exact optimum for one-dimensional properties; above 20 000 instances the
restarts of the others on a seeded sample, refined on all rows). Both cluster the same
per-instance values, drawn like :mod:`rocs.synthetic`'s (11 classes, instances scattered
around a centre per class), and derive holds and memberships (``generate``). ``before``
at 10^6 takes about 20 minutes here and runs only when asked (``--before-max``).

Then the whole ``build_kb`` (reading a generated store, clustering, writing qualities,
holds and memberships in one transaction, loading the KB back) at ``--store-sizes``; the
store is written first by :func:`rocs.synthetic.store_generated` (not timed).

``--quality`` also compares, per multi-dimensional property at ``--quality-size``, the
inertia of the sampled restarts with that of 100 restarts on all rows.

Run: ``.venv/bin/python benchmarks/bench_knowledge.py [--sizes 10000,100000,1000000]``.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.knowledge import build_kb, generate, subcategorizer
from rocs.knowledge.generation import PropertyTable
from rocs.properties import ALL, PHYSICAL
from rocs.store import Store
from rocs.synthetic import store_generated

BEFORE = KnowledgeConfig(method="kmeans", restart_sample=None)
AFTER = KnowledgeConfig()
N_CLASSES = 11


def tables_for(n_instances: int, seed: int = 0) -> tuple[dict[str, str], dict[str, PropertyTable]]:
    """``n_instances`` instances (``class_<c>_<i>``) and every property's per-instance values."""
    rng = np.random.default_rng(seed)
    class_of = np.arange(n_instances) % N_CLASSES
    names = [f"class_{c}_{i // N_CLASSES + 1}" for i, c in enumerate(class_of)]
    physical = {}
    for prop, d in PHYSICAL.items():
        centres = rng.uniform(0.05, 0.95, (N_CLASSES, len(d.dimensions)))
        values = np.clip(centres[class_of] + rng.normal(0, 0.05, (n_instances, len(d.dimensions))), 0, 1)
        if prop == "size":
            values = values / values.max(axis=1, keepdims=True)
        if prop == "heaviness":
            values = np.round(values * 2.0, 3)  # kilograms at the scale's 1 g resolution
        physical[prop] = dict(zip(d.dimensions, values.T))
    tables = {}
    for prop in ALL.values():
        if prop.is_physical:
            columns = [physical[prop.name][d] for d in prop.dimensions]
        else:
            columns = [sign * physical[p][d] for p, d, sign in prop.composition]
        tables[prop.name] = PropertyTable(prop.name, names, np.column_stack(columns))
    return {name: f"class_{c}" for name, c in zip(names, class_of)}, tables


def timed_generate(n: int, config: KnowledgeConfig) -> float:
    classes, tables = tables_for(n)
    start = time.perf_counter()
    qualities, holds, memberships = generate(classes, tables, config)
    elapsed = time.perf_counter() - start
    print(f"  n={n}: {len(qualities)} qualities, {len(holds)} holds, {len(memberships)} memberships in {elapsed:.2f} s", flush=True)
    return elapsed


def quality(n: int) -> None:
    _, tables = tables_for(n)
    for prop, table in tables.items():
        if table.values.shape[1] == 1:
            continue
        full = subcategorizer(BEFORE, 4).fit(table.values)
        sampled = subcategorizer(AFTER, 4).fit(table.values)
        rel = (sampled.inertia_ - full.inertia_) / full.inertia_
        same = float((sampled.labels_ == full.labels_).mean())
        print(f"knowledge_sampled_restarts_inertia_vs_full_{prop}_{n}: {rel:+.2e} relative ({same:.5f} of labels equal)", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="10000,100000,1000000")
    parser.add_argument("--before-max", type=int, default=100_000, help="measure the old method up to this many instances")
    parser.add_argument("--store-sizes", default="10000", help="build_kb from a generated store at these sizes ('' for none)")
    parser.add_argument("--quality", action="store_true", help="compare sampled restarts with 100 full restarts")
    parser.add_argument("--quality-size", type=int, default=100_000)
    args = parser.parse_args()
    print(f"load_average_1min: {os.getloadavg()[0]:.2f}")
    sizes = [int(s) for s in args.sizes.split(",") if s]
    before, after = {}, {}
    for n in sizes:
        print(f"after (method auto, restart_sample {AFTER.restart_sample}):", flush=True)
        after[n] = timed_generate(n, AFTER)
        if n <= args.before_max:
            print("before (100 restarts on all rows for every property):", flush=True)
            before[n] = timed_generate(n, BEFORE)
    for n in sizes:
        print(f"knowledge_generation_{n}_instances: {after[n]:.3f} s")
        if n in before:
            print(f"knowledge_generation_{n}_instances_before: {before[n]:.3f} s")
            print(f"knowledge_generation_{n}_instances_speedup: {before[n] / after[n]:.1f} x")
    for a, b in zip(sizes, sizes[1:]):
        exponent = np.log(after[b] / after[a]) / np.log(b / a)  # time ~ n^exponent
        print(f"knowledge_generation_growth_{a}_to_{b}: {after[b] / after[a]:.1f} x (exponent {exponent:.2f})")
    for n in [int(s) for s in args.store_sizes.split(",") if s]:
        with tempfile.TemporaryDirectory(prefix="bench-knowledge-") as tmp:
            with Store(Path(tmp), create=True) as store:
                store_generated(store, [f"class_{c}" for c in range(N_CLASSES)], -(-n // N_CLASSES))
                start = time.perf_counter()
                kb = build_kb(store, AFTER, config_hash="bench")
                elapsed = time.perf_counter() - start
        print(f"knowledge_build_kb_store_{n}_instances: {elapsed:.3f} s ({len(kb.holds)} instances, SQLite)", flush=True)
    if args.quality:
        quality(args.quality_size)


if __name__ == "__main__":
    main()
