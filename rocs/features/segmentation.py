"""Table-top segmentation: the table plane by RANSAC, the table frame, the object's points.

The paper's parameters (section 4.1): a voxel grid of 0.0025 m leaf before RANSAC, at most
10^4 iterations, 0.02 m inlier distance. RANSAC itself is a seeded numpy implementation (see :func:`ransac_plane`). The 0.02 m band finds the table robustly but is
too wide to separate objects from it (a plate is about 2 cm tall), so the RANSAC plane is
refined by least squares on its tight inliers and objects begin a few noise widths above
the refined plane.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from rocs.core.errors import RocsError
from rocs.features.clouds import Cloud, voxel_grid
from rocs.core.errors import MeasurementError

# RANSAC hypotheses scored together: one (n, batch) distance matrix at a time.
_RANSAC_BATCH = 16
_RANSAC_SCORED = 4000
# Voxels the table is searched and refined on: a seeded sample of this many fixes the
# plane of a table with 2 mm depth noise to about 15 micrometres (2 mm / sqrt(n)), at a
# tenth of the cost of the 2x10^5 voxels of a 640x480 view. (A table must then hold at
# least _MIN_TABLE_POINTS of the sample, 0.25 % of the view.)
_TABLE_POINTS = 20_000
# Fewest points a RANSAC plane needs to be taken for the table.
_MIN_TABLE_POINTS = 50
# Planes tried before giving up on finding one through the reference marker (the floor or
# a wall may hold more points than the table in a wide view).
_MAX_PLANES = 4
# Objects start this many table-noise standard deviations above the plane, and never
# closer than _MIN_MARGIN: below that a depth sensor's quantisation steps look like objects.
_MARGIN_SIGMAS = 4.0
_MIN_MARGIN = 0.002


@dataclass(frozen=True)
class Plane:
    """A plane ``normal . p + offset = 0`` in the world frame.

    Attributes:
        normal: unit normal, shape (3,).
        offset: metres.
    """

    normal: np.ndarray
    offset: float

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances of points (shape (n, 3)) along the normal, shape (n,), metres."""
        return np.asarray(points, dtype=np.float64) @ self.normal + self.offset


@dataclass(frozen=True)
class Table:
    """The table plane with its normal pointing up, and how noisy its points are.

    Attributes:
        plane: the refined plane, normal towards the camera's side (up).
        noise: RMS distance of the table points from the plane, metres.
        margin: height above the plane where object points begin, metres.
    """

    plane: Plane
    noise: float
    margin: float

    def height(self, points: np.ndarray) -> np.ndarray:
        """Height of points above the table, shape (n,), metres."""
        return self.plane.distance(points)


def _fit(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares plane: centroid and unit normal (smallest eigenvector of the scatter)."""
    centre = points.mean(axis=0)
    centred = points - centre
    return centre, np.linalg.eigh(centred.T @ centred)[1][:, 0]


def seeded_sample(points: np.ndarray, size: int, seed: int | np.random.Generator) -> np.ndarray:
    """At most ``size`` of the points (rows of an array), a seeded sample kept in their order.

    ``seed`` may be a generator already in use, which then draws the sample and goes on
    from there; a set that is small enough is returned whole without drawing from it.
    """
    if len(points) <= size:
        return points
    return points[np.sort(np.random.default_rng(seed).choice(len(points), size, replace=False))]


def ransac_plane(points: np.ndarray, threshold: float, iterations: int, seed: int, *, confidence: float = 1 - 1e-8) -> tuple[Plane, np.ndarray]:
    """Fit a plane by RANSAC, seeded: same points and seed, same plane.

    Open3D's ``segment_plane`` is not reproducible with a fixed seed (Open3D 0.20 returned
    two different planes in six identical calls here), so the sampling is numpy's seeded
    generator. As in PCL and Open3D, the iteration count is a maximum: sampling stops once
    a better plane has become improbable at ``confidence``, and the best hypothesis is
    refitted by least squares on its inliers.

    Args:
        points: shape (n, 3), metres, n >= 3.
        threshold: inlier distance, metres.
        iterations: maximum number of hypotheses.
        seed: seed of the sampling.
        confidence: probability of having drawn one all-inlier sample when stopping early.

    Returns:
        ``(plane, inliers)``, inliers a boolean mask of shape (n,).
    """
    points = np.asarray(points, dtype=np.float64)
    n = len(points)
    if n < 3:
        raise MeasurementError(f"a plane needs at least 3 points, got {n}")
    rng = np.random.default_rng(seed)
    # Hypotheses are scored on a fixed random subset: the inlier share of a large cloud is
    # estimated to within a percent by a few thousand points, at a fraction of the cost.
    scored = seeded_sample(points, _RANSAC_SCORED, rng)
    best_count, best_normal, best_offset = -1, None, 0.0
    needed, done = iterations, 0
    while done < min(iterations, needed):
        m = min(_RANSAC_BATCH, iterations - done)
        a, b, c = (points[i] for i in rng.integers(0, n, size=(3, m)))
        normals = np.cross(b - a, c - a)
        norms = np.linalg.norm(normals, axis=1)
        valid = norms > 1e-12
        normals[valid] /= norms[valid, None]
        offsets = -np.einsum("ij,ij->i", normals, a)
        counts = (np.abs(scored @ normals.T + offsets) <= threshold).sum(axis=0)
        counts[~valid] = -1
        j = int(np.argmax(counts))
        if counts[j] > best_count:
            best_count, best_normal, best_offset = int(counts[j]), normals[j].copy(), float(offsets[j])
            share = best_count / len(scored)
            if share >= 1.0:
                needed = 0
            elif share > 0:
                needed = int(np.ceil(np.log(1 - confidence) / np.log(1 - share**3)))
        done += m
    if best_normal is None:
        raise MeasurementError(f"RANSAC found no plane among {n} points (all samples degenerate)")
    inliers = np.abs(points @ best_normal + best_offset) <= threshold
    if inliers.sum() >= 3:
        centre, normal = _fit(points[inliers])
        if normal @ best_normal < 0:
            normal = -normal
        best_normal, best_offset = normal, float(-normal @ centre)
        inliers = np.abs(points @ best_normal + best_offset) <= threshold
    return Plane(best_normal, best_offset), inliers


def refine_plane(points: np.ndarray, plane: Plane, band: float, rounds: int = 3) -> tuple[Plane, float]:
    """Least-squares refit of a plane on the points near it, shrinking the band each round.

    Args:
        points: shape (n, 3), metres.
        plane: starting plane.
        band: initial inlier half-width, metres.
        rounds: refits, each keeping points within 3 robust standard deviations.

    Returns:
        ``(plane, noise)``: the refined plane (normal sign kept) and the RMS distance of
        its inliers (within the last band), metres.
    """
    noise = band / 3.0
    for _ in range(rounds):
        near = np.abs(plane.distance(points)) < max(3.0 * noise, 1e-4)
        if near.sum() < 3:
            break
        inliers = points[near]
        centre, normal = _fit(inliers)
        if normal @ plane.normal < 0:
            normal = -normal
        plane = Plane(normal, float(-normal @ centre))
        residual = plane.distance(inliers)
        # RMS, not the median absolute deviation: a depth sensor's quantisation puts a flat
        # table on two or three depth levels, and the MAD of such data is a whole step.
        noise = max(float(np.sqrt(np.mean(residual**2))), 1e-5)
    return plane, noise


def find_table(cloud: Cloud, anchor: np.ndarray, *, leaf: float, threshold: float, iterations: int, seed: int) -> Table:
    """The table plane: the largest RANSAC plane that passes through ``anchor``.

    Args:
        cloud: the camera's cloud (world frame).
        anchor: a point known to lie on the table (the reference marker's centre), shape
            (3,), metres.
        leaf: voxel leaf before RANSAC, metres.
        threshold: RANSAC inlier distance, metres.
        iterations: RANSAC iterations.
        seed: RANSAC seed.
    """
    anchor = np.asarray(anchor, dtype=np.float64)
    if anchor.shape != (3,):
        raise RocsError(f"table anchor must be a 3-vector, got shape {anchor.shape}")
    voxels = seeded_sample(voxel_grid(cloud.points, leaf).points, _TABLE_POINTS, seed)
    remaining = voxels
    for attempt in range(_MAX_PLANES):
        if len(remaining) < _MIN_TABLE_POINTS:
            break
        plane, inliers = ransac_plane(remaining, threshold, iterations, seed + attempt)
        if inliers.sum() < _MIN_TABLE_POINTS:
            break
        if abs(plane.distance(anchor[None])[0]) <= threshold:
            if plane.distance(cloud.camera_centre[None])[0] < 0:
                plane = Plane(-plane.normal, -plane.offset)
            plane, noise = refine_plane(voxels, plane, threshold)
            return Table(plane, noise, max(_MARGIN_SIGMAS * noise, _MIN_MARGIN))
        remaining = remaining[~inliers]
    raise MeasurementError(f"{cloud.camera.name} camera: no plane through the reference marker (table not found)")


def _plane_axes(normal: np.ndarray) -> np.ndarray:
    """Two unit axes spanning a plane and its normal, rows of shape (3, 3)."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    a = np.cross(normal, helper)
    a /= np.linalg.norm(a)
    return np.vstack([a, np.cross(normal, a), normal])


def view_axes(table: Table, view_direction: np.ndarray) -> np.ndarray:
    """Axes of the table frame: the view direction along the table, across it, and up.

    Args:
        table: the table.
        view_direction: the camera's optical axis in the world frame, shape (3,).

    Returns:
        Shape (3, 3), rows ``(length axis, width axis, normal)``, a right-handed frame.
    """
    normal = table.plane.normal
    along = np.asarray(view_direction, dtype=np.float64) - (np.asarray(view_direction) @ normal) * normal
    if np.linalg.norm(along) < 1e-6:
        raise MeasurementError("the camera looks straight down at the table: no view direction along it")
    along /= np.linalg.norm(along)
    across = np.cross(normal, along)
    return np.vstack([along, across, normal])


def object_points(cloud: Cloud, table: Table, centre: np.ndarray, *, radius: float, max_height: float, cluster_distance: float) -> Cloud:
    """The object's points: above the table, near the reference marker, one piece.

    Args:
        cloud: the camera's cloud.
        table: the table under the object.
        centre: the reference marker's centre, shape (3,), metres; the ROI is a vertical
            cylinder of ``radius`` around it.
        radius: ROI radius, metres.
        max_height: ROI top above the table, metres.
        cluster_distance: points closer than this belong to one piece, metres.

    Returns:
        The ROI's largest piece whose footprint on the table is connected, at full
        resolution.
    """
    height = table.height(cloud.points)
    # Most of a view is the table itself: the height test first leaves few points to test
    # for the radius.
    above = np.nonzero((height > table.margin) & (height < max_height))[0]
    offset = cloud.points[above] - np.asarray(centre, dtype=np.float64)
    offset -= np.outer(offset @ table.plane.normal, table.plane.normal)
    candidates = cloud.subset(above[np.linalg.norm(offset, axis=1) < radius])
    if len(candidates) == 0:
        raise MeasurementError(f"{cloud.camera.name} camera: no points above the table within {radius} m of the reference marker")
    # Connectivity is judged on the table: seen from above, a cup's rim and its cavity floor
    # are centimetres apart in height with hardly a point between them, but one object
    # standing on the table covers one connected footprint. The footprint is rasterised in
    # cells of cluster_distance / sqrt(2), so that 8-connected cells hold points at most
    # about cluster_distance apart, and labelled (scipy), which is much faster than DBSCAN.
    axes = _plane_axes(table.plane.normal)
    flat = candidates.points @ axes[:2].T
    cell = cluster_distance / np.sqrt(2.0)
    ij = np.floor((flat - flat.min(axis=0)) / cell).astype(np.int64)
    raster = np.zeros(ij.max(axis=0) + 1, dtype=bool)
    raster[ij[:, 0], ij[:, 1]] = True
    labelled, count = ndimage.label(raster, structure=np.ones((3, 3), dtype=bool))
    labels = labelled[ij[:, 0], ij[:, 1]] - 1
    if count == 0:
        raise MeasurementError(f"{cloud.camera.name} camera: object points form no cluster")
    # The largest piece by the points it holds: that is what was seen of the object.
    keep = labels == int(np.argmax(np.bincount(labels, minlength=count)))
    return candidates.subset(keep)
