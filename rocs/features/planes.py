"""The top-level plane of an object seen from above, and how many of its normals agree with it.

Paper (section 2, flatness): RANSAC extracts the object's top-level plane; the candidate is
accepted only if at least 95 % of its points' surface normals point the same way as the
plane's, which rejects round tops (a ball's cap is within the inlier band of some plane,
but its normals fan out). "Top-level" is taken literally: RANSAC runs on the object points
within one inlier distance of the object's top, and the plane's points are the top band's
points near it, so that a cup's cavity floor, which holds more points than its rim, is not
mistaken for the top of the cup. Normals come from neighbourhoods of a few centimetres
(``normal_radius``, 3 cm): at the twin's and the Xtion's depth noise (2 mm and 3 mm
quantisation steps at 1 m) smaller ones scatter by more than the tolerance on a flat face. Flatness counts the side
camera's points against the plane as well (``beside``; see :mod:`rocs.properties.flatness`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from rocs.features.clouds import Cloud, voxel_grid
from rocs.core.errors import MeasurementError
from rocs.features.segmentation import Table, ransac_plane, seeded_sample

_MIN_POINTS = 10
_MAX_NEIGHBOURS = 100
_NORMALS_SAMPLED = 2000


@dataclass(frozen=True)
class TopPlane:
    """The top-level plane candidate of an object.

    Attributes:
        plane_points: object points (depth pixels) at the top within the inlier distance
            of the plane.
        object_points: all object points (depth pixels).
        agreement: share of the plane points whose normal is within the angle tolerance
            of the plane normal, in [0, 1]; :func:`rocs.properties.flatness.extract`
            accepts the plane when it reaches ``normal_agreement``.
        tilt: angle between the plane normal and the table normal, radians.
        top: height of the object's highest point above the table, metres.
        on_plane: which object points are the plane points, boolean, shape
            (object_points,); None when not kept.
        beside_band_points, beside_points: the object's points as another camera sees
            them (``beside`` of :func:`top_level_plane`): in the top band within the inlier
            distance of this plane, and all; 0 when there is none.
        beside_agreement: share of the band points whose normal agrees with the plane's,
            which :attr:`flatness` counts as the plane's (0 when there is none).
        beside_in_band: which of the other camera's points are in the band, shape
            (beside_points,); None when there is none.
    """

    plane_points: int
    object_points: int
    agreement: float
    tilt: float
    top: float
    on_plane: np.ndarray | None = None
    beside_band_points: int = 0
    beside_points: int = 0
    beside_agreement: float = 0.0
    beside_in_band: np.ndarray | None = None

    @property
    def flatness(self) -> float:
        """Plane points over object points, over every view counted (paper Eq. 2)."""
        return (self.plane_points + self.beside_agreement * self.beside_band_points) / (self.object_points + self.beside_points)


def surface_normals(
    points: np.ndarray, radius: float, towards: np.ndarray, *, at: np.ndarray | None = None, queries: np.ndarray | None = None
) -> np.ndarray:
    """Unit surface normals by local PCA, oriented towards a viewpoint.

    The neighbourhood of a point is its nearest neighbours (at most 100) within
    ``radius``, as Open3D's hybrid search defines it; the normal is the direction of
    least spread. A k-d tree (scipy) and batched 3x3 eigen-decompositions do the work,
    several times faster than Open3D's ``estimate_normals`` here, and only for the points
    asked about.

    Args:
        points: the surface's points, shape (n, 3), metres.
        radius: neighbourhood radius, metres.
        towards: the viewpoint, shape (3,), metres.
        at: indices of the points whose normals are wanted (default: all).
        queries: instead of ``at``, positions (m, 3) whose normals the surface sampled by
            ``points`` is wanted at.

    Returns:
        Shape (len(at), 3) (or (m, 3), or (n, 3)).
    """
    points = np.asarray(points, dtype=np.float64)
    if queries is None:
        queries = points[np.arange(len(points)) if at is None else np.asarray(at)]
    queries = np.asarray(queries, dtype=np.float64).reshape(-1, 3)
    k = min(_MAX_NEIGHBOURS, len(points))
    dist, idx = cKDTree(points).query(queries, k=k, distance_upper_bound=radius)
    dist, idx = dist.reshape(len(queries), k), idx.reshape(len(queries), k)
    valid = np.isfinite(dist)
    neighbours = points[np.where(valid, idx, 0)]
    weight = valid[..., None].astype(np.float64)
    count = weight.sum(axis=1)
    centre = (neighbours * weight).sum(axis=1) / count
    centred = (neighbours - centre[:, None, :]) * weight
    scatter = centred.transpose(0, 2, 1) @ centred
    normals = np.linalg.eigh(scatter)[1][:, :, 0]
    # A point alone in its neighbourhood has no surface direction: leave it facing the viewer.
    lonely = count[:, 0] < 3
    view = np.asarray(towards, dtype=np.float64)[None] - queries
    normals[lonely] = view[lonely] / np.linalg.norm(view[lonely], axis=1, keepdims=True)
    flip = np.einsum("ij,ij->i", normals, view) < 0
    normals[flip] *= -1
    return normals


def top_level_plane(
    obj: Cloud,
    table: Table,
    *,
    leaf: float,
    threshold: float,
    iterations: int,
    seed: int,
    normal_radius: float,
    normal_angle: float,
    beside: Cloud | None = None,
) -> TopPlane:
    """Find the top-level plane of an object seen from above and measure its normals' agreement.

    Args:
        obj: the object's points from the top camera.
        table: the table under it.
        beside: the object's points as another camera sees them (the side camera), in the
            same world frame; they are counted as plane points (in the top band, near the
            plane and with an agreeing normal) or object points, but neither find the plane
            nor vote on its acceptance.
        leaf: voxel leaf of RANSAC and the normals, metres; points are counted per
            depth pixel.
        threshold: RANSAC inlier distance, metres (also the depth of the top band).
        iterations: RANSAC iterations.
        seed: RANSAC seed.
        normal_radius: neighbourhood radius of the surface normals, metres.
        normal_angle: a point's normal agrees with the plane within this angle, radians.
    """
    grid = voxel_grid(obj.points, leaf)
    voxels = grid.points
    if len(voxels) < _MIN_POINTS:
        raise MeasurementError(f"{obj.camera.name} camera: only {len(voxels)} object voxels, too few for a plane")
    height = table.height(voxels)
    top = float(height.max())
    in_band = height >= top - threshold
    if in_band.sum() < 3:
        raise MeasurementError(f"{obj.camera.name} camera: fewer than 3 points at the object's top")
    plane, _ = ransac_plane(voxels[in_band], threshold, iterations, seed)
    on_plane = in_band & (np.abs(plane.distance(voxels)) <= threshold)
    # The share of agreeing normals is a proportion: a seeded sample of the plane's voxels
    # estimates it to half a percent, at a fraction of the cost of every normal of a tray.
    tested = seeded_sample(np.nonzero(on_plane)[0], _NORMALS_SAMPLED, seed)
    share = 0.0
    # At most _MAX_NEIGHBOURS neighbours cover the radius only on a grid that coarse;
    # on the fine grid they would reach a fraction of it (2.5 mm voxels: 1.4 cm of 3).
    support_leaf = max(leaf, normal_radius * math.sqrt(math.pi / _MAX_NEIGHBOURS))
    if len(tested):
        support = voxel_grid(obj.points, support_leaf).points if support_leaf > leaf else voxels
        normals = surface_normals(support, normal_radius, obj.camera_centre, queries=voxels[tested])
        agrees = np.abs(normals @ plane.normal) >= np.cos(normal_angle)
        # Weighted by depth pixels, as a noise-free labelled render counts them.
        share = float(np.average(agrees, weights=grid.counts[tested]))
    plane_pixels = on_plane[grid.voxel_of_point]
    tilt = float(np.arccos(min(1.0, abs(float(plane.normal @ table.plane.normal)))))
    if beside is None:
        return TopPlane(int(plane_pixels.sum()), len(obj), share, tilt, top, plane_pixels)
    in_band = (table.height(beside.points) >= top - threshold) & (np.abs(plane.distance(beside.points)) <= threshold)
    # From the side camera's 21 deg the inlier band also takes in the upper 2 cm of the face
    # below the plane's edge (the top camera, straight above, sees no such face in its
    # band). Those points' normals lie across the plane's, so the share of band points
    # whose normals agree is the share that are the plane's; a seeded sample estimates it.
    checked = seeded_sample(np.nonzero(in_band)[0], _NORMALS_SAMPLED, seed)
    beside_share = 0.0
    if len(checked):
        side_support = voxel_grid(beside.points, support_leaf).points
        normals = surface_normals(side_support, normal_radius, beside.camera_centre, queries=beside.points[checked])
        beside_share = float(np.mean(np.abs(normals @ plane.normal) >= np.cos(normal_angle)))
    return TopPlane(int(plane_pixels.sum()), len(obj), share, tilt, top, plane_pixels, int(in_band.sum()), len(beside), beside_share, in_band)
