"""Rigidity ``ri = def / h`` with ``def = z(t0) - z(t1)`` (paper Eq. 5).

``def`` is how far the end effector moved down between first contact and the effort
limit, ``h`` the object's height from the visual experiment. The value is bounded to
[0, 1] as the paper argues; a measurement outside it (the tool rising after contact, or
sinking further than the measured height) is held at the bound and recorded as sanitized.
"""

from __future__ import annotations

from dataclasses import dataclass

from rocs.config import ExtractionConfig
from rocs.features.contact import PressEvent
from rocs.properties.value import PropertyValue

NAME = "rigidity"


@dataclass(frozen=True)
class RigidityFeatures:
    """What rigidity is computed from.

    Attributes:
        press: the press's contact and stop.
        height: the object's height, metres.
    """

    press: PressEvent
    height: float


def extract(features: RigidityFeatures, params: ExtractionConfig) -> PropertyValue:
    """Deformation over height.

    Args:
        features: the press event and the object's height.
        params: unused beyond what found the press event.
    """
    h = features.height
    if not h > 0:
        return PropertyValue.failed(NAME, f"object height {h} m is not positive")
    deformation = features.press.deformation
    if deformation < 0:
        return PropertyValue.sanitized(NAME, f"the tool rose {-deformation * 1000:.1f} mm between contact and stop; held at 0", 0.0)
    if deformation > h:
        return PropertyValue.sanitized(NAME, f"deformation {deformation * 1000:.1f} mm exceeds the height {h * 1000:.1f} mm; held at 1", 1.0)
    return PropertyValue.ok(NAME, deformation / h)
