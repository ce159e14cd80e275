"""The six physical property functions on hand-computed feature data."""

import math

import numpy as np
import pytest

from rocs.config import ExtractionConfig
from rocs.core.errors import RocsError
from rocs.features import BoundingBox, PressEvent, ScaleReading, SlidingOnset, TopPlane
from rocs.properties import flatness, heaviness, hollowness, rigidity, roughness, size
from rocs.properties.value import PropertyValue
from rocs.core.status import Status

P = ExtractionConfig()


def box(l, w, h):
    return BoundingBox(l, w, h, np.eye(3), 100)


def press(z0, z1):
    return PressEvent(10, 20, 1.0, 2.0, z0, z1, np.ones(3))


def test_size_is_normalised_by_the_largest_dimension():
    v = size.extract(box(0.10, 0.20, 0.05), P)
    assert v.status == Status.OK and v.value == (0.5, 1.0, 0.25)
    assert v.records() == {("size", "length"): (0.5, Status.OK, ""), ("size", "width"): (1.0, Status.OK, ""), ("size", "height"): (0.25, Status.OK, "")}
    assert size.extract(box(0.0, 0.0, 0.0), P).status == Status.FAILED


def test_flatness_ratio_and_rejection():
    accepted = TopPlane(plane_points=300, object_points=400, agreement=0.97, tilt=0.0, top=0.05)
    assert flatness.extract(accepted, P) == PropertyValue("flatness", (0.75,), Status.OK)
    rejected = TopPlane(300, 400, 0.80, 0.0, 0.05)
    v = flatness.extract(rejected, P)
    assert (v.value, v.status) == ((0.0,), Status.SANITIZED) and "80.0%" in v.reason and "95%" in v.reason
    stricter = ExtractionConfig(normal_agreement=0.99)
    assert flatness.extract(accepted, stricter).status == Status.SANITIZED


@pytest.mark.parametrize(
    ("h", "b", "expected", "status"),
    [
        (0.10, 0.01, 0.9, Status.OK),  # a cup with a 1 cm floor
        (0.10, 0.095, 0.0, Status.SANITIZED),  # 5 mm cavity: below the 1 cm rule
        (0.05, 0.07, 0.0, Status.SANITIZED),  # marker on top measured above the height
        (0.10, -0.002, 1.0, Status.SANITIZED),  # floor measured below the table
    ],
)
def test_hollowness(h, b, expected, status):
    v = hollowness.extract(hollowness.HollownessFeatures(h, b), P)
    assert v.status == status
    assert v.value[0] == pytest.approx(expected)


def test_hollowness_rule_threshold_is_the_parameter():
    features = hollowness.HollownessFeatures(0.10, 0.095)
    assert hollowness.extract(features, ExtractionConfig(hollowness_min_depth=0.004)).value[0] == pytest.approx(0.05)
    assert hollowness.extract(hollowness.HollownessFeatures(0.0, 0.0), P).status == Status.FAILED


def test_heaviness_is_the_reading_in_kilograms():
    assert heaviness.extract(ScaleReading(0.257, 0.001, 3), P) == PropertyValue("heaviness", (0.257,), Status.OK)


def test_rigidity_bounds():
    assert rigidity.extract(rigidity.RigidityFeatures(press(0.10, 0.09), 0.05), P).value[0] == pytest.approx(0.2)
    assert rigidity.extract(rigidity.RigidityFeatures(press(0.10, 0.10), 0.05), P) == PropertyValue("rigidity", (0.0,), Status.OK)
    rose = rigidity.extract(rigidity.RigidityFeatures(press(0.10, 0.101), 0.05), P)
    assert rose.status == Status.SANITIZED and rose.value == (0.0,)
    deep = rigidity.extract(rigidity.RigidityFeatures(press(0.10, 0.03), 0.05), P)
    assert deep.status == Status.SANITIZED and deep.value == (1.0,)
    assert rigidity.extract(rigidity.RigidityFeatures(press(0.1, 0.09), -1.0), P).status == Status.FAILED


def test_roughness_is_the_onset_angle_over_a_right_angle():
    v = roughness.extract(SlidingOnset(12, 0.0, math.pi / 8, 1.2), P)
    assert v.status == Status.OK and v.value[0] == pytest.approx(0.25)
    assert roughness.extract(SlidingOnset(3, 0.1, 0.1 + math.pi / 4, 0.3), P).value[0] == pytest.approx(0.5)


def test_property_value_invariants():
    with pytest.raises(RocsError, match="unknown physical property"):
        PropertyValue.ok("containment", 0.1)
    with pytest.raises(RocsError, match="expected 3 components"):
        PropertyValue.ok("size", 0.1)
    with pytest.raises(RocsError, match="failed value has no value"):
        PropertyValue("flatness", (0.1,), Status.FAILED, "x")
    assert PropertyValue.failed("size", "no box").records()[("size", "height")] == (None, Status.FAILED, "no box")
