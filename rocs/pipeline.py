"""Acquisition into the store: run the experiments, extract, write, resume.

``acquire`` runs every experiment for every (instance, repetition) of a selection on a
backend, extracts the property values (:func:`rocs.extraction.extract`) and writes them to
the run directory's store, one transaction per (instance, repetition) so that an
interrupted run keeps what it finished and a resumed one does only the rest. With several
workers each process has its own backend (one PyBullet client) and runs whole instances;
the parent is the store's only writer. Every experiment's numbers depend only on its seed
(:func:`acquisition.experiments.seed_for`), so one worker and many give the same values.
"""

from __future__ import annotations

import multiprocessing as mp
import queue
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from acquisition import experiments as ex
from acquisition.raw import load_observation, raw_path, save_observation
from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.core.records import ObservationRecord
from rocs.store import STORE_FILE, GroundTruthRow, Store
from rocs.threads import one_thread

PREVIEW_DIR = "preview"


@dataclass
class RepetitionResult:
    """What one (instance, repetition) produced, ready for the store.

    Attributes:
        records: the four observations' store records, visual first.
        truth: ground-truth rows (instance, repetition, quantity, value).
        timings: per experiment: wall, physics and rendering seconds, simulated seconds.
    """

    instance: str
    class_name: str
    repetition: int
    records: list[ObservationRecord]
    truth: list[GroundTruthRow] = field(default_factory=list)
    timings: dict = field(default_factory=dict)


def make_backend(name: str, cfg: RocsConfig):
    """The backend called ``name``: twin, rosbag (recordings) or ros (a live robot); with
    ``acquisition.ros.record_bags`` set it also writes what it saw as bags."""
    if name in ("rosbag", "ros"):
        from acquisition.ros.backends import open_backend

        return open_backend(name, cfg)
    if name != "twin":
        raise RocsError(f"backend {name!r} is not available; expected twin, rosbag or ros")
    from acquisition.twin.backend import TwinBackend
    from acquisition.twin.catalog import load_catalog

    twin = TwinBackend(load_catalog(cfg.acquisition.catalog), cfg.acquisition.twin)
    if cfg.acquisition.ros.record_bags is None:
        return twin
    from acquisition.ros.backends import with_recording

    return with_recording(twin, cfg)


def plan(done: set[tuple[str, int, str]], selection: list[tuple[str, str]], repetitions: int) -> list[tuple[str, str, list[int]]]:
    """The (instance, class, repetitions) still to run: a repetition is done when all four
    of its experiments are stored."""
    units = []
    for instance, cls in selection:
        reps = [r for r in range(1, repetitions + 1) if any((instance, r, e) not in done for e in ex.EXPERIMENTS)]
        if reps:
            units.append((instance, cls, reps))
    return units


def _extract_in_repetition(observation, cfg: RocsConfig, context: dict):
    """Extract one observation of an (instance, repetition) whose experiments come in
    :data:`acquisition.experiments.EXPERIMENTS` order, visual first.

    Returns:
        ``(result, context)``: the extraction result and the context for the experiments
        after this one. Rigidity is given the visual result's context (``ri = def / h``
        needs its height); a visual result replaces it, so a repetition whose visual
        experiment measured nothing hands rigidity no height rather than a stale one.
    """
    from rocs.extraction import extract

    result = extract(observation, cfg.extraction, context if observation.experiment == "rigidity" else None)
    if observation.experiment == "visual":
        context = dict(result.context)
    return result, context


def run_repetition(backend, cfg: RocsConfig, instance: str, cls: str, repetition: int, *, run_dir: Path | None = None, keep_raw: bool = False, preview: bool = False) -> RepetitionResult:
    """Run the four experiments of one (instance, repetition), visual first, and extract.

    The visual result's context (the object's height) goes to rigidity, both for
    ``ri = def / h`` and as the arm's approach height. Runs with one compute thread
    (:func:`rocs.threads.one_thread`), whichever executor calls it.
    """
    with one_thread():
        return _run_repetition(backend, cfg, instance, cls, repetition, run_dir, keep_raw, preview)


def _run_repetition(backend, cfg: RocsConfig, instance: str, cls: str, repetition: int, run_dir: Path | None, keep_raw: bool, preview: bool) -> RepetitionResult:
    params = cfg.acquisition.experiments
    seed0 = cfg.acquisition.seed
    records, truth, timings = [], {}, {}
    context: dict = {}
    for experiment in ex.EXPERIMENTS:
        phys0, rend0 = getattr(backend, "physics_seconds", 0.0), getattr(backend, "render_seconds", 0.0)
        t0 = time.perf_counter()
        seed = ex.seed_for(seed0, instance, repetition, experiment)
        if hasattr(backend, "observe"):  # recordings: the experiment ran when they were made
            obs = backend.observe(experiment, instance, cls, repetition, seed)
        else:
            obs = ex.run(backend, experiment, instance, cls, repetition, seed, params, height_hint=context.get("height"))
        if hasattr(backend, "record"):
            backend.record(obs)
        acquired = time.perf_counter()
        result, context = _extract_in_repetition(obs, cfg, context)
        records.append(result.record(obs))
        if hasattr(backend, "ground_truth"):
            truth.update(backend.ground_truth())
        if run_dir is not None and keep_raw:
            save_observation(raw_path(run_dir, instance, repetition, experiment), obs)
        if run_dir is not None and preview:
            from acquisition.preview import write_previews

            write_previews(Path(run_dir) / PREVIEW_DIR, obs)
        timings[experiment] = {
            "acquire": acquired - t0,
            "extract": time.perf_counter() - acquired,
            "physics": getattr(backend, "physics_seconds", 0.0) - phys0,
            "render": getattr(backend, "render_seconds", 0.0) - rend0,
            "sim": obs.meta.get("sim_time", 0.0),
        }
    rows = [GroundTruthRow(instance, repetition, q, float(v)) for q, v in sorted(truth.items())]
    return RepetitionResult(instance, cls, repetition, records, rows, timings)


def _iter_units(backend, cfg: RocsConfig, units, run_dir, keep_raw, preview) -> Iterator[RepetitionResult]:
    for instance, cls, reps in units:
        for rep in reps:
            yield run_repetition(backend, cfg, instance, cls, rep, run_dir=run_dir, keep_raw=keep_raw, preview=preview)


def _worker(cfg_json: str, backend_name: str, tasks, results, run_dir: str, keep_raw: bool, preview: bool) -> None:
    cfg = RocsConfig.model_validate_json(cfg_json)
    try:
        backend = make_backend(backend_name, cfg)
        while True:
            try:
                unit = tasks.get(timeout=0.5)
            except queue.Empty:
                continue
            if unit is None:
                break
            for res in _iter_units(backend, cfg, [unit], Path(run_dir), keep_raw, preview):
                results.put(("ok", res))
        backend.close()
        results.put(("done", None))
    except Exception:  # the parent reports it and stops the run
        results.put(("error", traceback.format_exc()))


def _parallel(cfg: RocsConfig, backend_name: str, units, workers: int, run_dir: Path, keep_raw: bool, preview: bool) -> Iterator[RepetitionResult]:
    ctx = mp.get_context("spawn")
    tasks, results = ctx.Queue(), ctx.Queue()
    # Big instances first would balance better, but the catalog order keeps runs comparable.
    for unit in units:
        tasks.put(unit)
    for _ in range(workers):
        tasks.put(None)
    procs = [ctx.Process(target=_worker, args=(cfg.model_dump_json(), backend_name, tasks, results, str(run_dir), keep_raw, preview), daemon=True) for _ in range(workers)]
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


def acquire(
    cfg: RocsConfig,
    run_dir: Path,
    *,
    backend: str = "twin",
    classes: list[str] | None = None,
    instances: int | None = None,
    repetitions: int = 10,
    workers: int = 1,
    keep_raw: bool = False,
    preview: bool = False,
    on_result: Callable[[RepetitionResult, int, int], None] | None = None,
    limit: int | None = None,
    executor: str = "local",
    address: str | None = None,
    store: str | None = None,
) -> dict:
    """Acquire a selection into ``run_dir``'s store, resuming what is there.

    Args:
        cfg: the configuration (``acquisition`` and ``extraction`` sections).
        run_dir: run directory (created when absent).
        backend: backend name.
        classes: classes to acquire (all of the catalog's when None).
        instances: the first ``instances`` instances of each class (all when None).
        repetitions: repetitions per instance.
        workers: processes, each with its own backend.
        keep_raw: also write every observation's raw data under ``run_dir/raw``.
        preview: also write camera PNGs under ``run_dir/preview``.
        on_result: called after each (instance, repetition) is stored, with the result,
            the number stored so far in this run and the number planned.
        limit: stop after this many (instance, repetition)s (for tests and benchmarks of
            an interrupted run).
        executor: ``"local"`` (this machine: one process, or a pool of ``workers``) or
            ``"ray"`` (``workers`` Ray actors, see :mod:`rocs.ray_executor`).
        address: the Ray cluster (``"auto"`` or ``HOST:PORT``); None starts a local one.
        store: a store URL (a shared PostgreSQL store) instead of ``run_dir``'s
            store.sqlite; ``run_dir`` still holds raw data and previews.

    Returns:
        A report: run id, planned/stored counts, observations inserted and skipped,
        failed observations, wall seconds.
    """
    from acquisition.twin.catalog import load_catalog

    if workers < 1:
        raise RocsError(f"--workers must be at least 1, got {workers}")
    if executor not in ("local", "ray"):
        raise RocsError(f"--executor {executor!r}: expected local or ray")
    if repetitions < 1:
        raise RocsError(f"--repetitions must be at least 1, got {repetitions}")
    if backend == "rosbag":  # the recordings say what was measured; a bad bag stops here, before the store opens
        from acquisition.ros.backends import recorded_selection

        selection, repetitions = recorded_selection(cfg, classes, instances, repetitions)
    else:
        selection = load_catalog(cfg.acquisition.catalog).select(classes, instances)
    run_dir = Path(run_dir)
    t0 = time.perf_counter()
    with Store(store if store is not None else run_dir, create=True) as store:
        units = plan(store.observation_keys(), selection, repetitions)
        total = sum(len(r) for _, _, r in units)
        with store.transaction() as conn:
            run_id = store.begin_run(
                conn,
                "acquire",
                config=cfg.model_dump(mode="json"),
                config_hash=cfg.digest(),
                seeds={"acquisition": cfg.acquisition.seed, "extraction": cfg.extraction.seed},
                details={"backend": backend, "classes": classes, "instances": instances, "repetitions": repetitions, "workers": workers, "executor": executor, "planned": total},
            )
        if limit is not None:
            units = _truncate(units, limit)
        if executor == "ray":
            from rocs.ray_executor import ray_stream

            be = None
            stream = ray_stream(cfg, backend, units, workers=workers, address=address, run_dir=run_dir, keep_raw=keep_raw, preview=preview)
        elif workers == 1 or len(units) <= 1:
            be = make_backend(backend, cfg)
            stream = _iter_units(be, cfg, units, run_dir, keep_raw, preview)
        else:
            be = None
            stream = _parallel(cfg, backend, units, min(workers, len(units)), run_dir, keep_raw, preview)
        stored = inserted = skipped = failed = 0
        timings: list[dict] = []
        try:
            for res in stream:
                with store.transaction() as conn:
                    i, s = store.add_observations(res.records, run_id=run_id, conn=conn)
                    if res.truth:
                        store.add_ground_truth(res.truth, conn=conn)
                inserted, skipped, stored = inserted + i, skipped + s, stored + 1
                failed += sum(1 for r in res.records if r.status == "failed")
                timings.append(res.timings)
                if on_result:
                    on_result(res, stored, total)
        finally:
            if be is not None:
                be.close()
    return {
        "run_id": run_id,
        "planned": total,
        "stored": stored,
        "inserted": inserted,
        "skipped": skipped,
        "failed_observations": failed,
        "wall_seconds": time.perf_counter() - t0,
        "timings": timings,
    }


def _truncate(units, limit: int):
    out, left = [], limit
    for instance, cls, reps in units:
        if left <= 0:
            break
        out.append((instance, cls, reps[:left]))
        left -= len(out[-1][2])
    return out


def reextract(cfg: RocsConfig, run_dir: Path, out_dir: Path | None = None) -> dict:
    """Extract again from the raw observations of ``run_dir`` into ``out_dir``'s store
    (``run_dir``'s own when None; identical values are skipped there, changed ones are
    refused, so re-extraction with new parameters goes to a new run directory). A new
    run directory also gets ``run_dir``'s ground truth, so that the accuracy report
    compares the new values with it."""
    run_dir = Path(run_dir)
    raw_root = run_dir / "raw"
    files = sorted(raw_root.glob("*/r*_*.npz"))
    if not files:
        raise RocsError(f"{raw_root}: no raw observations (run `rocs acquire --keep-raw` first)")
    groups: dict[tuple[str, int], dict[str, Path]] = {}
    for f in files:
        rep_text, experiment = f.stem.split("_", 1)
        groups.setdefault((f.parent.name, int(rep_text[1:])), {})[experiment] = f
    target = Path(out_dir) if out_dir is not None else run_dir
    truth = []
    if target.resolve() != run_dir.resolve() and (run_dir / STORE_FILE).exists():
        with Store(run_dir) as source:
            truth = source.ground_truth()
    inserted = skipped = 0
    with Store(target, create=True) as store:
        with store.transaction() as conn:
            run_id = store.begin_run(conn, "extract", config=cfg.model_dump(mode="json"), config_hash=cfg.digest(),
                                     seeds={"extraction": cfg.extraction.seed}, details={"source": str(run_dir)})
            if truth:
                store.add_ground_truth(truth, conn=conn)
        for (instance, rep), by_exp in sorted(groups.items()):
            records, context = [], {}
            for experiment in ex.EXPERIMENTS:
                if experiment not in by_exp:
                    continue
                obs = load_observation(by_exp[experiment])
                result, context = _extract_in_repetition(obs, cfg, context)
                records.append(result.record(obs))
            with store.transaction() as conn:
                i, s = store.add_observations(records, run_id=run_id, conn=conn)
            inserted, skipped = inserted + i, skipped + s
    return {"run_id": run_id, "repetitions": len(groups), "inserted": inserted, "skipped": skipped, "store": str(target)}
