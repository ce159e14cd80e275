"""The ``rocs catalog`` group: generated catalogs to exercise acquisition at scale."""

from __future__ import annotations

from pathlib import Path

import typer

from rocs.cli import app
from rocs.cli.common import ConfigOption, JsonOption, config, emit

catalog_app = typer.Typer(help="Object catalogs of the twin: generate new instances from the class distributions.", no_args_is_help=True)
app.add_typer(catalog_app, name="catalog")


@catalog_app.command("generate")
def generate_command(
    classes: int = typer.Option(..., "--classes", help="Number of classes, the first ones of the source catalog."),
    instances: int = typer.Option(..., "--instances", help="New instances per class."),
    out: Path = typer.Option(..., "--out", "-o", help="Catalog YAML to write."),
    seed: int = typer.Option(0, "--seed", help="Seed of the sampling; the same seed writes the same file."),
    source: Path = typer.Option(None, "--from", help="Catalog whose classes are sampled (default: the config's acquisition.catalog)."),
    config_file: Path = ConfigOption,
    as_json: bool = JsonOption,
) -> None:
    """Sample new instances from each class's distribution, learned from the catalog's instances.

    The result is a catalog of the same schema, for `rocs acquire --catalog`; instance
    <class>_<n> does not depend on how many instances or classes are generated.
    """
    from acquisition.catalog_generate import generate_catalog, load_catalog, summary, write_catalog
    from rocs.experiments import EXPERIMENTS

    cfg = config(config_file)
    source = source or cfg.acquisition.catalog
    generated = generate_catalog(load_catalog(source), classes, instances, seed, source_name=str(source))
    write_catalog(generated, out)
    report = summary(generated)
    repetitions = cfg.acquisition.profiles["full"].repetitions if "full" in cfg.acquisition.profiles else 1
    report.update({"out": str(out), "source": str(source), "seed": seed, "repetitions": repetitions,
                   "planned_experiments": report["instances"] * repetitions * len(EXPERIMENTS)})
    lines = [f"wrote {out}: {report['classes']} classes x {instances} instances = {report['instances']} instances (seed {seed}, from {source})",
             f"  a full acquisition of it: {report['instances']} x {repetitions} repetitions x {len(EXPERIMENTS)} experiments = {report['planned_experiments']} experiments"]
    lines += [f"  {name}: size {c['size_min_m']} .. {c['size_max_m']} m, mass {c['mass_range_kg'][0]} .. {c['mass_range_kg'][1]} kg"
              for name, c in report["per_class"].items()]
    emit(report, as_json, "\n".join(lines))
