"""Ctrl-C ends a long solve within a second (issue 20, case 1), as a real child process
receiving a real SIGINT."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from conftest import ROOT

# Pigeons into fewer holes: grounds in milliseconds, and clasp needs hours to prove it
# unsatisfiable.
PIGEONHOLE = """
pigeon(1..14). hole(1..13).
1 { at(P, H) : hole(H) } 1 :- pigeon(P).
:- at(P, H), at(Q, H), P < Q.
#show at/2.
"""


def _solver_child(pid: int) -> int | None:
    children = Path(f"/proc/{pid}/task/{pid}/children")
    for child in children.read_text().split() if children.exists() else []:
        cmdline = Path(f"/proc/{child}/cmdline")
        if cmdline.exists() and b"reasoning.solve_worker" in cmdline.read_bytes():
            return int(child)
    return None


def _gone(pid: int) -> bool:
    """Whether a process has ended (gone, or a zombie its parent has not reaped)."""
    stat = Path(f"/proc/{pid}/stat")
    try:
        return stat.read_bytes().split()[2:3] == [b"Z"]
    except FileNotFoundError:
        return True


def _interruptible() -> None:
    # A shell without job control starts background commands (`make test &`) with SIGINT
    # ignored, and the query would inherit that: give it the terminal's default.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _query_solving(small_run, tmp_path, **streams) -> tuple[subprocess.Popen, int]:
    """``rocs query`` on the pigeonhole program, started with the default SIGINT, once its
    solver process has started: ``(query, solver pid)``."""
    program = tmp_path / "pigeons.lp"
    program.write_text(PIGEONHOLE)
    proc = subprocess.Popen(
        [sys.executable, "-m", "rocs", "query", str(small_run), str(program)],
        cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, preexec_fn=_interruptible, **streams,
    )
    deadline = time.monotonic() + 60
    child = None
    while child is None and time.monotonic() < deadline and proc.poll() is None:
        child = _solver_child(proc.pid)
        time.sleep(0.05)
    if child is None:
        proc.kill()
        proc.wait()
    assert child is not None, "the solver process never started"
    return proc, child


def test_sigint_ends_a_long_solve_within_one_second(small_run, tmp_path):
    proc, child = _query_solving(small_run, tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(1.5)  # well into solving
        assert proc.poll() is None, proc.communicate()
        sent = time.monotonic()
        proc.send_signal(signal.SIGINT)
        _, stderr = proc.communicate(timeout=10)
        elapsed = time.monotonic() - sent
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert elapsed < 1.0, f"took {elapsed:.2f} s after SIGINT"
    assert proc.returncode == 2, stderr
    assert "interrupted (Ctrl-C)" in stderr and "Traceback" not in stderr
    assert _gone(child)


def test_the_solver_does_not_outlive_a_killed_query(small_run, tmp_path):
    """SIGKILL (or the OOM killer) gives the query no chance to end its solver; the solver,
    orphaned, must end itself instead of solving for hours."""
    proc, child = _query_solving(small_run, tmp_path, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(1.0)  # the worker has read its request and is solving
        proc.kill()
        proc.wait()
        deadline = time.monotonic() + 10
        while not _gone(child) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _gone(child), "the solver kept running after its query was killed"
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if not _gone(child):
            os.kill(child, signal.SIGKILL)
