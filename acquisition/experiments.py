"""The four RoCS experiments as control loops over a :class:`~acquisition.backend.Robot`.

Backend-agnostic: the same controllers drive the twin and a real robot, and return
:class:`~rocs.core.observation.Observation` values holding raw sensor data only. The
parameters are :class:`rocs.config.ExperimentConfig` (YAML, ``acquisition.experiments``).
Which experiments run, in which order and with what from one another is said by their
specs (:mod:`rocs.experiments`), not here.

The ramp controller needs to know when to stop tilting; like an operator it watches the
ramp camera for the marker under the object. That is a stop condition of the control
loop, not a measurement (the roughness extractor finds the onset again from the recorded
frames), and the way of seeing the marker is handed in (``marker_seen``), so that
acquisition does not depend on the feature code.
"""

from __future__ import annotations

import time as _time
from collections.abc import Callable, Sequence

import numpy as np

from acquisition.backend import DeferredCapture, Robot
from rocs.config import ExperimentConfig
from rocs.core.observation import JointTrace, MarkerSpec, Observation, RGBDFrame, RigidityData, RoughnessData, VisualData, WeightData

MarkerSeen = Callable[[RGBDFrame, MarkerSpec], bool]


def _observation(backend: Robot, instance: str, class_name: str, repetition: int, experiment: str, seed: int, data, reason: str, wall: float) -> Observation:
    return Observation(
        instance=instance,
        class_name=class_name,
        repetition=repetition,
        experiment=experiment,
        backend=backend.name,
        seed=seed,
        data=data if not reason else None,
        status="failed" if reason else "ok",
        reason=reason,
        meta={"sim_time": round(backend.time(), 6), "wall_seconds": wall},
    )


def visual(backend: Robot, instance: str, class_name: str, repetition: int, seed: int, params: ExperimentConfig) -> Observation:
    """Side and top captures with the reference marker on the table and the cavity marker
    in (or on) the object."""
    t0 = _time.perf_counter()
    backend.place(instance, repetition, seed, "table")
    backend.wait(params.settle_time)
    side = backend.capture("side")
    top = backend.capture("top")
    data = VisualData(side, top, backend.markers["reference"], backend.markers["cavity"])
    return _observation(backend, instance, class_name, repetition, "visual", seed, data, "", _time.perf_counter() - t0)


def rigidity(
    backend: Robot, instance: str, class_name: str, repetition: int, seed: int, params: ExperimentConfig, height_hint: float | None = None
) -> Observation:
    """Press the planar end effector down onto the object until any joint effort exceeds
    ``params.effort_limit``, recording the joint states and the tool height.

    Args:
        height_hint: the object's height from the visual experiment, metres. With it the
            arm approaches quickly to just above the object and presses from there after
            ``params.free_motion`` seconds of free motion; without it the whole descent
            from the ready pose is at the press speed.
    """
    t0 = _time.perf_counter()
    backend.place(instance, repetition, seed, "press")
    backend.wait(params.settle_time)
    z = backend.tool_height()
    free = params.press_speed * params.free_motion + 0.005
    z_cmd = z
    if height_hint is not None and height_hint + free < z:
        z_cmd = height_hint + free
        backend.move_tool(z_cmd, (z - z_cmd) / params.approach_speed)
        backend.wait(0.3)  # the arm's approach transient dies down before the baseline
    floor = max(0.0, height_hint - params.press_max) if height_hint is not None else 0.0
    dt = params.control_period
    t_start = backend.time()
    names, t, q, effort, tool_z = (), [], [], [], []
    reason = "the effort limit was never reached (nothing under the plate?)"
    while True:
        names, pos, eff = backend.joint_state()
        t.append(backend.time() - t_start)
        q.append(pos)
        effort.append(eff)
        tool_z.append(backend.tool_height())
        if np.any(np.abs(eff) > params.effort_limit):
            reason = ""
            break
        if z_cmd <= floor:
            break
        z_cmd = max(floor, z_cmd - params.press_speed * dt)
        backend.move_tool(z_cmd, dt)
    trace = JointTrace(tuple(names), np.asarray(t), np.asarray(q), np.asarray(effort), np.asarray(tool_z))
    data = RigidityData(trace, params.effort_limit)
    return _observation(backend, instance, class_name, repetition, "rigidity", seed, data, reason, _time.perf_counter() - t0)


def _noted(backend: Robot, camera: str) -> Callable[[], RGBDFrame]:
    """The frame ``camera`` sees now, as a function: imaged when called on a backend that
    can defer it (:class:`~acquisition.backend.DeferredCapture`), captured now on any other."""
    if isinstance(backend, DeferredCapture):
        return backend.capture_later(camera)
    frame = backend.capture(camera)
    return lambda: frame


class KeptFrames(Sequence[RGBDFrame]):
    """A roughness observation's frames, in order: those imaged while the controller
    watched, and the others (the frames since its last look before the sighting and the
    frames after the sighting) as functions that image them, called when a frame at or
    beyond them is first asked for, in order.

    The extractor reads the frames in order and stops at the first sighting
    (:func:`rocs.features.sliding_onset`), so on the twin the frames past it cost nothing
    unless something reads them (raw files, previews, bags), which then happens before the
    next placement (:class:`~acquisition.backend.DeferredCapture`). A noted frame is the
    render of its own noted moment (the twin sets the noted poses before imaging it), so
    it is the same frame whichever frames were imaged before it.

    Args:
        frames: each frame, imaged or as a function that images it, in order.
    """

    def __init__(self, frames: list[RGBDFrame | Callable[[], RGBDFrame]]):
        self._frames = list(frames)
        self._imaged = 0  # frames before this index are all imaged
        while self._imaged < len(self._frames) and isinstance(self._frames[self._imaged], RGBDFrame):
            self._imaged += 1

    def __len__(self) -> int:
        return len(self._frames)

    def __getitem__(self, index):
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        n = len(self)
        if index < 0:
            index += n
        if not 0 <= index < n:
            raise IndexError(f"frame {index} of {n}")
        while self._imaged <= index:
            entry = self._frames[self._imaged]
            if not isinstance(entry, RGBDFrame):
                self._frames[self._imaged] = entry()
            self._imaged += 1
        return self._frames[index]

    @property
    def pending(self) -> int:
        """How many frames are not imaged yet."""
        return sum(not isinstance(entry, RGBDFrame) for entry in self._frames)


def roughness(
    backend: Robot, instance: str, class_name: str, repetition: int, seed: int, params: ExperimentConfig, marker_seen: MarkerSeen
) -> Observation:
    """Tilt the ramp from 0 rad at ``params.ramp_rate`` until the marker under the object
    is seen (plus ``ramp_frames_after`` frames), taking the ramp camera every
    ``ramp_frame_period``; ``marker_seen(frame, marker)`` says whether a frame shows it.

    Like an operator glancing at a monitor, the controller looks for the marker in every
    ``ramp_check_every``-th frame only; once it sees it, the frames since its last look
    are kept too, so the first frame showing the marker is in the observation and the
    onset is still resolved to one frame period. The observation holds the frames looked
    at, those since the last look and those after: on the twin, only they are rendered,
    all but the looked-at ones when first read (:class:`KeptFrames`).
    """
    t0 = _time.perf_counter()
    backend.place(instance, repetition, seed, "ramp")
    backend.wait(params.settle_time)
    marker = backend.markers["ramp"]
    every = params.ramp_check_every
    angles = [backend.ramp_angle()]
    noted = [_noted(backend, "ramp")]
    frames = {0: noted[0]()}
    seen = 0 if marker_seen(frames[0], marker) else None
    k = 0
    reason = ""
    while seen is None or k - seen < params.ramp_frames_after:
        k += 1
        target = params.ramp_rate * params.ramp_frame_period * k
        if target > params.ramp_max_angle:
            reason = f"the ramp marker was never seen up to {params.ramp_max_angle:.3f} rad"
            break
        backend.set_ramp(target, params.ramp_frame_period)
        angles.append(backend.ramp_angle())
        noted.append(_noted(backend, "ramp"))
        if seen is None and k % every == 0:
            frames[k] = noted[k]()
            if marker_seen(frames[k], marker):
                seen = k
    later: list[int] = []
    kept_frames: dict[int, RGBDFrame | Callable[[], RGBDFrame]] = dict(frames)
    if seen is not None:
        for i in range(max(1, seen - every + 1), seen):
            kept_frames.setdefault(i, noted[i])  # imaged when read
        later = list(range(seen + 1, len(noted)))
    kept = sorted(kept_frames)
    data = RoughnessData(
        np.asarray([angles[i] for i in kept + later]), KeptFrames([kept_frames[i] for i in kept] + [noted[i] for i in later]), marker, params.ramp_rate
    )
    obs = _observation(backend, instance, class_name, repetition, "roughness", seed, data, reason, _time.perf_counter() - t0)
    obs.meta["ramp_frames_taken"] = len(noted)
    return obs


def weight(backend: Robot, instance: str, class_name: str, repetition: int, seed: int, params: ExperimentConfig) -> Observation:
    """Put the object on the scale, let it settle and take ``scale_readings`` readings."""
    t0 = _time.perf_counter()
    backend.place(instance, repetition, seed, "scale")
    backend.wait(params.settle_time)
    readings = []
    for _ in range(params.scale_readings):
        readings.append(backend.read_scale())
        backend.wait(params.scale_period)
    data = WeightData(np.asarray(readings), backend.scale_resolution)
    return _observation(backend, instance, class_name, repetition, "weight", seed, data, "", _time.perf_counter() - t0)
