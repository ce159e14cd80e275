"""How two robots' raw measurements of the same objects differ, per property and dimension.

``python -m rocs.evaluation.robot_difference RUN_A RUN_B [--csv FILE]`` pairs the instances
both stores measured (per-instance means over repetitions, failed values left out) and
prints, per (property, dimension): the mean of each robot, the median ratio B / A, the
Spearman rank correlation (do they order the objects alike?), and the mean within-instance
standard deviation over repetitions of each (how noisy each robot is).
"""

from __future__ import annotations

import argparse
import csv
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
from scipy.stats import spearmanr

from rocs.core.errors import RocsError
from rocs.store import Store

COLUMNS = ("property", "dimension", "pairs", "mean_a", "mean_b", "median_ratio_b_a", "spearman", "repetition_sd_a", "repetition_sd_b")


def _samples(run: Path) -> dict[tuple[str, str], dict[str, list[float]]]:
    out: dict[tuple[str, str], dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    with Store(run) as store:
        for m in store.measurements():
            if m.value is not None:
                out[(m.property, m.dimension)][m.instance].append(m.value)
    return out


def compare(run_a: Path, run_b: Path) -> list[dict]:
    """One row per (property, dimension) both runs measured (see the module docstring).

    Raises:
        RocsError: when the runs share no measured instance."""
    a, b = _samples(run_a), _samples(run_b)
    rows = []
    for key in sorted(set(a) & set(b)):
        shared = sorted(set(a[key]) & set(b[key]))
        if not shared:
            continue
        ma = np.array([np.mean(a[key][i]) for i in shared])
        mb = np.array([np.mean(b[key][i]) for i in shared])
        nonzero = np.abs(ma) > 1e-12
        sd = lambda s: float(np.mean([np.std(s[i], ddof=1) for i in shared if len(s[i]) > 1])) if any(len(s[i]) > 1 for i in shared) else float("nan")
        rho = spearmanr(ma, mb).statistic if len(shared) > 2 and np.ptp(ma) > 0 and np.ptp(mb) > 0 else float("nan")
        rows.append({
            "property": key[0], "dimension": key[1], "pairs": len(shared), "mean_a": float(ma.mean()), "mean_b": float(mb.mean()),
            "median_ratio_b_a": float(np.median(mb[nonzero] / ma[nonzero])) if nonzero.any() else float("nan"),
            "spearman": float(rho), "repetition_sd_a": sd(a[key]), "repetition_sd_b": sd(b[key]),
        })
    if not rows:
        raise RocsError(f"{run_a} and {run_b} share no measured instance")
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m rocs.evaluation.robot_difference", description=__doc__.splitlines()[0])
    parser.add_argument("run_a", type=Path)
    parser.add_argument("run_b", type=Path)
    parser.add_argument("--csv", type=Path, help="also write the table here")
    args = parser.parse_args(argv)
    try:
        rows = compare(args.run_a, args.run_b)
    except RocsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for r in rows:
        print("| " + " | ".join(f"{r[c]:.4g}" if isinstance(r[c], float) else str(r[c]) for c in COLUMNS) + " |")
    if args.csv:
        with args.csv.open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            writer.writeheader()
            writer.writerows(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
