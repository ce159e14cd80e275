"""Flatness ``fl = |p| / |o|`` from the top-level plane (paper Eq. 2).

Sanitizing rule (paper): a candidate plane whose points' normals agree with it for fewer
than 95 % of them is rejected, and flatness is 0.
"""

from __future__ import annotations

from rocs.config import ExtractionConfig
from rocs.features.planes import TopPlane
from rocs.properties.value import PropertyValue

NAME = "flatness"


def extract(features: TopPlane, params: ExtractionConfig) -> PropertyValue:
    """Plane points over object points, or 0 when the plane is rejected.

    Args:
        features: the top-level plane candidate and the object's point count.
        params: ``normal_agreement``, the share of agreeing normals a plane needs.
    """
    if features.object_points <= 0:
        return PropertyValue.failed(NAME, "no object points seen from the top camera")
    if features.agreement < params.normal_agreement:
        return PropertyValue.sanitized(
            NAME,
            f"top-level plane rejected: {features.agreement:.1%} of its points' normals agree, "
            f"fewer than {params.normal_agreement:.0%}",
            0.0,
        )
    return PropertyValue.ok(NAME, min(1.0, features.plane_points / features.object_points))
