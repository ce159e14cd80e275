"""Property-based invariants of the extractors: a box does not change when the scene is
moved along the table or its points are reordered, and a plane's flatness is 1."""

from __future__ import annotations

import dataclasses

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rocs.config import ExtractionConfig
from rocs.features import bounding_box, top_level_plane
from rocs.features.clouds import Cloud
from rocs.features.segmentation import Plane, Table
from rocs_test_scene import camera

TABLE = Table(Plane(np.array([0.0, 0.0, 1.0]), 0.0), noise=0.001, margin=0.004)
PARAMS = ExtractionConfig()


def _box_cloud(rng: np.random.Generator, size: tuple[float, float, float], n: int) -> np.ndarray:
    """Points on the visible faces (front, top) of an axis-aligned box standing at the origin."""
    l, w, h = size
    front = np.column_stack([np.full(n, -l / 2), rng.uniform(-w / 2, w / 2, n), rng.uniform(0.005, h, n)])
    top = np.column_stack([rng.uniform(-l / 2, l / 2, n), rng.uniform(-w / 2, w / 2, n), np.full(n, h)])
    return np.vstack([front, top])


def _moved(cam, shift: np.ndarray):
    pose = np.array(cam.world_from_camera, dtype=float)
    pose[:3, 3] += shift
    return dataclasses.replace(cam, world_from_camera=pose)


sizes = st.tuples(st.floats(0.05, 0.4), st.floats(0.05, 0.4), st.floats(0.02, 0.3))
shifts = st.tuples(st.floats(-0.3, 0.3), st.floats(-0.3, 0.3))


@settings(max_examples=40, deadline=None)
@given(size=sizes, shift=shifts, seed=st.integers(0, 2**31 - 1))
def test_box_is_invariant_to_moving_the_scene_along_the_table_and_to_point_order(size, shift, seed):
    rng = np.random.default_rng(seed)
    points = _box_cloud(rng, size, 400)
    side = camera("side", (-1.0, 0.0, 0.45), (0.0, 0.0, 0.06))
    pixels = np.zeros((len(points), 2), dtype=int)
    base = bounding_box(Cloud(points, pixels, side), TABLE)

    offset = np.array([shift[0], shift[1], 0.0])
    moved = bounding_box(Cloud(points + offset, pixels, _moved(side, offset)), TABLE)
    order = rng.permutation(len(points))
    shuffled = bounding_box(Cloud(points[order], pixels[order], side), TABLE)
    for other in (moved, shuffled):
        assert np.isclose(other.length, base.length, atol=1e-9)
        assert np.isclose(other.width, base.width, atol=1e-9)
        assert np.isclose(other.height, base.height, atol=1e-9)
    # and the box is the box: the front-to-back and side-to-side spans of the points
    assert size[0] * 0.95 < base.length <= size[0] + 1e-9
    assert size[1] * 0.95 < base.width < size[1] + 0.01


@settings(max_examples=25, deadline=None)
@given(side=st.tuples(st.floats(0.08, 0.4), st.floats(0.08, 0.4)), height=st.floats(0.01, 0.3), seed=st.integers(0, 2**31 - 1))
def test_a_flat_top_seen_from_above_has_flatness_one(side, height, seed):
    rng = np.random.default_rng(seed)
    top_camera = camera("top", (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0))
    # a regular grid at the top camera's pixel pitch, as a depth image samples a plane
    pitch = (1.0 - height) / top_camera.fx
    xs = np.arange(-side[0] / 2, side[0] / 2, pitch)
    ys = np.arange(-side[1] / 2, side[1] / 2, pitch)
    gx, gy = np.meshgrid(xs, ys)
    points = np.column_stack([gx.ravel(), gy.ravel(), np.full(gx.size, height)])
    points[:, 2] += rng.normal(0.0, 0.0003, len(points))  # sub-millimetre sensor noise
    pixels = np.column_stack(np.unravel_index(np.arange(len(points)), gx.shape))
    result = top_level_plane(
        Cloud(points, pixels, top_camera), TABLE,
        leaf=PARAMS.voxel_leaf, threshold=PARAMS.ransac_threshold, iterations=PARAMS.ransac_iterations, seed=PARAMS.seed,
        normal_radius=PARAMS.normal_radius, normal_angle=PARAMS.normal_angle,
    )
    assert result.plane_points == result.object_points
    assert result.agreement >= PARAMS.normal_agreement
