"""``rocs transfer`` and ``rocs evaluate transfer``: one robot's objects in another robot's terms."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, config, emit
from rocs.cli.evaluate import evaluate_app
from rocs.core.errors import RocsError

SourceRobotOption = typer.Option(None, "--source-robot", help="Name of the source robot in reports and exports (default: the robot its observations record).")
TargetRobotOption = typer.Option(None, "--target-robot", help="Name of the target robot in reports and exports (default: the robot its observations record).")


def _names(text: str | None) -> list[str] | None:
    if text is None:
        return None
    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise RocsError(f"--shared {text!r} names no instance")
    return names


def default_out(target: str, source: str) -> str:
    """Where a transfer goes without ``--out``: beside the target's store, named after the source."""
    if "://" in str(target):
        raise RocsError(f"--target {target} is a database URL; give --out for the transferred knowledge base")
    return str(Path(target) / f"transfer_from_{Path(source).name or 'source'}")


@app.command("transfer")
def transfer_command(
    source: str = typer.Option(..., "--source", help="Run directory (or store URL) of robot A, whose qualities and class knowledge are used."),
    target: str = typer.Option(..., "--target", help="Run directory (or store URL) of robot B, whose measurements are put in A's terms."),
    shared: str = typer.Option(None, "--shared", help="Comma-separated instances both robots measured to fit the map on (default: a seeded draw of --shared-per-class per class)."),
    per_class: int = typer.Option(2, "--shared-per-class", min=1, help="Without --shared: instances drawn per class among those both robots measured."),
    seed: int = typer.Option(0, "--seed", help="Without --shared: seed of the draw."),
    method: str = typer.Option("isotonic", "--method", help="The map per dimension: isotonic (monotone, piecewise linear, clipped), linear (least squares) or auto (per dimension the one of identity, line and isotonic map with the lowest leave-one-out error on the shared objects)."),
    out: str = typer.Option(None, "--out", "-o", help="Run directory (or store URL) for the transferred knowledge base (default: TARGET/transfer_from_<SOURCE name>)."),
    source_robot: str = SourceRobotOption,
    target_robot: str = TargetRobotOption,
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Put robot B's objects in robot A's terms: fit a monotone map per property and dimension
    on the shared objects, attribute B's objects to A's qualities, and store them with A's
    class knowledge (every class A knows) as a knowledge base of its own.

    The result is a run directory like any other: `rocs substitute`, `rocs query` and
    `rocs export` read it, and its exports say whose terms they are in.
    """
    from rocs.knowledge.transfer import METHODS, check_shared, draw_shared, load_robot, transfer, write_transfer
    from rocs.store import Store

    if method not in METHODS:
        raise RocsError(f"--method {method!r}: expected one of {', '.join(METHODS)}")
    cfg = config(config_file)
    out = out if out is not None else default_out(target, source)
    with Store(source) as a_store, Store(target) as b_store:
        a, b = load_robot(a_store, source_robot), load_robot(b_store, target_robot)
    names = _names(shared)
    chosen = check_shared(a, b, names) if names is not None else draw_shared(a, b, per_class, seed)
    result = transfer(a, b, chosen, method, seed=None if names is not None else seed)
    with Store(out, create=True) as store:
        if store.counts()["observations"]:
            raise RocsError(f"--out {store.location} holds a robot's own observations; a transfer would replace its knowledge base. Give another --out")
        run_id = write_transfer(result, store, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
        location = store.location
    if "://" not in str(out):
        from kb_exporters.base import write_json

        write_json(Path(out) / "transfer.json", {"run_id": run_id, **{k: result.kb.provenance[k] for k in ("terms", "measured_by", "parameters")},
                                                  "mapping": result.mapping.to_json()})
    report = {
        "run_id": run_id, "out": location, "terms": result.kb.provenance["terms"], "measured_by": result.kb.provenance["measured_by"],
        "method": method, "shared": list(chosen), "instances": len(result.holds),
        "classes_known": len(result.kb.memberships), "classes_measured": len(set(result.kb.instances.values())),
        "knots": {p: [len(m.knots_x) for m in ms] for p, ms in result.mapping.maps.items()},
    }
    lines = [
        f"{b.name} ({b.location}) in the terms of {a.name} ({a.location}): wrote {location}",
        f"  map: {method} per property and dimension, fitted on {len(chosen)} shared objects: {', '.join(chosen)}",
        f"  {len(result.holds)} of {b.name}'s objects attributed to {a.name}'s qualities; class knowledge of {report['classes_known']} classes "
        f"({report['classes_measured']} of them measured by {b.name})",
    ]
    emit(report, as_json, "\n".join(lines))


@evaluate_app.command("transfer")
def evaluate_transfer_command(
    run_a: Path = typer.Argument(..., help="Run directory of robot A (whose terms), with a built knowledge base."),
    run_b: Path = typer.Argument(..., help="Run directory of robot B (measured), with a built knowledge base."),
    out: Path = typer.Option(..., "--out", "-o", help="Directory for transfer.html, transfer.md, transfer_agreement.csv, the other tables and figures/."),
    seeds: int = typer.Option(5, "--seeds", min=1, help="Shared-set draws per size (seeds 0..N-1)."),
    reverse: bool = typer.Option(True, "--reverse/--no-reverse", help="Also evaluate A's objects in B's terms."),
    source_robot: str = SourceRobotOption,
    target_robot: str = TargetRobotOption,
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Evaluate the transfer of B's objects into A's qualities on held-out objects both measured,
    against two baselines (no mapping; B's own KB matched to A's), for 1, 2 and 5 shared
    objects per class, and the substitution answers against A's own."""
    from rocs.evaluation.transfer import AGREEMENT_METHODS, ALL_PROPERTIES, MAIN_SIZE, NO_MAPPING, TRANSFER, write_transfer_report

    cfg = config(config_file)
    report = write_transfer_report(run_a, run_b, out, names=(source_robot, target_robot), seeds=range(seeds), substitution=cfg.substitution,
                                   choices=cfg.evaluation.substitution_choices, reverse=reverse)
    data = {}
    lines = []
    for label, result in (("forward", report.result), ("reverse", report.reverse)):
        if result is None:
            continue
        equal, total = result.substitution_equal(TRANSFER)
        base, _ = result.substitution_equal(NO_MAPPING)
        data[label] = {
            "source": result.source[0], "target": result.target[0],
            "agreement": {f"{m}_{s}": result.mean(ALL_PROPERTIES, s, m) for s in result.sizes for m in AGREEMENT_METHODS},
            "per_property": {p: result.mean(p, MAIN_SIZE, TRANSFER) for p in result.properties},
            "substitution_equal": equal, "substitution_no_mapping_equal": base, "substitution_scenarios": total,
        }
        lines.append(f"{result.target[0]} in {result.source[0]}'s terms ({result.common} objects both measured, {len(result.seeds)} draws):")
        for s in result.sizes:
            lines.append(f"  {s} shared/class: " + ", ".join(f"{m} {result.mean(ALL_PROPERTIES, s, m):.1%}" for m in AGREEMENT_METHODS))
        lines.append(f"  substitution equal to {result.source[0]}'s: transfer {equal} of {total}, no mapping {base} of {total}")
    data["files"] = [str(p) for p in report.paths]
    lines.append(f"wrote {Path(out) / 'transfer.html'} and its tables")
    emit(data, as_json, "\n".join(lines))
