"""What the experiments need from a robot, and the raw observations they return.

A :class:`Backend` is the sensors and actuators of one RoCS set-up (the PyBullet twin, a
ROS recording, a live ROS robot). Experiments (:mod:`acquisition.experiments`) are control
loops over a backend and return :class:`Observation` values: raw sensor data only, never a
derived property, so the same extractors run on every backend.

Frames and units: the *world* frame has its origin on the table top, z up, metres. A
camera frame follows OpenCV: x right, y down, z along the optical axis. Angles are
radians, efforts newton-metres, masses kilograms, times seconds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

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
        frames: the watching camera's captures, one per angle.
        marker: the marker under the object.
        rate: tilt rate, rad/s.
    """

    ramp_angle: np.ndarray
    frames: list[RGBDFrame]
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


class Backend(Protocol):
    """The sensors and actuators of one RoCS set-up.

    The experiment controllers in :mod:`acquisition.experiments` use only these methods,
    so a backend is anything that can place an object, see it, press it, tilt it and
    weigh it. Actuator calls block until the motion is done; on the twin they advance
    simulated time.

    One method is optional: ``capture_later(camera)`` notes what a camera sees now and
    returns a function that images it when called (before the next placement). A backend
    whose frames are expensive and cheap to note (the twin) offers it, and the ramp
    controller then renders only the frames it keeps; without it, frames are captured as
    they are taken.

    Attributes:
        name: the backend's name, recorded with every observation.
        markers: the set-up's fiducial markers by role: ``"reference"`` (m_r, 14 cm, on
            the table), ``"cavity"`` (m_h, 3 cm, in the cavity or on top), ``"ramp"``
            (under the object on the ramp).
        scale_resolution: the step of the scale's readings (:meth:`read_scale`), kilograms;
            the weight experiment records it with them.
    """

    name: str
    markers: dict[str, MarkerSpec]
    scale_resolution: float

    def place(self, instance: str, repetition: int, seed: int, experiment: str) -> None:
        """Put ``instance`` in the pose ``experiment`` needs (on the table with the cavity
        marker in it, under the arm in its ready pose, on the level ramp over its marker,
        on the scale), with the small placement error of repetition ``repetition``; a live
        robot asks a person and waits."""
        ...

    def capture(self, camera: str) -> RGBDFrame:
        """Capture one RGB-D frame from the named camera (``"side"``, ``"top"``, ``"ramp"``)."""
        ...

    def joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """Current arm joint names, positions (rad) and external efforts (N m), shapes (j,)."""
        ...

    def tool_height(self) -> float:
        """Height of the end effector's contact face in the world frame, metres."""
        ...

    def move_tool(self, z: float, duration: float) -> None:
        """Move the end effector (kept level, above the press station) to height ``z``
        over ``duration`` seconds."""
        ...

    def set_ramp(self, angle: float, duration: float) -> None:
        """Turn the ramp joint to ``angle`` radians at a constant rate over ``duration`` seconds."""
        ...

    def ramp_angle(self) -> float:
        """The ramp joint's measured angle, radians (0 = level)."""
        ...

    def read_scale(self) -> float:
        """One scale reading, kilograms, at the scale's resolution."""
        ...

    def wait(self, duration: float) -> None:
        """Let ``duration`` seconds pass with every actuator holding."""
        ...

    def time(self) -> float:
        """Seconds since the current experiment's placement (simulated time on the twin)."""
        ...

    def close(self) -> None:
        ...
