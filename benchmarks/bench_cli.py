"""Start-up and whole-command latency of the ``rocs`` CLI, as a planner calling it pays.

Each command runs ``--repeats`` times as a fresh process; the median wall-clock time is
reported with its ratio to the architecture issue's target (``rocs --help`` <= 0.3 s,
``rocs substitute`` on the real KB <= 0.6 s). The real KB is imported from
``data/rocs-dataset`` and built with the default configuration in a temporary directory.

Usage: ``.venv/bin/python benchmarks/bench_cli.py [--repeats N]``
Prints ``name: value unit`` lines.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ROCS = [sys.executable, "-m", "rocs"]
TARGETS = {"help": 0.3, "substitute": 0.6}


def _median_wall(args: list[str], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True, cwd=ROOT)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "real"
        subprocess.run([*ROCS, "import-rocs", "data/rocs-dataset", str(run)], check=True, capture_output=True, cwd=ROOT)
        subprocess.run([*ROCS, "build-kb", str(run)], check=True, capture_output=True, cwd=ROOT)
        commands = {
            "help": [*ROCS, "--help"],
            "substitute": [*ROCS, "substitute", str(run), "--missing", "tray", "--available", "plate,book,ball"],
            "query": [*ROCS, "query", str(run), "reasoning/queries/can_contain.lp", "--available", "plate,book,cup"],
            "info": [*ROCS, "info", str(run)],
            "export_asp": [*ROCS, "export", "asp", str(run), "-o", str(Path(tmp) / "kb.lp")],
        }
        python = _median_wall([sys.executable, "-c", "pass"], args.repeats)
        print(f"cli.python_startup: {python:.3f} s")
        for name, command in commands.items():
            wall = _median_wall(command, args.repeats)
            line = f"cli.{name}: {wall:.3f} s"
            if name in TARGETS:
                line += f" (target {TARGETS[name]} s, ratio {wall / TARGETS[name]:.2f})"
            print(line)


if __name__ == "__main__":
    main()
