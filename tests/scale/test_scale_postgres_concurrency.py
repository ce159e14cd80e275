"""Several processes write one PostgreSQL store at once, some are killed mid-transaction and
restarted, and the store ends with exactly the expected observations."""

from __future__ import annotations

import random
import subprocess
import sys
import time
from pathlib import Path

from rocs.dataset import read_rocs_dir
from rocs.store import Store
from rocs.store_postgres import WRITE_LOCK_KEY
from rocs.synthetic import generate_values, write_rocs_layout
from scale_postgres import pg_url, postgres_server  # noqa: F401 (fixtures)

# Class names with underscores, as the real ones have (metal_box_3 is class metal_box).
CLASSES = [f"gen_class_{c}" for c in "abcdefgh"]
INSTANCES, REPETITIONS = 12, 5
WRITERS = 4
KILLS = 3

# A writer imports its datasets one after another, each in one transaction, with the real
# import path; killed and started again, it goes through its whole list again.
WRITER = """
import sys
from rocs.dataset import import_rocs
from rocs.store import Store
url, sources = sys.argv[1], sys.argv[2:]
for src in sources:
    with Store(url, create=True) as store:
        report = import_rocs(src, store, config_json={"test": "scale"}, config_hash="scaletest")
    print(src, report["inserted"], report["already_stored"], flush=True)
"""


def _datasets(root: Path) -> tuple[list[Path], dict]:
    """Eight overlapping datasets cut from one generated universe of values.

    Dataset k holds classes k, k+1 and k+2 (mod 8), so every class is in three datasets
    and the overlapping rows are identical, as re-sent observations are.
    """
    universe = generate_values(CLASSES, INSTANCES, REPETITIONS, seed=11)
    paths = []
    for k in range(len(CLASSES)):
        keep = {CLASSES[(k + j) % len(CLASSES)] for j in range(3)}
        subset = {prop: {key: v for key, v in rows.items() if key[0].rsplit("_", 1)[0] in keep} for prop, rows in universe.items()}
        paths.append(write_rocs_layout(root / f"d{k}", subset))
    write_rocs_layout(root / "universe", universe)
    return paths, universe


def _lock_holder(server, url: str) -> str | None:
    """The application name of the writer holding the store's write lock, when that
    writer's transaction has already written rows (it has a transaction id)."""
    rows = server.query(
        url,
        "SELECT a.application_name FROM pg_locks l JOIN pg_stat_activity a ON a.pid = l.pid "
        "WHERE l.locktype = 'advisory' AND l.granted AND l.classid = 0 AND l.objid = %s AND a.backend_xid IS NOT NULL",
        (WRITE_LOCK_KEY,),
    )
    return rows[0][0] if rows else None


def test_scale_concurrent_writers_killed_and_restarted_end_with_exact_observations(postgres_server, pg_url, tmp_path):
    datasets, _ = _datasets(tmp_path)
    expected = read_rocs_dir(tmp_path / "universe").records
    # Writer w imports datasets 2w, 2w+1 and 2w+2: four of the eight are sent twice.
    plans = {f"writer{w}": [str(datasets[(2 * w + j) % len(datasets)]) for j in range(3)] for w in range(WRITERS)}

    def start(name: str) -> subprocess.Popen:
        url = f"{pg_url}?application_name={name}"
        return subprocess.Popen([sys.executable, "-c", WRITER, url, *plans[name]], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)

    procs = {name: start(name) for name in plans}
    rng = random.Random(5)
    kills: list[str] = []
    deadline = time.monotonic() + 60
    while any(p.poll() is None for p in procs.values()) and time.monotonic() < deadline:
        if len(kills) < KILLS:
            holder = _lock_holder(postgres_server, pg_url)
            # Kill a writer in the middle of a transaction it has written to, at a varied
            # moment, and start it again at once.
            if holder in procs and rng.random() < 0.5:
                procs[holder].kill()
                procs[holder].wait()
                kills.append(holder)
                procs[holder] = start(holder)
        time.sleep(0.02)

    outputs = {name: p.communicate(timeout=60) for name, p in procs.items()}
    for name, p in procs.items():
        assert p.returncode == 0, f"{name} failed:\n{outputs[name][1]}"
    assert len(kills) == KILLS, f"only {len(kills)} writers were caught mid-transaction"

    with Store(pg_url) as store:
        observations = store.observations()
        measurements = store.measurements(include_failed=True)
        runs = store.runs()

    keys = [(o.instance, o.repetition, o.experiment) for o in observations]
    assert len(keys) == len(set(keys)) == len(expected)
    assert set(keys) == {(r.instance, r.repetition, r.experiment) for r in expected}

    # Every observation has all its measurements with the source's values, no more: a
    # killed transaction left neither an observation without values nor stray values.
    stored = {}
    for m in measurements:
        stored.setdefault((m.instance, m.repetition, m.experiment), {})[(m.property, m.dimension)] = m.value
    want = {(r.instance, r.repetition, r.experiment): {k: v[0] for k, v in r.values.items()} for r in expected}
    assert stored == want

    # Run ids are drawn under the write lock: contiguous sequence numbers, no clash, and
    # every writer's every (re-)import is there once it finished.
    sequences = sorted(int(r.id.split("-", 1)[0]) for r in runs)
    assert sequences == list(range(1, len(runs) + 1))
    finished = sum(len(out.splitlines()) for out, _ in outputs.values())
    assert len(runs) >= finished >= WRITERS * 3


def test_scale_concurrent_writers_on_one_sqlite_store_wait_their_turn(tmp_path):
    # The embedded store takes the same write lock (SQLite's own, before the first read),
    # so writers of one run directory queue instead of failing with "database is locked".
    datasets, _ = _datasets(tmp_path)
    expected = read_rocs_dir(tmp_path / "universe").records
    run_dir = tmp_path / "run"
    procs = [subprocess.Popen([sys.executable, "-c", WRITER, str(run_dir), *map(str, datasets[2 * w : 2 * w + 3])], stderr=subprocess.PIPE, text=True) for w in range(WRITERS)]
    for p in procs:
        _, err = p.communicate(timeout=120)
        assert p.returncode == 0, err
    with Store(run_dir) as store:
        keys = [(o.instance, o.repetition, o.experiment) for o in store.observations()]
        runs = store.runs()
    assert sorted(keys) == sorted((r.instance, r.repetition, r.experiment) for r in expected)
    assert sorted(int(r.id.split("-", 1)[0]) for r in runs) == list(range(1, len(runs) + 1))
