"""The knowledge base as an OWL 2 DL ontology (rdflib), in Turtle, N-Triples, JSON-LD or RDF/XML.

What the ontology holds (terms from :mod:`kb_exporters.vocabulary`, IRIs from
:mod:`kb_exporters.iri`):

- an ``owl:Ontology`` header at the base IRI carrying the provenance of the build: run id,
  config hash, tool and library versions, seeds, parameters, source runs;
- the vocabulary's declarations and axioms, so the file is self-contained;
- every object class as an ``owl:Class`` under ``rocs:HouseholdObject`` (itself under
  DUL's ``PhysicalObject``, as in KnowRob's SOMA), its name in ``rdfs:label``;
- every property as a ``rocs:PhysicalProperty`` or ``rocs:FunctionalProperty`` individual
  (``rocs:composedOf`` its physical parts), every quality as a ``rocs:Quality`` individual
  with ``rocs:ofProperty``, ``rocs:qualityIndex`` and one ``rocs:centroid`` component per
  dimension;
- unless ``classes_only``: every instance as an ``owl:NamedIndividual`` of its class, with
  ``rocs:hasQuality`` for each quality it holds;
- every class-level membership as a ``rocs:Membership`` node (W3C note "Defining N-ary
  Relations on the Semantic Web", pattern 1) with ``rocs:concept`` (the class IRI used as an
  individual: OWL 2 punning), ``rocs:quality``, ``rocs:proportion`` (``xsd:decimal``),
  ``rocs:count`` and ``rocs:classSize``;
- with ``fuzzy``: each membership also as a Fuzzy OWL 2 fuzzy assertion
  ``(class, quality) : rocs:hasQuality >= proportion`` on the class-as-individual, i.e. the
  assertion plus an ``owl:Axiom`` annotated with ``fuzzyLabel``. A crisp reasoner reads the
  assertion at degree 1: the class (not its instances) then "has" every quality with a
  non-zero membership;
- with ``measurements``: every stored measurement (failed ones too, without a value) as a
  ``rocs:Measurement`` node.

No blank node is created except the fuzzy ``owl:Axiom`` nodes, which get labels fixed by
their content, so the same store always gives the same bytes.
"""

from __future__ import annotations

import io
import json
import re
from decimal import Decimal
from pathlib import Path

from rdflib import OWL, RDF, RDFS, XSD, BNode, Graph, Literal, URIRef
from rdflib.plugins.serializers.turtle import TurtleSerializer

from kb_exporters.base import ExportOptions, ExportSource
from kb_exporters.iri import DataNamespace
from kb_exporters.vocabulary import DUL, ROCS, VOCABULARY_IRI, tbox
from rocs.errors import RocsError
from rocs.knowledge import KnowledgeBase
from rocs.properties import ALL

# RDF/XML is XML 1.0: these characters cannot appear in it at all, and a raw CR comes back
# from any XML parser as LF. Names holding them can go to every other format.
_NOT_IN_XML = re.compile("[\x00-\x08\x0b\x0c\x0d\x0e-\x1f\ufffe\uffff\ud800-\udfff]")


def _decimal(x: float) -> Literal:
    """An ``xsd:decimal`` exactly equal to the float the store holds.

    repr is the shortest text that reads back as the same float; it is written positionally
    with a fraction part ("1E-7" and "1" would be a double and an integer to Turtle).
    """
    text = format(Decimal(repr(float(x))), "f")
    return Literal(text if "." in text else text + ".0", datatype=XSD.decimal)


class _ExactTurtle(TurtleSerializer):
    # rdflib writes an xsd:double in Turtle's short form with 7 significant digits, which
    # loses the value; written typed, its lexical form is the exact repr.
    def label(self, node, position):
        if isinstance(node, Literal) and node.datatype == XSD.double:
            return node._literal_n3(use_plain=False, qname_callback=lambda dt: self.get_pname(dt, False))
        return super().label(node, position)


def _individual(g: Graph, iri: URIRef, *types: URIRef) -> None:
    g.add((iri, RDF.type, OWL.NamedIndividual))
    for t in types:
        g.add((iri, RDF.type, t))


def fuzzy_label(ns: DataNamespace) -> URIRef:
    """The Fuzzy OWL 2 annotation property: ``fuzzyLabel`` in the ontology's namespace, as
    the Fuzzy OWL 2 tools (Bobillo and Straccia) expect it."""
    return URIRef(f"{ns.ontology}#fuzzyLabel")


def build_graph(
    kb: KnowledgeBase,
    base_iri: str,
    *,
    instances: bool = True,
    measurements: list[dict] | None = None,
    fuzzy: bool = False,
) -> Graph:
    """The knowledge base as an rdflib graph (see the module docstring for its content).

    Args:
        kb: the knowledge base.
        base_iri: IRI the data is minted under, ending in ``#`` or ``/``.
        instances: include instances and their qualities.
        measurements: rows of :meth:`rocs.store.Store.measurements` to include as
            ``rocs:Measurement`` nodes, or ``None``.
        fuzzy: add the Fuzzy OWL 2 degree of every membership.
    """
    ns = DataNamespace(base_iri)
    g = Graph(bind_namespaces="none")
    for prefix, namespace in (("rdf", RDF), ("rdfs", RDFS), ("owl", OWL), ("xsd", XSD), ("dul", DUL), ("rocs", VOCABULARY_IRI)):
        g.bind(prefix, namespace)
    for prefix, namespace in ns.prefixes().items():
        g.bind(prefix, namespace)
    # Bound here, not left to rdflib, whose generated "ns1" prefixes depend on visit order.
    g.bind("fuzzy", f"{ns.ontology}#")

    _header(g, ns, kb.provenance)
    for triple in tbox():
        g.add(triple)

    props = [p for p in ALL if p in set(kb.properties) | {row["property"] for row in measurements or ()}]
    for prop in props:
        iri = ns.property(prop)
        _individual(g, iri, ROCS.PhysicalProperty if ALL[prop].is_physical else ROCS.FunctionalProperty)
        g.add((iri, RDFS.label, Literal(prop)))
        for part in sorted({p for p, _, _ in ALL[prop].composition}):
            if part in props:
                g.add((iri, ROCS.composedOf, ns.property(part)))

    for prop in kb.properties:
        dims = ALL[prop].dimensions
        for q in kb.qualities_of(prop):
            iri = ns.quality(q.label)
            _individual(g, iri, ROCS.Quality)
            g.add((iri, RDFS.label, Literal(q.label)))
            g.add((iri, ROCS.ofProperty, ns.property(prop)))
            g.add((iri, ROCS.qualityIndex, Literal(q.index)))
            if len(q.centroid) != len(dims):
                raise RocsError(f"quality {q.label}: centroid has {len(q.centroid)} values, {prop} has {len(dims)} dimensions ({', '.join(dims)})")
            for j, (dim, value) in enumerate(zip(dims, q.centroid)):
                c = ns.centroid(q.label, dim)
                g.add((iri, ROCS.centroid, c))
                _individual(g, c, ROCS.CentroidComponent)
                g.add((c, ROCS.dimension, Literal(dim)))
                g.add((c, ROCS.dimensionIndex, Literal(j)))
                g.add((c, ROCS.value, Literal(float(value))))

    exported: dict[str, str] = {i: c for i, c in kb.instances.items()} if instances else {}
    for row in measurements or ():
        exported.setdefault(row["instance"], row["class_name"])
    classes = sorted(set(kb.memberships) | set(exported.values()))
    for cls in classes:
        iri = ns.object_class(cls)
        g.add((iri, RDF.type, OWL.Class))
        g.add((iri, RDFS.subClassOf, ROCS.HouseholdObject))
        g.add((iri, RDFS.label, Literal(cls)))

    if fuzzy:
        g.add((fuzzy_label(ns), RDF.type, OWL.AnnotationProperty))
    for n, (cls, label, m) in enumerate((c, l, m) for c, qs in sorted(kb.memberships.items()) for l, m in sorted(qs.items())):
        c_iri, q_iri, m_iri = ns.object_class(cls), ns.quality(label), ns.membership(cls, label)
        # The class is also an individual (punning): the membership is about the concept.
        g.add((c_iri, RDF.type, OWL.NamedIndividual))
        _individual(g, m_iri, ROCS.Membership)
        g.add((m_iri, ROCS.concept, c_iri))
        g.add((m_iri, ROCS.quality, q_iri))
        g.add((m_iri, ROCS.proportion, _decimal(m.proportion)))
        g.add((m_iri, ROCS.count, Literal(m.count)))
        g.add((m_iri, ROCS.classSize, Literal(m.class_size)))
        if fuzzy:
            g.add((c_iri, ROCS.hasQuality, q_iri))
            axiom = BNode(f"fuzzy{n}")
            g.add((axiom, RDF.type, OWL.Axiom))
            g.add((axiom, OWL.annotatedSource, c_iri))
            g.add((axiom, OWL.annotatedProperty, ROCS.hasQuality))
            g.add((axiom, OWL.annotatedTarget, q_iri))
            g.add((axiom, fuzzy_label(ns), Literal(f'<fuzzyOwl2 fuzzyType="axiom"><Degree value="{m.proportion!r}" /></fuzzyOwl2>')))

    for instance in sorted(exported):
        iri = ns.instance(instance)
        _individual(g, iri, ns.object_class(exported[instance]))
        g.add((iri, RDFS.label, Literal(instance)))
        if instance in kb.holds:
            for prop in kb.properties:
                label = kb.holds[instance].get(prop)
                if label is not None:
                    g.add((iri, ROCS.hasQuality, ns.quality(label)))

    for row in measurements or ():
        iri = ns.measurement(row["instance"], row["repetition"], row["experiment"], row["property"], row["dimension"])
        _individual(g, iri, ROCS.Measurement)
        g.add((iri, ROCS.measurementOf, ns.instance(row["instance"])))
        g.add((iri, ROCS.ofProperty, ns.property(row["property"])))
        g.add((iri, ROCS.dimension, Literal(row["dimension"])))
        g.add((iri, ROCS.repetition, Literal(int(row["repetition"]))))
        g.add((iri, ROCS.experiment, Literal(row["experiment"])))
        g.add((iri, ROCS.status, Literal(row["status"])))
        if row["value"] is not None:
            g.add((iri, ROCS.value, Literal(float(row["value"]))))
        if row.get("reason"):
            g.add((iri, ROCS.reason, Literal(row["reason"])))
    return g


def _header(g: Graph, ns: DataNamespace, provenance: dict) -> None:
    ont = ns.ontology
    g.add((ont, RDF.type, OWL.Ontology))
    g.add((ont, RDFS.label, Literal("RoCS robot-centric knowledge base")))
    if "run_id" in provenance:
        g.add((ont, ROCS.runId, Literal(str(provenance["run_id"]))))
    if "config_hash" in provenance:
        g.add((ont, ROCS.configHash, Literal(str(provenance["config_hash"]))))
    if "rocs_version" in provenance:
        g.add((ont, ROCS.toolVersion, Literal(str(provenance["rocs_version"]))))
    for dist, version in sorted(provenance.get("versions", {}).items()):
        g.add((ont, ROCS.libraryVersion, Literal(f"{dist}={version}")))
    for name, value in sorted(provenance.get("seeds", {}).items()):
        g.add((ont, ROCS.seed, Literal(f"{name}={value}")))
    if provenance.get("parameters"):
        g.add((ont, ROCS.parameters, Literal(json.dumps(provenance["parameters"], sort_keys=True))))
    for run in provenance.get("source_runs", []):
        g.add((ont, ROCS.sourceRun, Literal(str(run))))


def serialize(g: Graph, fmt: str) -> bytes:
    """``g`` as bytes in one of :data:`FORMATS`, the same bytes for the same graph."""
    rdflib_format = FORMATS[fmt][0]
    if fmt == "owl":
        bad = sorted({str(o) for o in g.objects() if isinstance(o, Literal) and _NOT_IN_XML.search(str(o))})
        if bad:
            raise RocsError(
                "RDF/XML (XML 1.0) cannot carry control characters or a carriage return; these names hold one: "
                + ", ".join(repr(b) for b in bad[:5])
                + ("" if len(bad) <= 5 else f" and {len(bad) - 5} more")
                + ". Export as ttl, nt or jsonld instead."
            )
    if fmt == "nt":
        # N-Triples order is free; sorted lines are canonical whatever the graph's order.
        # split on LF only: str.splitlines would also cut at a form feed or U+2028 that
        # N-Triples leaves raw inside a literal.
        lines = g.serialize(format="nt", encoding="utf-8").decode("utf-8").split("\n")
        return ("\n".join(sorted(line for line in lines if line)) + "\n").encode("utf-8")
    if fmt == "jsonld":
        context = {prefix: str(namespace) for prefix, namespace in g.namespaces()}
        doc = json.loads(g.serialize(format=rdflib_format, context=context, auto_compact=True))
        return (json.dumps(_canonical_json(doc), indent=1, sort_keys=True, ensure_ascii=False) + "\n").encode("utf-8")
    if fmt == "owl":
        ordered = _SubjectsSorted(bind_namespaces="none")
        for prefix, namespace in g.namespaces():
            ordered.bind(prefix, namespace)
        for triple in sorted(g):
            ordered.add(triple)
        return ordered.serialize(format=rdflib_format, encoding="utf-8")
    if fmt == "ttl":
        buffer = io.BytesIO()
        _ExactTurtle(g).serialize(buffer, encoding="utf-8")
        return buffer.getvalue()
    return g.serialize(format=rdflib_format, encoding="utf-8")


class _SubjectsSorted(Graph):
    # rdflib's RDF/XML writer visits subjects in the order of a set, which changes with
    # Python's hash seed; sorted, and with triples added in sorted order (a subject's
    # predicates come out in insertion order), the bytes are the same in every process.
    def subjects(self, predicate=None, object=None, unique=False):
        return iter(sorted(set(Graph.subjects(self, predicate, object))))


def _canonical_json(node):
    # JSON-LD arrays of values are unordered sets (no @list is written), and rdflib emits
    # them and the @graph in hash order: sort them.
    if isinstance(node, dict):
        return {k: _canonical_json(v) for k, v in node.items()}
    if isinstance(node, list):
        items = [_canonical_json(v) for v in node]
        return sorted(items, key=lambda v: json.dumps(v, sort_keys=True, ensure_ascii=False))
    return node


# exporter name -> (rdflib format, usual suffix)
FORMATS: dict[str, tuple[str, str]] = {
    "ttl": ("turtle", ".ttl"),
    "nt": ("nt", ".nt"),
    "jsonld": ("json-ld", ".jsonld"),
    "owl": ("xml", ".owl"),
}


class RdfExporter:
    """One RDF serialization of :func:`build_graph`."""

    def __init__(self, fmt: str, description: str):
        self.name = fmt
        self.format = fmt
        self.description = description

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        kb = source.kb
        rows = source.store.measurements(include_failed=True) if options.measurements and options.with_instances else None
        g = build_graph(kb, options.base_iri, instances=options.with_instances, measurements=rows, fuzzy=options.fuzzy)
        data = serialize(g, self.format)
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(data)
        return {"file": str(out), "triples": len(g)}


def rdf_exporters() -> list[RdfExporter]:
    return [
        RdfExporter("ttl", "OWL 2 ontology as Turtle (.ttl)"),
        RdfExporter("nt", "OWL 2 ontology as N-Triples (.nt), lines sorted"),
        RdfExporter("jsonld", "OWL 2 ontology as JSON-LD (.jsonld)"),
        RdfExporter("owl", "OWL 2 ontology as RDF/XML (.owl), for Protege, owlready2, OWL API"),
    ]
