"""The topic map of ``config/ros.yaml``, validated into typed values.

Message types are kept in ROS 2 spelling (``sensor_msgs/msg/Image``); ROS 1 spelling
(``sensor_msgs/Image``) is accepted and normalised, so one map serves both bag formats.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field, field_validator, model_validator

from rocs.core.observation import MarkerSpec
from rocs.config import _Strict, load_yaml, validate
from rocs.core.errors import RocsError

DEFAULT_TOPIC_MAP = Path("config/ros.yaml")

IMAGE = "sensor_msgs/msg/Image"
CLOUD = "sensor_msgs/msg/PointCloud2"
CAMERA_INFO = "sensor_msgs/msg/CameraInfo"
POSE = "geometry_msgs/msg/PoseStamped"
MATRIX = "std_msgs/msg/Float64MultiArray"  # a row-major 4x4 world_from_camera, exact
JOINT_STATE = "sensor_msgs/msg/JointState"
TRAJECTORY = "trajectory_msgs/msg/JointTrajectory"
STRING = "std_msgs/msg/String"
HEADER = "std_msgs/msg/Header"
# Scale drivers publish a bare number; integer types usually count grams.
NUMBERS = ("std_msgs/msg/Float64", "std_msgs/msg/Float32", "std_msgs/msg/Int32", "std_msgs/msg/UInt32", "std_msgs/msg/Int64", "std_msgs/msg/UInt16")


def normalise_type(name: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type``."""
    parts = name.strip().split("/")
    if len(parts) == 2:
        return f"{parts[0]}/msg/{parts[1]}"
    return "/".join(parts)


class Topic(_Strict):
    """One mapped topic and the message type it carries."""

    topic: str
    type: str

    @field_validator("topic")
    @classmethod
    def _absolute(cls, value: str) -> str:
        if not value.startswith("/"):
            raise ValueError(f"topic names are absolute (start with '/'), got {value!r}")
        return value

    @field_validator("type")
    @classmethod
    def _type(cls, value: str) -> str:
        value = normalise_type(value)
        if value.count("/") != 2:
            raise ValueError(f"expected a message type such as sensor_msgs/msg/Image, got {value!r}")
        return value


def _allowed(topic: Topic, allowed: tuple[str, ...], role: str) -> Topic:
    if topic.type not in allowed:
        raise ValueError(f"{role} must carry {' or '.join(allowed)}, not {topic.type}")
    return topic


class CameraTopics(_Strict):
    """The topics of one RGB-D camera."""

    rgb: Topic
    depth: Topic
    camera_info: Topic
    pose: Topic
    trigger: str | None = Field(None, description="std_msgs/Header topic that makes the camera capture one frame")

    @model_validator(mode="after")
    def _types(self):
        _allowed(self.rgb, (IMAGE,), "rgb")
        _allowed(self.depth, (IMAGE, CLOUD), "depth")
        _allowed(self.camera_info, (CAMERA_INFO,), "camera_info")
        _allowed(self.pose, (POSE, MATRIX), "pose")
        return self


class ArmTopics(_Strict):
    joint_states: Topic
    joint_states_trigger: str | None = None
    tool_height: Topic
    tool_height_trigger: str | None = None
    command: Topic
    tool_joint: str = "tool_z"

    @model_validator(mode="after")
    def _types(self):
        _allowed(self.joint_states, (JOINT_STATE,), "arm.joint_states")
        _allowed(self.tool_height, ("std_msgs/msg/Float64", "std_msgs/msg/Float32"), "arm.tool_height")
        _allowed(self.command, (TRAJECTORY,), "arm.command")
        return self


class RampTopics(_Strict):
    joint_states: Topic
    joint_states_trigger: str | None = None
    joint: str = "ramp_joint"
    command: Topic

    @model_validator(mode="after")
    def _types(self):
        _allowed(self.joint_states, (JOINT_STATE,), "ramp.joint_states")
        _allowed(self.command, (TRAJECTORY,), "ramp.command")
        return self


class ScaleTopics(_Strict):
    weight: Topic
    weight_trigger: str | None = None
    unit: Literal["kg", "g"] = "kg"
    resolution: float = Field(0.001, gt=0, description="kilograms")

    @model_validator(mode="after")
    def _types(self):
        _allowed(self.weight, NUMBERS, "scale.weight")
        return self


class MarkerConfig(_Strict):
    dictionary: str
    marker_id: int = Field(ge=0)
    size: float = Field(gt=0, description="metres")

    def spec(self) -> MarkerSpec:
        return MarkerSpec(self.dictionary, self.marker_id, self.size)


class LiveConfig(_Strict):
    """How the live backend talks to a robot (see config/ros.yaml)."""

    operator_request: str = "/rocs/operator/request"
    operator_done: str | None = "/rocs/operator/done"
    clock: Literal["wall", "robot"] = "wall"
    done: str | None = None
    hold: str | None = None
    connect_timeout: float = Field(20.0, gt=0)
    message_timeout: float = Field(20.0, gt=0)

    @model_validator(mode="after")
    def _robot_clock(self):
        if self.clock == "robot" and (self.done is None or self.hold is None):
            raise ValueError("clock: robot needs the `done` and `hold` topics (the robot advances only when told)")
        return self


class TopicMap(_Strict):
    """The whole of ``config/ros.yaml``."""

    cameras: dict[str, CameraTopics]
    arm: ArmTopics
    ramp: RampTopics
    scale: ScaleTopics
    session: Topic = Topic(topic="/rocs/session", type=STRING)
    markers: dict[str, MarkerConfig]
    live: LiveConfig = LiveConfig()
    robot: str | None = Field(None, description="the robot profile (config/robots/ stem or path) its observations are recorded as being of")

    @model_validator(mode="after")
    def _complete(self):
        missing = [c for c in ("side", "top", "ramp") if c not in self.cameras]
        if missing:
            raise ValueError(f"cameras must map side, top and ramp; missing {', '.join(missing)}")
        missing = [m for m in ("reference", "cavity", "ramp") if m not in self.markers]
        if missing:
            raise ValueError(f"markers must give reference, cavity and ramp; missing {', '.join(missing)}")
        _allowed(self.session, (STRING,), "session")
        return self

    def marker_specs(self) -> dict[str, MarkerSpec]:
        return {role: m.spec() for role, m in self.markers.items()}


def load_topic_map(path: Path | str = DEFAULT_TOPIC_MAP) -> TopicMap:
    """Load and validate a topic map (errors name the file and the key)."""
    path = Path(path)
    topics = validate(TopicMap, load_yaml(path), path)
    if topics.robot is not None:
        from rocs.config import load_robot

        try:
            load_robot(topics.robot)
        except RocsError as exc:
            raise RocsError(f"{path}: key robot: {exc}") from None
    return topics
