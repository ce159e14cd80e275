"""Table plane, object points and the bounding box on synthetic planes and boxes."""

import numpy as np
import pytest

from rocs.features import Cloud, MeasurementError, bounding_box, depth_to_cloud, find_table, object_points, ransac_plane
from rocs_test_scene import Box, Scene, Sphere, camera, render

SIDE = camera("side", (-1.0, 0.0, 0.45), (0.0, 0.0, 0.06))
GEOMETRY = dict(leaf=0.0025, threshold=0.02, iterations=10_000, seed=0)
ROI = dict(radius=0.65, max_height=0.6, cluster_distance=0.01)
MARKER = np.array([0.0, -0.33, 0.0])


def _tilted_plane(n: int, normal, noise: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    normal = np.asarray(normal, float) / np.linalg.norm(normal)
    a = np.cross(normal, [1.0, 0.0, 0.0])
    a /= np.linalg.norm(a)
    b = np.cross(normal, a)
    uv = rng.uniform(-0.5, 0.5, (n, 2))
    return uv[:, :1] * a + uv[:, 1:] * b + rng.normal(0, noise, (n, 1)) * normal + [0.0, 0.0, 0.1]


def test_ransac_finds_a_noisy_tilted_plane_among_outliers():
    plane_points = _tilted_plane(4000, [0.1, -0.05, 1.0], 0.002, seed=1)
    outliers = np.random.default_rng(2).uniform(-0.5, 0.5, (1000, 3)) + [0, 0, 0.6]
    plane, inliers = ransac_plane(np.vstack([plane_points, outliers]), 0.02, 10_000, seed=0)
    truth = np.array([0.1, -0.05, 1.0]) / np.linalg.norm([0.1, -0.05, 1.0])
    assert np.degrees(np.arccos(abs(plane.normal @ truth))) < 1.0
    assert inliers[:4000].mean() > 0.99 and inliers[4000:].mean() < 0.05
    again, inliers_again = ransac_plane(np.vstack([plane_points, outliers]), 0.02, 10_000, seed=0)
    assert np.array_equal(plane.normal, again.normal) and np.array_equal(inliers, inliers_again)


@pytest.fixture(scope="module")
def box_scene():
    # A 0.16 x 0.20 x 0.08 m box at the origin and a tall thin post 0.9 m away (outside the ROI).
    scene = Scene(boxes=[Box((-0.08, -0.10, 0.0), (0.08, 0.10, 0.08)), Box((0.4, 0.75, 0.0), (0.45, 0.8, 0.3))])
    return depth_to_cloud(render(scene, SIDE, supersample=1))


def test_table_is_the_plane_through_the_marker(box_scene):
    table = find_table(box_scene, MARKER, **GEOMETRY)
    assert np.degrees(np.arccos(table.plane.normal[2])) < 0.05
    assert abs(table.plane.offset) < 1e-4
    assert table.margin == pytest.approx(0.002)  # noise-free depth: the floor of the margin


def test_box_extent_from_the_side(box_scene):
    table = find_table(box_scene, MARKER, **GEOMETRY)
    obj = object_points(box_scene, table, MARKER, **ROI)
    assert obj.points[:, 0].max() < 0.1  # the post is not part of the object
    box = bounding_box(obj, table)
    # The camera looks down on the top face, so the whole depth (x) extent is visible.
    assert box.length == pytest.approx(0.16, abs=0.003)
    assert box.width == pytest.approx(0.20, abs=0.002)
    assert box.height == pytest.approx(0.08, abs=0.002)
    raw = bounding_box(obj, table, edge_correction=False)
    assert raw.width < box.width and raw.width == pytest.approx(0.20, abs=0.003)


def test_one_lateral_view_sees_only_the_front_of_a_ball():
    # A ball seen from slightly above: the depth extent is well short of its diameter.
    cloud = depth_to_cloud(render(Scene(spheres=[Sphere((0.0, 0.0, 0.06), 0.06)]), SIDE, supersample=1))
    table = find_table(cloud, MARKER, **GEOMETRY)
    box = bounding_box(object_points(cloud, table, MARKER, **ROI), table)
    assert box.width == pytest.approx(0.12, abs=0.003)
    assert box.height == pytest.approx(0.12, abs=0.003)
    assert box.length < 0.09


def test_no_table_through_the_marker_and_no_object():
    cloud = depth_to_cloud(render(Scene(), SIDE, supersample=1))
    with pytest.raises(MeasurementError, match="no plane through the reference marker"):
        find_table(cloud, np.array([0.0, 0.0, 0.3]), **GEOMETRY)
    table = find_table(cloud, MARKER, **GEOMETRY)
    with pytest.raises(MeasurementError, match="no points above the table"):
        object_points(cloud, table, MARKER, **ROI)
    few = Cloud(np.array([[0.0, 0.0, 0.05]] * 5), np.zeros((5, 2), int), cloud.camera)
    with pytest.raises(MeasurementError, match="too few"):
        bounding_box(few, table)


def test_camera_straight_above_has_no_view_direction():
    cam = camera("top", (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0))
    cloud = depth_to_cloud(render(Scene(boxes=[Box((-0.05, -0.05, 0.0), (0.05, 0.05, 0.05))]), cam, supersample=1))
    table = find_table(cloud, MARKER, **GEOMETRY)
    with pytest.raises(MeasurementError, match="straight down"):
        bounding_box(object_points(cloud, table, MARKER, **ROI), table)
