"""ArUco marker detection and pose from one RGB image and its camera model.

Detection uses OpenCV's :class:`cv2.aruco.ArucoDetector` (OpenCV >= 4.7); the pose is the
planar-square PnP solution (``SOLVEPNP_IPPE_SQUARE``) with the camera's intrinsics, moved
to the world frame by the camera's extrinsics. Marker frame (OpenCV's convention): origin
at the square's centre, x to the right and y up in the marker image, z out of the printed
face.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache

import cv2
import numpy as np

from rocs.core.observation import CameraModel, MarkerSpec, RGBDFrame
from rocs.core.errors import RocsError


@dataclass(frozen=True)
class MarkerPose:
    """A detected marker and its pose.

    Attributes:
        marker_id: the marker's id in its dictionary.
        corners: image corners, shape (4, 2), pixels, OpenCV order (top-left, top-right,
            bottom-right, bottom-left of the marker image).
        camera_from_marker: 4x4 transform from the marker frame to the camera frame.
        world_from_marker: 4x4 transform from the marker frame to the world frame.
        reprojection_error: RMS distance between detected and reprojected corners, pixels.
    """

    marker_id: int
    corners: np.ndarray
    camera_from_marker: np.ndarray
    world_from_marker: np.ndarray
    reprojection_error: float

    @property
    def camera_position(self) -> np.ndarray:
        """The marker centre in the camera frame, shape (3,), metres."""
        return self.camera_from_marker[:3, 3].copy()

    @property
    def world_position(self) -> np.ndarray:
        """The marker centre in the world frame, shape (3,), metres."""
        return self.world_from_marker[:3, 3].copy()

    @property
    def distance(self) -> float:
        """Euclidean distance from the camera centre to the marker centre, metres."""
        return float(np.linalg.norm(self.camera_from_marker[:3, 3]))


@lru_cache(maxsize=None)
def _detector(dictionary: str) -> cv2.aruco.ArucoDetector:
    code = getattr(cv2.aruco, dictionary, None)
    if not isinstance(code, int) or not dictionary.startswith("DICT_"):
        raise RocsError(f"marker dictionary {dictionary!r} is not an OpenCV ArUco dictionary (e.g. 'DICT_4X4_50')")
    params = cv2.aruco.DetectorParameters()
    # Sub-pixel corners: the pose, and so every distance derived from it, depends on them.
    params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    return cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(code), params)


def _gray(rgb: np.ndarray, where: str) -> np.ndarray:
    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8:
        raise RocsError(f"{where}: RGB image must be uint8, got {rgb.dtype}")
    if rgb.ndim == 2:
        return rgb
    if rgb.ndim != 3 or rgb.shape[2] not in (3, 4):
        raise RocsError(f"{where}: RGB image must have shape (H, W, 3), got {rgb.shape}")
    return cv2.cvtColor(np.ascontiguousarray(rgb[:, :, :3]), cv2.COLOR_RGB2GRAY)


def detect_corners(rgb: np.ndarray, dictionary: str, *, where: str = "image") -> dict[int, np.ndarray]:
    """Detect every marker of a dictionary in an image.

    Args:
        rgb: image of shape (H, W, 3), uint8, RGB order (or (H, W) grey).
        dictionary: OpenCV ArUco dictionary name.
        where: what the image is, for error messages.

    Returns:
        ``{marker_id: corners}``, corners of shape (4, 2) in pixels; a marker seen twice
        keeps its first detection.
    """
    corners, ids, _rejected = _detector(dictionary).detectMarkers(_gray(rgb, where))
    found: dict[int, np.ndarray] = {}
    if ids is None:
        return found
    for marker_corners, marker_id in zip(corners, ids.ravel()):
        found.setdefault(int(marker_id), np.asarray(marker_corners, dtype=np.float64).reshape(4, 2))
    return found


def marker_pose(corners: np.ndarray, spec: MarkerSpec, camera: CameraModel) -> MarkerPose:
    """The pose of a marker from its four image corners.

    Args:
        corners: shape (4, 2), pixels, OpenCV corner order.
        spec: the marker (its side length sets the scale of the pose).
        camera: the camera that saw it (intrinsics and world pose).
    """
    half = spec.size / 2.0
    object_points = np.array([[-half, half, 0.0], [half, half, 0.0], [half, -half, 0.0], [-half, -half, 0.0]])
    # The twin's images are undistorted, as are a depth camera's registered RGB images.
    ok, rvec, tvec = cv2.solvePnP(object_points, corners, camera.K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    if not ok:
        raise RocsError(f"marker {spec.marker_id}: PnP found no pose for corners {corners.tolist()}")
    projected, _ = cv2.projectPoints(object_points, rvec, tvec, camera.K, None)
    error = float(np.sqrt(np.mean(np.sum((projected.reshape(4, 2) - corners) ** 2, axis=1))))
    camera_from_marker = np.eye(4)
    camera_from_marker[:3, :3] = cv2.Rodrigues(rvec)[0]
    camera_from_marker[:3, 3] = tvec.ravel()
    world_from_marker = np.asarray(camera.world_from_camera, dtype=np.float64) @ camera_from_marker
    return MarkerPose(spec.marker_id, corners, camera_from_marker, world_from_marker, error)


def find_markers(frame: RGBDFrame, specs: Sequence[MarkerSpec], *, magnify: Sequence[int] | None = None) -> list[MarkerPose | None]:
    """Detect several markers in a frame, running the detector once per dictionary.

    Args:
        frame: the image.
        specs: the markers.
        magnify: per spec, when that marker is not found at the image's own size, look
            again in the image enlarged this many times (bicubic); 1 (the default for
            every spec) does not look again. OpenCV's detector needs a few pixels per
            marker cell; a 3 cm marker a metre away has about 3, and was missed in 8 of
            1,100 top views of the full protocol, all of which 3x enlargement finds.

    Returns:
        Per spec, the marker's pose, or ``None`` when the frame does not show it.
    """
    factors = [1] * len(specs) if magnify is None else [int(m) for m in magnify]
    if len(factors) != len(specs):
        raise RocsError(f"find_markers: {len(factors)} magnifications for {len(specs)} markers")
    where = f"{frame.camera.name} camera image"
    # Keyed by (dictionary, factor): specs sharing a dictionary share its detections, and
    # an enlarged look, the costly part, runs at most once per factor.
    detections: dict[tuple[str, int], dict[int, np.ndarray]] = {}

    def corners_at(dictionary: str, factor: int) -> dict[int, np.ndarray]:
        key = (dictionary, factor)
        if key not in detections:
            if factor == 1:
                detections[key] = detect_corners(frame.rgb, dictionary, where=where)
            else:
                enlarged = cv2.resize(_gray(frame.rgb, where), None, fx=factor, fy=factor, interpolation=cv2.INTER_CUBIC)
                # Pixel centres: enlarged pixel x covers original (x + 0.5) / factor - 0.5.
                detections[key] = {i: (c + 0.5) / factor - 0.5 for i, c in detect_corners(enlarged, dictionary, where=where).items()}
        return detections[key]

    poses: list[MarkerPose | None] = []
    for spec, factor in zip(specs, factors):
        corners = corners_at(spec.dictionary, 1)
        if spec.marker_id not in corners and factor > 1:
            corners = corners_at(spec.dictionary, factor)
        poses.append(marker_pose(corners[spec.marker_id], spec, frame.camera) if spec.marker_id in corners else None)
    return poses


def find_marker(frame: RGBDFrame, spec: MarkerSpec, *, magnify: int = 1) -> MarkerPose | None:
    """Detect one marker in a frame and estimate its pose (:func:`find_markers` for one).

    Args:
        frame: the image.
        spec: the marker.
        magnify: when the marker is not found at the image's own size, look again in the
            image enlarged this many times (see :func:`find_markers`).

    Returns:
        The marker's pose, or ``None`` when the frame does not show it.
    """
    return find_markers(frame, [spec], magnify=[magnify])[0]


def _diagonal_intersection(corners: np.ndarray) -> np.ndarray:
    """The image of a square's centre: under perspective it is where the diagonals cross,
    not the mean of the corners."""
    p0, p1, p2, p3 = corners
    a, b = p2 - p0, p3 - p1
    s = np.linalg.solve(np.column_stack([a, -b]), p1 - p0)[0]
    return p0 + s * a


def marker_depth_centre(frame: RGBDFrame, pose: MarkerPose, *, min_pixels: int = 20) -> np.ndarray | None:
    """The marker centre in the camera frame from the depth image, when depth covers it.

    The marker's image quadrilateral (shrunk to its inner half, away from edge pixels that
    mix marker and surroundings) is back-projected with the depth image, a plane is fitted
    by least squares, and the ray through the marker's image centre is intersected with it.
    At a metre, a 3 cm marker spans about 17 pixels, so its PnP distance is uncertain by
    millimetres; a few hundred depth pixels pin the plane down far better.

    Args:
        frame: the frame the marker was detected in.
        pose: the detection.
        min_pixels: fewest valid depth pixels for an answer.

    Returns:
        Shape (3,), metres in the camera frame, or ``None`` when depth is missing.
    """
    depth = np.asarray(frame.depth)
    centre = _diagonal_intersection(pose.corners)
    inner = centre + 0.5 * (pose.corners - centre)
    mask = np.zeros(depth.shape, dtype=np.uint8)
    cv2.fillConvexPoly(mask, np.round(inner).astype(np.int32), 1)
    v, u = np.nonzero(mask)
    z = depth[v, u].astype(np.float64)
    valid = np.isfinite(z) & (z > 0)
    if valid.sum() < min_pixels:
        return None
    cam = frame.camera
    u, v, z = u[valid], v[valid], z[valid]
    points = np.column_stack([(u - cam.cx) * z / cam.fx, (v - cam.cy) * z / cam.fy, z])
    mean = points.mean(axis=0)
    normal = np.linalg.svd(points - mean, full_matrices=False)[2][2]
    # Corner coordinates are continuous with pixel (0, 0) at the first pixel's centre, as
    # are the back-projected depth pixels, so the centre ray uses the same convention.
    ray = np.array([(centre[0] - cam.cx) / cam.fx, (centre[1] - cam.cy) / cam.fy, 1.0])
    denom = float(normal @ ray)
    if abs(denom) < 1e-6:
        return None
    return ray * float(normal @ mean) / denom
