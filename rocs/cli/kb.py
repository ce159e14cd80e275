"""Commands on stores and knowledge: import-rocs, build-kb, export, info."""

from __future__ import annotations

from pathlib import Path

import typer

from kb_exporters import FORMATS
from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, config, emit
from rocs.cli.store_option import StoreOption, store_location
from rocs.cli.guard import leave_nothing_on_failure
from rocs.core.errors import RocsError


@app.command("import-rocs")
def import_rocs_command(
    src: Path = typer.Argument(..., help="Directory in the RoCS dataset layout (one CSV per property)."),
    run_dir: Path = typer.Argument(None, help="Run directory; its store.sqlite is created when absent."),
    store_url: str = StoreOption,
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Import a dataset in the published RoCS layout into a run directory's store.

    The whole source is validated first; a bad file changes nothing. Re-importing the same
    data adds nothing.
    """
    from rocs.dataset import read_rocs_dir, store_import
    from rocs.store import Store

    cfg = config(config_file)
    location = store_location(run_dir, store_url, cfg)
    # The source is read and checked before the store is opened: a bad or missing source
    # creates no run directory and no store.
    result = read_rocs_dir(src, cfg.limits)
    with leave_nothing_on_failure(location), Store(location, create=True) as store:
        report = store_import(result, src, store, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest())
    lines = [
        f"imported {src} into {store.location}",
        f"  {report['classes']} classes, {report['instances']} instances, {report['observations']} observations "
        f"(instance x repetition), {report['experiment_observations']} experiment records: "
        f"{report['inserted']} new, {report['already_stored']} already stored",
    ]
    lines += [f"  warning: {w}" for w in report["warnings"]]
    emit(report, as_json, "\n".join(lines))


@app.command("build-kb")
def build_kb_command(
    run_dir: Path = typer.Argument(None, help="Run directory with measurements."),
    store_url: str = StoreOption,
    k: int = typer.Option(None, "--k", min=1, help="Number of qualities for every property (overrides the config's per-property k)."),
    robot: str = typer.Option(None, "--robot", help="Only this robot's observations (a profile name such as xtion_iiwa, or 'youBot + Xtion' for the real dataset); default: all."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Generate the knowledge base: qualities by k-means, holds, class memberships."""
    from rocs.knowledge import build_kb
    from rocs.store import Store

    cfg = config(config_file)
    if k is not None and k > cfg.limits.max_k:
        raise RocsError(f"--k {k} is above limits.max_k = {cfg.limits.max_k}; give a smaller k or raise the limit in the configuration")
    with Store(store_location(run_dir, store_url, cfg)) as store:
        kb = build_kb(store, cfg.knowledge, k=k, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest(), robot=robot)
        counts = store.counts()
    report = {
        "run_id": kb.provenance.get("run_id"),
        "classes": len(kb.classes),
        "instances": len(kb.holds),
        "qualities": {p: len(kb.qualities_of(p)) for p in kb.properties},
        "holds": counts["holds"],
        "memberships": counts["memberships"],
    }
    # k-means cannot make more qualities than there are distinct values: say so, not silently.
    fewer = {p: (n, k or cfg.knowledge.k_for(p)) for p, n in report["qualities"].items() if n < (k or cfg.knowledge.k_for(p))}
    report["fewer_qualities_than_k"] = {p: {"qualities": n, "k": asked} for p, (n, asked) in fewer.items()}
    human = (f"built a knowledge base in {store.location}: {report['classes']} classes, {report['instances']} instances, "
             f"{len(kb.qualities)} qualities over {len(kb.properties)} properties, {report['memberships']} memberships")
    human += "".join(f"\n  note: {p} has {n} distinct instance value(s), so {n} qualities instead of k = {asked}" for p, (n, asked) in fewer.items())
    emit(report, as_json, human)


@app.command("attribute")
def attribute_command(
    run_dir: Path = typer.Argument(None, help="Run directory with a built knowledge base."),
    source: Path = typer.Option(None, "--from", help="Another run directory whose objects are copied in and attributed; without it, this store's instances the KB was not built from."),
    instances: str = typer.Option(None, "--instances", "-i", help="Comma-separated instances to attribute (default: all of --from, or all not in the KB)."),
    prefix: str = typer.Option("", "--prefix", help="Prepended to the copied instances' names (new_ makes cup_1 new_cup_1)."),
    store_url: str = StoreOption,
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Attribute new objects to the stored qualities with the stored fit; memberships stay."""
    from rocs.knowledge import attribute
    from rocs.store import Store

    cfg = config(config_file)
    names = [n.strip() for n in instances.split(",")] if instances else None
    if names is not None and not all(names):
        raise RocsError(f"--instances {instances!r}: empty name in the comma-separated list")
    with Store(store_location(run_dir, store_url, cfg)) as store:
        if source is not None:
            with Store(source) as other:
                result = attribute(store, source=other, instances=names, prefix=prefix, config_json=cfg.model_dump(mode="json"),
                                   config_hash=cfg.digest(), aggregation=cfg.knowledge.aggregation)
        else:
            result = attribute(store, instances=names, config_json=cfg.model_dump(mode="json"), config_hash=cfg.digest(), aggregation=cfg.knowledge.aggregation)
    lines = [f"attributed {len(result.holds)} instance(s) in {store.location} (run {result.run_id}, {result.copied} observations copied); class memberships unchanged"]
    for name, held in result.holds.items():
        lines.append(f"  {name}: " + ", ".join(held.values()))
    emit(result.to_json(), as_json, "\n".join(lines))


@app.command("export")
def export_command(
    fmt: str = typer.Argument(..., metavar="FORMAT", help="One of: " + ", ".join(sorted(FORMATS)) + "."),
    run_dir: Path = typer.Argument(None, help="Run directory with a built knowledge base."),
    store_url: str = StoreOption,
    out: Path = typer.Option(..., "--out", "-o", help="Output file (or directory for rocs-csv and rocs-json)."),
    instances: bool = typer.Option(True, "--instances/--no-instances", help="Include instances and their holds facts."),
    measurements: bool = typer.Option(False, "--measurements", help="Include measured values (ASP and RDF formats)."),
    classes_only: bool = typer.Option(False, "--classes-only", help="Only classes and their memberships."),
    base_iri: str = typer.Option(None, "--base-iri", help="Base IRI of RDF exports (default from the config)."),
    fuzzy: bool = typer.Option(False, "--fuzzy", help="RDF formats: also write each membership as a Fuzzy OWL 2 degree (fuzzyLabel)."),
    align: str = typer.Option("none", "--align", help="RDF formats: 'soma' aligns the export with SOMA and DUL (KnowRob's ontologies) and imports SOMA; 'none' (default) writes the plain export."),
    offline_imports: bool = typer.Option(False, "--offline-imports", help="With --align soma: write SOMA's ontologies and catalog-v001.xml beside the output, so the import resolves offline."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Export the knowledge base (or the measurements) in one format."""
    from kb_exporters import ExportOptions, ExportSource, exporter_for
    from kb_exporters.soma import check_alignment
    from rocs.core.errors import RocsError
    from rocs.store import Store

    exporter = exporter_for(fmt)
    check_alignment(align)
    rdf_formats = sorted(name for name, (module, _) in FORMATS.items() if module == "kb_exporters.owl")
    if align != "none" and fmt not in rdf_formats:
        raise RocsError(f"--align {align} aligns an RDF export ({', '.join(rdf_formats)}); {fmt} has no ontology to align")
    cfg = config(config_file)
    options = ExportOptions(
        instances=instances, measurements=measurements, classes_only=classes_only, base_iri=base_iri or cfg.export.base_iri,
        fuzzy=fuzzy, align=align, offline_imports=offline_imports,
    )
    with Store(store_location(run_dir, store_url, cfg)) as store:
        report = exporter.export(ExportSource(store), out, options)
    emit({"format": fmt, **report}, as_json, f"wrote {fmt} to {out}")


@app.command("info")
def info_command(
    run_dir: Path = typer.Argument(None, help="Run directory."),
    store_url: str = StoreOption,
    as_json: bool = JsonOption,
) -> None:
    """Show what a run directory's store holds and the runs that made it."""
    from rocs.store import Store

    with Store(store_location(run_dir, store_url, None)) as store:
        report = {
            "schema_version": store.schema_version,
            "counts": store.counts(),
            "runs": [{"id": r.id, "kind": r.kind, "started_at": r.started_at, "config_hash": r.config_hash, "seeds": r.seeds} for r in store.runs()],
        }
    lines = [f"{store.location}: schema {report['schema_version']}"]
    lines += [f"  {name}: {n}" for name, n in report["counts"].items()]
    lines += [f"  run {r['started_at']} {r['kind']} {r['id']}" for r in report["runs"]]
    emit(report, as_json, "\n".join(lines))
