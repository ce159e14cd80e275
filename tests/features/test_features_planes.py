"""The top-level plane and its normal-agreement test on shapes with known answers."""

import numpy as np
import pytest

from rocs.config import ExtractionConfig
from rocs.features import depth_to_cloud, find_table, object_points, surface_normals, top_level_plane
from rocs_test_scene import Box, Scene, Sphere, camera, open_box, render

TOP = camera("top", (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0))
MARKER = np.array([0.0, -0.33, 0.0])
GEOMETRY = dict(leaf=0.0025, threshold=0.02, iterations=10_000, seed=0)
PLANE = dict(normal_radius=0.02, normal_angle=0.26, **GEOMETRY)
# Acceptance is flatness's decision (rocs.properties.flatness), so planes are held to its threshold.
REQUIRED = ExtractionConfig().normal_agreement


def _top_plane(scene: Scene, noise: float = 0.0):
    cloud = depth_to_cloud(render(scene, TOP, supersample=1, noise=noise, seed=3))
    table = find_table(cloud, MARKER, **GEOMETRY)
    obj = object_points(cloud, table, MARKER, radius=0.65, max_height=0.6, cluster_distance=0.01)
    return top_level_plane(obj, table, **PLANE)


def test_closed_box_top_is_accepted_and_nearly_all_of_what_is_seen():
    plane = _top_plane(Scene(boxes=[Box((-0.08, -0.10, 0.0), (0.08, 0.10, 0.08))]), noise=0.001)
    assert plane.agreement >= REQUIRED
    assert plane.top == pytest.approx(0.08, abs=0.004)
    assert plane.tilt < np.radians(1)
    # From 1 m above, the walls show as thin slivers: the top face is most of the object.
    assert 0.85 < plane.plane_points / plane.object_points <= 1.0


def test_ball_cap_is_rejected():
    plane = _top_plane(Scene(spheres=[Sphere((0.0, 0.0, 0.06), 0.06)]))
    assert plane.agreement < REQUIRED
    assert plane.agreement < 0.8


def test_cup_rim_is_rejected_though_its_floor_is_flat():
    plane = _top_plane(Scene(boxes=open_box((0.0, 0.0), (0.09, 0.09), 0.10, 0.004, 0.008)))
    assert plane.agreement < REQUIRED
    assert plane.top == pytest.approx(0.10, abs=0.002)


def test_book_top_is_flat():
    plane = _top_plane(Scene(boxes=[Box((-0.10, -0.075, 0.0), (0.10, 0.075, 0.03))]), noise=0.001)
    assert plane.agreement >= REQUIRED
    assert plane.plane_points / plane.object_points > 0.9
    assert plane.top == pytest.approx(0.03, abs=0.004)


def test_normals_of_a_plane_face_the_viewpoint():
    rng = np.random.default_rng(0)
    points = np.column_stack([rng.uniform(-0.1, 0.1, (3000, 2)), np.zeros(3000)])
    normals = surface_normals(points, 0.02, np.array([0.0, 0.0, -1.0]))
    assert np.allclose(normals, [0.0, 0.0, -1.0], atol=1e-6)


def test_tray_with_a_low_rim_is_one_level_top():
    """A tray's rim stands 6 mm above its floor, within the plane's 2 cm inlier band: the
    rim and the floor are one top-level plane, and both are level. Normals over the default
    neighbourhood must not tilt where it straddles the rim's step."""
    cfg = ExtractionConfig()
    tray = Scene(boxes=open_box((0.0, 0.0), (0.36, 0.30), 0.040, 0.004, 0.034))
    cloud = depth_to_cloud(render(tray, TOP, supersample=1, noise=0.0015, seed=3))
    table = find_table(cloud, MARKER, **GEOMETRY)
    obj = object_points(cloud, table, MARKER, radius=0.65, max_height=0.6, cluster_distance=0.01)
    plane = top_level_plane(obj, table, **{**PLANE, "normal_radius": cfg.normal_radius})
    assert plane.agreement >= cfg.normal_agreement, plane.agreement
    assert plane.plane_points / plane.object_points > 0.9
    # The step is what a smaller neighbourhood trips on (its normals cross the rim).
    small = top_level_plane(obj, table, **{**PLANE, "normal_radius": 0.012})
    assert small.agreement < plane.agreement
