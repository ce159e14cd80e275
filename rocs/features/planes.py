"""The top-level plane of an object seen from above, and the normal-agreement test.

Paper (section 2, flatness): RANSAC extracts the object's top-level plane; the candidate is
accepted only if at least 95 % of its points' surface normals point the same way as the
plane's, which rejects round tops (a ball's cap is within the inlier band of some plane,
but its normals fan out). "Top-level" is taken literally: RANSAC runs on the object points
within one inlier distance of the object's top, so that a cup's cavity floor, which
holds more points than its rim, is not mistaken for the top of the cup.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import open3d as o3d

from rocs.features.clouds import Cloud, voxel_grid
from rocs.features.errors import MeasurementError
from rocs.features.segmentation import Table, ransac_plane

_MIN_POINTS = 10
_MAX_NEIGHBOURS = 30


@dataclass(frozen=True)
class TopPlane:
    """The top-level plane candidate of an object.

    Attributes:
        plane_points: object points (voxels) within the inlier distance of the plane.
        object_points: all object points (voxels).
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
        radius: neighbourhood radius, metres (at most 30 neighbours).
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
        leaf: voxel leaf, metres; points are counted as voxels, so that the counts follow
            surface area rather than how close the surface is to the camera.
        threshold: RANSAC inlier distance, metres (also the depth of the top band).
        iterations: RANSAC iterations.
        seed: RANSAC seed.
        normal_radius: neighbourhood radius of the surface normals, metres.
        normal_angle: a point's normal agrees with the plane within this angle, radians.
        agreement: required share of agreeing plane points (the paper's 95 %).
    """
    voxels = voxel_grid(obj.points, leaf).points
    if len(voxels) < _MIN_POINTS:
        raise MeasurementError(f"{obj.camera.name} camera: only {len(voxels)} object voxels, too few for a plane")
    height = table.height(voxels)
    top = float(height.max())
    band = voxels[height >= top - threshold]
    if len(band) < 3:
        raise MeasurementError(f"{obj.camera.name} camera: fewer than 3 points at the object's top")
    plane, _ = ransac_plane(band, threshold, iterations, seed)
    on_plane = np.abs(plane.distance(voxels)) <= threshold
    normals = surface_normals(voxels, normal_radius, obj.camera_centre)
    cosines = np.abs(normals[on_plane] @ plane.normal)
    share = float(np.mean(cosines >= np.cos(normal_angle))) if on_plane.any() else 0.0
    tilt = float(np.arccos(min(1.0, abs(float(plane.normal @ table.plane.normal)))))
    return TopPlane(int(on_plane.sum()), len(voxels), share, share >= agreement, tilt, top)
