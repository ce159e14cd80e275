"""Fixtures of the server tests."""

from __future__ import annotations

import shutil

import pytest

from server_process import TOKEN, start_server, stop_server


@pytest.fixture(scope="session")
def served_real(real_run, tmp_path_factory):
    """``rocs serve`` as a subprocess on a copy of the real KB (POST /rebuild writes to
    it), with a token in ``$ROCS_SERVE_TOKEN``: ``(process, base_url)``."""
    run = tmp_path_factory.mktemp("served") / "run"
    shutil.copytree(real_run, run)
    proc, base = start_server(run, "--query-workers", "1", "--substitution-workers", "1", env={"ROCS_SERVE_TOKEN": TOKEN})
    yield proc, base
    stop_server(proc)
