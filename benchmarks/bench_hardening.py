"""Hardening figures (issue 20): the fuzz test at scale, the unbounded query's peak memory
and time under the default limits, and how soon Ctrl-C ends a long solve.

Prints ``name: value unit`` lines for ``benchmarks/run_all.py``. Options: ``--scale N``
multiplies the fuzz test's examples (default 10: 800 datasets, 2000 YAML documents, 120
queries); ``--skip-query`` leaves out the 60 s unbounded query.
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PYTHON = sys.executable
ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def fuzz(scale: int) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        log = Path(tmp) / "fuzz.log"
        started = time.perf_counter()
        proc = subprocess.run(
            [PYTHON, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(ROOT / "tests/hardening/test_fuzz_inputs.py")],
            cwd=ROOT, env={**ENV, "ROCS_FUZZ_SCALE": str(scale), "ROCS_FUZZ_LOG": str(log)}, capture_output=True, text=True,
        )
        seconds = time.perf_counter() - started
        outcomes = collections.Counter(tuple(line.split("\t")) for line in log.read_text().splitlines()) if log.exists() else {}
    if proc.returncode != 0:
        sys.stdout.write(proc.stdout[-4000:])
        raise SystemExit("the fuzz test found a failure (above)")
    for door in ("csv", "yaml", "query"):
        accepted, refused = outcomes.get((door, "accepted"), 0), outcomes.get((door, "refused"), 0)
        print(f"fuzz_{door}_inputs: {accepted + refused} inputs ({accepted} accepted with the invariants intact, {refused} refused with a message)")
    print(f"fuzz_seconds: {seconds:.1f} s")


def _run_with_kb(tmp: Path) -> Path:
    run = tmp / "run"
    for args in (["import-rocs", str(ROOT / "data/rocs-dataset"), str(run)], ["build-kb", str(run)]):
        subprocess.run([PYTHON, "-m", "rocs", *args], cwd=ROOT, env=ENV, check=True, capture_output=True)
    return run


def unbounded_query(run: Path, tmp: Path) -> None:
    program = tmp / "h.lp"
    program.write_text("p(1..100000000).\n")
    started = time.perf_counter()
    proc = subprocess.run(["/usr/bin/time", "-v", PYTHON, "-m", "rocs", "query", str(run), str(program)], cwd=ROOT, env=ENV, capture_output=True, text=True)
    seconds = time.perf_counter() - started
    peak_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)[1])
    print(f"query_unbounded_exit_status: {proc.returncode}")
    print(f"query_unbounded_peak_rss: {peak_kb / 1024:.0f} MiB (limit limits.query_memory_mb = 2048 MiB)")
    print(f"query_unbounded_wall: {seconds:.1f} s (limit limits.query_seconds = 60 s of grounding and solving, plus start-up)")


def sigint_latency(run: Path, tmp: Path) -> None:
    program = tmp / "pigeons.lp"
    program.write_text("pigeon(1..14). hole(1..13).\n1 { at(P, H) : hole(H) } 1 :- pigeon(P).\n:- at(P, H), at(Q, H), P < Q.\n")
    proc = subprocess.Popen([PYTHON, "-m", "rocs", "query", str(run), str(program)], cwd=ROOT, env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    children = Path(f"/proc/{proc.pid}/task/{proc.pid}/children")
    while proc.poll() is None and not (children.exists() and children.read_text().strip()):
        time.sleep(0.05)
    time.sleep(2.0)
    sent = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=30)
    print(f"query_sigint_to_exit: {time.perf_counter() - sent:.2f} s (exit status {proc.returncode})")


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--scale", type=int, default=10)
    parser.add_argument("--skip-query", action="store_true")
    args = parser.parse_args()
    fuzz(args.scale)
    with tempfile.TemporaryDirectory() as tmp:
        run = _run_with_kb(Path(tmp))
        sigint_latency(run, Path(tmp))
        if not args.skip_query:
            unbounded_query(run, Path(tmp))
    return 0


if __name__ == "__main__":
    sys.exit(main())
