"""The backend contract: what the pipeline consumes, what controllers drive, what is optional.

A RoCS set-up (the PyBullet twin, a ROS recording, a live ROS robot) is a *backend*. The
acquisition pipeline consumes backends in one of two shapes:

* a :class:`Robot`: sensors and actuators. The experiment controllers
  (:mod:`acquisition.experiments`) drive it and return
  :class:`~rocs.core.observation.Observation` values holding raw sensor data only, never a
  derived property, so the same extractors run on every backend;
* an :class:`ObservationSource`: observations made elsewhere (recordings), handed over
  as they are; no control loop runs.

Optional abilities are small protocols of their own, checked with ``isinstance``:
:class:`GroundTruth` (a simulator knows what the extractors should find),
:class:`Recorder` (writes every observation it is handed), :class:`Timed` (reports where
its wall time went) and :class:`DeferredCapture` (notes a frame now, images it later).

Backends are chosen by a ``type`` name (``rocs acquire --backend NAME``) in one registry,
:data:`BACKENDS`; each :class:`BackendType` opens its backend from the configuration
section it owns. The built-in ones are registered by :mod:`acquisition.backends`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple, Protocol, runtime_checkable

import numpy as np

from rocs.core.errors import RocsError
from rocs.core.observation import MarkerSpec, Observation, RGBDFrame

if TYPE_CHECKING:  # configuration is data handed in; only its type is named here
    from rocs.config import ExperimentConfig, RocsConfig


class Trial(NamedTuple):
    """One experiment's subject: an instance, its class, a repetition and the seed."""

    instance: str
    class_name: str
    repetition: int
    seed: int


@runtime_checkable
class Robot(Protocol):
    """The sensors and actuators of one RoCS set-up.

    The experiment controllers in :mod:`acquisition.experiments` use only these methods,
    so a robot is anything that can place an object, see it, press it, tilt it and weigh
    it. Actuator calls block until the motion is done; on the twin they advance simulated
    time.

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

    def place(self, instance: str, repetition: int, seed: int, station: str) -> None:
        """Put ``instance`` at ``station`` with the small placement error of repetition
        ``repetition``: ``"table"`` (the visual station, the cavity marker in the object),
        ``"press"`` (under the arm in its ready pose), ``"ramp"`` (on the level ramp over
        its marker) or ``"scale"``; a live robot asks a person and waits."""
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
        """Seconds since the current placement (simulated time on the twin)."""
        ...

    def close(self) -> None:
        ...


@runtime_checkable
class ObservationSource(Protocol):
    """Observations made elsewhere (a recording): the experiment ran when they were made.

    Attributes:
        name: the backend's name.
    """

    name: str

    def observe(self, experiment: str, trial: Trial) -> Observation:
        """The observation of ``experiment`` on ``trial`` (its instance, class and
        repetition; a recording keeps its own seed)."""
        ...

    def close(self) -> None:
        ...


@runtime_checkable
class GroundTruth(Protocol):
    """A backend that knows what the extractors should find (a simulator)."""

    def ground_truth(self) -> dict[str, float]:
        """The last experiment's true quantities, by name (see the twin's list)."""
        ...


@runtime_checkable
class Recorder(Protocol):
    """A backend that writes every finished observation it is handed (``--record-bags``)."""

    def record(self, observation: Observation) -> object:
        ...


@runtime_checkable
class Timed(Protocol):
    """A backend that reports where its wall time went, for benchmarks.

    Attributes:
        physics_seconds: wall seconds spent stepping physics so far.
        render_seconds: wall seconds spent rendering so far.
    """

    physics_seconds: float
    render_seconds: float


@runtime_checkable
class DeferredCapture(Protocol):
    """A robot whose frames are expensive to image and cheap to note (the twin): a
    controller that watches a stream then images only the frames it keeps."""

    def capture_later(self, camera: str) -> Callable[[], RGBDFrame]:
        """Note what ``camera`` sees now; the returned function images it when called
        (before the next placement)."""
        ...


Selection = tuple[list[tuple[str, str]], int]


class Experiment(Protocol):
    """What a backend may know of an experiment (its spec, :mod:`rocs.experiments`).

    Attributes:
        name: the experiment's name.
        bag_codec: how its data are recorded in a bag (:mod:`acquisition.ros.codecs`),
            None when they cannot be.
    """

    name: str
    bag_codec: object | None


@dataclass(frozen=True)
class BackendType:
    """One kind of backend, chosen by ``name`` (``rocs acquire --backend NAME``).

    Attributes:
        name: the ``type`` key.
        open: ``open(cfg, experiments)`` builds the backend from the configuration section
            it owns (a :class:`Robot` or an :class:`ObservationSource`); ``experiments``
            are the registered experiments in acquisition order.
        select: ``select(cfg, classes, instances, repetitions, experiments)`` gives the
            ``(instance, class)`` selection and the repetitions, for a backend whose
            recordings say what was measured (checked before the store opens); None: the
            catalog's.
        ships_catalog: the backend reads the object catalog (the Ray executor sends it to
            the workers with the configuration).
        section: the configuration section it is opened from (``acquisition.twin``).
        description: one line for help texts.
    """

    name: str
    open: Callable[[RocsConfig, Sequence[Experiment]], Robot | ObservationSource]
    select: Callable[[RocsConfig, list[str] | None, int | None, int, Sequence[Experiment]], Selection] | None = None
    ships_catalog: bool = False
    section: str = ""
    description: str = ""


class BackendRegistry:
    """The backend types by name, in registration order."""

    def __init__(self) -> None:
        self._types: dict[str, BackendType] = {}

    def register(self, backend_type: BackendType) -> BackendType:
        if backend_type.name in self._types:
            raise RocsError(f"a backend type {backend_type.name!r} is already registered")
        self._types[backend_type.name] = backend_type
        return backend_type

    def unregister(self, name: str) -> None:
        self._types.pop(name, None)

    def get(self, name: str) -> BackendType:
        try:
            return self._types[name]
        except KeyError:
            raise RocsError(f"backend {name!r} is not available; expected {' or '.join(self._types) or 'a registered backend'}") from None

    def names(self) -> tuple[str, ...]:
        return tuple(self._types)

    def __contains__(self, name: object) -> bool:
        return name in self._types


BACKENDS = BackendRegistry()


Controller = Callable[[Robot, Trial, "ExperimentConfig", Mapping[str, object]], Observation]
