"""The ``rocs evaluate`` group: the paper's evaluation (section 4) as reports.

Other modules add their commands to :data:`evaluate_app` (accuracy, fidelity); this one
owns ``rocs evaluate report``.
"""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, config, emit

evaluate_app = typer.Typer(
    help="Reproduce the paper's evaluation: stability, coverage, correlation, semantics, knowledge, substitution, accuracy.",
    no_args_is_help=True,
)
app.add_typer(evaluate_app, name="evaluate")


@evaluate_app.command("report")
def report_command(
    run_dir: Path = typer.Argument(..., help="Run directory (or store URL) with measurements; a built knowledge base adds the knowledge and substitution sections."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory for report.html, report.md, summary.json, the tables (CSV, Markdown) and figures/."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Write the paper's evaluation (section 4) for a run as a self-contained HTML report.

    Sections the run cannot support (no repetitions, no knowledge base, no ground truth)
    say why instead of failing.
    """
    from rich.console import Console
    from rich.status import Status

    from rocs.evaluation.report import write_report

    cfg = config(config_file)
    with Status("evaluating", console=Console(stderr=True)) as status:
        summary = write_report(run_dir, out, cfg, progress=lambda title: status.update(f"evaluating: {title}"))
    lines = [f"wrote {summary['html']}", f"  tables (CSV + Markdown) and figures in {summary['out_dir']}"]
    for key, section in summary["sections"].items():
        lines.append(f"  {key}: {section['status']}" + (f" ({section['reason']})" if section["reason"] else ""))
    stab = summary["sections"].get("stability", {}).get("paper")
    if stab:
        lines.append(f"  Table 2: {stab['agreeing_cells']} of {stab['compared_cells']} printed cells agree ({stab['rule']})")
    corr = summary["sections"].get("correlation", {}).get("paper")
    if corr:
        lines.append(f"  Table 3: {corr['agreeing_cells']} of {corr['compared_cells']} printed cells {corr['rule']}; largest |difference| {corr['max_abs_difference']:.4f}")
    emit(summary, as_json, "\n".join(lines))
