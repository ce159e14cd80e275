"""What the experiments need from a robot.

A :class:`Backend` is the sensors and actuators of one RoCS set-up (the PyBullet twin, a
ROS recording, a live ROS robot). Experiments (:mod:`acquisition.experiments`) are control
loops over a backend and return :class:`~rocs.core.observation.Observation` values: raw
sensor data only, never a derived property, so the same extractors run on every backend.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from rocs.core.observation import MarkerSpec, RGBDFrame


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
