"""Knowledge generation at 10^4, 10^5 and 10^6 generated instances: before and after.

``before`` is how every property was clustered until the exact 1-D method: 100 k-means
restarts on all rows (``method: kmeans``, ``restart_sample: null``); ``after`` is the
default (the exact optimum for one-dimensional properties; above 20 000 instances the
restarts of the others on a seeded sample, refined on all rows). Both cluster the same
per-instance values, drawn like :mod:`rocs.synthetic`'s (11 classes, instances scattered
around a centre per class), and derive holds and memberships (``generate``). ``before``
at 10^6 takes about 20 minutes here and runs only when asked (``--before-max``).

Then the whole ``build_kb`` from a generated SQLite store at ``--store-sizes`` (the store
is written first by :func:`rocs.synthetic.store_generated`, not timed, and kept in
``--store-dir`` for the next run when given), each measurement in a fresh process so its
peak memory is its own: once step by step (reading the measured values, generating,
writing the knowledge and making the KB: the steps ``build_kb`` runs), once ``build_kb``
itself; then a rebuild (replacing that knowledge), ``load_kb`` (what ``rocs serve`` and
the API do on start) and the store's size on disk. Wall and CPU seconds (the process's
user + system time: the machine is shared, and the load average is printed).

``--quality`` also compares, per multi-dimensional property at ``--quality-size``, the
inertia of the sampled restarts with that of 100 restarts on all rows.

Run: ``.venv/bin/python benchmarks/bench_knowledge.py [--sizes 10000,100000,1000000]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.knowledge import build_kb, generate, generate_with_fits, instance_values, load_kb, subcategorizer, write_kb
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


def _clock() -> tuple[float, float]:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return time.perf_counter(), usage.ru_utime + usage.ru_stime


def _since(start: tuple[float, float]) -> tuple[float, float]:
    now = _clock()
    return now[0] - start[0], now[1] - start[1]


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # kilobytes on Linux


def _steps(store_dir: Path) -> dict:
    """build_kb's steps one by one: read, generate, write (with the KB made from memory)."""
    out = {}
    with Store(store_dir) as store:
        start = _clock()
        classes, tables = instance_values(store, AFTER.aggregation)
        out["read"] = _since(start)
        start = _clock()
        generated = generate_with_fits(classes, tables, AFTER)
        out["generate"] = _since(start)
        start = _clock()
        kb = write_kb(store, generated, classes, AFTER, config_hash="bench")
        out["write"] = _since(start)
    out["instances"] = len(kb.holds)
    out["holds"] = sum(map(len, kb.holds.values()))
    return out


def _whole(store_dir: Path) -> dict:
    """build_kb, its peak memory and the store's size; then a rebuild and load_kb."""
    out = {"size_before_mb": (store_dir / "store.sqlite").stat().st_size / 1e6}
    with Store(store_dir) as store:
        start = _clock()
        kb = build_kb(store, AFTER, config_hash="bench")
        out["total"] = _since(start)
        out["peak_rss_mb"] = _peak_rss_mb()
        out["size_after_mb"] = (store_dir / "store.sqlite").stat().st_size / 1e6
        del kb
        start = _clock()
        build_kb(store, AFTER, config_hash="bench")
        out["rebuild"] = _since(start)
        start = _clock()
        load_kb(store)
        out["load_kb"] = _since(start)
    return out


CHILDREN = {"steps": _steps, "whole": _whole}


def _generated_store(n: int, store_dir: Path) -> Path:
    """A store of ``n`` generated instances (one repetition) under ``store_dir``, made once."""
    path = store_dir / f"generated-{n}"
    if not (path / "store.sqlite").exists():
        made = path.with_name(path.name + ".partial")
        shutil.rmtree(made, ignore_errors=True)
        with Store(made, create=True) as store:
            store_generated(store, [f"class_{c}" for c in range(N_CLASSES)], -(-n // N_CLASSES))
        made.rename(path)
    return path


def store_builds(n: int, store_dir: Path | None) -> None:
    """Print build_kb's figures at ``n`` instances (each measurement in its own process, on a
    fresh copy of the generated store)."""
    with tempfile.TemporaryDirectory(prefix="bench-knowledge-") as tmp:
        source = _generated_store(n, store_dir or Path(tmp))
        figures = {}
        for measurement in ("steps", "whole"):
            copy = Path(tmp) / measurement
            shutil.rmtree(copy, ignore_errors=True)
            copy.mkdir()
            shutil.copy(source / "store.sqlite", copy / "store.sqlite")
            proc = subprocess.run([sys.executable, __file__, "--child", measurement, str(copy)], capture_output=True, text=True, check=True)
            figures.update(json.loads(proc.stdout.splitlines()[-1]))
            shutil.rmtree(copy)
    prefix = f"knowledge_build_kb_store_{n}_instances"
    for step in ("read", "generate", "write", "total", "rebuild", "load_kb"):
        wall, cpu = figures[step]
        print(f"{prefix}_{step}: {wall:.2f} s ({cpu:.2f} CPU-s)", flush=True)
    print(f"{prefix}_peak_rss: {figures['peak_rss_mb']:.0f} MB ({figures['instances']} instances, {figures['holds']} holds rows, SQLite)")
    print(f"{prefix}_store_size: {figures['size_after_mb']:.0f} MB (measurements only: {figures['size_before_mb']:.0f} MB)")
    print(f"load_average_1min: {os.getloadavg()[0]:.2f}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="10000,100000,1000000")
    parser.add_argument("--before-max", type=int, default=100_000, help="measure the old method up to this many instances")
    parser.add_argument("--store-sizes", default="10000", help="build_kb from a generated store at these sizes ('' for none)")
    parser.add_argument("--quality", action="store_true", help="compare sampled restarts with 100 full restarts")
    parser.add_argument("--quality-size", type=int, default=100_000)
    parser.add_argument("--store-dir", type=Path, help="keep the generated stores here and reuse them (default: a temporary folder)")
    parser.add_argument("--child", nargs=2, metavar=("MEASUREMENT", "STORE_DIR"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(CHILDREN[args.child[0]](Path(args.child[1]))))
        return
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
        store_builds(n, args.store_dir)
    if args.quality:
        quality(args.quality_size)


if __name__ == "__main__":
    main()
