"""SIGKILL part way through import-rocs and build-kb, then resume: nothing lost, nothing doubled."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from rocs_testing import DEFAULT_CONFIG
from rocs.core.errors import RocsError
from rocs.knowledge import load_kb
from rocs.store import Store
from rocs.synthetic import generate_rocs_dataset

ROCS = [sys.executable, "-m", "rocs"]


def _kill_when(proc: subprocess.Popen, ready, timeout: float = 60.0, poll: float = 0.01) -> bool:
    """SIGKILL ``proc`` as soon as ``ready()`` is true (checked every ``poll`` seconds);
    False when it finished first."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return False
        if ready():
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait()
            return True
        time.sleep(poll)
    proc.kill()
    raise AssertionError("the command neither finished nor reached the kill point")


def _snapshot(run: Path):
    with Store(run) as store:
        return store.counts(), store.measurements()


@pytest.fixture(scope="module")
def big_source(tmp_path_factory):
    # Large enough that the single import transaction takes a while to commit.
    return generate_rocs_dataset(tmp_path_factory.mktemp("src"), [f"class_{i}" for i in range(11)], 12, 10, seed=5)


@pytest.fixture(scope="module")
def fast_config(tmp_path_factory):
    # Few k-means restarts: this test is about transactions, not partitions.
    path = tmp_path_factory.mktemp("cfg") / "rocs.yaml"
    path.write_text(DEFAULT_CONFIG.read_text().replace("n_init: 100", "n_init: 4"))
    return path


def test_killed_import_leaves_no_partial_rows_and_resumes(tmp_path, big_source):
    reference = tmp_path / "reference"
    subprocess.run([*ROCS, "import-rocs", str(big_source), str(reference), "--config", str(DEFAULT_CONFIG)], check=True, capture_output=True)
    expected = _snapshot(reference)

    run = tmp_path / "run"
    proc = subprocess.Popen([*ROCS, "import-rocs", str(big_source), str(run), "--config", str(DEFAULT_CONFIG)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # The store file appears when the import starts writing; kill inside the transaction.
    killed = _kill_when(proc, lambda: (run / "store.sqlite-wal").exists() and (run / "store.sqlite-wal").stat().st_size > 0)
    assert killed, "import finished before it could be interrupted; enlarge the dataset"
    try:
        counts, _ = _snapshot(run)
    except RocsError as exc:
        # Killed before the schema committed: the file holds no store at all.
        assert "empty database" in str(exc)
    else:
        assert counts["observations"] in (0, expected[0]["observations"])  # all or nothing
        assert counts["measurements"] in (0, expected[0]["measurements"])
    subprocess.run([*ROCS, "import-rocs", str(big_source), str(run), "--config", str(DEFAULT_CONFIG)], check=True, capture_output=True)
    counts, measurements = _snapshot(run)
    assert measurements == expected[1]
    assert {k: v for k, v in counts.items() if k != "runs"} == {k: v for k, v in expected[0].items() if k != "runs"}


def test_killed_build_keeps_the_previous_knowledge(tmp_path, big_source, fast_config):
    run = tmp_path / "run"
    subprocess.run([*ROCS, "import-rocs", str(big_source), str(run), "--config", str(DEFAULT_CONFIG)], check=True, capture_output=True)
    subprocess.run([*ROCS, "build-kb", str(run), "--k", "2", "--config", str(fast_config)], check=True, capture_output=True)
    with Store(run) as store:
        before = (store.qualities(), store.holds(), store.memberships())
    wal = run / "store.sqlite-wal"

    def wal_state():
        return (wal.stat().st_size, wal.stat().st_mtime_ns) if wal.exists() else None

    start = wal_state()
    proc = subprocess.Popen([*ROCS, "build-kb", str(run), "--k", "5", "--config", str(fast_config)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # k-means runs before anything is written; kill once the replacing transaction writes.
    # SQLite rewrites a WAL from its start after a checkpoint, so the file need not grow:
    # any write changes its modification time. The bulk write takes milliseconds: look often.
    killed = _kill_when(proc, lambda: wal_state() != start, poll=0.0005)
    assert killed, "build-kb finished before it could be interrupted; enlarge the dataset"
    with Store(run) as store:
        after = (store.qualities(), store.holds(), store.memberships())
        kb = load_kb(store)
    k_after = {len(kb.qualities_of(p)) for p in kb.properties}
    # Either the old knowledge (k = 2) intact, or the complete new one (k = 5): never a mix.
    assert after == before or k_after == {5}
    subprocess.run([*ROCS, "build-kb", str(run), "--k", "5", "--config", str(fast_config)], check=True, capture_output=True)
    with Store(run) as store:
        kb = load_kb(store)
        counts = store.counts()
    assert {len(kb.qualities_of(p)) for p in kb.properties} == {5}
    assert counts["holds"] == 11 * 12 * 10  # 132 instances x 10 properties, once each
