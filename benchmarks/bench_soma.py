"""The SOMA-aligned export of the real RoCS dataset: its size and export time beside the plain
export's, and what HermiT needs to find it consistent with SOMA + SOMA-OBJ + DUL.

The ontology reasoned over is the one tests/exporters/test_export_soma.py checks: the aligned
real KB with all its measurements (``--measurements``), its imports resolved offline. Wall
seconds depend on the machine's load; CPU seconds (HermiT's JVM) are what an idle machine
needs; the peak is the largest resident set of a HermiT run so far (its Java heap is capped
at soma_hermit.HERMIT_MEMORY_MB). ``--classify`` also times the classification of SOMA + the
export's TBox.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "exporters"))

from rdflib import OWL, RDF, Graph  # noqa: E402
from soma_hermit import HERMIT_MEMORY_MB, REUSE, hermit, merged_ntriples, tbox_of  # noqa: E402

from kb_exporters import ExportOptions, ExportSource, exporter_for  # noqa: E402
from kb_exporters.owl import build_graph, serialize  # noqa: E402
from kb_exporters.soma import ONTOLOGY_FILES, ontology_file, write_offline_imports  # noqa: E402
from rocs.config import load_config  # noqa: E402
from rocs.dataset import import_rocs  # noqa: E402
from rocs.knowledge import build_kb  # noqa: E402
from rocs.store import Store  # noqa: E402

BASE = "https://rocs.example.org/kb#"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--classify", action="store_true", help="also classify SOMA + the export's TBox")
    args = parser.parse_args()
    cfg = load_config(ROOT / "config" / "rocs.yaml")
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(tmp)
        with Store(root / "run", create=True) as store:
            import_rocs(ROOT / "data" / "rocs-dataset", store, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
            build_kb(store, cfg.knowledge, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
            source = ExportSource(store)
            for align in ("none", "soma"):
                out = root / f"{align}.ttl"
                start = time.perf_counter()
                report = exporter_for("ttl").export(source, out, ExportOptions(align=align))
                print(f"soma.export_ttl_{align}_s: {time.perf_counter() - start:.3f} s")
                print(f"soma.export_ttl_{align}_triples: {report['triples']} triples")
                print(f"soma.export_ttl_{align}_bytes: {out.stat().st_size} bytes")
            rows = store.measurements(include_failed=True)
            g = build_graph(source.kb, BASE, measurements=rows, align="soma")
        out = root / "kb.owl"
        out.write_bytes(serialize(g, "owl"))
        write_offline_imports(root)
        merged_ntriples(out, root / "merged.nt")
        seconds: dict = {}
        peak_mb: dict = {}
        hermit(root / "merged.nt", REUSE, "-k", seconds=seconds, step="consistency")
        peak_mb["consistency"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss // 1024
        if args.classify:
            soma = Graph()
            for iri in ONTOLOGY_FILES:
                soma.parse(ontology_file(iri), format="xml")
            tbox = soma + tbox_of(Graph().parse(out, format="xml"))
            tbox.remove((None, OWL.imports, None))
            tbox.serialize(root / "tbox.nt", format="nt", encoding="utf-8")
            hermit(root / "tbox.nt", "-c", "-U", seconds=seconds, step="classification")
            peak_mb["classification"] = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss // 1024
        print(f"soma.hermit_individuals: {len(set(g.subjects(RDF.type, OWL.NamedIndividual)))} individuals")
        print(f"soma.hermit_heap_cap_mb: {HERMIT_MEMORY_MB} MB")
        for step, (wall, cpu) in seconds.items():
            print(f"soma.hermit_{step}_wall_s: {wall} s")
            print(f"soma.hermit_{step}_cpu_s: {cpu} s")
            print(f"soma.hermit_{step}_peak_so_far_mb: {peak_mb[step]} MB")
        print(f"soma.load_average_1min: {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
