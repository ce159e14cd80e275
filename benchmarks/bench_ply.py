"""Is Open3D the best tool for what `rocs inspect` does? The figures behind the decision.

Measures, in this venv: the disk taken by Open3D and by the distributions only it pulls in,
its import time in a fresh process (numpy's beside it), writing a 640x480 view's cloud as
binary PLY with RoCS's NumPy writer and with Open3D (both read back by Open3D and compared),
thinning it to the 2.5 mm voxel grid with ``rocs.features.clouds.voxel_grid`` and with
Open3D's ``voxel_down_sample``, and whether Open3D's ``segment_plane`` gives the same plane
in repeated calls with the same seed.

Usage: ``.venv/bin/python benchmarks/bench_ply.py [--repeats N]``
Prints ``name: value unit`` lines.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rocs.features.clouds import voxel_grid  # noqa: E402
from rocs.inspection.ply import write_ply  # noqa: E402


def _name(text: str) -> str:
    return re.split(r"[ ;<>=!\[~(]", text, maxsplit=1)[0].lower().replace("_", "-")


def _exclusive_distributions(root: str) -> list[metadata.Distribution]:
    """``root`` and the installed distributions that nothing outside its dependencies requires."""
    dists = {_name(d.metadata["Name"]): d for d in metadata.distributions()}

    def requires(name: str) -> set[str]:
        return {n for r in dists[name].requires or [] if "extra ==" not in r and (n := _name(r)) in dists}

    required_by: dict[str, set[str]] = {n: set() for n in dists}
    for n in dists:
        for r in requires(n):
            required_by[r].add(n)
    closure, stack = set(), [root]
    while stack:
        n = stack.pop()
        if n not in closure:
            closure.add(n)
            stack += requires(n)
    exclusive = {root}
    while grown := {n for n in closure - exclusive if required_by[n] and required_by[n] <= exclusive}:
        exclusive |= grown
    return [dists[n] for n in sorted(exclusive)]


def _size(dist: metadata.Distribution) -> int:
    total = 0
    for f in dist.files or []:
        try:
            total += os.path.getsize(dist.locate_file(f))
        except OSError:
            pass
    return total


def _import_seconds(module: str, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run([sys.executable, "-c", f"import {module}"], check=True, capture_output=True)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def _view() -> tuple[np.ndarray, np.ndarray]:
    """A 640x480 depth view of a table about 1 m away with a box on it, 2 mm depth noise."""
    rng = np.random.default_rng(0)
    v, u = np.mgrid[0:480, 0:640]
    z = 1.0 + 0.4 * v / 480 + rng.normal(0, 0.002, v.shape)
    box = (np.abs(u - 320) < 60) & (np.abs(v - 260) < 50)
    z[box] -= 0.08
    points = np.column_stack([((u - 320) * z / 525).ravel(), ((v - 240) * z / 525).ravel(), z.ravel()])
    colors = rng.integers(0, 256, (len(points), 3), dtype=np.uint8)
    return points, colors


def _best(step, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    points, colors = _view()
    print(f"cloud_points: {len(points)} points")
    try:
        import open3d as o3d
    except ImportError:
        o3d = None
        print("open3d: not installed (pip install rocs[open3d]); only RoCS's own figures follow")
    with tempfile.TemporaryDirectory() as tmp:
        ours = Path(tmp) / "numpy.ply"
        print(f"ply_write_numpy: {_best(lambda: write_ply(ours, points, colors, ['bench']), args.repeats) * 1000:.1f} ms")
        print(f"ply_size: {ours.stat().st_size / 1e6:.2f} MB")
        print(f"voxel_grid_rocs: {_best(lambda: voxel_grid(points, 0.0025), args.repeats) * 1000:.1f} ms ({len(voxel_grid(points, 0.0025).points)} voxels)")
        if o3d is None:
            return
        exclusive = _exclusive_distributions("open3d")
        print(f"open3d_installed: {_size(exclusive[[_name(d.metadata['Name']) for d in exclusive].index('open3d')]) / 1e6:.0f} MB")
        print(f"open3d_with_what_only_it_needs: {sum(map(_size, exclusive)) / 1e6:.0f} MB ({len(exclusive)} distributions)")
        print(f"import_open3d: {_import_seconds('open3d', args.repeats):.2f} s")
        print(f"import_numpy: {_import_seconds('numpy', args.repeats):.2f} s")

        theirs = str(Path(tmp) / "open3d.ply")

        def open3d_write():
            cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
            cloud.colors = o3d.utility.Vector3dVector(colors / 255.0)
            o3d.io.write_point_cloud(theirs, cloud)

        print(f"ply_write_open3d: {_best(open3d_write, args.repeats) * 1000:.1f} ms")
        for label, path in (("numpy", str(ours)), ("open3d", theirs)):
            back = o3d.io.read_point_cloud(path)
            same = np.array_equal(np.asarray(back.points), points) and np.array_equal(np.rint(np.asarray(back.colors) * 255).astype(np.uint8), colors)
            print(f"open3d_reads_{label}_ply_exactly: {int(same)} (1 = yes)")
        cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
        print(f"voxel_grid_open3d: {_best(lambda: cloud.voxel_down_sample(0.0025), args.repeats) * 1000:.1f} ms "
              f"({len(cloud.voxel_down_sample(0.0025).points)} voxels)")
        planes = set()
        for _ in range(6):
            o3d.utility.random.seed(0)
            model, _ = cloud.segment_plane(distance_threshold=0.02, ransac_n=3, num_iterations=1000)
            planes.add(tuple(np.round(model, 9)))
        print(f"open3d_segment_plane_distinct_planes: {len(planes)} in 6 calls with seed 0")


if __name__ == "__main__":
    main()
