"""The child process of a bounded query (:mod:`reasoning.bounded`): ground and solve one
request read as JSON from stdin, under an address-space limit, and answer on stdout.

Run as ``python -m reasoning.solve_worker``. It ignores SIGINT: the parent owns Ctrl-C
and ends this process itself, so an interrupt is handled once, in one place.
"""

from __future__ import annotations

import json
import resource
import signal
import sys


def _limit_memory(megabytes: int) -> None:
    limit = megabytes * 2**20
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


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

    _limit_memory(request["memory_mb"])
    try:
        answer = serve(request)
    except MemoryError:
        answer = {"memory": True}
    sys.stdout.write(json.dumps(answer))
    sys.stdout.flush()


if __name__ == "__main__":
    main()
