"""The twin's physical sensors: markers in rendered images, the scale, the ramp, the press."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest

from acquisition import experiments as ex
from rocs.experiments.builtin import marker_seen
from acquisition.twin.rig import CAVITY_MARKER, REFERENCE_MARKER
from rocs.config import AcquisitionConfig
from rocs_testing import CATALOG

CFG = AcquisitionConfig()


def _corners(frame, spec):
    dictionary = cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, spec.dictionary))
    corners, ids, _ = cv2.aruco.ArucoDetector(dictionary).detectMarkers(cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2GRAY))
    if ids is None or spec.marker_id not in ids.ravel():
        return None
    return corners[list(ids.ravel()).index(spec.marker_id)].reshape(4, 2)


def _depth_distance(frame, spec) -> float | None:
    """Camera-to-marker-centre distance as an RGB-D extractor measures it: the marker's
    centre pixel from ArUco, the sensed depth there (median of 5 x 5), along the ray."""
    c = _corners(frame, spec)
    if c is None:
        return None
    u, v = c.mean(axis=0)
    window = frame.depth[int(v) - 2 : int(v) + 3, int(u) - 2 : int(u) + 3]
    z = float(np.median(window[window > 0]))
    ray = np.linalg.inv(frame.camera.K) @ np.array([u, v, 1.0])
    return z * float(np.linalg.norm(ray))


def _pnp_distance(frame, spec) -> float | None:
    """Camera-to-marker-centre distance from the image alone (ArUco corners + PnP)."""
    c = _corners(frame, spec)
    if c is None:
        return None
    s = spec.size / 2
    obj = np.array([[-s, s, 0], [s, s, 0], [s, -s, 0], [-s, -s, 0]], dtype=np.float64)
    ok, _, tvec = cv2.solvePnP(obj, c.astype(np.float64), frame.camera.K, None, flags=cv2.SOLVEPNP_IPPE_SQUARE)
    assert ok
    return float(np.linalg.norm(tvec))


def _true_distance(frame, world_point) -> float:
    return float(np.linalg.norm(np.asarray(world_point) - frame.camera.world_from_camera[:3, 3]))


def test_markers_are_detected_at_their_true_distance(twin):
    obs = ex.visual(twin, "bowl_3", "bowl", 1, 11, CFG.experiments)
    ref_xyz = twin.sim.base_pose(twin.rig.reference_marker)[0]
    cav_xyz = twin.sim.base_pose(twin.rig.cavity_marker)[0]
    for frame in (obs.data.side, obs.data.top):
        measured = _depth_distance(frame, REFERENCE_MARKER)
        assert measured is not None, f"reference marker not found by the {frame.camera.name} camera"
        assert abs(measured - _true_distance(frame, ref_xyz)) < 0.01
    # Seen square-on from above, the marker's image alone gives its distance too, to the
    # precision of ArUco's unrefined corners (about a pixel of 77).
    assert abs(_pnp_distance(obs.data.top, REFERENCE_MARKER) - _true_distance(obs.data.top, ref_xyz)) < 0.02
    measured = _depth_distance(obs.data.top, CAVITY_MARKER)
    assert measured is not None, "cavity marker not found in the bowl"
    assert abs(measured - _true_distance(obs.data.top, cav_xyz)) < 0.01


def test_scale_reads_the_mass_to_one_gram(twin):
    for instance in ("book_2", "sponge_3"):
        mass = twin.catalog.instance(instance)[2].mass
        obs = ex.weight(twin, instance, instance.rsplit("_", 1)[0], 1, 5, CFG.experiments)
        assert obs.data.readings[-1] == pytest.approx(mass, abs=0.001)
        assert np.all(np.abs(obs.data.readings * 1000 - np.round(obs.data.readings * 1000)) < 1e-9)  # whole grams


def test_box_starts_sliding_within_two_degrees_of_atan_mu(twin):
    instance = "plastic_box_4"
    mu = twin.catalog.instance(instance)[2].friction
    obs = ex.roughness(twin, instance, "plastic_box", 1, 3, CFG.experiments, marker_seen)
    assert obs.status == "ok", obs.reason
    # The box starts to slide (its first 2 mm on the ramp) within 2 degrees of atan(mu) ...
    assert abs(twin.ground_truth()["onset_angle"] - math.atan(mu)) < math.radians(2.0)
    # ... and the camera sees the marker under it soon after: the box has to slide off the
    # marker first (half its footprint and half the marker), a lag the extractor inherits.
    seen = [i for i, f in enumerate(obs.data.frames) if marker_seen(f, obs.data.marker)]
    onset = obs.data.ramp_angle[seen[0]]
    assert 0.0 < onset - twin.ground_truth()["onset_angle"] < math.radians(2.0)
    assert not any(marker_seen(f, obs.data.marker) for f in obs.data.frames[: seen[0]])
    assert twin.ground_truth()["onset_mode"] == 0.0  # slides, does not tip


def _press(twin, instance):
    cls = instance.rsplit("_", 1)[0]
    height = twin.catalog.instance(instance)[2].size[2]
    obs = ex.rigidity(twin, instance, cls, 1, 7, CFG.experiments, height_hint=height)
    assert obs.status == "ok", obs.reason
    return obs, twin.ground_truth()


def test_soft_object_deforms_more_than_rigid_under_the_same_limit(twin):
    sponges = twin.catalog.classes["sponge"].instances
    softest = min(sponges, key=lambda i: i.stiffness).name
    stiffest = max((i for c in twin.catalog.classes.values() for i in c.instances), key=lambda i: i.stiffness).name
    soft, soft_truth = _press(twin, softest)
    rigid, rigid_truth = _press(twin, stiffest)
    for obs in (soft, rigid):
        assert np.abs(obs.data.trace.effort[-1]).max() > CFG.experiments.effort_limit
        assert np.abs(obs.data.trace.effort[:-1]).max() <= CFG.experiments.effort_limit
    # Travel of the plate from first contact to the stop, as the arm's kinematics saw it.
    travel = {name: truth["contact_tool_z"] - obs.data.trace.tool_z[-1] for name, obs, truth in (("soft", soft, soft_truth), ("rigid", rigid, rigid_truth))}
    assert travel["soft"] > travel["rigid"] + 0.005
    assert soft_truth["deformation"] > 5 * rigid_truth["deformation"]
    # Deformation follows from the force through the stiffness (F / k).
    k = twin.catalog.instance(softest)[2].stiffness
    assert soft_truth["deformation"] == pytest.approx(soft_truth["press_force"] / k)
    # The plate is stiff: its facing gives less than 0.1 mm at the limit, so the tool's
    # travel is the object's own deformation (to the last physics step's motion).
    for name, truth in (("soft", soft_truth), ("rigid", rigid_truth)):
        assert truth["pad_compression"] < 1e-4
        assert travel[name] == pytest.approx(truth["deformation"], abs=5e-4)


def test_same_seed_same_observation_other_seed_other_noise(twin):
    a = ex.visual(twin, "cup_1", "cup", 1, 42, CFG.experiments)
    ex.weight(twin, "book_1", "book", 1, 1, CFG.experiments)  # something else in between
    b = ex.visual(twin, "cup_1", "cup", 1, 42, CFG.experiments)
    c = ex.visual(twin, "cup_1", "cup", 1, 43, CFG.experiments)
    for key in ("side", "top"):
        fa, fb, fc = getattr(a.data, key), getattr(b.data, key), getattr(c.data, key)
        assert np.array_equal(fa.depth, fb.depth) and np.array_equal(fa.rgb, fb.rgb)
        assert not np.array_equal(fa.depth, fc.depth)
    ra = ex.rigidity(twin, "cup_1", "cup", 1, 9, CFG.experiments, height_hint=0.12)
    rb = ex.rigidity(twin, "cup_1", "cup", 1, 9, CFG.experiments, height_hint=0.12)
    assert np.array_equal(ra.data.trace.effort, rb.data.trace.effort)
    assert np.array_equal(ra.data.trace.tool_z, rb.data.trace.tool_z)


def test_unknown_camera_and_experiment_are_clear_errors(twin):
    from rocs.core.errors import RocsError

    twin.place("cup_1", 1, 0, "table")
    with pytest.raises(RocsError, match="no camera 'front'"):
        twin.capture("front")
    with pytest.raises(RocsError, match="unknown station 'juggle'"):
        twin.place("cup_1", 1, 0, "juggle")
    with pytest.raises(RocsError, match="not in the catalog"):
        twin.place("teapot_1", 1, 0, "table")


def test_press_line_puts_the_plate_level_on_the_vertical_line(twin):
    """The joint targets are interpolated on a table solved once: between its 1 mm steps
    the plate face must still be on the line over the station and level."""
    from acquisition.twin import rig

    twin.place("cup_1", 1, 0, "press")
    arm = twin.rig
    heights = np.random.default_rng(0).uniform(0.0, rig.READY_HEIGHT, 50)
    for z in np.append(heights, [0.0, rig.READY_HEIGHT]):
        arm.set_arm(arm.press_joints(float(z)))
        plate = twin.sim.link_state(arm.arm, arm.plate_link)
        R = twin.sim.rotation(plate.orientation)
        face = np.asarray(plate.position) + R[:, 2] * rig.PLATE_THICKNESS
        assert np.linalg.norm(face - [*rig.PRESS_XY, z]) < 1e-6
        assert abs(R[2, 2]) > math.cos(math.radians(0.01))
    from rocs.core.errors import RocsError

    with pytest.raises(RocsError, match=f"the press reaches heights 0 to {rig.READY_HEIGHT:.3f} m"):
        twin.rig.press_joints(0.5)


def test_press_joints_are_numpys_interpolation_of_each_joint_to_the_bit(twin):
    """interp_rows takes np.interp's steps for all joints at once: the same numbers, on the
    solved press line and on random tables, at and between the samples and past the ends."""
    from acquisition.twin.rig import interp_rows

    twin.place("cup_1", 1, 0, "press")
    heights, angles = twin.rig._press_line
    rng = np.random.default_rng(3)
    tables = [(heights, angles)]
    for n in (2, 3, 50):
        xp = np.unique(rng.uniform(-1.0, 1.0, n))
        tables.append((xp, rng.normal(size=(len(xp), 7))))
    for xp, fp in tables:
        xs = np.concatenate([
            rng.uniform(xp[0] - 1e-9, xp[-1] + 1e-9, 500), xp, np.nextafter(xp, np.inf), np.nextafter(xp, -np.inf),
            [xp[0] - 1e-9, xp[-1] + 1e-9],
        ])
        for x in xs:
            expected = np.array([np.interp(x, xp, fp[:, j]) for j in range(fp.shape[1])])
            np.testing.assert_array_equal(interp_rows(float(x), xp, fp), expected)
    q = twin.rig.press_joints(0.1234567)
    np.testing.assert_array_equal(q, [np.interp(0.1234567, heights, angles[:, j]) for j in range(angles.shape[1])])


def test_a_noted_frame_is_the_render_of_its_moment():
    """capture_later notes the scene; imaged after the ramp has moved on, the frame is the
    one capture() gave at the noted moment, and the world is left as it was."""
    from acquisition.twin.backend import TwinBackend
    from acquisition.twin.catalog import load_catalog
    from rocs.config import DepthNoiseConfig
    from rocs.core.errors import RocsError

    quiet = CFG.twin.model_copy(update={"depth_noise": DepthNoiseConfig(a=0.0, b=0.0, rgb_sigma=0.0)})
    twin = TwinBackend(load_catalog(CATALOG), quiet)
    try:
        twin.place("book_2", 1, 0, "ramp")
        twin.set_ramp(0.3, 1.0)
        now = twin.capture("ramp")
        later = twin.capture_later("ramp")
        twin.set_ramp(0.6, 2.0)  # the book slides off its marker
        moved = twin.capture("ramp")
        pose = twin.sim.base_pose(twin.obj.body)
        frame = later()
        assert np.array_equal(frame.rgb, now.rgb) and np.array_equal(frame.depth, now.depth)
        assert frame.stamp == now.stamp
        assert not np.array_equal(moved.rgb, now.rgb)
        assert np.allclose(np.concatenate(twin.sim.base_pose(twin.obj.body)), np.concatenate(pose), atol=1e-12)
        assert np.array_equal(twin.capture("ramp").rgb, moved.rgb)
        twin.place("book_2", 2, 0, "ramp")
        with pytest.raises(RocsError, match="before the next placement"):
            later()
    finally:
        twin.close()


@pytest.mark.parametrize("instance", ["plastic_box_4", "ball_3", "cup_6"])
def test_ramp_controller_looking_at_every_fourth_frame_finds_the_same_onset(twin, instance):
    from rocs.features import sliding_onset

    cls = instance.rsplit("_", 1)[0]
    every_frame = CFG.experiments.model_copy(update={"ramp_check_every": 1})
    full = ex.roughness(twin, instance, cls, 1, 5, every_frame, marker_seen)
    truth = twin.ground_truth()
    sparse = ex.roughness(twin, instance, cls, 1, 5, CFG.experiments, marker_seen)
    assert twin.ground_truth() == truth  # imaging noted frames later leaves the physics alone
    assert sliding_onset(sparse.data).angle == sliding_onset(full.data).angle
    assert len(sparse.data.frames) < len(full.data.frames) / 2
    # Seen up to three frames late, the ramp tilts up to three frames further.
    assert 0 <= sparse.meta["ramp_frames_taken"] - len(full.data.frames) < CFG.experiments.ramp_check_every
    # The frames since the last look are kept: the one before the first sighting is one
    # frame period earlier, so the onset is resolved as finely as with every frame.
    onset = sliding_onset(sparse.data).index
    step = sparse.data.ramp_angle[onset] - sparse.data.ramp_angle[onset - 1]
    assert step == pytest.approx(CFG.experiments.ramp_rate * CFG.experiments.ramp_frame_period, abs=1e-3)


def test_frames_after_the_sighting_are_imaged_when_first_read_and_as_they_were(twin):
    """The extractor stops at the first sighting: the ramp_frames_after frames after it
    (and those since the controller's last look that follow it) are imaged only when
    read, in order, and whichever is read first they are the same frames; read after the
    next placement they are a clear error."""
    from rocs.core.errors import RocsError
    from rocs.features import sliding_onset

    after = CFG.experiments.ramp_frames_after
    first = ex.roughness(twin, "plastic_box_4", "plastic_box", 1, 5, CFG.experiments, marker_seen)
    onset = sliding_onset(first.data)
    assert after > 0 and first.data.frames.pending >= after and onset.index < len(first.data.frames) - after
    assert first.data.frames.pending <= len(first.data.frames) - onset.index - 1  # read up to the sighting, no further
    last = first.data.frames[-1]  # the last one first: all of them are imaged, in order
    assert first.data.frames.pending == 0
    again = ex.roughness(twin, "plastic_box_4", "plastic_box", 1, 5, CFG.experiments, marker_seen)
    in_order = list(again.data.frames)
    assert np.array_equal(again.data.ramp_angle, first.data.ramp_angle)
    for a, b in zip(first.data.frames, in_order):
        assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.depth.view(np.uint32), b.depth.view(np.uint32)) and a.stamp == b.stamp
    assert last is first.data.frames[len(first.data.frames) - 1] and first.data.frames[-2:][1] is last
    late = ex.roughness(twin, "plastic_box_4", "plastic_box", 1, 5, CFG.experiments, marker_seen)
    ex.weight(twin, "plastic_box_4", "plastic_box", 1, 5, CFG.experiments)
    with pytest.raises(RocsError, match="before the next placement"):
        late.data.frames[-1]
    with pytest.raises(IndexError):
        late.data.frames[len(late.data.frames)]


def test_small_cavity_marker_missed_at_image_size_is_found_enlarged(twin):
    """bowl_8, repetition 1 of the full protocol: the 3 cm marker on the bowl's floor is
    about 3 pixels per cell, too few for OpenCV's detector at the image's own size."""
    from rocs.config import ExtractionConfig
    from rocs.experiments import extract, seed_for
    from rocs.features import find_marker

    obs = ex.visual(twin, "bowl_8", "bowl", 1, seed_for(0, "bowl_8", 1, "visual"), CFG.experiments)
    truth = twin.ground_truth()
    top, spec = obs.data.top, obs.data.cavity_marker
    assert find_marker(top, spec) is None
    found = find_marker(top, spec, magnify=3)
    assert found is not None
    # Where the marker lies: on the cavity floor, at the object's centre.
    assert np.linalg.norm(found.world_position[:2]) < 0.02
    hollowness, status, _ = extract(obs, ExtractionConfig()).values[("hollowness", "hollowness")]
    assert status == "ok"
    assert hollowness == pytest.approx(truth["cavity_depth"] / truth["height"], abs=0.05)
