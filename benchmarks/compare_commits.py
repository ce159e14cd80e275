"""Before and after: the twin and pipeline figures of several commits, one after another.

Each commit is checked out into a temporary ``git worktree`` and measured by *this* tree's
``bench_twin.py`` with the commit's code first on ``PYTHONPATH``, so every commit is timed
by the same benchmark, on the same machine, in one run. Prints each commit's figures, then
a table of the chosen figures with the ratio of each commit to the first.

Run (not part of ``make bench``; about a minute per commit with the default sample):
``.venv/bin/python benchmarks/compare_commits.py 748b605 HEAD [--instances 2]``
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
FIGURE = re.compile(r"^([A-Za-z0-9_.\-]+): (-?[0-9.]+(?:e[-+]?\d+)?) ?(\S*)")
TABLE = (
    "twin_visual_seconds_per_observation",
    "twin_rigidity_seconds_per_observation",
    "twin_roughness_seconds_per_observation",
    "twin_weight_seconds_per_observation",
    "pipeline_visual_extract_seconds",
    "pipeline_sample_1_workers_cpu_seconds_per_repetition",
    "pipeline_sample_2_workers_cpu_seconds_per_repetition",
    "pipeline_sample_1_workers_wall",
    "pipeline_sample_2_workers_wall",
    "parallel_speedup_2_workers",
)


def measure(commit: str, instances: int) -> dict[str, float]:
    with tempfile.TemporaryDirectory(prefix="rocs-commit-") as tmp:
        tree = Path(tmp) / "tree"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-q", str(tree), commit], check=True)
        try:
            env = dict(os.environ, PYTHONPATH=str(tree))
            cmd = [sys.executable, str(ROOT / "benchmarks" / "bench_twin.py"), "--instances", str(instances)]
            out = subprocess.run(cmd, env=env, cwd=tree, capture_output=True, text=True)
            if out.returncode != 0:
                raise SystemExit(f"{commit}: bench_twin failed\n{out.stderr[-3000:]}")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tree)], check=True)
    print(f"== {commit}\n{out.stdout}", flush=True)
    return {m.group(1): float(m.group(2)) for m in map(FIGURE.match, out.stdout.splitlines()) if m}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("commits", nargs="+", help="commits to measure, the first is the reference")
    parser.add_argument("--instances", type=int, default=2, help="pipeline sample: the first N instances of each class, 1 repetition")
    args = parser.parse_args()
    names = [subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", c], capture_output=True, text=True, check=True).stdout.strip() for c in args.commits]
    results = [measure(c, args.instances) for c in names]
    print("| figure | " + " | ".join(names) + " |")
    print("|---|" + "---:|" * len(names))
    for key in TABLE:
        values = [r.get(key) for r in results]
        base = values[0]
        cells = [f"{v:.3f}" + (f" ({v / base:.2f}x)" if base and v is not None and i else "") if v is not None else "-" for i, v in enumerate(values)]
        print(f"| {key} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
