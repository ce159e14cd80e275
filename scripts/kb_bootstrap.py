"""How stable is a run's KB under its own repetition noise? The ceiling of the fidelity
report's KB agreement.

``python scripts/kb_bootstrap.py RUN_DIR [--replicas 20] [--seed 0]`` draws replicas of the
run: every instance's repetitions resampled with replacement (the same draw for all its
properties, as one repetition measures them together), the per-instance means taken, and
a KB built from them with the default knowledge configuration. It prints, per property,
the share of class pairs on which a replica's KB agrees with the run's own KB whether the
two classes share their dominant quality (the measure of ``rocs evaluate fidelity``): a twin
that varied exactly as the real robot does would agree with the real KB about as often.
"""

from __future__ import annotations

import argparse
import itertools
from collections import defaultdict
from pathlib import Path

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.knowledge.generation import PropertyTable, generate, instance_values
from rocs.properties import ALL, KNOWLEDGE
from rocs.store import Store


def dominant(classes: dict[str, str], tables: dict[str, PropertyTable], config: KnowledgeConfig) -> dict[tuple[str, str], str]:
    """``{(property, class): the quality most of its instances hold}`` (ties: lowest label)."""
    _, _, memberships = generate(classes, tables, config)
    best: dict[tuple[str, str], tuple[float, str]] = {}
    for m in memberships:
        key = (m["quality"].rsplit("_", 1)[0], m["class_name"])
        candidate = (-m["proportion"], m["quality"])
        if key not in best or candidate < best[key]:
            best[key] = candidate
    return {key: quality for key, (_, quality) in best.items()}


def agreement(a: dict[tuple[str, str], str], b: dict[tuple[str, str], str]) -> dict[str, float]:
    """Per property, the share of class pairs on which both agree whether the pair shares its dominant quality."""
    out = {}
    for prop in ALL:
        classes = sorted({c for p, c in a if p == prop} & {c for p, c in b if p == prop})
        pairs = list(itertools.combinations(classes, 2))
        if pairs:
            out[prop] = float(np.mean([(a[prop, x] == a[prop, y]) == (b[prop, x] == b[prop, y]) for x, y in pairs]))
    return out


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--replicas", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    config = KnowledgeConfig()
    with Store(args.run) as store:
        classes, tables = instance_values(store, config.aggregation)
        # {(instance, property): {repetition: {dimension: value}}}
        values: dict[tuple[str, str], dict[int, dict[str, float]]] = defaultdict(lambda: defaultdict(dict))
        for m in store.measurements():
            if m.value is not None and m.property in KNOWLEDGE:
                values[m.instance, m.property][m.repetition][m.dimension] = m.value
    reference = dominant(classes, tables, config)
    rng = np.random.default_rng(args.seed)
    shares: dict[str, list[float]] = defaultdict(list)
    for _ in range(args.replicas):
        draws = {instance: rng.random(10) for instance in classes}
        replica = {}
        for prop, table in tables.items():
            dims = KNOWLEDGE[prop].dimensions
            rows = []
            for instance, row in zip(table.instances, table.values):
                reps = sorted(r for r, v in values[instance, prop].items() if all(d in v for d in dims))
                if not reps:  # composed from other properties in this store: kept as it is
                    rows.append(row)
                    continue
                chosen = [reps[int(u * len(reps))] for u in draws[instance][: len(reps)]]
                rows.append([np.mean([values[instance, prop][r][d] for r in chosen]) for d in dims])
            replica[prop] = PropertyTable(prop, table.instances, np.array(rows, dtype=float))
        for prop, share in agreement(dominant(classes, replica, config), reference).items():
            shares[prop].append(share)
    print(f"{'property':12s} {'median':>6s} {'min':>5s} {'max':>5s}  replicas >= 90 %  ({args.replicas} replicas of {args.run})")
    for prop, s in shares.items():
        s_arr = np.array(s)
        print(f"{prop:12s} {np.median(s_arr):6.2f} {s_arr.min():5.2f} {s_arr.max():5.2f}  {(s_arr >= 0.9).mean():.0%}")


if __name__ == "__main__":
    main()
