"""Options and output helpers shared by the command modules."""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    from rocs.config import RocsConfig

# rocs.config's own default, written out here because importing rocs.config (pydantic
# models) is a third of `rocs --help`'s time; tests/cli checks that the two agree.
DEFAULT_CONFIG = Path("config/rocs.yaml")
from rocs.core.names import escape_controls

ConfigOption = typer.Option(DEFAULT_CONFIG, "--config", "-c", help="RoCS configuration file (YAML).", show_default=True)
JsonOption = typer.Option(False, "--json", help="Print the report as JSON.")


def config(path: Path) -> "RocsConfig":
    from rocs.config import load_config

    return load_config(path)


def emit(report: dict, as_json: bool, human: str | None = None) -> None:
    """Print a report as JSON, or as the human text given (the JSON when none is).

    Control characters a name or a message may carry are printed as escapes, so that no
    value can drive the terminal; the JSON stays valid JSON (``\\u001b``).
    """
    if as_json or human is None:
        typer.echo(json_controls(json.dumps(report, indent=2, sort_keys=True, ensure_ascii=False, default=str)))
    else:
        typer.echo(escape_controls(human))


def json_controls(text: str) -> str:
    # json.dumps escapes C0 controls itself; C1 controls and bidirectional overrides it keeps.
    return _JSON_CONTROL.sub(lambda m: f"\\u{ord(m[0]):04x}", text)


_JSON_CONTROL = re.compile(r"[\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069]")


@contextmanager
def acquisition_progress(description: str, *, prefix: str = "", disable: bool = False) -> Iterator[tuple[Callable, Callable[[str], None]]]:
    """A transient progress bar of an acquisition, as ``(on_result, on_step)``.

    ``on_result(res, done, total)`` is the ``on_result`` callback of
    :func:`rocs.pipeline.acquire` (it shows ``<prefix><instance> r<repetition>``);
    ``on_step(name)`` replaces the description, for the steps after acquisition.
    """
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    columns = (TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(), TimeRemainingColumn())
    with Progress(*columns, transient=True, disable=disable) as progress:
        task = progress.add_task(description, total=None)

        def on_result(res, done, total):
            progress.update(task, total=total, completed=done, description=f"{prefix}{res.instance} r{res.repetition}")

        def on_step(name: str):
            progress.update(task, description=name)

        yield on_result, on_step
