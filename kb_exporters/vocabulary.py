"""The RoCS vocabulary: the terms every RDF/OWL export is written in.

Two namespaces, on purpose:

- the **vocabulary** (:class:`ROCS`, ``https://rocs.example.org/vocab#``) is fixed. A term
  means the same thing in every export, whatever robot or run made it, so a SPARQL query
  or a KnowRob rule written once works on all of them;
- the **data** (object classes, instances, properties, qualities, memberships,
  measurements) lives under the configurable base IRI (``export.base_iri`` in
  ``config/rocs.yaml``, ``--base-iri``), see :mod:`kb_exporters.iri`. Two robots exporting
  with two base IRIs never mint the same IRI for different things.

``DECLARATIONS`` gives every term its OWL 2 kind and the few axioms that let a DL reasoner
check an export (functional properties, datatype ranges, disjoint classes). Every
export carries them, so an export is a self-contained OWL 2 DL ontology.
"""

from __future__ import annotations

from rdflib import OWL, RDF, RDFS, XSD, Namespace, URIRef
from rdflib.namespace import DefinedNamespace

VOCABULARY_IRI = "https://rocs.example.org/vocab#"

# KnowRob's SOMA places household objects under DUL's PhysicalObject; RoCS does the same
# so that its classes slot into a KnowRob ontology unchanged.
DUL = Namespace("http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#")


class ROCS(DefinedNamespace):
    """Robot-centric conceptual knowledge about household objects (Thosar et al. 2021)."""

    _NS = Namespace(VOCABULARY_IRI)
    _fail = True

    # owl:Class
    HouseholdObject: URIRef  # Superclass of every object class (cup, tray, ...); a subclass of dul:PhysicalObject.
    PhysicalProperty: URIRef  # A property measured by an experiment (size, flatness, hollowness, heaviness, rigidity, roughness).
    FunctionalProperty: URIRef  # A property composed from physical ones (containment, support, movability, blockage); not owl:FunctionalProperty.
    Quality: URIRef  # A robot-centric symbol for a range of one property's values, found by k-means (e.g. size_2).
    CentroidComponent: URIRef  # One dimension of a quality's cluster centre.
    Membership: URIRef  # Reified class-level membership: the share of a class's instances that hold a quality (W3C n-ary relation pattern).
    Measurement: URIRef  # One measured value: one dimension of one property of one instance in one repetition.

    # owl:ObjectProperty
    hasQuality: URIRef  # An instance holds a quality (the paper's holds(instance, quality)).
    ofProperty: URIRef  # The property a quality or a measurement is about.
    composedOf: URIRef  # A functional property is composed from this physical property.
    centroid: URIRef  # A quality's cluster centre, one CentroidComponent per dimension.
    concept: URIRef  # The object class a membership is about (the class IRI used as an individual, OWL 2 punning).
    quality: URIRef  # The quality a membership is about.
    measurementOf: URIRef  # The instance a measurement was taken of.

    # owl:DatatypeProperty
    qualityIndex: URIRef  # Rank of a quality among its property's qualities, 0 = lowest centroid (xsd:integer).
    proportion: URIRef  # count / classSize of a membership (xsd:decimal, 0..1).
    count: URIRef  # Number of the class's instances that hold the quality (xsd:integer).
    classSize: URIRef  # Number of instances of the class (xsd:integer).
    value: URIRef  # A measured value or a centroid coordinate, in the property's units (xsd:double).
    dimension: URIRef  # Name of the value's dimension, as in the RoCS CSV header (xsd:string, e.g. "height").
    dimensionIndex: URIRef  # Position of the dimension in the property's value vector, from 0 (xsd:integer).
    repetition: URIRef  # Repetition number of a measurement, from 1 (xsd:integer).
    experiment: URIRef  # The experiment that produced a measurement (xsd:string: visual, rigidity, roughness, weight, functional).
    status: URIRef  # Status of a measurement: ok, sanitized (set by one of the paper's rules) or failed (xsd:string).
    reason: URIRef  # Why a measurement was sanitized or failed (xsd:string).

    # owl:AnnotationProperty, on the owl:Ontology header: where the knowledge came from
    runId: URIRef  # Id of the build-kb run that generated the knowledge.
    configHash: URIRef  # Hash of the configuration of that run.
    toolVersion: URIRef  # RoCS version that built the knowledge.
    libraryVersion: URIRef  # "<distribution>=<version>" of a library that shapes the numbers (numpy, scikit-learn, ...).
    seed: URIRef  # "<name>=<seed>" of a random choice of the run (e.g. "kmeans=0").
    parameters: URIRef  # Knowledge-generation parameters of the run, as canonical JSON.
    sourceRun: URIRef  # Id of a run that acquired or imported the measurements.


# term -> (OWL kind, range or None, functional?)
DECLARATIONS: dict[URIRef, tuple[URIRef, URIRef | None, bool]] = {
    ROCS.HouseholdObject: (OWL.Class, None, False),
    ROCS.PhysicalProperty: (OWL.Class, None, False),
    ROCS.FunctionalProperty: (OWL.Class, None, False),
    ROCS.Quality: (OWL.Class, None, False),
    ROCS.CentroidComponent: (OWL.Class, None, False),
    ROCS.Membership: (OWL.Class, None, False),
    ROCS.Measurement: (OWL.Class, None, False),
    # No domain axioms: a reasoner would use them to type things, not to check them.
    ROCS.hasQuality: (OWL.ObjectProperty, ROCS.Quality, False),
    ROCS.ofProperty: (OWL.ObjectProperty, None, True),
    ROCS.composedOf: (OWL.ObjectProperty, ROCS.PhysicalProperty, False),
    ROCS.centroid: (OWL.ObjectProperty, ROCS.CentroidComponent, False),
    ROCS.concept: (OWL.ObjectProperty, None, True),
    ROCS.quality: (OWL.ObjectProperty, ROCS.Quality, True),
    ROCS.measurementOf: (OWL.ObjectProperty, ROCS.HouseholdObject, True),
    ROCS.qualityIndex: (OWL.DatatypeProperty, XSD.integer, True),
    ROCS.proportion: (OWL.DatatypeProperty, XSD.decimal, True),
    ROCS.count: (OWL.DatatypeProperty, XSD.integer, True),
    ROCS.classSize: (OWL.DatatypeProperty, XSD.integer, True),
    ROCS.value: (OWL.DatatypeProperty, XSD.double, True),
    ROCS.dimension: (OWL.DatatypeProperty, XSD.string, True),
    ROCS.dimensionIndex: (OWL.DatatypeProperty, XSD.integer, True),
    ROCS.repetition: (OWL.DatatypeProperty, XSD.integer, True),
    ROCS.experiment: (OWL.DatatypeProperty, XSD.string, True),
    ROCS.status: (OWL.DatatypeProperty, XSD.string, True),
    ROCS.reason: (OWL.DatatypeProperty, XSD.string, True),
    ROCS.runId: (OWL.AnnotationProperty, None, False),
    ROCS.configHash: (OWL.AnnotationProperty, None, False),
    ROCS.toolVersion: (OWL.AnnotationProperty, None, False),
    ROCS.libraryVersion: (OWL.AnnotationProperty, None, False),
    ROCS.seed: (OWL.AnnotationProperty, None, False),
    ROCS.parameters: (OWL.AnnotationProperty, None, False),
    ROCS.sourceRun: (OWL.AnnotationProperty, None, False),
}

# Nothing is both an object and a quality (or a property, a membership, ...): a reasoner
# that finds such an individual has found an exporter bug, and says "inconsistent".
DISJOINT: tuple[URIRef, ...] = tuple(term for term, (kind, _, _) in DECLARATIONS.items() if kind == OWL.Class)

SUBCLASS_OF: dict[URIRef, URIRef] = {ROCS.HouseholdObject: DUL.PhysicalObject}


def terms() -> list[URIRef]:
    """Every term of the vocabulary, in declaration order."""
    return [ROCS[name] for name in ROCS.__annotations__]


def tbox() -> list[tuple[URIRef, URIRef, URIRef]]:
    """The vocabulary's own triples: declarations and axioms, in a stable order."""
    out: list[tuple[URIRef, URIRef, URIRef]] = [(DUL.PhysicalObject, RDF.type, OWL.Class)]
    for term, (kind, range_, functional) in DECLARATIONS.items():
        out.append((term, RDF.type, kind))
        out.append((term, RDFS.isDefinedBy, URIRef(VOCABULARY_IRI)))
        if range_ is not None:
            out.append((term, RDFS.range, range_))
        if functional:
            out.append((term, RDF.type, OWL.FunctionalProperty))
    for sub, sup in SUBCLASS_OF.items():
        out.append((sub, RDFS.subClassOf, sup))
    # Pairwise owl:disjointWith rather than owl:AllDisjointClasses: the latter needs an
    # rdf:List of blank nodes, whose labels would make exports differ byte by byte.
    for i, a in enumerate(DISJOINT):
        for b in DISJOINT[i + 1 :]:
            out.append((a, OWL.disjointWith, b))
    return out
