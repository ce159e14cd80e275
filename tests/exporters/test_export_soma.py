"""The export aligned with SOMA and DUL (KnowRob's ontologies): built from SOMA's own terms,
consistent with SOMA under HermiT, and answering a question asked in SOMA's terms only the
way the RoCS-vocabulary query answers it, in rdflib, after reasoning, and in SWI-Prolog."""

from __future__ import annotations

import ast
import math
import shutil
import subprocess
import xml.etree.ElementTree as ET
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import owlready2
import pytest
from rdflib import OWL, RDF, RDFS, Graph, URIRef
from typer.testing import CliRunner

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from kb_exporters.iri import DataNamespace
from kb_exporters.owl import FORMATS, build_graph, serialize
from kb_exporters.soma import (
    ALIGNMENT, CATALOG_FILE, MEASURED, ONTOLOGY_DIR, ONTOLOGY_FILES, SOMA, SOMA_OBJ_ONTOLOGY, USED_TERMS,
    convert_functional_syntax, ontology_file, write_offline_imports,
)
from kb_exporters.sparql import CLASSES_WITH_QUALITY, SOMA_CLASSES_WITH_DISPOSITION, with_value
from kb_exporters.vocabulary import DUL, ROCS, VOCABULARY_IRI
from rocs.cli import app
from rocs.properties import ALL
from rocs.store import Store

from soma_hermit import REUSE, hermit, merged_ntriples, run_hermit, subclass_axioms, tbox_of, unsatisfiable

pytestmark = pytest.mark.filterwarnings("ignore:ConjunctiveGraph is deprecated:DeprecationWarning")

BASE = "https://rocs.example.org/kb#"
PARSER = {"ttl": "turtle", "nt": "nt", "jsonld": "json-ld", "owl": "xml"}
runner = CliRunner()


def export(run, path, fmt, **options):
    with Store(run) as store:
        source = ExportSource(store)
        EXPORTERS[fmt].export(source, path, ExportOptions(**options))
        return source.kb


@pytest.fixture(scope="module")
def soma_graph() -> Graph:
    """SOMA-OBJ, SOMA and DUL as shipped, in one rdflib graph."""
    g = Graph()
    for iri in ONTOLOGY_FILES:
        g.parse(ontology_file(iri), format="xml")
    return g


# --- the alignment is made of SOMA's own terms ---------------------------------------


def ask(g: Graph, query: str) -> bool:
    return g.query(f"PREFIX rdfs: <{RDFS}>\nASK {{ {query} }}").askAnswer


def test_every_property_is_placed_under_a_term_soma_declares_with_that_kind(soma_graph):
    assert set(ALIGNMENT) == set(ALL)
    assert all(str(t).startswith((str(SOMA), str(DUL))) for t in USED_TERMS)
    for term, kind in USED_TERMS.items():
        assert (term, RDF.type, kind) in soma_graph, f"{term} is not a {kind} in the shipped SOMA files"
    for a in ALIGNMENT.values():
        soma_class = a.quality_class if a.placed_under is None else a.placed_under
        assert str(soma_class).startswith(str(SOMA))
        if a.placed_under is not None:
            assert str(a.quality_class).startswith(VOCABULARY_IRI)
        # a quality in DUL's sense, reached by a link whose range admits it
        assert ask(soma_graph, f"<{soma_class}> rdfs:subClassOf+ <{DUL.Quality}>"), soma_class
        assert ask(soma_graph, f"<{a.link}> rdfs:range ?r . <{soma_class}> rdfs:subClassOf* ?r"), (a.prop, a.link)
        assert len(a.why) > 40
    for (prop, dim), m in MEASURED.items():
        assert dim in ALL[prop].dimensions
        assert ask(soma_graph, f"<{m.attribute_class}> rdfs:subClassOf+ <{DUL.Region}>")
        assert ask(soma_graph, f"<{m.value_property}> rdfs:domain ?d . <{m.attribute_class}> rdfs:subClassOf* ?d")
        assert ask(soma_graph, f"<{m.link}> rdfs:range ?r . <{m.attribute_class}> rdfs:subClassOf* ?r")


def test_the_shipped_rdf_xml_is_the_conversion_of_the_published_functional_syntax():
    for iri, name in ONTOLOGY_FILES.items():
        source = ONTOLOGY_DIR / "ofn" / name
        assert f"Ontology(<{iri}>" in source.read_text(encoding="utf-8")
        assert convert_functional_syntax(source) == ontology_file(iri).read_bytes(), f"run scripts/convert_soma.py ({name})"
    assert (ONTOLOGY_DIR / "LICENSE").read_text(encoding="utf-8").startswith("                   GNU LESSER GENERAL PUBLIC LICENSE")


# --- what an aligned export holds -------------------------------------------------------


@pytest.fixture(scope="module")
def generated_aligned(generated_run, tmp_path_factory):
    out = tmp_path_factory.mktemp("aligned") / "kb.ttl"
    kb = export(generated_run, out, "ttl", align="soma", measurements=True)
    with Store(generated_run) as store:
        rows = store.measurements(include_failed=True)
    return kb, Graph().parse(out, format="turtle"), rows


def test_each_instance_has_each_held_quality_in_dul_pattern(generated_aligned):
    kb, g, _ = generated_aligned
    ns = DataNamespace(BASE)
    assert (ns.ontology, OWL.imports, SOMA_OBJ_ONTOLOGY) in g
    assert (ROCS.Quality, RDFS.subClassOf, DUL.Region) in g
    for instance, held in kb.holds.items():
        subject = ns.instance(instance)
        for prop, label in held.items():
            a = ALIGNMENT[prop]
            trait = ns.trait(instance, prop)
            assert (subject, a.link, trait) in g
            assert set(g.objects(trait, RDF.type)) == {OWL.NamedIndividual, a.quality_class}
            assert list(g.objects(trait, DUL.hasRegion)) == [ns.quality(label)]
            assert list(g.objects(trait, ROCS.ofProperty)) == [ns.property(prop)]
        assert len({t for _, p, t in g.triples((subject, None, None)) if p in {a.link for a in ALIGNMENT.values()}}) == len(held)
    for a in ALIGNMENT.values():
        if a.placed_under is not None:
            assert (a.quality_class, RDFS.subClassOf, a.placed_under) in g


def test_measured_weights_and_roughnesses_are_soma_attributes(generated_aligned):
    kb, g, rows = generated_aligned
    ns = DataNamespace(BASE)
    seen = {"mass": 0, "friction": 0, "none": 0}
    for row in rows:
        node = ns.measurement(row.instance, row.repetition, row.experiment, row.property, row.dimension)
        holder = ns.instance(row.instance)
        if (row.property, row.dimension) == ("heaviness", "weight") and row.value is not None:
            assert (node, RDF.type, SOMA.MassAttribute) in g and (holder, SOMA.hasMassAttribute, node) in g
            assert g.value(node, SOMA.hasMassValue).toPython() == row.value
            seen["mass"] += 1
        elif row.property == "roughness" and row.status == "ok" and row.value < 1:
            assert (node, RDF.type, SOMA.StaticFrictionAttribute) in g and (holder, SOMA.hasFrictionAttribute, node) in g
            assert g.value(node, SOMA.hasFrictionValue).toPython() == math.tan(row.value * math.pi / 2)
            seen["friction"] += 1
        else:
            assert not set(g.objects(node, RDF.type)) & {SOMA.MassAttribute, SOMA.StaticFrictionAttribute}
            seen["none"] += 1
    assert all(seen.values()), seen


def test_alignment_is_off_by_default_and_none_is_the_plain_export(generated_run, tmp_path):
    for fmt in sorted(FORMATS):
        suffix = FORMATS[fmt][1]
        default, none = tmp_path / f"default{suffix}", tmp_path / f"none{suffix}"
        export(generated_run, default, fmt, measurements=True)
        export(generated_run, none, fmt, measurements=True, align="none")
        assert default.read_bytes() == none.read_bytes()
        assert str(SOMA).encode() not in default.read_bytes() and b"trait" not in default.read_bytes()
    aligned = tmp_path / "aligned.ttl"
    export(generated_run, aligned, "ttl", measurements=True, align="soma")
    # the aligned export adds to the plain one and takes nothing away
    assert set(Graph().parse(tmp_path / "default.ttl")) < set(Graph().parse(aligned))


def test_the_aligned_export_is_deterministic(generated_run, tmp_path):
    outs = []
    for attempt in ("a", "b"):
        out = tmp_path / attempt / "kb.owl"
        export(generated_run, out, "owl", measurements=True, fuzzy=True, align="soma")
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]


# --- the CLI and the offline import -----------------------------------------------------


def test_cli_aligns_and_writes_the_offline_imports(generated_run, tmp_path):
    out = tmp_path / "kb" / "kb.owl"
    result = runner.invoke(app, ["export", "owl", str(generated_run), "-o", str(out), "--align", "soma", "--offline-imports"])
    assert result.exit_code == 0, result.output
    catalog = ET.parse(out.parent / CATALOG_FILE).getroot()
    entries = {e.get("name"): e.get("uri") for e in catalog}
    assert set(entries) == set(ONTOLOGY_FILES)
    for iri, uri in entries.items():
        assert (out.parent / uri).read_bytes() == ontology_file(iri).read_bytes()
    # owlready2 resolves the import from the copies: no network is touched
    owlready2.onto_path.insert(0, str(out.parent / "soma"))
    try:
        world = owlready2.World()
        onto = world.get_ontology(f"file://{out}").load()
    finally:
        owlready2.onto_path.remove(str(out.parent / "soma"))
    imported = {o.base_iri.rstrip("#") for o in onto.imported_ontologies}
    assert imported == {str(SOMA_OBJ_ONTOLOGY)}
    assert world[str(SOMA.Containment)] is not None and world[str(DUL.PhysicalObject)] is not None


@pytest.mark.parametrize(
    "args, message",
    [
        (["ttl", "--align", "dolce"], "unknown alignment 'dolce'"),
        (["asp", "--align", "soma"], "asp has no ontology to align"),
        (["ttl", "--offline-imports"], "add --align soma"),
    ],
)
def test_cli_refuses_what_cannot_be_aligned(generated_run, tmp_path, args, message):
    out = tmp_path / ("kb.lp" if args[0] == "asp" else "kb.ttl")
    result = runner.invoke(app, ["export", args[0], str(generated_run), "-o", str(out), *args[1:]])
    assert result.exit_code == 2, result.output
    assert message in result.output and "Traceback" not in result.output
    assert not out.exists()


# --- HermiT: SOMA + SOMA-OBJ + DUL with the aligned real KB -------------------------

@dataclass
class Reasoned:
    """What HermiT found for the aligned real KB (with measurements) and SOMA."""

    kb: object
    export: Graph
    consistency: str
    unsatisfiable: set[str]
    soma_own: dict[str, bool]
    taxonomy: list[tuple[URIRef, URIRef]]
    seconds: dict[str, tuple[float, float]]


@pytest.fixture(scope="module")
def reasoned(real_run, tmp_path_factory) -> Reasoned:
    """One consistency check of SOMA + SOMA-OBJ + DUL + the aligned real KB with all its
    measurements; one classification of SOMA + the export's TBox; one satisfiability test in
    SOMA alone of each class found unsatisfiable.

    The ontology checked is what ``rocs export owl --align soma --measurements
    --offline-imports`` writes, its imports resolved through the catalog it writes: 24,672
    individuals, 23,100 of them measurements (weights and roughnesses as SOMA attributes, the
    rest in RoCS terms). 86 of the DL-clauses HermiT makes of SOMA + DUL apply to every
    individual, a measurement too (DUL's parthood is reflexive: a part-of loop on each, and
    what DUL's parthood axioms derive from it): the export alone takes HermiT 0.8 GB, with
    SOMA 2 GB runs out.

    The consistency check uses HermiT's individual reuse (soma_hermit.REUSE): a
    "satisfiable" answer is a clash-free model whichever way HermiT expands existentials, and
    test_hermit_with_soma_does_find_a_flaw_in_dul_terms shows the same configuration finds
    an inconsistency. Satisfiability of classes is checked on the TBox alone: SOMA, DUL and
    the export have no nominals (no ObjectOneOf or ObjectHasValue), so the individuals of a
    consistent ontology change no class's satisfiability (a model of the TBox with the class
    non-empty, side by side with a model of the whole, is a model of the whole; DUL's one key,
    on dul:Parthood, binds named individuals only).
    """
    root = tmp_path_factory.mktemp("soma_real")
    out = root / "kb.owl"
    result = runner.invoke(app, ["export", "owl", str(real_run), "-o", str(out), "--align", "soma", "--measurements", "--offline-imports"])
    assert result.exit_code == 0, result.output
    with Store(real_run) as store:
        kb = ExportSource(store).kb
        measured = len(store.measurements(include_failed=True))
    seconds = {}
    export_graph = Graph().parse(out, format="xml")
    merged = merged_ntriples(out, root / "merged.nt", export_graph)
    assert len(set(merged.subjects(RDF.type, ROCS.Measurement))) == measured
    consistency = hermit(root / "merged.nt", REUSE, "-k", seconds=seconds, step="consistency")
    soma = Graph()
    for iri in ONTOLOGY_FILES:
        soma.parse(ontology_file(iri), format="xml")
    soma.remove((None, OWL.imports, None))
    # what the docstring's argument needs: no nominal and no universal role anywhere
    assert not set(merged.predicates()) & {OWL.oneOf, OWL.hasValue}
    assert OWL.topObjectProperty not in set(merged.all_nodes())
    tbox = soma + tbox_of(export_graph)
    tbox.remove((None, OWL.imports, None))
    tbox.serialize(root / "tbox.nt", format="nt", encoding="utf-8")
    classified = hermit(root / "tbox.nt", "-c", "-U", seconds=seconds, step="classification")
    found = unsatisfiable(classified)
    soma.serialize(root / "soma.nt", format="nt", encoding="utf-8")
    alone = hermit(root / "soma.nt", *(f"--consistency=<{c}>" for c in sorted(found)), seconds=seconds, step="soma alone") if found else ""
    soma_own = {c: f"<{c}> is not satisfiable" in alone for c in found}
    print("HermiT (wall s, CPU s):", seconds)
    return Reasoned(kb, export_graph, consistency, found, soma_own, subclass_axioms(classified), seconds)


@pytest.mark.slow
def test_hermit_finds_soma_with_the_aligned_real_kb_consistent_and_no_rocs_class_unsatisfiable(reasoned):
    assert "owl#Thing is satisfiable" in reasoned.consistency
    g = reasoned.export
    assert {SOMA.MassAttribute, SOMA.StaticFrictionAttribute} <= set(g.objects(None, RDF.type))
    # SOMA's own unsatisfiable classes (SOMA:Color, as its SOURCE.md says) are unsatisfiable
    # in SOMA alone; the export makes no other class unsatisfiable
    assert str(SOMA.Color) in reasoned.unsatisfiable
    assert all(reasoned.soma_own.values()), reasoned.soma_own
    assert not any(c.startswith((VOCABULARY_IRI, BASE)) for c in reasoned.unsatisfiable)
    # SOMA has no nominals, so a consistent ABox changes no class's satisfiability, and every
    # RoCS class has a named member in it: the model HermiT found has one of each
    rocs_classes = {s for s in g.subjects(RDF.type, OWL.Class) if str(s).startswith((VOCABULARY_IRI, BASE))}
    members = set(g.objects(None, RDF.type))
    assert rocs_classes and all(c in members or any(sub in members for sub in g.subjects(RDFS.subClassOf, c)) for c in rocs_classes)
    # the inferred taxonomy keeps every object class under DUL's PhysicalObject
    up = defaultdict(set)
    for sub, sup in reasoned.taxonomy:
        up[sub].add(sup)
    ns = DataNamespace(BASE)
    for cls in reasoned.kb.classes:
        assert up[ns.object_class(cls)] == {ROCS.HouseholdObject}
    assert DUL.PhysicalObject in up[ROCS.HouseholdObject]
    assert ALIGNMENT["movability"].quality_class in {s for s, o in reasoned.taxonomy if o == SOMA.Disposition}


@pytest.mark.slow
def test_hermit_with_soma_does_find_a_flaw_in_dul_terms(generated_run, tmp_path):
    # The consistency above means something only if SOMA's axioms act on the export: a
    # RoCS quality (a region) typed as a DUL quality too breaks DUL's Region/Quality split.
    with Store(generated_run) as store:
        kb = ExportSource(store).kb
    g = build_graph(kb, BASE, align="soma")
    out = tmp_path / "kb.owl"
    out.write_bytes(serialize(g, "owl"))
    write_offline_imports(tmp_path)
    merged_ntriples(out, tmp_path / "sound.nt")
    assert "owl#Thing is satisfiable" in hermit(tmp_path / "sound.nt", REUSE, "-k")
    g.add((DataNamespace(BASE).quality(sorted(kb.qualities)[0]), RDF.type, DUL.Quality))
    out.write_bytes(serialize(g, "owl"))
    merged_ntriples(out, tmp_path / "flawed.nt")
    result = run_hermit(tmp_path / "flawed.nt", REUSE, "-k")
    assert "owl#Thing is not satisfiable" in result.stdout or "Inconsistent" in result.stdout + result.stderr


def test_hermit_answers_are_read_or_refused_never_dropped(tmp_path):
    # HermiT's command line exits 0 on a file it cannot load; a class the -U answer names
    # other than by its IRI would drop out of the set without a word.
    with pytest.raises(AssertionError, match="pear-shaped"):
        hermit(tmp_path / "missing.nt", "-k")
    with pytest.raises(AssertionError, match="unreadable class"):
        unsatisfiable(f"Classes equivalent to '{OWL.Nothing}':\n\tsoma:Color\n")
    a, b = URIRef("https://rocs.example.org/t#A"), URIRef("https://rocs.example.org/t#B")
    g = Graph()
    for c in (a, b):
        g.add((c, RDF.type, OWL.Class))
    g.add((a, RDFS.subClassOf, b))
    g.add((a, OWL.disjointWith, b))
    g.serialize(tmp_path / "small.nt", format="nt", encoding="utf-8")
    assert unsatisfiable(hermit(tmp_path / "small.nt", "-U")) == {str(a)}


def membership_answer(g: Graph, label: str) -> dict[str, float]:
    return {str(c): float(p) for c, p in g.query(with_value(CLASSES_WITH_QUALITY, "qualityLabel", label))}


def soma_answer(g: Graph, label: str) -> dict[str, float]:
    return {str(c): float(p) for c, p in g.query(with_value(SOMA_CLASSES_WITH_DISPOSITION, "regionLabel", label))}


@pytest.mark.slow
def test_a_query_in_soma_terms_after_reasoning_answers_as_the_rocs_query(reasoned):
    # the export with SOMA and the taxonomy HermiT inferred, in place of the asserted one
    g = Graph()
    for triple in reasoned.export:
        if triple[1] != RDFS.subClassOf:
            g.add(triple)
    for sub, sup in reasoned.taxonomy:
        g.add((sub, RDFS.subClassOf, sup))
    kb = reasoned.kb
    answered = 0
    for q in kb.qualities_of("containment"):
        rocs_answer = membership_answer(g, q.label)
        soma = soma_answer(g, q.label)
        assert soma.keys() == rocs_answer.keys(), q.label
        for cls, proportion in rocs_answer.items():
            assert math.isclose(soma[cls], proportion, rel_tol=1e-12)
            assert proportion == kb.memberships[cls][q.label].proportion
        answered += len(soma)
    assert answered > 0
    assert soma_answer(g, "containment_3") == {"cup": 0.9, "to_go_cup": 0.9}


# --- SWI-Prolog semweb ----------------------------------------------------------------

# For each object class (an object's most specific class under dul:PhysicalObject), prints
# class(LabelCodes, Holders, Members): how many of its objects have a SOMA:Containment
# disposition in the region with the given label, out of how many. SOMA's and DUL's terms
# only, as a KnowRob rule would ask.
SOMA_CONTAINMENT_PL = r"""
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/turtle)).
:- use_module(library(aggregate)).
:- initialization(main, main).

:- rdf_register_prefix(soma, 'http://www.ease-crc.org/ont/SOMA.owl#').
:- rdf_register_prefix(dul, 'http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#').

object_class(Object, Class) :-
    rdf(Object, rdf:type, Class),
    Class \== dul:'PhysicalObject',
    rdf_reachable(Class, rdfs:subClassOf, dul:'PhysicalObject'),
    \+ ( rdf(Object, rdf:type, Narrower), Narrower \== Class,
         rdf_reachable(Narrower, rdfs:subClassOf, Class) ).

has_containment_in(Object, RegionLabel) :-
    rdf(Object, soma:hasDisposition, Disposition),
    rdf(Disposition, rdf:type, soma:'Containment'),
    rdf(Disposition, dul:hasRegion, Region),
    rdf(Region, rdfs:label, literal(RegionLabel)).

main :-
    current_prolog_flag(argv, [File, RegionLabel]),
    rdf_load(File, [format(turtle), silent(true)]),
    forall(distinct(Class, object_class(_, Class)),
           ( aggregate_all(count, object_class(_, Class), Members),
             aggregate_all(count, (object_class(O, Class), has_containment_in(O, RegionLabel)), Holders),
             rdf(Class, rdfs:label, literal(Label)),
             atom_codes(Label, Codes),
             writeq(class(Codes, Holders, Members)), write('.'), nl )).
"""


def swipl_containment(ttl: Path, region_label: str, tmp_path: Path) -> dict[str, tuple[int, int]]:
    assert shutil.which("swipl"), "swipl missing: scripts/system-deps.sh installs Debian's swi-prolog-nox"
    program = tmp_path / "soma_containment.pl"
    program.write_text(SOMA_CONTAINMENT_PL)
    result = subprocess.run(["swipl", str(program), str(ttl), region_label], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    out = {}
    for line in result.stdout.splitlines():
        codes, holders, members = ast.literal_eval(line.removeprefix("class").rstrip("."))
        out["".join(map(chr, codes))] = (holders, members)
    return out


def expected_counts(kb, label: str) -> dict[str, tuple[int, int]]:
    sizes = {cls: sum(1 for c in kb.instances.values() if c == cls) for cls in kb.classes}
    return {cls: (kb.memberships.get(cls, {}).get(label).count if label in kb.memberships.get(cls, {}) else 0, size) for cls, size in sizes.items()}


def test_swi_prolog_semweb_answers_the_soma_query_on_the_aligned_real_kb(real_run, tmp_path):
    out = tmp_path / "kb.ttl"
    kb = export(real_run, out, "ttl", align="soma")
    for q in kb.qualities_of("containment"):
        assert swipl_containment(out, q.label, tmp_path) == expected_counts(kb, q.label), q.label
    answer = {cls for cls, (holders, members) in swipl_containment(out, "containment_3", tmp_path).items() if holders / members >= 0.5}
    assert answer == set(membership_answer(Graph().parse(out, format="turtle"), "containment_3")) == {"cup", "to_go_cup"}


def test_swi_prolog_reads_hostile_names_from_the_aligned_turtle(named_runs, tmp_path):
    _, hostile_run, names = named_runs
    out = tmp_path / "hostile.ttl"
    kb = export(hostile_run, out, "ttl", align="soma")
    label = kb.qualities_of("containment")[-1].label
    assert swipl_containment(out, label, tmp_path) == expected_counts(kb, label)
    assert set(kb.classes) <= set(names.values())
