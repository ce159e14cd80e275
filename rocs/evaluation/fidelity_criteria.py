"""Twin fidelity judged against issue 17's targets: stability ratios and pass/fail criteria.

Works on a :class:`rocs.evaluation.fidelity.Fidelity` (what ``rocs evaluate fidelity``
computes), so that a calibration loop can score a twin run with the same numbers the
report prints::

    from rocs.evaluation.fidelity import compare_runs
    from rocs.evaluation.fidelity_criteria import fidelity_criteria

    for c in fidelity_criteria(compare_runs("runs/twin", "runs/real")):
        print(c.name, c.measured, c.target, c.passed)

The criteria, each a :class:`Criterion`:

* ``stability prop_mean <column>``, one per physical column: the twin's mean variance
  over classes (Table 2's ``prop_mean`` row) within a factor of :data:`PROP_MEAN_FACTOR` of
  the real one;
* ``stability cells``: per class and column, the twin's mean variance within a factor of
  :data:`CELL_FACTOR` of the real one in at least :data:`CELL_SHARE` of the cells;
* ``correlations``: Pearson's r of the per-instance means (Table 3's 28 pairs) within
  :data:`CORRELATION_TOLERANCE` of the real one for at least :data:`CORRELATION_PAIRS` pairs;
* ``kb agreement <property>``, one per property: the share of class pairs on which both KBs
  agree whether the two classes share their dominant quality, at least :data:`KB_AGREEMENT`.

A real variance of exactly 0 has no ratio: the twin's must then be at most
:data:`ZERO_VARIANCE` (the paper prints 0 where every repetition gave the same value). A
cell or pair that one run has no value for (NaN: no repetitions, a constant column) fails
unless both runs lack it; a cell the real run lacks is not compared.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from rocs.evaluation.samples import COLUMNS
from rocs.evaluation.stability import MEAN_ROW
from rocs.evaluation.table import Table

if TYPE_CHECKING:  # fidelity imports this module
    from rocs.evaluation.fidelity import Fidelity

PROP_MEAN_FACTOR = 2.0
CELL_FACTOR = 3.0
CELL_SHARE = 0.75
CORRELATION_TOLERANCE = 0.15
CORRELATION_PAIRS = 24
KB_AGREEMENT = 0.90
ZERO_VARIANCE = 1e-5


@dataclass(frozen=True)
class Criterion:
    """One target and how the twin run meets it.

    Attributes:
        name: what is judged (``"stability prop_mean rigidity"``, ``"correlations"``).
        measured: the figure compared with the target (a ratio twin / real, a count of
            pairs, a share); NaN when the runs have nothing to compute it from.
        target: the target in words (``"within x2 of real"``).
        passed: whether the target is met.
        detail: the numbers behind ``measured`` (twin and real values, counts).
    """

    name: str
    measured: float
    target: str
    passed: bool
    detail: str


def stability_ratios(twin: Table, real: Table) -> Table:
    """Table 2 of the twin over Table 2 of the real run, cell by cell.

    Rows are the classes both tables have (in the real table's order) and ``prop_mean``,
    recomputed over those classes on each side (the mean over classes of each column, NaN
    cells left out, as :func:`rocs.evaluation.stability.stability_table` does); columns
    are the physical columns. A cell is NaN where either value is NaN or the real one is 0
    (no ratio; :func:`fidelity_criteria` judges such cells by the twin's value).

    Args:
        twin, real: stability tables (rows: classes then ``prop_mean``; columns: at least
            :data:`~rocs.evaluation.samples.COLUMNS`), variances in each column's unit squared.
    """
    classes, t, r = aligned_stability(twin, real)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(r > 0, t / np.where(r > 0, r, 1.0), np.nan)
    ratio[np.isnan(t) | np.isnan(r)] = np.nan
    return Table("fidelity_stability_ratio", "Mean variance of repetitions, twin / real (Table 2 ratio; empty where the real variance is 0)",
                 "class", (*classes, MEAN_ROW), COLUMNS, ratio, digits=3)


def aligned_stability(twin: Table, real: Table) -> tuple[list[str], np.ndarray, np.ndarray]:
    """Both stability tables on the classes they share, ``prop_mean`` recomputed over them.

    Returns:
        ``(classes, T, R)``: T and R of shape (len(classes) + 1, len(COLUMNS)), the last
        row the ``prop_mean`` of the shared classes.
    """
    classes = [c for c in real.rows if c != MEAN_ROW and c in twin.rows]

    def block(table: Table) -> np.ndarray:
        body = np.array([[table.cell(c, col) for col in COLUMNS] for c in classes], dtype=float).reshape(len(classes), len(COLUMNS))
        with np.errstate(invalid="ignore"):
            counts = (~np.isnan(body)).sum(axis=0)
            sums = np.nansum(body, axis=0)
        mean = np.where(counts > 0, sums / np.maximum(counts, 1), np.nan)
        return np.vstack([body, mean])

    return classes, block(twin), block(real)


def within(twin: float, real: float, factor: float) -> bool:
    """Whether a twin variance meets a real one: within ``factor`` either way, at most
    :data:`ZERO_VARIANCE` where the real one is 0; a NaN real value has nothing to be
    compared with (met), a NaN twin value against a real one fails."""
    if math.isnan(real):
        return True  # nothing to compare with
    if math.isnan(twin):
        return False
    if real == 0:
        return twin <= ZERO_VARIANCE
    return real / factor <= twin <= real * factor


def _stability_criteria(twin: Table, real: Table) -> list[Criterion]:
    classes, t, r = aligned_stability(twin, real)
    out = []
    for c, column in enumerate(COLUMNS):
        tv, rv = float(t[-1, c]), float(r[-1, c])
        ratio = tv / rv if rv > 0 and not math.isnan(tv) else math.nan
        target = f"<= {ZERO_VARIANCE:g} (real is 0)" if rv == 0 else f"within x{PROP_MEAN_FACTOR:g} of real"
        out.append(Criterion(f"stability prop_mean {column}", ratio, target, within(tv, rv, PROP_MEAN_FACTOR), f"twin {tv:.3g}, real {rv:.3g}"))
    body_t, body_r = t[:-1], r[:-1]
    compared = ~np.isnan(body_r)
    ok = np.array([[within(float(a), float(b), CELL_FACTOR) for a, b in zip(rt, rr)] for rt, rr in zip(body_t, body_r)], dtype=bool).reshape(body_r.shape)
    n, good = int(compared.sum()), int((ok & compared).sum())
    zeros = int((body_r == 0).sum())
    share = good / n if n else math.nan
    out.append(Criterion("stability cells", share, f">= {CELL_SHARE:.0%} of cells within x{CELL_FACTOR:g} of real",
                         bool(n) and share >= CELL_SHARE,
                         f"{good} of {n} class x column cells ({len(classes)} classes; {zeros} real cells are 0, held to <= {ZERO_VARIANCE:g})"))
    return out


def _correlation_criterion(pairs: list[tuple[str, str, float, float]]) -> Criterion:
    close = 0
    worst: list[tuple[float, str]] = []
    for a, b, rt, rr in pairs:
        if math.isnan(rt) and math.isnan(rr):
            close += 1
            continue
        gap = abs(rt - rr)
        if gap <= CORRELATION_TOLERANCE:  # NaN compares false: one side without r fails
            close += 1
        else:
            worst.append((gap if not math.isnan(gap) else math.inf, f"{a}/{b} {rt:+.2f} vs {rr:+.2f}"))
    worst.sort(reverse=True)
    detail = f"{close} of {len(pairs)} pairs within {CORRELATION_TOLERANCE:g}"
    if worst:
        detail += "; furthest: " + ", ".join(w for _, w in worst[:4])
    need = min(CORRELATION_PAIRS, len(pairs))
    return Criterion("correlations", float(close), f">= {CORRELATION_PAIRS} of 28 pairs within {CORRELATION_TOLERANCE:g} of real",
                     bool(pairs) and close >= need, detail)


def fidelity_criteria(result: Fidelity) -> list[Criterion]:
    """Issue 17's targets evaluated on a fidelity result, in the order of the module's list.

    Args:
        result: a :class:`rocs.evaluation.fidelity.Fidelity` (or its report).

    Returns:
        The stability criteria (only when both runs have a stability table, i.e. at least
        two repetitions), then the correlation criterion, then one KB criterion per
        property both KBs have.
    """
    out: list[Criterion] = []
    twin, real = result.stability.get("twin"), result.stability.get("real")
    if isinstance(twin, Table) and isinstance(real, Table):
        out += _stability_criteria(twin, real)
    out.append(_correlation_criterion(result.sign_pairs))
    for prop, share in result.kb_agreement.items():
        wrong = len(result.kb_disagreements.get(prop, []))
        out.append(Criterion(f"kb agreement {prop}", share, f">= {KB_AGREEMENT:.0%} of class pairs", share >= KB_AGREEMENT,
                             f"{wrong} class pair(s) disagree"))
    return out
