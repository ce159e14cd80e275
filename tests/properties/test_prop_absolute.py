"""The absolute-scale extensions on analytic scenes with exact answers, and on the twin
against its ground truth."""

from __future__ import annotations

import numpy as np
import pytest

from rocs.config import AcquisitionConfig, ExtractionConfig
from rocs.core.errors import MeasurementError
from rocs.core.observation import CameraModel, RGBDFrame
from rocs.core.status import Status
from rocs.experiments import extract
from rocs.features.clouds import depth_to_cloud
from rocs.features.footprint import cavity_volume, outline, top_outline
from rocs.features.segmentation import Plane, Table
from rocs.properties import absolute

CAMERA_HEIGHT = 1.0


def _look_down() -> np.ndarray:
    # OpenCV axes: x right = world -y, y down = world -x, z forward = world -z
    T = np.eye(4)
    T[:3, :3] = np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    T[:3, 3] = [0.0, 0.0, CAMERA_HEIGHT]
    return T


def _frame(levels: list[tuple[float, object]], width=320, height=240, f=300.0) -> RGBDFrame:
    """A straight-down depth frame of flat levels: ``(height, inside(x, y))``; a ray meets the
    highest level that is there where it crosses it."""
    cam = CameraModel("top", width, height, f, f, (width - 1) / 2, (height - 1) / 2, _look_down())
    v, u = np.mgrid[0:height, 0:width]
    depth = np.full((height, width), CAMERA_HEIGHT)  # the table, at height 0
    for z, inside in sorted(levels, key=lambda level: level[0]):
        d = CAMERA_HEIGHT - z
        x, y = -(v - cam.cy) / cam.fy * d, -(u - cam.cx) / cam.fx * d
        depth[inside(x, y)] = d
    rgb = np.zeros((height, width, 3), dtype=np.uint8)
    return RGBDFrame(cam, rgb, depth.astype(np.float32))


TABLE = Table(Plane(np.array([0.0, 0.0, 1.0]), 0.0), 0.001, 0.005)


def _box(half_x, half_y):
    return lambda x, y: (np.abs(x) <= half_x) & (np.abs(y) <= half_y)


def _vessel(outer=0.10, wall=0.005, rim=0.06, floor=0.02):
    """A square vessel: walls ``wall`` thick up to ``rim``, its floor at ``floor``."""
    inner = outer - wall
    ring = lambda x, y: _box(outer, outer)(x, y) & ~_box(inner, inner)(x, y)  # noqa: E731
    return [(rim, ring), (floor, _box(inner, inner))], (2 * inner) ** 2 * (rim - floor)


def test_top_outline_of_a_box_top_is_its_area():
    frame = _frame([(0.05, _box(0.08, 0.05))])
    cloud = depth_to_cloud(frame)
    obj = cloud.subset(TABLE.height(cloud.points) > 0.01)
    area = top_outline(obj, TABLE, band=0.02).area
    assert area == pytest.approx(0.16 * 0.10, rel=0.02)


def test_cavity_volume_of_a_square_vessel_is_its_inner_box():
    levels, truth = _vessel()
    cloud = depth_to_cloud(_frame(levels))
    obj = cloud.subset(TABLE.height(cloud.points) > 0.015)
    volume = cavity_volume(obj, cloud, TABLE, rim=0.06, margin=absolute.CAVITY_MARGIN)
    assert volume.volume == pytest.approx(truth, rel=0.03)
    assert volume.mean_depth == pytest.approx(0.04, rel=0.03)


def test_outline_of_points_on_a_line_is_a_measurement_error():
    with pytest.raises(MeasurementError):
        outline(np.column_stack([np.linspace(0, 1, 20), np.zeros(20)]), 0.0)


def _features(box_height, base, levels):
    cloud = depth_to_cloud(_frame(levels))
    obj = cloud.subset(TABLE.height(cloud.points) > 0.015)
    box = type("Box", (), {"height": box_height, "extent": (0.2, 0.2, box_height)})()
    cav = type("Cavity", (), {"base": base})()
    return absolute.AbsoluteFeatures(box, cav, obj, cloud, TABLE, {})


def test_capacity_in_millilitres_and_the_one_centimetre_rule():
    levels, truth = _vessel()
    values = {v.property: v for v in absolute.extract(_features(0.06, 0.02, levels), ExtractionConfig())}
    assert values["capacity"].status == Status.OK and values["capacity"].value[0] == pytest.approx(truth * 1e6, rel=0.03)
    assert values["cavity_depth"].value[0] == pytest.approx(0.04)
    # a cavity shallower than hollowness_min_depth is none, as hollowness's rule says
    shallow = {v.property: v for v in absolute.extract(_features(0.06, 0.055, levels), ExtractionConfig())}
    assert shallow["capacity"].status == Status.SANITIZED and shallow["capacity"].value == (0.0,)
    assert "below 1.0 cm" in shallow["cavity_depth"].reason


def test_missing_steps_fail_with_their_reason():
    features = absolute.AbsoluteFeatures(None, None, None, None, None, {"side": "reference marker 0 not seen by the side camera"})
    values = {v.property: v for v in absolute.extract(features, ExtractionConfig())}
    assert all(v.status == Status.FAILED for v in values.values())
    assert "side camera" in values["extent"].reason and "height" in values["capacity"].reason


@pytest.fixture(scope="module")
def twin():
    from acquisition.twin.backend import TwinBackend
    from acquisition.twin.catalog import load_catalog
    from rocs_testing import CATALOG

    backend = TwinBackend(load_catalog(CATALOG), AcquisitionConfig().twin)
    yield backend
    backend.close()


@pytest.mark.parametrize("instance", ["bowl_1", "plate_1", "tray_1"])
def test_twin_capacity_and_top_area_within_ten_percent_of_the_truth(twin, instance):
    from acquisition import experiments

    cls = instance.rsplit("_", 1)[0]
    observation = experiments.visual(twin, instance, cls, 1, 11, AcquisitionConfig().experiments)
    truth = twin.ground_truth()
    values = extract(observation, ExtractionConfig()).values
    assert values[("top_area", "top_area")][0] == pytest.approx(truth["top_area"], rel=0.10)
    if truth["cavity_depth"] >= 0.01:
        assert values[("capacity", "capacity")][0] == pytest.approx(truth["capacity"], rel=0.10)
    else:  # the tray's 6 mm rim: no cavity by the 1 cm rule, though it would hold a litre
        assert values[("capacity", "capacity")][:2] == (0.0, Status.SANITIZED)
