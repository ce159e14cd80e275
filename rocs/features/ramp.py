"""The ramp angle at which the object uncovers the marker under it.

Paper (section 2, roughness): the ramp tilts from ``a_i`` (0 rad) at a constant rate; when
the object slides, the marker under it is uncovered and detected, and the ramp angle
``a_r`` at that moment measures the object's resistance to sliding.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.core.observation import RoughnessData
from rocs.core.errors import RocsError
from rocs.core.errors import MeasurementError
from rocs.features.markers import find_marker


@dataclass(frozen=True)
class SlidingOnset:
    """Where the hidden marker was first seen.

    Attributes:
        index: frame index of the first detection.
        initial_angle: ``a_i``, the ramp angle at the first frame, radians.
        angle: ``a_r``, the ramp angle at the first detection, radians.
        stamp: that frame's capture time, seconds.
    """

    index: int
    initial_angle: float
    angle: float
    stamp: float


def sliding_onset(data: RoughnessData) -> SlidingOnset:
    """The first frame in which the marker under the object is seen.

    Every frame of the observation is searched in order, so the answer is the first
    detection among them. (The ramp controller keeps every frame since its last look
    without the marker, so that first detection is the first frame showing it.)

    Raises:
        MeasurementError: when the marker is visible before the ramp moves (the object was
            not on it) or is never seen.
    """
    angles = np.asarray(data.ramp_angle, dtype=np.float64)
    if angles.ndim != 1 or len(angles) != len(data.frames):
        raise RocsError(f"roughness: ramp_angle must have one angle per frame, got shape {angles.shape} for {len(data.frames)} frames")
    if len(angles) == 0:
        raise MeasurementError("roughness: no frames recorded")
    if not np.all(np.isfinite(angles)):
        raise RocsError("roughness: ramp angles must be finite")
    for i, frame in enumerate(data.frames):
        if find_marker(frame, data.marker) is None:
            continue
        if i == 0:
            raise MeasurementError(f"roughness: marker {data.marker.marker_id} is visible before the ramp moves; the object was not covering it")
        return SlidingOnset(i, float(angles[0]), float(angles[i]), float(frame.stamp))
    raise MeasurementError(
        f"roughness: marker {data.marker.marker_id} never seen in {len(angles)} frames up to "
        f"{np.degrees(angles.max()):.1f} deg (the object did not move off it)"
    )
