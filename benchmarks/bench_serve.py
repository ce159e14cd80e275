"""The Python API and `rocs serve` under load, on the real KB and on a generated 10^5-instance KB.

For each KB:

* API: the time to open it (``rocs.api.open``) and the latency of one substitution after
  opening (5 available objects, a different question each time);
* server start-up: ``rocs serve`` as a subprocess until ``/health`` answers 200 (the KB is
  loaded) and until ``/ready`` does (the query workers have loaded it too); the memory of
  the server and its workers (RSS summed over the process tree);
* ``POST /substitute`` with 32 concurrent clients (``--client``: raw asyncio HTTP/1.1
  connections, or httpx), every request a different question: closed loop (each client sends its next request when the answer
  arrives: the throughput, with latency = 32 / throughput by Little's law) and open loop
  at each ``--rate`` requests/s spread over the 32 clients (latency measured from the
  scheduled send time, so queueing counts), with the load average when each began; the
  CPU time of the server (its process tree) and of the load generator per request;
* the README's two SPARQL queries through ``GET /sparql``, one at a time: p50.

And the SPARQL engines themselves on both KBs: rdflib's evaluator on an rdflib graph
against Oxigraph's (``pyoxigraph``), the README's queries, p50 of repeated runs.

The load generator runs on the same 2 cores as the server; all traffic is to 127.0.0.1.
Run: ``.venv/bin/python benchmarks/bench_serve.py [--seconds 10] [--rate 200 [400 ...]] [--client raw httpx] [--big 100000]``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "rocs.yaml"
CLIENTS = 32


def _percentile(values: list[float], q: float) -> float:
    return float(np.percentile(np.asarray(values), q))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _descendants(pid: int) -> list[int]:
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        try:
            for task in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{task}/children", encoding="ascii") as children:
                    todo += [int(c) for c in children.read().split()]
        except (FileNotFoundError, ProcessLookupError):
            continue
    return out


def _tree_cpu(pid: int) -> float:
    """CPU seconds (user + system) used so far by ``pid`` and its live descendants, and by
    their children that have exited. On a shared machine this, not wall time, says what
    a request costs."""
    ticks = os.sysconf("SC_CLK_TCK")
    total = 0
    for p in _descendants(pid):
        try:
            with open(f"/proc/{p}/stat", encoding="ascii") as stat:
                fields = stat.read().rsplit(")", 1)[1].split()
            total += sum(int(f) for f in fields[11:15])  # utime, stime, cutime, cstime
        except (FileNotFoundError, ProcessLookupError):
            continue
    return total / ticks


def _tree_rss(pid: int) -> int:
    """Resident bytes of ``pid`` and all its descendants."""
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        try:
            with open(f"/proc/{p}/status", encoding="ascii") as status:
                total += next(int(line.split()[1]) * 1024 for line in status if line.startswith("VmRSS:"))
            for task in os.listdir(f"/proc/{p}/task"):
                with open(f"/proc/{p}/task/{task}/children", encoding="ascii") as children:
                    todo += [int(c) for c in children.read().split()]
        except (FileNotFoundError, StopIteration, ProcessLookupError):
            continue
    return total


def make_real(work: Path) -> Path:
    from rocs.config import load_config
    from rocs.dataset import import_rocs
    from rocs.knowledge import build_kb
    from rocs.store import Store

    cfg = load_config(CONFIG)
    with Store(work, create=True) as store:
        import_rocs(ROOT / "data" / "rocs-dataset", store, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
        build_kb(store, cfg.knowledge, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
    return work


def make_generated(work: Path, n_instances: int) -> Path:
    """A 10^5-instance store through the real import and knowledge generation (11 classes,
    one repetition each; 10 k-means restarts: this benchmark is about serving)."""
    from rocs.config import load_config
    from rocs.dataset import import_rocs
    from rocs.knowledge import build_kb
    from rocs.store import Store
    from rocs.synthetic import generate_rocs_dataset

    cfg = load_config(CONFIG)
    classes = [f"class_{i:02d}" for i in range(11)]
    src = generate_rocs_dataset(work / "src", classes, instances=-(-n_instances // len(classes)), repetitions=1, seed=0)
    with Store(work / "run", create=True) as store:
        import_rocs(src, store, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
        build_kb(store, cfg.knowledge.model_copy(update={"n_init": 10}), config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
    return work / "run"


def questions(kb, n: int, seed: int = 0) -> list[dict]:
    """``n`` different substitution questions: a missing class and 5 available objects,
    classes and observed instances mixed."""
    rng = np.random.default_rng(seed)
    classes = kb.classes
    instances = sorted(kb.holds)
    seen, out = set(), []
    while len(out) < n:
        missing = str(rng.choice(classes))
        others = [c for c in classes if c != missing]
        picked = [str(c) for c in rng.choice(others, size=3, replace=False)]
        while len(picked) < 5:
            name = instances[int(rng.integers(len(instances)))]
            if kb.instances[name] != missing and name not in picked:
                picked.append(name)
        key = (missing, tuple(picked))
        if key not in seen:
            seen.add(key)
            out.append({"missing": missing, "available": picked, "task": None})
    return out


def bench_api(label: str, location: Path, n: int) -> None:
    from rocs import api

    start = time.perf_counter()
    kb = api.open(location, config=CONFIG)
    print(f"{label}_api_open: {(time.perf_counter() - start) * 1e3:.0f} ms")
    asked = questions(kb.kb, n)
    times, cpu = [], []
    for q in asked:
        t0, c0 = time.perf_counter(), time.process_time()
        kb.substitute(q["missing"], q["available"])
        times.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    print(f"{label}_api_substitute_p50: {statistics.median(times) * 1e3:.2f} ms")
    print(f"{label}_api_substitute_p99: {_percentile(times, 99) * 1e3:.2f} ms")
    print(f"{label}_api_substitute_cpu_p50: {statistics.median(cpu) * 1e3:.2f} ms")
    kb.close()


def start_server(location: Path) -> tuple[subprocess.Popen, str, float, float]:
    """``rocs serve`` on a free port: the process, its URL, and the seconds until
    ``/health`` and until ``/ready`` answered 200."""
    port = _free_port()
    base = f"http://127.0.0.1:{port}"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    start = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "rocs", "serve", str(location), "--port", str(port), "--config", str(CONFIG)],
                            cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    health = None
    while True:
        if proc.poll() is not None:
            raise SystemExit(f"rocs serve exited: {proc.stderr.read()}")
        if time.perf_counter() - start > 600:
            proc.kill()
            raise SystemExit("rocs serve did not become ready in 600 s")
        try:
            if health is None and httpx.get(f"{base}/health", timeout=1).status_code == 200:
                health = time.perf_counter() - start
            if health is not None and httpx.get(f"{base}/ready", timeout=1).status_code == 200:
                break
        except httpx.TransportError:
            pass
        time.sleep(0.05)
    return proc, base, health, time.perf_counter() - start


class RawConnection:
    """One keep-alive HTTP/1.1 connection on asyncio streams, sending pre-encoded POSTs.

    The load generator shares the server's 2 cores: httpx spends about as much CPU on a
    request as the server does, so the figures would say as much about the client as about
    the server. This client does only what a POST of JSON and its answer need.
    """

    def __init__(self, host: str, port: int):
        self.host, self.port = host, port
        self.reader: asyncio.StreamReader | None = None
        self.writer: asyncio.StreamWriter | None = None

    async def post(self, path: str, body: bytes) -> int:
        """POST ``body`` as JSON; the status code (the answer is read in full)."""
        if self.writer is None:
            self.reader, self.writer = await asyncio.open_connection(self.host, self.port)
        head = f"POST {path} HTTP/1.1\r\nHost: {self.host}\r\nContent-Type: application/json\r\nContent-Length: {len(body)}\r\n\r\n"
        self.writer.write(head.encode("ascii") + body)
        header = await self.reader.readuntil(b"\r\n\r\n")
        status = int(header[9:12])
        length = 0
        for line in header.split(b"\r\n")[1:]:
            if line[:15].lower() == b"content-length:":
                length = int(line[15:])
        await self.reader.readexactly(length)
        return status

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()


class Clients:
    """``CLIENTS`` concurrent clients of one kind: ``raw`` (:class:`RawConnection`, one
    connection each) or ``httpx`` (one AsyncClient with a pool of ``CLIENTS``)."""

    def __init__(self, base: str, kind: str):
        self.base, self.kind = base, kind
        host, port = base.removeprefix("http://").split(":")
        self.connections = [RawConnection(host, int(port)) for _ in range(CLIENTS)]
        self.httpx: httpx.AsyncClient | None = None

    async def __aenter__(self) -> "Clients":
        if self.kind == "httpx":
            limits = httpx.Limits(max_connections=CLIENTS, max_keepalive_connections=CLIENTS)
            self.httpx = await httpx.AsyncClient(base_url=self.base, limits=limits, timeout=30).__aenter__()
        return self

    async def __aexit__(self, *exc) -> None:
        for c in self.connections:
            c.close()
        if self.httpx is not None:
            await self.httpx.__aexit__(*exc)

    async def post(self, k: int, body: bytes) -> int:
        if self.httpx is not None:
            return (await self.httpx.post("/substitute", content=body, headers={"Content-Type": "application/json"})).status_code
        return await asyncio.wait_for(self.connections[k].post("/substitute", body), 30)


async def _closed_loop(base: str, bodies: list[bytes], seconds: float, kind: str) -> tuple[list[float], int, float]:
    latencies: list[float] = []
    errors = 0
    stop = time.perf_counter() + seconds
    async with Clients(base, kind) as clients:

        async def one(k: int):
            nonlocal errors
            i = k
            while time.perf_counter() < stop:
                t0 = time.perf_counter()
                try:
                    errors += await clients.post(k, bodies[i % len(bodies)]) != 200
                except (httpx.HTTPError, OSError, asyncio.TimeoutError, asyncio.IncompleteReadError):
                    errors += 1
                latencies.append(time.perf_counter() - t0)
                i += CLIENTS

        start = time.perf_counter()
        await asyncio.gather(*(one(k) for k in range(CLIENTS)))
        return latencies, errors, time.perf_counter() - start


async def _open_loop(base: str, bodies: list[bytes], seconds: float, rate: float, kind: str) -> tuple[list[float], int, float]:
    latencies: list[float] = []
    errors = 0
    interval = CLIENTS / rate  # each client's period
    count = int(seconds * rate / CLIENTS)
    async with Clients(base, kind) as clients:
        origin = time.perf_counter() + 0.2

        async def one(k: int):
            nonlocal errors
            for n in range(count):
                scheduled = origin + (k / CLIENTS + n) * interval
                delay = scheduled - time.perf_counter()
                if delay > 0:
                    await asyncio.sleep(delay)
                try:
                    errors += await clients.post(k, bodies[(n * CLIENTS + k) % len(bodies)]) != 200
                except (httpx.HTTPError, OSError, asyncio.TimeoutError, asyncio.IncompleteReadError):
                    errors += 1
                latencies.append(time.perf_counter() - scheduled)

        await asyncio.gather(*(one(k) for k in range(CLIENTS)))
        return latencies, errors, time.perf_counter() - origin


def bench_server(label: str, location: Path, asked: list[dict], seconds: float, rates: list[float], clients: list[str]) -> None:
    from kb_exporters.sparql import CLASSES_WITH_QUALITY, INSTANCE_QUALITIES, with_value

    proc, base, health, ready = start_server(location)
    try:
        print(f"{label}_serve_startup_health: {health:.2f} s")
        print(f"{label}_serve_startup_ready: {ready:.2f} s")
        print(f"{label}_serve_startup_cpu: {_tree_cpu(proc.pid):.2f} s")
        print(f"{label}_serve_memory: {_tree_rss(proc.pid) / 2**20:.0f} MiB")
        for q in asked[:CLIENTS]:  # warm the connections and the code paths
            httpx.post(f"{base}/substitute", json=q).raise_for_status()
        bodies = [json.dumps(q).encode() for q in asked]
        for kind in clients:
            tag = f"{label}_substitute" + ("" if kind == "raw" else f"_{kind}")
            cpu0, own0 = _tree_cpu(proc.pid), time.process_time()
            latencies, errors, elapsed = asyncio.run(_closed_loop(base, bodies, seconds, kind))
            cpu_per_request = (_tree_cpu(proc.pid) - cpu0) / len(latencies)
            print(f"{tag}_closed_loop_rps: {len(latencies) / elapsed:.0f} req/s")
            print(f"{tag}_server_cpu_per_request: {cpu_per_request * 1e3:.2f} ms")
            print(f"{tag}_client_cpu_per_request: {(time.process_time() - own0) / len(latencies) * 1e3:.2f} ms")
            # what 2 idle cores would sustain at that cost per request (the load generator aside)
            print(f"{tag}_capacity_2_cores: {2 / cpu_per_request:.0f} req/s")
            print(f"{tag}_closed_loop_p50: {_percentile(latencies, 50) * 1e3:.1f} ms")
            print(f"{tag}_closed_loop_p99: {_percentile(latencies, 99) * 1e3:.1f} ms")
            print(f"{tag}_closed_loop_errors: {errors} responses")
            saturation = len(latencies) / elapsed
            # At the offered rates, and at half of what this machine sustained just now: past
            # saturation the queue only grows, below it latency is service time plus queueing.
            offered_rates = [(f"open_loop_{r:g}" if len(rates) > 1 else "open_loop", r) for r in rates]
            for name, offered in offered_rates + [("open_loop_half_saturation", saturation / 2)]:
                load = os.getloadavg()[0]
                latencies, errors, elapsed = asyncio.run(_open_loop(base, bodies, seconds, offered, kind))
                print(f"{tag}_{name}_offered: {offered:.0f} req/s")
                print(f"{tag}_{name}_achieved: {len(latencies) / elapsed:.0f} req/s")
                print(f"{tag}_{name}_p50: {_percentile(latencies, 50) * 1e3:.1f} ms")
                print(f"{tag}_{name}_p99: {_percentile(latencies, 99) * 1e3:.1f} ms")
                print(f"{tag}_{name}_errors: {errors} responses")
                print(f"{tag}_{name}_load_average: {load:.2f}")
        instance = httpx.get(f"{base}/api/instances").json()[0]
        with httpx.Client(base_url=base) as client:
            for name, query in (("classes_with_quality", CLASSES_WITH_QUALITY), ("instance_qualities", with_value(INSTANCE_QUALITIES, "instanceLabel", instance))):
                times = []
                cpu0 = _tree_cpu(proc.pid)
                for _ in range(30):
                    t0 = time.perf_counter()
                    client.get("/sparql", params={"query": query}).raise_for_status()
                    times.append(time.perf_counter() - t0)
                print(f"{label}_sparql_{name}_p50: {statistics.median(times) * 1e3:.1f} ms")
                print(f"{label}_sparql_{name}_server_cpu_per_request: {(_tree_cpu(proc.pid) - cpu0) / 30 * 1e3:.2f} ms")
        print(f"{label}_serve_memory_after_load: {_tree_rss(proc.pid) / 2**20:.0f} MiB")
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def bench_engines(label: str, location: Path, repeats: int) -> None:
    """rdflib's SPARQL evaluator against Oxigraph, on the same triples."""
    from kb_exporters.owl import build_graph
    from kb_exporters.sparql import CLASSES_WITH_QUALITY, INSTANCE_QUALITIES, with_value
    from rocs import api
    from rocs.sparql_engine import SparqlEngine

    with api.open(location, config=CONFIG) as kb:
        base_iri = kb.config.export.base_iri
        instance = sorted(kb.kb.holds)[0]
        queries = {"classes_with_quality": CLASSES_WITH_QUALITY, "instance_qualities": with_value(INSTANCE_QUALITIES, "instanceLabel", instance)}
        t0 = time.perf_counter()
        engine = SparqlEngine(kb.kb, base_iri)
        print(f"{label}_oxigraph_load: {time.perf_counter() - t0:.2f} s ({engine.triple_count} triples)")
        t0 = time.perf_counter()
        graph = build_graph(kb.kb, base_iri)
        print(f"{label}_rdflib_load: {time.perf_counter() - t0:.2f} s")
        for name, query in queries.items():
            ox_rows = engine.query(query).bindings
            times = []
            for _ in range(repeats):
                t0 = time.perf_counter()
                engine.query(query)
                times.append(time.perf_counter() - t0)
            print(f"{label}_oxigraph_{name}_p50: {statistics.median(times) * 1e3:.2f} ms")
            times, rows = [], None
            for _ in range(max(1, repeats // 10)):
                t0 = time.perf_counter()
                rows = list(graph.query(query))
                times.append(time.perf_counter() - t0)
            if len(rows) != len(ox_rows):
                raise SystemExit(f"{label} {name}: rdflib gives {len(rows)} rows, Oxigraph {len(ox_rows)}")
            print(f"{label}_rdflib_{name}_p50: {statistics.median(times) * 1e3:.2f} ms")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0, help="duration of each load phase")
    parser.add_argument("--rate", type=float, nargs="+", default=[200.0], help="offered loads of the open-loop phases, requests/s (several: a sweep)")
    parser.add_argument("--client", choices=["raw", "httpx"], nargs="+", default=["raw"],
                        help="load generator: raw asyncio HTTP/1.1 (cheap: the server's cost shows) and/or httpx (as a planner would use)")
    parser.add_argument("--big", type=int, default=100_000, help="instances of the generated KB (0: skip it)")
    parser.add_argument("--questions", type=int, default=2000, help="different substitution questions")
    parser.add_argument("--generated-run", type=Path, default=None, help="a generated run directory to reuse instead of building one")
    args = parser.parse_args()
    print(f"load_average_1min: {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory(prefix="bench-serve-") as tmp:
        from rocs import api

        real = make_real(Path(tmp) / "real")
        bench_api("real", real, 300)
        with api.open(real, config=CONFIG) as kb:
            asked = questions(kb.kb, args.questions)
        bench_server("real", real, asked, args.seconds, args.rate, args.client)
        bench_engines("real", real, 50)
        if args.big:
            if args.generated_run is not None:
                big = args.generated_run
            else:
                t0 = time.perf_counter()
                big = make_generated(Path(tmp) / "big", args.big)
                print(f"generated_kb_build: {time.perf_counter() - t0:.0f} s")
            bench_api("generated", big, 100)
            with api.open(big, config=CONFIG) as kb:
                print(f"generated_kb_instances: {len(kb.kb.holds)} instances")
                asked = questions(kb.kb, args.questions)
            bench_server("generated", big, asked, args.seconds, args.rate, args.client)
            bench_engines("generated", big, 20)


if __name__ == "__main__":
    main()
