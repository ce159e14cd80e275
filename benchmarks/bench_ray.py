"""Acquisition throughput against the number of Ray workers (issue 11).

A generated catalog (``--classes`` classes x ``--instances`` instances, seed 0) is acquired
with one repetition per instance: once with the local executor (1 process) as the
reference, then on Ray with each worker count of ``--workers``, each into a fresh SQLite
store. Figures: wall seconds and repetitions per second (one repetition = the four
experiments of one instance, extracted and stored) for each, the steady rate once every
worker has delivered its first result (actor start-up excluded), the speed-up over one Ray
worker, and whether every Ray run stored exactly the local run's values (a run that does
not makes this script fail).

Without ``--address`` a local Ray with max(--workers) CPUs is started here (its start-up
time is a figure of its own); ``--address HOST:PORT`` measures a real cluster instead.
The machine's load average is printed first: on a shared machine wall times are higher.

Run: ``.venv/bin/python benchmarks/bench_ray.py [--workers 1,2] [--classes 3 --instances 3]``.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

from acquisition.catalog_generate import generate_catalog, write_catalog
from acquisition.twin.catalog import load_catalog
from rocs.config import load_config
from rocs.pipeline import acquire
from rocs.ray_executor import connect
from rocs.store import Store

ROOT = Path(__file__).resolve().parents[1]


def _values(run_dir: Path) -> list[dict]:
    with Store(run_dir) as store:
        return store.measurements(include_failed=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", default="1,2", help="comma-separated Ray worker counts")
    parser.add_argument("--classes", type=int, default=3)
    parser.add_argument("--instances", type=int, default=3, help="instances per class")
    parser.add_argument("--address", default=None, help="Ray cluster (auto or HOST:PORT); default: a local one")
    args = parser.parse_args()
    counts = [int(w) for w in args.workers.split(",")]
    print(f"load_average_1min: {os.getloadavg()[0]:.2f}")
    print(f"cpus: {os.cpu_count()} cores")

    tmp = Path(tempfile.mkdtemp(prefix="bench-ray-"))
    catalog = tmp / "catalog.yaml"
    write_catalog(generate_catalog(load_catalog(ROOT / "config" / "catalog" / "household.yaml"), args.classes, args.instances, seed=0), catalog)
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": catalog})})
    jobs = args.classes * args.instances
    print(f"jobs: {jobs} repetitions")

    t0 = time.perf_counter()
    acquire(cfg, tmp / "local", repetitions=1, workers=1)
    local_wall = time.perf_counter() - t0
    print(f"local_1_process_wall: {local_wall:.1f} s")
    print(f"local_1_process_throughput: {jobs / local_wall:.3f} repetitions/s")
    reference = _values(tmp / "local")

    t0 = time.perf_counter()
    ray, _ = connect(args.address, max(counts))
    print(f"ray_connect_or_start: {time.perf_counter() - t0:.1f} s")
    print(f"ray_cluster_cpus: {int(ray.cluster_resources().get('CPU', 0))} cpus")
    walls = {}
    identical = True
    for n in counts:
        stamps: list[float] = []
        t0 = time.perf_counter()
        acquire(cfg, tmp / f"ray{n}", repetitions=1, workers=n, executor="ray", on_result=lambda *_: stamps.append(time.perf_counter()))
        walls[n] = time.perf_counter() - t0
        print(f"ray_{n}_workers_wall: {walls[n]:.1f} s")
        print(f"ray_{n}_workers_throughput: {jobs / walls[n]:.3f} repetitions/s")
        if len(stamps) > n:
            # From the first n results on: actors built, imports done, every worker busy.
            steady = (len(stamps) - n) / (stamps[-1] - stamps[n - 1])
            print(f"ray_{n}_workers_steady_throughput: {steady:.3f} repetitions/s")
        if _values(tmp / f"ray{n}") != reference:
            identical = False
            print(f"ray_{n}_workers_values_differ_from_local: 1 flag", file=sys.stderr)
    base = walls[counts[0]]
    for n in counts[1:]:
        print(f"ray_{n}_workers_speedup_over_{counts[0]}: {base / walls[n]:.2f} x")
    print(f"ray_values_identical_to_local: {int(identical)} flag")
    ray.shutdown()
    return 0 if identical else 1


if __name__ == "__main__":
    sys.exit(main())
