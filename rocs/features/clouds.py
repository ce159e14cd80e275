"""Depth images to point clouds, and the voxel grid that thins them.

Pixel convention (OpenCV's): pixel ``(u, v)`` has its centre at integer coordinates, so the
pixel in column ``u`` and row ``v`` with depth ``z`` is the camera-frame point
``((u - cx) z / fx, (v - cy) z / fy, z)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.core.observation import CameraModel, RGBDFrame
from rocs.core.errors import RocsError


@dataclass(frozen=True)
class Cloud:
    """Points from one depth image.

    Attributes:
        points: world-frame points, shape (n, 3), metres.
        pixels: the (row, column) each point came from, shape (n, 2), int.
        camera: the camera that took the image.
    """

    points: np.ndarray
    pixels: np.ndarray
    camera: CameraModel

    def __len__(self) -> int:
        return len(self.points)

    def subset(self, mask: np.ndarray) -> "Cloud":
        return Cloud(self.points[mask], self.pixels[mask], self.camera)

    @property
    def camera_centre(self) -> np.ndarray:
        """The camera's optical centre in the world frame, shape (3,), metres."""
        return np.asarray(self.camera.world_from_camera, dtype=np.float64)[:3, 3].copy()

    def footprint(self) -> np.ndarray:
        """Each point's pixel footprint on a fronto-parallel surface, shape (n,), metres:
        the spacing between neighbouring pixels' points at that point's depth."""
        cam = self.camera
        z = _camera_frame(self.points, cam)[:, 2]
        return z / (0.5 * (cam.fx + cam.fy))


def _check_frame(frame: RGBDFrame) -> np.ndarray:
    depth = np.asarray(frame.depth)
    cam = frame.camera
    if depth.ndim != 2:
        raise RocsError(f"{cam.name} camera: depth image must have shape (H, W), got {depth.shape}")
    if depth.shape != (cam.height, cam.width):
        raise RocsError(f"{cam.name} camera: depth image is {depth.shape[1]}x{depth.shape[0]}, camera model says {cam.width}x{cam.height}")
    transform = np.asarray(cam.world_from_camera)
    if transform.shape != (4, 4) or not np.all(np.isfinite(transform)):
        raise RocsError(f"{cam.name} camera: world_from_camera must be a finite 4x4 matrix, got shape {transform.shape}")
    if not (cam.fx > 0 and cam.fy > 0):
        raise RocsError(f"{cam.name} camera: focal lengths must be positive, got fx={cam.fx}, fy={cam.fy}")
    return depth


def _camera_frame(points: np.ndarray, camera: CameraModel) -> np.ndarray:
    camera_from_world = np.linalg.inv(np.asarray(camera.world_from_camera, dtype=np.float64))
    return points @ camera_from_world[:3, :3].T + camera_from_world[:3, 3]


def depth_to_cloud(frame: RGBDFrame, *, max_range: float | None = None) -> Cloud:
    """Back-project every valid depth pixel into the world frame.

    Args:
        frame: an RGB-D frame; depth 0, negative or non-finite means no return.
        max_range: drop pixels deeper than this, metres (None keeps all).

    Returns:
        The cloud, points in row-major pixel order.
    """
    depth = _check_frame(frame)
    cam = frame.camera
    valid = np.isfinite(depth) & (depth > 0)
    if max_range is not None:
        valid &= depth <= max_range
    v, u = np.nonzero(valid)
    z = depth[valid].astype(np.float64)  # row-major, as nonzero gives v, u
    camera_points = np.column_stack([(u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z])
    transform = np.asarray(cam.world_from_camera, dtype=np.float64)
    world = camera_points @ transform[:3, :3].T
    # The translation added column by column: the same additions as broadcasting (n, 3)
    # + (3,), whose rows of three NumPy steps through one at a time (640x480: 3.2 -> 1.8 ms).
    for column in range(3):
        world[:, column] += transform[column, 3]
    return Cloud(world, np.column_stack([v, u]), cam)


def unique_inverse(keys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(keys, return_inverse=True, return_counts=True)``'s inverse and counts,
    for non-negative 32-bit keys and fewer than 2^32 of them, a third faster.

    Each key is packed with its index into one 64-bit integer and the packed values are
    sorted: a plain sort of integers instead of np.unique's argsort, and the same sorted
    order of the keys, so the same voxel numbers.

    Args:
        keys: shape (n,), int32, >= 0, n >= 1.

    Returns:
        ``(inverse, counts)``: for each key the rank of its value among the distinct values,
        shape (n,), intp; how many keys hold each distinct value, in increasing order of
        value, shape (m,), intp.
    """
    n = len(keys)
    packed = np.sort((keys.astype(np.int64) << 32) | np.arange(n, dtype=np.int64))
    ordered = packed >> 32
    first = np.empty(n, dtype=bool)
    first[0] = True
    np.not_equal(ordered[1:], ordered[:-1], out=first[1:])
    inverse = np.empty(n, dtype=np.intp)
    inverse[packed & 0xFFFFFFFF] = np.cumsum(first) - 1
    counts = np.diff(np.flatnonzero(np.append(first, True)))
    return inverse, counts


@dataclass(frozen=True)
class VoxelGrid:
    """A cloud thinned to one point (the centroid) per occupied voxel.

    Attributes:
        points: voxel centroids, shape (m, 3), metres.
        voxel_of_point: for each input point, the index of its voxel, shape (n,).
        counts: input points per voxel, shape (m,).
    """

    points: np.ndarray
    voxel_of_point: np.ndarray
    counts: np.ndarray


def voxel_grid(points: np.ndarray, leaf: float) -> VoxelGrid:
    """Thin points to voxel centroids (PCL's and Open3D's voxel grid filter), keeping the
    map from points to voxels so that a decision made on voxels applies to the points.

    Args:
        points: shape (n, 3), metres.
        leaf: voxel side, metres.
    """
    if leaf <= 0:
        raise RocsError(f"voxel leaf must be positive, got {leaf}")
    points = np.asarray(points, dtype=np.float64)
    if len(points) == 0:
        return VoxelGrid(np.empty((0, 3)), np.empty(0, dtype=np.int64), np.empty(0, dtype=np.int64))
    # Coordinates as rows: NumPy reduces and indexes an (n, 3) array's columns with a
    # stride, which made this 2.5x slower on a 640x480 cloud.
    coords = np.ascontiguousarray(points.T)
    scaled = np.divide(coords, leaf)
    keys = np.floor(scaled, out=scaled).astype(np.int64)
    keys -= keys.min(axis=1, keepdims=True)
    span = keys.max(axis=1) + 1
    # One integer per voxel: a 1-D unique is far faster than a row-wise one, and faster
    # still on 32-bit keys (a 640x480 view spans about 10^7 voxels), in the same order.
    linear = (keys[0] * span[1] + keys[1]) * span[2] + keys[2]
    if int(span[0]) * int(span[1]) * int(span[2]) < 2**31 and len(linear) < 2**32:
        inverse, counts = unique_inverse(linear.astype(np.int32))
    else:
        _, inverse, counts = np.unique(linear, return_inverse=True, return_counts=True)
        inverse = inverse.ravel()
    # Each coordinate's sums divided as a column of its own (the same divisions as of the
    # stacked sums by the counts, without broadcasting over rows of three).
    centroids = np.column_stack([np.bincount(inverse, weights=c, minlength=len(counts)) / counts for c in coords])
    return VoxelGrid(centroids, inverse, counts)
