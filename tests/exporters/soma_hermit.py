"""HermiT on SOMA with an aligned export, through the jar owlready2 bundles: what the SOMA
tests (test_export_soma.py) and benchmarks/bench_soma.py run.

owlready2 loads the export and resolves its owl:imports from the offline copies; HermiT's
command line then runs only what is asked. owlready2's own sync_reasoner also realizes every
individual against SOMA's ~1000 classes, which on the real KB costs many times the
consistency check.
"""

from __future__ import annotations

import re
import resource
import subprocess
import time
from pathlib import Path

import owlready2
from rdflib import OWL, RDF, RDFS, Graph, URIRef

HERMIT_MEMORY_MB = 6000  # the real KB with measurements needs more than owlready2's 2000


def run_hermit(ontology: Path, *actions: str) -> subprocess.CompletedProcess:
    command = [
        owlready2.JAVA_EXE, f"-Xmx{HERMIT_MEMORY_MB}M", "-cp", owlready2.reasoning._HERMIT_CLASSPATH,
        "org.semanticweb.HermiT.cli.CommandLine", *actions, ontology.as_uri(),
    ]
    return subprocess.run(command, capture_output=True, text=True, timeout=1800)


def hermit(ontology: Path, *actions: str, seconds: dict | None = None, step: str = "") -> str:
    """HermiT's command line on one file; its output. Fails on an inconsistent ontology.

    With ``seconds``, records the run's wall and CPU seconds under ``step`` (the machine may
    be shared: CPU seconds are what an idle machine would need)."""
    before, start = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
    result = run_hermit(ontology, *actions)
    if seconds is not None:
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
        seconds[step] = (round(time.perf_counter() - start, 1), round(cpu, 1))
    assert result.returncode == 0, (result.stdout + result.stderr)[-2000:]
    return result.stdout


def unsatisfiable(output: str) -> set[str]:
    """The classes of ``-U``'s answer (those equivalent to owl:Nothing)."""
    lines = output.split("Classes equivalent to 'owl:Nothing':", 1)[1].splitlines()[1:]
    found = set()
    for line in lines:
        if not line.startswith("\t"):
            break
        if line.strip().startswith("<"):
            found.add(line.strip()[1:-1])
    return found


def subclass_axioms(output: str) -> list[tuple[URIRef, URIRef]]:
    """The inferred taxonomy ``-c`` prints, as ``(sub, super)`` pairs."""
    pattern = re.compile(r"^SubClassOf\( <([^>]+)> <([^>]+)> \)$", re.M)
    return [(URIRef(a), URIRef(b)) for a, b in pattern.findall(output)]


def merged_ntriples(export_path: Path, soma_dir: Path, out: Path) -> owlready2.World:
    """The export and the ontologies it imports, resolved from ``soma_dir``, as one N-Triples
    file (without the owl:imports HermiT would try to fetch)."""
    owlready2.onto_path.insert(0, str(soma_dir))
    try:
        world = owlready2.World()
        world.get_ontology(export_path.as_uri()).load()
    finally:
        owlready2.onto_path.remove(str(soma_dir))
    with open(out, "wb") as f:
        world.save(f, format="ntriples", filter=lambda graph, s, p, o, d: p != owlready2.owl_imports)
    return world


TBOX_PREDICATES = {RDFS.subClassOf, RDFS.subPropertyOf, RDFS.range, RDFS.domain, OWL.disjointWith, OWL.imports}
DECLARED = {OWL.Class, OWL.ObjectProperty, OWL.DatatypeProperty, OWL.AnnotationProperty, OWL.FunctionalProperty, OWL.Ontology}


def tbox_of(g: Graph) -> Graph:
    """The terminological part of an export: declarations and axioms, no individual."""
    out = Graph()
    for s, p, o in g:
        if p in TBOX_PREDICATES or (p == RDF.type and o in DECLARED):
            out.add((s, p, o))
    return out
