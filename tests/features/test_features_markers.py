"""Marker detection and pose on markers rendered at known poses through a known camera."""

import numpy as np
import pytest

from rocs.core.observation import MarkerSpec, RGBDFrame
from rocs.core.errors import RocsError
from rocs.features import detect_corners, find_marker, marker_depth_centre
from rocs_test_scene import DICT, Marker, Scene, camera, render

REF = MarkerSpec(DICT, 0, 0.14)
SMALL = MarkerSpec(DICT, 1, 0.03)
TOP = camera("top", (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0))
SIDE = camera("side", (-1.0, 0.0, 0.45), (0.0, 0.0, 0.06))


@pytest.fixture(scope="module")
def top_frame():
    scene = Scene(markers=[Marker(REF, (0.05, -0.33, 0.0), yaw=0.3), Marker(SMALL, (0.02, 0.04, 0.0), yaw=-0.5)])
    return render(scene, TOP, supersample=2)


def test_pose_of_a_marker_seen_from_above(top_frame):
    pose = find_marker(top_frame, REF)
    assert pose is not None
    assert np.allclose(pose.world_position[:2], [0.05, -0.33], atol=0.002)
    assert abs(pose.world_position[2]) < 0.006  # PnP depth of a 14 cm marker at 1 m
    assert np.degrees(np.arccos(pose.world_from_marker[2, 2])) < 1.0  # z axis up
    x_axis = pose.world_from_marker[:3, 0]
    assert np.arctan2(x_axis[1], x_axis[0]) == pytest.approx(0.3, abs=0.01)
    assert pose.distance == pytest.approx(np.linalg.norm([0.05, -0.33, 1.0]), abs=0.006)
    assert pose.reprojection_error < 0.5


def test_depth_pins_the_marker_centre_to_a_millimetre(top_frame):
    pose = find_marker(top_frame, SMALL)
    assert pose is not None
    centre = marker_depth_centre(top_frame, pose)
    world = TOP.world_from_camera[:3, :3] @ centre + TOP.world_from_camera[:3, 3]
    assert np.allclose(world, [0.02, 0.04, 0.0], atol=0.001)


def test_oblique_view_and_depth_centre():
    frame = render(Scene(markers=[Marker(REF, (0.0, -0.33, 0.0))]), SIDE, supersample=2)
    pose = find_marker(frame, REF)
    assert pose is not None
    assert np.linalg.norm(pose.world_position - [0.0, -0.33, 0.0]) < 0.03
    centre = marker_depth_centre(frame, pose)
    world = SIDE.world_from_camera[:3, :3] @ centre + SIDE.world_from_camera[:3, 3]
    assert np.allclose(world, [0.0, -0.33, 0.0], atol=0.003)


def test_absent_marker_and_missing_depth(top_frame):
    assert find_marker(top_frame, MarkerSpec(DICT, 7, 0.05)) is None
    pose = find_marker(top_frame, SMALL)
    no_depth = RGBDFrame(TOP, top_frame.rgb, np.zeros_like(top_frame.depth))
    assert marker_depth_centre(no_depth, pose) is None


def test_bad_input_is_named():
    with pytest.raises(RocsError, match="not an OpenCV ArUco dictionary"):
        detect_corners(np.zeros((10, 10, 3), np.uint8), "DICT_NOPE")
    with pytest.raises(RocsError, match="uint8"):
        detect_corners(np.zeros((10, 10, 3), np.float32), DICT, where="side camera image")
    with pytest.raises(RocsError, match=r"shape \(H, W, 3\)"):
        detect_corners(np.zeros((10, 10, 5), np.uint8), DICT)
