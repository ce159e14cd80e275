"""One (instance, repetition) of acquisition: every experiment on a backend, then extraction.

This is the job every executor runs (:mod:`rocs.executors`: in this process, in a pool of
processes, on Ray actors): :func:`run_repetition` runs the registered experiments
(:data:`rocs.experiments.EXPERIMENTS`) in order on one backend and returns what the store
needs. :class:`Job` is what a worker needs to run such jobs, :class:`Worker` the backend
it keeps between them, and :class:`Executor` the interface of the executors.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import acquisition.backends  # noqa: F401  registers the built-in backend types
from acquisition.backend import BACKENDS, GroundTruth, ObservationSource, Recorder, Robot, Timed, Trial
from acquisition.raw import raw_path
from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.experiments import EXPERIMENTS, extract, inputs_for, save_raw, seed_for
from rocs.core.records import ObservationRecord
from rocs.store import GroundTruthRow
from rocs.allocator import keep_freed_memory
from rocs.threads import one_thread

PREVIEW_DIR = "preview"

Unit = tuple[str, str, list[int]]  # (instance, class, repetitions)


@dataclass
class RepetitionResult:
    """What one (instance, repetition) produced, ready for the store.

    Attributes:
        records: the observations' store records, in acquisition order.
        truth: ground-truth rows (instance, repetition, quantity, value).
        timings: per experiment: wall, physics and rendering seconds, simulated seconds.
    """

    instance: str
    class_name: str
    repetition: int
    records: list[ObservationRecord]
    truth: list[GroundTruthRow] = field(default_factory=list)
    timings: dict = field(default_factory=dict)


def open_backend(name: str, cfg: RocsConfig) -> Robot | ObservationSource:
    """The backend of type ``name`` (:data:`acquisition.backend.BACKENDS`), opened from its
    configuration section for the registered experiments.

    Raises:
        RocsError: when no backend type has that name, it cannot be opened, or what it
            opened is neither a robot nor a source of observations.
    """
    backend = BACKENDS.get(name).open(cfg, list(EXPERIMENTS))
    if not isinstance(backend, (Robot, ObservationSource)):
        backend.close()
        raise RocsError(f"backend {name!r} opened a {type(backend).__name__}, which is neither a Robot nor an ObservationSource (acquisition.backend)")
    return backend


def run_repetition(backend, cfg: RocsConfig, instance: str, cls: str, repetition: int, *, run_dir: Path | None = None, keep_raw: bool = False, preview: bool = False) -> RepetitionResult:
    """Run the registered experiments of one (instance, repetition) in order, and extract.

    Each experiment gets the extraction contexts of the experiments it needs (the visual
    result's height goes to rigidity, both for ``ri = def / h`` and as the arm's approach
    height). Runs with one compute thread (:func:`rocs.threads.one_thread`), whichever
    executor calls it.
    """
    with one_thread():
        return _run_repetition(backend, cfg, instance, cls, repetition, run_dir, keep_raw, preview)


def _seconds(backend) -> tuple[float, float]:
    return (backend.physics_seconds, backend.render_seconds) if isinstance(backend, Timed) else (0.0, 0.0)


def _run_repetition(backend, cfg: RocsConfig, instance: str, cls: str, repetition: int, run_dir: Path | None, keep_raw: bool, preview: bool) -> RepetitionResult:
    params = cfg.acquisition.experiments
    seed0 = cfg.acquisition.seed
    source = isinstance(backend, ObservationSource)  # recordings: the experiment ran when they were made
    recorder = isinstance(backend, Recorder)
    knows_truth = isinstance(backend, GroundTruth)
    records, truth, timings = [], {}, {}
    contexts: dict[str, dict] = {}
    for spec in EXPERIMENTS:
        phys0, rend0 = _seconds(backend)
        t0 = time.perf_counter()
        trial = Trial(instance, cls, repetition, seed_for(seed0, instance, repetition, spec.name))
        inputs = inputs_for(spec, contexts)
        obs = backend.observe(spec.name, trial) if source else spec.controller(backend, trial, params, inputs)
        if recorder:
            backend.record(obs)
        acquired = time.perf_counter()
        result = extract(obs, cfg.extraction, inputs)
        contexts[spec.name] = dict(result.context)
        records.append(result.record(obs))
        if knows_truth:
            # The first experiment to report a quantity keeps it: a later one placed at the
            # same station would describe its own placement, not the observation before.
            for quantity, value in backend.ground_truth().items():
                truth.setdefault(quantity, value)
        if run_dir is not None and keep_raw:
            save_raw(raw_path(run_dir, instance, repetition, spec.name), obs)
        if run_dir is not None and preview and spec.previews is not None:
            from acquisition.preview import write_previews

            write_previews(Path(run_dir) / PREVIEW_DIR, obs, spec.previews)
        phys1, rend1 = _seconds(backend)
        timings[spec.name] = {
            "acquire": acquired - t0,
            "extract": time.perf_counter() - acquired,
            "physics": phys1 - phys0,
            "render": rend1 - rend0,
            "sim": obs.meta.get("sim_time", 0.0),
        }
    rows = [GroundTruthRow(instance, repetition, q, float(v)) for q, v in sorted(truth.items())]
    return RepetitionResult(instance, cls, repetition, records, rows, timings)


@dataclass(frozen=True)
class Job:
    """What a worker needs to run (instance, repetition)s.

    Attributes:
        cfg: the configuration.
        backend: the backend type's name.
        run_dir: where raw data and previews go.
        keep_raw, preview: write raw observations, camera PNGs.
    """

    cfg: RocsConfig
    backend: str
    run_dir: Path
    keep_raw: bool = False
    preview: bool = False


class Worker:
    """One backend, opened at the first job and kept for the next ones."""

    def __init__(self, job: Job):
        self.job = job
        self.backend = None
        # Whichever executor made it, the worker's process runs the acquisition loop.
        keep_freed_memory()

    def run(self, instance: str, cls: str, repetition: int) -> RepetitionResult:
        if self.backend is None:
            self.backend = open_backend(self.job.backend, self.job.cfg)
        return run_repetition(self.backend, self.job.cfg, instance, cls, repetition, run_dir=self.job.run_dir, keep_raw=self.job.keep_raw, preview=self.job.preview)

    def run_units(self, units: list[Unit]) -> Iterator[RepetitionResult]:
        for instance, cls, reps in units:
            for rep in reps:
                yield self.run(instance, cls, rep)

    def close(self) -> None:
        if self.backend is not None:
            self.backend.close()
            self.backend = None


class Executor(Protocol):
    """Runs the planned units' (instance, repetition) jobs somewhere and yields each
    result as it completes (in any order: a job's numbers depend only on its seeds)."""

    def run(self, job: Job, units: list[Unit]) -> Iterator[RepetitionResult]:
        ...
