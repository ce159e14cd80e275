"""The exports load in the tools knowledge engineers use: owlready2 with the HermiT
reasoner (Java) and SWI-Prolog's semweb/rdf_db, the store KnowRob is built on."""

from __future__ import annotations

import ast
import shutil
import subprocess

import owlready2
import pytest
from rdflib import RDF, Literal

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from kb_exporters.iri import DataNamespace
from kb_exporters.owl import build_graph, serialize
from kb_exporters.vocabulary import ROCS
from rocs.store import Store

BASE = "https://rocs.example.org/kb#"


def export(run, path, fmt, **options):
    with Store(run) as store:
        source = ExportSource(store)
        EXPORTERS[fmt].export(source, path, ExportOptions(**options))
        return source.kb


def hermit(path):
    """Load ``path`` into a fresh owlready2 world and run HermiT on it."""
    world = owlready2.World()
    onto = world.get_ontology(f"file://{path}").load()
    owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
    return world, onto


def test_owlready2_loads_the_owl_file_and_hermit_finds_it_consistent(generated_run, tmp_path):
    out = tmp_path / "kb.owl"
    kb = export(generated_run, out, "owl", measurements=True, fuzzy=True)
    world, onto = hermit(out)
    assert list(world.inconsistent_classes()) == []
    ns = DataNamespace(BASE)
    instance = sorted(kb.holds)[0]
    individual = world[str(ns.instance(instance))]
    assert individual.label == [instance]
    assert {q.label[0] for q in individual.hasQuality} == set(kb.holds[instance].values())
    household = world["https://rocs.example.org/vocab#HouseholdObject"]
    assert {c.label[0] for c in household.subclasses()} == set(kb.classes)


@pytest.mark.parametrize("flaw", ["quality typed as an object", "two proportions for one membership"])
def test_hermit_does_find_an_inconsistency_when_there_is_one(generated_run, tmp_path, flaw):
    # The consistency check above means something only if a broken export fails it.
    with Store(generated_run) as store:
        kb = ExportSource(store).kb
    g = build_graph(kb, BASE)
    ns = DataNamespace(BASE)
    label = sorted(kb.qualities)[0]
    if flaw == "quality typed as an object":
        g.add((ns.quality(label), RDF.type, ns.object_class(kb.classes[0])))
    else:
        cls = sorted(kb.memberships)[0]
        node = ns.membership(cls, sorted(kb.memberships[cls])[0])
        g.add((node, ROCS.proportion, Literal(g.value(node, ROCS.proportion).toPython() / 2)))
    out = tmp_path / "broken.owl"
    out.write_bytes(serialize(g, "owl"))
    with pytest.raises(owlready2.OwlReadyInconsistentOntologyError):
        hermit(out)


# Loads a Turtle file and prints the labels of the qualities of the instance labelled with
# the given name (passed as a list of code points, so no locale can garble it), each as a
# list of code points on its own line. The query is the one a KnowRob rule would make.
INSTANCE_QUALITIES_PL = r"""
:- use_module(library(semweb/rdf_db)).
:- use_module(library(semweb/turtle)).
:- initialization(main, main).

:- rdf_register_prefix(rocs, 'https://rocs.example.org/vocab#').

main :-
    current_prolog_flag(argv, [File, CodesText]),
    term_to_atom(Codes, CodesText),
    atom_codes(Name, Codes),
    rdf_load(File, [format(turtle), silent(true)]),
    rdf(Instance, rdfs:label, literal(Name)),
    rdf(Instance, rdf:type, Class),
    rdf(Class, rdfs:subClassOf, rocs:'HouseholdObject'),
    forall(rdf(Instance, rocs:hasQuality, Quality),
           ( rdf(Quality, rdfs:label, literal(Label)),
             atom_codes(Label, LabelCodes),
             writeq(LabelCodes), nl )).
"""


def swipl_qualities(ttl, name, tmp_path) -> list[str]:
    assert shutil.which("swipl"), "swipl missing: scripts/system-deps.sh installs Debian's swi-prolog-nox"
    program = tmp_path / "instance_qualities.pl"
    program.write_text(INSTANCE_QUALITIES_PL)
    codes = str([ord(c) for c in name])
    result = subprocess.run(["swipl", str(program), str(ttl), codes], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    return sorted("".join(map(chr, ast.literal_eval(line))) for line in result.stdout.splitlines())


def test_swi_prolog_semweb_loads_the_turtle_and_answers_an_instance_query(generated_run, named_runs, tmp_path):
    out = tmp_path / "kb.ttl"
    kb = export(generated_run, out, "ttl", fuzzy=True)
    instance = sorted(kb.holds)[-1]
    assert swipl_qualities(out, instance, tmp_path) == sorted(kb.holds[instance].values())
    # and with a name no Prolog atom syntax would take unquoted
    _, hostile_run, names = named_runs
    out = tmp_path / "hostile.ttl"
    kb = export(hostile_run, out, "ttl")
    instance = next(n for n in kb.holds if "🍵" in n and "\n" in n)
    assert swipl_qualities(out, instance, tmp_path) == sorted(kb.holds[instance].values())
