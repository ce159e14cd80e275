"""Acquisition into the store: run the experiments, extract, write, resume.

``acquire`` runs every registered experiment (:data:`rocs.experiments.EXPERIMENTS`) for
every (instance, repetition) of a selection on a backend, extracts the property values
and writes them to the run directory's store, one transaction per (instance, repetition)
so that an interrupted run keeps what it finished and a resumed one does only the rest.
The jobs run on an executor (:mod:`rocs.executors`: this process, a pool of processes or
Ray actors), each worker with its own backend (one PyBullet client); the parent is the
store's only writer. Every experiment's numbers depend only on its seed
(:func:`rocs.experiments.seed_for`), so one worker and many give the same values.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import time
from collections.abc import Callable
from pathlib import Path

from acquisition.backend import BACKENDS
from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.executors import executor as make_executor
from rocs.experiments import EXPERIMENTS, extract, inputs_for, load_raw
from rocs.repetition import Job, RepetitionResult
from rocs.store import STORE_FILE, Store


def plan(done: set[tuple[str, int, str]], selection: list[tuple[str, str]], repetitions: int) -> list[tuple[str, str, list[int]]]:
    """The (instance, class, repetitions) still to run: a repetition is done when every
    registered experiment of it is stored."""
    names = EXPERIMENTS.names()
    units = []
    for instance, cls in selection:
        reps = [r for r in range(1, repetitions + 1) if any((instance, r, e) not in done for e in names)]
        if reps:
            units.append((instance, cls, reps))
    return units


def with_robot(cfg: RocsConfig, backend: str) -> RocsConfig:
    """The configuration the twin runs with: a profile other than the default one replaces
    the cameras and the experiments' effort limit, press speed and tilt rate
    (:meth:`rocs.config.Robot.apply`); the default profile's values are the configuration's
    own (``config/rocs.yaml``), so it leaves the configuration as it is."""
    from rocs.config import DEFAULT_ROBOT, load_robot

    if backend != "twin" or cfg.acquisition.robot == DEFAULT_ROBOT:
        return cfg
    return load_robot(cfg.acquisition.robot).apply(cfg)


def robot_of(cfg: RocsConfig, backend: str) -> tuple[str, str]:
    """Which robot a backend's observations are of: ``(name, profile hash)``.

    The twin is the profile ``acquisition.robot`` names; a ROS backend (a live robot or its
    recordings) is the one its topic map's ``robot`` key names, unknown (``("", "")``)
    when the map names none.
    """
    from rocs.config import load_robot

    if backend == "twin":
        robot = load_robot(cfg.acquisition.robot)
        return robot.name, robot.hash
    if backend in ("ros", "rosbag"):
        from acquisition.ros.config import load_topic_map

        named = load_topic_map(cfg.acquisition.ros.topics).robot
        if named is None:
            return "", ""
        robot = load_robot(named)
        return robot.name, robot.hash
    return "", ""


def _one_robot_per_instance(store: Store, selection: list[tuple[str, str]], robot: str) -> None:
    """A store keeps one observation per (instance, repetition, experiment): another
    robot's measurements of the same instance go into another store (then ``rocs transfer``)."""
    by = store.instance_robots()
    for instance, _ in selection:
        others = sorted(by.get(instance, {robot}) - {robot})
        if others:
            raise RocsError(
                f"{store.location}: {instance} is stored as measured by robot {others[0]!r}, not {robot!r}; "
                "acquire another robot into another run directory (one store holds one robot's observations of an instance)"
            )


def catalog_details(catalog: Path | str, classes: set[str]) -> dict:
    """What a catalog backend's numbers depend on beyond the configuration, for the run's
    record: the SHA-256 of the catalog (whose ``classes`` are given) and of the variation
    file beside it, and the variation's validated parameters (a calibration continues from
    a run with them: ``python -m acquisition.twin.calibrate --update-from RUN``)."""
    from acquisition.twin.variation import variation_for, variation_path

    catalog = Path(catalog)
    variation = variation_for(catalog, classes)
    return {
        "catalog_sha256": hashlib.sha256(catalog.read_bytes()).hexdigest(),
        "variation_sha256": None if variation is None else hashlib.sha256(variation_path(catalog).read_bytes()).hexdigest(),
        "variation": None if variation is None else variation.model_dump(mode="json"),
    }


def _same_twin(store, details: dict, where: str) -> None:
    """A resumed acquisition must run the twin the stored observations came from: another
    catalog or other variation parameters would put two twins' numbers in one store, and
    every variance and mean computed from it would mix them (the caller asks only when the
    store holds observations).

    Raises:
        RocsError: naming what differs, when an earlier acquisition recorded a different
            catalog or variation.
    """
    for earlier in store.runs("acquire"):
        before = earlier.details
        if "catalog_sha256" in before and before["catalog_sha256"] != details["catalog_sha256"]:
            raise RocsError(
                f"{where}: its observations were acquired with another catalog (SHA-256 {before['catalog_sha256'][:12]}..., now "
                f"{details['catalog_sha256'][:12]}...); resuming would mix two twins in one store: acquire into a new directory (or remove this one), or put that catalog back"
            )
        if "variation" in before and before["variation"] != details["variation"]:
            raise RocsError(
                f"{where}: its observations were acquired with other variation parameters ({'none' if before['variation'] is None else 'a variation file'} "
                f"then, {'none' if details['variation'] is None else 'a different one'} now); resuming would mix two twins in one store: "
                "acquire into a new directory (or remove this one), or put that variation file back"
            )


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
        backend: backend type name (:data:`acquisition.backend.BACKENDS`).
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
    run_on = make_executor(executor, workers, address)
    if repetitions < 1:
        raise RocsError(f"--repetitions must be at least 1, got {repetitions}")
    backend_type = BACKENDS.get(backend)
    cfg = with_robot(cfg, backend)
    catalog = None
    if backend_type.select is not None:  # recordings say what was measured; a bad one stops here, before the store opens
        selection, repetitions = backend_type.select(cfg, classes, instances, repetitions, list(EXPERIMENTS))
    else:
        catalog = load_catalog(cfg.acquisition.catalog)
        selection = catalog.select(classes, instances)
    run_dir = Path(run_dir)
    robot_name, robot_hash = robot_of(cfg, backend)
    t0 = time.perf_counter()
    with Store(store if store is not None else run_dir, create=True) as store:
        _one_robot_per_instance(store, selection, robot_name)
        stored_keys = store.observation_keys()
        twin_details = {}
        if backend_type.ships_catalog:
            catalog = catalog or load_catalog(cfg.acquisition.catalog)
            twin_details = catalog_details(cfg.acquisition.catalog, set(catalog.classes))
        if twin_details and stored_keys:
            _same_twin(store, twin_details, str(store.location))
        units = plan(stored_keys, selection, repetitions)
        total = sum(len(r) for _, _, r in units)
        with store.transaction() as conn:
            run_id = store.begin_run(
                conn,
                "acquire",
                config=cfg.model_dump(mode="json"),
                config_hash=cfg.digest(),
                seeds={"acquisition": cfg.acquisition.seed, "extraction": cfg.extraction.seed},
                details={"backend": backend, "classes": classes, "instances": instances, "repetitions": repetitions, "workers": workers, "executor": executor, "planned": total,
                         **twin_details},
            )
        if limit is not None:
            units = _truncate(units, limit)
        stored = inserted = skipped = failed = 0
        timings: list[dict] = []
        # Closed here, not when collected: a local worker's backend closes with the stream.
        with contextlib.closing(run_on.run(Job(cfg, backend, run_dir, keep_raw, preview), units)) as stream:
            for res in stream:
                records = [dataclasses.replace(r, robot=robot_name, robot_hash=robot_hash) for r in res.records]
                with store.transaction() as conn:
                    i, s = store.add_observations(records, run_id=run_id, conn=conn)
                    if res.truth:
                        store.add_ground_truth(res.truth, conn=conn)
                inserted, skipped, stored = inserted + i, skipped + s, stored + 1
                failed += sum(1 for r in res.records if r.status == "failed")
                timings.append(res.timings)
                if on_result:
                    on_result(res, stored, total)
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
    robots: dict[tuple[str, int, str], tuple[str, str]] = {}  # who measured each raw observation
    if (run_dir / STORE_FILE).exists():
        with Store(run_dir) as source:
            robots = {(o.instance, o.repetition, o.experiment): (o.robot, o.robot_hash) for o in source.observations()}
            if target.resolve() != run_dir.resolve():
                truth = source.ground_truth()
    inserted = skipped = 0
    with Store(target, create=True) as store:
        with store.transaction() as conn:
            run_id = store.begin_run(conn, "extract", config=cfg.model_dump(mode="json"), config_hash=cfg.digest(),
                                     seeds={"extraction": cfg.extraction.seed}, details={"source": str(run_dir)})
            if truth:
                store.add_ground_truth(truth, conn=conn)
        for (instance, rep), by_exp in sorted(groups.items()):
            records, contexts = [], {}
            for spec in EXPERIMENTS:
                if spec.name not in by_exp:
                    continue
                obs = load_raw(by_exp[spec.name])
                result = extract(obs, cfg.extraction, inputs_for(spec, contexts))
                contexts[spec.name] = dict(result.context)
                robot, robot_hash = robots.get((instance, rep, spec.name), ("", ""))
                records.append(dataclasses.replace(result.record(obs), robot=robot, robot_hash=robot_hash))
            with store.transaction() as conn:
                i, s = store.add_observations(records, run_id=run_id, conn=conn)
            inserted, skipped = inserted + i, skipped + s
    return {"run_id": run_id, "repetitions": len(groups), "inserted": inserted, "skipped": skipped, "store": str(target)}
