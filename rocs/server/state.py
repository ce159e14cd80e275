"""What the server serves: the opened KB, its query workers, and the reload when the
store's knowledge is rebuilt."""

from __future__ import annotations

import gc
import sys
import threading
from dataclasses import dataclass
from pathlib import Path

from rocs import api
from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.server.workers import Limits, WorkerPool


@dataclass(frozen=True)
class ServeSettings:
    """How ``rocs serve`` runs.

    Attributes:
        location: run directory or store URL.
        config: the configuration.
        token: the secret that enables the writing endpoints, or ``None`` (read-only).
        limits: bounds of ASP and SPARQL queries.
        workers: ASP and SPARQL worker processes (0: queries run in the server process
            with the search time limit only, for tests that need no worker).
        substitution_workers: processes answering substitutions on a KB too large to
            prepare (:data:`reasoning.prepared.MAX_OBJECTS`; 0: in the server process).
            A smaller KB's substitutions are answered in the server process, one solve
            each on programs ground at start, without the hop to another process.
        reload_interval: seconds between checks for a rebuilt KB.
        max_body_bytes: the largest request body accepted.
    """

    location: Path | str
    config: RocsConfig
    token: str | None = None
    limits: Limits = Limits()
    workers: int = 1
    substitution_workers: int = 0
    reload_interval: float = 2.0
    max_body_bytes: int = 64 * 1024


class ServerState:
    """The KB handle the requests read, swapped whole when a new build appears.

    A request takes :attr:`handle` once and uses that handle to the end, so it sees one
    build even when a reload happens meanwhile.
    """

    def __init__(self, settings: ServeSettings):
        self.settings = settings
        self.handle: api.KBHandle = self._open()
        self.pool: WorkerPool | None = None
        self.substitution_pool: WorkerPool | None = None
        if settings.workers:
            self.pool = WorkerPool(str(settings.location), settings.config, settings.workers, settings.limits, ops=("sparql", "query"))
        if settings.substitution_workers:
            self.substitution_pool = WorkerPool(str(settings.location), settings.config, settings.substitution_workers, settings.limits, ops=("substitute",))
        for pool in self.pools:
            pool.start()
        self._warmed = threading.Event()
        self._warm(self.handle)
        self._stop = threading.Event()
        self._reload_lock = threading.Lock()
        self._poller: threading.Thread | None = None
        self.reload_errors: list[str] = []

    def _open(self) -> api.KBHandle:
        # prepare_after=1: a server is asked again and again, so every (tool, task) it is
        # asked about is ground at its first question.
        handle = api.open(self.settings.location, config=self.settings.config, prepare_after=1)
        # made now, so that no request waits for clingo's import; a solve is bounded as a query is
        handle.substitution.time_limit = self.settings.limits.time_limit
        handle.substitution.time_limit_key = "--time-limit"
        # the KB's objects live as long as the server: kept out of the collector's walks
        gc.freeze()
        return handle

    def _warm(self, handle: api.KBHandle) -> None:
        """Ground the task-less program of every class in the background; :attr:`ready`
        waits for it."""
        self._warmed.clear()

        def warm() -> None:
            try:
                if handle.substitution.applies:
                    for cls in handle.kb.classes:
                        handle.substitution.prepare(cls)
                    # the programs' pair facts live as long as the KB: out of the
                    # collector's walks too (a full collection would stall the loop)
                    gc.freeze()
            except RocsError as exc:
                # the questions are then ground at first use, and say what fails
                print(f"rocs serve: preparing substitutions failed: {exc}", file=sys.stderr)
            finally:
                if handle is self.handle:
                    self._warmed.set()

        threading.Thread(target=warm, daemon=True, name="rocs-substitution-warm").start()

    @property
    def pools(self) -> list[WorkerPool]:
        """The worker pools this KB uses: the substitution workers only when its
        substitutions cannot be prepared."""
        return [p for p in (self.pool, self.substitution_pool) if p is not None and (p is not self.substitution_pool or not self.handle.substitution.applies)]

    @property
    def ready(self) -> bool:
        return self._warmed.is_set() and all(p.ready for p in self.pools)

    def start_polling(self) -> None:
        if self.settings.reload_interval > 0 and self._poller is None:
            self._poller = threading.Thread(target=self._poll, daemon=True, name="rocs-kb-reload")
            self._poller.start()

    def _poll(self) -> None:
        while not self._stop.wait(self.settings.reload_interval):
            try:
                self.reload_if_rebuilt()
            except RocsError as exc:
                # A store mid-rebuild or briefly unreachable: keep serving what is loaded.
                self.reload_errors.append(str(exc))
                print(f"rocs serve: reload failed, still serving build {self.handle.build_id}: {exc}", file=sys.stderr)

    def reload_if_rebuilt(self) -> bool:
        """Load the KB again when the store holds a newer build; whether it did."""
        with self._reload_lock:
            current = self.handle
            if current.current_build_id() == current.build_id:
                return False
            fresh = self._open()
            self.handle = fresh
            self._warm(fresh)
            for pool in self.pools:
                pool.start()
        # Requests already holding the old handle finish on it; its store connections
        # close when they are returned.
        current.close()
        return True

    def close(self) -> None:
        self._stop.set()
        for pool in (self.pool, self.substitution_pool):
            if pool is not None:
                pool.close()
        self.handle.close()
