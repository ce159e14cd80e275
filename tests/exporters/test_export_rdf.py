"""RDF/OWL exports: rdflib parses every format back to the same graph, and the graph says
what the store holds."""

from __future__ import annotations

import json
import re
from decimal import Decimal

import pytest
from rdflib import OWL, RDF, RDFS, BNode, Graph, Literal, URIRef
from rdflib.compare import isomorphic

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from kb_exporters.iri import DataNamespace
from kb_exporters.owl import FORMATS, build_graph, fuzzy_label, serialize
from kb_exporters.vocabulary import DECLARATIONS, DUL, ROCS, VOCABULARY_IRI, terms
from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.knowledge import build_kb
from rocs.core.status import Status
from rocs.core.records import ObservationRecord
from rocs.store import Store

pytestmark = pytest.mark.filterwarnings("ignore:ConjunctiveGraph is deprecated:DeprecationWarning")

BASE = "https://robot.example.net/kb#"
PARSER = {"ttl": "turtle", "nt": "nt", "jsonld": "json-ld", "owl": "xml"}


def export(run, path, fmt, **options):
    options.setdefault("base_iri", BASE)
    with Store(run) as store:
        source = ExportSource(store)
        report = EXPORTERS[fmt].export(source, path, ExportOptions(**options))
        return source.kb, store, report


def parse(path, fmt) -> Graph:
    return Graph().parse(path, format=PARSER[fmt])


@pytest.mark.parametrize("fmt", sorted(FORMATS))
def test_every_format_parses_back_to_the_exported_graph(generated_run, tmp_path, fmt):
    out = tmp_path / f"kb{FORMATS[fmt][1]}"
    kb, store, report = export(generated_run, out, fmt, measurements=True, fuzzy=True)
    with Store(generated_run) as s:
        expected = build_graph(kb, BASE, measurements=s.measurements(include_failed=True), fuzzy=True)
    back = parse(out, fmt)
    assert report["triples"] == len(expected) == len(back)
    assert isomorphic(back, expected)


@pytest.mark.parametrize("fmt", ["ttl", "nt"])
def test_streamed_export_equals_serializing_the_graph(generated_run, tmp_path, fmt):
    # Turtle and N-Triples exports skip the rdflib graph; they must not differ from it.
    out = tmp_path / f"kb.{fmt}"
    kb, _, _ = export(generated_run, out, fmt, measurements=True, fuzzy=True)
    with Store(generated_run) as store:
        g = build_graph(kb, BASE, measurements=store.measurements(include_failed=True), fuzzy=True)
    assert out.read_bytes() == serialize(g, fmt)


def test_a_urn_base_iri_is_accepted(generated_run, tmp_path):
    export(generated_run, tmp_path / "kb.nt", "nt", base_iri="urn:x-rocs:robot-7/")
    g = parse(tmp_path / "kb.nt", "nt")
    assert (URIRef("urn:x-rocs:robot-7/class/tray"), RDF.type, OWL.Class) in g


@pytest.fixture(scope="module")
def generated_graph(generated_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("ttl") / "kb.ttl"
    kb, _, _ = export(generated_run, out, "ttl")
    with Store(generated_run) as store:
        return kb, store.memberships(), store.holds(), store.runs("build-kb")[-1], parse(out, "ttl")


def test_instances_hold_exactly_the_stored_qualities(generated_graph):
    kb, _, holds, _, g = generated_graph
    ns = DataNamespace(BASE)
    got = sorted((ns.name_of(s, "instance"), ns.name_of(o, "quality")) for s, o in g.subject_objects(ROCS.hasQuality))
    assert got == sorted((h.instance, h.quality) for h in holds)
    for instance, cls in kb.instances.items():
        iri = ns.instance(instance)
        assert (iri, RDF.type, OWL.NamedIndividual) in g
        assert (iri, RDF.type, ns.object_class(cls)) in g
        assert g.value(iri, RDFS.label) == Literal(instance)


def test_memberships_are_reified_nodes_with_exact_proportions(generated_graph):
    _, memberships, _, _, g = generated_graph
    ns = DataNamespace(BASE)
    nodes = set(g.subjects(RDF.type, ROCS.Membership))
    assert len(nodes) == len(memberships)
    for m in memberships:
        node = ns.membership(m.class_name, m.quality)
        assert node in nodes
        assert g.value(node, ROCS.concept) == ns.object_class(m.class_name)
        assert g.value(node, ROCS.quality) == ns.quality(m.quality)
        proportion = g.value(node, ROCS.proportion)
        assert proportion.datatype == URIRef("http://www.w3.org/2001/XMLSchema#decimal")
        assert isinstance(proportion.toPython(), Decimal) and float(proportion.toPython()) == m.proportion
        assert g.value(node, ROCS.count).toPython() == m.count
        assert g.value(node, ROCS.classSize).toPython() == m.class_size


def test_classes_sit_under_household_object_under_dul_physical_object(generated_graph):
    kb, _, _, _, g = generated_graph
    ns = DataNamespace(BASE)
    assert (ROCS.HouseholdObject, RDFS.subClassOf, DUL.PhysicalObject) in g
    subclasses = {ns.name_of(c, "class") for c in g.subjects(RDFS.subClassOf, ROCS.HouseholdObject)}
    assert subclasses == set(kb.classes)
    for cls in kb.classes:
        assert (ns.object_class(cls), RDF.type, OWL.Class) in g


def test_qualities_carry_property_index_and_exact_centroid(generated_graph):
    kb, _, _, _, g = generated_graph
    ns = DataNamespace(BASE)
    assert len(set(g.subjects(RDF.type, ROCS.Quality))) == len(kb.qualities)
    for q in kb.qualities.values():
        iri = ns.quality(q.label)
        assert g.value(iri, ROCS.ofProperty) == ns.property(q.property)
        assert g.value(iri, ROCS.qualityIndex).toPython() == q.index
        components = sorted((g.value(c, ROCS.dimensionIndex).toPython(), g.value(c, ROCS.value).toPython()) for c in g.objects(iri, ROCS.centroid))
        # doubles survive Turtle bit for bit (rdflib's short form would keep 7 digits)
        assert [v for _, v in components] == list(q.centroid)
    functional = {ns.name_of(p, "property") for p in g.subjects(RDF.type, ROCS.FunctionalProperty)}
    assert functional == {"containment", "support", "movability", "blockage"}
    parts = {ns.name_of(p, "property") for p in g.objects(ns.property("movability"), ROCS.composedOf)}
    assert parts == {"heaviness", "roughness"}


def test_ontology_header_carries_the_provenance_of_the_build(generated_graph):
    _, _, _, run, g = generated_graph
    ont = URIRef(BASE[:-1])
    assert (ont, RDF.type, OWL.Ontology) in g
    assert str(g.value(ont, ROCS.runId)) == run.id
    assert str(g.value(ont, ROCS.configHash)) == run.config_hash == "exporttest"
    assert str(g.value(ont, ROCS.toolVersion)) == run.versions["rocs"]
    assert {str(s) for s in g.objects(ont, ROCS.seed)} == {f"{k}={v}" for k, v in run.seeds.items()}
    assert json.loads(str(g.value(ont, ROCS.parameters)))["n_init"] == 5
    assert len(list(g.objects(ont, ROCS.sourceRun))) == 1


def test_every_vocabulary_term_used_is_declared_and_no_undeclared_term_exists(generated_run, tmp_path):
    kb, _, _ = export(generated_run, tmp_path / "kb.ttl", "ttl", measurements=True)
    g = parse(tmp_path / "kb.ttl", "ttl")
    used = {t for triple in g for t in triple if isinstance(t, URIRef) and str(t).startswith(VOCABULARY_IRI) and str(t) != VOCABULARY_IRI}
    assert used == set(terms()) == set(DECLARATIONS)
    for term, (kind, _, _) in DECLARATIONS.items():
        assert (term, RDF.type, kind) in g
    with pytest.raises(AttributeError):
        ROCS.hasQualty  # a typo is an error, not a new IRI


def test_classes_only_has_no_instances(generated_run, tmp_path):
    kb, store, _ = export(generated_run, tmp_path / "kb.nt", "nt", classes_only=True)
    g = parse(tmp_path / "kb.nt", "nt")
    ns = DataNamespace(BASE)
    assert not list(g.subject_objects(ROCS.hasQuality))
    assert not [s for s in g.subjects() if str(s).startswith(str(ns.namespaces["instance"]))]
    assert len(set(g.subjects(RDF.type, ROCS.Membership))) == sum(len(v) for v in kb.memberships.values())
    export(generated_run, tmp_path / "none.nt", "nt", instances=False)
    assert isomorphic(parse(tmp_path / "none.nt", "nt"), g)


def test_fuzzy_owl2_degrees_equal_the_proportions(generated_run, tmp_path):
    kb, _, _ = export(generated_run, tmp_path / "kb.ttl", "ttl", fuzzy=True)
    g = parse(tmp_path / "kb.ttl", "ttl")
    ns = DataNamespace(BASE)
    label = fuzzy_label(ns)
    assert str(label) == BASE + "fuzzyLabel"
    assert (label, RDF.type, OWL.AnnotationProperty) in g
    axioms = list(g.subjects(RDF.type, OWL.Axiom))
    assert len(axioms) == sum(len(v) for v in kb.memberships.values())
    for axiom in axioms:
        assert isinstance(axiom, BNode)
        cls = ns.name_of(g.value(axiom, OWL.annotatedSource), "class")
        quality = ns.name_of(g.value(axiom, OWL.annotatedTarget), "quality")
        assert g.value(axiom, OWL.annotatedProperty) == ROCS.hasQuality
        # the annotated assertion itself is in the ontology, as OWL 2 requires
        assert (ns.object_class(cls), ROCS.hasQuality, ns.quality(quality)) in g
        text = str(g.value(axiom, label))
        degree = float(text.split('value="')[1].split('"')[0])
        assert text.startswith('<fuzzyOwl2 fuzzyType="axiom"><Degree value=')
        assert degree == kb.memberships[cls][quality].proportion


def test_measurements_become_nodes_failed_ones_with_status_and_no_value(tmp_path):
    run = tmp_path / "run"
    values = {("size", d): (v, Status.OK, "") for d, v in zip(("length", "width", "height"), (1.0, 0.5, 0.25))}
    records = [
        ObservationRecord(f"mug_{n}", "mug", 1, "visual", "test", None, Status.OK, "", {**values, ("flatness", "flatness"): (0.1 * n, Status.OK, "")})
        for n in (1, 2)
    ]
    records.append(ObservationRecord("mug_3", "mug", 1, "visual", "test", None, Status.OK, "", {**values, ("flatness", "flatness"): (None, Status.FAILED, "marker never seen")}))
    with Store(run, create=True) as store:
        with store.transaction() as conn:
            run_id = store.begin_run(conn, "acquire", config={}, config_hash="t", seeds={})
            store.add_observations(records, run_id=run_id, conn=conn)
        build_kb(store, KnowledgeConfig(k_default=1, n_init=1))
    export(run, tmp_path / "kb.ttl", "ttl", measurements=True)
    g = parse(tmp_path / "kb.ttl", "ttl")
    ns = DataNamespace(BASE)
    nodes = set(g.subjects(RDF.type, ROCS.Measurement))
    assert len(nodes) == 3 * 4  # 3 instances x (3 size dimensions + flatness)
    failed = ns.measurement("mug_3", 1, "visual", "flatness", "flatness")
    assert str(g.value(failed, ROCS.status)) == Status.FAILED
    assert str(g.value(failed, ROCS.reason)) == "marker never seen"
    assert g.value(failed, ROCS.value) is None
    ok = ns.measurement("mug_2", 1, "visual", "flatness", "flatness")
    assert g.value(ok, ROCS.value).toPython() == 0.2
    assert g.value(ok, ROCS.measurementOf) == ns.instance("mug_2")
    assert g.value(ok, ROCS.repetition).toPython() == 1
    # mug_3 has no flatness quality but is still an instance: its measurements point at it
    assert (ns.instance("mug_3"), RDF.type, ns.object_class("mug")) in g


def test_a_base_iri_ending_in_slash_mints_path_iris(generated_run, tmp_path):
    export(generated_run, tmp_path / "kb.ttl", "ttl", base_iri="https://robot.example.net/kb/")
    g = parse(tmp_path / "kb.ttl", "ttl")
    assert (URIRef("https://robot.example.net/kb"), RDF.type, OWL.Ontology) in g
    assert (URIRef("https://robot.example.net/kb/class/cup"), RDFS.subClassOf, ROCS.HouseholdObject) in g


@pytest.mark.parametrize("base", ["https://robot.example.net/kb", "no-scheme#", "https://robot.example.net/my kb#", 'https://x/"q"#'])
def test_a_bad_base_iri_is_a_clear_error(generated_run, tmp_path, base):
    with pytest.raises(RocsError, match="base IRI"):
        export(generated_run, tmp_path / "kb.ttl", "ttl", base_iri=base)
    assert not (tmp_path / "kb.ttl").exists()


# Unicode spaces, line separators, format and bidi characters pass a blacklist of ASCII
# characters, yet rdflib's N-Triples reader ends an IRI at them.
@pytest.mark.parametrize("char", ["\u2028", "\u00a0", "\u200b", "\u202e", "\x7f", "\ue000"])
def test_a_base_iri_with_a_character_names_are_escaped_for_is_refused(generated_run, tmp_path, char):
    base = f"https://x.org/a{char}b#"
    with pytest.raises(RocsError, match=f"base IRI .* contains characters an IRI cannot hold: {re.escape(repr(char))}$"):
        export(generated_run, tmp_path / "kb.nt", "nt", base_iri=base)
    assert not (tmp_path / "kb.nt").exists()


@pytest.mark.parametrize("base", [BASE, "https://robot.example.net/t%C3%A4sse;v=1/k(b)/", "https://robot.example.net/tässe/杯?x=1&y=[2]@*!$',+=#"])
def test_a_base_iri_with_delimiters_and_letters_is_accepted(generated_run, tmp_path, base):
    export(generated_run, tmp_path / "kb.nt", "nt", base_iri=base)
    g = parse(tmp_path / "kb.nt", "nt")
    assert (URIRef(f"{base}class/cup"), RDFS.subClassOf, ROCS.HouseholdObject) in g
