"""The ``rocs evaluate`` group: the paper's evaluation (section 4) as reports.

Other modules add their commands to :data:`evaluate_app` (accuracy, fidelity); this one
owns ``rocs evaluate report``.
"""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, config, emit
from rocs.safe_files import check_writable_dir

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
    check_writable_dir(out, "--out")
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


@evaluate_app.command("substitution")
def substitution_command(
    run_dirs: list[Path] = typer.Argument(..., help="Run directories with a built knowledge base (the real KB, a twin KB, ...)."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory for agreement.md, agreement.csv and agreement.json."),
    scenarios: Path = typer.Option(Path("data/scenarios/coat_substitution.yaml"), "--scenarios", help="Held-out scenarios with human choices."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Agreement with human choices: plain similarity, tasks without and with the absolute properties."""
    from rocs.evaluation.human_agreement import MODE_TITLES, evaluate, load_scenarios, write_report
    from rocs.knowledge import load_kb
    from rocs.store import Store

    cfg = config(config_file)
    questions = load_scenarios(scenarios)
    results = {}
    for run_dir in run_dirs:
        with Store(run_dir) as store:
            kb = load_kb(store)
        results[str(run_dir)] = evaluate(kb, questions, cfg)
    summary = write_report(results, out, str(scenarios))
    lines = [f"wrote {out / 'agreement.md'}"]
    for name, res in summary.items():
        lines.append(f"{name}" + ("" if res["has_absolute"] else " (no absolute properties: the task's requirements on them are not evaluable)"))
        for mode, n in res["agreement"].items():
            lines.append(f"  {MODE_TITLES[mode]}: agrees in {n} of {res['n']}; declined {res['declines'][mode]} (people chose nothing in {res['expected_declines']})")
    emit(summary, as_json, "\n".join(lines))
