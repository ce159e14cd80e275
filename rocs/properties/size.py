"""Size ``si = [l, w, h] / max(l, w, h)`` from the side camera's bounding box (paper Eq. 1)."""

from __future__ import annotations

from rocs.config import ExtractionConfig
from rocs.features.bbox import BoundingBox
from rocs.properties.value import PropertyValue

NAME = "size"


def extract(features: BoundingBox, params: ExtractionConfig) -> PropertyValue:
    """Normalise the box's extent by its largest dimension.

    Args:
        features: the object's box; length, width, height in metres.
        params: extraction parameters (size needs none beyond the box's).

    Returns:
        ``(length, width, height)`` in [0, 1], the largest equal to 1.
    """
    extent = features.extent
    largest = max(extent)
    if not largest > 0:
        return PropertyValue.failed(NAME, f"bounding box has no extent ({extent})")
    return PropertyValue.ok(NAME, *(max(0.0, e) / largest for e in extent))
