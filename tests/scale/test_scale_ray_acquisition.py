"""Acquisition on a Ray cluster into a PostgreSQL store gives the local run's numbers."""

from __future__ import annotations

from dataclasses import replace

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
import yaml
from typer.testing import CliRunner

from acquisition.catalog_generate import generate_catalog, write_catalog
from acquisition.twin.catalog import load_catalog
from acquisition.twin.variation import variation_path
from rocs.cli import app
from rocs.config import RocsConfig, load_config
from rocs.core.errors import RocsError
from rocs.pipeline import acquire
from rocs.store import Store
from scale_postgres import pg_url, postgres_server  # noqa: F401 (fixtures)
from scale_ray import ray_cluster  # noqa: F401 (fixture)

ROOT = Path(__file__).resolve().parents[2]


def _config(tmp_path: Path) -> RocsConfig:
    """The default configuration on a generated catalog, with smaller images and fewer
    RANSAC iterations: both runs use it, and the comparison needs no more."""
    catalog = tmp_path / "generated.yaml"
    generated = generate_catalog(load_catalog(ROOT / "config" / "catalog" / "household.yaml"), classes=2, instances=2, seed=4)
    write_catalog(generated, catalog)
    # The shipped repetition-to-repetition variation beside it, as the twin finds it: the Ray
    # workers must vary as the local run does.
    variation = yaml.safe_load((ROOT / "config" / "catalog" / "household_variation.yaml").read_text())
    variation["classes"] = {c: v for c, v in variation["classes"].items() if c in generated.classes}
    assert variation["classes"], "the generated classes must have a variation to compare"
    variation_path(catalog).write_text(yaml.safe_dump(variation))
    data = load_config(ROOT / "config" / "rocs.yaml").model_dump(mode="json")
    # Relative, as config/rocs.yaml gives it: the Ray workers get the catalog itself.
    data["acquisition"]["catalog"] = os.path.relpath(catalog)
    data["acquisition"]["twin"] = {"width": 320, "height": 240, "ramp_width": 120, "ramp_height": 90}
    data["extraction"]["ransac_iterations"] = 500
    return RocsConfig.model_validate(data)


def _kill_one_worker(cluster, killed: list[int], timeout: float = 120) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        running = cluster.processes("ray::_Worker.run")
        if running:
            os.kill(running[0], signal.SIGKILL)
            killed.append(running[0])
            return
        time.sleep(0.05)


def _stored_instances(url: str) -> set[str]:
    with Store(url, create=True) as store:
        return {instance for instance, _, _ in store.observation_keys()}


def _comparable(store: Store) -> tuple:
    observations = [replace(o, id=0, run_id="") for o in store.observations()]
    return observations, store.measurements(include_failed=True), store.ground_truth()


# A second robot: a local acquisition of one class into the same store, in its own process.
ROBOT = """
import sys
from rocs.config import RocsConfig
from rocs.pipeline import acquire
cfg = RocsConfig.model_validate_json(open(sys.argv[1]).read())
acquire(cfg, sys.argv[2], classes=[sys.argv[3]], repetitions=1, workers=1, store=sys.argv[4])
"""


def _robot(cfg_file: Path, run_dir: Path, cls: str, url: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-c", ROBOT, str(cfg_file), str(run_dir), cls, url], stderr=subprocess.PIPE, text=True)


def test_scale_ray_and_a_killed_local_robot_share_a_postgres_store_with_the_local_numbers(ray_cluster, pg_url, tmp_path):
    cfg = _config(tmp_path)
    local = acquire(cfg, tmp_path / "local", repetitions=1, workers=1)
    assert local["stored"] == 4 and local["inserted"] == 16
    cfg_file = tmp_path / "cfg.json"
    cfg_file.write_text(cfg.model_dump_json())
    second_class = list(load_catalog(cfg.acquisition.catalog).classes)[1]

    # The robot starts first; it is SIGKILLed once its first repetition is stored, in the
    # middle of its second, and started again, while the Ray run acquires every class.
    robot = _robot(cfg_file, tmp_path / "robot", second_class, pg_url)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and robot.poll() is None:
        if _stored_instances(pg_url) & {f"{second_class}_1", f"{second_class}_2"}:
            break
        time.sleep(0.1)
    assert robot.poll() is None, robot.stderr.read()
    robot.kill()
    robot.wait()
    robot = _robot(cfg_file, tmp_path / "robot", second_class, pg_url)
    cfg_yaml = tmp_path / "rocs.yaml"
    cfg_yaml.write_text(yaml.safe_dump(cfg.model_dump(mode="json")))
    # And one Ray worker is SIGKILLed in the middle of a job: Ray starts it again and
    # sends its jobs again.
    killed: list[int] = []
    watcher = threading.Thread(target=_kill_one_worker, args=(ray_cluster, killed), daemon=True)
    watcher.start()
    result = CliRunner().invoke(app, ["acquire", "--out", str(tmp_path / "ray"), "--repetitions", "1", "--workers", "2", "--executor", "ray",
                                      "--address", ray_cluster.address, "--store", pg_url, "--config", str(cfg_yaml), "--json"])
    assert result.exit_code == 0, result.output
    # Ray's driver prints the cluster's notice of the killed worker on stdout first.
    remote = json.loads(result.stdout[result.stdout.index("{\n"):])
    watcher.join()
    assert len(killed) == 1, "no Ray worker was caught running a job"
    assert robot.wait(timeout=120) == 0, robot.stderr.read()
    # The Ray run planned what the robot had not stored yet, and stored all it planned.
    assert 2 <= remote["planned"] <= 3 and remote["stored"] == remote["planned"]

    with Store(tmp_path / "local") as a, Store(pg_url) as b:
        observations, measurements, truth = _comparable(a)
        assert len(measurements) > 16 and truth
        # Exactly the local run's observations, values and ground truth: nothing lost,
        # nothing twice, no half-written repetition from the killed robot.
        assert _comparable(b) == (observations, measurements, truth)
        runs = b.runs("acquire")
        assert sorted(int(r.id.split("-", 1)[0]) for r in b.runs()) == list(range(1, len(b.runs()) + 1))
        ray_runs = [r for r in runs if r.details["executor"] == "ray"]
        assert len(ray_runs) == 1 and len(runs) == 3  # robot, robot again, Ray

    # Resuming on the cluster finds everything stored and runs nothing.
    again = acquire(cfg, tmp_path / "ray", repetitions=1, workers=2, executor="ray", address=ray_cluster.address, store=pg_url)
    assert (again["planned"], again["stored"], again["inserted"]) == (0, 0, 0)


def test_scale_ray_refuses_what_it_cannot_do(ray_cluster, tmp_path):
    cfg = _config(tmp_path)
    with pytest.raises(RocsError, match="has 2 CPUs"):
        acquire(cfg, tmp_path / "a", repetitions=1, workers=3, executor="ray", address=ray_cluster.address)
    with pytest.raises(RocsError, match="no Ray head node answers"):
        acquire(cfg, tmp_path / "b", repetitions=1, workers=1, executor="ray", address="127.0.0.1:1")
    with pytest.raises(RocsError, match="expected local or ray"):
        acquire(cfg, tmp_path / "c", repetitions=1, executor="spark")
