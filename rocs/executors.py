"""Where acquisition jobs run: the executors by name (``rocs acquire --executor NAME``).

Every executor is a :class:`rocs.repetition.Executor`: it runs the (instance, repetition)
jobs of a plan, each on a backend of its own worker (:class:`rocs.repetition.Worker`), and
yields the results as they complete; :func:`rocs.pipeline.acquire` writes them. ``local``
runs them in this process, or in a pool of ``workers`` processes; ``ray`` on Ray actors
(:mod:`rocs.ray_executor`, imported only when chosen: Ray is an optional dependency).
"""

from __future__ import annotations

import gc
import multiprocessing as mp
import queue
import traceback
from collections.abc import Callable, Iterator

from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.repetition import Executor, Job, RepetitionResult, Unit, Worker


def _pool_worker(cfg_json: str, backend: str, run_dir: str, keep_raw: bool, preview: bool, tasks, results) -> None:
    from pathlib import Path

    worker = Worker(Job(RocsConfig.model_validate_json(cfg_json), backend, Path(run_dir), keep_raw, preview))
    frozen = False
    try:
        while True:
            try:
                unit = tasks.get(timeout=0.5)
            except queue.Empty:
                continue
            if unit is None:
                break
            for res in worker.run_units([unit]):
                results.put(("ok", res))
                if not frozen:
                    # The modules and the backend live as long as the worker: the
                    # collector's full passes need not traverse them again (a third of
                    # its time in a worker, about 0.2 % of the worker's CPU).
                    gc.freeze()
                    frozen = True
        worker.close()
        results.put(("done", None))
    except Exception:  # the parent reports it and stops the run
        results.put(("error", traceback.format_exc()))


class LocalExecutor:
    """The ``local`` executor: this process with one worker, else a pool of ``workers``
    processes (spawned, each with its own backend) that take whole instances."""

    def __init__(self, workers: int = 1):
        self.workers = workers

    def run(self, job: Job, units: list[Unit]) -> Iterator[RepetitionResult]:
        if self.workers == 1 or len(units) <= 1:
            return self._inline(job, units)
        return self._pool(job, units, min(self.workers, len(units)))

    @staticmethod
    def _inline(job: Job, units: list[Unit]) -> Iterator[RepetitionResult]:
        worker = Worker(job)
        try:
            yield from worker.run_units(units)
        finally:
            worker.close()

    @staticmethod
    def _pool(job: Job, units: list[Unit], workers: int) -> Iterator[RepetitionResult]:
        ctx = mp.get_context("spawn")
        tasks, results = ctx.Queue(), ctx.Queue()
        # Big instances first would balance better, but the catalog order keeps runs comparable.
        for unit in units:
            tasks.put(unit)
        for _ in range(workers):
            tasks.put(None)
        args = (job.cfg.model_dump_json(), job.backend, str(job.run_dir), job.keep_raw, job.preview, tasks, results)
        procs = [ctx.Process(target=_pool_worker, args=args, daemon=True) for _ in range(workers)]
        for proc in procs:
            proc.start()
        finished = 0
        try:
            while finished < workers:
                try:
                    kind, payload = results.get(timeout=1.0)
                except queue.Empty:
                    dead = [p for p in procs if not p.is_alive() and p.exitcode not in (0, None)]
                    if dead:
                        raise RocsError(f"an acquisition worker died (exit code {dead[0].exitcode})")
                    continue
                if kind == "ok":
                    yield payload
                elif kind == "done":
                    finished += 1
                else:
                    raise RocsError(f"an acquisition worker failed:\n{payload}")
        finally:
            for proc in procs:
                if proc.is_alive():
                    proc.terminate()
                proc.join(timeout=5)


def _ray(workers: int, address: str | None) -> Executor:
    from rocs.ray_executor import RayExecutor

    return RayExecutor(workers, address)


EXECUTORS: dict[str, Callable[[int, str | None], Executor]] = {
    "local": lambda workers, address: LocalExecutor(workers),
    "ray": _ray,
}


def executor(name: str, workers: int, address: str | None = None) -> Executor:
    """The executor called ``name`` with ``workers`` workers (``address``: the Ray cluster)."""
    if name not in EXECUTORS:
        raise RocsError(f"--executor {name!r}: expected {' or '.join(EXECUTORS)}")
    return EXECUTORS[name](workers, address)
