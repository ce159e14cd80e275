"""The HTTP application over the real KB, through FastAPI's TestClient (the real app, real
workers): the pinned interface, SPARQL 1.1 Protocol, and every secure default."""

from __future__ import annotations

import io
import json
import shutil
import time
import zipfile

import pytest
from fastapi.testclient import TestClient
from typer.testing import CliRunner

from kb_exporters.sparql import CLASSES_WITH_QUALITY, INSTANCE_QUALITIES
from rocs.cli import app as cli
from rocs.config import load_config
from rocs.core.errors import RocsError
from rocs.server.app import create_app
from rocs.server.state import ServeSettings
from rocs.server.workers import Limits

from rocs_testing import DEFAULT_CONFIG

TOKEN = "s3cret-token-for-the-tests-0123456789"
runner = CliRunner()


def _wait_ready(client: TestClient, timeout: float = 120.0) -> None:
    deadline = time.monotonic() + timeout
    while client.get("/ready").status_code != 200:
        assert time.monotonic() < deadline, "query workers not ready"
        time.sleep(0.1)


@pytest.fixture(scope="module")
def client(real_run):
    settings = ServeSettings(real_run, load_config(DEFAULT_CONFIG), limits=Limits(time_limit=2.0, max_rows=500), workers=1, reload_interval=0)
    with TestClient(create_app(settings), raise_server_exceptions=False) as c:
        _wait_ready(c)
        yield c


def _cli_substitute(run_dir, missing, available, task=None) -> dict:
    args = ["substitute", str(run_dir), "-m", missing, "-a", ",".join(available), "--json", "--config", str(DEFAULT_CONFIG)]
    result = runner.invoke(cli, args + (["--task", task] if task else []))
    assert result.exit_code == 0, result.output
    return json.loads(result.output)


@pytest.mark.parametrize("missing, available, task", [("tray", ["plate", "book"], None), ("tray", ["plate", "book", "ball"], "serve"), ("tray", ["ball", "cup"], None)])
def test_substitute_answers_the_cli_json(client, real_run, missing, available, task):
    response = client.post("/substitute", json={"missing": missing, "available": available, "task": task})
    assert response.status_code == 200
    assert response.json() == _cli_substitute(real_run, missing, available, task)


def test_substitutions_are_prepared_in_the_server_process(client):
    state = client.app.state.rocs
    # /ready waited for every class's task-less program; no worker process answers them
    assert all(state.handle.substitution.is_prepared(c) for c in state.handle.kb.classes)
    assert state.substitution_pool is None or state.substitution_pool not in state.pools
    assert not state.handle.substitution.is_prepared("cup", "hold_liquid")
    assert state.handle.substitution.time_limit == 2.0  # the server's --time-limit bounds each solve
    body = {"missing": "cup", "available": ["bowl", "plate", "to_go_cup"], "task": "hold_liquid"}
    first = client.post("/substitute", json=body)
    assert state.handle.substitution.is_prepared("cup", "hold_liquid")  # ground at its first question
    assert first.json() == client.post("/substitute", json=body).json() == _cli_substitute(state.handle.location, "cup", body["available"], "hold_liquid")


def test_a_kb_too_large_to_prepare_is_answered_by_the_substitution_workers(real_run, monkeypatch):
    monkeypatch.setattr("reasoning.prepared.MAX_OBJECTS", 10)
    settings = ServeSettings(real_run, load_config(DEFAULT_CONFIG), workers=0, substitution_workers=1, reload_interval=0)
    with TestClient(create_app(settings), raise_server_exceptions=False) as c:
        _wait_ready(c)
        state = c.app.state.rocs
        assert not state.handle.substitution.applies and state.substitution_pool in state.pools
        response = c.post("/substitute", json={"missing": "tray", "available": ["plate", "book", "ball_1"]})
        assert response.status_code == 200
        assert response.json() == _cli_substitute(real_run, "tray", ["plate", "book", "ball_1"])
        assert not state.handle.substitution.is_prepared("tray")


def test_health_ready_and_read_endpoints(client):
    assert client.get("/health").json()["status"] == "ok"
    assert client.get("/ready").json()["build_id"] == client.get("/api/kb").json()["build_id"]
    assert {c["name"] for c in client.get("/api/classes").json()} >= {"cup", "tray", "plate"}
    cup = client.get("/api/classes/cup").json()
    assert len(cup["instances"]) == 10
    assert client.get("/api/instances", params={"class": "cup"}).json() == cup["instances"]
    assert len(client.get("/api/qualities", params={"property": "size"}).json()) == 4
    assert all(m["class_name"] == "plate" for m in client.get("/api/memberships", params={"class": "plate"}).json())
    cup_1 = client.get("/api/instances/cup_1").json()
    assert cup_1["class_name"] == "cup" and len({m["repetition"] for m in cup_1["measurements"]}) == 10


def test_query_runs_a_program_with_the_kb_facts(client):
    program = "above(C,M) :- membership(C,hollowness_3,M), M >= 450.\n#show above/2."
    body = client.post("/query", json={"program": program}).json()
    assert [a["atom"] for a in body["answer_sets"][0]] == ["above(bowl,500)", "above(cup,500)", "above(to_go_cup,500)"]
    consts = client.post("/query", json={"program": "#const q=hollowness_3.\n#const t=450.\nabove(C,M) :- membership(C,q,M), M >= t.\n#show above/2.", "consts": {"t": "900"}}).json()
    assert [a["atom"] for a in consts["answer_sets"][0]] == []


def test_query_grounding_blow_up_is_stopped_and_the_worker_replaced(client):
    start = time.perf_counter()
    response = client.post("/query", json={"program": "p(X) :- X = 1..2000000000.\n#show p/1."})
    assert response.status_code in (400, 504), response.text  # out of time, or of the memory bound
    assert time.perf_counter() - start < 15
    assert "error" in response.json()
    _wait_ready(client)
    again = client.post("/query", json={"program": "ok.\n#show ok/0."})
    assert again.status_code == 200 and again.json()["answer_sets"] == [[{"atom": "ok", "predicate": "ok", "args": []}]]


def test_query_search_is_bounded_in_time(client):
    program = "p(1..13). h(1..12). 1 { in(P,H) : h(H) } 1 :- p(P). :- in(P,H), in(Q,H), P < Q."
    start = time.perf_counter()
    response = client.post("/query", json={"program": program})
    assert response.status_code in (400, 504) and "time limit" in response.json()["error"]
    assert time.perf_counter() - start < 10


def test_query_answer_sets_are_capped(client):
    response = client.post("/query", json={"program": "{ a(1..12) }.\n#show a/1."})
    body = response.json()
    assert body["count"] == 100 and body["exhausted"] is False


def test_sparql_get_and_both_posts_answer_json(client):
    expected = [("cup", "0.9"), ("to_go_cup", "0.9")]
    for response in (
        client.get("/sparql", params={"query": CLASSES_WITH_QUALITY}),
        client.post("/sparql", data={"query": CLASSES_WITH_QUALITY}),
        client.post("/sparql", content=CLASSES_WITH_QUALITY.encode(), headers={"Content-Type": "application/sparql-query"}),
    ):
        assert response.status_code == 200 and response.headers["content-type"] == "application/sparql-results+json"
        rows = response.json()["results"]["bindings"]
        assert [(r["class"]["value"], r["proportion"]["value"]) for r in rows] == expected


def test_sparql_csv_by_accept(client):
    response = client.get("/sparql", params={"query": INSTANCE_QUALITIES}, headers={"Accept": "text/csv"})
    assert response.headers["content-type"].startswith("text/csv")
    lines = response.text.split("\r\n")
    assert lines[0] == "property,quality" and "containment,containment_3" in lines


def test_sparql_refuses_updates_service_and_large_results(client):
    update = client.post("/sparql", data={"update": "INSERT DATA { <urn:a> <urn:b> <urn:c> }"})
    assert update.status_code == 400 and "read-only" in update.json()["error"]
    as_query = client.post("/sparql", content=b"DROP ALL", headers={"Content-Type": "application/sparql-query"})
    assert as_query.status_code == 400 and "update" in as_query.json()["error"]
    service = client.get("/sparql", params={"query": "SELECT * WHERE { SERVICE <http://127.0.0.1:9/sparql> { ?s ?p ?o } }"})
    assert service.status_code == 400 and "SERVICE" in service.json()["error"]
    large = client.get("/sparql", params={"query": "SELECT * WHERE { ?s ?p ?o }"})
    assert large.status_code == 400 and "more than 500 rows" in large.json()["error"]
    syntax = client.get("/sparql", params={"query": "SELECT WHERE"})
    assert syntax.status_code == 400 and "not a valid SPARQL" in syntax.json()["error"]


def test_sparql_is_bounded_in_time(client):
    # A cross product of every triple with itself, four times over: far beyond 2 s.
    query = "SELECT (COUNT(*) AS ?n) WHERE { ?a ?b ?c . ?d ?e ?f . ?g ?h ?i . ?j ?k ?l }"
    start = time.perf_counter()
    response = client.get("/sparql", params={"query": query})
    assert response.status_code == 504 and "time limit" in response.json()["error"]
    assert time.perf_counter() - start < 10
    _wait_ready(client)


def test_request_bodies_are_bounded(client):
    big = {"missing": "tray", "available": ["plate"] * 20000}
    response = client.post("/substitute", content=json.dumps(big).encode(), headers={"Content-Type": "application/json"})
    assert response.status_code == 413 and "larger than" in response.json()["error"]

    def chunks():  # no Content-Length: counted as it arrives
        for _ in range(100):
            yield b"x" * 1024

    chunked = client.post("/sparql", content=chunks(), headers={"Content-Type": "application/sparql-query"})
    assert chunked.status_code == 413


def test_errors_are_json_without_tracebacks(client):
    for response, status in (
        (client.get("/api/classes/spoon"), 404),
        (client.get("/no/such/page"), 404),
        (client.post("/substitute", content=b"{not json", headers={"Content-Type": "application/json"}), 422),
        (client.post("/substitute", json={"missing": "tray", "available": ["plate", "spoon"]}), 400),
        (client.post("/substitute", json={"missing": "tray", "available": ["plate"], "extra": 1}), 422),
        (client.get("/exports/pdf"), 404),
    ):
        assert response.status_code == status
        assert response.headers["content-type"] == "application/json" and "error" in response.json()
        assert "Traceback" not in response.text and 'File "' not in response.text


def test_an_internal_error_is_json_without_a_traceback(real_run):
    settings = ServeSettings(real_run, load_config(DEFAULT_CONFIG), workers=0, reload_interval=0)
    application = create_app(settings)

    @application.get("/boom")
    def boom():
        raise ValueError("secret internal detail")

    with TestClient(application, raise_server_exceptions=False) as c:
        response = c.get("/boom")
    assert response.status_code == 500 and response.json() == {"error": "internal server error"}


def test_no_writing_endpoint_without_a_token(client):
    assert client.post("/rebuild").status_code in (404, 405)
    assert "/rebuild" not in client.get("/openapi.json").json()["paths"]


def test_rebuild_needs_the_token_and_the_kb_is_reloaded(real_run, tmp_path):
    run = tmp_path / "run"
    shutil.copytree(real_run, run)
    settings = ServeSettings(run, load_config(DEFAULT_CONFIG), token=TOKEN, workers=0, reload_interval=0)
    with TestClient(create_app(settings), raise_server_exceptions=False) as c:
        before = c.get("/health").json()["build_id"]
        assert c.post("/rebuild").status_code == 401
        assert c.post("/rebuild", headers={"Authorization": "Bearer " + TOKEN[:-1] + "x"}).status_code == 401
        assert c.post("/rebuild", headers={"Authorization": "Basic " + TOKEN}).status_code == 401
        done = c.post("/rebuild", headers={"Authorization": "Bearer " + TOKEN})
        assert done.status_code == 200
        after = c.get("/health").json()["build_id"]
    assert after == done.json()["build_id"] != before


def test_a_rebuild_in_the_store_is_picked_up(real_run, tmp_path):
    from rocs.knowledge import build_kb
    from rocs.store import Store

    run = tmp_path / "run"
    shutil.copytree(real_run, run)
    cfg = load_config(DEFAULT_CONFIG)
    settings = ServeSettings(run, cfg, workers=0, reload_interval=0.2)
    with TestClient(create_app(settings)) as c:
        before = c.get("/health").json()["build_id"]
        assert len(c.get("/api/qualities", params={"property": "size"}).json()) == 4
        with Store(run) as store:
            build_kb(store, cfg.knowledge, k=3, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
        deadline = time.monotonic() + 20
        while c.get("/health").json()["build_id"] == before:
            assert time.monotonic() < deadline, "the rebuilt KB was not loaded"
            time.sleep(0.1)
        assert len(c.get("/api/qualities", params={"property": "size"}).json()) == 3


def test_exports_download_the_cli_bytes(client, real_run, tmp_path):
    out = tmp_path / "kb.nt"
    assert runner.invoke(cli, ["export", "nt", str(real_run), "-o", str(out), "--config", str(DEFAULT_CONFIG)]).exit_code == 0
    response = client.get("/exports/nt")
    assert response.content == out.read_bytes()
    assert response.headers["content-disposition"] == 'attachment; filename="kb.nt"'
    archive = zipfile.ZipFile(io.BytesIO(client.get("/exports/rocs-json").content))
    assert "rocs-json/object_concept_knowledge.json" in archive.namelist()


def test_docs_are_served_without_a_cdn(client):
    page = client.get("/docs").text
    assert "/static/swagger/swagger-ui-bundle.js" in page and "https://" not in page and "http://" not in page
    assert client.get("/static/swagger/swagger-ui-bundle.js").status_code == 200
    assert client.get("/static/swagger/swagger-ui.css").status_code == 200
    assert "/substitute" in client.get("/openapi.json").json()["paths"]


def test_browser_pages_render(client):
    overview = client.get("/").text
    assert 'id="heat-physical"' in overview and 'id="heat-functional"' in overview and "https://" not in overview.split("<main>")[0]
    assert "/browse/class/cup" in overview
    assert "cup_1" in client.get("/browse/class/cup").text
    instance = client.get("/browse/instance/cup_1").text
    assert "Measurements per repetition" in instance and "r10" in instance
    ranking = client.get("/browse/substitute", params={"missing": "tray", "available": "plate, book, ball"}).text
    assert '<strong id="substitute">book</strong>' in ranking and "containment_0 2000" in ranking
    task = client.get("/browse/substitute", params={"missing": "cup", "available": "bowl, plate, to_go_cup", "task": "hold_liquid"}).text
    assert 'id="requirements"' in task and "hollowness &gt;= 0.5" in task and "✓ hollowness &gt;= 0.5" in task
    sparql = client.get("/browse/sparql").text
    assert "containment_3" in sparql  # the README's first query, preloaded
    answered = client.get("/browse/sparql", params={"query": CLASSES_WITH_QUALITY}).text
    assert "<td>to_go_cup</td>" in answered
    assert client.get("/browse/class/spoon").status_code == 404


def test_previews_are_shown_and_only_listed_files_served(real_run, tmp_path):
    import cv2
    import numpy as np

    run = tmp_path / "run"
    shutil.copytree(real_run, run)
    (run / "preview").mkdir()
    image = np.zeros((24, 32, 3), dtype=np.uint8)
    image[:, :16] = (40, 120, 220)
    # the names `rocs acquire --preview` writes; cup_10's must not show on cup_1's page
    for name in ("cup_1_r1_side_rgb.png", "cup_1_r2_top_depth.png", "cup_10_r1_side_rgb.png"):
        cv2.imwrite(str(run / "preview" / name), image)
    settings = ServeSettings(run, load_config(DEFAULT_CONFIG), workers=0, reload_interval=0)
    with TestClient(create_app(settings)) as c:
        page = c.get("/browse/instance/cup_1").text
        assert "/browse/preview/cup_1/cup_1_r1_side_rgb.png" in page and "cup_10_r1" not in page
        png = c.get("/browse/preview/cup_1/cup_1_r2_top_depth.png")
        assert png.headers["content-type"] == "image/png" and png.content == (run / "preview" / "cup_1_r2_top_depth.png").read_bytes()
        assert c.get("/browse/preview/cup_1/cup_10_r1_side_rgb.png").status_code == 404
        assert c.get("/browse/preview/cup_1/..%2Fstore.sqlite").status_code == 404
        assert c.get("/api/instances/cup_1").json()["previews"] == ["cup_1_r1_side_rgb.png", "cup_1_r2_top_depth.png"]


def test_the_token_comes_from_a_file_or_the_environment(tmp_path, monkeypatch):
    from rocs.cli.serve import TOKEN_ENV, read_token

    monkeypatch.delenv(TOKEN_ENV, raising=False)
    assert read_token(None) is None
    path = tmp_path / "token"
    path.write_text(TOKEN + "\n")
    assert read_token(path) == TOKEN
    monkeypatch.setenv(TOKEN_ENV, "from-the-environment-0123456789")
    assert read_token(None) == "from-the-environment-0123456789"
    path.write_text("short")
    with pytest.raises(RocsError, match="shorter than 16"):
        read_token(path)
    with pytest.raises(RocsError, match="cannot read"):
        read_token(tmp_path / "missing")
