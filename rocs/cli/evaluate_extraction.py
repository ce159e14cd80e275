"""``rocs evaluate accuracy`` and ``rocs evaluate fidelity``: how good extraction and the twin are."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli.common import ConfigOption, JsonOption, config, emit
from rocs.cli.evaluate import evaluate_app


@evaluate_app.command("accuracy")
def accuracy_command(
    run_dir: Path = typer.Argument(..., help="Twin run directory (its store holds the ground truth)."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory for accuracy.html, accuracy.md and accuracy.csv."),
    catalog: Path | None = typer.Option(None, "--catalog", help="Twin catalog the run used (default: the config's acquisition.catalog)."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Compare extracted values with the twin's ground truth: MAE, bias and worst instance per class and property."""
    from rocs.evaluation.accuracy import QUANTITIES, write_accuracy_report

    cfg = config(config_file)
    report = write_accuracy_report(run_dir, out, catalog=catalog or cfg.acquisition.catalog)
    overall = [s for s in report.summaries if s.class_name == "all"]
    data = {
        "overall": {s.quantity: {"n": s.n, "mae": s.mae, "bias": s.bias, "worst": s.worst, "worst_instance": s.worst_instance,
                                 "unit": QUANTITIES[s.quantity][0], "within_target": None if s.within != s.within else s.within} for s in overall},
        "failures": report.failures,
        "files": [str(p) for p in report.paths],
    }
    lines = [f"{'quantity':16s} {'n':>4s} {'MAE':>9s} {'worst':>9s} unit  within target"]
    for s in overall:
        unit = QUANTITIES[s.quantity][0]
        within = "" if s.within != s.within else f"{s.within:.0%}"
        lines.append(f"{s.quantity:16s} {s.n:4d} {s.mae:9.4f} {s.worst:9.4f} {unit:4s}  {within}")
    lines.append("wrote " + ", ".join(str(p) for p in report.paths))
    emit(data, as_json, "\n".join(lines))


@evaluate_app.command("fidelity")
def fidelity_command(
    twin_run: Path = typer.Argument(..., help="Twin run directory."),
    real_run: Path = typer.Argument(..., help="Real run directory (e.g. data/rocs-dataset imported with rocs import-rocs)."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory for fidelity.html, fidelity.md and their CSVs."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Compare a twin run with real data: the fidelity targets met or not, class means and spreads, correlation signs, KB agreement, stability."""
    from rocs.evaluation.fidelity import write_fidelity_report

    cfg = config(config_file)
    report = write_fidelity_report(twin_run, real_run, out, knowledge=cfg.knowledge)
    data = {
        "classes": report.classes,
        "sign_agreement": report.sign_agreement,
        "kb_agreement": report.kb_agreement,
        "criteria": [{"name": c.name, "measured": c.measured, "target": c.target, "passed": c.passed, "detail": c.detail} for c in report.criteria],
        "files": [str(p) for p in report.paths],
    }
    lines = [f"classes compared: {len(report.classes)}", f"correlation signs agree: {report.sign_agreement:.0%}", "KB agreement on which classes share their dominant quality:"]
    lines += [f"  {prop:12s} {value:.0%}" for prop, value in report.kb_agreement.items()]
    lines.append(f"targets met: {sum(c.passed for c in report.criteria)} of {len(report.criteria)}")
    lines += [f"  {'pass' if c.passed else 'FAIL'}  {c.name:30s} {c.measured:8.3g}  {c.target}; {c.detail}" for c in report.criteria]
    lines.append("wrote " + ", ".join(str(p) for p in report.paths))
    emit(data, as_json, "\n".join(lines))
