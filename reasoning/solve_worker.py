"""The child process of a bounded query (:mod:`reasoning.bounded`): ground and solve one
request read as JSON from stdin, under an address-space limit, and answer on stdout.

Run as ``python -m reasoning.solve_worker``. It ignores SIGINT: the parent owns Ctrl-C
and ends this process itself, so an interrupt is handled once, in one place. It must not
outlive its parent either: a parent killed outright (SIGKILL, the OOM killer) cannot end
it, and a program such as the pigeonhole principle keeps clasp busy for hours. So it asks
the kernel to kill it when the parent ends (Linux's ``PR_SET_PDEATHSIG``), and holds
itself to a CPU-time limit a little beyond the parent's wall-time limit, which ends it
where prctl is not available.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import json
import math
import os
import resource
import signal
import sys

_PR_SET_PDEATHSIG = 1  # <linux/prctl.h>


def _limit_memory(megabytes: int) -> None:
    limit = megabytes * 2**20
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def _die_with_parent(parent: int) -> None:
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass  # not Linux: the CPU-time limit still ends it
    # The parent may have ended before the request was set up; then nobody waits for us.
    if os.getppid() != parent:
        os._exit(1)


def _limit_cpu(seconds: float) -> None:
    # Wall time bounds CPU time per thread; clasp may run one thread per core.
    limit = math.ceil(seconds * (os.cpu_count() or 1)) + 5
    soft, hard = resource.getrlimit(resource.RLIMIT_CPU)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_CPU, (limit, hard))


def serve(request: dict) -> dict:
    from reasoning.solving import Solver
    from rocs.core.errors import RocsError

    try:
        solver = Solver(request["arguments"])
        for path in request["files"]:
            solver.load(path)
        for text, what in request["programs"]:
            solver.add(text, what)
        solver.ground()
        models, exhausted = solver.models()
    except RocsError as exc:
        return {"error": str(exc)}
    except MemoryError:
        return {"memory": True}
    except RuntimeError as exc:
        # clingo turns std::bad_alloc into a RuntimeError naming it
        if "bad_alloc" in str(exc) or "memory" in str(exc).lower():
            return {"memory": True}
        raise
    return {"models": [[str(atom) for atom in atoms] for atoms in models], "exhausted": exhausted, "warnings": solver.warnings()}


def main() -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    request = json.loads(sys.stdin.buffer.read())
    import clingo  # noqa: F401  (loaded before the limit: the library itself is not the query's memory)

    _die_with_parent(request["parent"])
    _limit_cpu(request["seconds"])
    _limit_memory(request["memory_mb"])
    try:
        answer = serve(request)
    except MemoryError:
        answer = {"memory": True}
    sys.stdout.write(json.dumps(answer))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
