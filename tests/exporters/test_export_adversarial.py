"""Hostile names: quotes, spaces, ``:-``, ``#``, ``/``, ``%``, newlines, tabs, backslashes,
non-ASCII letters and emoji. Every export of the hostile store is the export of a plain
twin store with the names swapped: the files parse, the names come back intact, and there
is not one atom, rule or triple more."""

from __future__ import annotations

from collections import Counter

import clingo
import clingo.ast
import owlready2
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rdflib import Graph, Literal, URIRef
from rdflib.compare import isomorphic
from rdflib.namespace import RDFS

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from kb_exporters.asp import symbol_name, term
from kb_exporters.iri import DataNamespace, escape, unescape
from kb_exporters.owl import FORMATS, serialize
from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.store import Store
from rocs.synthetic import generate_values

from export_kbs import store_values

pytestmark = pytest.mark.filterwarnings("ignore:ConjunctiveGraph is deprecated:DeprecationWarning")

BASE = "https://rocs.example.org/kb#"
PARSER = {"ttl": "turtle", "nt": "nt", "jsonld": "json-ld", "owl": "xml"}
# Characters no IRI may hold unescaped (RFC 3987: outside iunreserved / ucschar and the
# delimiters RoCS itself writes: ':', '/', '#', '%').
FORBIDDEN_IN_IRI = set(' <>"{}|\\^`') | {chr(c) for c in range(0x21)} | {"\x7f"}


def export_both(named_runs, tmp_path, fmt, **options):
    plain_run, hostile_run, names = named_runs
    outs = []
    for label, run in (("plain", plain_run), ("hostile", hostile_run)):
        out = tmp_path / f"{label}{FORMATS.get(fmt, ('', '.lp'))[1]}"
        with Store(run) as store:
            source = ExportSource(store)
            EXPORTERS[fmt].export(source, out, ExportOptions(**options))
            outs.append((source.kb, out))
    return outs, names


def asp_statements(path) -> list:
    """Every statement of the file but the implicit ``#program base.`` and the one header
    comment (a name that ended a comment early would show up as more statements)."""
    statements = []
    clingo.ast.parse_files([str(path)], statements.append)
    comments = [s for s in statements if s.ast_type == clingo.ast.ASTType.Comment]
    assert len(comments) == 1
    return [s for s in statements if s.ast_type not in (clingo.ast.ASTType.Program, clingo.ast.ASTType.Comment)]


def is_ground_fact(statement) -> bool:
    if statement.ast_type != clingo.ast.ASTType.Rule or len(statement.body) != 0:
        return False
    head = statement.head
    return (
        head.ast_type == clingo.ast.ASTType.Literal
        and head.sign == clingo.ast.Sign.NoSign
        and all(a.ast_type == clingo.ast.ASTType.SymbolicTerm for a in head.atom.symbol.arguments)
    )


def ground_atoms(path) -> list[tuple]:
    ctl = clingo.Control(["--warn=none"])
    ctl.load(str(path))
    ctl.ground([("base", [])])
    return [
        (s.symbol.name, *(a.number if a.type == clingo.SymbolType.Number else symbol_name(a) for a in s.symbol.arguments))
        for s in ctl.symbolic_atoms
    ]


def test_asp_hostile_names_add_no_rule_and_come_back_intact(named_runs, tmp_path):
    [(plain_kb, plain), (hostile_kb, hostile)], names = export_both(named_runs, tmp_path, "asp", measurements=True)
    statements = asp_statements(hostile)
    # every statement is a ground fact: an atom of constants, no body
    assert all(is_ground_fact(s) for s in statements)
    assert len(statements) == len(asp_statements(plain)) == len(hostile.read_text(encoding="utf-8").splitlines()) - 1
    plain_atoms = ground_atoms(plain)
    hostile_atoms = ground_atoms(hostile)
    assert Counter(a[0] for a in hostile_atoms) == Counter(a[0] for a in plain_atoms)
    # swapping names in the plain atoms gives exactly the hostile atoms
    swapped = sorted((a[0], *(names.get(x, x) if isinstance(x, str) else x for x in a[1:])) for a in plain_atoms)
    assert swapped == sorted(hostile_atoms)
    decoded = {a[1] for a in hostile_atoms if a[0] in ("class", "instance")}
    assert decoded == set(names.values())
    assert set(hostile_kb.holds) | set(hostile_kb.classes) == decoded


def _swap_iri(iri: URIRef, ns: DataNamespace, names: dict[str, str]) -> URIRef:
    for kind, namespace in ns.namespaces.items():
        if str(iri).startswith(str(namespace)):
            parts = [unescape(p) for p in str(iri)[len(namespace) :].split("/")]
            return ns._iri(kind, *(names.get(p, p) for p in parts))
    return iri


def swapped_graph(g: Graph, names: dict[str, str]) -> Graph:
    ns = DataNamespace(BASE)
    out = Graph()
    for triple in g:
        out.add(tuple(
            _swap_iri(t, ns, names) if isinstance(t, URIRef)
            else Literal(names[str(t)]) if isinstance(t, Literal) and t.datatype is None and str(t) in names
            else t
            for t in triple
        ))
    return out


# Aligned: the trait IRIs hold names too; Turtle (the streaming writer's prefixed names)
# and RDF/XML (XML's rules for names) are where an unescaped one would break.
@pytest.mark.parametrize("fmt, align", [(fmt, "none") for fmt in sorted(FORMATS)] + [("ttl", "soma"), ("owl", "soma")])
def test_rdf_hostile_names_parse_intact_with_no_extra_triple(named_runs, tmp_path, fmt, align):
    [(_, plain), (hostile_kb, hostile)], names = export_both(named_runs, tmp_path, fmt, measurements=True, fuzzy=True, align=align)
    p = Graph().parse(plain, format=PARSER[fmt])
    h = Graph().parse(hostile, format=PARSER[fmt])
    assert len(h) == len(p)
    assert isomorphic(swapped_graph(p, names), h)
    ns = DataNamespace(BASE)
    for name in hostile_kb.holds:
        assert h.value(ns.instance(name), RDFS.label) == Literal(name)
    for term_ in {t for triple in h for t in triple if isinstance(t, URIRef)}:
        assert not FORBIDDEN_IN_IRI & set(str(term_)), term_


def test_owlready2_reads_hostile_names_from_rdf_xml(named_runs, tmp_path):
    [_, (hostile_kb, hostile)], names = export_both(named_runs, tmp_path, "owl")
    world = owlready2.World()
    world.get_ontology(f"file://{hostile}").load()
    ns = DataNamespace(BASE)
    for name in hostile_kb.holds:
        individual = world[str(ns.instance(name))]
        assert individual is not None and individual.label == [name]


def test_names_rdf_xml_cannot_carry_are_refused_and_other_formats_take_them(tmp_path):
    values = generate_values(["cls"], instances=3, repetitions=1, seed=5)
    class_of = {i: "cls" for i, _ in next(iter(values.values()))}
    rename = {"cls": "bell\x07class", "cls_1": "carriage\rreturn", "cls_2": "nul\x00name", "cls_3": "plain"}
    run = tmp_path / "run"
    store_values(run, values, class_of, rename, KnowledgeConfig(k_default=2, n_init=2))
    with Store(run) as store:
        source = ExportSource(store)
        with pytest.raises(RocsError, match="RDF/XML"):
            EXPORTERS["owl"].export(source, tmp_path / "kb.owl", ExportOptions())
        assert not (tmp_path / "kb.owl").exists()
        with pytest.raises(RocsError, match="NUL"):
            EXPORTERS["asp"].export(source, tmp_path / "kb.lp", ExportOptions())
        for fmt in ("ttl", "nt", "jsonld"):
            out = tmp_path / f"kb.{fmt}"
            EXPORTERS[fmt].export(source, out, ExportOptions())
            g = Graph().parse(out, format=PARSER[fmt])
            labels = {str(o) for o in g.objects(None, RDFS.label)}
            assert set(rename.values()) <= labels


# Any Unicode text except lone surrogates (which have no UTF-8 form and cannot be stored).
names_st = st.text(st.characters(exclude_categories=("Cs",)), min_size=1, max_size=12)


@settings(max_examples=300, deadline=None)
@given(names_st)
def test_any_name_round_trips_through_a_clingo_term(name):
    if "\x00" in name:
        with pytest.raises(RocsError):
            term(name)
        return
    ctl = clingo.Control(["--warn=none"])
    ctl.add("base", [], f"p({term(name)}).")
    ctl.ground([("base", [])])
    atoms = [s.symbol for s in ctl.symbolic_atoms]
    assert len(atoms) == 1 and len(atoms[0].arguments) == 1
    assert symbol_name(atoms[0].arguments[0]) == name


@settings(max_examples=300, deadline=None)
@given(names_st, names_st)
def test_any_name_escapes_to_a_valid_iri_segment_injectively(a, b):
    assert unescape(escape(a)) == a
    assert not FORBIDDEN_IN_IRI & set(escape(a))
    assert "/" not in escape(a) and "#" not in escape(a)
    assert (escape(a) == escape(b)) == (a == b)


@settings(max_examples=120, deadline=None)
@given(names_st)
def test_any_name_round_trips_through_every_rdf_format(name):
    ns = DataNamespace(BASE)
    g = Graph()
    g.add((ns.instance(name), RDFS.label, Literal(name)))
    for fmt in sorted(FORMATS):
        try:
            data = serialize(g, fmt)
        except RocsError:
            assert fmt == "owl"  # only XML has characters it cannot carry
            continue
        back = Graph().parse(data=data.decode("utf-8"), format=PARSER[fmt])
        assert len(back) == 1
        ((s, _, o),) = back
        assert ns.name_of(s, "instance") == name and str(o) == name, fmt
