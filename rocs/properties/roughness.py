"""Roughness ``ro = |a_i - a_r| / (pi / 2)`` (paper Eq. 6)."""

from __future__ import annotations

import math

from rocs.config import ExtractionConfig
from rocs.features.ramp import SlidingOnset
from rocs.properties.value import PropertyValue

NAME = "roughness"


def extract(features: SlidingOnset, params: ExtractionConfig) -> PropertyValue:
    """The sliding-onset angle over a right angle.

    Args:
        features: the ramp angles at the start and when the hidden marker was first seen.
        params: unused.
    """
    value = abs(features.initial_angle - features.angle) / (math.pi / 2)
    if value > 1:
        return PropertyValue.sanitized(NAME, f"ramp angle {math.degrees(features.angle):.1f} deg is beyond 90 deg; held at 1", 1.0)
    return PropertyValue.ok(NAME, value)
