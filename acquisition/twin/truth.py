"""The twin's ground truth: what it simulated, as the extractors should find it.

Kept apart from the observations (which hold sensor data only), so that the extractors can
be checked against it (``rocs evaluate accuracy``). The twin's backend tells a
:class:`TruthTracker` what happens at each station; the tracker turns it into the
quantities of :meth:`TruthTracker.values`:

* table: length, width, height (m, of the rendered body, object frame; length along the
  side camera's view when yaw = 0), yaw (rad, about z, relative to that pose),
  extent_along, extent_across (m, the rendered body's extent along and across the side
  camera's view in its placed pose, yaw included), cavity_depth (m), capacity (ml, the
  cavity's volume below the rim), top_area (m², the outline of the top 2 cm), mass (kg),
  oracle_flatness (from noise-free labelled top and side views, counted as the extractor
  counts, see :mod:`rocs.properties.flatness`);
* press: deformation (m, the object's own, at the stop), pad_compression (m), press_force
  (N), contact_tool_z (m, plate height at first contact);
* ramp: onset_angle (rad, ramp angle when the object first moved 2 mm or turned relative
  to the ramp), onset_mode (0 slide, 1 roll, 2 tip);
* scale: mass (kg).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from acquisition.twin.shapes import ObjectModel, rendered_extent

ONSET_DISPLACEMENT = 0.002  # m an object must move on the ramp to count as moving
ONSET_MODES = {"slide": 0.0, "roll": 1.0, "tip": 2.0}
TIP_ROTATION = 0.05  # rad of rotation relative to the ramp that marks tipping


class TruthTracker:
    """The true quantities of the current placement, by name."""

    def __init__(self) -> None:
        self._truth: dict[str, float] = {}
        self._views: dict[str, tuple] = {}

    def placed(self) -> None:
        """A new placement: nothing is known of it yet."""
        self._truth = {}
        self._views = {}

    def on_table(self, obj: ObjectModel, yaw: float) -> None:
        """The object stands on the table at ``yaw`` radians."""
        l, w, h = obj.extent
        along, across, _ = rendered_extent(obj.shape, obj.spec, yaw)
        self._truth.update(
            {"length": l, "width": w, "height": h, "yaw": yaw, "extent_along": along, "extent_across": across,
             "cavity_depth": obj.cavity_depth, "mass": obj.spec.mass,
             "capacity": obj.capacity * 1e6, "top_area": obj.top_area}
        )

    def table_view(self, camera: str, depth: np.ndarray, seen: np.ndarray, cam) -> None:
        """A noise-free view by the table's ``"top"`` or ``"side"`` camera: ``depth`` (h, w)
        metres and the object's pixels ``seen``. The oracle flatness is taken when both
        are in, whichever comes first."""
        self._views[camera] = (depth, seen, cam)
        if "top" in self._views and "side" in self._views:
            self._truth["oracle_flatness"] = oracle_flatness(*self._views["top"], beside=self._views["side"])
            self._views = {}

    def pressed(self, force: float, tool_height: Callable[[], float], stiffness: float, pad_stiffness: float) -> None:
        """After a step under the press: the plate's force on the object's cap, newtons;
        ``tool_height()`` gives the plate's height, read at the first contact only."""
        if force > 0 and "contact_tool_z" not in self._truth:
            self._truth["contact_tool_z"] = tool_height()
        self._truth["press_force"] = force
        self._truth["deformation"] = force / stiffness
        self._truth["pad_compression"] = force / pad_stiffness

    @property
    def onset_seen(self) -> bool:
        return "onset_angle" in self._truth

    def on_ramp(self, moved: float, tilt: float, ramp_angle: Callable[[], float], rolls: bool) -> None:
        """After a step on the ramp: the object has moved ``moved`` metres and turned
        ``tilt`` radians relative to the ramp since it settled; ``ramp_angle()`` gives
        the ramp's angle (read at the onset only); ``rolls`` for a ball."""
        if self.onset_seen:
            return
        if moved > ONSET_DISPLACEMENT or tilt > TIP_ROTATION:
            if rolls:
                mode = "roll"
            else:
                mode = "tip" if tilt > TIP_ROTATION else "slide"
            self._truth["onset_angle"] = ramp_angle()
            self._truth["onset_mode"] = ONSET_MODES[mode]

    def weighed(self, mass: float) -> None:
        self._truth["mass"] = mass

    def values(self) -> dict[str, float]:
        return dict(self._truth)


def _one_sided(pts: np.ndarray, mask: np.ndarray, axis: int) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel, the difference to the neighbour along ``axis`` (forward or backward) on
    the same surface: of the two neighbours on the object, the one nearer in height.

    A central difference across a depth edge (a tray's rim standing above its floor) joins
    two surfaces and tilts the normal of pixels whose own surface is level; at the finest
    scale of a noise-free render the nearer neighbour lies on the pixel's own surface.

    Returns:
        ``(difference, defined)``: shape (h, w, 3) and (h, w) bool.
    """
    fwd = np.zeros_like(pts)
    bwd = np.zeros_like(pts)
    ok_f = np.zeros(mask.shape, dtype=bool)
    ok_b = np.zeros(mask.shape, dtype=bool)
    if axis == 1:
        fwd[:, :-1] = pts[:, 1:] - pts[:, :-1]
        ok_f[:, :-1] = mask[:, 1:] & mask[:, :-1]
        bwd[:, 1:] = pts[:, 1:] - pts[:, :-1]
        ok_b[:, 1:] = mask[:, 1:] & mask[:, :-1]
    else:
        fwd[:-1] = pts[1:] - pts[:-1]
        ok_f[:-1] = mask[1:] & mask[:-1]
        bwd[1:] = pts[1:] - pts[:-1]
        ok_b[1:] = mask[1:] & mask[:-1]
    use_f = ok_f & (~ok_b | (np.abs(fwd[..., 2]) <= np.abs(bwd[..., 2])))
    return np.where(use_f[..., None], fwd, bwd), ok_f | ok_b


def _pixel_normals(pts: np.ndarray, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Unit normals per pixel from one-sided differences (see :func:`_one_sided`), and where
    they are defined: shapes (h, w, 3) and (h, w)."""
    du, ok_u = _one_sided(pts, mask, axis=1)
    dv, ok_v = _one_sided(pts, mask, axis=0)
    n = np.cross(du, dv)
    n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-12)
    return n, ok_u & ok_v


def _world_points(depth: np.ndarray, mask: np.ndarray, cam) -> tuple[np.ndarray, np.ndarray]:
    """The world points of the window around ``mask`` (one pixel of margin): ``(points,
    mask)``, shapes (h', w', 3) and (h', w')."""
    rows, cols = np.nonzero(mask)
    r0, r1 = max(rows.min() - 1, 0), min(rows.max() + 2, mask.shape[0])
    c0, c1 = max(cols.min() - 1, 0), min(cols.max() + 2, mask.shape[1])
    depth, mask = depth[r0:r1, c0:c1], mask[r0:r1, c0:c1]
    v, u = np.mgrid[r0:r1, c0:c1]
    x = (u - cam.cx) / cam.fx * depth
    y = (v - cam.cy) / cam.fy * depth
    T = cam.world_from_camera
    return np.stack([x, y, depth], axis=-1) @ T[:3, :3].T + T[:3, 3], mask


def oracle_flatness(
    depth: np.ndarray, mask: np.ndarray, cam, band: float = 0.02, max_tilt_deg: float = 10.0, agreement: float = 0.95, beside: tuple | None = None
) -> float:
    """Flatness from a noise-free labelled top view: the paper's ``|plane points| / |object
    points|``, 0 when fewer than ``agreement`` of the plane points' normals agree.

    The object's points are the labelled pixels (what the top camera sees of the object,
    including a marker lying on it); the plane's points are those within ``band`` metres
    below the highest one (the top level, as the extractor's RANSAC band finds it), every
    one of them counted. Normals are per pixel from one-sided differences on the pixel's
    own surface (see :func:`_one_sided`); pixels without an object neighbour in a direction
    have no normal and are left out of the agreement test only. ``beside``, another
    camera's noise-free labelled view, is counted as the extractor counts the side camera's
    points: of its pixels in the top band, the share whose normals are level (the top face
    seen from the side, not the upper part of the face below its edge) are plane points,
    and all of its pixels are object points.

    Args:
        depth: noise-free depth, shape (h, w), metres along the optical axis.
        mask: object pixels, shape (h, w), bool.
        cam: the top camera (``CameraModel``).
        beside: ``(depth, mask, cam)`` of the side camera's view, or None.
    """
    if mask.sum() < 10:
        return 0.0
    pts, mask = _world_points(depth, mask, cam)
    n, defined = _pixel_normals(pts, mask)
    z = pts[..., 2]
    top = z[mask].max()
    region = mask & (z >= top - band)
    tested = region & defined
    if tested.sum() == 0:
        return 0.0
    level = np.abs(n[tested][:, 2]) >= math.cos(math.radians(max_tilt_deg))
    if level.mean() < agreement:
        return 0.0
    plane, seen = float(region.sum()), int(mask.sum())
    if beside is not None and beside[1].any():
        side_pts, side_mask = _world_points(*beside)
        side_band = side_mask & (side_pts[..., 2] >= top - band)
        side_n, side_defined = _pixel_normals(side_pts, side_mask)
        side_tested = side_band & side_defined
        if side_tested.any():
            side_level = np.abs(side_n[side_tested][:, 2]) >= math.cos(math.radians(max_tilt_deg))
            plane += float(side_level.mean()) * int(side_band.sum())
        seen += int(side_mask.sum())
    return float(plane / seen)
