"""The top-level plane of an object seen from above, and the normal-agreement test.

Paper (section 2, flatness): RANSAC extracts the object's top-level plane; the candidate is
accepted only if at least 95 % of its points' surface normals point the same way as the
plane's, which rejects round tops (a ball's cap is within the inlier band of some plane,
but its normals fan out). "Top-level" is taken literally: RANSAC runs on the object points
within one inlier distance of the object's top, and the plane's points are the top band's
points near it, so that a cup's cavity floor, which holds more points than its rim, is not
mistaken for the top of the cup. Normals come from neighbourhoods of about 2 cm: at the
twin's and the Xtion's depth noise (2 mm and 3 mm quantisation steps at 1 m) smaller ones
scatter by more than the tolerance on a perfectly flat face.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from rocs.features.clouds import Cloud, voxel_grid
from rocs.features.errors import MeasurementError
from rocs.features.segmentation import Table, ransac_plane

_MIN_POINTS = 10
_MAX_NEIGHBOURS = 100


@dataclass(frozen=True)
class TopPlane:
    """The top-level plane candidate of an object.

    Attributes:
        plane_points: object points (depth pixels) at the top within the inlier distance
            of the plane.
        object_points: all object points (depth pixels).
        agreement: share of the plane points whose normal is within the angle tolerance
            of the plane normal, in [0, 1].
        accepted: whether ``agreement`` reached the required share.
        tilt: angle between the plane normal and the table normal, radians.
        top: height of the object's highest point above the table, metres.
    """

    plane_points: int
    object_points: int
    agreement: float
    accepted: bool
    tilt: float
    top: float


def surface_normals(points: np.ndarray, radius: float, towards: np.ndarray) -> np.ndarray:
    """Unit surface normals by local PCA (Open3D), oriented towards a viewpoint.

    Args:
        points: shape (n, 3), metres.
        radius: neighbourhood radius, metres (at most 100 neighbours).
        towards: the viewpoint, shape (3,), metres.

    Returns:
        Shape (n, 3).
    """
    pcd = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(np.asarray(points, dtype=np.float64)))
    pcd.estimate_normals(o3d.geometry.KDTreeSearchParamHybrid(radius=radius, max_nn=_MAX_NEIGHBOURS))
    normals = np.asarray(pcd.normals)
    flip = np.einsum("ij,ij->i", normals, np.asarray(towards)[None] - points) < 0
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
    agreement: float,
) -> TopPlane:
    """Find and test the top-level plane of an object seen from above.

    Args:
        obj: the object's points from the top camera.
        table: the table under it.
        leaf: voxel leaf of RANSAC and the normals, metres; points are counted per
            depth pixel.
        threshold: RANSAC inlier distance, metres (also the depth of the top band).
        iterations: RANSAC iterations.
        seed: RANSAC seed.
        normal_radius: neighbourhood radius of the surface normals, metres.
        normal_angle: a point's normal agrees with the plane within this angle, radians.
        agreement: required share of agreeing plane points (the paper's 95 %).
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
    normals = surface_normals(voxels, normal_radius, obj.camera_centre)
    agrees = np.abs(normals @ plane.normal) >= np.cos(normal_angle)
    # Counted per depth pixel, as a noise-free labelled render counts them; the voxel
    # grid only thins the cloud for RANSAC and the normals.
    pixel_on_plane = on_plane[grid.voxel_of_point]
    plane_pixels = int(pixel_on_plane.sum())
    share = float(np.mean(agrees[grid.voxel_of_point][pixel_on_plane])) if plane_pixels else 0.0
    tilt = float(np.arccos(min(1.0, abs(float(plane.normal @ table.plane.normal)))))
    return TopPlane(plane_pixels, len(obj), share, share >= agreement, tilt, top)
