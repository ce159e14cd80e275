"""Grounding and solving a user's program within time and memory limits.

A program can ask for unbounded work (``p(1..100000000).`` grounds 10^8 atoms, ``p(X+1) :-
p(X).`` never stops), and clingo's grounder neither checks for Python signals nor stops
when asked. So the work runs in a child process (:mod:`reasoning.solve_worker`) whose
address space is limited (``RLIMIT_AS``); this process waits for it and kills it when
``limits.query_seconds`` pass or Ctrl-C arrives, which ends any solve or grounding at once.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import clingo

from rocs.core.errors import Interrupted, RocsError

_ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Solved:
    """What a bounded solve found: shown atoms per answer set, whether the search was
    exhausted, clingo's warnings."""

    models: list[list[clingo.Symbol]]
    exhausted: bool
    warnings: list[str]


def solve_bounded(arguments: list[str], *, files: list[Path], programs: list[tuple[str, str]], seconds: float, memory_mb: int, label: str) -> Solved:
    """Ground and solve in a child process.

    Args:
        arguments: clingo arguments (``["0", "--opt-mode=optN"]``).
        files: program files, loaded first (clingo's messages then carry their lines).
        programs: ``(text, what)`` program parts; ``what`` names a part in errors.
        seconds: wall-time limit of grounding and solving together.
        memory_mb: address-space limit of the child, MiB.
        label: the program's name for messages.

    Raises:
        RocsError: clingo's error, a limit reached (naming its configuration key) or an
            interrupt.
    """
    request = json.dumps(
        {"arguments": arguments, "files": [str(f) for f in files], "programs": programs, "memory_mb": memory_mb, "seconds": seconds, "parent": os.getpid()}
    )
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(_ROOT), env.get("PYTHONPATH", "")) if p)
    started = time.monotonic()
    proc = subprocess.Popen(
        [sys.executable, "-m", "reasoning.solve_worker"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env
    )
    try:
        out, err = proc.communicate(request.encode(), timeout=seconds)
    except subprocess.TimeoutExpired:
        _end(proc)
        raise RocsError(
            f"{label}: grounding and solving took longer than {seconds:g} s and were stopped "
            "(limits.query_seconds); bound the program's domains or raise the limit"
        ) from None
    except KeyboardInterrupt:
        _end(proc)
        raise Interrupted(f"{label}: interrupted (Ctrl-C) after {time.monotonic() - started:.1f} s; the query was stopped") from None
    except BaseException:
        _end(proc)
        raise
    answer = _answer(out)
    if answer is None or answer.get("memory"):
        if answer is None and proc.returncode not in (0, None) and not _memory_failure(err):
            detail = err.decode(errors="replace").strip().splitlines()[-1:] or [f"exit status {proc.returncode}"]
            raise RocsError(f"{label}: the solver process failed ({detail[0][:300]})")
        raise RocsError(
            f"{label}: grounding and solving needed more than {memory_mb} MiB and were stopped "
            "(limits.query_memory_mb); bound the program's domains or raise the limit"
        )
    if "error" in answer:
        raise RocsError(answer["error"])
    models = [[clingo.parse_term(atom) for atom in atoms] for atoms in answer["models"]]
    return Solved(models, answer["exhausted"], answer["warnings"])


def _answer(out: bytes) -> dict | None:
    try:
        return json.loads(out) if out else None
    except ValueError:
        return None


def _memory_failure(err: bytes) -> bool:
    text = err.decode(errors="replace")
    return "MemoryError" in text or "bad_alloc" in text or "Cannot allocate memory" in text


def _end(proc: subprocess.Popen) -> None:
    proc.kill()
    proc.wait()
