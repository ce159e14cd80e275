"""The absolute-scale RoCS extensions of the visual experiment (not in the paper).

From the same features as size, flatness and hollowness:

* ``extent`` (m): the side camera's box before size normalises it (length along the view,
  width across it, height). One side view sees only the object's front, so a round
  object's length is short by design (see :mod:`rocs.features.bbox`).
* ``top_area`` (m²): the outline of the top band (:func:`rocs.features.footprint.top_outline`).
* ``cavity_depth`` (m): ``h - b`` of hollowness; 0 below ``hollowness_min_depth``, the
  paper's sanitizing rule (a cavity shallower than 1 cm cannot be told from noise).
* ``capacity`` (ml): the cavity's opening area times its mean depth below the rim
  (:func:`rocs.features.footprint.cavity_volume`); 0 when the cavity depth is, by the same
  rule.

Each value is ok, sanitized or failed with its reason, like the ten properties.
"""

from __future__ import annotations

from dataclasses import dataclass

from rocs.config import ExtractionConfig
from rocs.core.errors import MeasurementError
from rocs.features.bbox import BoundingBox
from rocs.features.cavity import CavityFeatures
from rocs.features.clouds import Cloud
from rocs.features.footprint import cavity_volume, top_outline
from rocs.features.segmentation import Table
from rocs.properties.value import PropertyValue

# An object point is inside the cavity when this far below the rim: on a plate's sloping
# wall the outline then reaches within 4 mm of the rim (5 mm left out 8 % of its volume).
CAVITY_MARGIN = 0.0025  # m
ML_PER_CUBIC_METRE = 1e6


@dataclass(frozen=True)
class AbsoluteFeatures:
    """What the visual experiment's absolute values come from; ``None`` where a step failed.

    Attributes:
        box: the side camera's bounding box.
        cavity: the top camera's cavity markers.
        top_object: the object's points from the top camera.
        top_cloud: the top camera's whole cloud.
        top_table: the table in the top camera's view.
        failures: ``{step: reason}`` of the steps that failed (``side``, ``top``, ``cavity``).
    """

    box: BoundingBox | None
    cavity: CavityFeatures | None
    top_object: Cloud | None
    top_cloud: Cloud | None
    top_table: Table | None
    failures: dict[str, str]


def _why(features: AbsoluteFeatures, *steps: str) -> str:
    return next((features.failures[s] for s in steps if s in features.failures), "a needed measurement failed")


def extract(features: AbsoluteFeatures, params: ExtractionConfig) -> list[PropertyValue]:
    """The four absolute values of one visual observation, in :data:`rocs.properties.ABSOLUTE` order."""
    box = features.box
    extent = PropertyValue.ok("extent", *box.extent) if box is not None else PropertyValue.failed("extent", _why(features, "side"))
    top = features.top_object is not None and features.top_table is not None
    if top:
        try:
            area = PropertyValue.ok("top_area", top_outline(features.top_object, features.top_table, params.ransac_threshold).area)
        except MeasurementError as exc:
            area = PropertyValue.failed("top_area", f"top camera: {exc}")
    else:
        area = PropertyValue.failed("top_area", _why(features, "top"))
    return [extent, area, *_cavity(features, params, top)]


def _cavity(features: AbsoluteFeatures, params: ExtractionConfig, top: bool) -> list[PropertyValue]:
    box, cavity = features.box, features.cavity
    if box is None:
        reason = f"needs the object height: {_why(features, 'side')}"
        return [PropertyValue.failed("cavity_depth", reason), PropertyValue.failed("capacity", reason)]
    if cavity is None:
        reason = _why(features, "cavity", "top")
        return [PropertyValue.failed("cavity_depth", reason), PropertyValue.failed("capacity", reason)]
    depth = box.height - cavity.base
    if depth < params.hollowness_min_depth:
        reason = f"cavity depth h - b = {depth * 100:.1f} cm is below {params.hollowness_min_depth * 100:.1f} cm"
        return [PropertyValue.sanitized("cavity_depth", reason, 0.0), PropertyValue.sanitized("capacity", reason, 0.0)]
    depth_value = PropertyValue.ok("cavity_depth", depth)
    if not top:
        return [depth_value, PropertyValue.failed("capacity", _why(features, "top"))]
    try:
        volume = cavity_volume(features.top_object, features.top_cloud, features.top_table, box.height, CAVITY_MARGIN)
    except MeasurementError as exc:
        return [depth_value, PropertyValue.failed("capacity", str(exc))]
    return [depth_value, PropertyValue.ok("capacity", volume.volume * ML_PER_CUBIC_METRE)]
