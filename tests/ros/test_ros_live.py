"""The live ROS backend over real ROS 1 middleware: a roscore started here, the twin
published as a lock-step robot (acquisition/ros/twin_robot.py), ``rocs acquire --backend
ros`` driving it; its values equal a direct twin run's."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
import xmlrpc.client
from pathlib import Path

import pytest
import yaml

from rocs.config import load_config
from rocs.pipeline import acquire
from rocs.store import Store

from rocs_testing import DEFAULT_CONFIG, ROOT

TOPICS = ROOT / "config" / "ros.yaml"
CATALOG = ROOT / "config" / "catalog" / "household.yaml"
SELECT = ["--classes", "cup", "--instances", "1", "--repetitions", "1"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _values(run: Path) -> dict:
    with Store(run) as store:
        return {(m["instance"], m["repetition"], m["property"], m["dimension"]): (m["value"], m["status"], m["reason"]) for m in store.measurements(include_failed=True)}


def _stop(proc: subprocess.Popen) -> None:
    """Stop a process group this test started (roscore's master and rosout are its children)."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _rocs(env: dict, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    cmd = [sys.executable, "-m", "rocs", "acquire", *args, "--config", str(DEFAULT_CONFIG), "--catalog", str(CATALOG)]
    return subprocess.run(cmd, cwd=ROOT, env=env, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def ros_env(tmp_path_factory):
    """A roscore on a free port, its logs in a temporary ROS_HOME."""
    home = tmp_path_factory.mktemp("ros_home")
    port = _free_port()
    env = {**os.environ, "ROS_HOME": str(home), "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1"}
    env.pop("ROS_HOSTNAME", None)
    core = subprocess.Popen(["roscore", "-p", str(port)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True)
    master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
    deadline = time.monotonic() + 60
    while True:
        try:
            master.getSystemState("/rocs_test")
            break
        except OSError:
            if core.poll() is not None or time.monotonic() > deadline:
                _stop(core)
                pytest.fail(f"roscore did not start: {core.stderr.read().decode(errors='replace')}")
            time.sleep(0.2)
    yield env
    _stop(core)


@pytest.fixture(scope="module")
def twin_robot(ros_env):
    cmd = [sys.executable, "-m", "acquisition.ros.twin_robot", "--config", str(DEFAULT_CONFIG), "--catalog", str(CATALOG), "--topics", str(TOPICS)]
    proc = subprocess.Popen(cmd, cwd=ROOT, env=ros_env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True)
    for line in proc.stderr:
        if "twin robot ready" in line:
            break
    else:
        pytest.fail(f"the twin robot did not start (exit code {proc.wait()})")
    # Keep reading its log, or a full pipe would block the robot mid-experiment.
    threading.Thread(target=proc.stderr.read, daemon=True).start()
    yield proc
    _stop(proc)


@pytest.fixture(scope="module")
def direct_twin(tmp_path_factory) -> Path:
    cfg = load_config(DEFAULT_CONFIG)
    cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": CATALOG})})
    run = tmp_path_factory.mktemp("direct")
    acquire(cfg, run, classes=["cup"], instances=1, repetitions=1)
    return run


def test_ros_live_robot_gives_the_direct_twin_values_and_records_them(ros_env, twin_robot, direct_twin, tmp_path):
    done = _rocs(ros_env, "--out", str(tmp_path / "live"), "--backend", "ros", "--topics", str(TOPICS), "--record-bags", str(tmp_path / "bags"), *SELECT)
    assert done.returncode == 0, done.stderr
    # The operator was asked for each placement; the twin robot answered.
    assert done.stderr.count("then press Enter") == 4 and "put cup_1 on the scale" in done.stderr
    direct, live = _values(direct_twin), _values(tmp_path / "live")
    assert len(direct) == 11 and live == direct
    with Store(tmp_path / "live") as store:
        assert {o["backend"] for o in store.observations()} == {"ros"}
    # What the live backend saw, replayed from its bags, is the same again.
    replay = _rocs(ros_env, "--out", str(tmp_path / "replay"), "--backend", "rosbag", "--bags", str(tmp_path / "bags"), "--topics", str(TOPICS))
    assert replay.returncode == 0, replay.stderr
    assert _values(tmp_path / "replay") == direct


def test_ros_live_without_a_master_is_a_clear_error(tmp_path):
    env = {**os.environ, "ROS_MASTER_URI": f"http://127.0.0.1:{_free_port()}", "ROS_HOME": str(tmp_path)}
    done = _rocs(env, "--out", str(tmp_path / "run"), "--backend", "ros", "--topics", str(TOPICS), *SELECT, timeout=120)
    assert done.returncode == 2
    assert f"no ROS master at {env['ROS_MASTER_URI']}" in done.stderr
    assert not (tmp_path / "run" / "store.sqlite").exists() or not _values(tmp_path / "run")


def test_ros_live_without_a_robot_names_the_silent_topics(ros_env, tmp_path):
    """A master but no robot: the topics nobody publishes or subscribes to are named."""
    data = yaml.safe_load(TOPICS.read_text())
    data["live"]["connect_timeout"] = 1.0
    data["arm"]["tool_height"]["topic"] = "/nobody/tool_height"  # no twin robot serves these names
    data["arm"]["command"]["topic"] = "/nobody/tool_command"
    topics = tmp_path / "ros.yaml"
    topics.write_text(yaml.safe_dump(data))
    done = _rocs(ros_env, "--out", str(tmp_path / "run"), "--backend", "ros", "--topics", str(topics), *SELECT, timeout=120)
    assert done.returncode == 2
    assert "the robot did not connect within 1 s" in done.stderr
    assert "nobody publishes /nobody/tool_height" in done.stderr and "/nobody/tool_command" in done.stderr
