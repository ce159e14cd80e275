"""The object's axis-aligned bounding box in the table frame of the side camera.

The paper (section 2, size): the object cloud is transformed so that z is the table
normal, then the box is axis-aligned. Which horizontal axes: length along the side
camera's view direction, width across it. One lateral view sees only the object's front,
so the length is short by design (half the depth of a cylinder, the front face only of a
box seen head-on); the accuracy report quantifies this.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.features.clouds import Cloud
from rocs.core.errors import MeasurementError
from rocs.features.segmentation import Table, view_axes

# Fewest object points that make a box worth reporting.
_MIN_POINTS = 30
_TOP_BAND = 0.01
_TOP_QUANTILE = 0.98


@dataclass(frozen=True)
class BoundingBox:
    """An axis-aligned box in the table frame.

    Attributes:
        length: extent along the view direction, metres.
        width: extent across it, metres.
        height: from the table up to the highest object point, metres.
        axes: rows (length axis, width axis, up), shape (3, 3), world frame.
        points: object points used, shape (n,).
    """

    length: float
    width: float
    height: float
    axes: np.ndarray
    points: int

    @property
    def extent(self) -> tuple[float, float, float]:
        """``(length, width, height)``, metres."""
        return (self.length, self.width, self.height)


def bounding_box(obj: Cloud, table: Table, *, edge_correction: bool = True) -> BoundingBox:
    """The box of an object's points, in the table frame of the camera that saw them.

    The object stands on the table, so its box starts at the plane: the height is the
    top's height above it (see :func:`_top`), not max - min of points that the table
    segmentation already cut at its margin.

    Args:
        obj: the object's points from one camera.
        table: the table the object stands on.
        edge_correction: a depth image samples a surface at pixel centres, so the outermost
            points lie on average half a pixel inside the silhouette on each side; add that
            half pixel (at the extreme point's depth) to both ends of the width.

    Returns:
        The box.
    """
    if len(obj) < _MIN_POINTS:
        raise MeasurementError(f"{obj.camera.name} camera: only {len(obj)} object points, too few for a bounding box")
    view = np.asarray(obj.camera.world_from_camera, dtype=np.float64)[:3, 2]
    axes = view_axes(table, view)
    coords = obj.points @ axes.T
    height = table.height(obj.points)
    lo_i, hi_i = coords[:, :2].argmin(axis=0), coords[:, :2].argmax(axis=0)
    extent = coords[hi_i, [0, 1]] - coords[lo_i, [0, 1]]
    if edge_correction:
        half = 0.5 * obj.footprint()
        # Along the view direction the ends are seen as depth, not silhouette, so only the
        # width gets the half-pixel.
        extent[1] += half[lo_i[1]] + half[hi_i[1]]
    return BoundingBox(float(extent[0]), float(extent[1]), _top(height, table.noise), axes, len(obj))


def _top(height: np.ndarray, noise: float) -> float:
    """The object's top height from its points' heights.

    The single highest point overshoots by the depth noise's extreme (several noise widths
    over the thousands of points of a top face). Instead: the 98th percentile of the
    points within 1 cm of the highest one marks the summit region, and the top is the
    median of the points within three noise widths below that mark. On a flat top those are
    the face's own points, whose median is the face; on a round top, whose points thin out
    towards the summit, it lies about a noise width below it. ``noise`` is the table's, seen
    by the same camera at a similar angle.
    """
    near = height[height >= height.max() - _TOP_BAND]
    mark = float(np.quantile(near, _TOP_QUANTILE))
    return float(np.median(near[near >= mark - 3.0 * noise]))
