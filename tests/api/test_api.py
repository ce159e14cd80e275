"""The Python API on the real KB: the same answers as the CLI, typed, and bounded."""

from __future__ import annotations

import json
import time

import pytest
from typer.testing import CliRunner

from kb_exporters.sparql import CLASSES_WITH_QUALITY, INSTANCE_QUALITIES
from rocs import api
from rocs.cli import app
from rocs.api import MembershipInfo, QualityInfo
from rocs.core.errors import RocsError
from rocs.knowledge import Membership, Quality
from rocs.sparql_engine import check_read_only

from rocs_testing import DEFAULT_CONFIG, ROOT

runner = CliRunner()


@pytest.fixture(scope="module")
def kb(real_run):
    with api.open(real_run, config=DEFAULT_CONFIG) as handle:
        yield handle


def _cli_json(*args) -> dict:
    result = runner.invoke(app, [*args, "--json"])
    assert result.exit_code == 0, result.output
    return json.loads(result.output)


@pytest.mark.parametrize("missing, available, task", [("tray", ["plate", "book", "ball"], None), ("tray", ["plate", "book_3", "ball"], "serve"), ("cup", ["to_go_cup", "bowl", "sponge_2"], None)])
def test_substitute_is_the_cli_json(kb, real_run, missing, available, task):
    answer = kb.substitute(missing, available, task=task)
    cli = _cli_json("substitute", str(real_run), "-m", missing, "-a", ",".join(available), *(["--task", task] if task else []), "--config", str(DEFAULT_CONFIG))
    assert answer.to_json() == cli
    assert answer.substitute == cli["substitute"]


def test_query_is_the_cli_json(kb, real_run):
    program = ROOT / "reasoning" / "queries" / "can_contain.lp"
    answer = kb.query(program, available=["plate", "book", "cup", "sponge_2", "to_go_cup"])
    cli = _cli_json("query", str(real_run), str(program), "-a", "plate,book,cup,sponge_2,to_go_cup")
    assert answer.to_json() == cli
    assert [a["atom"] for a in cli["answer_sets"][0]] == ["can_contain(cup,900)", "can_contain(plate,1000)", "can_contain(to_go_cup,900)"]


def test_query_time_limit_stops_the_search(kb):
    # Pigeonhole, 13 pigeons in 12 holes: unsatisfiable, and clasp needs far longer than
    # the limit to prove it by search.
    program = "p(1..13). h(1..12). 1 { in(P,H) : h(H) } 1 :- p(P). :- in(P,H), in(Q,H), P < Q."
    start = time.perf_counter()
    with pytest.raises(RocsError, match="time limit of 0.5 s"):
        kb.query(program, time_limit=0.5)
    assert time.perf_counter() - start < 5


def test_reading_classes_qualities_memberships_instances(kb):
    classes = {c.name: c.instances for c in kb.classes()}
    assert len(classes) == 11 and classes["cup"] == 10
    cup = kb.class_info("cup")
    assert len(cup.instances) == 10 and "cup_1" in cup.instances
    total = {}
    for m in cup.memberships:
        total[m.property] = total.get(m.property, 0) + m.count
        assert m.proportion == pytest.approx(m.count / m.class_size)
    assert set(total.values()) == {10}  # every instance holds one quality per property
    hollowness = kb.qualities("hollowness")
    assert [q.label for q in hollowness] == [f"hollowness_{i}" for i in range(4)] and hollowness[0].dimensions == ("hollowness",)
    assert cup.to_json()["memberships"][0]["class_name"] == "cup"


def test_quality_and_membership_rows_are_the_kbs_own_extended(kb):
    quality = kb.qualities("size")[0]
    assert isinstance(quality, Quality) and quality == QualityInfo.of(kb.kb.qualities["size_0"])
    assert list(quality.to_json()) == ["label", "property", "index", "dimensions", "centroid"]
    membership = kb.memberships("cup")[0]
    assert isinstance(membership, Membership)
    assert membership == MembershipInfo.of(kb.kb.memberships["cup"][membership.quality], membership.property)
    assert list(membership.to_json()) == ["class_name", "quality", "property", "proportion", "count", "class_size"]
    # nested rows keep their order too
    assert list(kb.class_info("cup").to_json()["memberships"][0]) == list(membership.to_json())


def test_instance_has_measurements_per_repetition_and_provenance(kb):
    info = kb.instance("cup_1")
    assert info.class_name == "cup" and info.qualities == kb.kb.holds["cup_1"]
    assert sorted({m.repetition for m in info.measurements}) == list(range(1, 11))
    assert {o.backend for o in info.observations} and all(o.run_id for o in info.observations)
    heights = [m.value for m in info.measurements if (m.property, m.dimension) == ("size", "height")]
    assert len(heights) == 10
    assert json.loads(json.dumps(info.to_json()))["name"] == "cup_1"


def test_unknown_names_are_not_found(kb):
    for call in (lambda: kb.class_info("spoon"), lambda: kb.instance("cup_11"), lambda: kb.export("pdf"), lambda: kb.preview("cup_1", "../store.sqlite")):
        with pytest.raises(api.NotFound):
            call()


def test_sparql_answers_the_readme_queries(kb):
    rows = kb.sparql(CLASSES_WITH_QUALITY).to_json()["results"]["bindings"]
    assert [(r["class"]["value"], r["proportion"]["value"]) for r in rows] == [("cup", "0.9"), ("to_go_cup", "0.9")]
    result = kb.sparql(INSTANCE_QUALITIES)
    assert result.variables == ("property", "quality")
    assert {b["property"]["value"]: b["quality"]["value"] for b in result.bindings} == kb.kb.holds["cup_1"]
    assert result.to_csv().splitlines()[0] == "property,quality"
    assert kb.sparql("ASK { ?s a <https://rocs.example.org/vocab#Membership> }").to_json() == {"head": {}, "boolean": True}


def test_sparql_result_size_is_bounded(kb):
    with pytest.raises(RocsError, match="more than 50 rows"):
        kb.sparql("SELECT * WHERE { ?s ?p ?o }", max_rows=50)


@pytest.mark.parametrize("query", [
    "INSERT DATA { <urn:a> <urn:b> <urn:c> }",
    "DELETE WHERE { ?s ?p ?o }",
    "LOAD <http://127.0.0.1:1/x.ttl>",
    "SELECT * WHERE { SERVICE <http://127.0.0.1:1/sparql> { ?s ?p ?o } }",
    "select * where { service silent <http://127.0.0.1:1/sparql> { ?s ?p ?o } }",
])
def test_updates_and_service_are_refused(query):
    with pytest.raises(RocsError, match="SERVICE is not allowed|is an update"):
        check_read_only(query)


def test_keywords_inside_strings_iris_and_names_are_not_refused():
    check_read_only('PREFIX x: <urn:delete#> SELECT ?service WHERE { ?service x:insert "SERVICE, DROP" . ?s <urn:load> ?o } # delete')


def test_export_is_the_cli_export(kb, real_run, tmp_path):
    out = tmp_path / "kb.ttl"
    runner.invoke(app, ["export", "ttl", str(real_run), "-o", str(out), "--config", str(DEFAULT_CONFIG)])
    made = kb.export("ttl")
    assert made.filename == "kb.ttl" and made.media_type.startswith("text/turtle")
    assert made.data == out.read_bytes()
    assert kb.export("rocs-json").filename == "rocs-json.zip"


def test_open_refuses_a_store_without_knowledge(tmp_path):
    from rocs.store import Store

    Store(tmp_path, create=True).close()
    with pytest.raises(RocsError, match="no knowledge base yet"):
        api.open(tmp_path)
