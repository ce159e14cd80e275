"""Extraction time per observation and per property, on raw twin observations.

Reads every raw observation of a run acquired with ``rocs acquire --keep-raw`` (or the
first ``--limit`` of each experiment) and times :func:`rocs.extraction.extract` on each,
twice per observation, keeping the faster run (the machine is shared; the minimum is the
cost, the rest is waiting). The visual experiment yields three properties (size,
flatness, hollowness) from one call; its time is also split by stage.

Prints ``name: value unit`` lines.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

from rocs.config import load_config
from rocs.experiments import extract, load_raw
from rocs.features import bounding_box, depth_to_cloud, find_marker, find_table, object_points, top_level_plane
from rocs.threads import one_thread

PROPERTIES = {"visual": "size+flatness+hollowness", "rigidity": "rigidity", "roughness": "roughness", "weight": "heaviness"}


def _best(fn, repeats: int = 2) -> float:
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - start)
    return best


def _visual_stages(obs, params) -> dict[str, float]:
    d = obs.data
    geometry = dict(leaf=params.voxel_leaf, threshold=params.ransac_threshold, iterations=params.ransac_iterations, seed=params.seed)
    roi = dict(radius=params.roi_radius, max_height=params.roi_height, cluster_distance=params.cluster_distance)
    times = {}
    start = time.perf_counter()
    marker = find_marker(d.side, d.reference_marker)
    times["markers_side"] = time.perf_counter() - start
    start = time.perf_counter()
    cloud = depth_to_cloud(d.side)
    table = find_table(cloud, marker.world_position, **geometry)
    times["table_side"] = time.perf_counter() - start
    start = time.perf_counter()
    bounding_box(object_points(cloud, table, marker.world_position, **roi), table)
    times["box_side"] = time.perf_counter() - start
    top_marker = find_marker(d.top, d.reference_marker)
    start = time.perf_counter()
    top_cloud = depth_to_cloud(d.top)
    top_table = find_table(top_cloud, top_marker.world_position, **geometry)
    times["table_top"] = time.perf_counter() - start
    start = time.perf_counter()
    top_level_plane(object_points(top_cloud, top_table, top_marker.world_position, **roi), top_table,
                    normal_radius=params.normal_radius, normal_angle=params.normal_angle, **geometry)
    times["top_plane"] = time.perf_counter() - start
    return times


def _time_extraction(files, params, limit: int) -> tuple[dict, dict]:
    by_experiment: dict[str, list[float]] = defaultdict(list)
    stages: dict[str, list[float]] = defaultdict(list)
    context: dict[tuple[str, int], dict] = {}
    for path in sorted(files, key=lambda p: ("visual" not in p.name, str(p))):
        obs = load_raw(path)
        if limit and len(by_experiment[obs.experiment]) >= limit:
            continue
        key = (obs.instance, obs.repetition)
        result = extract(obs, params, context.get(key))
        if obs.experiment == "visual":
            context[key] = result.context
            if result.context:
                for name, value in _visual_stages(obs, params).items():
                    stages[name].append(value)
        by_experiment[obs.experiment].append(_best(lambda: extract(obs, params, context.get(key))))
    return by_experiment, stages


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run_dir", type=Path, nargs="?", help="run directory acquired with --keep-raw (default: acquire one instance per class now)")
    parser.add_argument("--config", type=Path, default=Path("config/rocs.yaml"))
    parser.add_argument("--limit", type=int, default=0, help="observations per experiment (0: all)")
    args = parser.parse_args()
    cfg = load_config(args.config)
    params = cfg.extraction
    if args.run_dir is None:
        # Self-contained for `make bench`: one instance of every class, one repetition.
        from rocs.pipeline import acquire

        args.run_dir = Path(tempfile.mkdtemp(prefix="bench-extraction-"))
        acquire(cfg, args.run_dir, instances=1, repetitions=1, keep_raw=True)
        print(f"acquired a sample into {args.run_dir}")
    files = sorted((args.run_dir / "raw").glob("*/r*_*.npz"))
    if not files:
        raise SystemExit(f"{args.run_dir}/raw holds no raw observations (acquire with --keep-raw)")
    with one_thread():  # as acquisition runs it (rocs.pipeline)
        by_experiment, stages = _time_extraction(files, params, args.limit)
    for experiment, times in by_experiment.items():
        print(f"{experiment} observations yield {PROPERTIES[experiment]}; n = {len(times)}")
        print(f"extract_{experiment}_ms_per_observation: {1000 * np.mean(times):.3f} ms")
        print(f"extract_{experiment}_ms_max: {1000 * np.max(times):.3f} ms")
    for name, times in stages.items():
        print(f"visual_stage_{name}_ms: {1000 * np.mean(times):.3f} ms")


if __name__ == "__main__":
    main()
