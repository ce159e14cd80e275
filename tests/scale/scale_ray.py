"""A real local Ray cluster for the scale tests: ``ray start --head`` with 2 CPUs, as a
user starts the head node of a cluster, stopped (with everything it started) at the end."""

from __future__ import annotations

import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

RAY = Path(sys.executable).with_name("ray")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class RayCluster:
    def __init__(self, cpus: int = 2) -> None:
        self.cpus = cpus
        self.port = _free_port()
        self.address = f"127.0.0.1:{self.port}"
        # Short path: Ray's unix sockets live under it and sockets have a 107-byte limit.
        self.temp = Path(tempfile.mkdtemp(prefix="rocs-ray-"))
        self.proc: subprocess.Popen | None = None

    def start(self) -> "RayCluster":
        args = [str(RAY), "start", "--head", "--node-ip-address", "127.0.0.1", "--port", str(self.port),
                "--num-cpus", str(self.cpus), "--include-dashboard=false", "--disable-usage-stats",
                "--ray-client-server-port", str(_free_port()), "--object-store-memory", str(200 * 1024 * 1024),
                "--temp-dir", str(self.temp), "--block"]
        # --block keeps `ray start` in the foreground as the parent of the cluster's
        # processes; its own process group lets the fixture stop exactly those.
        # Started elsewhere than the tests' working directory, as on another machine: a
        # path relative to the driver's directory means nothing to its workers.
        workdir = self.temp / "node" / "home" / "cwd"
        workdir.mkdir(parents=True)
        # Ray >= 2.5x starts clusters with token authentication on: the cluster and this
        # driver share a token of the test's own, so nothing is written to ~/.ray.
        token = self.temp / "auth_token"
        token.write_text(secrets.token_hex(32))
        token.chmod(0o600)
        self._saved_token_path = os.environ.get("RAY_AUTH_TOKEN_PATH")
        os.environ["RAY_AUTH_TOKEN_PATH"] = str(token)
        self.proc = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True, cwd=workdir)
        deadline = time.monotonic() + 90
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError(f"ray start exited with {self.proc.returncode}:\n{self.proc.stdout.read()}")
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=1).close()
                return self
            except OSError:
                time.sleep(0.5)
        self.stop()
        raise RuntimeError("the Ray head node did not come up in 90 s")

    def processes(self, title: str) -> list[int]:
        """Pids of this cluster's processes (descendants of its `ray start`) whose title
        contains ``title``; Ray workers run as ``ray::<Class>.<method>``."""
        children: dict[int, list[int]] = {}
        for stat in Path("/proc").glob("[0-9]*/stat"):
            try:
                ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            except (OSError, IndexError, ValueError):
                continue
            children.setdefault(ppid, []).append(int(stat.parent.name))
        found, todo = [], list(children.get(self.proc.pid, []))
        while todo:
            pid = todo.pop()
            todo += children.get(pid, [])
            try:
                cmdline = Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            except OSError:
                continue
            if title in cmdline:
                found.append(pid)
        return found

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            # `ray start --block` stops the processes it started on SIGTERM; whatever of
            # its process group outlives it is killed.
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        if getattr(self, "_saved_token_path", None) is None:
            os.environ.pop("RAY_AUTH_TOKEN_PATH", None)
        else:
            os.environ["RAY_AUTH_TOKEN_PATH"] = self._saved_token_path
        shutil.rmtree(self.temp, ignore_errors=True)


@pytest.fixture(scope="session")
def ray_cluster():
    cluster = RayCluster(cpus=2).start()
    yield cluster
    cluster.stop()
