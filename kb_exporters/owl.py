"""The knowledge base as an OWL 2 DL ontology (rdflib), in Turtle, N-Triples, JSON-LD or RDF/XML.

What the ontology holds (terms from :mod:`kb_exporters.vocabulary`, IRIs from
:mod:`kb_exporters.iri`):

- an ``owl:Ontology`` header (the base IRI without its final ``#`` or ``/``) carrying the
  provenance of the build: run id, config hash, tool and library versions, seeds,
  parameters, source runs;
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
  ``rocs:Measurement`` node;
- with ``align="soma"``: the SOMA import, alignment axioms, each instance's qualities in
  DUL's pattern and measured weights and roughnesses as SOMA attributes
  (:mod:`kb_exporters.soma`). ``align="none"`` writes the plain export, unchanged.

No blank node is created except the fuzzy ``owl:Axiom`` nodes (OWL 2 requires them blank),
labelled by their rank among the sorted memberships; with every writer sorting its
output, the same store always gives the same bytes. Turtle and N-Triples are written
straight from :func:`triples` (:mod:`kb_exporters.turtle`); JSON-LD and RDF/XML go
through an rdflib graph.
"""

from __future__ import annotations

import json
import re
from collections.abc import Iterator
from decimal import Decimal
from pathlib import Path

from rdflib import OWL, RDF, RDFS, XSD, BNode, Graph, Literal, URIRef

from kb_exporters import soma
from kb_exporters.base import ExportOptions, ExportSource
from kb_exporters.iri import DataNamespace
from kb_exporters.turtle import ntriples, turtle
from kb_exporters.vocabulary import DUL, ROCS, VOCABULARY_IRI, tbox
from rocs.core.errors import RocsError
from rocs.knowledge import KnowledgeBase
from rocs.properties import KNOWLEDGE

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


def fuzzy_label(ns: DataNamespace) -> URIRef:
    """The Fuzzy OWL 2 annotation property: ``fuzzyLabel`` in the ontology's namespace, as
    the Fuzzy OWL 2 tools (Bobillo and Straccia) expect it."""
    return URIRef(f"{ns.ontology}#fuzzyLabel")


def prefixes(base_iri: str, align: str = "none") -> dict[str, str]:
    """The prefixes every export binds, vocabulary and data (and SOMA's when aligned)."""
    ns = DataNamespace(base_iri)
    out = {"rdf": str(RDF), "rdfs": str(RDFS), "owl": str(OWL), "xsd": str(XSD), "dul": str(DUL), "rocs": VOCABULARY_IRI}
    out.update({prefix: str(namespace) for prefix, namespace in ns.prefixes().items()})
    # Bound here, not left to rdflib, whose generated "ns1" prefixes depend on visit order.
    out["fuzzy"] = f"{ns.ontology}#"
    if soma.check_alignment(align) == "soma":
        out.update(soma.prefixes(ns))
    return out


def build_graph(
    kb: KnowledgeBase,
    base_iri: str,
    *,
    instances: bool = True,
    measurements: list[dict] | None = None,
    fuzzy: bool = False,
    align: str = "none",
) -> Graph:
    """The knowledge base as an rdflib graph (see the module docstring for its content).

    Args:
        kb: the knowledge base.
        base_iri: IRI the data is minted under, ending in ``#`` or ``/``.
        instances: include instances and their qualities.
        measurements: rows of :meth:`rocs.store.Store.measurements` to include as
            ``rocs:Measurement`` nodes, or ``None``.
        fuzzy: add the Fuzzy OWL 2 degree of every membership.
        align: ``"soma"`` to align the export with SOMA (:mod:`kb_exporters.soma`), or
            ``"none"``.
    """
    g = Graph(bind_namespaces="none")
    for prefix, namespace in prefixes(base_iri, align).items():
        g.bind(prefix, namespace)
    for triple in triples(kb, base_iri, instances=instances, measurements=measurements, fuzzy=fuzzy, align=align):
        g.add(triple)
    return g


def _individual(iri: URIRef, *types: URIRef) -> Iterator[tuple]:
    yield (iri, RDF.type, OWL.NamedIndividual)
    for t in types:
        yield (iri, RDF.type, t)


def triples(
    kb: KnowledgeBase,
    base_iri: str,
    *,
    instances: bool = True,
    measurements: list[dict] | None = None,
    fuzzy: bool = False,
    align: str = "none",
) -> Iterator[tuple]:
    """The triples of :func:`build_graph`, in a stable order, possibly repeated."""
    ns = DataNamespace(base_iri)
    aligned = soma.check_alignment(align) == "soma"
    yield from _header(ns, kb.provenance)
    yield from tbox()
    if aligned:
        yield from soma.header(ns)
        yield from soma.tbox()

    kb_props = kb.properties  # recomputed from every quality on each access
    present = set(kb_props) | {row.property for row in measurements or ()}
    props = [p for p in KNOWLEDGE if p in present]
    for prop in props:
        iri = ns.property(prop)
        definition = KNOWLEDGE[prop]
        # An absolute extension is measured by an experiment like a physical property; the
        # comment (standard RDFS, so the vocabulary stays the paper's) says what sets it apart.
        yield from _individual(iri, ROCS.FunctionalProperty if definition.composition else ROCS.PhysicalProperty)
        yield (iri, RDFS.label, Literal(prop))
        if definition.is_absolute:
            yield (iri, RDFS.comment, Literal(f"RoCS extension, not one of the paper's ten properties: absolute scale, unit {definition.unit}"))
        for part in sorted({p for p, _, _ in definition.composition}):
            if part in props:
                yield (iri, ROCS.composedOf, ns.property(part))

    for prop in kb_props:
        dims = KNOWLEDGE[prop].dimensions
        for q in kb.qualities_of(prop):
            iri = ns.quality(q.label)
            yield from _individual(iri, ROCS.Quality)
            yield (iri, RDFS.label, Literal(q.label))
            yield (iri, ROCS.ofProperty, ns.property(prop))
            yield (iri, ROCS.qualityIndex, Literal(q.index))
            if len(q.centroid) != len(dims):
                raise RocsError(f"quality {q.label}: centroid has {len(q.centroid)} values, {prop} has {len(dims)} dimensions ({', '.join(dims)})")
            for j, (dim, value) in enumerate(zip(dims, q.centroid)):
                c = ns.centroid(q.label, dim)
                yield (iri, ROCS.centroid, c)
                yield from _individual(c, ROCS.CentroidComponent)
                yield (c, ROCS.dimension, Literal(dim))
                yield (c, ROCS.dimensionIndex, Literal(j))
                yield (c, ROCS.value, Literal(float(value)))

    exported: dict[str, str] = dict(kb.instances) if instances else {}
    for row in measurements or ():
        exported.setdefault(row.instance, row.class_name)
    for cls in sorted(set(kb.memberships) | set(exported.values())):
        iri = ns.object_class(cls)
        yield (iri, RDF.type, OWL.Class)
        yield (iri, RDFS.subClassOf, ROCS.HouseholdObject)
        yield (iri, RDFS.label, Literal(cls))

    if fuzzy:
        yield (fuzzy_label(ns), RDF.type, OWL.AnnotationProperty)
    n = 0
    for cls, qs in sorted(kb.memberships.items()):
        c_iri = ns.object_class(cls)
        # The class is also an individual (punning): the membership is about the concept.
        yield (c_iri, RDF.type, OWL.NamedIndividual)
        for label, m in sorted(qs.items()):
            q_iri, m_iri = ns.quality(label), ns.membership(cls, label)
            yield from _individual(m_iri, ROCS.Membership)
            yield (m_iri, ROCS.concept, c_iri)
            yield (m_iri, ROCS.quality, q_iri)
            yield (m_iri, ROCS.proportion, _decimal(m.proportion))
            yield (m_iri, ROCS.count, Literal(m.count))
            yield (m_iri, ROCS.classSize, Literal(m.class_size))
            if fuzzy:
                yield (c_iri, ROCS.hasQuality, q_iri)
                axiom = BNode(f"fuzzy{n}")
                n += 1
                yield (axiom, RDF.type, OWL.Axiom)
                yield (axiom, OWL.annotatedSource, c_iri)
                yield (axiom, OWL.annotatedProperty, ROCS.hasQuality)
                yield (axiom, OWL.annotatedTarget, q_iri)
                yield (axiom, fuzzy_label(ns), Literal(f'<fuzzyOwl2 fuzzyType="axiom"><Degree value="{m.proportion!r}" /></fuzzyOwl2>'))

    for instance in sorted(exported):
        iri = ns.instance(instance)
        yield from _individual(iri, ns.object_class(exported[instance]))
        yield (iri, RDFS.label, Literal(instance))
        held = kb.holds.get(instance, {})
        for prop in kb_props:
            if prop in held:
                yield (iri, ROCS.hasQuality, ns.quality(held[prop]))
        if aligned:
            yield from soma.instance_qualities(ns, instance, {prop: held[prop] for prop in kb_props if prop in held})

    for row in measurements or ():
        iri = ns.measurement(row.instance, row.repetition, row.experiment, row.property, row.dimension)
        yield from _individual(iri, ROCS.Measurement)
        yield (iri, ROCS.measurementOf, ns.instance(row.instance))
        yield (iri, ROCS.ofProperty, ns.property(row.property))
        yield (iri, ROCS.dimension, Literal(row.dimension))
        yield (iri, ROCS.repetition, Literal(int(row.repetition)))
        yield (iri, ROCS.experiment, Literal(row.experiment))
        yield (iri, ROCS.status, Literal(row.status))
        if row.value is not None:
            yield (iri, ROCS.value, Literal(float(row.value)))
        if row.reason:
            yield (iri, ROCS.reason, Literal(row.reason))
        if aligned:
            yield from soma.measured_attribute(ns, row, iri)


def _header(ns: DataNamespace, provenance: dict) -> Iterator[tuple]:
    ont = ns.ontology
    yield (ont, RDF.type, OWL.Ontology)
    yield (ont, RDFS.label, Literal("RoCS robot-centric knowledge base"))
    if "run_id" in provenance:
        yield (ont, ROCS.runId, Literal(str(provenance["run_id"])))
    if "config_hash" in provenance:
        yield (ont, ROCS.configHash, Literal(str(provenance["config_hash"])))
    if "rocs_version" in provenance:
        yield (ont, ROCS.toolVersion, Literal(str(provenance["rocs_version"])))
    for dist, version in sorted(provenance.get("versions", {}).items()):
        yield (ont, ROCS.libraryVersion, Literal(f"{dist}={version}"))
    for name, value in sorted(provenance.get("seeds", {}).items()):
        yield (ont, ROCS.seed, Literal(f"{name}={value}"))
    if provenance.get("parameters"):
        yield (ont, ROCS.parameters, Literal(json.dumps(provenance["parameters"], sort_keys=True)))
    for run in provenance.get("source_runs", []):
        yield (ont, ROCS.sourceRun, Literal(str(run)))
    if "terms" in provenance:
        # Only a transferred KB has these: a robot's own KB exports as before.
        terms, measured = provenance["terms"], provenance.get("measured_by", {})
        yield (ont, RDFS.comment, Literal(
            f"Qualities and class knowledge in the terms of robot {terms.get('robot')!r} (store {terms.get('store')}, knowledge run "
            f"{terms.get('knowledge_run')}); the objects were measured by robot {measured.get('robot')!r} (store {measured.get('store')})"))


def serialize(g: Graph, fmt: str) -> bytes:
    """``g`` as bytes in one of :data:`FORMATS`, the same bytes for the same graph."""
    if fmt == "ttl":
        return turtle(g, {p: str(ns) for p, ns in g.namespaces()})[0]
    if fmt == "nt":
        return ntriples(g)[0]
    if fmt == "jsonld":
        context = {prefix: str(namespace) for prefix, namespace in g.namespaces()}
        doc = json.loads(g.serialize(format="json-ld", context=context, auto_compact=True))
        return (json.dumps(_canonical_json(doc), indent=1, sort_keys=True, ensure_ascii=False) + "\n").encode("utf-8")
    if fmt == "owl":
        _check_xml_text(g)
        ordered = _SubjectsSorted(bind_namespaces="none")
        for prefix, namespace in g.namespaces():
            ordered.bind(prefix, namespace)
        for triple in sorted(g):
            ordered.add(triple)
        return ordered.serialize(format="xml", encoding="utf-8")
    raise RocsError(f"unknown RDF format {fmt!r}; expected one of {', '.join(FORMATS)}")


def _check_xml_text(g: Graph) -> None:
    bad = sorted({str(o) for o in g.objects() if isinstance(o, Literal) and _NOT_IN_XML.search(str(o))})
    if bad:
        raise RocsError(
            "RDF/XML (XML 1.0) cannot carry control characters or a carriage return; these names hold one: "
            + ", ".join(repr(b) for b in bad[:5])
            + ("" if len(bad) <= 5 else f" and {len(bad) - 5} more")
            + ". Export as ttl, nt or jsonld instead."
        )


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
# Tools pick the parser by the suffix (SWI-Prolog's rdf_load, Protege, rdflib's guess), so
# a Turtle file named .owl would be read as RDF/XML and fail far from here.
SUFFIXES: dict[str, tuple[str, ...]] = {"ttl": (".ttl",), "nt": (".nt",), "jsonld": (".jsonld", ".json"), "owl": (".owl", ".rdf", ".xml")}


class RdfExporter:
    """One RDF serialization of :func:`build_graph`."""

    def __init__(self, fmt: str, description: str):
        self.name = fmt
        self.format = fmt
        self.description = description

    def export(self, source: ExportSource, out: Path, options: ExportOptions) -> dict:
        out = Path(out)
        if out.suffix.lower() not in SUFFIXES[self.format]:
            raise RocsError(
                f"{out}: the {self.format} format is written to a file named {' or '.join(SUFFIXES[self.format])}, "
                f"not {out.suffix or 'one without a suffix'} (tools choose their parser by the suffix)"
            )
        if options.offline_imports and soma.check_alignment(options.align) == "none":
            raise RocsError("offline imports resolve the SOMA import of an aligned export; add --align soma")
        kb = source.kb
        rows = source.store.measurements(include_failed=True) if options.measurements and options.with_instances else None
        content = dict(instances=options.with_instances, measurements=rows, fuzzy=options.fuzzy, align=options.align)
        # Turtle and N-Triples are written straight from the triples: an rdflib graph of
        # 10^6 triples costs more time and memory than the writing.
        if self.format == "ttl":
            data, count = turtle(triples(kb, options.base_iri, **content), prefixes(options.base_iri, options.align))
        elif self.format == "nt":
            data, count = ntriples(triples(kb, options.base_iri, **content))
        else:
            g = build_graph(kb, options.base_iri, **content)
            data, count = serialize(g, self.format), len(g)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_bytes(data)
        report = {"file": str(out), "triples": count}
        if options.offline_imports:
            report["offline_imports"] = [str(p) for p in soma.write_offline_imports(out.parent)]
        return report


_RDF_FORMATS = {
    "ttl": "OWL 2 ontology as Turtle (.ttl)",
    "nt": "OWL 2 ontology as N-Triples (.nt), lines sorted",
    "jsonld": "OWL 2 ontology as JSON-LD (.jsonld)",
    "owl": "OWL 2 ontology as RDF/XML (.owl), for Protege, owlready2, OWL API",
}


def rdf_exporter(name: str) -> RdfExporter:
    """The RDF exporter of format ``name`` (one of ttl, nt, jsonld, owl)."""
    return RdfExporter(name, _RDF_FORMATS[name])
