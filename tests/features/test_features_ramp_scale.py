"""Sliding onset on rendered ramp frames with a known reveal, and scale readings."""

import numpy as np
import pytest

from rocs.core.observation import MarkerSpec, RoughnessData, WeightData
from rocs.core.errors import RocsError
from rocs.features import MeasurementError, scale_reading, sliding_onset
from rocs_test_scene import DICT, Box, Marker, Scene, camera, render

RAMP_MARKER = MarkerSpec(DICT, 2, 0.04)
RAMP_CAM = camera("ramp", (0.0, 0.0, 0.25), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0), width=160, height=120, f=145.0)


def ramp_frames(reveal_at: int | None, n: int = 12):
    """Frames of the ramp camera; the object covers the marker until frame ``reveal_at``,
    then has slid 12 cm down the ramp."""
    frames = []
    for i in range(n):
        shift = 0.12 if reveal_at is not None and i >= reveal_at else 0.0
        scene = Scene(boxes=[Box((-0.05 + shift, -0.05, 0.0), (0.05 + shift, 0.05, 0.04))], markers=[Marker(RAMP_MARKER, (0.0, 0.0, 0.0))])
        frames.append(render(scene, RAMP_CAM, supersample=2, stamp=0.1 * i))
    return frames


@pytest.fixture(scope="module")
def frames():
    return ramp_frames(7)


def test_angle_at_the_first_frame_showing_the_marker(frames):
    angles = 0.05 * 0.1 * np.arange(len(frames))
    onset = sliding_onset(RoughnessData(angles, frames, RAMP_MARKER, 0.05))
    assert onset.index == 7
    assert onset.angle == pytest.approx(angles[7])
    assert onset.initial_angle == 0.0
    assert onset.stamp == pytest.approx(0.7)


def test_marker_never_hidden_or_never_revealed(frames):
    angles = np.linspace(0, 0.3, len(frames))
    with pytest.raises(MeasurementError, match="visible before the ramp moves"):
        sliding_onset(RoughnessData(angles[7:], frames[7:], RAMP_MARKER, 0.05))
    with pytest.raises(MeasurementError, match="never seen"):
        sliding_onset(RoughnessData(angles[:7], frames[:7], RAMP_MARKER, 0.05))
    with pytest.raises(RocsError, match="one angle per frame"):
        sliding_onset(RoughnessData(angles[:3], frames, RAMP_MARKER, 0.05))


def test_scale_settles_to_the_median_of_its_late_readings():
    reading = scale_reading(WeightData(np.array([0.0, 0.31, 0.262, 0.257, 0.257, 0.258, 0.257]), 0.001))
    assert reading.mass == 0.257
    assert reading.readings == 4
    with pytest.raises(MeasurementError, match="nothing is on it"):
        scale_reading(WeightData(np.array([0.0, 0.0]), 0.001))
    with pytest.raises(MeasurementError, match="no reading"):
        scale_reading(WeightData(np.array([]), 0.001))
    with pytest.raises(RocsError, match="resolution must be positive"):
        scale_reading(WeightData(np.array([0.1]), 0.0))
