"""Fixtures of the hardening tests (issue 20): a small run with a KB, and ways to run
``rocs`` that tell a clean refusal (exit 2, a message) from a crash."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from rocs.cli import app
from rocs.synthetic import generate_rocs_dataset

ROOT = Path(__file__).resolve().parents[2]
RUNNER = CliRunner()


def cli(*args: str):
    """``rocs ARGS`` in this process; the result keeps an uncaught exception apart."""
    return RUNNER.invoke(app, [str(a) for a in args])


def assert_refused(result, *fragments: str) -> str:
    """Exit status 2 with a message holding ``fragments``, and no exception escaped (the
    in-process form of "no traceback")."""
    output = result.output
    assert result.exit_code == 2, (result.exit_code, output, result.exception)
    assert isinstance(result.exception, SystemExit), result.exception
    assert "Traceback" not in output
    for fragment in fragments:
        assert fragment in output, (fragment, output)
    return output


# Root ignores file permissions through these capabilities; without them it is held to the
# permission bits like any user. Dropping them (rather than running as another user) keeps
# the checkout and its virtualenv usable wherever they are, e.g. under a 0700 temp folder.
UNPRIVILEGED = ["setpriv", "--inh-caps=-all", "--bounding-set=-dac_override,-dac_read_search,-fowner", "--"]


def rocs_process(*args, timeout: float = 120, unprivileged: bool = False, **kwargs) -> subprocess.CompletedProcess:
    """``python -m rocs ARGS`` as a child process (without the capabilities that bypass
    file permissions when ``unprivileged``)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    command = [sys.executable, "-m", "rocs", *map(str, args)]
    if unprivileged:
        command = [*UNPRIVILEGED, *command]
    return subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env, cwd=ROOT, **kwargs)


def rocs_batch(commands: list[list], *, timeout: float = 120, unprivileged: bool = False) -> list[dict]:
    """Several commands in one child process (``batch_cli.py``), without the capabilities
    that bypass file permissions when ``unprivileged``; a traceback anywhere fails the test."""
    env = {**os.environ, "PYTHONPATH": f"{ROOT}{os.pathsep}{Path(__file__).parent}"}
    command = [sys.executable, str(Path(__file__).parent / "batch_cli.py"), json.dumps([[str(a) for a in c] for c in commands])]
    if unprivileged:
        command = [*UNPRIVILEGED, *command]
    proc = subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env, cwd=ROOT)
    assert proc.returncode == 0 and "Traceback" not in proc.stderr, proc.stderr[-3000:]
    return json.loads(proc.stdout.splitlines()[-1])


def assert_batch_refused(result: dict, *fragments: str) -> None:
    assert result["exit_code"] == 2 and not result["escaped"], result
    for fragment in fragments:
        assert fragment in result["output"], (fragment, result["output"])


def assert_process_refused(proc: subprocess.CompletedProcess, *fragments: str) -> None:
    assert proc.returncode == 2, (proc.returncode, proc.stderr[-3000:])
    assert "Traceback" not in proc.stderr, proc.stderr[-3000:]
    for fragment in fragments:
        assert fragment in proc.stderr, (fragment, proc.stderr[-3000:])


@pytest.fixture(scope="session")
def small_source(tmp_path_factory) -> Path:
    """Two classes, three instances, two repetitions, every physical file."""
    return generate_rocs_dataset(tmp_path_factory.mktemp("small_src") / "src", ["cup", "plate"], 3, 2, seed=1)


@pytest.fixture(scope="session")
def small_run(tmp_path_factory, small_source) -> Path:
    """A run directory with the small source imported and a KB built; copy before changing."""
    run = tmp_path_factory.mktemp("small_run") / "run"
    assert cli("import-rocs", small_source, run).exit_code == 0
    assert cli("build-kb", run, "--k", "2").exit_code == 0
    return run


@pytest.fixture()
def run_copy(small_run, tmp_path) -> Path:
    target = tmp_path / "run"
    shutil.copytree(small_run, target)
    return target


@pytest.fixture(scope="session")
def world_dir():
    """A directory of the tests that run without the capabilities that let root ignore
    file permissions (the only honest test of them)."""
    base = Path("/tmp") / f"rocs-harden-{os.getpid()}"
    base.mkdir(mode=0o755, exist_ok=True)
    base.chmod(0o755)
    yield base
    shutil.rmtree(base, ignore_errors=True)
