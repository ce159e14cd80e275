"""Hollowness ``ho = (h - b) / h`` (paper Eq. 3).

``h`` is the object's height from the side camera's box, ``b`` the cavity floor's height
above the table from the top camera's markers (see :mod:`rocs.features.cavity`).
Sanitizing rule (paper): when ``h - b`` is below 1 cm the cavity cannot be told from sensor
noise and hollowness is 0. ``b`` below the table (noise on an object with a very thin floor)
would give ``ho > 1``; the value is then held at 1, also recorded as sanitized.
"""

from __future__ import annotations

from dataclasses import dataclass

from rocs.config import ExtractionConfig
from rocs.properties.value import PropertyValue

NAME = "hollowness"


@dataclass(frozen=True)
class HollownessFeatures:
    """What hollowness is computed from.

    Attributes:
        height: ``h``, the object's height, metres.
        base: ``b``, the cavity floor's (or closed top's) height above the table, metres.
    """

    height: float
    base: float


def extract(features: HollownessFeatures, params: ExtractionConfig) -> PropertyValue:
    """Hollowness from the height and the cavity floor's height.

    Args:
        features: height and cavity-floor height.
        params: ``hollowness_min_depth``, the 1 cm of the sanitizing rule.
    """
    h, b = features.height, features.base
    if not h > 0:
        return PropertyValue.failed(NAME, f"object height {h} m is not positive")
    depth = h - b
    if depth < params.hollowness_min_depth:
        return PropertyValue.sanitized(
            NAME, f"cavity depth h - b = {depth * 100:.1f} cm is below {params.hollowness_min_depth * 100:.1f} cm", 0.0
        )
    if b < 0:
        return PropertyValue.sanitized(NAME, f"cavity floor measured {-b * 1000:.1f} mm below the table; held at 1", 1.0)
    return PropertyValue.ok(NAME, depth / h)
