"""`rocs serve` as a real process on uvicorn: the pinned interface over TCP, the
loopback default, and the token kept off the command line."""

from __future__ import annotations

import json

import httpx
from typer.testing import CliRunner

from rocs.cli import app as cli

from rocs_testing import DEFAULT_CONFIG
from server_process import TOKEN


def test_substitute_over_http_is_the_cli_json(served_real, real_run):
    _, base = served_real
    response = httpx.post(f"{base}/substitute", json={"missing": "tray", "available": ["plate", "book"], "task": None})
    cli_run = CliRunner().invoke(cli, ["substitute", str(real_run), "-m", "tray", "-a", "plate,book", "--json", "--config", str(DEFAULT_CONFIG)])
    assert response.status_code == 200 and response.json() == json.loads(cli_run.output)
    assert httpx.get(f"{base}/health").status_code == 200
    assert "server" not in response.headers  # no software banner


def test_a_vocabulary_task_over_http_is_the_cli_json(served_real, real_run):
    _, base = served_real
    body = {"missing": "cup", "available": ["bowl", "plate", "to_go_cup"], "task": "hold_liquid"}
    response = httpx.post(f"{base}/substitute", json=body)
    cli_run = CliRunner().invoke(cli, ["substitute", str(real_run), "-m", "cup", "-a", "bowl,plate,to_go_cup", "--task", "hold_liquid", "--json", "--config", str(DEFAULT_CONFIG)])
    assert cli_run.exit_code == 0, cli_run.output
    assert response.status_code == 200 and response.json() == json.loads(cli_run.output)


def test_listens_on_loopback_only(served_real):
    proc, base = served_real
    port = int(base.rsplit(":", 1)[1])
    with open("/proc/net/tcp", encoding="ascii") as table:
        listening = [line.split()[1] for line in table.readlines()[1:] if line.split()[3] == "0A"]
    ours = [addr for addr in listening if int(addr.split(":")[1], 16) == port]
    assert ours == ["0100007F:%04X" % port]  # 127.0.0.1, not 0.0.0.0


def test_sparql_over_http(served_real):
    _, base = served_real
    response = httpx.post(f"{base}/sparql", data={"query": "ASK { ?s ?p ?o }"}, headers={"Accept": "application/sparql-results+json"})
    assert response.json() == {"head": {}, "boolean": True}


def test_token_from_the_environment_enables_rebuild_and_stays_off_the_command_line(served_real):
    proc, base = served_real
    with open(f"/proc/{proc.pid}/cmdline", "rb") as cmdline:
        assert TOKEN.encode() not in cmdline.read()
    assert httpx.post(f"{base}/rebuild", headers={"Authorization": "Bearer wrong"}).status_code == 401
    before = httpx.get(f"{base}/health").json()["build_id"]
    rebuilt = httpx.post(f"{base}/rebuild", headers={"Authorization": f"Bearer {TOKEN}"}, timeout=60)
    assert rebuilt.status_code == 200 and rebuilt.json()["build_id"] != before
    assert httpx.get(f"{base}/health").json()["build_id"] == rebuilt.json()["build_id"]
