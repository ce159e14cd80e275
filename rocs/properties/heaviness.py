"""Heaviness ``he = scale(o)`` (paper Eq. 4), in kilograms like the published data."""

from __future__ import annotations

from rocs.config import ExtractionConfig
from rocs.features.scale import ScaleReading
from rocs.properties.value import PropertyValue

NAME = "heaviness"


def extract(features: ScaleReading, params: ExtractionConfig) -> PropertyValue:
    """Heaviness is the scale reading.

    Args:
        features: the settled scale reading, kilograms.
        params: unused; heaviness is the reading itself.
    """
    if not features.mass > 0:
        return PropertyValue.failed(NAME, f"scale reading {features.mass} kg is not positive")
    return PropertyValue.ok(NAME, features.mass)
