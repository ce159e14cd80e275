"""Twin throughput and the full-protocol wall time (issue 3 and issue 9 items 1-3).

1. Twin only: every experiment once for one instance of every class, timing wall, physics
   (``stepSimulation``) and rendering (``getCameraImage``) seconds; the rigidity press
   uses the catalog's true height as its approach hint (the pipeline uses the extracted
   one). Physics plus rendering is the floor the twin cannot go below without simulating
   or drawing less.
2. Pipeline sample: acquisition + extraction + store for every catalog instance, one
   repetition (110 repetitions: a tenth of the full protocol, with its mix of objects),
   with 1 worker and with 2 workers; the full protocol is estimated as ten times each
   (said as such in the figure names). Per repetition: user and system CPU seconds and
   page faults; with 1 worker, each experiment's acquisition split into physics,
   rendering and the rest, and its extraction.
3. ``--full``: also run the full protocol (110 x 10 x 4) for real with ``--workers``
   workers (``make bench`` does, with 2).

The machine's load average is printed first: on a shared machine wall times are higher
than on an idle one. Run: ``.venv/bin/python benchmarks/bench_twin.py [--full]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import tempfile
import time
from pathlib import Path

from acquisition.backend import Trial
from rocs.experiments import EXPERIMENTS, run, seed_for
from acquisition.twin.backend import TwinBackend
from acquisition.twin.catalog import load_catalog
from acquisition.twin.variation import variation_for
from rocs.config import load_config
from rocs.pipeline import acquire

ROOT = Path(__file__).resolve().parents[1]
TARGET = 600.0  # s: the full protocol with 2 workers (issue 9)
EXPERIMENT_TARGET = 0.250  # s: twin wall seconds per experiment


def _full_protocol(cfg) -> tuple[int, int]:
    """``(instance x repetition count, repetitions)`` of the config's ``full`` profile."""
    profile = cfg.acquisition.profiles["full"]
    instances = load_catalog(cfg.acquisition.catalog).select(profile.classes, profile.instances)
    return len(instances) * profile.repetitions, profile.repetitions


def _cfg():
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    acq = cfg.acquisition.model_copy(update={"catalog": ROOT / cfg.acquisition.catalog})
    return cfg.model_copy(update={"acquisition": acq})


def twin_only(cfg) -> None:
    catalog = load_catalog(cfg.acquisition.catalog)
    twin = TwinBackend(catalog, cfg.acquisition.twin, variation=variation_for(cfg.acquisition.catalog, set(catalog.classes)), arm_at_press_only=True)
    rows: dict[str, list[tuple[float, float, float, float]]] = {e: [] for e in EXPERIMENTS.names()}
    load_times = []
    full_reps, repetitions = _full_protocol(cfg)
    cpu0 = time.process_time()
    for cls, spec in catalog.classes.items():
        inst = spec.instances[0]
        t0 = time.perf_counter()
        twin.load(inst.name)
        load_times.append(time.perf_counter() - t0)
        for experiment in EXPERIMENTS.names():
            p0, r0 = twin.physics_seconds, twin.render_seconds
            t0 = time.perf_counter()
            trial = Trial(inst.name, cls, 1, seed_for(0, inst.name, 1, experiment))
            obs = run(twin, experiment, trial, cfg.acquisition.experiments, {"height": inst.size[2]})
            wall = time.perf_counter() - t0
            rows[experiment].append((wall, twin.physics_seconds - p0, twin.render_seconds - r0, obs.meta["sim_time"]))
    cpu = time.process_time() - cpu0
    twin.close()
    total_wall = sum(r[0] for v in rows.values() for r in v)
    total_phys = sum(r[1] for v in rows.values() for r in v)
    total_rend = sum(r[2] for v in rows.values() for r in v)
    for experiment, values in rows.items():
        wall = statistics.mean(r[0] for r in values)
        print(f"twin_{experiment}_seconds_per_observation: {wall:.3f} s")
        print(f"twin_{experiment}_observations_per_second: {1 / wall:.2f} 1/s")
        print(f"twin_{experiment}_physics_share: {sum(r[1] for r in values) / sum(r[0] for r in values):.3f} fraction")
        print(f"twin_{experiment}_render_share: {sum(r[2] for r in values) / sum(r[0] for r in values):.3f} fraction")
        print(f"twin_{experiment}_simulated_seconds: {statistics.mean(r[3] for r in values):.2f} s")
    n = len(load_times)
    print(f"twin_scene_build_seconds_per_instance: {statistics.mean(load_times):.3f} s")
    mean = total_wall / (4 * n)
    print(f"twin_seconds_per_experiment_mean: {mean:.3f} s")
    print(f"twin_seconds_per_experiment_to_target: {mean / EXPERIMENT_TARGET:.2f} ratio")
    print(f"twin_physics_share: {total_phys / total_wall:.3f} fraction")
    print(f"twin_render_share: {total_rend / total_wall:.3f} fraction")
    print(f"twin_only_full_protocol_estimate_1_worker: {(total_wall / n + statistics.mean(load_times) / repetitions) * full_reps:.0f} s")
    print(f"twin_cpu_seconds_per_experiment: {cpu / (4 * n):.3f} s")
    print(f"twin_only_full_protocol_estimate_idle_1_worker: {cpu / n * full_reps:.0f} s")
    print(f"twin_only_full_protocol_estimate_idle_2_workers_ideal: {cpu / n * full_reps / 2:.0f} s")
    # The floor: stepping and drawing alone, shared perfectly by 2 workers.
    floor = (total_phys + total_rend) / n * full_reps / 2
    print(f"twin_physics_seconds_per_repetition: {total_phys / n:.3f} s")
    print(f"twin_render_seconds_per_repetition: {total_rend / n:.3f} s")
    print(f"twin_floor_full_protocol_2_workers_estimate: {floor:.0f} s")
    print(f"twin_floor_full_protocol_2_workers_estimate_to_target: {floor / TARGET:.2f} ratio")


def pipeline_sample(cfg, instances: int | None = None) -> None:
    full_reps, _ = _full_protocol(cfg)
    per_rep = {}
    for workers in (1, 2):
        cpu0, children0 = time.process_time(), _children_cpu()
        usage0 = _usage()
        with tempfile.TemporaryDirectory(prefix="rocs-bench-") as run:
            report = acquire(cfg, Path(run), instances=instances, repetitions=1, workers=workers)
        cpu = time.process_time() - cpu0 + _children_cpu() - children0
        user, system, faults = (b - a for a, b in zip(usage0, _usage()))
        reps = report["stored"]
        per_rep[workers] = report["wall_seconds"] / reps
        print(f"pipeline_sample_{workers}_workers_wall: {report['wall_seconds']:.1f} s")
        print(f"pipeline_sample_{workers}_workers_repetitions: {reps} count")
        print(f"pipeline_sample_{workers}_workers_cpu_seconds_per_repetition: {cpu / reps:.3f} s")
        # System time is mostly the kernel faulting in pages the allocator handed back (rocs.allocator).
        print(f"pipeline_sample_{workers}_workers_user_seconds_per_repetition: {user / reps:.3f} s")
        print(f"pipeline_sample_{workers}_workers_system_seconds_per_repetition: {system / reps:.3f} s")
        print(f"pipeline_sample_{workers}_workers_page_faults_per_repetition: {faults / reps:.0f} count")
        if workers == 1:
            timings = report["timings"]
            for experiment in EXPERIMENTS.names():
                acq = statistics.mean(t[experiment]["acquire"] for t in timings)
                ext = statistics.mean(t[experiment]["extract"] for t in timings)
                physics = statistics.mean(t[experiment]["physics"] for t in timings)
                render = statistics.mean(t[experiment]["render"] for t in timings)
                print(f"pipeline_{experiment}_acquire_seconds: {acq:.3f} s")
                # The stages of acquiring: stepping, drawing, and the rest (controller, sensor noise, ground truth).
                print(f"pipeline_{experiment}_acquire_physics_seconds: {physics:.3f} s")
                print(f"pipeline_{experiment}_acquire_render_seconds: {render:.3f} s")
                print(f"pipeline_{experiment}_acquire_other_seconds: {acq - physics - render:.3f} s")
                print(f"pipeline_{experiment}_extract_seconds: {ext:.3f} s")
            acq_total = sum(t[e]["acquire"] for t in timings for e in EXPERIMENTS.names())
            ext_total = sum(t[e]["extract"] for t in timings for e in EXPERIMENTS.names())
            print(f"pipeline_extraction_share: {ext_total / (acq_total + ext_total):.3f} fraction")
    for workers, seconds in per_rep.items():
        print(f"full_protocol_estimate_{workers}_workers: {seconds * full_reps:.0f} s")
        print(f"full_protocol_estimate_{workers}_workers_to_target: {seconds * full_reps / TARGET:.2f} ratio")
    print(f"parallel_speedup_2_workers: {per_rep[1] / per_rep[2]:.2f} x")


def _children_cpu() -> float:
    times = os.times()
    return times.children_user + times.children_system


def _usage() -> tuple[float, float, int]:
    """User and system CPU seconds and minor page faults so far, of this process and its
    finished children (the pool's workers)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + children.ru_utime, own.ru_stime + children.ru_stime, own.ru_minflt + children.ru_minflt


def full(cfg, workers: int) -> None:
    with tempfile.TemporaryDirectory(prefix="rocs-full-") as run:
        report = acquire(cfg, Path(run), repetitions=_full_protocol(cfg)[1], workers=workers)
    print(f"full_protocol_measured_{workers}_workers: {report['wall_seconds']:.0f} s")
    print(f"full_protocol_measured_{workers}_workers_to_target: {report['wall_seconds'] / TARGET:.2f} ratio")
    print(f"full_protocol_failed_observations: {report['failed_observations']} count")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="also run the full protocol")
    parser.add_argument("--workers", type=int, default=2, help="workers of the full run")
    parser.add_argument("--skip-pipeline", action="store_true")
    parser.add_argument("--instances", type=int, default=None, help="pipeline sample: the first N instances of each class (default: all 110)")
    args = parser.parse_args()
    print(f"load_average_1min: {os.getloadavg()[0]:.2f} processes")
    print(f"cpu_count: {os.cpu_count()} cores")
    cfg = _cfg()
    twin_only(cfg)
    if not args.skip_pipeline:
        pipeline_sample(cfg, args.instances)
    if args.full:
        full(cfg, args.workers)


if __name__ == "__main__":
    main()
