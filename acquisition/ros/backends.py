"""The ROS package's backends: recordings (``rosbag``), a live robot (``ros``) and bag
recording around any robot (``--record-bags``), opened from the ``acquisition.ros``
configuration section they own."""

from __future__ import annotations

from collections.abc import Sequence

from acquisition.backend import Experiment, Robot
from acquisition.ros.config import load_topic_map
from rocs.config import RocsConfig
from rocs.core.errors import RocsError


def bag_codecs(experiments: Sequence[Experiment]) -> dict:
    """The bag codec of every experiment, by name, in acquisition order."""
    missing = [e.name for e in experiments if e.bag_codec is None]
    if missing:
        raise RocsError(f"the {', '.join(missing)} experiment(s) have no bag codec: they cannot be recorded in or read from bags")
    return {e.name: e.bag_codec for e in experiments}


def open_recordings(cfg: RocsConfig, experiments: Sequence[Experiment]):
    """The ``rosbag`` backend: the recordings under ``acquisition.ros.bags``."""
    from acquisition.ros.bag import RosbagBackend

    ros = cfg.acquisition.ros
    if ros.record_bags is not None:
        raise RocsError("--record-bags with --backend rosbag would copy recordings onto themselves; record from twin or ros")
    if ros.bags is None:
        raise RocsError("the rosbag backend reads recordings: give them with --bags DIR (or acquisition.ros.bags)")
    return RosbagBackend(ros.bags, load_topic_map(ros.topics), cfg.acquisition.experiments, bag_codecs(experiments), map_path=str(ros.topics))


def open_live(cfg: RocsConfig, experiments: Sequence[Experiment]):
    """The ``ros`` backend: a live robot at ``ROS_MASTER_URI``."""
    from acquisition.ros.live import LiveBackend

    return with_recording(LiveBackend(load_topic_map(cfg.acquisition.ros.topics)), cfg, experiments)


def with_recording(robot: Robot, cfg: RocsConfig, experiments: Sequence[Experiment]):
    """``robot`` itself, or wrapped so that it writes bags, when ``acquisition.ros.record_bags`` is set."""
    ros = cfg.acquisition.ros
    if ros.record_bags is None:
        return robot
    from acquisition.ros.bag import RecordingBackend

    return RecordingBackend(robot, ros.record_bags, load_topic_map(ros.topics), bag_codecs(experiments), ros.bag_format)


def recorded_selection(cfg: RocsConfig, classes: list[str] | None, instances: int | None, repetitions: int, experiments: Sequence[Experiment]) -> tuple[list[tuple[str, str]], int]:
    """The (instance, class)es and repetitions the recordings hold, every bag read once:
    a bad bag stops the run here, before the store is opened, so nothing partial is stored."""
    backend = open_recordings(cfg, experiments)
    selection, reps = backend.selection(classes, instances, repetitions)
    backend.validate(selection, reps)
    return selection, reps
