"""The Ray executor of acquisition: (instance, repetition) jobs on a Ray cluster.

:func:`rocs.pipeline.acquire` plans the (instance, repetition)s still to run and writes
every result itself, one transaction each, as the store's only writer. This module only
runs the jobs elsewhere, as the ``ray`` :class:`~rocs.repetition.Executor`: ``workers``
Ray actors, each holding its own backend (one PyBullet client, built once, reused for
every job it gets, a :class:`rocs.repetition.Worker`), run
:func:`rocs.repetition.run_repetition` and hand the results back as they complete.

A job's numbers depend only on its seeds (:func:`rocs.experiments.seed_for`), never
on which actor ran it or after which other job, so the store ends with the same values as
a local run; only the order of completion differs.

Every node of a cluster needs the same RoCS installed (``pip install 'rocs[ray]'``); the
catalog (and the twin's variation file beside it) is sent to the workers with the configuration. Raw data and previews
(``keep_raw``, ``preview``) are written by the node that ran the job, so give a run
directory on a shared filesystem (recordings for the rosbag backend, too).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import socket
import tempfile
from collections import deque
from collections.abc import Iterator
from pathlib import Path

from acquisition.backend import BACKENDS
from acquisition.twin.variation import variation_path
from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.repetition import Job, RepetitionResult, Unit, Worker

# Jobs queued on each actor beyond the running one: the next job is already there when
# one finishes, so an actor does not idle for a driver round trip between jobs.
PREFETCH = 1
# Times a dead worker is restarted (and its jobs resent) before the run fails.
ACTOR_RESTARTS = 3
# Seconds to wait for a Ray head node to accept a connection before calling it absent.
CONNECT_TIMEOUT = 3.0


def _ray():
    if importlib.util.find_spec("ray") is None:
        raise RocsError("the Ray executor needs Ray: pip install 'rocs[ray]' (or pip install ray)")
    import ray

    return ray


class _Worker:
    """One backend on one Ray worker process; runs (instance, repetition) jobs."""

    def __init__(self, cfg_json: str, backend_name: str, run_dir: str, keep_raw: bool, preview: bool):
        self.cfg_json, self.backend_name = cfg_json, backend_name
        self.run_dir = Path(run_dir)
        self.keep_raw, self.preview = keep_raw, preview
        self.worker: Worker | None = None

    def _start(self, catalog_files: tuple[str, str | None] | None) -> Worker:
        cfg = RocsConfig.model_validate_json(self.cfg_json)
        if catalog_files is not None:
            # The catalog and its variation file travel with the job: a worker's node need
            # not have the driver's files, nor its working directory (a relative catalog
            # path would miss). The copies are named by content, so the actors of a node
            # share them and runs add none; the variation file keeps its name beside the
            # catalog, where the twin looks for it.
            catalog_text, variation_text = catalog_files
            digest = hashlib.sha256(f"{catalog_text}\0{variation_text or ''}".encode()).hexdigest()[:16]
            catalog = Path(tempfile.gettempdir()) / f"rocs-catalog-{digest}.yaml"
            if variation_text is not None:
                _write_once(variation_path(catalog), variation_text)
            _write_once(catalog, catalog_text)
            cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": catalog})})
        return Worker(Job(cfg, self.backend_name, self.run_dir, self.keep_raw, self.preview))

    def run(self, catalog_files: tuple[str, str | None] | None, instance: str, cls: str, repetition: int) -> RepetitionResult:
        """One job; the first builds the backend (the catalog comes with every job, by
        reference, so that a restarted worker has it too)."""
        if self.worker is None:
            self.worker = self._start(catalog_files)
        return self.worker.run(instance, cls, repetition)


def _write_once(path: Path, text: str) -> None:
    if not path.exists():
        partial = path.with_suffix(f".{os.getpid()}.part")
        partial.write_text(text, encoding="utf-8")
        os.replace(partial, path)


def _read(path: Path | str, what: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise RocsError(f"{path}: cannot read the {what} ({exc.strerror})") from None


def _check_reachable(address: str) -> None:
    """Fail fast on a cluster that is not there: Ray itself retries for minutes."""
    target = address
    if address == "auto":
        try:
            from ray._private.services import canonicalize_bootstrap_address_or_die
        except ImportError:  # a Ray without the helper: let ray.init find the cluster
            return
        try:
            target = canonicalize_bootstrap_address_or_die("auto")
        except ConnectionError as exc:
            raise RocsError(f"--address auto: no Ray cluster found on this machine ({exc}); start one with `ray start --head`") from None
    if target.startswith("ray://"):
        return  # Ray Client: its own connection checks apply
    host, sep, port = target.rpartition(":")
    if not sep or not port.isdigit():
        raise RocsError(f"--address {address!r}: expected auto or HOST:PORT of a Ray head node")
    try:
        socket.create_connection((host, int(port)), timeout=CONNECT_TIMEOUT).close()
    except OSError as exc:
        raise RocsError(f"--address {address}: no Ray head node answers at {target} ({exc.strerror or exc}); start one with `ray start --head --port {port}`") from None


def connect(address: str | None, workers: int):
    """Join the cluster at ``address`` (``"auto"``, ``HOST:PORT``), or start a local one
    with ``workers`` CPUs when None; returns ``(ray, started_here)``."""
    ray = _ray()
    if ray.is_initialized():
        return ray, False
    if address is not None:
        _check_reachable(address)
    # Workers' output stays in the cluster's logs (/tmp/ray/session_latest/logs on each
    # node): forwarded, PyBullet's banners would interleave with the command's report.
    try:
        if address is None:
            ray.init(num_cpus=workers, include_dashboard=False, logging_level="WARNING", log_to_driver=False)
        else:
            ray.init(address=address, logging_level="WARNING", log_to_driver=False)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise RocsError(f"cannot reach the Ray cluster at {address!r}: {exc}") from None
    return ray, True


class RayExecutor:
    """The ``ray`` executor: jobs on ``workers`` Ray actors of the cluster at ``address``
    (``"auto"``, ``HOST:PORT``; None starts a local one)."""

    def __init__(self, workers: int, address: str | None = None):
        self.workers = workers
        self.address = address

    def run(self, job: Job, units: list[Unit]) -> Iterator[RepetitionResult]:
        """Run the planned units' (instance, repetition) jobs and yield each
        :class:`~rocs.repetition.RepetitionResult` as it completes.

        Raises:
            RocsError: when Ray is missing, the cluster cannot be reached, has fewer CPUs
                than ``workers`` asks for, or a job fails (with the remote traceback).
        """
        cfg, workers = job.cfg, self.workers
        jobs = deque((instance, cls, rep) for instance, cls, reps in units for rep in reps)
        if not jobs:
            return
        catalog_files = None  # recordings and robots need no catalog file
        if BACKENDS.get(job.backend).ships_catalog:
            variation = variation_path(cfg.acquisition.catalog)
            catalog_files = (_read(cfg.acquisition.catalog, "catalog"), _read(variation, "variation file") if variation.exists() else None)
        ray, started_here = connect(self.address, workers)
        actors = []
        try:
            cpus = int(ray.cluster_resources().get("CPU", 0))
            if workers > cpus:
                raise RocsError(f"--workers {workers}: the Ray cluster has {cpus} CPUs; ask for at most {cpus}")
            # A worker that dies (a node lost, a crashed PyBullet) is started again and its
            # jobs are sent again: a job's result depends only on its seeds, and the writer
            # skips what is already stored. A job that raises is not retried: it would again.
            actor_cls = ray.remote(num_cpus=1, max_restarts=ACTOR_RESTARTS, max_task_retries=ACTOR_RESTARTS)(_Worker)
            n = min(workers, len(jobs))
            catalog_ref = ray.put(catalog_files)  # once, however many actors read it
            run_dir_text = str(Path(job.run_dir).resolve())
            actors = [actor_cls.remote(cfg.model_dump_json(), job.backend, run_dir_text, job.keep_raw, job.preview) for _ in range(n)]
            in_flight: dict = {}

            def submit(actor) -> None:
                instance, cls, rep = jobs.popleft()
                in_flight[actor.run.remote(catalog_ref, instance, cls, rep)] = (actor, instance, rep)

            for actor in actors:
                for _ in range(1 + PREFETCH):
                    if jobs:
                        submit(actor)
            while in_flight:
                done, _ = ray.wait(list(in_flight), num_returns=1)
                actor, instance, rep = in_flight.pop(done[0])
                try:
                    result = ray.get(done[0])
                except ray.exceptions.RayError as exc:
                    raise RocsError(f"the Ray job {instance} repetition {rep} failed:\n{exc}") from None
                if jobs:
                    submit(actor)
                yield result
        finally:
            for actor in actors:
                ray.kill(actor)
            if started_here:
                ray.shutdown()
