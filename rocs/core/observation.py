"""The raw observations experiments return: sensor data only, never a derived property.

These types are the boundary between acquisition (any backend) and extraction: the same
extractors run on every backend because they see only these values.

Frames and units: the *world* frame has its origin on the table top, z up, metres. A
camera frame follows OpenCV: x right, y down, z along the optical axis. Angles are
radians, efforts newton-metres, masses kilograms, times seconds.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class CameraModel:
    """A pinhole camera: intrinsics and its pose in the world frame.

    Attributes:
        name: ``"side"``, ``"top"`` or another camera's name.
        width, height: image size in pixels.
        fx, fy, cx, cy: focal lengths and principal point, pixels.
        world_from_camera: 4x4 homogeneous transform taking camera-frame points (OpenCV
            convention) to the world frame.
    """

    name: str
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    world_from_camera: np.ndarray

    @property
    def K(self) -> np.ndarray:
        """The 3x3 intrinsic matrix."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class RGBDFrame:
    """One RGB-D capture.

    Attributes:
        camera: the camera that took it.
        rgb: array of shape (height, width, 3), uint8.
        depth: array of shape (height, width), float32, metres along the optical axis;
            0 where the sensor returned nothing.
        stamp: capture time, seconds since the experiment started.
    """

    camera: CameraModel
    rgb: np.ndarray
    depth: np.ndarray
    stamp: float = 0.0


@dataclass(frozen=True)
class MarkerSpec:
    """A fiducial marker of the set-up.

    Attributes:
        dictionary: OpenCV ArUco dictionary name (``"DICT_4X4_50"``).
        marker_id: the marker's id in that dictionary.
        size: side length of the black square, metres.
    """

    dictionary: str
    marker_id: int
    size: float


@dataclass(frozen=True)
class JointTrace:
    """A time series of arm joint states.

    Attributes:
        names: joint names, length j.
        t: time stamps, shape (n,), seconds.
        position: joint positions, shape (n, j), radians (metres for prismatic joints).
        effort: joint efforts, shape (n, j), newton-metres (newtons for prismatic joints).
        tool_z: height of the end effector's contact face in the world frame, shape (n,),
            metres (the robot's forward kinematics, as a real arm driver reports it).
    """

    names: tuple[str, ...]
    t: np.ndarray
    position: np.ndarray
    effort: np.ndarray
    tool_z: np.ndarray


@dataclass(frozen=True)
class VisualData:
    """The visual experiment: side and top captures with the markers in place.

    ``reference_marker`` (14 cm) lies on the table; ``cavity_marker`` (3 cm) lies inside the
    object's cavity, or on top of a closed object.
    """

    side: RGBDFrame
    top: RGBDFrame
    reference_marker: MarkerSpec
    cavity_marker: MarkerSpec


@dataclass(frozen=True)
class RigidityData:
    """The rigidity experiment: the planar end effector pressing down on the object
    until any joint effort exceeds ``effort_limit``."""

    trace: JointTrace
    effort_limit: float


@dataclass(frozen=True)
class RoughnessData:
    """The roughness experiment: the object on a ramp tilted from 0 rad at a constant
    rate, a marker under the object.

    Attributes:
        ramp_angle: ramp angle at each frame, shape (n,), radians.
        frames: the watching camera's captures, one per angle (a list, or on the twin
            :class:`acquisition.experiments.KeptFrames`, which images the last ones when
            first read).
        marker: the marker under the object.
        rate: tilt rate, rad/s.
    """

    ramp_angle: np.ndarray
    frames: Sequence[RGBDFrame]
    marker: MarkerSpec
    rate: float


@dataclass(frozen=True)
class WeightData:
    """The weight experiment: scale readings in kilograms, shape (n,), and the scale's
    resolution in kilograms."""

    readings: np.ndarray
    resolution: float


ExperimentData = VisualData | RigidityData | RoughnessData | WeightData


@dataclass(frozen=True)
class Observation:
    """One experiment on one object instance and repetition, as sensed.

    Attributes:
        instance: ``<class>_<number>``.
        class_name: the instance's class.
        repetition: 1-based repetition number.
        experiment: ``"visual"``, ``"rigidity"``, ``"roughness"`` or ``"weight"``.
        backend: the backend's name (``"twin"``, ``"rosbag"``, ``"ros"``).
        seed: the seed the repetition ran with (None for hardware).
        data: the raw sensor data, or None when the experiment failed.
        status: ``"ok"`` or ``"failed"``.
        reason: why it failed (the object fell off the ramp, a topic was silent).
        meta: backend details worth keeping (object pose, timings), never a property.
    """

    instance: str
    class_name: str
    repetition: int
    experiment: str
    backend: str
    seed: int | None
    data: ExperimentData | None
    status: str = "ok"
    reason: str = ""
    meta: dict = field(default_factory=dict)
