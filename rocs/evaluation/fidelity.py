"""Twin fidelity: does a twin run look like the real data, class by class? (issue 4)

Compares two runs (a twin run and the real ``data/rocs-dataset`` imported into a store) on
what knowledge generation sees, the per-instance means over repetitions of the eight
physical columns:

* per class and column, the difference of class means (twin - real) and of class spreads
  (standard deviation of the per-instance means, n - 1);
* the Pearson correlation tables of both runs and whether each pair's sign agrees
  (pairs with ``|r| < 0.1`` in either run count as "no sign" and are listed apart);
* knowledge: a KB is built from each run with the same knowledge configuration, and for
  every property and every pair of classes present in both, whether the two classes share
  their dominant quality; the fidelity goal is that both KBs agree on which classes share
  qualities. Quality labels are not compared across runs (their centroids differ); only
  the class-pair relation is.

:func:`compare_runs` computes, :func:`fidelity_sections` describes the result as report
sections (first the targets of :func:`rocs.evaluation.fidelity_criteria.fidelity_criteria`,
pass or fail), and :func:`write_fidelity_report` writes them as ``fidelity.html``,
``fidelity.md``, a CSV and Markdown copy of every table and the stability figure.
"""

from __future__ import annotations

import contextlib
import dataclasses
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.evaluation import figures
from rocs.evaluation.correlation import correlation_table
from rocs.evaluation.fidelity_criteria import CELL_FACTOR, Criterion, aligned_stability, fidelity_criteria, stability_ratios
from rocs.evaluation.samples import COLUMNS, PhysicalSamples, physical_samples
from rocs.evaluation.section import UNAVAILABLE, Figure, Page, Section, write_page
from rocs.evaluation.stability import stability_table
from rocs.evaluation.table import RecordTable, Table, TextTable
from rocs.knowledge.generation import generate, instance_values
from rocs.properties import ALL
from rocs.store import Store

# |r| below this has no sign worth comparing.
_NO_SIGN = 0.1


@dataclass(frozen=True)
class ClassStats:
    """Per-instance means of one run, summarised per class and column.

    Attributes:
        classes: class names, sorted.
        mean: shape (classes, columns), NaN where a class has no value.
        spread: standard deviation over instances (n - 1), same shape.
    """

    classes: list[str]
    mean: np.ndarray
    spread: np.ndarray


def class_stats(samples: PhysicalSamples) -> ClassStats:
    instances, X = samples.means()
    classes = samples.class_names
    mean = np.full((len(classes), len(COLUMNS)), np.nan)
    spread = np.full_like(mean, np.nan)
    for r, cls in enumerate(classes):
        rows = X[[samples.classes[i] == cls for i in instances]]
        for c in range(len(COLUMNS)):
            col = rows[:, c][~np.isnan(rows[:, c])]
            if len(col):
                mean[r, c] = col.mean()
            if len(col) > 1:
                spread[r, c] = col.std(ddof=1)
    return ClassStats(classes, mean, spread)


def dominant_qualities(store: Store, config: KnowledgeConfig) -> tuple[dict[str, dict[str, str]], dict[str, dict[str, tuple[str, ...]]]]:
    """``({property: {class: the quality most of its instances hold}}, ties)``: a tie
    (several qualities reach the class's largest membership proportion) goes to the lowest
    label, and ``ties`` names those classes per property with the tied qualities (one
    instance decides such a class, so the report lists them)."""
    classes, tables = instance_values(store, config.aggregation)
    _, _, memberships = generate(classes, tables, config)
    by_class: dict[tuple[str, str], list[tuple[float, str]]] = {}
    for m in memberships:
        prop = m["quality"].rsplit("_", 1)[0]
        by_class.setdefault((prop, m["class_name"]), []).append((-m["proportion"], m["quality"]))
    dominant: dict[str, dict[str, str]] = {}
    ties: dict[str, dict[str, tuple[str, ...]]] = {}
    for (prop, cls), candidates in by_class.items():
        candidates.sort()
        dominant.setdefault(prop, {})[cls] = candidates[0][1]
        # Proportions are counts over the class's instances: equal counts give equal floats.
        tied = tuple(q for share, q in candidates if share == candidates[0][0])
        if len(tied) > 1:
            ties.setdefault(prop, {})[cls] = tied
    return dominant, ties


@dataclass(frozen=True)
class Fidelity:
    """How a twin run compares with a real run.

    Attributes:
        twin, real: the two stores' locations.
        classes: classes present in both runs.
        mean_diff, spread_diff: twin - real, shape (classes, columns).
        sign_agreement: share of column pairs with a sign in both runs whose signs agree.
        sign_pairs: ``(column a, column b, r_twin, r_real)`` of every pair.
        kb_agreement: ``{property: share of class pairs on which both KBs agree}``.
        kb_disagreements: ``{property: [(class a, class b, shares in twin, shares in real)]}``.
        kb_ties: ``{property: [(class, "twin" or "real", the tied qualities)]}``: classes whose
            dominant quality is a tie, broken by the lowest label.
        stability: ``{"twin": table, "real": table}``, the paper's Table 2 of each run, or
            why a run has none (one repetition per instance has no variance).
    """

    twin: str
    real: str
    classes: list[str]
    mean_diff: np.ndarray
    spread_diff: np.ndarray
    sign_agreement: float
    sign_pairs: list[tuple[str, str, float, float]]
    kb_agreement: dict[str, float]
    kb_disagreements: dict[str, list[tuple[str, str, bool, bool]]]
    stability: dict[str, Table | str]
    kb_ties: dict[str, list[tuple[str, str, tuple[str, ...]]]] = field(default_factory=dict)


@dataclass(frozen=True)
class FidelityReport(Fidelity):
    """What :func:`write_fidelity_report` found, the targets judged on it
    (:func:`~rocs.evaluation.fidelity_criteria.fidelity_criteria`) and the files it wrote."""

    paths: list[Path] = field(default_factory=list)
    criteria: list[Criterion] = field(default_factory=list)


def _has_sign(r_twin: float, r_real: float) -> bool:
    return abs(r_twin) >= _NO_SIGN and abs(r_real) >= _NO_SIGN


def compare_runs(twin: Path | str | Store, real: Path | str | Store, *, knowledge: KnowledgeConfig | None = None) -> Fidelity:
    """Compare a twin run with a real run.

    Args:
        twin: the twin run directory (or store).
        real: the real run directory (or store), e.g. ``data/rocs-dataset`` imported.
        knowledge: the knowledge configuration both KBs are built with (default: defaults).

    Raises:
        RocsError: when the runs share no class.
    """
    knowledge = knowledge or KnowledgeConfig()
    # Stores passed in open belong to the caller; only those opened here are closed.
    with contextlib.ExitStack() as opened:
        stores = [s if isinstance(s, Store) else opened.enter_context(Store(s)) for s in (twin, real)]
        samples = [physical_samples(s) for s in stores]
        stats = [class_stats(s) for s in samples]
        common = sorted(set(stats[0].classes) & set(stats[1].classes))
        if not common:
            raise RocsError(f"{stores[0].location} and {stores[1].location} share no class; nothing to compare")
        pick = [[st.classes.index(c) for c in common] for st in stats]
        mean_diff = stats[0].mean[pick[0]] - stats[1].mean[pick[1]]
        spread_diff = stats[0].spread[pick[0]] - stats[1].spread[pick[1]]

        corr = [correlation_table(s) for s in samples]
        pairs, agree, signed = [], 0, 0
        for a, b in itertools.combinations(range(len(COLUMNS)), 2):
            rt, rr = corr[0].values[a, b], corr[1].values[a, b]
            pairs.append((COLUMNS[a], COLUMNS[b], float(rt), float(rr)))
            if _has_sign(rt, rr):
                signed += 1
                agree += int(np.sign(rt) == np.sign(rr))
        sign_agreement = agree / signed if signed else math.nan

        dominance = [dominant_qualities(s, knowledge) for s in stores]
        dominant = [d for d, _ in dominance]
        locations = [s.location for s in stores]
    kb_agreement: dict[str, float] = {}
    kb_disagreements: dict[str, list] = {}
    kb_ties: dict[str, list] = {}
    for prop in ALL:
        if prop not in dominant[0] or prop not in dominant[1]:
            continue
        classes = [c for c in common if c in dominant[0][prop] and c in dominant[1][prop]]
        kb_ties[prop] = [(c, label, ties[prop][c]) for c in classes for label, (_, ties) in zip(("twin", "real"), dominance) if c in ties.get(prop, {})]
        same = 0
        wrong = []
        for a, b in itertools.combinations(classes, 2):
            shared = [d[prop][a] == d[prop][b] for d in dominant]
            same += int(shared[0] == shared[1])
            if shared[0] != shared[1]:
                wrong.append((a, b, shared[0], shared[1]))
        total = len(classes) * (len(classes) - 1) // 2
        if total:
            kb_agreement[prop] = same / total
            kb_disagreements[prop] = wrong

    stab: dict[str, Table | str] = {}
    for label, s in zip(("twin", "real"), samples):
        try:
            stab[label] = stability_table(s)
        except RocsError as exc:  # one repetition per instance has no variance
            stab[label] = str(exc)
    return Fidelity(locations[0], locations[1], common, mean_diff, spread_diff, sign_agreement, pairs, kb_agreement, kb_disagreements, stab, kb_ties)


def fidelity_sections(result: Fidelity, out_dir: Path | None = None) -> list[Section]:
    """The comparison as report sections: the targets met or not, knowledge agreement,
    correlation signs, class means and spreads, and stability side by side.

    Args:
        result: what :func:`compare_runs` found.
        out_dir: where the stability figure is drawn (``figures/fidelity_stability.png``);
            None draws none.

    Tables (CSV columns): ``fidelity_criteria`` (criterion, measured, target, passed,
    detail), ``fidelity_kb_agreement`` (property, class_pairs_agreeing),
    ``fidelity_kb_disagreements`` (property, class_a, class_b, twin_shares, real_shares),
    ``fidelity_kb_ties`` (property, class, kb: twin or real, tied_qualities separated by spaces),
    ``fidelity_correlation_signs`` (column_a, column_b, r_twin, r_real, signs_agree: True,
    False or "no sign"), ``fidelity_mean_diff`` and ``fidelity_spread_diff`` (class, then
    the physical columns, twin - real), ``fidelity_stability_twin`` and
    ``fidelity_stability_real`` (the paper's Table 2 of each run), ``fidelity_stability_ratio``
    (class and ``prop_mean`` rows, the physical columns, twin / real).
    """
    criteria = fidelity_criteria(result)
    passed = sum(c.passed for c in criteria)
    targets = Section("criteria", "Targets", "Issue 17's fidelity targets, each measured on these two runs "
                      "(rocs.evaluation.fidelity_criteria): stability per column and per cell, correlations of the per-instance means, "
                      "KB agreement per property.")
    targets.notes.append(f"{passed} of {len(criteria)} targets met.")
    targets.tables.append(RecordTable(
        "fidelity_criteria", "Fidelity targets, measured and met or not", ("criterion", "measured", "target", "passed", "detail"),
        tuple((c.name, c.measured, c.target, "pass" if c.passed else "FAIL", c.detail) for c in criteria), {"measured": ".3g"},
    ))
    targets.summary = {c.name: c.passed for c in criteria}
    props = list(result.kb_agreement)
    knowledge = Section("knowledge", "Knowledge agreement", "A KB is built from each run with the same knowledge configuration; for every "
                        "property, the share of class pairs on which both KBs agree whether the two classes share their dominant quality. "
                        "Quality labels are not compared across runs (their centroids differ); only the class-pair relation is.")
    knowledge.tables += [
        Table("fidelity_kb_agreement", "Share of class pairs on which both KBs agree", "property", tuple(props), ("class_pairs_agreeing",),
              np.array([[result.kb_agreement[p]] for p in props]).reshape(-1, 1), digits=2),
        TextTable("fidelity_kb_disagreements", "Class pairs on which the KBs disagree (does the pair share its dominant quality?)",
                  ("property", "class_a", "class_b", "twin_shares", "real_shares"),
                  tuple((p, a, b, str(t), str(r)) for p in props for a, b, t, r in result.kb_disagreements[p])),
        TextTable("fidelity_kb_ties", "Classes whose dominant quality is a tie (broken by the lowest label: one instance decides it)",
                  ("property", "class", "kb", "tied_qualities"),
                  tuple((p, c, kb, " ".join(q)) for p in props for c, kb, q in result.kb_ties.get(p, []))),
    ]
    signed = [(rt, rr) for _, _, rt, rr in result.sign_pairs if _has_sign(rt, rr)]
    agree = sum(int(np.sign(rt) == np.sign(rr)) for rt, rr in signed)
    signs = Section("correlation_signs", "Correlation signs", "Pearson's r between the physical columns over the per-instance means, "
                    f"in each run; pairs with |r| < {_NO_SIGN} in either run have no sign worth comparing.")
    signs.notes.append(f"Signs agree on {agree} of {len(signed)} column pairs with |r| >= {_NO_SIGN} in both runs ({result.sign_agreement:.0%}).")
    signs.tables.append(RecordTable(
        "fidelity_correlation_signs", "Pearson's r of each pair of columns, twin and real",
        ("column_a", "column_b", "r_twin", "r_real", "signs_agree"),
        tuple((a, b, rt, rr, str(bool(np.sign(rt) == np.sign(rr))) if _has_sign(rt, rr) else "no sign") for a, b, rt, rr in result.sign_pairs),
        {"r_twin": "+.2f", "r_real": "+.2f"},
    ))
    means = Section("class_means", "Class means and spreads", "Per class and physical column, over the per-instance means (over repetitions): "
                    "the twin's class mean minus the real one, and the same for the spread (standard deviation over instances, n - 1).")
    means.tables += [
        Table("fidelity_mean_diff", "Difference of class means (twin - real) of the per-instance means", "class", tuple(result.classes), COLUMNS,
              result.mean_diff, digits=4, signed=True),
        Table("fidelity_spread_diff", "Difference of class spreads (twin - real), standard deviation over instances", "class", tuple(result.classes),
              COLUMNS, result.spread_diff, digits=4, signed=True),
    ]
    stab = Section("stability", "Stability (paper Table 2), twin beside real", "The paper's Table 2 computed from each run: the mean over a "
                   "class's instances of the sample variance (n - 1) of their repetitions.")
    for label, table in result.stability.items():
        if isinstance(table, str):
            stab.notes.append(f"The {label} run: {table}.")
        else:
            stab.tables.append(dataclasses.replace(table, name=f"fidelity_stability_{label}", title=f"{table.title}, {label} run"))
    twin_table, real_table = result.stability.get("twin"), result.stability.get("real")
    if isinstance(twin_table, Table) and isinstance(real_table, Table):
        stab.tables.append(stability_ratios(twin_table, real_table))
        if out_dir is not None:
            classes, t, r = aligned_stability(twin_table, real_table)
            path = figures.stability_ratio_figure(classes, COLUMNS, t, r, Path(out_dir) / "figures" / "fidelity_stability.png", band=CELL_FACTOR)
            stab.figures.append(Figure(path.relative_to(out_dir).as_posix(), "Mean variance of repetitions, twin against real, log scale: "
                                       "one point per class and column, prop_mean outlined; on the diagonal the twin varies as much as the real robot."))
    if not stab.tables:
        stab.status, stab.reason = UNAVAILABLE, " ".join(stab.notes)
    return [targets, knowledge, signs, means, stab]


def write_fidelity_report(twin: Path | str | Store, real: Path | str | Store, out_dir: Path | str, *, knowledge: KnowledgeConfig | None = None) -> FidelityReport:
    """Compare a twin run with a real run and write ``fidelity.html``, ``fidelity.md``, the
    CSVs of :func:`fidelity_sections` and ``figures/fidelity_stability.png`` (when both runs
    have repetitions) into ``out_dir`` (created).

    Raises:
        RocsError: when the runs share no class.
    """
    result = compare_runs(twin, real, knowledge=knowledge)
    sections = fidelity_sections(result, Path(out_dir))
    page = Page("fidelity", "Twin fidelity", [f"Twin run: `{result.twin}`; real run: `{result.real}`; classes compared: {len(result.classes)}."], sections)
    paths = write_page(page, out_dir) + [Path(out_dir) / f.file for s in sections for f in s.figures]
    return FidelityReport(**{f.name: getattr(result, f.name) for f in dataclasses.fields(Fidelity)}, paths=paths, criteria=fidelity_criteria(result))
