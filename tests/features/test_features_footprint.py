"""Outline.contains, which tests the half-planes one after another on the points still
inside, answers as the test of every point against every half-plane does."""

from __future__ import annotations

import numpy as np
import pytest

from rocs.features.footprint import outline


def every_half_plane(shape, xy: np.ndarray) -> np.ndarray:
    """The plain test: each point against each of the outline's grown half-planes."""
    a, b, c = shape.equations[:, 0], shape.equations[:, 1], shape.equations[:, 2]
    return np.all(xy[:, :1] * a + xy[:, 1:] * b + c <= shape.grow, axis=1)


def boundary_points(shape, rng, per_edge: int = 50) -> np.ndarray:
    """For each grown half-plane, points on its line as the test sees it: the last
    floating-point coordinate whose offset is still <= grow, with the next one beyond it,
    found by bisection along the coordinate the line is least parallel to."""
    points = []
    for a, b, c in shape.equations:
        t = rng.uniform(-1.0, 1.0, per_edge)
        foot = -(c - shape.grow) * np.array([a, b])
        near = foot + t[:, None] * np.array([-b, a])  # the line a x + b y + c = grow, about
        axis = 1 if abs(b) >= abs(a) else 0
        normal = np.array([a, b])
        inner = near - 0.01 * normal  # offsets about grow - 0.01: inside this half-plane
        outer = near + 0.01 * normal
        offset = lambda p: p[:, :1] * a + p[:, 1:] * b + c  # noqa: E731
        for _ in range(200):
            mid = inner.copy()
            mid[:, axis] = 0.5 * (inner[:, axis] + outer[:, axis])
            ok = offset(mid)[:, 0] <= shape.grow
            inner[ok, axis], outer[~ok, axis] = mid[ok, axis], mid[~ok, axis]
        beyond = inner.copy()
        beyond[:, axis] = np.nextafter(inner[:, axis], outer[:, axis])
        points += [inner, beyond]
    return np.vstack(points)


@pytest.mark.parametrize("seed", range(6))
def test_contains_equals_the_test_of_every_half_plane(seed):
    rng = np.random.default_rng(seed)
    centre = rng.uniform(-0.3, 0.3, 2)
    cloud = centre + rng.normal(size=(200, 2)) * rng.uniform(0.01, 0.1, 2)
    shape = outline(cloud, grow=float(rng.uniform(0.0005, 0.005)))
    lo, hi = cloud.min(axis=0) - 2 * shape.grow, cloud.max(axis=0) + 2 * shape.grow
    xy = np.vstack([
        rng.uniform(-1.0, 1.0, (20_000, 2)),  # a whole view, mostly outside
        rng.uniform(lo, hi, (20_000, 2)),  # around the outline
        boundary_points(shape, rng),
        cloud,  # the points it was drawn around (all inside)
    ])
    inside = shape.contains(xy)
    assert inside.dtype == bool and inside.shape == (len(xy),)
    np.testing.assert_array_equal(inside, every_half_plane(shape, xy))
    assert inside[-len(cloud):].all()
    assert 0 < inside.sum() < len(xy)


def test_points_exactly_on_the_grown_edges_and_corners_are_inside():
    # An axis-aligned square's half-planes are exact in binary: x = 1.25 is on the grown
    # edge exactly, (1.25, 1.25) on the corner of the grown bounding box.
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] * 3)
    shape = outline(square, grow=0.25)
    on = np.array([[1.25, 0.5], [-0.25, 0.5], [0.5, 1.25], [0.5, -0.25], [1.25, 1.25], [-0.25, -0.25], [1.25, -0.25]])
    off = on + np.array([[1e-12, 0], [-1e-12, 0], [0, 1e-12], [0, -1e-12], [1e-12, 0], [0, -1e-12], [0, -1e-12]])
    np.testing.assert_array_equal(shape.contains(on), np.ones(len(on), dtype=bool))
    np.testing.assert_array_equal(shape.contains(off), np.zeros(len(off), dtype=bool))
    np.testing.assert_array_equal(shape.contains(np.vstack([on, off])), every_half_plane(shape, np.vstack([on, off])))


def test_a_sharp_corner_reaches_beyond_the_bounding_box_grown():
    # Grown half-planes meet a sharp corner's growth far out (grow / sin(half the angle)):
    # a point there is inside although it lies outside the hull's box grown by grow.
    sliver = np.array([[0.0, 0.0], [1.0, 0.01], [1.0, -0.01]] * 4)
    shape = outline(sliver, grow=0.01)
    beyond = np.array([[-0.5, 0.0], [-0.02, 0.0], [-2.0, 0.0]])
    np.testing.assert_array_equal(shape.contains(beyond), every_half_plane(shape, beyond))
    assert shape.contains(beyond)[:2].all() and not shape.contains(beyond)[2]


def test_no_points():
    shape = outline(np.random.default_rng(0).normal(size=(20, 2)), grow=0.001)
    assert shape.contains(np.empty((0, 2))).shape == (0,)
