"""Back-projection and the voxel grid, on hand-computed cases."""

import numpy as np
import pytest

from rocs.core.observation import CameraModel, RGBDFrame
from rocs.core.errors import RocsError
from rocs.features import depth_to_cloud, voxel_grid
from rocs_test_scene import Scene, camera, render


def test_back_projection_of_single_pixels():
    cam = CameraModel("c", 4, 3, 2.0, 2.0, 1.5, 1.0, np.eye(4))
    depth = np.zeros((3, 4), np.float32)
    depth[1, 1] = 2.0  # half a pixel left of the principal point
    depth[0, 3] = 1.0
    depth[2, 0] = np.nan  # no return
    cloud = depth_to_cloud(RGBDFrame(cam, np.zeros((3, 4, 3), np.uint8), depth))
    assert len(cloud) == 2
    by_pixel = {tuple(p): q for p, q in zip(cloud.pixels.tolist(), cloud.points)}
    assert np.allclose(by_pixel[(1, 1)], [-0.5, 0.0, 2.0])
    assert np.allclose(by_pixel[(0, 3)], [0.75, -0.5, 1.0])
    assert np.allclose(cloud.footprint(), [0.5, 1.0])  # row-major: pixel (0, 3) first


def test_table_seen_through_a_tilted_camera_lies_on_z0():
    frame = render(Scene(), camera("side", (-1.0, 0.0, 0.45), (0.0, 0.0, 0.06)), supersample=1)
    cloud = depth_to_cloud(frame)
    assert len(cloud) > 10_000
    assert np.abs(cloud.points[:, 2]).max() < 1e-6  # float32 depth
    assert depth_to_cloud(frame, max_range=1.0).points.shape[0] < len(cloud)


def test_voxel_grid_centroids_and_map():
    points = np.array([[0.1, 0.1, 0.1], [0.3, 0.3, 0.3], [1.2, 0.1, 0.1], [0.2, 0.2, 0.2]])
    grid = voxel_grid(points, 1.0)
    assert len(grid.points) == 2
    assert grid.counts.sum() == 4
    first = grid.voxel_of_point[0]
    assert grid.voxel_of_point[1] == first and grid.voxel_of_point[3] == first
    assert np.allclose(grid.points[first], [0.2, 0.2, 0.2])
    assert np.allclose(grid.points[grid.voxel_of_point[2]], [1.2, 0.1, 0.1])
    with pytest.raises(RocsError, match="leaf"):
        voxel_grid(points, 0.0)


def test_frame_that_disagrees_with_its_camera_is_rejected():
    cam = CameraModel("side", 4, 3, 2.0, 2.0, 1.5, 1.0, np.eye(4))
    with pytest.raises(RocsError, match="side camera: depth image is 3x4"):
        depth_to_cloud(RGBDFrame(cam, np.zeros((4, 3, 3), np.uint8), np.zeros((4, 3), np.float32)))


@pytest.mark.parametrize("keys", [
    np.array([5], np.int32),
    np.array([7, 7, 7, 7], np.int32),
    np.array([2**31 - 1, 0, 2**31 - 1, 1, 0], np.int32),
    np.random.default_rng(0).integers(0, 50, 10_000).astype(np.int32),  # many repeats
    np.random.default_rng(1).integers(0, 2**31 - 1, 10_000).astype(np.int32),  # few
    np.sort(np.random.default_rng(2).integers(0, 1000, 5_000)).astype(np.int32),  # already sorted
])
def test_unique_inverse_is_numpys(keys):
    from rocs.features.clouds import unique_inverse

    _, inverse, counts = np.unique(keys, return_inverse=True, return_counts=True)
    ours, our_counts = unique_inverse(keys)
    np.testing.assert_array_equal(ours, inverse.ravel())
    np.testing.assert_array_equal(our_counts, counts)


def test_voxel_grid_of_a_grid_beyond_32_bit_keys_is_the_same_kind_of_answer():
    # 10^4 points over 100 m at 2.5 mm leaves span more than 2^31 voxels: np.unique's path.
    points = np.random.default_rng(3).uniform(-50.0, 50.0, (10_000, 3))
    grid = voxel_grid(np.vstack([points, points[:10]]), 0.0025)  # ten points twice
    assert len(grid.points) == 10_000 and grid.counts.sum() == 10_010
    np.testing.assert_allclose(grid.points[grid.voxel_of_point[:10_000]], points, atol=1e-12)
    assert sorted(grid.counts[grid.voxel_of_point[:10]]) == [2] * 10
