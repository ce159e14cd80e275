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
from rocs.features.errors import MeasurementError
from rocs.features.segmentation import Table, view_axes

# Fewest object points that make a box worth reporting.
_MIN_POINTS = 30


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
    highest point's height, not max - min of points that the table segmentation already
    cut at its margin.

    Args:
        obj: the object's points from one camera.
        table: the table the object stands on.
        edge_correction: a depth image samples a surface at pixel centres, so the outermost
            points lie on average half a pixel inside the silhouette on each side; add that
            half pixel (at the extreme point's depth) to each horizontal end and to the top.

    Returns:
        The box.
    """
    if len(obj) < _MIN_POINTS:
        raise MeasurementError(f"{obj.camera.name} camera: only {len(obj)} object points, too few for a bounding box")
    view = np.asarray(obj.camera.world_from_camera, dtype=np.float64)[:3, 2]
    axes = view_axes(table, view)
    coords = obj.points @ axes.T
    coords[:, 2] = table.height(obj.points)
    lo_i, hi_i = coords.argmin(axis=0), coords.argmax(axis=0)
    lo, hi = coords[lo_i, [0, 1, 2]], coords[hi_i, [0, 1, 2]]
    extent = hi - lo
    height = hi[2]
    if edge_correction:
        half = 0.5 * obj.footprint()
        # Along the view direction the ends are seen edge-on or as depth, not silhouette,
        # so only the width and the top get the half-pixel.
        extent[1] += half[lo_i[1]] + half[hi_i[1]]
        height += half[hi_i[2]]
    return BoundingBox(float(extent[0]), float(extent[1]), float(height), axes, len(obj))
