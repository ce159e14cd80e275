"""Options and output helpers shared by the command modules."""

from __future__ import annotations

import json
from pathlib import Path

import typer

from rocs.config import DEFAULT_CONFIG, RocsConfig, load_config

ConfigOption = typer.Option(DEFAULT_CONFIG, "--config", "-c", help="RoCS configuration file (YAML).", show_default=True)
JsonOption = typer.Option(False, "--json", help="Print the report as JSON.")


def config(path: Path) -> RocsConfig:
    return load_config(path)


def emit(report: dict, as_json: bool, human: str | None = None) -> None:
    """Print a report as JSON, or as the human text given (the JSON when none is)."""
    if as_json:
        typer.echo(json.dumps(report, indent=2, sort_keys=True, ensure_ascii=False, default=str))
    else:
        typer.echo(human if human is not None else json.dumps(report, indent=2, sort_keys=True, ensure_ascii=False, default=str))
