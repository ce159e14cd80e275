"""rocs.extraction.extract end to end on rendered observations with known answers."""

import math

import numpy as np
import pytest

from rocs.core.observation import MarkerSpec, Observation, RigidityData, RoughnessData, VisualData, WeightData
from rocs.config import ExtractionConfig
from rocs.core.errors import RocsError
from rocs.experiments import extract
from rocs.core.status import Status
from rocs.store import Store
from rocs_test_scene import DICT, Box, Marker, Scene, camera, open_box, render
from test_features_contact import press_trace
from test_features_ramp_scale import RAMP_MARKER, ramp_frames

REF = MarkerSpec(DICT, 0, 0.14)
CAV = MarkerSpec(DICT, 1, 0.03)
SIDE = camera("side", (-1.0, 0.0, 0.45), (0.0, 0.0, 0.06))
TOP = camera("top", (0.0, 0.0, 1.0), (0.0, 0.0, 0.0), up=(1.0, 0.0, 0.0))
PARAMS = ExtractionConfig()


def visual(scene: Scene, *, side_marker: bool = True, seed: int = 0) -> VisualData:
    side_scene = scene if side_marker else Scene(boxes=scene.boxes, markers=[m for m in scene.markers if m.spec != REF])
    side = render(side_scene, SIDE, supersample=2, noise=0.001, seed=seed)
    top = render(scene, TOP, supersample=2, noise=0.001, seed=seed + 1)
    return VisualData(side, top, REF, CAV)


def observation(experiment: str, data, **kw) -> Observation:
    return Observation("cup_1", "cup", 1, experiment, "test", 0, data, **kw)


@pytest.fixture(scope="module")
def cup_result():
    # An open box 12 x 10 x 9 cm with a 1 cm floor and the cavity marker on it.
    scene = Scene(boxes=open_box((0.0, 0.0), (0.12, 0.10), 0.09, 0.004, 0.01), markers=[Marker(REF, (0.0, -0.33, 0.0)), Marker(CAV, (0.0, 0.0, 0.01))])
    return extract(observation("visual", visual(scene)), PARAMS)


def test_open_box_size_extent_hollowness_flatness(cup_result):
    v = cup_result.values
    assert cup_result.status == Status.OK
    assert v[("extent", "width")][0] == pytest.approx(0.10, abs=0.003)
    assert v[("extent", "height")][0] == pytest.approx(0.09, abs=0.003)
    assert v[("extent", "length")][0] == pytest.approx(0.12, abs=0.008)
    length, width, height = (v[("size", d)][0] for d in ("length", "width", "height"))
    assert max(length, width, height) == 1.0
    assert width / height == pytest.approx(0.10 / 0.09, rel=0.05)
    assert v[("hollowness", "hollowness")] == (pytest.approx(0.08 / 0.09, abs=0.02), Status.OK, "")
    value, status, reason = v[("flatness", "flatness")]
    assert (value, status) == (0.0, Status.SANITIZED) and "normals agree" in reason
    assert cup_result.context["height"] == pytest.approx(0.09, abs=0.003)
    assert cup_result.features["cavity"].source == "depth"


def test_closed_box_is_flat_and_not_hollow():
    scene = Scene(boxes=[Box((-0.08, -0.10, 0.0), (0.08, 0.10, 0.06))], markers=[Marker(REF, (0.0, -0.33, 0.0)), Marker(CAV, (0.0, 0.0, 0.06))])
    result = extract(observation("visual", visual(scene)), PARAMS)
    value, status, reason = result.values[("hollowness", "hollowness")]
    assert (value, status) == (0.0, Status.SANITIZED) and "below 1.0 cm" in reason
    flat, status, _ = result.values[("flatness", "flatness")]
    # Both views count (rocs.properties.flatness): the top, seen whole from above and
    # foreshortened from the side (21 deg up), against the side camera's front face. The
    # face's upper 2 cm lie in the plane's inlier band, but their normals leave them out of
    # the plane. The box is 16 cm deep along the side view.
    axis = np.asarray(SIDE.world_from_camera)[:3, 2]  # the optical axis, world frame
    up = math.asin(-axis[2])
    top, front, band = (1 + math.sin(up)) * 0.16, math.cos(up) * 0.06, math.cos(up) * 0.02
    assert status == Status.OK and flat == pytest.approx(top / (top + front), abs=0.02)
    assert flat < (top + band) / (top + front) - 0.04


def test_reference_marker_hidden_from_the_side_fails_size_flatness_and_hollowness_only():
    scene = Scene(boxes=[Box((-0.08, -0.10, 0.0), (0.08, 0.10, 0.06))], markers=[Marker(REF, (0.0, -0.33, 0.0)), Marker(CAV, (0.0, 0.0, 0.06))])
    result = extract(observation("visual", visual(scene, side_marker=False)), PARAMS)
    v = result.values
    assert v[("size", "width")] == (None, Status.FAILED, "reference marker 0 not seen by the side camera")
    assert v[("extent", "height")][:2] == (None, Status.FAILED)
    assert v[("hollowness", "hollowness")][1] == Status.FAILED and "needs the object height" in v[("hollowness", "hollowness")][2]
    # Flatness counts the side camera's points too: from the top alone it would be another quantity.
    assert v[("flatness", "flatness")] == (None, Status.FAILED, "needs the side camera's view of the object too: reference marker 0 not seen by the side camera")
    # Every physical property of the experiment failed, so the observation did.
    assert result.status == Status.FAILED and result.context == {}, (result.status, result.reason)


def test_rigidity_needs_the_visual_height_and_uses_it():
    trace, stop = press_trace(3000.0)
    obs = observation("rigidity", RigidityData(trace, 8.0))
    value, status, _ = extract(obs, PARAMS, {"height": 0.09}).values[("rigidity", "rigidity")]
    assert status == Status.OK
    assert value == pytest.approx((0.10 - trace.tool_z[stop]) / 0.09, abs=0.01)
    missing = extract(obs, PARAMS)
    assert missing.status == Status.FAILED and "needs the object height" in missing.values[("rigidity", "rigidity")][2]


def test_roughness_and_weight():
    frames = ramp_frames(5, n=7)
    angles = 0.05 * 0.1 * np.arange(7)
    rough = extract(observation("roughness", RoughnessData(angles, frames, RAMP_MARKER, 0.05)), PARAMS)
    assert rough.values[("roughness", "roughness")] == (pytest.approx(angles[5] / (math.pi / 2)), Status.OK, "")
    weight = extract(observation("weight", WeightData(np.array([0.2, 0.257, 0.257]), 0.001)), PARAMS)
    assert weight.values == {("heaviness", "weight"): (0.257, Status.OK, "")}


def test_failed_observation_and_store_round_trip(tmp_path):
    failed = observation("roughness", None, status=Status.FAILED, reason="object fell off the ramp")
    result = extract(failed, PARAMS)
    assert result.status == Status.FAILED
    assert result.values == {("roughness", "roughness"): (None, Status.FAILED, "object fell off the ramp")}
    ok = observation("weight", WeightData(np.array([0.257]), 0.001))
    store = Store(tmp_path, create=True)
    with store.transaction() as conn:
        run = store.begin_run(conn, "test", config={}, config_hash="", seeds={})
        store.add_observations([result.record(failed), extract(ok, PARAMS).record(ok)], run_id=run, conn=conn)
    rows = {(r.property, r.status): r for r in store.measurements(include_failed=True)}
    assert rows[("roughness", Status.FAILED)].reason == "object fell off the ramp"
    assert rows[("heaviness", Status.OK)].value == 0.257


def test_malformed_observations_are_rocs_errors():
    with pytest.raises(RocsError, match="unknown experiment 'smell'"):
        extract(observation("smell", None), PARAMS)
    with pytest.raises(RocsError, match="weight experiment carries RigidityData"):
        extract(observation("weight", RigidityData(press_trace(3000.0)[0], 8.0)), PARAMS)


def test_same_observation_same_numbers(cup_result):
    scene = Scene(boxes=open_box((0.0, 0.0), (0.12, 0.10), 0.09, 0.004, 0.01), markers=[Marker(REF, (0.0, -0.33, 0.0)), Marker(CAV, (0.0, 0.0, 0.01))])
    again = extract(observation("visual", visual(scene)), PARAMS)
    assert again.values == cup_result.values
