"""``rocs inspect``: the clouds the extractors segmented, as PLY files to look at."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, config, emit


@app.command("inspect")
def inspect_command(
    run_dir: Path = typer.Argument(..., help="Run directory acquired with --keep-raw."),
    instance: str = typer.Argument(..., help="Instance name, e.g. metal_box_1."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory for r<repetition>/<cloud>.ply and inspect.json."),
    repetition: int = typer.Option(None, "--repetition", "-r", min=1, help="Only this repetition (default: every one kept)."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Write each visual observation's scene, table plane, object and top plane as PLY files (Open3D, CloudCompare).

    The segmentation is the extractor's, with the extraction parameters of --config (as
    `rocs extract`); inspect.json gives every file's point count and bounds and the
    extractor's own numbers.
    """
    from rocs.inspection import inspect_instance

    summary = inspect_instance(run_dir, instance, out, config(config_file).extraction, repetition=repetition)
    lines = []
    for rep, found in summary["repetitions"].items():
        lines.append(f"{instance} r{rep}: " + ", ".join(f"{f['name']} {f['points']}" for f in found["files"]))
    lines.append(f"wrote {out}/r*/*.ply and {summary['summary']}")
    emit(summary, as_json, "\n".join(lines))
