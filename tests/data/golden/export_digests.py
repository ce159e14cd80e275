"""Digests of the real dataset's exports in every format, provenance left out.

Run as a script with a RoCS checkout first on ``PYTHONPATH`` to print the digests that
checkout gives (``real_exports.json`` was made so at commit 36ab152, before the
architecture work); ``tests/exporters/test_export_golden.py`` compares today's exports
with it. Provenance (configuration hash, library versions, run ids, parameters) is left
out because it names the software, not the knowledge: what must not change is every
class, quality, membership, holds fact and measured value.

Usage: ``PYTHONPATH=CHECKOUT python tests/data/golden/export_digests.py [RUN_DIR]``
"""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tempfile
from pathlib import Path

# format -> (output name, export options)
EXPORTS = {
    "asp": ("kb.lp", {"measurements": True}),
    "ttl": ("kb.ttl", {"measurements": True, "fuzzy": True}),
    "nt": ("kb.nt", {"measurements": True}),
    "jsonld": ("kb.jsonld", {}),
    "owl": ("kb.owl", {}),
    "tuples": ("kb.csv", {}),
    "rocs-json": ("json", {}),
    "rocs-csv": ("csv", {}),
}
ONTOLOGY_NODES = ("https://rocs.example.org/kb",)


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def _rdf_digest(path: Path, fmt: str) -> str:
    from rdflib import Graph, URIRef

    graph = Graph()
    graph.parse(path, format={"ttl": "turtle", "nt": "nt", "jsonld": "json-ld", "owl": "xml"}[fmt])
    for node in ONTOLOGY_NODES:
        graph.remove((URIRef(node), None, None))
    # Blank-node labels are arbitrary: sort the N-Triples after naming each blank node by
    # what it says (memberships and centroid components are the only blank nodes).
    lines = sorted(graph.serialize(format="nt").splitlines())
    return _digest("\n".join(_canonical_bnodes(lines)).encode())


def _canonical_bnodes(lines: list[str]) -> list[str]:
    by_node: dict[str, list[str]] = {}
    for line in lines:
        if line.startswith("_:"):
            node, rest = line.split(" ", 1)
            by_node.setdefault(node, []).append(rest)
    names = {node: "_:" + _digest("\n".join(sorted(rests)).encode())[:16] for node, rests in by_node.items()}
    out = []
    for line in lines:
        for node, name in names.items():
            line = line.replace(node + " ", name + " ")
        out.append(line)
    return sorted(out)


def digests(run_dir: Path) -> dict[str, str]:
    """The digest of every export of ``run_dir``'s KB (the default base IRI)."""
    from kb_exporters import EXPORTERS, ExportOptions, ExportSource
    from rocs.store import Store

    out: dict[str, str] = {}
    with tempfile.TemporaryDirectory() as tmp, Store(run_dir) as store:
        source = ExportSource(store)
        for fmt, (name, options) in EXPORTS.items():
            target = Path(tmp) / name
            EXPORTERS[fmt].export(source, target, ExportOptions(**options))
            if fmt == "asp":
                kept = [line for line in target.read_text().splitlines() if not line.startswith("provenance(")]
                out[fmt] = _digest("\n".join(kept).encode())
            elif fmt in ("ttl", "nt", "jsonld", "owl"):
                out[fmt] = _rdf_digest(target, fmt)
            elif target.is_dir():
                for f in sorted(target.iterdir()):
                    if f.name != "provenance.json":
                        out[f"{fmt}/{f.name}"] = _digest(f.read_bytes())
            else:
                out[fmt] = _digest(target.read_bytes())
    return out


def main() -> None:
    rocs = [sys.executable, "-m", "rocs"]
    if len(sys.argv) > 1:
        run = Path(sys.argv[1])
        print(json.dumps(digests(run), indent=1, sort_keys=True))
        return
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "real"
        subprocess.run([*rocs, "import-rocs", "data/rocs-dataset", str(run)], check=True, capture_output=True)
        subprocess.run([*rocs, "build-kb", str(run)], check=True, capture_output=True)
        print(json.dumps(digests(run), indent=1, sort_keys=True))


if __name__ == "__main__":
    main()
