"""The evaluation report of one run: the paper's section 4, section by section.

:func:`write_report` computes every experiment the run's data allows, writes each table as
CSV and Markdown, each figure as PNG, and one self-contained ``report.html`` (figures
embedded) plus ``report.md`` and ``summary.json``. A section that needs what the run lacks
(repetitions, a knowledge base, the reasoning layer, ground truth) says what is missing
instead of failing; only bad input (no store, no measurements at all) is an error.
"""

from __future__ import annotations

import datetime as _dt
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rocs.config import RocsConfig
from rocs.core.errors import RocsError
from rocs.evaluation import accuracy, conceptual, correlation, coverage, figures, semantics, stability, substitution
from rocs.evaluation import comparison as compare
from rocs.evaluation.paper_tables import CITATION, DOI_URL, TABLE2, TABLE3
from rocs.evaluation.samples import COLUMNS, PhysicalSamples, physical_samples
from rocs.evaluation.section import UNAVAILABLE, Figure, Page, Section, write_page
from rocs.knowledge import KnowledgeBase, instance_values, load_kb
from rocs.knowledge.generation import PropertyTable
from rocs.properties import ABSOLUTE
from rocs.store import Store

# The paper states no tolerance for Table 3; 0.08 is the acceptance bound of issue 7, the
# largest gap the public data shows (hollowness x size_width, 0.079).
CORRELATION_TOLERANCE = 0.08


@dataclass
class _Context:
    store: Store
    config: RocsConfig
    out_dir: Path
    samples: PhysicalSamples
    classes: dict[str, str]
    tables: dict[str, PropertyTable]
    kb: KnowledgeBase | None
    kb_missing: str
    colors: dict[str, tuple]

    def figure(self, name: str) -> Path:
        return self.out_dir / "figures" / f"{name}.png"

    def require_kb(self) -> KnowledgeBase:
        if self.kb is None:
            raise RocsError(self.kb_missing)
        return self.kb


INTRO = {
    "stability": "Paper section 4.2.1 and Table 2. For every instance and physical property, the sample variance "
    "(n - 1) of its repetitions; per class, the mean over its instances; class_mean is the mean of a row, prop_mean "
    "the mean over the classes.",
    "coverage": "Paper section 4.2.2, the coverage box plots. The spread of the per-instance means (over repetitions) within each class.",
    "correlation": "Paper section 4.2.3 and Table 3. Pearson's r between the physical properties over the per-instance "
    "means; the paper prints the lower triangle.",
    "semantics": "Paper section 4.3, the pyramid figure. k-means with k = 2..11 over each property set, one row per k, each concept a "
    "pie of the classes of its instances. The clustering is the knowledge generator's sub-categorizer (same restarts "
    "and scaling as the knowledge base), seeded from the evaluation configuration.",
    "conceptual": "Paper section 4.4, the ERSATZ figure (a, b). The run's knowledge base: the proportion of each class's instances "
    "holding each quality.",
    "substitution": "Paper section 4.4, the ERSATZ figure (d). One scenario per class as the missing tool, with randomly drawn "
    "available classes (seeded), answered by the ERSATZ-style reasoning layer without a task. The paper compares with "
    "21 human experts; their answers are not public, so only the reasoner's side is shown.",
    "accuracy": accuracy.INTRO,
}

TITLES = {
    "stability": "Extraction stability (Table 2)",
    "coverage": "Property coverage",
    "correlation": "Property correlation (Table 3)",
    "semantics": "Property semantics (the pyramid)",
    "conceptual": "Conceptual knowledge",
    "substitution": "Tool substitution",
    "accuracy": accuracy.TITLE,
}


def _stability(ctx: _Context) -> Section:
    section = _section("stability")
    table = stability.stability_table(ctx.samples)
    section.tables.append(table)
    paper_classes = {r for r in TABLE2.rows if r != stability.MEAN_ROW}
    # prop_mean averages over the classes: it is the paper's only when the run has the same classes.
    same_classes = set(ctx.samples.class_names) == paper_classes
    cmp = compare.at_printed_precision(table, TABLE2, exclude_rows=() if same_classes else (stability.MEAN_ROW,))
    if not same_classes:
        section.notes.append("prop_mean is not compared: it averages over the classes, and this run's classes are not the paper's eleven.")
    if cmp.compared.any():
        section.comparisons.append(cmp)
        section.summary["paper"] = cmp.summary()
        agreeing = [r for r in cmp.rows_agreeing() if r != stability.MEAN_ROW]
        shared = [r for r in TABLE2.rows if r in table.rows and r != stability.MEAN_ROW]
        section.notes.append(f"{len(agreeing)} of the {len(shared)} classes the run shares with Table 2 equal it in every printed digit"
                             + (f"; differing: {', '.join(sorted(set(shared) - set(agreeing)))}." if len(agreeing) < len(shared) else "."))
    else:
        section.notes.append("The run has none of the paper's classes; there is nothing to set beside Table 2.")
    instances, V = stability.instance_variances(ctx.samples)
    of_class = np.array([ctx.samples.classes[i] for i in instances])
    zero = [c for j, c in enumerate(COLUMNS) if np.nanmax(np.nan_to_num(V[:, j], nan=0.0)) == 0.0]
    panels = {c: {k: V[of_class == k, j][~np.isnan(V[of_class == k, j])] for k in ctx.samples.class_names} for j, c in enumerate(COLUMNS) if c not in zero}
    if panels:
        path = figures.class_boxplots(panels, ctx.colors, ctx.figure("stability_boxplots"), log=True, ylabel=f"variance + {figures.LOG_EPSILON:g}",
                                      title="Variance of each instance's repetitions, per class (log scale)")
        caption = f"Per-instance variances as box plots, log scale, {figures.LOG_EPSILON:g} added so that zeros can be drawn."
        if zero:
            caption += f" Left out because every variance is exactly 0: {', '.join(zero)}."
        section.figures.append(Figure(_rel(ctx, path), caption))
    section.summary["repetitions"] = ctx.samples.repetitions()
    return section


def _coverage(ctx: _Context) -> Section:
    section = _section("coverage")
    section.tables.append(coverage.coverage_table(ctx.samples))
    panels = {f"{c} (kg)" if c == "heaviness" else c: v for c, v in coverage.coverage_values(ctx.samples).items()}
    path = figures.class_boxplots(panels, ctx.colors, ctx.figure("coverage_boxplots"), log=False, ylabel="per-instance mean", title="Per-instance means per class")
    section.figures.append(Figure(_rel(ctx, path), "One box per class over its instances' means; heaviness in kilograms, the other properties in [0, 1]."))
    return section


def _correlation(ctx: _Context) -> Section:
    section = _section("correlation")
    table = correlation.correlation_table(ctx.samples)
    section.tables.append(table)
    cmp = compare.within(table, TABLE3, CORRELATION_TOLERANCE)
    section.comparisons.append(cmp)
    section.summary["paper"] = cmp.summary()
    computed, printed = cmp.computed_values(), TABLE3.values
    both = cmp.compared & (printed != 0) & (computed != 0)
    same_sign = int((np.sign(computed[both]) == np.sign(printed[both])).sum())
    opposite = [f"{TABLE3.rows[i]} x {TABLE3.columns[j]}" for i, j in zip(*np.nonzero(both & (np.sign(computed) != np.sign(printed))))]
    section.summary["signs_agreeing"] = {"agree": same_sign, "of": int(both.sum()), "opposite": opposite}
    worst = max(cmp.summary()["disagreements"] + [
        {"row": TABLE3.rows[i], "column": TABLE3.columns[j], "difference": float(cmp.difference[i, j])}
        for i, j in zip(*np.nonzero(cmp.compared))
    ], key=lambda d: abs(d["difference"]), default=None)
    text = f"{int((cmp.agree & cmp.compared).sum())} of {int(cmp.compared.sum())} printed pairs within {CORRELATION_TOLERANCE:g}; signs agree in {same_sign} of {int(both.sum())} pairs with a non-zero value on both sides."
    if worst:
        text += f" Largest difference: {worst['row']} x {worst['column']}, {worst['difference']:+.4f}."
    section.notes.append(text)
    if opposite:
        section.notes.append(f"Opposite signs: {', '.join(opposite)}.")
    if np.isnan(table.values).any():
        section.notes.append("Empty cells: a property that is constant over the instances has no correlation.")
    path = figures.correlation_heatmaps(table, TABLE3, ctx.figure("correlation_heatmaps"))
    section.figures.append(Figure(_rel(ctx, path), "Pearson's r: this run, the paper's Table 3 as printed, and their difference (red negative, blue positive)."))
    return section


def _semantics(ctx: _Context) -> Section:
    section = _section("semantics")
    ev = ctx.config.evaluation
    pyramids = semantics.pyramids(ctx.samples, ctx.tables, ctx.classes, list(ev.semantics_k), ctx.config.knowledge, ev.seed)
    if not pyramids:
        raise RocsError("no property set has values for two or more instances")
    class_names = sorted(set(ctx.classes.values()))
    for name, p in pyramids.items():
        path = figures.pyramid_figure(p, class_names, ctx.colors, ctx.figure(f"semantics_{name}"))
        members = "size, flatness, hollowness, heaviness, rigidity, roughness" if name == "physical" else name
        section.figures.append(Figure(_rel(ctx, path), f"{name} ({members}): {len(p.instances)} instances."))
    if "blockage" in pyramids and "movability" in pyramids:
        section.notes.append("Blockage is the negated movability: k-means partitions are invariant under negation, so its pyramid "
                             "is movability's with the concepts in reverse order.")
    section.tables.append(semantics.semantics_table(pyramids, class_names))
    section.summary = {"property_sets": list(pyramids), "k": list(ev.semantics_k), "seed": ev.seed}
    return section


def _conceptual(ctx: _Context) -> Section:
    section = _section("conceptual")
    kb = ctx.require_kb()
    for kind in ("physical", "functional"):
        table = conceptual.membership_table(kb, kind)
        if table is None:
            section.notes.append(f"The knowledge base has no {kind} qualities.")
            continue
        section.tables.append(table)
        path = figures.membership_heatmap(table, ctx.figure(f"conceptual_{kind}"), f"Knowledge about {kind} properties")
        section.figures.append(Figure(_rel(ctx, path), f"Membership of each {kind} quality per class; lines separate properties."))
    built = kb.provenance
    if built:
        parameters = built.get("parameters", {})
        k = parameters.get("k_override") or parameters.get("k_default")
        section.notes.append(f"Knowledge base of build {built.get('run_id')}: k = {k if k is not None else 'as configured'} per property"
                             f"{' (overrides: ' + str(parameters['k']) + ')' if parameters.get('k') else ''}, k-means seed {built.get('seeds', {}).get('kmeans')}, "
                             f"{parameters.get('n_init')} restarts, scaling {parameters.get('scaling')}"
                             f"{', one-dimensional properties partitioned exactly' if parameters.get('method', 'kmeans') == 'auto' else ''}.")
    return section


def _substitution(ctx: _Context) -> Section:
    section = _section("substitution")
    kb = ctx.require_kb()
    ev = ctx.config.evaluation
    scenarios = substitution.scenarios(kb.classes, ev.substitution_choices, ev.seed)
    outcomes = substitution.run(kb, scenarios, ctx.config.substitution)
    scores = substitution.score_table(outcomes, kb.classes)
    selections = substitution.selection_table(outcomes)
    section.tables += [selections, scores]
    path = figures.substitution_heatmap([o.scenario.missing for o in outcomes], kb.classes, scores.values, [list(o.selected) for o in outcomes], ctx.figure("substitution_heatmap"))
    section.figures.append(Figure(_rel(ctx, path), "Each row one scenario: colour = a candidate's score over the scenario's best; grey = not available; dot = selected."))
    declined = [o.scenario.missing for o in outcomes if not o.adequate]
    ties = [o.scenario.missing for o in outcomes if len(o.selected) > 1]
    drawn = len(scenarios[0].available)
    section.notes.append(f"{len(outcomes)} scenarios, {drawn} available classes each"
                         f"{f' (all other classes: the configured {ev.substitution_choices} is more than there are)' if drawn < ev.substitution_choices else ''} (seed {ev.seed}); "
                         f"declined (no adequate substitute): {', '.join(declined) or 'none'}; ties: {', '.join(ties) or 'none'}.")
    section.summary = {
        "seed": ev.seed,
        "scenarios": [{"missing": o.scenario.missing, "available": list(o.scenario.available), "selected": list(o.selected), "adequate": o.adequate,
                       "scores": o.scores, "self_score": o.self_score} for o in outcomes],
    }
    return section


def _accuracy(ctx: _Context) -> Section:
    truth = ctx.store.ground_truth()
    if not truth:
        backends = sorted({o.backend for o in ctx.store.observations()})
        raise RocsError(f"this run has no ground truth (its observations come from: {', '.join(backends) or 'nothing'}); "
                        "only a run acquired on the twin records what the extractors should find")
    # The catalog the run was acquired with gives each class's shape; the current config's
    # only when the run did not record one.
    acquired = [r for r in ctx.store.runs("acquire") if r.config.get("acquisition", {}).get("catalog")]
    catalog = Path(acquired[-1].config["acquisition"]["catalog"]) if acquired else Path(ctx.config.acquisition.catalog)
    if not catalog.is_file():
        raise RocsError(f"the run's twin catalog {catalog} is not readable from here (it gives each class's shape); "
                        "run `rocs evaluate accuracy` from the directory the run was made in")
    result = accuracy.evaluate_accuracy(ctx.store, catalog, truth_rows=truth)
    section = accuracy.accuracy_section(result)
    section.summary["catalog"] = str(catalog)
    return section


BUILDERS: dict[str, Callable[[_Context], Section]] = {
    "stability": _stability,
    "coverage": _coverage,
    "correlation": _correlation,
    "semantics": _semantics,
    "conceptual": _conceptual,
    "substitution": _substitution,
    "accuracy": _accuracy,
}


def _section(key: str) -> Section:
    return Section(key, TITLES[key], INTRO[key])


def _rel(ctx: _Context, path: Path) -> str:
    return path.relative_to(ctx.out_dir).as_posix()


def build_sections(store: Store, config: RocsConfig, out_dir: Path, progress: Callable[[str], None] | None = None, *,
                   kb: KnowledgeBase | None = None, values: tuple[dict[str, str], dict[str, PropertyTable]] | None = None) -> tuple[list[Section], dict]:
    """Compute every section (figures are written into ``out_dir/figures``); ``progress``
    is called with each section's title before it is computed.

    ``kb`` and ``values`` (what :func:`~rocs.knowledge.instance_values` returns for
    ``config.knowledge.aggregation``) spare loading and aggregating the store again when
    the caller has them; they must be the store's current ones.

    Raises:
        RocsError: when the store holds no physical measurement at all.
    """
    samples = physical_samples(store)
    if not samples.classes:
        raise RocsError(f"{store.location}: no physical measurements to evaluate (import or acquire data first)")
    classes, tables = values if values is not None else instance_values(store, config.knowledge.aggregation)
    classes = {**samples.classes, **classes}
    kb_missing = ""
    if kb is None:
        try:
            kb = load_kb(store)
        except RocsError as exc:
            kb_missing = str(exc)
    ctx = _Context(store, config, out_dir, samples, classes, tables, kb, kb_missing, figures.class_colors(sorted(set(classes.values()))))
    sections = []
    for key, build in BUILDERS.items():
        if progress:
            progress(TITLES[key])
        try:
            sections.append(build(ctx))
        except RocsError as exc:
            sections.append(Section(key, TITLES[key], INTRO[key], status=UNAVAILABLE, reason=str(exc)))
    facts = {
        "store": store.location,
        "counts": store.counts(),
        "classes": len(set(classes.values())),
        "instances": len(samples.classes),
        "repetitions": samples.repetitions(),
        "runs": [{"id": r.id, "kind": r.kind, "started_at": r.started_at, "config_hash": r.config_hash} for r in store.runs()],
        "knowledge_base": kb.provenance.get("run_id") if kb else None,
        # The RoCS extensions beside the paper's ten; a store of the published dataset has none.
        "absolute_properties": [p for p in ABSOLUTE if p in tables],
    }
    return sections, facts


def write_report(store_or_run_dir: Store | Path | str, out_dir: Path | str, config: RocsConfig | None = None,
                 progress: Callable[[str], None] | None = None, *, kb: KnowledgeBase | None = None,
                 values: tuple[dict[str, str], dict[str, PropertyTable]] | None = None) -> dict:
    """Write the evaluation report of a run.

    Args:
        store_or_run_dir: an open store, or a run directory / store URL.
        out_dir: where ``report.html``, ``report.md``, ``summary.json``, the tables' CSV and
            Markdown copies and ``figures/`` go (created when absent).
        config: the configuration (seeds, k range, substitution weights); defaults when None.
        progress: called with each section's title as it starts (for a progress display).
        kb, values: the store's knowledge base and instance values when the caller has
            them (see :func:`build_sections`).

    Returns:
        The summary (also written as ``summary.json``): the files written, each section's
        status and key numbers.
    """
    config = config or RocsConfig()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if isinstance(store_or_run_dir, Store):
        sections, facts = build_sections(store_or_run_dir, config, out_dir, progress, kb=kb, values=values)
    else:
        with Store(store_or_run_dir) as store:
            sections, facts = build_sections(store, config, out_dir, progress, kb=kb, values=values)
    generated = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    page = Page("report", "RoCS evaluation report", [
        f"Store `{facts['store']}`: {facts['classes']} classes, {facts['instances']} instances, up to {facts['repetitions']} repetitions. Generated {generated}.",
        f"Paper: {CITATION}.",
        "Absolute-scale extensions (RoCS, not the paper): " + (", ".join(facts["absolute_properties"]) or "none measured (the published RoCS dataset has none)") + ".",
    ], sections, template="report.html.j2", context={
        "facts": facts, "citation": CITATION, "doi": DOI_URL, "evaluation": config.evaluation.model_dump(), "knowledge": config.knowledge.model_dump(),
    })
    *written, html_path, md_path = write_page(page, out_dir, generated)
    figures_written = [out_dir / f.file for s in sections for f in s.figures]
    summary = {
        "out_dir": str(out_dir),
        "html": str(html_path),
        "markdown": str(md_path),
        "tables": sorted(str(p) for p in written),
        "figures": [str(p) for p in figures_written],
        "run": facts,
        "sections": {s.key: {"status": s.status, "reason": s.reason, "notes": s.notes, **s.summary} for s in sections},
    }
    summary_path = out_dir / "summary.json"
    summary["summary"] = str(summary_path)
    summary_path.write_text(json.dumps(summary, indent=2, sort_keys=True, default=str), encoding="utf-8")
    return summary


__all__ = ["CORRELATION_TOLERANCE", "Section", "build_sections", "write_report"]
