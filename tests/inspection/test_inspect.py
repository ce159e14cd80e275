"""`rocs inspect` on a real twin acquisition: the PLY files, read back with Open3D, hold
exactly the points behind the stored values."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import open3d as o3d
import pytest
from typer.testing import CliRunner

from rocs.cli import app
from rocs.config import load_config
from rocs.core.errors import RocsError
from rocs.inspection import write_ply
from rocs.pipeline import acquire
from rocs.store import Store

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "config" / "rocs.yaml"


@pytest.fixture(scope="module")
def tray_run(tmp_path_factory):
    # tray_1's rim keeps a few of its top points off the floor's plane (flatness just below 1).
    config = load_config(CONFIG)
    config = config.model_copy(update={"acquisition": config.acquisition.model_copy(update={"catalog": ROOT / "config" / "catalog" / "household.yaml"})})
    run = tmp_path_factory.mktemp("tray")
    acquire(config, run, classes=["tray"], instances=1, repetitions=1, keep_raw=True)
    with Store(run) as store:
        stored = {(m.property, m.dimension): m.value for m in store.measurements(include_failed=True) if m.repetition == 1}
    return run, stored


@pytest.fixture(scope="module")
def inspected(tray_run, tmp_path_factory):
    run, stored = tray_run
    out = tmp_path_factory.mktemp("inspect")
    result = CliRunner().invoke(app, ["inspect", str(run), "tray_1", "--repetition", "1", "--out", str(out), "--config", str(CONFIG), "--json"])
    assert result.exit_code == 0, result.output
    summary = json.loads(result.output)
    assert summary == json.loads((out / "inspect.json").read_text())
    found = summary["repetitions"]["1"]
    clouds = {f["name"]: o3d.io.read_point_cloud(f["file"]) for f in found["files"]}
    return stored, found, clouds


def _points(cloud) -> np.ndarray:
    return np.asarray(cloud.points)


def test_open3d_reads_every_file_as_written(inspected):
    _, found, clouds = inspected
    assert set(clouds) == {f"{camera}_{part}" for camera in ("side", "top") for part in ("scene", "table", "object")} | {"top_plane", "side_plane"}
    for f in found["files"]:
        cloud = clouds[f["name"]]
        assert len(cloud.points) == f["points"] > 0 and cloud.has_colors()
        assert _points(cloud).min(axis=0).tolist() == f["bounds"][0] and _points(cloud).max(axis=0).tolist() == f["bounds"][1]
    # The voxel grid thins the camera's cloud: fewer points than the table alone has.
    assert len(clouds["top_scene"].points) < len(clouds["top_table"].points)


def test_object_clouds_are_what_the_stored_values_measured(inspected):
    stored, found, clouds = inspected
    box = found["box"]
    side = _points(clouds["side_object"])
    assert len(side) == box["points"]
    along, across = (side @ np.array(box["axes"]).T)[:, :2].T
    # Length is the object points' extent along the view; width adds half a pixel at each edge.
    assert np.ptp(along) == pytest.approx(stored[("extent", "length")], abs=1e-12)
    assert 0 < stored[("extent", "width")] - np.ptp(across) < 0.005
    plane, top = found["top_plane"], _points(clouds["top_object"])
    on_plane, side_on_plane = _points(clouds["top_plane"]), _points(clouds["side_plane"])
    assert (len(on_plane), len(top)) == (plane["plane_points"], plane["object_points"])
    assert (len(side_on_plane), len(side)) == (plane["beside_band_points"], plane["beside_points"])
    # Flatness counts both cameras' points (rocs.properties.flatness): of the side camera's
    # points in the band, the share whose normals agree.
    assert 0 < plane["beside_agreement"] <= 1
    counted = (len(on_plane) + plane["beside_agreement"] * len(side_on_plane)) / (len(top) + len(side))
    assert 0 < len(side_on_plane) < len(side) and counted == pytest.approx(stored[("flatness", "flatness")], abs=1e-15)
    assert {tuple(p) for p in on_plane} <= {tuple(p) for p in top}
    assert {tuple(p) for p in side_on_plane} <= {tuple(p) for p in side}


def test_table_points_lie_on_the_table_and_objects_above_it(inspected):
    _, found, clouds = inspected
    for camera in ("side", "top"):
        table = found[f"{camera}_table"]
        normal = np.array(table["normal"])
        points = _points(clouds[f"{camera}_table"])
        assert np.abs(points @ normal + table["offset"]).max() <= table["margin"]
        centred = points - points.mean(axis=0)
        fitted = np.linalg.eigh(centred.T @ centred)[1][:, 0]
        assert abs(fitted @ normal) > np.cos(1e-3)
        assert (_points(clouds[f"{camera}_object"]) @ normal + table["offset"]).min() > table["margin"]


def test_bad_input_says_what_is_missing(tray_run, tmp_path):
    run, _ = tray_run
    runner = CliRunner()
    result = runner.invoke(app, ["inspect", str(run), "teapot_1", "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "no raw observations of instance 'teapot_1'; there are: tray_1" in result.output
    result = runner.invoke(app, ["inspect", str(run), "tray_1", "--repetition", "4", "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "no raw visual observation of repetition 4; kept: 1" in result.output
    result = runner.invoke(app, ["inspect", str(tmp_path), "tray_1", "--out", str(tmp_path / "o")])
    assert result.exit_code == 2 and "rocs acquire --keep-raw" in result.output


def test_a_name_cannot_break_the_header(tmp_path):
    points = np.array([[0.1, -0.2, 1.0 / 3.0], [1e-9, 2.5, -7.0]])
    colors = np.array([[255, 0, 7], [1, 2, 3]], dtype=np.uint8)
    path = write_ply(tmp_path / "c.ply", points, colors, ["instance tasse_\u00fc\nend_header\nelement face 9"])
    header = path.read_bytes().split(b"end_header\n", 1)[0].decode("ascii")
    assert "comment instance tasse_\\xfc end_header element face 9" in header and "\nelement face" not in header
    cloud = o3d.io.read_point_cloud(str(path))
    assert np.array_equal(np.asarray(cloud.points), points)
    assert np.array_equal(np.rint(np.asarray(cloud.colors) * 255).astype(np.uint8), colors)
    with pytest.raises(RocsError, match=r"colors must have the points' shape \(2, 3\)"):
        write_ply(tmp_path / "d.ply", points, colors[:1])
