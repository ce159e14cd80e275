"""Commands on reasoning: substitute (ERSATZ-style) and query (planner programs)."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import DEFAULT_CONFIG, ConfigOption, JsonOption, config, emit
from rocs.cli.store_option import StoreOption, store_location
from rocs.core.errors import RocsError
from rocs.core.names import check_names, shorten


def _names(text: str, option: str) -> list[str]:
    names = [n.strip() for n in text.split(",")]
    if any(not n for n in names):
        raise RocsError(f"{option} {shorten(text)}: empty name in the comma-separated list")
    return check_names(names, option)


@app.command("substitute")
def substitute_command(
    run_dir: Path = typer.Argument(None, help="Run directory with a built knowledge base."),
    missing: str = typer.Option(..., "--missing", "-m", help="The missing tool, a class."),
    available: str = typer.Option(..., "--available", "-a", help="Comma-separated available classes or observed instances (plate,book,cup_3)."),
    task: str = typer.Option(None, "--task", "-t", help="A task of the config's task vocabulary (hold_liquid, serve_food, carry_items, pack_items, ...) or of substitution.tasks (serve, push, ...)."),
    store_url: str = StoreOption,
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Rank the available objects as substitutes for a missing tool (clingo, ersatz.lp)."""
    from rocs import api

    cfg = config(config_file)
    # The API answers the server and planners too: the JSON printed here is theirs.
    with api.open(store_location(run_dir, store_url, cfg), config=cfg) as kb:
        result = kb.substitute(missing, _names(available, "--available"), task=task)
    emit(result.to_json(), as_json, _human(result))


def _human(result) -> str:
    best = result.ranking[0]
    threshold = result.adequacy * result.self_score
    head = f"missing: {result.missing}" + (f" (task: {result.task})" if result.task else "")
    if result.requirements:
        head += "\nrequires: " + "; ".join(result.requirements)
    if result.unevaluable:
        head += "\nnot evaluable on this KB (no qualities for the property): " + "; ".join(result.unevaluable)
    if not result.ties:
        verdict = f"no adequate substitute: {result.declined_reason}"
    elif result.adequate:
        # all weights 0 make every score, the self-similarity included, 0
        share = f"{best.score / result.self_score:.0%}" if result.self_score else "all"
        verdict = f"substitute: {result.substitute} (score {best.score}, {share} of the tool's self-similarity {result.self_score})"
        if len(result.ties) > 1:
            verdict += f"; tied with {', '.join(t for t in result.ties if t != result.substitute)}"
    else:
        verdict = f"no adequate substitute: the best, {best.candidate}, scores {best.score} < {threshold:g} ({result.adequacy:g} x self-similarity {result.self_score})"
    lines = [head, verdict, "", f"{'rank':>4}  {'candidate':<20} {'score':>6}  carried by"]
    for n, c in enumerate(result.ranking, 1):
        top = ", ".join(f"{s.quality} {s.contribution}" for s in c.shared[:4])
        rank = f"{n:>4}" if c.eligible else "   -"
        lines.append(f"{rank}  {c.candidate:<20} {c.score:>6}  {top}")
        if c.misses:
            lines.append(f"{'':>6}{'':<20} {'':>6}  excluded: misses {', '.join(c.misses)}")
    return "\n".join(lines)


@app.command("query")
def query_command(
    run_dir: Path = typer.Argument(..., help="Run directory with a built knowledge base."),
    program: Path = typer.Argument(..., help="ASP query program (.lp); reasoning/queries/ has examples."),
    available: str = typer.Option(None, "--available", "-a", help="Comma-separated classes or instances, added as available/1 facts."),
    const: list[str] = typer.Option([], "--const", "-c", help="Override a #const, NAME=VALUE in clingo syntax (repeatable)."),
    models: int = typer.Option(0, "--models", "-n", min=0, help="Stop after this many answer sets; 0 for all."),
    # -c is --const here, as in clingo.
    config_file: Path = typer.Option(DEFAULT_CONFIG, "--config", help="RoCS configuration file (YAML); its limits bound the query.", show_default=True),
    as_json: bool = JsonOption,
) -> None:
    """Run a planner's query program with the KB facts and print its answer sets.

    Grounding and solving run in a child process bounded by limits.query_seconds and
    limits.query_memory_mb; Ctrl-C stops them at once.
    """
    from reasoning.query import parse_consts, run_query
    from rocs import api

    cfg = config(config_file)
    names = _names(available, "--available") if available is not None else []
    with api.open(run_dir, config=cfg) as kb:
        result = run_query(kb.kb, program, available=names, consts=parse_consts(const), max_models=models, limits=cfg.limits)
    lines = [f"{result.program}: {len(result.answer_sets)} answer set(s)" + ("" if result.exhausted else " (more exist)")]
    for n, atoms in enumerate(result.answer_sets, 1):
        lines.append(f"answer {n}: " + (" ".join(str(a) for a in atoms) or "(no shown atoms)"))
    lines += [f"  clingo: {w}" for w in result.warnings]
    emit(result.to_json(), as_json, "\n".join(lines))
