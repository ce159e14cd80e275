"""The cavity markers seen from the top camera: distances and the cavity floor's height.

Paper (section 2, hollowness): ``d_r = |m_r - c_t|`` and ``d_h = |m_h - c_t|`` from the top
camera ``c_t`` to the reference marker (on the table) and the cavity marker (on the cavity
floor, or on top of a closed object), and ``b = d_r - d_h`` is the floor's height above the
table. That difference equals the floor height only when both markers lie on the optical
axis of a camera perpendicular to the table; beside the axis it adds
``sqrt(z^2 + r^2) - z`` (2 cm for a marker 20 cm aside at 1 m). So ``b`` here is the same
quantity measured directly: the height of ``m_h`` above the plane through ``m_r`` along the
table normal. ``d_r`` and ``d_h`` are reported as the paper defines them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rocs.core.observation import RGBDFrame
from rocs.features.markers import MarkerPose, marker_depth_centre


@dataclass(frozen=True)
class CavityFeatures:
    """What the top camera tells about the cavity.

    Attributes:
        d_r: distance from the camera to the reference marker, metres.
        d_h: distance from the camera to the cavity marker, metres.
        base: height of the cavity marker above the reference marker's plane, metres.
        source: ``"depth"`` when both marker centres came from the depth image,
            ``"pnp"`` when from the markers' poses alone.
    """

    d_r: float
    d_h: float
    base: float
    source: str


def cavity_features(frame: RGBDFrame, reference: MarkerPose, cavity: MarkerPose, up: np.ndarray) -> CavityFeatures:
    """Distances to both markers and the cavity floor's height.

    Args:
        frame: the top camera's frame (depth refines the markers' positions).
        reference: the reference marker's detection in it.
        cavity: the cavity marker's detection in it.
        up: the table normal in the world frame, shape (3,).
    """
    from_depth = [marker_depth_centre(frame, m) for m in (reference, cavity)]
    if all(p is not None for p in from_depth):
        source = "depth"
        camera_points = from_depth
    else:
        source = "pnp"
        camera_points = [reference.camera_position, cavity.camera_position]
    transform = np.asarray(frame.camera.world_from_camera, dtype=np.float64)
    p_r, p_h = (transform[:3, :3] @ p + transform[:3, 3] for p in camera_points)
    up = np.asarray(up, dtype=np.float64) / np.linalg.norm(up)
    return CavityFeatures(
        d_r=float(np.linalg.norm(camera_points[0])),
        d_h=float(np.linalg.norm(camera_points[1])),
        base=float((p_h - p_r) @ up),
        source=source,
    )
