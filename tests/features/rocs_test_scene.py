"""A tiny analytic ray caster for feature tests: a table, boxes, flat markers, a sphere.

Everything has a closed-form answer: a pixel's ray hits the nearest surface, depth is the
hit's distance along the optical axis, and a marker's texture is sampled at the hit point.
Images are rendered at ``supersample`` times the resolution and box-filtered, like a
camera's pixels integrate light, so marker corners land at sub-pixel positions.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from rocs.core.observation import CameraModel, MarkerSpec, RGBDFrame

DICT = "DICT_4X4_50"


def look_at(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """World-from-camera transform, OpenCV axes (x right, y down, z forward)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:
        x = np.cross(z, [1.0, 0.0, 0.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = eye
    return T


def camera(name: str, eye, target, up=(0.0, 0.0, 1.0), width: int = 640, height: int = 480, f: float = 570.0) -> CameraModel:
    return CameraModel(name, width, height, f, f, (width - 1) / 2, (height - 1) / 2, look_at(eye, target, up))


@dataclass
class Box:
    lo: tuple[float, float, float]
    hi: tuple[float, float, float]
    grey: int = 90


@dataclass
class Marker:
    spec: MarkerSpec
    centre: tuple[float, float, float]  # on a horizontal surface, facing up
    yaw: float = 0.0

    def image(self) -> np.ndarray:
        dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, self.spec.dictionary))
        cells = 6
        px = 40
        square = cv2.aruco.generateImageMarker(dictionary, self.spec.marker_id, cells * px)
        return cv2.copyMakeBorder(square, px, px, px, px, cv2.BORDER_CONSTANT, value=255)

    @property
    def outer(self) -> float:
        return self.spec.size * 8 / 6  # one white cell around the 6-cell black square


@dataclass
class Sphere:
    centre: tuple[float, float, float]
    radius: float
    grey: int = 120


@dataclass
class Scene:
    boxes: list[Box] = field(default_factory=list)
    markers: list[Marker] = field(default_factory=list)
    spheres: list[Sphere] = field(default_factory=list)
    table_half: float = 1.0
    table_grey: int = 170


def _rays(cam: CameraModel, supersample: int):
    s = supersample
    u = (np.arange(cam.width * s) + 0.5) / s - 0.5
    v = (np.arange(cam.height * s) + 0.5) / s - 0.5
    uu, vv = np.meshgrid(u, v)
    d_cam = np.stack([(uu - cam.cx) / cam.fx, (vv - cam.cy) / cam.fy, np.ones_like(uu)], axis=-1)
    R, o = cam.world_from_camera[:3, :3], cam.world_from_camera[:3, 3]
    return o, d_cam @ R.T  # a ray's camera-frame z is 1, so its parameter t is the depth


def render(scene: Scene, cam: CameraModel, *, supersample: int = 3, noise: float = 0.0, seed: int = 0, stamp: float = 0.0) -> RGBDFrame:
    """Render an RGB-D frame of the scene; ``noise`` is the depth noise sigma in metres."""
    o, d = _rays(cam, supersample)
    t_best = np.full(d.shape[:2], np.inf)
    grey = np.zeros(d.shape[:2])
    # Table: the plane z = 0 within |x|, |y| < table_half.
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -o[2] / d[..., 2]
    hit = o + t[..., None] * d
    on = (t > 0) & (np.abs(hit[..., 0]) < scene.table_half) & (np.abs(hit[..., 1]) < scene.table_half)
    t_best[on] = t[on]
    grey[on] = scene.table_grey
    for box in scene.boxes:
        lo, hi = np.asarray(box.lo), np.asarray(box.hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = (lo - o) / d
            t2 = (hi - o) / d
        tmin = np.nanmax(np.minimum(t1, t2), axis=-1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=-1)
        ok = (tmax >= tmin) & (tmin > 0) & (tmin < t_best)
        t_best[ok] = tmin[ok]
        grey[ok] = box.grey
    for sph in scene.spheres:
        c = np.asarray(sph.centre)
        oc = o - c
        b = d @ oc
        a = np.einsum("...i,...i", d, d)
        disc = b * b - a * (oc @ oc - sph.radius**2)
        ok = disc >= 0
        ts = np.where(ok, (-b - np.sqrt(np.where(ok, disc, 0))) / a, np.inf)
        ok &= (ts > 0) & (ts < t_best)
        t_best[ok] = ts[ok]
        grey[ok] = sph.grey
    with np.errstate(invalid="ignore"):
        hit = o + t_best[..., None] * d
    hit[~np.isfinite(t_best)] = np.inf
    for marker in scene.markers:
        img = marker.image()
        c = np.asarray(marker.centre)
        with np.errstate(invalid="ignore"):
            rel = hit - c
        cy, sy = np.cos(marker.yaw), np.sin(marker.yaw)
        # Marker frame: x right, y up in the marker image, z up out of the table.
        with np.errstate(invalid="ignore"):
            mx = rel[..., 0] * cy + rel[..., 1] * sy
            my = -rel[..., 0] * sy + rel[..., 1] * cy
        half = marker.outer / 2
        inside = np.isfinite(t_best) & (np.abs(rel[..., 2]) < 1e-6) & (np.abs(mx) < half) & (np.abs(my) < half)
        n = img.shape[0]
        col = np.clip(((mx[inside] + half) / marker.outer * n).astype(int), 0, n - 1)
        row = np.clip(((half - my[inside]) / marker.outer * n).astype(int), 0, n - 1)
        grey[inside] = img[row, col]
    s = supersample
    h, w = cam.height, cam.width
    grey_px = grey.reshape(h, s, w, s).mean(axis=(1, 3))
    centre = t_best[s // 2 :: s, s // 2 :: s]
    depth = np.where(np.isfinite(centre), centre, 0.0)
    if noise > 0:
        rng = np.random.default_rng(seed)
        depth = np.where(depth > 0, depth + rng.normal(0, noise, depth.shape), 0.0)
    rgb = np.repeat(np.clip(np.round(grey_px), 0, 255).astype(np.uint8)[..., None], 3, axis=2)
    return RGBDFrame(cam, rgb, depth.astype(np.float32), stamp)


def open_box(centre_xy, outer, height, wall, floor, grey: int = 90) -> list[Box]:
    """A box open at the top: four walls and a floor ``floor`` metres thick."""
    x, y = centre_xy
    lx, ly = outer[0] / 2, outer[1] / 2
    return [
        Box((x - lx, y - ly, 0), (x + lx, y + ly, floor), grey),
        Box((x - lx, y - ly, 0), (x - lx + wall, y + ly, height), grey),
        Box((x + lx - wall, y - ly, 0), (x + lx, y + ly, height), grey),
        Box((x - lx, y - ly, 0), (x + lx, y - ly + wall, height), grey),
        Box((x - lx, y + ly - wall, 0), (x + lx, y + ly, height), grey),
    ]
