"""Worker processes that run questions (substitution, ASP programs, SPARQL) under hard bounds.

A thread cannot be stopped, and clingo cannot interrupt its grounding: a program such as
``p(1..10000000000).`` would hold a thread of the server forever. So ASP and SPARQL run
in worker processes, each with its own :class:`rocs.api.KBHandle` of the same store.
Substitutions run in a pool of their own: they are short, and a long query must not hold
them up; spread over processes they also use every core, which one server process (one
GIL) cannot.

* time: the caller waits ``time_limit`` seconds for the answer; past that (plus a grace
  for clingo's own interrupt to answer) the worker is killed and a new one started;
* memory (grounding size): each worker's address space is capped at what it holds after
  loading the KB plus ``memory_headroom`` bytes, so a blown-up grounding fails with an
  allocation error instead of taking the machine's memory;
* result size: an answer whose JSON exceeds ``max_result_bytes`` is refused.

Workers are forked from a ``forkserver`` that has imported the library once, so neither
the server's threads and sockets are copied nor a restarted worker pays the imports again;
each loads the KB itself. A pool of one generation is replaced as a whole when the KB is
rebuilt.
"""

from __future__ import annotations

import gc
import json
import multiprocessing as mp
import queue
import threading
import time
from dataclasses import dataclass

from rocs.core.errors import RocsError

# Extra seconds the caller waits after the time limit: the worker's own clingo interrupt
# answers within them with a clean error, and only a stuck grounding is killed.
GRACE_SECONDS = 1.0
# What the fork server imports before it forks workers.
PRELOAD = ["rocs.api", "rocs.sparql_engine", "reasoning.query", "pyoxigraph"]


class TimeLimitExceeded(RocsError):
    """A query ran past its time limit and its worker was stopped."""


class Busy(RocsError):
    """No worker became free within the time limit."""


@dataclass(frozen=True)
class Limits:
    """Bounds of one worker call.

    Attributes:
        time_limit: seconds a query may take.
        max_rows: most SPARQL result rows.
        max_models: most ASP answer sets.
        max_result_bytes: most bytes of an answer's JSON.
        memory_headroom: bytes a worker may allocate beyond what the loaded KB takes.
    """

    time_limit: float = 10.0
    max_rows: int = 10_000
    max_models: int = 100
    max_result_bytes: int = 8 * 1024 * 1024
    memory_headroom: int = 2 * 1024**3


def _address_space() -> int:
    with open("/proc/self/status", encoding="ascii") as status:
        for line in status:
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    return 0


def _worker_main(conn, location: str, config, limits: Limits, ops: tuple[str, ...]) -> None:
    """The worker's loop: open the KB, say ready, answer ``(op, args)`` for ``op`` in
    ``ops`` until closed."""
    import resource

    from rocs import api

    try:
        handle = api.open(location, config=config)
        if "sparql" in ops:
            handle.sparql_engine()  # built before "ready": the first query pays nothing
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which decides
        conn.send(("failed", str(exc)))
        return
    # The KB is millions of long-lived objects: frozen, the cyclic collector stops
    # walking them at every full collection of a request's garbage.
    gc.freeze()
    if limits.memory_headroom:
        cap = _address_space() + limits.memory_headroom
        resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    conn.send(("ready", handle.build_id))
    while True:
        try:
            op, args = conn.recv()
        except EOFError:
            return
        try:
            if op not in ops:
                raise RocsError(f"this worker does not answer {op!r} (only {', '.join(ops)})")
            if op == "substitute":
                answer = handle.substitute(args["missing"], args["available"], task=args.get("task")).to_json()
                size = 0  # bounded by the question: one row per available object
            elif op == "sparql":
                answer = handle.sparql(args["query"], max_rows=limits.max_rows)
                size = len(json.dumps(answer.to_json()))
            elif op == "query":
                models = args.get("max_models") or limits.max_models
                result = handle.query(
                    args["program"],
                    available=args.get("available", ()),
                    consts=args.get("consts") or {},
                    max_models=min(models, limits.max_models),
                    time_limit=limits.time_limit,
                    name="query",
                )
                answer = result.to_json()
                size = len(json.dumps(answer))
            else:
                raise RocsError(f"unknown worker operation {op!r}")
            if size > limits.max_result_bytes:
                raise RocsError(f"the answer is {size} bytes, more than the limit of {limits.max_result_bytes}; narrow the query")
            conn.send(("ok", answer))
        except RocsError as exc:
            conn.send(("error", str(exc)))
        except MemoryError:
            conn.send(("error", f"the query needed more than the worker's memory bound ({limits.memory_headroom // 2**20} MiB beyond the KB); narrow it"))
        except Exception as exc:  # noqa: BLE001 - clingo's bad_alloc and the like
            conn.send(("error", f"the query failed: {type(exc).__name__}: {exc}"))


class _Worker:
    def __init__(self, ctx, location: str, config, limits: Limits, ops: tuple[str, ...], generation: int):
        self.generation = generation
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_worker_main, args=(child, location, config, limits, ops), daemon=True, name="rocs-worker")
        self.process.start()
        child.close()
        self.build_id: str | None = None

    def wait_ready(self, timeout: float) -> None:
        if not self.conn.poll(timeout):
            self.kill()
            raise RocsError(f"a query worker did not load the KB within {timeout:g} s")
        status, detail = self.conn.recv()
        if status != "ready":
            self.kill()
            raise RocsError(f"a query worker could not load the KB: {detail}")
        self.build_id = detail

    def kill(self) -> None:
        if self.process.is_alive():
            self.process.kill()
        self.process.join(timeout=5)
        self.conn.close()


class WorkerPool:
    """``size`` worker processes answering ``call(op, args)`` one request each at a time.

    Args:
        location: the store (run directory or URL) the workers open.
        config: the :class:`~rocs.config.RocsConfig` (sent whole: its JSON dump leaves
            out the task vocabulary).
        size: number of workers.
        limits: the bounds of every call.
        ops: the operations its workers answer (``substitute``, ``sparql``, ``query``).
        start_timeout: seconds a worker may take to load the KB.
    """

    def __init__(self, location: str, config, size: int, limits: Limits, ops: tuple[str, ...] = ("sparql", "query"), start_timeout: float = 300.0):
        self.location, self.config, self.size, self.limits, self.ops = location, config, size, limits, tuple(ops)
        self.start_timeout = start_timeout
        self._ctx = mp.get_context("forkserver")
        self._ctx.set_forkserver_preload(PRELOAD)
        self._idle: queue.Queue[_Worker] = queue.Queue()
        self._generation = 0
        self._ready = threading.Event()
        self._closed = False
        self._lock = threading.Lock()
        self.errors: list[str] = []

    @property
    def ready(self) -> bool:
        """Whether a worker of the current generation has loaded the KB."""
        return self._ready.is_set()

    def start(self) -> None:
        """Start a new generation of workers in the background; the previous generation
        keeps answering until its workers come back to the pool, then they are stopped."""
        with self._lock:
            self._generation += 1
            generation = self._generation
            self._ready.clear()
        for _ in range(self.size):
            threading.Thread(target=self._spawn, args=(generation,), daemon=True, name="rocs-worker-start").start()

    def _spawn(self, generation: int) -> None:
        try:
            worker = _Worker(self._ctx, self.location, self.config, self.limits, self.ops, generation)
            worker.wait_ready(self.start_timeout)
        except RocsError as exc:
            self.errors.append(str(exc))
            return
        if self._closed or generation != self._generation:
            worker.kill()
            return
        self._idle.put(worker)
        self._ready.set()

    def call(self, op: str, args: dict):
        """Run one operation in a free worker; its answer (JSON values, or a
        :class:`~rocs.sparql_engine.SparqlResult`).

        Raises:
            RocsError: the query's own error (syntax, unsatisfiable, too large).
            Busy: no worker free within the time limit.
            TimeLimitExceeded: the query ran out of time; its worker was replaced.
        """
        deadline = time.monotonic() + self.limits.time_limit
        while True:
            try:
                worker = self._idle.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                raise Busy(f"every query worker is busy (or still loading the KB); try again in a moment") from None
            if worker.generation == self._generation and worker.process.is_alive():
                break
            worker.kill()
        try:
            worker.conn.send((op, args))
            answered = worker.conn.poll(self.limits.time_limit + GRACE_SECONDS)
            status, answer = worker.conn.recv() if answered else (None, None)
        except (EOFError, OSError):
            status, answer = "died", None
        if status in ("ok", "error"):
            self._idle.put(worker)
            if status == "error":
                raise RocsError(answer)
            return answer
        worker.kill()
        threading.Thread(target=self._spawn, args=(worker.generation,), daemon=True, name="rocs-worker-restart").start()
        if status == "died":
            raise RocsError("the query worker died (the query needed more memory than allowed); narrow the query")
        raise TimeLimitExceeded(f"the query ran longer than the time limit of {self.limits.time_limit:g} s and was stopped")

    def close(self) -> None:
        self._closed = True
        while True:
            try:
                self._idle.get_nowait().kill()
            except queue.Empty:
                return
