"""The twin's ground truth describes the body it simulates and renders, not the catalog's
nominal numbers: extents of the drawn polygon, the drawn cavity floor, the oracle flatness."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rocs.core.observation import CameraModel
from acquisition.twin.rig import CAVITY_MARKER, look_at
from acquisition.twin.truth import oracle_flatness
from acquisition.twin.shapes import rendered_extent
from rocs.config import AcquisitionConfig
from rocs.features import find_marker

CFG = AcquisitionConfig()


def _settled_top(twin, instance):
    twin.place(instance, 1, 3, "table")
    twin.wait(CFG.experiments.settle_time)
    return twin.rig.render(twin.rig.top, segmentation=True)


def _silhouette_extent(twin, seg, body):
    """Extent of the body's top-view silhouette along world x and y, metres (the top
    camera's image rows run along world x, its columns along world y)."""
    cam = twin.rig.top
    rows, cols = np.nonzero(seg == body)
    # The silhouette's outline is the rim, at the object's top (1 m minus its height away).
    scale = (cam.world_from_camera[2, 3] - twin.obj.extent[2]) / cam.fx
    return (rows.max() - rows.min() + 1) * scale, (cols.max() - cols.min() + 1) * scale


def test_round_vessel_truth_is_the_drawn_polygon_not_the_nominal_diameter(twin):
    cls, spec = twin.catalog.instance("plate_2")[1:]
    along, across, top = rendered_extent(cls.shape, spec)
    # The 12 tilted wall boxes span less than the nominal diameter across their flats ...
    assert across < spec.size[1] - 0.005
    # ... and their tilted top edges end at the rim's height, where the press plate meets it.
    assert top == pytest.approx(spec.size[2], abs=1e-9)
    _, _, seg = _settled_top(twin, "plate_2")
    seen_x, seen_y = _silhouette_extent(twin, seg, twin.obj.body)
    truth = twin.ground_truth()
    pixel = 1.0 / twin.rig.top.fx
    assert seen_y == pytest.approx(truth["extent_across"], abs=2.5 * pixel)
    assert seen_x == pytest.approx(truth["extent_along"], abs=2.5 * pixel)
    assert abs(seen_y - spec.size[1]) > 0.005  # what the nominal diameter would have claimed


def test_yaw_turns_a_polygon_extent_and_a_box_footprint(twin):
    cls, spec = twin.catalog.instance("plate_2")[1:]
    flat = rendered_extent(cls.shape, spec, 0.0)[1]
    turned = rendered_extent(cls.shape, spec, math.radians(15))[1]  # a corner faces the side
    assert turned > flat + 0.003
    cls, spec = twin.catalog.instance("book_1")[1:]
    l, w, _ = spec.size
    yaw = 0.1
    along, across, _ = rendered_extent(cls.shape, spec, yaw)
    assert along == pytest.approx(l * math.cos(yaw) + w * math.sin(yaw), abs=1e-9)
    assert across == pytest.approx(l * math.sin(yaw) + w * math.cos(yaw), abs=1e-9)


@pytest.mark.parametrize("instance", ["plate_1", "cup_1"])
def test_cavity_floor_is_drawn_where_the_marker_lies(twin, instance):
    spec = twin.catalog.instance(instance)[2]
    twin.place(instance, 1, 3, "table")
    twin.wait(CFG.experiments.settle_time)
    twin._park_cavity_marker()
    _, depth, _ = twin.rig.render(twin.rig.top)
    cam = twin.rig.top
    floor = cam.world_from_camera[2, 3] - depth[cam.height // 2 - 3 : cam.height // 2 + 3, cam.width // 2 - 3 : cam.width // 2 + 3]
    assert np.abs(floor - spec.floor).max() < 1e-4
    # The marker is a sticker on that floor, and the top camera sees it there.
    twin.place(instance, 1, 3, "table")
    twin.wait(CFG.experiments.settle_time)
    _, depth, seg = twin.rig.render(cam, segmentation=True)
    marker_z = cam.world_from_camera[2, 3] - depth[seg == twin.rig.cavity_marker]
    assert marker_z.size > 0
    # In front of the floor in the depth buffer, yet no thicker than a sticker.
    assert np.all(marker_z > spec.floor) and np.all(marker_z - spec.floor <= 0.0005)
    assert find_marker(twin.capture("top"), CAVITY_MARKER) is not None
    assert twin.ground_truth()["cavity_depth"] == pytest.approx(twin.obj.extent[2] - spec.floor)


def _camera(width=160, height=120, f=200.0) -> CameraModel:
    return CameraModel("top", width, height, f, f, (width - 1) / 2, (height - 1) / 2, look_at([0, 0, 1.0], [0, 0, 0], [1, 0, 0]))


def _depth_of(height_map, cam, levels=None):
    """Depth image of a top camera looking straight down at a height field z(x, y); for a
    field of flat ``levels``, each ray meets the highest level that is there where it
    crosses it (no ray-marching error at the steps)."""
    v, u = np.mgrid[0 : cam.height, 0 : cam.width]

    def ground(depth):
        # Straight down from 1 m: image rows run along world -x, columns along world -y.
        return -(v - cam.cy) / cam.fy * depth, -(u - cam.cx) / cam.fx * depth

    if levels is None:
        depth = np.ones((cam.height, cam.width))
        for _ in range(5):  # fixed point, converges on a smooth field
            depth = 1.0 - height_map(*ground(depth))
        return depth
    depth = np.ones((cam.height, cam.width))
    for z in sorted(levels):
        hit = np.isclose(height_map(*ground(1.0 - z)), z)
        depth[hit] = 1.0 - z
    return depth


def test_oracle_counts_every_top_pixel_and_ignores_depth_edges():
    cam = _camera()
    inside = lambda x, y: (np.abs(x) < 0.1) & (np.abs(y) < 0.12)  # noqa: E731
    box = lambda x, y: np.where(inside(x, y), 0.05, 0.0)  # noqa: E731
    depth = _depth_of(box, cam, levels=(0.0, 0.05))
    mask = depth < 0.99
    # A box top seen from above is all top: its border pixels are on the top face too.
    assert oracle_flatness(depth, mask, cam) == pytest.approx(1.0)
    # A tray: a 6 mm rim around a level floor is one top level, and level everywhere.
    rim = lambda x, y: inside(x, y) & ~((np.abs(x) < 0.092) & (np.abs(y) < 0.112))  # noqa: E731
    tray = lambda x, y: np.where(rim(x, y), 0.05, np.where(inside(x, y), 0.044, 0.0))  # noqa: E731
    depth = _depth_of(tray, cam, levels=(0.0, 0.044, 0.05))
    assert oracle_flatness(depth, depth < 0.99, cam) == pytest.approx(1.0)


def test_oracle_rejects_a_round_top_and_counts_only_the_top_level():
    cam = _camera()
    r = 0.1
    ball = lambda x, y: np.where(x**2 + y**2 < r**2, r + np.sqrt(np.maximum(r**2 - x**2 - y**2, 0.0)), 0.0)  # noqa: E731
    depth = _depth_of(ball, cam)
    assert oracle_flatness(depth, depth < 0.99, cam) == 0.0
    # A box with a lower step beside it: only the top level is the plane.
    step = lambda x, y: np.where((np.abs(x) < 0.1) & (np.abs(y) < 0.1), np.where(y > 0, 0.08, 0.03), 0.0)  # noqa: E731
    depth = _depth_of(step, cam, levels=(0.0, 0.03, 0.08))
    mask = depth < 0.99
    assert oracle_flatness(depth, mask, cam) == pytest.approx(0.5, abs=0.03)


def test_oracle_counts_a_second_view_against_the_top_level():
    """As the extractor counts the side camera's points (rocs.properties.flatness): another
    view's pixels in the top band are plane points, all of them object points."""
    cam = _camera()
    box = lambda x, y: np.where((np.abs(x) < 0.1) & (np.abs(y) < 0.1), 0.08, 0.0)  # noqa: E731
    depth = _depth_of(box, cam, levels=(0.0, 0.08))
    mask = depth < 0.99
    # The second view, here a box with a lower step, half of it at the top's level.
    step = lambda x, y: np.where((np.abs(x) < 0.1) & (np.abs(y) < 0.1), np.where(y > 0, 0.08, 0.03), 0.0)  # noqa: E731
    beside_depth = _depth_of(step, cam, levels=(0.0, 0.03, 0.08))
    beside_mask = beside_depth < 0.99
    plane_beside = beside_mask & np.isclose(beside_depth, 1.0 - 0.08)
    expected = (mask.sum() + plane_beside.sum()) / (mask.sum() + beside_mask.sum())
    assert oracle_flatness(depth, mask, cam, beside=(beside_depth, beside_mask, cam)) == pytest.approx(expected, abs=1e-9)
    # About half the second view is plane (its upper half, nearer the camera, a little more).
    assert 0.6 < expected < 0.8
    # In the band but not level (the upper part of a face below the top's edge, as the side
    # camera sees it): not the plane's. Here a 17 deg slope from the top's level down to the table.
    slope = lambda x, y: np.where((np.abs(x) < 0.1) & (np.abs(y) < 0.1), np.where(y > 0, 0.08, np.maximum(0.08 + 0.3 * y, 0.0)), 0.0)  # noqa: E731
    sloped_depth = _depth_of(slope, cam)
    sloped_mask = sloped_depth < 0.99
    flat_half = sloped_mask & (sloped_depth <= 1.0 - 0.08 + 1e-4)
    counted = oracle_flatness(depth, mask, cam, beside=(sloped_depth, sloped_mask, cam))
    assert counted == pytest.approx((mask.sum() + flat_half.sum()) / (mask.sum() + sloped_mask.sum()), abs=0.02)
    assert counted < oracle_flatness(depth, mask, cam, beside=(sloped_depth, sloped_mask, cam), max_tilt_deg=20.0)
    # A rejected top stays 0 whatever the other view shows.
    r = 0.1
    ball = lambda x, y: np.where(x**2 + y**2 < r**2, r + np.sqrt(np.maximum(r**2 - x**2 - y**2, 0.0)), 0.0)  # noqa: E731
    ball_depth = _depth_of(ball, cam)
    assert oracle_flatness(ball_depth, ball_depth < 0.99, cam, beside=(depth, mask, cam)) == 0.0
