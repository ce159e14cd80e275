"""The README's SPARQL examples (:mod:`kb_exporters.sparql`), run on exports of the real
RoCS knowledge base and of generated ones, against answers computed from the store."""

from __future__ import annotations

from decimal import Decimal

import pytest
from rdflib import Graph

from kb_exporters import EXPORTERS, ExportOptions, ExportSource
from kb_exporters.sparql import CLASSES_WITH_QUALITY, INSTANCE_QUALITIES, with_value
from rocs.store import Store


pytestmark = pytest.mark.filterwarnings("ignore:ConjunctiveGraph is deprecated:DeprecationWarning")


def exported(run, path, fmt="ttl", **options):
    with Store(run) as store:
        source = ExportSource(store)
        EXPORTERS[fmt].export(source, path, ExportOptions(**options))
        kb = source.kb
    return kb, Graph().parse(path, format={"ttl": "turtle", "jsonld": "json-ld", "owl": "xml", "nt": "nt"}[fmt])


def classes_with(kb, quality):
    rows = [(cls, qs[quality].proportion) for cls, qs in kb.memberships.items() if quality in qs and qs[quality].proportion >= 0.5]
    return sorted(rows, key=lambda r: (-r[1], r[0]))


def answer(g, query):
    return [tuple(v.toPython() if not isinstance(v.toPython(), Decimal) else float(v.toPython()) for v in row) for row in g.query(query)]


@pytest.fixture(scope="module")
def real_export(real_run, tmp_path_factory):
    return exported(real_run, tmp_path_factory.mktemp("real") / "kb.ttl", fuzzy=True)


def test_readme_query_classes_holding_a_quality_on_the_real_kb(real_export):
    kb, g = real_export
    got = answer(g, CLASSES_WITH_QUALITY)
    assert got == classes_with(kb, "containment_3")
    # the real data: deep, tall containers are the cups
    assert [cls for cls, _ in got] == ["cup", "to_go_cup"]


def test_readme_query_qualities_of_an_instance_on_the_real_kb(real_export):
    kb, g = real_export
    got = answer(g, INSTANCE_QUALITIES)
    assert got == sorted(kb.holds["cup_1"].items())
    assert len(got) == 10


def test_the_queries_answer_alike_on_every_quality_and_instance_of_a_generated_kb(generated_run, tmp_path):
    # JSON-LD here, Turtle above: the answers do not depend on the format read
    kb, g = exported(generated_run, tmp_path / "kb.jsonld", "jsonld")
    for quality in kb.qualities:
        assert answer(g, with_value(CLASSES_WITH_QUALITY, "qualityLabel", quality)) == classes_with(kb, quality)
    for instance in kb.holds:
        assert answer(g, with_value(INSTANCE_QUALITIES, "instanceLabel", instance)) == sorted(kb.holds[instance].items())


def test_the_queries_find_hostile_names_by_their_exact_text(named_runs, tmp_path):
    _, hostile_run, names = named_runs
    kb, g = exported(hostile_run, tmp_path / "kb.ttl")
    for instance in kb.holds:
        assert answer(g, with_value(INSTANCE_QUALITIES, "instanceLabel", instance)) == sorted(kb.holds[instance].items())
    # the quality most classes hold: hostile class names come back as they were stored
    quality = max(kb.qualities, key=lambda q: len(classes_with(kb, q)))
    got = answer(g, with_value(CLASSES_WITH_QUALITY, "qualityLabel", quality))
    assert got == classes_with(kb, quality) and {cls for cls, _ in got} <= set(names.values()) and got
