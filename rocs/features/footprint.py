"""Absolute-scale features of the top camera's view: the top's outline area and the cavity's volume.

Both are RoCS extensions (not in the paper), measured on the object points of the top
camera that the flatness step segments, in the table frame:

* **top area** (m²): the area of the horizontal outline of the object's *top band*, the
  points within the inlier distance ``band`` of its top (the band the top-level plane is
  fitted to, see :mod:`rocs.features.planes`): a tray's or a box's top face, a plate's or a
  cup's rim outline. The outline is the convex hull of the band's points projected on the
  table, grown by half a pixel's footprint all round (each depth pixel stands for a square
  of that size centred on its point; without it a 5 cm rim would lose 4 % of its area).
* **cavity volume** (m³): the opening's area times the mean depth below the rim seen
  through it, summed pixel by pixel: ``V = sum over opening pixels of (h - z_p) a_p``, with
  ``h`` the rim's height, ``z_p`` the height of the surface pixel ``p`` sees and ``a_p`` the
  pixel's footprint on the rim's plane. The opening is the region around the cavity
  marker more than ``margin`` below the rim, closed by the rim. For a vessel seen from
  above, every ray through the opening ends on the cavity's floor or inner wall, so this is
  the cavity's volume whatever its shape (frusta and bowls need no shape model). What it
  misses: floor hidden behind the near rim when the camera looks in at an angle (the far
  wall is seen instead, higher up: an underestimate growing with the offset from the
  optical axis and the depth), the cavity's top ``margin`` (a thin ring), and the error of
  ``h`` times the opening's area (1 mm on a plate's 2 cm depth is 5 %). A handle lower than
  the rim widens the hull, and the table seen beside it counts as cavity (an overestimate).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError

from rocs.core.errors import MeasurementError
from rocs.features.clouds import Cloud
from rocs.features.segmentation import Table

_MIN_POINTS = 10


@dataclass(frozen=True)
class Outline:
    """A convex outline on the table.

    Attributes:
        area: its area, m².
        points: how many depth pixels it was drawn around.
        equations: the hull's half-planes ``a x + b y + c <= 0`` in the table frame's
            (x, y), shape (k, 3), before the growth by half a pixel.
        grow: how far the outline was grown, metres (half a pixel's footprint).
    """

    area: float
    points: int
    equations: np.ndarray
    grow: float

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Which of the table-frame points ``xy`` (shape (n, 2)) lie inside, shape (n,).

        A point is inside when ``a x + b y + c <= grow`` for every half-plane. The
        half-planes are tested one after another on the points still inside, those facing
        +-x and +-y first: they cut a whole top view (3x10^5 points) down to the outline's
        bounding quadrilateral, so the others see a few thousand points (the test over
        every point and half-plane was 0.1 s per cavity). Each offset is computed
        elementwise, the same way whichever points are tested with it, so a point's
        answer does not depend on the others (a BLAS product's rounding does).
        """
        xy = np.asarray(xy, dtype=np.float64)
        x, y = xy[:, 0], xy[:, 1]
        a, b, c = self.equations[:, 0], self.equations[:, 1], self.equations[:, 2]
        extremes = [int(np.argmax(a)), int(np.argmin(a)), int(np.argmax(b)), int(np.argmin(b))]
        order = list(dict.fromkeys(extremes)) + [i for i in range(len(a)) if i not in extremes]
        first = order[0]
        inside = np.flatnonzero(x * a[first] + y * b[first] + c[first] <= self.grow)
        for i in order[1:]:
            if len(inside) == 0:
                break
            inside = inside[x[inside] * a[i] + y[inside] * b[i] + c[i] <= self.grow]
        mask = np.zeros(len(xy), dtype=bool)
        mask[inside] = True
        return mask


@dataclass(frozen=True)
class CavityVolume:
    """The cavity seen from above.

    Attributes:
        volume: the volume between the rim's plane and the surface seen through the
            opening, m³.
        opening: the opening's outline area, m².
        mean_depth: mean depth below the rim seen through the opening, metres.
        pixels: depth pixels seen in the opening.
    """

    volume: float
    opening: float
    mean_depth: float
    pixels: int


def table_xy(points: np.ndarray, table: Table) -> np.ndarray:
    """Points in two orthonormal axes of the table plane, shape (n, 2), metres."""
    normal = table.plane.normal
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a = np.cross(normal, helper)
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    return np.column_stack([points @ a, points @ b])


def outline(xy: np.ndarray, grow: float) -> Outline:
    """The convex outline of table-frame points grown by ``grow`` metres all round.

    The area of a convex polygon grown by ``g`` is ``A + P g + π g²`` (Steiner's formula),
    ``P`` its perimeter.

    Raises:
        MeasurementError: fewer than 10 points, or all of them on one line.
    """
    if len(xy) < _MIN_POINTS:
        raise MeasurementError(f"only {len(xy)} points, too few for an outline")
    try:
        hull = ConvexHull(xy)
    except QhullError:
        raise MeasurementError("the points lie on one line: no outline") from None
    # In 2-D, scipy's ConvexHull calls the area "volume" and the perimeter "area".
    area = float(hull.volume + hull.area * grow + np.pi * grow**2)
    return Outline(area, len(xy), hull.equations, grow)


def _half_pixel(cloud: Cloud, mask: np.ndarray) -> float:
    return 0.5 * float(np.median(cloud.footprint()[mask]))


def top_outline(obj: Cloud, table: Table, band: float) -> Outline:
    """The outline of the object's top band (points within ``band`` metres of its top).

    Args:
        obj: the object's points from the top camera.
        table: the table under it.
        band: depth of the top band, metres (the top-level plane's inlier distance).
    """
    height = table.height(obj.points)
    in_band = height >= float(height.max()) - band
    return outline(table_xy(obj.points[in_band], table), _half_pixel(obj, in_band))


def cavity_volume(obj: Cloud, cloud: Cloud, table: Table, rim: float, margin: float) -> CavityVolume:
    """The cavity's volume below the rim at height ``rim``.

    The opening is the convex outline (grown by half a pixel) of the object's points more
    than ``margin`` below the rim: the inner walls and the floor seen through the opening.
    Every pixel of the whole top cloud inside it counts, not only the object's points: a
    thin floor lies within the table's margin and is not an object point. Each pixel stands
    for its ray's footprint on the rim's plane, the column of the cavity above the point it
    sees.

    Args:
        obj: the object's points from the top camera.
        cloud: the top camera's whole cloud (valid depth pixels), world frame.
        table: the table under the object.
        rim: the rim's height above the table, metres (the side camera's box height).
        margin: an object point is inside the cavity when more than this below the rim,
            metres.

    Raises:
        MeasurementError: too few object points below the rim to outline an opening.
    """
    below = table.height(obj.points) < rim - margin
    try:
        opening = outline(table_xy(obj.points[below], table), _half_pixel(obj, below) if below.any() else 0.0)
    except MeasurementError as exc:
        raise MeasurementError(f"{obj.camera.name} camera: no cavity opening below the rim: {exc}") from None
    height = table.height(cloud.points)
    seen = opening.contains(table_xy(cloud.points, table))
    cam = cloud.camera
    # The ray from the camera through a pixel crosses the rim's plane at the fraction t of
    # its way to the point it sees; its footprint there is (t z / f)^2 on a fronto-parallel
    # plane, divided by the cosine between the optical axis and the table normal.
    camera_height = float(table.height(cloud.camera_centre[None])[0])
    t = (camera_height - rim) / (camera_height - height[seen])
    axis = np.asarray(cam.world_from_camera, dtype=np.float64)[:3, 2]
    tilt = max(abs(float(axis @ table.plane.normal)), 1e-6)
    z = cloud.footprint()[seen] * 0.5 * (cam.fx + cam.fy)  # each point's camera-frame depth
    areas = (t * z) ** 2 / (cam.fx * cam.fy) / tilt
    # Pixels without depth inside the opening stand for the mean of those seen: the opening's
    # area is its outline's, the depth the seen pixels' mean.
    mean_depth = float(np.average(rim - height[seen], weights=areas)) if seen.any() else 0.0
    return CavityVolume(opening.area * max(mean_depth, 0.0), opening.area, mean_depth, int(seen.sum()))
