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
"""

from __future__ import annotations

import contextlib
import csv
import io
import itertools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rocs.config import KnowledgeConfig
from rocs.core.errors import RocsError
from rocs.evaluation.correlation import correlation_table
from rocs.evaluation.samples import COLUMNS, PhysicalSamples, physical_samples
from rocs.evaluation.stability import stability_table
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


def dominant_qualities(store: Store, config: KnowledgeConfig) -> dict[str, dict[str, str]]:
    """``{property: {class: the quality most of its instances hold}}`` (ties: lowest label)."""
    classes, tables = instance_values(store, config.aggregation)
    _, _, memberships = generate(classes, tables, config)
    best: dict[tuple[str, str], tuple[float, str]] = {}
    for m in memberships:
        prop = m["quality"].rsplit("_", 1)[0]
        key = (prop, m["class_name"])
        candidate = (-m["proportion"], m["quality"])
        if key not in best or candidate < best[key]:
            best[key] = candidate
    out: dict[str, dict[str, str]] = {}
    for (prop, cls), (_, quality) in best.items():
        out.setdefault(prop, {})[cls] = quality
    return out


@dataclass(frozen=True)
class FidelityReport:
    """What :func:`write_fidelity_report` found and wrote.

    Attributes:
        classes: classes present in both runs.
        mean_diff, spread_diff: twin - real, shape (classes, columns).
        sign_agreement: share of column pairs with a sign in both runs whose signs agree.
        sign_pairs: ``(column a, column b, r_twin, r_real)`` of every pair.
        kb_agreement: ``{property: share of class pairs on which both KBs agree}``.
        kb_disagreements: ``{property: [(class a, class b, shares in twin, shares in real)]}``.
        paths: files written.
    """

    classes: list[str]
    mean_diff: np.ndarray
    spread_diff: np.ndarray
    sign_agreement: float
    sign_pairs: list[tuple[str, str, float, float]]
    kb_agreement: dict[str, float]
    kb_disagreements: dict[str, list[tuple[str, str, bool, bool]]]
    paths: list[Path]


def _matrix_csv(name: str, classes: list[str], values: np.ndarray) -> str:
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["class", *COLUMNS])
    for cls, row in zip(classes, values):
        writer.writerow([cls, *("" if math.isnan(v) else repr(float(v)) for v in row)])
    return buf.getvalue()


def _matrix_md(title: str, classes: list[str], values: np.ndarray, digits: int = 4) -> list[str]:
    lines = [f"**{title}**", "", "| class | " + " | ".join(COLUMNS) + " |", "|---|" + "---:|" * len(COLUMNS)]
    for cls, row in zip(classes, values):
        lines.append(f"| {cls} | " + " | ".join("" if math.isnan(v) else f"{v:+.{digits}f}" for v in row) + " |")
    return lines + [""]


def write_fidelity_report(twin: Path | str | Store, real: Path | str | Store, out_dir: Path | str, *, knowledge: KnowledgeConfig | None = None) -> FidelityReport:
    """Compare a twin run with a real run and write ``fidelity.md`` and CSVs into ``out_dir``.

    Args:
        twin: the twin run directory (or store).
        real: the real run directory (or store), e.g. ``data/rocs-dataset`` imported.
        out_dir: output directory (created).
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
            if abs(rt) >= _NO_SIGN and abs(rr) >= _NO_SIGN:
                signed += 1
                agree += int(np.sign(rt) == np.sign(rr))
        sign_agreement = agree / signed if signed else math.nan

        dominant = [dominant_qualities(s, knowledge) for s in stores]
    kb_agreement: dict[str, float] = {}
    kb_disagreements: dict[str, list] = {}
    for prop in ALL:
        if prop not in dominant[0] or prop not in dominant[1]:
            continue
        classes = [c for c in common if c in dominant[0][prop] and c in dominant[1][prop]]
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

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, values in (("fidelity_mean_diff", mean_diff), ("fidelity_spread_diff", spread_diff)):
        path = out / f"{name}.csv"
        path.write_text(_matrix_csv(name, common, values), encoding="utf-8")
        paths.append(path)
    path = out / "fidelity_correlation_signs.csv"
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(["column_a", "column_b", "r_twin", "r_real", "signs_agree"])
    for a, b, rt, rr in pairs:
        has = abs(rt) >= _NO_SIGN and abs(rr) >= _NO_SIGN
        writer.writerow([a, b, repr(rt), repr(rr), (str(bool(np.sign(rt) == np.sign(rr))) if has else "no sign")])
    path.write_text(buf.getvalue(), encoding="utf-8")
    paths.append(path)
    path = out / "fidelity_kb_agreement.csv"
    path.write_text("property,class_pairs_agreeing\n" + "".join(f"{p},{v!r}\n" for p, v in kb_agreement.items()), encoding="utf-8")
    paths.append(path)

    stab = []
    for s in samples:
        try:
            stab.append(stability_table(s))
        except RocsError as exc:  # one repetition per instance has no variance
            stab.append(str(exc))
    lines = ["# Twin fidelity", "", f"Twin run: `{stores[0].location}`; real run: `{stores[1].location}`; classes compared: {len(common)}.", ""]
    lines += ["## Knowledge agreement", "", "Share of class pairs on which both KBs agree whether the two classes share their dominant quality:", ""]
    lines += ["| property | agreement | pairs that disagree (twin shares / real shares) |", "|---|---:|---|"]
    for prop, value in kb_agreement.items():
        wrong = "; ".join(f"{a}-{b} ({'y' if t else 'n'}/{'y' if r else 'n'})" for a, b, t, r in kb_disagreements[prop][:6])
        more = f" and {len(kb_disagreements[prop]) - 6} more" if len(kb_disagreements[prop]) > 6 else ""
        lines.append(f"| {prop} | {value:.0%} | {wrong}{more} |")
    lines += ["", "## Correlation signs", "", f"Signs agree on {agree} of {signed} column pairs with |r| >= {_NO_SIGN} in both runs ({sign_agreement:.0%}).", ""]
    lines += ["| pair | r twin | r real |", "|---|---:|---:|"] + [f"| {a} / {b} | {rt:+.2f} | {rr:+.2f} |" for a, b, rt, rr in pairs] + [""]
    lines += ["## Class means and spreads", ""]
    lines += _matrix_md("Difference of class means (twin - real) of the per-instance means", common, mean_diff)
    lines += _matrix_md("Difference of class spreads (twin - real), standard deviation over instances", common, spread_diff)
    lines += ["## Stability (paper Table 2), twin beside real", ""]
    for label, table in zip(("twin", "real"), stab):
        lines += [f"*{label}*", "", table if isinstance(table, str) else table.to_markdown(), ""]
    md = out / "fidelity.md"
    md.write_text("\n".join(lines) + "\n", encoding="utf-8")
    paths.insert(0, md)
    return FidelityReport(common, mean_diff, spread_diff, sign_agreement, pairs, kb_agreement, kb_disagreements, paths)
