"""The twin's repetition-to-repetition variation (acquisition/twin/variation.py): each source
off leaves the twin as it was, on it changes what the repetitions see, where it should;
the variation file is validated with errors naming the file and the key."""

from __future__ import annotations

import numpy as np
import pytest

from acquisition.twin.backend import TwinBackend
from acquisition.twin.catalog import load_catalog
from acquisition.twin.shapes import cap_contact_stiffness
from acquisition.twin.variation import ClassVariation, TwinVariation, fatten_foreground, load_variation, smooth_field, variation_for, variation_path
from rocs.config import AcquisitionConfig, ExperimentConfig
from rocs.core.errors import RocsError
from rocs_testing import CATALOG

OFF = TwinVariation(depth_ripple=0.0, exposure_sigma=0.0)
BOOK = "book_1"


@pytest.fixture(scope="module")
def twin():
    backend = TwinBackend(load_catalog(CATALOG), AcquisitionConfig().twin)
    # The first placement after a load settles 1e-7 m differently from the later ones
    # (the solver's warm start): compared captures are all later ones.
    backend.place(BOOK, 1, 0, "table")
    yield backend
    backend.close()


def _frames(twin, variation, seed=11, cameras=("side", "top"), index=1):
    """What each camera's capture of the placed book is before pixel noise: the true
    render, then the variation's capture sources (the same render every time: physics,
    whose solver state carries a little from one placement to the next, stays out)."""
    twin.variation = variation
    twin._seed = seed
    out = {}
    for camera in cameras:
        cam = twin.rig.camera(camera)
        rgb, depth, _ = twin.rig.render(cam)
        if variation is not None:
            rgb, depth = twin._vary_capture(rgb, depth, cam, camera, index)
        out[camera] = (rgb, depth)
    return out


def _with(cls: str = "book", **params) -> TwinVariation:
    return OFF.model_copy(update={"classes": {cls: ClassVariation(**params)}})


def test_a_variation_with_every_source_off_captures_what_no_variation_does(twin):
    plain = _frames(twin, None)
    off = _frames(twin, OFF)
    for camera in plain:
        assert np.array_equal(plain[camera][0], off[camera][0]) and np.array_equal(plain[camera][1], off[camera][1])


def test_each_capture_source_changes_only_what_it_acts_on(twin):
    base = _frames(twin, OFF)
    seen = {c: base[c][1] > 0 for c in base}
    # The sensor's low-frequency ripple: all of every camera's depth, not its colour.
    ripple = _frames(twin, OFF.model_copy(update={"depth_ripple": 0.001}))
    for camera in base:
        changed = ripple[camera][1] != base[camera][1]
        assert np.array_equal(changed, seen[camera]), camera
        assert 0.0002 < np.abs(ripple[camera][1] - base[camera][1])[seen[camera]].std() < 0.002
        assert np.array_equal(ripple[camera][0], base[camera][0])
    # Exposure: colour only.
    exposure = _frames(twin, OFF.model_copy(update={"exposure_sigma": 0.2}))
    assert all(np.array_equal(exposure[c][1], base[c][1]) for c in base)
    assert not np.array_equal(exposure["top"][0], base["top"][0])
    # The class's side ripple: the side view's object pixels only, not the table's.
    side = _frames(twin, _with(side_ripple=0.003))
    changed = side["side"][1] != base["side"][1]
    assert 0.005 < changed.mean() < 0.3 and not changed[:, :100].any() and not changed[-20:].any()
    assert np.array_equal(side["top"][1], base["top"][1])
    # Glare at certainty: a spot around the cavity marker of the top view reads too far.
    glare = _frames(twin, _with(glare_probability=1.0))
    diff = glare["top"][1] - base["top"][1]
    spot = diff != 0
    assert spot.any() and (diff[spot] > 0).all()
    rows, cols = np.nonzero(spot)
    marker_px = twin.rig.top.fx * 0.02 / 0.95
    assert np.ptp(rows) <= 2 * marker_px + 2 and np.ptp(cols) <= 2 * marker_px + 2
    assert abs(rows.mean() - 240) < 20 and abs(cols.mean() - 320) < 20  # the marker lies on the book's centre
    assert np.array_equal(glare["side"][1], base["side"][1])
    # Multipath at certainty: a patch of the top view's object pixels.
    multipath = _frames(twin, _with(multipath_probability=1.0))
    changed = multipath["top"][1] != base["top"][1]
    assert 0 < changed.sum() < seen["top"].sum() * 0.3
    assert np.array_equal(multipath["side"][1], base["side"][1])


def test_capture_sources_differ_between_repetitions_and_repeat_with_the_seed(twin):
    variation = _with(side_ripple=0.003, glare_probability=1.0, multipath_probability=1.0).model_copy(update={"depth_ripple": 0.001, "exposure_sigma": 0.1})
    a, b, again, later = (_frames(twin, variation, seed, index=i) for seed, i in ((1, 1), (2, 1), (1, 1), (1, 2)))
    for camera in a:
        assert not np.array_equal(a[camera][1], b[camera][1]) and not np.array_equal(a[camera][1], later[camera][1])
        assert np.array_equal(a[camera][1], again[camera][1]) and np.array_equal(a[camera][0], again[camera][0])


def test_switching_one_source_off_leaves_the_others_draws(twin):
    both = _frames(twin, _with(multipath_probability=1.0, glare_probability=1.0))
    glare_only = _frames(twin, _with(glare_probability=1.0))
    multipath_only = _frames(twin, _with(multipath_probability=1.0))
    base = _frames(twin, OFF)
    # The two sources' changes add up: each drew what it draws alone.
    added = glare_only["top"][1] - base["top"][1] + multipath_only["top"][1] - base["top"][1]
    assert np.allclose(both["top"][1] - base["top"][1], added, atol=1e-12)


def _friction_and_stiffness(twin, variation, seed, station):
    twin.variation = variation
    twin.place(BOOK, 1, seed, station)
    info = twin.p.getDynamicsInfo(twin.obj.body, -1)
    cap = twin.p.getDynamicsInfo(twin.obj.body, twin.obj.cap_link)
    return info[1], info[6], cap[9]


def test_friction_varies_per_placement_and_not_when_off(twin):
    spec = twin.catalog.instance(BOOK)[2]
    assert _friction_and_stiffness(twin, OFF, 1, "ramp")[0] == pytest.approx(spec.friction)
    on = _with(friction_sigma=0.2)
    drawn = [_friction_and_stiffness(twin, on, seed, "ramp")[0] for seed in range(1, 6)]
    assert len(set(drawn)) == 5 and all(0.3 * spec.friction < f < 3 * spec.friction for f in drawn)
    assert _friction_and_stiffness(twin, on, 3, "ramp")[0] == drawn[2]
    # The next placement without variation gets the catalog's friction back.
    assert _friction_and_stiffness(twin, OFF, 1, "ramp")[0] == pytest.approx(spec.friction)


def test_top_stiffness_varies_per_placement_and_the_truth_follows(twin):
    spec = twin.catalog.instance(BOOK)[2]
    cfg = AcquisitionConfig().twin
    plain = cap_contact_stiffness(spec.stiffness, cfg.pad_stiffness)
    assert _friction_and_stiffness(twin, OFF, 1, "press")[2] == pytest.approx(plain, rel=1e-6)
    on = _with(stiffness_sigma=0.5)
    drawn = {_friction_and_stiffness(twin, on, seed, "press")[2] for seed in range(1, 4)}
    assert len(drawn) == 3 and plain not in drawn
    # A press: the true deformation is the force over the placement's stiffness.
    from rocs.experiments import run
    from acquisition.backend import Trial

    twin.variation = on
    run(twin, "rigidity", Trial(BOOK, "book", 1, 5), ExperimentConfig(), {"height": spec.size[2]})
    truth = twin.ground_truth()
    assert truth["deformation"] != pytest.approx(truth["press_force"] / spec.stiffness, rel=1e-3)
    twin.variation = OFF
    run(twin, "rigidity", Trial(BOOK, "book", 1, 5), ExperimentConfig(), {"height": spec.size[2]})
    truth = twin.ground_truth()
    assert truth["deformation"] == pytest.approx(truth["press_force"] / spec.stiffness, rel=1e-9)


def _on_the_table(twin):
    twin.variation = OFF
    twin.place(BOOK, 1, 0, "table")  # (an earlier test may have left it elsewhere)


def test_side_offset_moves_the_whole_object_in_the_side_view_by_one_amount(twin):
    _on_the_table(twin)
    base = _frames(twin, OFF)
    offset = _frames(twin, _with(side_offset=0.004))
    diff = offset["side"][1] - base["side"][1]
    moved = diff != 0
    assert 0.005 < moved.mean() < 0.3 and not moved[:, :100].any() and not moved[-20:].any()
    assert np.ptp(diff[moved]) < 1e-12 and 1e-5 < abs(diff[moved][0]) < 0.02
    assert np.array_equal(offset["top"][1], base["top"][1])
    # Another capture draws another amount.
    again = _frames(twin, _with(side_offset=0.004), index=2)["side"][1] - base["side"][1]
    assert np.array_equal(again != 0, moved) and again[moved][0] != diff[moved][0]


def test_edge_fattening_widens_the_side_view_along_rows_only(twin):
    _on_the_table(twin)
    base = _frames(twin, OFF)
    fat = _frames(twin, OFF.model_copy(update={"edge_fattening": 3}))
    for camera in base:
        before, after = base[camera][1], fat[camera][1]
        changed = after != before
        assert changed.any() and (after[changed] < before[changed]).all(), camera  # only ever nearer
        # Every changed pixel has, within 3 columns of the same row, a pixel that was nearer.
        rows, cols = np.nonzero(changed)
        for r, c in zip(rows[::50], cols[::50]):
            window = before[r, max(0, c - 3) : c + 4]
            assert window.min() < before[r, c] and after[r, c] == pytest.approx(window[window > 0].min()), (camera, r, c)
    # Only on the cameras named.
    side_only = _frames(twin, OFF.model_copy(update={"edge_fattening": 3, "fattening_cameras": ["side"]}))
    assert np.array_equal(side_only["side"][1], fat["side"][1]) and np.array_equal(side_only["top"][1], base["top"][1])
    # The book's front face on the side view's middle row (1.09 m; the table behind it lies
    # at 1.23 m): 3 more columns on each side.
    widths = [np.count_nonzero((d[240] > 0) & (d[240] < 1.15)) for d in (base["side"][1], fat["side"][1])]
    assert widths[0] > 40 and widths[1] - widths[0] == 6


def test_fatten_foreground_takes_the_nearer_surface_within_the_window_and_nothing_else():
    depth = np.full((5, 20), 1.5)
    depth[:, 8:12] = 1.0  # a near object
    depth[:, 0] = 0.0  # no return
    depth[2, 14:20] = np.linspace(1.5, 1.49, 6)  # a gentle slope: less than a pixel of disparity
    out = fatten_foreground(depth, 2, 580 * 0.075, 1.0)
    assert np.array_equal(out[:, 6:14], np.full((5, 8), 1.0))
    assert np.array_equal(out[:, 14:], depth[:, 14:]) and np.array_equal(out[:, 1:6], depth[:, 1:6])
    assert fatten_foreground(depth, 0, 580 * 0.075, 1.0) is depth
    # Next to no return, a surface fattens into it.
    edge = np.zeros((1, 6))
    edge[0, 3:] = 1.0
    assert np.array_equal(fatten_foreground(edge, 1, 43.5, 1.0), np.array([[0.0, 0.0, 1.0, 1.0, 1.0, 1.0]]))


def test_fatten_foreground_on_the_rows_that_can_change_is_the_whole_image_computation_to_the_bit():
    """Rows whose disparities span no more than min_disparity are skipped: the output is
    still the dilation of the whole image's disparities."""
    import cv2

    def whole_image(depth, pixels, fb, min_disparity):
        disparity = np.zeros(depth.shape)
        np.divide(fb, depth, out=disparity, where=depth > 0)
        nearest = cv2.dilate(disparity, np.ones((1, 2 * pixels + 1), np.uint8), borderType=cv2.BORDER_REPLICATE)
        wins = nearest - disparity > min_disparity
        out = depth.copy()
        out[wins] = fb / nearest[wins]
        return out

    rng = np.random.default_rng(4)
    for k in range(30):
        depth = 1.0 + rng.normal(0.0, 0.002, (40, 60))  # a table: no row spans a pixel of disparity
        if k % 3:
            depth[rng.integers(40) :, :] = 0.0  # its far edge
        if k % 2:
            r, c = rng.integers(0, 30), rng.integers(0, 50)
            depth[r : r + 8, c : c + 9] = rng.uniform(0.5, 0.99)  # an object
        depth[rng.random(depth.shape) < 0.01 * (k % 4)] = 0.0  # dropouts
        for pixels, min_disparity in ((3, 1.0), (1, 0.05), (6, 4.0)):
            expected = whole_image(depth, pixels, 43.4, min_disparity)
            assert fatten_foreground(depth, pixels, 43.4, min_disparity).tobytes() == expected.tobytes()


def test_smooth_field_is_correlated_and_of_the_asked_spread():
    field = smooth_field((480, 640), 32, 0.002, np.random.default_rng(0))
    assert field.shape == (480, 640)
    assert 0.0012 < field.std() < 0.0025
    # Neighbouring pixels nearly agree; pixels cells apart do not.
    assert np.corrcoef(field[:, :-1].ravel(), field[:, 1:].ravel())[0, 1] > 0.99
    assert abs(np.corrcoef(field[:, :-96].ravel(), field[:, 96:].ravel())[0, 1]) < 0.3


def test_the_shipped_variation_file_is_valid_and_beside_the_catalog():
    path = variation_path(CATALOG)
    assert path.name == "household_variation.yaml"
    variation = variation_for(CATALOG, set(load_catalog(CATALOG).classes))
    assert variation is not None and set(variation.classes) <= set(load_catalog(CATALOG).classes)


def test_no_variation_file_means_no_variation(tmp_path):
    catalog = tmp_path / "mine.yaml"
    catalog.write_text(CATALOG.read_text())
    assert variation_for(catalog, {"book"}) is None


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("classes:\n  book:\n    friction_sigma: -0.1\n", r"key classes\.book\.friction_sigma: .*greater than or equal to 0"),
        ("classes:\n  book:\n    friction: 0.1\n", r"key classes\.book\.friction: Extra inputs"),
        ("depth_ripple: lots\n", r"key depth_ripple: "),
        ("classes:\n  bok:\n    friction_sigma: 0.1\n", r"key classes\.bok: the catalog has no class 'bok'"),
        ("surface_cell: 64\nripple_cell: 32\n", r"surface_cell \(64 px\) must not exceed ripple_cell"),
        ("side_ripple_cell: 48\n", r"side_ripple_cell \(48 px\) must not exceed ripple_cell"),
        ("edge_fattening: 2.5\n", r"key edge_fattening: "),
        ("fattening_cameras: [side, ramp]\n", r"key fattening_cameras\.1: "),
        ("classes:\n  book:\n    side_offset: .inf\n", r"key classes\.book\.side_offset: "),
    ],
)
def test_a_bad_variation_file_is_refused_naming_file_and_key(tmp_path, text, message):
    path = tmp_path / "household_variation.yaml"
    path.write_text(text)
    with pytest.raises(RocsError, match=message) as err:
        load_variation(path, {"book", "cup"})
    assert str(path) in str(err.value)
