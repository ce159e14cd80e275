"""Knowledge generation time for 110, 10^4 and 10^5 generated instances, and its growth.

Clusters per-instance values directly (the store is benchmarked by the import figures),
with the default parameters: k = 4 per property, 100 k-means restarts.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.knowledge.generation import PropertyTable, generate
from rocs.properties import ALL


def tables_for(n_instances: int, n_classes: int = 11, seed: int = 0):
    rng = np.random.default_rng(seed)
    classes = {f"instance_{i}": f"class_{i % n_classes}" for i in range(n_instances)}
    names = list(classes)
    tables = {p: PropertyTable(p, names, rng.random((n_instances, len(d.dimensions)))) for p, d in ALL.items()}
    return classes, tables


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", default="110,10000,100000")
    parser.add_argument("--n-init", type=int, default=100)
    args = parser.parse_args()
    config = KnowledgeConfig(n_init=args.n_init)
    results = {}
    for n in map(int, args.sizes.split(",")):
        classes, tables = tables_for(n)
        start = time.perf_counter()
        qualities, holds, memberships = generate(classes, tables, config)
        elapsed = time.perf_counter() - start
        results[n] = elapsed
        print(f"n={n}: {len(qualities)} qualities, {len(holds)} holds, {len(memberships)} memberships in {elapsed:.2f} s")
    sizes = sorted(results)
    for n in sizes:
        print(f"knowledge_generation_{n}_instances: {results[n]:.3f} s")
    for a, b in zip(sizes, sizes[1:]):
        # growth exponent: time ~ n^e between consecutive sizes
        exponent = np.log(results[b] / results[a]) / np.log(b / a)
        print(f"knowledge_generation_growth_{a}_to_{b}: {results[b] / results[a]:.1f} x (exponent {exponent:.2f})")


if __name__ == "__main__":
    main()
