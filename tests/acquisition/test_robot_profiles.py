"""Robot profiles (config/robots/): the twin built from each, the robot in the store,
knowledge per robot, bad profiles."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sqlalchemy as sa
import yaml
from typer.testing import CliRunner

from acquisition.twin.backend import TwinBackend
from acquisition.twin.catalog import load_catalog
from acquisition.twin.rig import RigParams
from rocs.cli import app
from rocs.config import load_config, load_robot
from rocs.core.errors import RocsError
from rocs.knowledge import build_kb
from rocs.knowledge.transfer import load_robot as transfer_robot
from rocs.knowledge.transfer import robot_name
from rocs.pipeline import acquire
from rocs.store import REAL_ROBOT, SCHEMA_VERSION, Store, meta_table

from rocs_testing import CATALOG, DEFAULT_CONFIG, ROOT

ROBOTS = ROOT / "config" / "robots"


@pytest.fixture(scope="module")
def base_cfg():
    cfg = load_config(DEFAULT_CONFIG)
    return cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": CATALOG})})


@pytest.fixture(scope="module")
def two_robots(base_cfg, tmp_path_factory) -> dict[str, Path]:
    """One cup, one repetition, by each robot, each in its own run; and one store with
    xtion_iiwa's cup and d435_panda's ball."""
    runs = {}
    shared = tmp_path_factory.mktemp("shared")
    for name in ("xtion_iiwa", "d435_panda"):
        # Naming the robot is enough: acquisition applies its profile.
        cfg = base_cfg.model_copy(update={"acquisition": base_cfg.acquisition.model_copy(update={"robot": name})})
        runs[name] = tmp_path_factory.mktemp(name)
        acquire(cfg, runs[name], classes=["cup"], instances=1, repetitions=1)
    acquire(load_robot("xtion_iiwa").apply(base_cfg), shared, classes=["cup"], instances=1, repetitions=1)
    acquire(load_robot("d435_panda").apply(base_cfg), shared, classes=["ball"], instances=1, repetitions=1)
    runs["shared"] = shared
    return runs


def _values(run: Path) -> dict[tuple[str, str], float]:
    with Store(run) as store:
        return {(m.property, m.dimension): m.value for m in store.measurements()}


def test_the_default_profile_is_the_default_configuration(base_cfg):
    applied = load_robot("xtion_iiwa").apply(base_cfg)
    assert applied == base_cfg
    assert applied.digest() == base_cfg.digest()
    other = load_robot("d435_panda").apply(base_cfg)
    assert other.digest() != base_cfg.digest()
    assert other.acquisition.experiments.effort_limit == 5.0 and other.acquisition.twin.width == 848


def test_the_profile_changes_the_cameras_and_the_rig(base_cfg):
    robot = load_robot("d435_panda")
    cfg = robot.apply(base_cfg)
    backend = TwinBackend(load_catalog(CATALOG), cfg.acquisition.twin, RigParams.from_robot(robot))
    try:
        instance = backend.catalog.select(["cup"], 1)[0][0]
        backend.place(instance, 0, 1, "table")
        frame = backend.capture("side")
        assert frame.rgb.shape == (480, 848, 3) and frame.depth.shape == (480, 848)
        horizontal = math.degrees(2 * math.atan(frame.camera.width / 2 / frame.camera.fx))
        assert abs(horizontal - 87.6) < 0.1
        # Z16 depth: whole millimetres.
        depth = frame.depth[frame.depth > 0].astype(np.float64)
        assert np.allclose(depth * 1000, np.round(depth * 1000), atol=1e-3)
        assert backend.rig.arm_joint_names[0] == "panda_joint1"
    finally:
        backend.close()


def test_the_profiles_measure_differently_and_the_store_says_who_measured(two_robots):
    xtion, d435 = _values(two_robots["xtion_iiwa"]), _values(two_robots["d435_panda"])
    assert xtion.keys() == d435.keys()
    assert d435[("heaviness", "weight")] / 0.005 == pytest.approx(round(d435[("heaviness", "weight")] / 0.005), abs=1e-9)
    assert xtion[("rigidity", "rigidity")] != d435[("rigidity", "rigidity")]
    assert xtion[("extent", "height")] != d435[("extent", "height")]
    for name in ("xtion_iiwa", "d435_panda"):
        with Store(two_robots[name]) as store:
            assert store.robots() == {name: 4}
            assert {o.robot_hash for o in store.observations()} == {load_robot(name).hash}


def test_the_difference_table_pairs_the_robots_instances(two_robots):
    from rocs.evaluation.robot_difference import compare

    rows = {(r["property"], r["dimension"]): r for r in compare(two_robots["xtion_iiwa"], two_robots["d435_panda"])}
    xtion, d435 = _values(two_robots["xtion_iiwa"]), _values(two_robots["d435_panda"])
    rigidity = rows[("rigidity", "rigidity")]
    assert rigidity["pairs"] == 1
    assert rigidity["median_ratio_b_a"] == pytest.approx(d435[("rigidity", "rigidity")] / xtion[("rigidity", "rigidity")])


def test_build_kb_uses_only_that_robots_observations(base_cfg, two_robots, tmp_path):
    with Store(two_robots["shared"]) as store:
        assert store.robots() == {"d435_panda": 4, "xtion_iiwa": 4}
        kb = build_kb(store, base_cfg.knowledge, robot="d435_panda")
        assert set(kb.classes) == {"ball"}
        with pytest.raises(RocsError, match="no measured values of robot 'panda'"):
            build_kb(store, base_cfg.knowledge, robot="panda")
    result = CliRunner().invoke(app, ["build-kb", str(two_robots["shared"]), "--robot", "xtion_iiwa", "--config", str(DEFAULT_CONFIG)])
    assert result.exit_code == 0, result.output
    with Store(two_robots["shared"]) as store:
        cups = {n for n, c in store.instances().items() if c == "cup"}
        assert {h.instance for h in store.holds()} == cups
        # A transfer reads the robot's values the way its KB was built: that robot's only.
        assert set(transfer_robot(store).classes) == cups
        assert robot_name(store) == "d435_panda+xtion_iiwa"


def test_another_robot_cannot_reacquire_an_instance_into_the_same_store(base_cfg, two_robots):
    with pytest.raises(RocsError, match="stored as measured by robot 'xtion_iiwa', not 'd435_panda'"):
        acquire(load_robot("d435_panda").apply(base_cfg), two_robots["shared"], classes=["cup"], instances=1, repetitions=1)


def _profile(tmp_path: Path, change) -> Path:
    data = yaml.safe_load((ROBOTS / "d435_panda.yaml").read_text())
    change(data)
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_bad_profiles_are_clear_errors(tmp_path):
    with pytest.raises(RocsError, match=r"bad\.yaml: invalid configuration\n  key arm\.gripper: Extra inputs"):
        load_robot(_profile(tmp_path, lambda d: d["arm"].update(gripper="yes")))
    with pytest.raises(RocsError, match=r"no_such_robot\.yaml: no robot profile here \(profiles under config/robots: d435_panda, xtion_iiwa\)"):
        load_robot("no_such_robot")
    with pytest.raises(RocsError, match=r"bad\.yaml: key arm\.urdf: no URDF at .*ur5/ur5\.urdf"):
        load_robot(_profile(tmp_path, lambda d: d["arm"].update(urdf="ur5/ur5.urdf")))
    with pytest.raises(RocsError, match=r"key camera: .*gives 87\.6 deg horizontal with square pixels, not 60"):
        load_robot(_profile(tmp_path, lambda d: d["camera"].update(fov_horizontal=60.0)))
    with pytest.raises(RocsError, match=r"key camera\.depth_noise"):
        load_robot(_profile(tmp_path, lambda d: d["camera"]["depth_noise"].update(model="time_of_flight")))
    result = CliRunner().invoke(app, ["acquire", "--out", str(tmp_path / "run"), "--robot", "nobody", "--classes", "cup", "--repetitions", "1"])
    assert result.exit_code == 2 and "nobody.yaml: no robot profile here" in result.output


def test_a_bad_flange_link_is_a_clear_error(base_cfg, tmp_path):
    robot = load_robot(_profile(tmp_path, lambda d: d["arm"].update(flange_link="panda_link9")))
    with pytest.raises(RocsError, match="no link 'panda_link9' to mount the press plate on"):
        TwinBackend(load_catalog(CATALOG), robot.apply(base_cfg).acquisition.twin, RigParams.from_robot(robot))


def test_a_topic_map_names_its_robot(tmp_path):
    from acquisition.ros.config import load_topic_map

    assert load_topic_map(ROOT / "config" / "ros.yaml").robot == "xtion_iiwa"
    text = (ROOT / "config" / "ros.yaml").read_text().replace("robot: xtion_iiwa", "robot: r2d2")
    (tmp_path / "ros.yaml").write_text(text)
    with pytest.raises(RocsError, match=r"ros\.yaml: key robot: .*r2d2\.yaml: no robot profile here"):
        load_topic_map(tmp_path / "ros.yaml")


def test_a_schema_1_store_is_migrated_with_its_robots(base_cfg, two_robots, tmp_path, real_run):
    import shutil

    for name, source in (("twin", two_robots["d435_panda"]), ("real", real_run)):
        shutil.copytree(source, tmp_path / name)
        with Store(tmp_path / name) as store, store.engine.begin() as conn:
            conn.execute(sa.text("ALTER TABLE observations DROP COLUMN robot_hash"))
            conn.execute(sa.text("DROP INDEX IF EXISTS ix_observations_robot"))
            conn.execute(sa.text("ALTER TABLE observations DROP COLUMN robot"))
            conn.execute(sa.update(meta_table).where(meta_table.c.key == "schema_version").values(value="1"))
    with Store(tmp_path / "twin") as store:
        assert store.schema_version == SCHEMA_VERSION
        # The run's configuration named the robot; the hash was not recorded before.
        assert store.robots() == {"d435_panda": 4}
        assert {o.robot_hash for o in store.observations()} == {""}
    with Store(tmp_path / "real") as store:
        assert set(store.robots()) == {REAL_ROBOT}
