"""Commands that make observations: ``rocs acquire`` and ``rocs extract``."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, acquisition_progress, config, emit
from rocs.cli.store_option import StoreOption, store_location
from rocs.cli.guard import leave_nothing_on_failure
from rocs.core.errors import RocsError
from rocs.core.names import check_class_name, shorten


def _classes(text: str | None) -> list[str] | None:
    if text is None:
        return None
    names = [c.strip() for c in text.split(",") if c.strip()]
    if not names:
        raise RocsError(f"--classes {shorten(text)} names no class")
    for name in names:
        check_class_name(name, "--classes")
    repeated = sorted({n for n in names if names.count(n) > 1})
    if repeated:
        raise RocsError(f"--classes names {', '.join(repeated)} more than once; give each class once")
    return names


@app.command("acquire")
def acquire_command(
    out: Path = typer.Option(..., "--out", "-o", help="Run directory; its store.sqlite is created when absent, resumed when present."),
    robot: str = typer.Option(None, "--robot", help="twin: the robot profile, a file stem under config/robots/ (xtion_iiwa, d435_panda) or a path (default: the config's acquisition.robot)."),
    backend: str = typer.Option("twin", "--backend", help="Backend: twin (the PyBullet twin), rosbag (recordings, see --bags) or ros (a live robot at ROS_MASTER_URI)."),
    classes: str = typer.Option(None, "--classes", help="Comma-separated classes (default: every class of the catalog)."),
    instances: int = typer.Option(None, "--instances", min=1, help="The first N instances of each class (default: all)."),
    repetitions: int = typer.Option(10, "--repetitions", min=1, help="Repetitions per instance."),
    workers: int = typer.Option(None, "--workers", min=1, help="Processes, one backend each (default: the config's acquisition.workers)."),
    catalog: Path = typer.Option(None, "--catalog", help="Object catalog YAML (default: the config's acquisition.catalog)."),
    keep_raw: bool = typer.Option(False, "--keep-raw", help="Also write every observation's raw sensor data under RUN_DIR/raw."),
    preview: bool = typer.Option(False, "--preview", help="Also write PNGs of what each camera saw under RUN_DIR/preview."),
    bags: Path = typer.Option(None, "--bags", help="rosbag backend: the recordings, DIR/<instance>/r<repetition>_<experiment>.bag (or rosbag2 directories)."),
    record_bags: Path = typer.Option(None, "--record-bags", help="Also write what the backend saw as bags, one per instance, repetition and experiment, under DIR."),
    bag_format: str = typer.Option(None, "--bag-format", help="Format of --record-bags: ros1 (default) or ros2."),
    topics: Path = typer.Option(None, "--topics", help="ROS topic map YAML (default: the config's acquisition.ros.topics, config/ros.yaml)."),
    executor: str = typer.Option("local", "--executor", help="local (this machine; --workers processes) or ray (--workers Ray actors, each with its own backend)."),
    address: str = typer.Option(None, "--address", help="Ray cluster to join: auto or HOST:PORT of the head node (default: start a local Ray)."),
    store_url: str = StoreOption,
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Run the four experiments for every instance and repetition into the store.

    Each (instance, repetition) is stored in one transaction; an interrupted run resumes
    where it stopped, without redoing or duplicating what is stored.
    """
    from rocs.pipeline import acquire

    from rocs.config import load_robot

    cfg = config(config_file)
    if robot is not None and backend != "twin":
        raise RocsError(f"--robot {robot} is for the twin; a ROS robot is named by the robot key of its topic map ({cfg.acquisition.ros.topics})")
    if robot is not None:
        load_robot(robot)  # a bad profile stops here, before the store opens
        cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"robot": robot})})
    if catalog is not None:
        cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": catalog})})
    ros_options = {k: v for k, v in {"bags": bags, "record_bags": record_bags, "bag_format": bag_format, "topics": topics}.items() if v is not None}
    if ros_options:
        from rocs.config import RosConfig, validate

        ros = validate(RosConfig, {**cfg.acquisition.ros.model_dump(), **ros_options}, Path("rocs acquire options"))
        cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"ros": ros})})
    n_workers = workers or cfg.acquisition.workers
    location = store_location(None, store_url, None) if store_url else (cfg.store.url or out)
    with leave_nothing_on_failure(location), acquisition_progress("acquiring", disable=as_json) as (on_result, _):
        report = acquire(
            cfg, out, backend=backend, classes=_classes(classes), instances=instances, repetitions=repetitions,
            workers=n_workers, keep_raw=keep_raw, preview=preview, on_result=on_result,
            executor=executor, address=address, store=store_location(None, store_url, None) if store_url else cfg.store.url,
        )
    report.pop("timings")
    human = (
        f"acquired into {out}: {report['stored']} of {report['planned']} planned instance x repetition "
        f"({report['inserted']} observations new, {report['skipped']} already stored, "
        f"{report['failed_observations']} failed) in {report['wall_seconds']:.1f} s with {n_workers} worker(s)"
    )
    emit(report, as_json, human)


@app.command("extract")
def extract_command(
    run_dir: Path = typer.Argument(..., help="Run directory acquired with --keep-raw."),
    out: Path = typer.Option(None, "--out", "-o", help="Run directory for the new values (default: RUN_DIR; changed values need a new one)."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Extract the property values again from the stored raw observations."""
    from rocs.pipeline import reextract

    report = reextract(config(config_file), run_dir, out)
    emit(report, as_json, f"re-extracted {report['repetitions']} instance x repetition from {run_dir}/raw into {report['store']}: "
         f"{report['inserted']} observations new, {report['skipped']} unchanged")
