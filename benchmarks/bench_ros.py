"""ROS backends: bag write/read cost per experiment (ROS 1 and ROS 2) and the live
lock-step path's overhead over a direct twin run (one cup, one repetition).

Prints `name: value unit` lines; wall and CPU seconds (the machine may be shared).
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
import xmlrpc.client
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from acquisition.ros.bag import bag_path, read_bag, write_bag  # noqa: E402
from acquisition.ros.config import load_topic_map  # noqa: E402
from rocs.config import load_config  # noqa: E402
from acquisition.backend import Trial  # noqa: E402
from rocs.config import ExperimentConfig  # noqa: E402
from rocs.experiments import EXPERIMENTS, extract, inputs_for, seed_for  # noqa: E402
from rocs.repetition import open_backend  # noqa: E402

CONFIG = ROOT / "config" / "rocs.yaml"
TOPICS = ROOT / "config" / "ros.yaml"
CATALOG = ROOT / "config" / "catalog" / "household.yaml"
ROSCORE_TIMEOUT = 60.0  # s for roscore's master to answer


def _size(path: Path) -> int:
    return sum(p.stat().st_size for p in path.rglob("*")) if path.is_dir() else path.stat().st_size


def bags(tmp: Path) -> None:
    cfg = load_config(CONFIG)
    cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": CATALOG})})
    topics = load_topic_map(TOPICS)
    twin = open_backend("twin", cfg)
    contexts: dict = {}
    observations = []
    for spec in EXPERIMENTS:
        inputs = inputs_for(spec, contexts)
        obs = spec.controller(twin, Trial("cup_1", "cup", 1, seed_for(0, "cup_1", 1, spec.name)), cfg.acquisition.experiments, inputs)
        contexts[spec.name] = dict(extract(obs, cfg.extraction, inputs).context)
        observations.append(obs)
    twin.close()
    for fmt in ("ros1", "ros2"):
        for obs in observations:
            path = bag_path(tmp / fmt, obs.instance, 1, obs.experiment, fmt)
            w0, c0 = time.perf_counter(), time.process_time()
            codec = EXPERIMENTS.get(obs.experiment).bag_codec
            write_bag(path, obs, topics, codec, fmt)
            w1, c1 = time.perf_counter(), time.process_time()
            read_bag(path, topics, ExperimentConfig(), EXPERIMENTS.bag_codecs())
            w2, c2 = time.perf_counter(), time.process_time()
            name = f"ros_bag_{fmt}_{obs.experiment}"
            print(f"{name}_write: {w1 - w0:.3f} s (cpu {c1 - c0:.3f} s)")
            print(f"{name}_read: {w2 - w1:.3f} s (cpu {c2 - c1:.3f} s)")
            print(f"{name}_size: {_size(path) / 1e6:.2f} MB")


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)


def live(tmp: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    env = {**os.environ, "ROS_HOME": str(tmp / "ros_home"), "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1"}
    # roscore's stderr goes to a file, not a pipe: nobody drains it while it runs.
    core_log = tmp / "roscore.stderr"
    with open(core_log, "w") as log:
        core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL, stderr=log, start_new_session=True)
    robot = None
    try:
        master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        deadline = time.monotonic() + ROSCORE_TIMEOUT
        while True:
            try:
                master.getSystemState("/bench")
                break
            except OSError:
                if core.poll() is not None:
                    raise SystemExit(f"roscore exited with status {core.returncode} before its master answered:\n{core_log.read_text()}") from None
                if time.monotonic() > deadline:
                    raise SystemExit(f"roscore's master did not answer within {ROSCORE_TIMEOUT:.0f} s:\n{core_log.read_text()}") from None
                time.sleep(0.2)
        robot = subprocess.Popen([sys.executable, "-m", "acquisition.ros.twin_robot", "--catalog", str(CATALOG), "--topics", str(TOPICS)],
                                 cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
        for line in robot.stderr:
            if "ready" in line:
                break
        walls: dict[str, float] = {}
        common = ["--classes", "cup", "--instances", "1", "--repetitions", "1", "--catalog", str(CATALOG), "--json"]
        for backend in ("twin", "ros"):
            cmd = [sys.executable, "-m", "rocs", "acquire", "--out", str(tmp / backend), "--backend", backend, *common]
            t0 = time.perf_counter()
            done = subprocess.run(cmd, cwd=ROOT, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True)
            if done.returncode != 0:
                raise SystemExit(done.stderr)
            import json

            report = json.loads(done.stdout)
            walls[backend] = report["wall_seconds"]
            print(f"ros_live_{backend}_acquire: {report['wall_seconds']:.2f} s (process {time.perf_counter() - t0:.2f} s)")
        print(f"ros_live_overhead_over_twin: {walls['ros'] / walls['twin']:.2f} x")
    finally:
        if robot is not None:
            _stop(robot)
        _stop(core)


def main() -> None:
    with tempfile.TemporaryDirectory() as d:
        bags(Path(d))
        live(Path(d))


if __name__ == "__main__":
    main()
