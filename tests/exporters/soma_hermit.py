"""HermiT on SOMA with an aligned export, through the jar owlready2 bundles: what the SOMA
tests (test_export_soma.py) and benchmarks/bench_soma.py run.

HermiT runs as its own Java process on one N-Triples file, so no Python-side state (an
owlready2 World, its ``onto_path``) takes part: :func:`merged_ntriples` resolves the
export's owl:imports with rdflib through the XML catalog that ``--offline-imports`` writes.
HermiT's command line then runs only what is asked; owlready2's own sync_reasoner also
realizes every individual against SOMA's ~1000 classes, which on the real KB costs many
times the consistency check.

HermiT's command line exits 0 when it cannot load an ontology (it prints "It all went
pear-shaped" to stderr) or is given an option it does not know (it prints its usage), and
abbreviates the IRIs it prints with prefixes unless told not to (``-N``): :func:`hermit`
and :func:`unsatisfiable` refuse all three rather than read an empty or shortened answer.
"""

from __future__ import annotations

import re
import resource
import subprocess
import time
import xml.etree.ElementTree as ET
from collections import deque
from pathlib import Path

import owlready2
from rdflib import OWL, RDF, RDFS, Graph, URIRef

# The aligned real KB with all its measurements, HermiT's consistency check (individual
# reuse): 3.7 GB resident with a 4 GB heap; 2 GB runs out of memory. 5 GB leaves headroom
# and keeps two of these far below the 24 GiB of the machines the suite runs on.
HERMIT_MEMORY_MB = 5000
# HermiT's individual reuse: an existential is first tried on a node already made for the
# same concept, and HermiT backtracks to a fresh node when that reuse leads to a clash
# (the nondeterministic 'reuse', not the deterministic 'el', which is complete only for EL).
# Either way "satisfiable" means HermiT built a clash-free model. On the real KB it does
# the 440 SOMA dispositions, each of which SOMA gives exactly one affordance with exactly
# one bearer, trigger and event type, in 8 CPU-s instead of 86.
REUSE = "--expansion-strategy=reuse"


def run_hermit(ontology: Path, *actions: str) -> subprocess.CompletedProcess:
    command = [
        owlready2.JAVA_EXE, f"-Xmx{HERMIT_MEMORY_MB}M", "-cp", owlready2.reasoning._HERMIT_CLASSPATH,
        "org.semanticweb.HermiT.cli.CommandLine", "-N", *actions, ontology.as_uri(),
    ]
    return subprocess.run(command, capture_output=True, text=True, timeout=1800)


def hermit(ontology: Path, *actions: str, seconds: dict | None = None, step: str = "") -> str:
    """HermiT's command line on one file; its output. Fails on an inconsistent ontology, on
    a file HermiT could not load and on an option it did not take.

    With ``seconds``, records the run's wall and CPU seconds under ``step`` (the machine may
    be shared: CPU seconds are what an idle machine would need)."""
    before, start = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    result = run_hermit(ontology, *actions)
    if seconds is not None:
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        seconds[step] = (round(time.perf_counter() - start, 1), round(cpu, 1))
    told = (result.stdout + result.stderr)[-2000:]
    assert result.returncode == 0, told
    assert "pear-shaped" not in result.stderr and "Usage:" not in result.stderr, told
    assert result.stdout.strip(), f"HermiT printed nothing for {actions} on {ontology}: {told}"
    return result.stdout


NOTHING = str(OWL.Nothing)
# What -U prints under -N: the header, then one full IRI a line, each after a tab (without
# -N, "<IRI>" or, where a prefix matches, "prefix:name"). "://" tells an IRI of SOMA's,
# DUL's or the export's from a prefixed name.
UNSATISFIABLE_HEADER = f"Classes equivalent to '{NOTHING}':"
ABSOLUTE_IRI = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*://[^\s<>\"]+$")


def unsatisfiable(output: str) -> set[str]:
    """The classes of ``-U``'s answer (those equivalent to owl:Nothing), as IRIs.

    Raises AssertionError if the answer is missing or names a class other than by its full
    IRI: a class HermiT named otherwise would silently drop out of the set."""
    assert UNSATISFIABLE_HEADER in output, output[-2000:]
    found = set()
    for line in output.split(UNSATISFIABLE_HEADER, 1)[1].splitlines()[1:]:
        if not line.startswith("\t"):
            break
        name = line.strip()
        assert ABSOLUTE_IRI.match(name), f"unreadable class in HermiT's answer: {line!r}"
        found.add(name)
    found.discard(NOTHING)
    return found


def subclass_axioms(output: str) -> list[tuple[URIRef, URIRef]]:
    """The inferred taxonomy ``-c`` prints, as ``(sub, super)`` pairs."""
    pattern = re.compile(r"^SubClassOf\( <([^>]+)> <([^>]+)> \)$", re.M)
    return [(URIRef(a), URIRef(b)) for a, b in pattern.findall(output)]


def merged_ntriples(export_path: Path, out: Path, export: Graph | None = None) -> Graph:
    """The export (RDF/XML) and the ontologies it imports, transitively, as one N-Triples
    file without the owl:imports HermiT would try to fetch; the merged graph.

    Each import is resolved through ``catalog-v001.xml`` beside the export (what
    ``rocs export --offline-imports`` writes); an import the catalog does not map fails.
    ``export``: the export already parsed, if it is (it is not changed).
    """
    catalog_file = export_path.parent / "catalog-v001.xml"
    catalog = {e.get("name"): (catalog_file.parent / e.get("uri")) for e in ET.parse(catalog_file).getroot()}
    merged = Graph()
    merged += export if export is not None else Graph().parse(export_path, format="xml")
    pending, loaded = deque(merged.objects(None, OWL.imports)), set()
    while pending:
        iri = str(pending.popleft())
        if iri in loaded:
            continue
        assert iri in catalog, f"{export_path}: import {iri} is not in {catalog_file}"
        loaded.add(iri)
        imported = Graph().parse(catalog[iri], format="xml")
        pending.extend(imported.objects(None, OWL.imports))
        merged += imported
    merged.remove((None, OWL.imports, None))
    merged.serialize(out, format="nt", encoding="utf-8")
    return merged


TBOX_PREDICATES = {RDFS.subClassOf, RDFS.subPropertyOf, RDFS.range, RDFS.domain, OWL.disjointWith, OWL.imports}
DECLARED = {OWL.Class, OWL.ObjectProperty, OWL.DatatypeProperty, OWL.AnnotationProperty, OWL.FunctionalProperty, OWL.Ontology}


def tbox_of(g: Graph) -> Graph:
    """The terminological part of an export: declarations and axioms, no individual."""
    out = Graph()
    for s, p, o in g:
        if p in TBOX_PREDICATES or (p == RDF.type and o in DECLARED):
            out.add((s, p, o))
    return out
