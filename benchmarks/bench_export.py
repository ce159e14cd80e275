"""Export time and file size of a knowledge base of 10^5 generated instances, in ASP and
Turtle (and any other registered format given with --formats).

The knowledge base is generated, not read from a store: per-instance values scatter
around a centre per class (seeded), functional properties are composed from them, and
``rocs.knowledge.generation.generate`` clusters them (k = 4, one k-means start: the
restarts change the qualities, not the size of what is exported). Only the export is
timed: building the exporter's representation (facts or graph) and writing the file.
For ASP, clingo's grounding of the written file is timed too, since that is what a
planner pays to read it.
"""

from __future__ import annotations

import argparse
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from rocs.config import KnowledgeConfig
from rocs.knowledge import KnowledgeBase, Membership, Quality
from rocs.knowledge.generation import PropertyTable, generate
from rocs.properties import ALL, PHYSICAL

SUFFIX = {"asp": ".lp", "ttl": ".ttl", "nt": ".nt", "jsonld": ".jsonld", "owl": ".owl", "tuples": ".csv"}


def generated_kb(n_instances: int, n_classes: int, seed: int) -> KnowledgeBase:
    rng = np.random.default_rng(seed)
    names = [f"object_{c}_{i}" for c in range(n_classes) for i in range(n_instances // n_classes)]
    class_of = {name: name.rsplit("_", 1)[0] for name in names}
    class_index = np.repeat(np.arange(n_classes), n_instances // n_classes)
    physical = {}
    for prop, d in PHYSICAL.items():
        centres = rng.uniform(0.05, 0.95, (n_classes, len(d.dimensions)))
        physical[prop] = np.clip(centres[class_index] + rng.normal(0, 0.05, (len(names), len(d.dimensions))), 0, 1)
    tables = {}
    for prop, d in ALL.items():
        if d.is_physical:
            values = physical[prop]
        else:
            columns = [sign * physical[p][:, PHYSICAL[p].dimensions.index(dim)] for p, dim, sign in d.composition]
            values = np.column_stack(columns)
        tables[prop] = PropertyTable(prop, names, values)
    qualities, by_instance, memberships = generate(class_of, tables, KnowledgeConfig(n_init=1, seed=seed))
    by_class: dict[str, dict[str, Membership]] = {}
    for m in memberships:
        by_class.setdefault(m["class_name"], {})[m["quality"]] = Membership(m["class_name"], m["quality"], m["proportion"], m["count"], m["class_size"])
    provenance = {"run_id": "bench", "config_hash": "bench", "rocs_version": "bench", "seeds": {"kmeans": seed}}
    return KnowledgeBase(
        class_of,
        {q["label"]: Quality(q["label"], q["property"], q["idx"], tuple(q["centroid"])) for q in qualities},
        by_instance,
        by_class,
        provenance,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--instances", type=int, default=100_000)
    parser.add_argument("--classes", type=int, default=100)
    parser.add_argument("--formats", default="asp,ttl")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    start = time.perf_counter()
    kb = generated_kb(args.instances, args.classes, args.seed)
    n = len(kb.instances)
    print(f"generated {n} instances, {len(kb.memberships)} classes, {sum(map(len, kb.memberships.values()))} memberships in {time.perf_counter() - start:.1f} s")

    source = ExportSource(store=None)
    source.kb = kb  # the export reads only the knowledge base (no --measurements)
    with tempfile.TemporaryDirectory() as tmp:
        for fmt in args.formats.split(","):
            out = Path(tmp) / f"kb{SUFFIX.get(fmt, '')}"
            start = time.perf_counter()
            report = EXPORTERS[fmt].export(source, out, ExportOptions())
            elapsed = time.perf_counter() - start
            size = out.stat().st_size
            count = report.get("triples", report.get("facts", report.get("tuples")))
            print(f"export_{fmt}_{n}_instances: {elapsed:.2f} s")
            print(f"export_{fmt}_{n}_instances_size: {size / 1e6:.1f} MB")
            print(f"export_{fmt}_{n}_instances_statements: {count} {'triples' if 'triples' in report else 'facts'}")
            print(f"export_{fmt}_{n}_instances_throughput: {count / elapsed:.0f} statements/s")
            if fmt == "asp":
                import clingo

                start = time.perf_counter()
                ctl = clingo.Control(["--warn=none"])
                ctl.load(str(out))
                ctl.ground([("base", [])])
                atoms = sum(1 for _ in ctl.symbolic_atoms)
                print(f"export_asp_{n}_instances_clingo_ground: {time.perf_counter() - start:.2f} s ({atoms} atoms)")
            out.unlink()
    print(f"export_peak_rss: {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB")


if __name__ == "__main__":
    main()
