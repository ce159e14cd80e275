"""The absolute-scale extensions in the exports, and a KB without them exported as before."""

from __future__ import annotations

from rdflib import RDFS, Literal

from kb_exporters.asp import facts
from kb_exporters.owl import build_graph
from rocs.knowledge import KnowledgeBase, Membership, Quality, load_kb
from rocs.store import Store


def _kb() -> KnowledgeBase:
    qualities = {
        "capacity_0": Quality("capacity_0", "capacity", 0, (0.0,)),
        "capacity_1": Quality("capacity_1", "capacity", 1, (320.5,)),
        "hollowness_0": Quality("hollowness_0", "hollowness", 0, (0.1,)),
    }
    holds = {"cup_1": {"capacity": "capacity_1", "hollowness": "hollowness_0"}}
    memberships = {"cup": {q: Membership("cup", q, 1.0, 1, 1) for q in ("capacity_1", "hollowness_0")}}
    return KnowledgeBase({"cup_1": "cup"}, qualities, holds, memberships)


def test_asp_facts_mark_absolute_properties_apart_from_physical_ones():
    text = facts(_kb())
    assert "absolute(capacity)." in text and "physical(capacity)." not in text
    assert "quality(capacity_1,capacity)." in text and "holds(cup_1,capacity_1)." in text
    assert "physical(hollowness)." in text


def test_rdf_says_an_absolute_property_is_an_extension_and_its_unit():
    graph = build_graph(_kb(), "https://example.org/kb#")
    comments = [str(o) for o in graph.objects(None, RDFS.comment)]
    assert any("RoCS extension" in c and "unit ml" in c for c in comments)
    assert (None, RDFS.label, Literal("capacity_1")) in graph


def test_the_real_kb_has_no_absolute_properties(real_run):
    with Store(real_run) as store:
        kb = load_kb(store)
    assert len(kb.properties) == 10
    assert "absolute(" not in facts(kb)
