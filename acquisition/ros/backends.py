"""What the acquisition pipeline asks of the ROS package: its backends by name, bag
recording around any backend, and the selection a recordings directory holds."""

from __future__ import annotations

from acquisition.ros.config import load_topic_map
from rocs.config import RocsConfig
from rocs.core.errors import RocsError


def _bag_backend(cfg: RocsConfig):
    from acquisition.ros.bag import RosbagBackend

    ros = cfg.acquisition.ros
    if ros.bags is None:
        raise RocsError("the rosbag backend reads recordings: give them with --bags DIR (or acquisition.ros.bags)")
    params = cfg.acquisition.experiments
    return RosbagBackend(ros.bags, load_topic_map(ros.topics), effort_limit=params.effort_limit, ramp_rate=params.ramp_rate, map_path=str(ros.topics))


def open_backend(name: str, cfg: RocsConfig):
    """The ``rosbag`` (recordings under ``acquisition.ros.bags``) or ``ros`` (a live robot
    at ``ROS_MASTER_URI``) backend."""
    if name == "rosbag":
        if cfg.acquisition.ros.record_bags is not None:
            raise RocsError("--record-bags with --backend rosbag would copy recordings onto themselves; record from twin or ros")
        return _bag_backend(cfg)
    if name == "ros":
        from acquisition.ros.live import LiveBackend

        return with_recording(LiveBackend(load_topic_map(cfg.acquisition.ros.topics)), cfg)
    raise RocsError(f"unknown ROS backend {name!r}; expected rosbag or ros")


def with_recording(backend, cfg: RocsConfig):
    """``backend`` itself, or wrapped so that it writes bags, when ``acquisition.ros.record_bags`` is set."""
    ros = cfg.acquisition.ros
    if ros.record_bags is None:
        return backend
    from acquisition.ros.bag import RecordingBackend

    return RecordingBackend(backend, ros.record_bags, load_topic_map(ros.topics), ros.bag_format)


def recorded_selection(cfg: RocsConfig, classes: list[str] | None, instances: int | None, repetitions: int) -> tuple[list[tuple[str, str]], int]:
    """The (instance, class)es and repetitions the recordings hold, every bag read once:
    a bad bag stops the run here, before the store is opened, so nothing partial is stored."""
    backend = _bag_backend(cfg)
    selection, reps = backend.selection(classes, instances, repetitions)
    backend.validate(selection, reps)
    return selection, reps
