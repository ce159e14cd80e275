"""The live ROS backend over real ROS 1 middleware: a roscore started here, the twin
published as a lock-step robot (acquisition/ros/twin_robot.py), ``rocs acquire --backend
ros`` driving it; its values equal a direct twin run's."""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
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
        return {(m.instance, m.repetition, m.property, m.dimension): (m.value, m.status, m.reason) for m in store.measurements(include_failed=True)}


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
def twin_robot(ros_env, tmp_path_factory):
    """The twin as a lock-step ROS robot; yields its log file (read it when a test fails)."""
    log = tmp_path_factory.mktemp("twin_robot") / "stderr.log"
    cmd = [sys.executable, "-m", "acquisition.ros.twin_robot", "--config", str(DEFAULT_CONFIG), "--catalog", str(CATALOG), "--topics", str(TOPICS)]
    with open(log, "w") as sink:
        proc = subprocess.Popen(cmd, cwd=ROOT, env=ros_env, stdout=subprocess.DEVNULL, stderr=sink, start_new_session=True)
    deadline = time.monotonic() + 180
    while "twin robot ready" not in log.read_text():
        if proc.poll() is not None or time.monotonic() > deadline:
            _stop(proc)
            pytest.fail(f"the twin robot did not start (exit code {proc.poll()}): {log.read_text()[-2000:]}")
        time.sleep(0.2)
    yield log
    _stop(proc)


@pytest.fixture(scope="module")
def direct_twin(tmp_path_factory) -> Path:
    """A direct twin run of one cup, its bags under RUN/bags."""
    cfg = load_config(DEFAULT_CONFIG)
    run = tmp_path_factory.mktemp("direct")
    ros = cfg.acquisition.ros.model_copy(update={"record_bags": run / "bags", "topics": TOPICS})
    cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": CATALOG, "ros": ros})})
    acquire(cfg, run, classes=["cup"], instances=1, repetitions=1)
    return run


def test_ros_live_robot_gives_the_direct_twin_values_and_records_them(ros_env, twin_robot, direct_twin, tmp_path):
    # A loaded machine is slow, not wrong: generous timeouts, the values must still be equal.
    data = yaml.safe_load(TOPICS.read_text())
    data["live"].update(connect_timeout=120.0, message_timeout=120.0)
    topics = tmp_path / "ros.yaml"
    topics.write_text(yaml.safe_dump(data))
    done = _rocs(ros_env, "--out", str(tmp_path / "live"), "--backend", "ros", "--topics", str(topics), "--record-bags", str(tmp_path / "bags"), "--bag-format", "ros2", *SELECT)
    assert done.returncode == 0, done.stdout + done.stderr + "\ntwin robot: " + twin_robot.read_text()[-2000:]
    # The operator was asked for each placement; the twin robot answered.
    assert done.stderr.count("then press Enter") == 4 and "put cup_1 on the scale" in done.stderr
    direct, live = _values(direct_twin), _values(tmp_path / "live")
    # the ten's 8 dimensions, and the absolute extensions' 6 (extent's 3, top area, cavity depth, capacity)
    assert len(direct) == 14
    assert live == direct, {k: (direct.get(k), live.get(k)) for k in set(direct) | set(live) if direct.get(k) != live.get(k)}
    with Store(tmp_path / "live") as store:
        assert {o.backend for o in store.observations()} == {"ros"}
    # What the live backend saw, replayed from its (ROS 2) bags, is the same again.
    assert (tmp_path / "bags" / "cup_1" / "r1_rigidity" / "metadata.yaml").is_file()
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


STREAMING_DRIVER = r"""
import json, sys
from pathlib import Path
import numpy as np
from acquisition.ros.bag import read_bag
from rocs.config import ExperimentConfig
from rocs.experiments import EXPERIMENTS
from acquisition.ros.config import load_topic_map
from acquisition.ros.live import LiveBackend

topics, bags = load_topic_map(sys.argv[1]), Path(sys.argv[2])
def recorded(experiment):
    return read_bag(bags / f"r1_{experiment}.bag", topics, ExperimentConfig(), EXPERIMENTS.bag_codecs()).data
be = LiveBackend(topics)
out = {}
side, ref = be.capture("side"), recorded("visual").side
out["side"] = bool(np.array_equal(side.rgb, ref.rgb) and np.array_equal(side.depth, ref.depth)
                   and np.array_equal(side.camera.world_from_camera, ref.camera.world_from_camera) and side.camera.fx == ref.camera.fx)
trace = recorded("rigidity").trace
names, q, effort = be.joint_state()
out["joints"] = names == trace.names and any(np.array_equal(q, trace.position[i]) and np.array_equal(effort, trace.effort[i]) for i in range(len(trace.t)))
out["tool"] = be.tool_height() in trace.tool_z.tolist()
rough = recorded("roughness")
out["angle"] = be.ramp_angle() in rough.ramp_angle.tolist()
ramp = be.capture("ramp")
out["ramp_frame"] = any(np.array_equal(ramp.rgb, f.rgb) and np.array_equal(ramp.depth, f.depth) for f in rough.frames)
out["scale"] = be.read_scale() in recorded("weight").readings.tolist()
t0 = be.time()
be.move_tool(0.321, 0.2)
be.set_ramp(0.123, 0.2)
be.wait(0.3)
out["elapsed"] = be.time() - t0
be.close()
print(json.dumps(out))
"""


def test_ros_live_wall_clock_over_a_streaming_robot(ros_env, direct_twin, tmp_path):
    """A streaming robot (wall clock, no triggers): ROS's own `rosbag play` publishes the
    twin's bags in a loop, `rostopic echo` listens for the commands, the live backend reads
    the sensors and sends the commands."""
    data = yaml.safe_load(TOPICS.read_text())
    for cam in data["cameras"].values():
        cam.pop("trigger")
    for key, group in (("joint_states_trigger", "arm"), ("tool_height_trigger", "arm"), ("joint_states_trigger", "ramp"), ("weight_trigger", "scale")):
        data[group].pop(key)
    data["live"].update(clock="wall", done=None, hold=None, operator_done=None)
    topics = tmp_path / "ros.yaml"
    topics.write_text(yaml.safe_dump(data))
    bags = direct_twin / "bags" / "cup_1"
    started = []
    try:
        play = subprocess.Popen(["rosbag", "play", "--loop", "-q", *sorted(str(p) for p in bags.glob("*.bag"))], env=ros_env,
                                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        started.append(play)
        echoes = {}
        for topic in ("/arm/tool_command", "/ramp/command"):
            echoes[topic] = subprocess.Popen(["rostopic", "echo", "-n", "1", topic], env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                             text=True, start_new_session=True)
            started.append(echoes[topic])
        done = subprocess.run([sys.executable, "-c", STREAMING_DRIVER, str(topics), str(bags)], cwd=ROOT, env=ros_env,
                              capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        out = json.loads(done.stdout.strip().splitlines()[-1])
        assert {k: v for k, v in out.items() if k != "elapsed"} == {"side": True, "joints": True, "tool": True, "angle": True, "ramp_frame": True, "scale": True}
        assert out["elapsed"] >= 0.7  # commands take their duration in real time
        tool = echoes["/arm/tool_command"].communicate(timeout=30)[0]
        ramp = echoes["/ramp/command"].communicate(timeout=30)[0]
        assert "- tool_z" in tool and "positions: [0.321]" in tool and "nsecs: 200000000" in tool
        assert "- ramp_joint" in ramp and "positions: [0.123]" in ramp
    finally:
        for proc in started:
            _stop(proc)


def test_ros_live_refuses_a_second_commander(ros_env, tmp_path):
    """While another node publishes the arm's commands, a live run does not start."""
    other = subprocess.Popen(["rostopic", "pub", "/arm/tool_command", "trajectory_msgs/JointTrajectory", "{}"], env=ros_env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        master = xmlrpc.client.ServerProxy(ros_env["ROS_MASTER_URI"])
        deadline = time.monotonic() + 60
        while not any(t == "/arm/tool_command" and nodes for t, nodes in master.getSystemState("/rocs_test")[2][0]):
            assert time.monotonic() < deadline, "rostopic pub did not register"
            time.sleep(0.2)
        done = _rocs(ros_env, "--out", str(tmp_path / "run"), "--backend", "ros", "--topics", str(TOPICS), *SELECT, timeout=120)
        assert done.returncode == 2
        assert "already command(s) /arm/tool_command: one RoCS run per robot" in done.stderr
    finally:
        _stop(other)
