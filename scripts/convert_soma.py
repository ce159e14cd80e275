"""Regenerate the RDF/XML copies of SOMA and DUL shipped in kb_exporters/ontologies/soma/.

SOMA publishes its modules in OWL 2 functional syntax, which rdflib, owlready2 and
SWI-Prolog's semweb (KnowRob's store) cannot read. The copies beside ``ofn/`` are the same
ontologies as RDF/XML, written by py-horned-owl; the conversion is deterministic, and
tests/exporters/test_soma_files.py checks that the committed copies are what this script
writes. Run it after replacing a file in ``ofn/``:

    python scripts/convert_soma.py
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kb_exporters.soma import ONTOLOGY_DIR, convert_functional_syntax  # noqa: E402


def main() -> None:
    for source in sorted((ONTOLOGY_DIR / "ofn").glob("*.owl")):
        target = ONTOLOGY_DIR / source.name
        target.write_bytes(convert_functional_syntax(source))
        print(f"{source} -> {target} ({target.stat().st_size} bytes)")


if __name__ == "__main__":
    main()
