"""Flatness ``fl = |p| / |o|`` from the top-level plane (paper Eq. 2).

The paper defines flatness as the area of an object's greatest plane over its overall
surface area. From straight above a prism shows nothing but its top, so the top camera
alone would give every box, book and tray 1. The object's points are counted over both
cameras' views: the top camera finds the plane and tests its normals
(:func:`rocs.features.top_level_plane`); the side camera's points count as plane points
where they lie in the top band near that plane with normals along its own (the band also
takes in the upper 2 cm of the face below the top's edge, which the side camera sees), and
as object points otherwise. The real robot's values say it counted so: with the side camera
e = 21 deg above the table, a box l deep along the side camera's axis, w wide and h high
shows ``(1 + sin e) l w`` of top against ``cos e h w`` of front face, so
``fl = l / (l + 0.684 h)``. Over the 60 books, boxes, sponges and trays of the RoCS dataset
this prediction, with no parameter fitted, has a correlation of 0.97 with the published
instance means and a mean error of 0.059 (``tests/dataset/test_dataset_flatness_views.py``).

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
    return PropertyValue.ok(NAME, min(1.0, features.flatness))
