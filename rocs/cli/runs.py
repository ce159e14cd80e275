"""``rocs runs list`` and ``rocs runs remove``: the runs of a store, and taking one out."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import JsonOption, emit
from rocs.cli.store_option import StoreOption, store_location

runs_app = typer.Typer(help="List the runs of a store, or remove one run and everything it stored.", no_args_is_help=True)
app.add_typer(runs_app, name="runs")


@runs_app.command("list")
def list_command(
    run_dir: Path = typer.Argument(None, help="Run directory."),
    store_url: str = StoreOption,
    as_json: bool = JsonOption,
) -> None:
    """Every run: id, kind, when, and how many observations and qualities it stored."""
    from rocs.store import Store
    from rocs.store_runs import list_runs

    with Store(store_location(run_dir, store_url, None)) as store:
        runs = list_runs(store)
    lines = [f"{r['id']}  {r['kind']:<12} {r['started_at']}  {r['observations']} observations, {r['qualities']} qualities"
             + (f"  from {r['source']}" if r["source"] else "") for r in runs]
    emit({"runs": runs}, as_json, "\n".join(lines) or "no runs")


@runs_app.command("remove")
def remove_command(
    run_id: str = typer.Argument(..., help="The run to remove (an id from `rocs runs list`)."),
    run_dir: Path = typer.Argument(None, help="Run directory."),
    store_url: str = StoreOption,
    as_json: bool = JsonOption,
) -> None:
    """Remove one run with its observations and measurements, in one transaction.

    Instances left without observations go too. The knowledge base, computed from the
    data, is cleared when the run's data or qualities were part of it: run
    `rocs build-kb` again.
    """
    from rocs.store import Store
    from rocs.store_runs import remove_run

    with Store(store_location(run_dir, store_url, None)) as store:
        report = remove_run(store, run_id)
    human = (f"removed run {run_id}: {report['observations']} observations, {report['measurements']} measurements, "
             f"{report['instances']} instances")
    if report["knowledge_cleared"]:
        human += "; the knowledge base was cleared (run `rocs build-kb` again)"
    emit(report, as_json, human)
