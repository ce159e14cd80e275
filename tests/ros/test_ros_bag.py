"""Twin sessions recorded as bags and replayed through the rosbag backend; bad bags."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from typer.testing import CliRunner

from acquisition.raw import raw_path
from acquisition.ros.bag import bag_path, read_bag, write_bag
from acquisition.ros.config import load_topic_map
from rocs.cli import app
from rocs.config import ExperimentConfig
from rocs.core.errors import RocsError
from rocs.experiments import EXPERIMENTS as REGISTRY
from rocs.experiments import load_raw
from rocs.store import Store

from rocs_testing import DEFAULT_CONFIG, ROOT

TOPICS = ROOT / "config" / "ros.yaml"
CATALOG = ROOT / "config" / "catalog" / "household.yaml"
COMMON = ["--config", str(DEFAULT_CONFIG), "--catalog", str(CATALOG), "--topics", str(TOPICS)]
EXPERIMENTS = ("visual", "rigidity", "roughness", "weight")
CODECS = REGISTRY.bag_codecs()


def _acquire(*args: str):
    return CliRunner().invoke(app, ["acquire", *args, *COMMON])


def _values(run: Path) -> dict:
    with Store(run) as store:
        return {(m.instance, m.repetition, m.property, m.dimension): (m.value, m.status, m.reason) for m in store.measurements(include_failed=True)}


@pytest.fixture(scope="module")
def twin_session(tmp_path_factory):
    """One cup, one repetition on the twin, recorded as ROS 1 bags, raw data kept."""
    base = tmp_path_factory.mktemp("ros_twin")
    result = _acquire("--out", str(base / "twin"), "--classes", "cup", "--instances", "1", "--repetitions", "1",
                      "--keep-raw", "--record-bags", str(base / "bags"))
    assert result.exit_code == 0, result.output
    return base


def _observations(base: Path) -> list:
    return [load_raw(raw_path(base / "twin", "cup_1", 1, e)) for e in EXPERIMENTS]


def test_ros_record_writes_one_bag_per_experiment_with_the_mapped_topics(twin_session):
    topics = load_topic_map(TOPICS)
    for experiment in EXPERIMENTS:
        path = bag_path(twin_session / "bags", "cup_1", 1, experiment)
        assert path.is_file()
        with AnyReader([path]) as reader:
            held = {c.topic: c.msgtype for c in reader.connections}
        wanted = {t.topic: t.type for t in CODECS[experiment].topics(topics).values()}
        assert held == {**wanted, topics.session.topic: topics.session.type}


def test_ros_replay_gives_the_twin_values(twin_session, tmp_path):
    result = _acquire("--out", str(tmp_path / "replay"), "--backend", "rosbag", "--bags", str(twin_session / "bags"))
    assert result.exit_code == 0, result.output
    twin, replay = _values(twin_session / "twin"), _values(tmp_path / "replay")
    # the ten's 8 dimensions, and the absolute extensions' 6 (extent's 3, top area, cavity depth, capacity)
    assert len(twin) == 14 and replay == twin
    with Store(tmp_path / "replay") as store:
        assert {o.backend for o in store.observations()} == {"rosbag"}


def test_ros_ros2_bags_replay_the_same(twin_session, tmp_path):
    topics = load_topic_map(TOPICS)
    for obs in _observations(twin_session):
        write_bag(bag_path(tmp_path / "bags2", obs.instance, obs.repetition, obs.experiment, "ros2"), obs, topics, CODECS[obs.experiment], "ros2")
    assert (tmp_path / "bags2" / "cup_1" / "r1_visual" / "metadata.yaml").is_file()
    result = _acquire("--out", str(tmp_path / "replay2"), "--backend", "rosbag", "--bags", str(tmp_path / "bags2"))
    assert result.exit_code == 0, result.output
    assert _values(tmp_path / "replay2") == _values(twin_session / "twin")


def test_ros_point_clouds_and_poses_read_as_depth_and_camera(twin_session, tmp_path):
    """A robot's map: organised PointCloud2 depth and PoseStamped camera poses."""
    topics = load_topic_map(TOPICS)
    cams = {}
    for name, cam in topics.cameras.items():
        depth = cam.depth.model_copy(update={"topic": f"/{name}/depth_registered/points", "type": "sensor_msgs/msg/PointCloud2"})
        cams[name] = cam.model_copy(update={"depth": depth, "pose": cam.pose.model_copy(update={"type": "geometry_msgs/msg/PoseStamped"})})
    robot = topics.model_copy(update={"cameras": cams})
    visual = _observations(twin_session)[0]
    path = write_bag(tmp_path / "cup_1" / "r1_visual.bag", visual, robot, CODECS["visual"])
    back = read_bag(path, robot, ExperimentConfig(effort_limit=8.0, ramp_rate=0.05), CODECS)
    for key in ("side", "top"):
        a, b = getattr(visual.data, key), getattr(back.data, key)
        assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth, b.depth)
        assert np.allclose(a.camera.world_from_camera, b.camera.world_from_camera, atol=1e-12, rtol=0)
        assert (a.camera.fx, a.camera.cy, a.camera.width) == (b.camera.fx, b.camera.cy, b.camera.width)
    with pytest.raises(RocsError, match="carries sensor_msgs/msg/PointCloud2, the map says sensor_msgs/msg/Image"):
        read_bag(path, topics.model_copy(update={"cameras": {**topics.cameras, "side": cams["side"].model_copy(update={"depth": cams["side"].depth.model_copy(update={"type": "sensor_msgs/msg/Image"})})}}), ExperimentConfig(effort_limit=8.0, ramp_rate=0.05), CODECS)


# -- bad bags ---------------------------------------------------------------------------------


@pytest.fixture
def two_repetitions(twin_session, tmp_path):
    """Good bags of repetitions 1 and 2 (repetition 2 = repetition 1's data renumbered), to
    break one of repetition 2's bags and see that repetition 1 is not stored either."""
    bags = tmp_path / "bags"
    shutil.copytree(twin_session / "bags", bags)
    topics = load_topic_map(TOPICS)
    for obs in _observations(twin_session):
        write_bag(bag_path(bags, "cup_1", 2, obs.experiment), dataclasses.replace(obs, repetition=2), topics, CODECS[obs.experiment])
    return bags, topics


def _refused(bags: Path, run: Path, *patterns: str) -> None:
    result = _acquire("--out", str(run), "--backend", "rosbag", "--bags", str(bags))
    assert result.exit_code != 0
    message = str(result.exception) if result.exception and not isinstance(result.exception, SystemExit) else result.output
    for pattern in patterns:
        assert pattern in message, message
    assert not (run / "store.sqlite").exists() or not _values(run)


def test_ros_good_two_repetitions_store_both(two_repetitions, tmp_path):
    bags, _ = two_repetitions
    result = _acquire("--out", str(tmp_path / "ok"), "--backend", "rosbag", "--bags", str(bags))
    assert result.exit_code == 0, result.output
    assert {k[1] for k in _values(tmp_path / "ok")} == {1, 2}


def test_ros_missing_topic_is_refused_listing_map_and_recording(two_repetitions, twin_session, tmp_path):
    bags, topics = two_repetitions
    elsewhere = topics.model_copy(update={"arm": topics.arm.model_copy(update={"tool_height": topics.arm.tool_height.model_copy(update={"topic": "/arm/fk_height"})})})
    obs = dataclasses.replace(_observations(twin_session)[1], repetition=2)
    write_bag(bag_path(bags, "cup_1", 2, "rigidity"), obs, elsewhere, CODECS["rigidity"])
    _refused(bags, tmp_path / "run", "r2_rigidity.bag", "missing: arm.tool_height on /arm/tool_height (std_msgs/msg/Float64)",
             "the map wants: /arm/joint_states (sensor_msgs/msg/JointState), /arm/tool_height",
             "the recording holds: /arm/fk_height (std_msgs/msg/Float64), /arm/joint_states")


def test_ros_wrong_message_type_is_refused(two_repetitions, twin_session, tmp_path):
    bags, topics = two_repetitions
    as_float32 = topics.model_copy(update={"scale": topics.scale.model_copy(update={"weight": topics.scale.weight.model_copy(update={"type": "std_msgs/msg/Float32"})})})
    obs = dataclasses.replace(_observations(twin_session)[3], repetition=2)
    write_bag(bag_path(bags, "cup_1", 2, "weight"), obs, as_float32, CODECS["weight"])
    _refused(bags, tmp_path / "run", "r2_weight.bag", "wrong message type: scale.weight on /scale/weight carries std_msgs/msg/Float32, the map says std_msgs/msg/Float64")


@pytest.mark.parametrize("fraction", [0.5, 0.999])
def test_ros_truncated_bag_is_refused(two_repetitions, tmp_path, fraction):
    bags, _ = two_repetitions
    path = bag_path(bags, "cup_1", 2, "roughness")
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * fraction)])
    _refused(bags, tmp_path / "run", "r2_roughness.bag", "unreadable bag")


def test_ros_missing_experiment_is_refused(two_repetitions, tmp_path):
    bags, _ = two_repetitions
    bag_path(bags, "cup_1", 2, "visual").unlink()
    _refused(bags, tmp_path / "run", "recordings missing for cup_1 r2 visual")


def test_ros_session_disagreeing_with_the_name_is_refused(two_repetitions, tmp_path):
    bags, _ = two_repetitions
    shutil.copy(bag_path(bags, "cup_1", 1, "weight"), bag_path(bags, "cup_1", 2, "weight"))
    _refused(bags, tmp_path / "run", "the bag's name says repetition 2, its session message says 1")


def test_ros_hand_recorded_bag_without_session_uses_name_and_config(twin_session, tmp_path):
    """A bag recorded on a robot (no RoCS session message, a scale publishing whole grams
    as Int32) reads with the class from the instance name and the parameters from config."""
    topics = load_topic_map(TOPICS)
    # Not the default resolution, so that the resolution read back can only be the map's.
    grams = topics.scale.model_copy(update={"unit": "g", "resolution": 0.002, "weight": topics.scale.weight.model_copy(update={"type": "std_msgs/msg/Int32"})})
    robot = topics.model_copy(update={"scale": grams})
    recorder = robot.model_copy(update={"session": robot.session.model_copy(update={"topic": "/not_recorded"})})
    obs = _observations(twin_session)[3]
    path = write_bag(tmp_path / "cup_1" / "r1_weight.bag", obs, recorder, CODECS["weight"])
    with AnyReader([path]) as reader:
        assert {c.topic for c in reader.connections} == {"/scale/weight", "/not_recorded"}
    back = read_bag(path, robot, ExperimentConfig(effort_limit=8.0, ramp_rate=0.05), CODECS)
    assert (back.instance, back.class_name, back.repetition, back.seed, back.status) == ("cup_1", "cup", 1, None, "ok")
    assert np.array_equal(back.data.readings, obs.data.readings) and back.data.resolution == robot.scale.resolution
    rigidity = _observations(twin_session)[1]
    path = write_bag(tmp_path / "cup_1" / "r1_rigidity.bag", rigidity, recorder, CODECS["rigidity"])
    trace = read_bag(path, robot, ExperimentConfig(effort_limit=7.5, ramp_rate=0.05), CODECS).data
    assert trace.effort_limit == 7.5 and np.array_equal(trace.trace.tool_z, rigidity.data.trace.tool_z)
    assert np.allclose(trace.trace.t, rigidity.data.trace.t, atol=1e-9, rtol=0)


def test_ros_failed_experiment_replays_as_failed_with_its_reason(twin_session, tmp_path):
    topics = load_topic_map(TOPICS)
    obs = dataclasses.replace(_observations(twin_session)[2], data=None, status="failed", reason="the ramp marker was never seen up to 1.200 rad")
    path = write_bag(tmp_path / "cup_1" / "r1_roughness.bag", obs, topics, CODECS["roughness"])
    back = read_bag(path, topics, ExperimentConfig(effort_limit=8.0, ramp_rate=0.05), CODECS)
    assert (back.status, back.reason, back.data) == ("failed", obs.reason, None)
