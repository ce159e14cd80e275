"""Store write throughput: SQLite against a shared PostgreSQL store, one writer and several.

A throwaway PostgreSQL server (Debian's ``postgresql``; the same helper the scale tests
use) is started here on a free port and stopped at the end. Generated RoCS-layout data
(``--classes`` x ``--instances`` x ``--repetitions``, four experiment records per instance
and repetition) is imported with :func:`rocs.dataset.import_rocs`:

- into SQLite and into PostgreSQL, one writer: observations per second, and the re-import
  (everything already stored, compared value by value and skipped);
- into one PostgreSQL store by ``--writers`` processes at once, each with its own dataset:
  the aggregate rate. Writers take the store's write lock in turn, so the aggregate is
  bounded by one writer's insert rate; what runs in parallel is reading and validating.

Run: ``.venv/bin/python benchmarks/bench_store.py [--writers 4]``.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from rocs.dataset import import_rocs
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "scale"))
from scale_postgres import PostgresServer  # noqa: E402

WRITER = """
import sys
from rocs.dataset import import_rocs
from rocs.store import Store
with Store(sys.argv[1], create=True) as store:
    import_rocs(sys.argv[2], store, config_json={}, config_hash="bench")
"""


def _import(location: str, src: Path) -> tuple[float, int, int]:
    with Store(location, create=True) as store:
        t0 = time.perf_counter()
        report = import_rocs(src, store, config_json={}, config_hash="bench")
        return time.perf_counter() - t0, report["inserted"], report["already_stored"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--classes", type=int, default=11)
    parser.add_argument("--instances", type=int, default=20)
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--writers", type=int, default=4)
    args = parser.parse_args()
    print(f"load_average_1min: {os.getloadavg()[0]:.2f}")
    tmp = Path(tempfile.mkdtemp(prefix="bench-store-"))
    classes = [f"class_{i}" for i in range(args.classes)]
    datasets = [generate_rocs_dataset(tmp / f"d{w}", [f"{c}_w{w}" for c in classes], args.instances, args.repetitions, seed=w) for w in range(args.writers)]
    server = PostgresServer().start()
    try:
        for name, location in (("sqlite", str(tmp / "lite")), ("postgresql", server.create_database("bench"))):
            wall, inserted, _ = _import(location, datasets[0])
            print(f"store_{name}_1_writer_insert: {inserted / wall:.0f} observations/s")
            wall, _, skipped = _import(location, datasets[0])
            print(f"store_{name}_1_writer_reimport_skip: {skipped / wall:.0f} observations/s")
        url = server.create_database("bench")
        with Store(url, create=True):
            pass
        t0 = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, "-c", WRITER, url, str(d)]) for d in datasets]
        codes = [p.wait() for p in procs]
        wall = time.perf_counter() - t0
        if any(codes):
            print(f"a writer failed: exit codes {codes}", file=sys.stderr)
            return 1
        with Store(url) as store:
            total = store.counts()["observations"]
        print(f"store_postgresql_{args.writers}_writers_aggregate: {total / wall:.0f} observations/s (process start-up included)")
        print(f"store_postgresql_{args.writers}_writers_observations: {total} observations")
    finally:
        server.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
