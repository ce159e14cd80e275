"""The RoCS export aligned with SOMA and DUL, the ontologies KnowRob models objects in.

One table, :data:`ALIGNMENT`, places each RoCS property under the SOMA quality or
disposition it is an instance of, and says why. An aligned export (``rocs export owl|ttl
--align soma``) adds to the plain one:

- ``owl:imports`` of SOMA-OBJ (which imports SOMA, which imports DUL), so that a KnowRob
  installation, Protege or the OWL API reasons over the export and SOMA together; the
  copies in :data:`ONTOLOGY_DIR` resolve the import offline (:func:`write_offline_imports`
  writes them beside an export with an XML catalog);
- the TBox links: ``rocs:Quality`` under ``dul:Region`` (a RoCS quality such as
  ``containment_3`` is a k-means cluster, i.e. a region of the property's value space;
  DUL's ``Quality`` is always the quality *of one entity*, which a cluster shared by many
  objects cannot be) and ``rocs:hasQuality`` under ``dul:hasRegion``; the RoCS classes
  for the properties SOMA has no class for (``rocs:Heaviness``, ...);
- for each instance and property it holds a quality of, DUL's quality pattern: a named
  individual ``trait:<instance>/<property>`` of the property's SOMA class, reached from
  the object by SOMA's link for that class (``SOMA:hasDisposition``, ``SOMA:hasShape`` or
  ``dul:hasQuality``) and placed in its region by ``dul:hasRegion``. A KnowRob query then
  reads "cup_1 has a containment disposition in region containment_3" in SOMA's terms;
- with measurements: a weight as a ``SOMA:MassAttribute`` with ``SOMA:hasMassValue`` (kg,
  as SOMA defines it), a roughness as a ``SOMA:StaticFrictionAttribute`` with
  ``SOMA:hasFrictionValue``, reached by ``SOMA:hasMassAttribute`` and
  ``SOMA:hasFrictionAttribute``.

Class-level memberships keep their ``rocs:Membership`` form: SOMA has no notion of a
proportion of a class's instances. The same proportion follows in SOMA's terms from the
instances' dispositions (:data:`kb_exporters.sparql.SOMA_CLASSES_WITH_DISPOSITION`).

Every SOMA and DUL term written here is declared in the export too, so the file stays a
well-typed OWL 2 DL ontology when its import is not loaded; each is checked against the
shipped SOMA files by the tests.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from rdflib import OWL, RDF, RDFS, Literal, Namespace, URIRef

from kb_exporters.iri import DataNamespace
from kb_exporters.vocabulary import DUL, ROCS, VOCABULARY_IRI
from rocs.core.errors import RocsError
from rocs.store import MeasurementRow

SOMA = Namespace("http://www.ease-crc.org/ont/SOMA.owl#")
# What the export imports: SOMA-OBJ holds the object qualities and dispositions, and
# imports SOMA.owl, which imports SOMA's DUL (DUL's terms keep DUL's own namespace).
SOMA_OBJ_ONTOLOGY = URIRef("http://www.ease-crc.org/ont/SOMA-OBJ.owl")
ONTOLOGY_DIR = Path(__file__).resolve().parent / "ontologies" / "soma"
# ontology IRI -> the RDF/XML copy in ONTOLOGY_DIR (scripts/convert_soma.py writes them
# from the functional-syntax originals in ONTOLOGY_DIR/ofn)
ONTOLOGY_FILES: dict[str, str] = {
    "http://www.ease-crc.org/ont/DUL.owl": "DUL.owl",
    "http://www.ease-crc.org/ont/SOMA.owl": "SOMA.owl",
    str(SOMA_OBJ_ONTOLOGY): "SOMA-OBJ.owl",
}
# The name Protege and the OWL API look for beside an ontology.
CATALOG_FILE = "catalog-v001.xml"

ALIGNMENTS = ("none", "soma")


def _rocs(name: str) -> URIRef:
    # Terms of the fixed RoCS vocabulary that only aligned exports declare.
    return URIRef(VOCABULARY_IRI + name)


@dataclass(frozen=True)
class PropertyAlignment:
    """Where one RoCS property sits in SOMA.

    Attributes:
        prop: the RoCS property.
        quality_class: the class of an instance's quality of this property (a SOMA class,
            or a RoCS class when SOMA has none).
        placed_under: the SOMA class a RoCS ``quality_class`` is declared under; ``None``
            when ``quality_class`` is SOMA's own.
        link: the object property from the object to its quality, SOMA's for that class.
        why: the reason for the placement.
    """

    prop: str
    quality_class: URIRef
    placed_under: URIRef | None
    link: URIRef
    why: str


ALIGNMENT: dict[str, PropertyAlignment] = {
    a.prop: a
    for a in (
        PropertyAlignment(
            "size", SOMA.Size, None, DUL.hasQuality,
            "SOMA:Size is 'the magnitude or dimension of a thing which can be measured as length, width, "
            "height, ...'; RoCS size is the object's length, width and height.",
        ),
        PropertyAlignment(
            "flatness", _rocs("Flatness"), SOMA.Shape, SOMA.hasShape,
            "How flat the top surface is: an aspect of 'the external form, contours, or outline of an object' "
            "(SOMA:Shape). A RoCS class because RoCS measures two aspects of shape apart; by SOMA's axioms its "
            "regions are SOMA:ShapeRegions.",
        ),
        PropertyAlignment(
            "hollowness", _rocs("Hollowness"), SOMA.Shape, SOMA.hasShape,
            "Whether the object has a cavity: an aspect of its form (SOMA:Shape), kept apart from flatness.",
        ),
        PropertyAlignment(
            "heaviness", _rocs("Heaviness"), SOMA.Intrinsic, DUL.hasQuality,
            "SOMA has no mass quality: SOMA:MassAttribute is a region (dul:PhysicalAttribute) holding one mass "
            "value, so a measured weight is a MassAttribute and the quality it is a value of is a RoCS class; "
            "mass does not depend on context (SOMA:Intrinsic).",
        ),
        PropertyAlignment(
            "rigidity", _rocs("Rigidity"), SOMA.Intrinsic, DUL.hasQuality,
            "SOMA has no stiffness or deformability quality (SOMA:Material is what an object is made of, not "
            "how far it gives under a press); deformation over height depends on the object alone.",
        ),
        PropertyAlignment(
            "roughness", _rocs("Roughness"), SOMA.Intrinsic, DUL.hasQuality,
            "SOMA has no surface quality: SOMA:FrictionAttribute is a region holding a friction coefficient, "
            "so a measured roughness is a StaticFrictionAttribute and the quality a RoCS class under "
            "SOMA:Intrinsic (the surface's own, measured on one fixed ramp).",
        ),
        PropertyAlignment(
            "containment", SOMA.Containment, None, SOMA.hasDisposition,
            "SOMA:Containment is 'the disposition of an object (the container) to contain others'; RoCS "
            "containment (size and hollowness) is how well an object holds others. SOMA then infers that the "
            "object has a SOMA:Capacity.",
        ),
        PropertyAlignment(
            "support", SOMA.Deposition, None, SOMA.hasDisposition,
            "SOMA:Deposition is 'the disposition to support objects'; RoCS support (flatness, rigidity, size) "
            "is how well an object carries others on top.",
        ),
        PropertyAlignment(
            "blockage", SOMA.Blockage, None, SOMA.hasDisposition,
            "SOMA:Blockage is the disposition of a barrier 'to prevent others from accessing, leaving, or "
            "seeing'; RoCS blockage (heavy and rough, so hard to push aside) is how well an object stops others.",
        ),
        PropertyAlignment(
            "movability", _rocs("Movability"), SOMA.Disposition, SOMA.hasDisposition,
            "How easily the object is moved (light, smooth). SOMA's nearest, SOMA:Shifting, is a tool's "
            "disposition to move other things (its bearer is a SOMA:Tool), not an object's to be moved.",
        ),
    )
}


@dataclass(frozen=True)
class MeasuredAttribute:
    """A measured dimension that SOMA has an attribute (a value-holding region) for.

    Attributes:
        attribute_class: the SOMA class of the measurement.
        value_property: SOMA's data property for the value.
        link: SOMA's object property from the object to the attribute.
        why: what the value means in SOMA's terms.
        to_soma: ``(stored value, status) -> SOMA's value``, or ``None`` when the stored
            value gives none.
    """

    attribute_class: URIRef
    value_property: URIRef
    link: URIRef
    why: str
    to_soma: Callable[[float, str], float | None]


def _kilograms(value: float, status: str) -> float:
    return value


def _static_friction(roughness: float, status: str) -> float | None:
    # ro = theta / (pi/2), theta the ramp angle at sliding onset; a value held at the bound
    # (sanitized) means "never slid", which gives no coefficient.
    if status != "ok" or not 0 <= roughness < 1:
        return None
    return math.tan(roughness * math.pi / 2)


# (property, dimension) -> its SOMA attribute
MEASURED: dict[tuple[str, str], MeasuredAttribute] = {
    ("heaviness", "weight"): MeasuredAttribute(
        SOMA.MassAttribute, SOMA.hasMassValue, SOMA.hasMassAttribute,
        "The scale's reading in kilograms, SOMA's unit of hasMassValue.",
        _kilograms,
    ),
    ("roughness", "roughness"): MeasuredAttribute(
        SOMA.StaticFrictionAttribute, SOMA.hasFrictionValue, SOMA.hasFrictionAttribute,
        "A block on an incline starts to slide when tan(theta) exceeds its static friction coefficient, so "
        "the sliding-onset angle theta = ro * pi/2 gives mu_s = tan(theta); only unsanitized values.",
        _static_friction,
    ),
}

# The SOMA and DUL terms an aligned export uses, with their OWL kind.
USED_TERMS: dict[URIRef, URIRef] = {
    DUL.Region: OWL.Class,
    DUL.hasQuality: OWL.ObjectProperty,
    DUL.hasRegion: OWL.ObjectProperty,
    SOMA.hasDisposition: OWL.ObjectProperty,
    SOMA.hasShape: OWL.ObjectProperty,
    **{a.quality_class: OWL.Class for a in ALIGNMENT.values() if a.placed_under is None},
    **{a.placed_under: OWL.Class for a in ALIGNMENT.values() if a.placed_under is not None},
    **{m.attribute_class: OWL.Class for m in MEASURED.values()},
    **{m.link: OWL.ObjectProperty for m in MEASURED.values()},
    **{m.value_property: OWL.DatatypeProperty for m in MEASURED.values()},
}


def prefixes(ns: DataNamespace) -> dict[str, str]:
    """The prefixes an aligned export binds besides the plain ones."""
    return {"soma": str(SOMA), "trait": str(ns.namespaces["trait"])}


def header(ns: DataNamespace) -> Iterator[tuple]:
    yield (ns.ontology, OWL.imports, SOMA_OBJ_ONTOLOGY)


def tbox() -> Iterator[tuple]:
    """The alignment's own axioms and the declarations of the SOMA and DUL terms it uses."""
    for term, kind in USED_TERMS.items():
        yield (term, RDF.type, kind)
    yield (ROCS.Quality, RDFS.subClassOf, DUL.Region)
    yield (ROCS.hasQuality, RDFS.subPropertyOf, DUL.hasRegion)
    for a in ALIGNMENT.values():
        if a.placed_under is not None:
            yield (a.quality_class, RDF.type, OWL.Class)
            yield (a.quality_class, RDFS.subClassOf, a.placed_under)
            yield (a.quality_class, RDFS.isDefinedBy, URIRef(VOCABULARY_IRI))
            yield (a.quality_class, RDFS.comment, Literal(a.why))


def instance_qualities(ns: DataNamespace, instance: str, held: Mapping[str, str]) -> Iterator[tuple]:
    """DUL's quality pattern for one instance.

    Args:
        ns: the export's data namespace.
        instance: the instance's name.
        held: ``{property: quality label}`` of the qualities it holds.
    """
    subject = ns.instance(instance)
    for prop, label in held.items():
        a = _alignment(prop)
        trait = ns.trait(instance, prop)
        yield (trait, RDF.type, OWL.NamedIndividual)
        yield (trait, RDF.type, a.quality_class)
        yield (trait, ROCS.ofProperty, ns.property(prop))
        yield (trait, DUL.hasRegion, ns.quality(label))
        yield (subject, a.link, trait)


def measured_attribute(ns: DataNamespace, row: MeasurementRow, measurement: URIRef) -> Iterator[tuple]:
    """The SOMA attribute of one stored measurement, where SOMA has one."""
    attribute = MEASURED.get((row.property, row.dimension))
    if attribute is None or row.value is None:
        return
    value = attribute.to_soma(float(row.value), row.status)
    if value is None:
        return
    yield (measurement, RDF.type, attribute.attribute_class)
    yield (measurement, attribute.value_property, Literal(float(value)))
    yield (ns.instance(row.instance), attribute.link, measurement)


def _alignment(prop: str) -> PropertyAlignment:
    try:
        return ALIGNMENT[prop]
    except KeyError:
        raise RocsError(f"property {prop!r} has no SOMA alignment; kb_exporters/soma.py aligns {', '.join(ALIGNMENT)}") from None


def check_alignment(align: str) -> str:
    """``align`` if it names an alignment (:data:`ALIGNMENTS`); a :class:`RocsError` otherwise."""
    if align not in ALIGNMENTS:
        raise RocsError(f"unknown alignment {align!r}; expected one of {', '.join(ALIGNMENTS)}")
    return align


def ontology_file(iri: str) -> Path:
    """The shipped RDF/XML copy of one of SOMA's ontologies."""
    return ONTOLOGY_DIR / ONTOLOGY_FILES[iri]


def catalog_xml(directory: str) -> bytes:
    """An OASIS XML catalog (Protege's catalog-v001.xml) mapping SOMA's ontology IRIs to the
    files in ``directory`` (a URI reference, resolved against the catalog's own place)."""
    lines = ['<?xml version="1.0" encoding="UTF-8" standalone="no"?>',
             '<catalog prefer="public" xmlns="urn:oasis:names:tc:entity:xmlns:xml:catalog">']
    for iri, name in sorted(ONTOLOGY_FILES.items()):
        lines.append(f"    <uri name={quoteattr(iri)} uri={quoteattr(directory.rstrip('/') + '/' + name)}/>")
    lines.append("</catalog>")
    return ("\n".join(lines) + "\n").encode("utf-8")


def write_offline_imports(directory: Path) -> list[Path]:
    """Copy SOMA's ontologies into ``directory/soma/`` and write ``directory/catalog-v001.xml``
    mapping the import IRIs to them, so an export in ``directory`` loads with no network:
    Protege and the OWL API read the catalog, owlready2 finds the files by name through
    ``onto_path`` (``owlready2.onto_path.append(directory/soma)``).

    Returns:
        The files written.
    """
    directory = Path(directory)
    target = directory / "soma"
    target.mkdir(parents=True, exist_ok=True)
    written = []
    for iri in sorted(ONTOLOGY_FILES):
        out = target / ONTOLOGY_FILES[iri]
        out.write_bytes(ontology_file(iri).read_bytes())
        written.append(out)
    for extra in ("LICENSE", "SOURCE.md"):
        (target / extra).write_bytes((ONTOLOGY_DIR / extra).read_bytes())
        written.append(target / extra)
    catalog = directory / CATALOG_FILE
    catalog.write_bytes(catalog_xml("soma"))
    written.append(catalog)
    return written


def convert_functional_syntax(source: Path) -> bytes:
    """One ontology in OWL functional syntax as RDF/XML (py-horned-owl, a test dependency)."""
    import pyhornedowl

    return pyhornedowl.open_ontology_from_file(str(source), "ofn").save_to_string("owl").encode("utf-8")
