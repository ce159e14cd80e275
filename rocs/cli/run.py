"""``rocs run``: the main job."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, acquisition_progress, config, emit


@app.command("run")
def run_command(
    profile: str = typer.Option("quick", "--profile", help="full: 110 objects x 10 repetitions; quick: every class, 2 instances, 2 repetitions."),
    out: Path = typer.Option(None, "--out", "-o", help="Run directory (default: runs/<profile>); resumed when it exists."),
    workers: int = typer.Option(None, "--workers", min=1, help="Acquisition processes (default: the config's acquisition.workers)."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """The main job: twin acquisition, extraction, knowledge, every export and the report.

    The report includes the substitution experiment. A run directory that exists is
    resumed: finished observations are not acquired again.
    """
    from rocs.main_job import default_run_dir, run_main_job

    cfg = config(config_file)
    run_dir = out or default_run_dir(profile)
    with acquisition_progress("acquisition", prefix="acquisition ", disable=as_json) as (on_acquired, on_step):
        report = run_main_job(cfg, profile, run_dir, workers=workers, on_acquired=on_acquired, on_step=on_step)
    acq = report["acquisition"]
    lines = [
        f"{profile} run in {run_dir} ({', '.join(f'{k} {v:.0f} s' for k, v in report['step_seconds'].items())})",
        f"  acquisition: {acq['stored']} instance x repetition stored now ({acq['inserted']} observations new, "
        f"{acq['skipped']} already there, {acq['failed_observations']} failed)",
        f"  store:       {run_dir / 'store.sqlite'}",
        f"  knowledge:   {report['knowledge']['classes']} classes, {report['knowledge']['instances']} instances, {report['knowledge']['qualities']} qualities",
        f"  exports:     {run_dir / 'exports'}/ ({', '.join(sorted(report['exports']))})",
        f"  report:      {report['report']}",
    ]
    emit(report, as_json, "\n".join(lines))
