"""Fit the twin's repetition-to-repetition variation to the real robot's (the paper's Table 2).

``python -m acquisition.twin.calibrate`` (this module's :func:`main`) runs the twin on a
subset of the catalog (the first few instances of every class, ten repetitions each),
computes its Table 2 with :func:`rocs.evaluation.stability.stability_table` and adjusts
each class's variation parameters (:class:`acquisition.twin.variation.ClassVariation`)
towards the real Table 2 of a store imported from the RoCS dataset (``rocs import-rocs
data/rocs-dataset runs/real``). Every parameter drives one column of its class:

============================ =============================
parameter                    column it is fitted to
============================ =============================
``friction_sigma``           roughness
``stiffness_sigma``          rigidity
``side_ripple``              size_length
``side_offset``              size_height
``multipath_probability``    flatness
``glare_probability``        hollowness
============================ =============================

size_width has no parameter of its own: the twin's widths vary as the real ones do once
the sensor's foreground fattening (``edge_fattening``, not fitted) makes round objects
widest across the view, and otherwise through the normalisation by the largest dimension.

The response model is ``variance = base + gain * param^e`` (``e = 2`` for a spread, and
2 for the probabilities of rare events, glare and multipath, whose full steps overshoot, see
``FITTED``): with the base (what placement and pixel noise give alone) small
next to the target, the update ``param *= (target / measured)^(1/e)`` (each step's factor
held to [1/4, 4], the parameter to its bounds) converges in two to four iterations. A
column whose real variance is 0 gets its parameter set to 0. The fitted file is written
beside the catalog with a header saying when and how it was fitted. ``--compare RUN``
prints a twin run's Table 2 against the real one, class by class and property by
property, with the issue's acceptance figures; ``--update-from RUN`` takes one step from a
run already made. Steps overshoot where a column answers several parameters at once (the
size columns share the normalisation by the largest dimension, the hollowness of a low
vessel moves with its height) or counts rare events, so ``--best-of RUN RUN ...`` keeps,
class by class, the parameters of whichever measured run fit that class best: a class's
values depend only on its own parameters and seeds, so the composed file measures what its
runs did.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime as _dt
import math
import os
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

from acquisition.twin.variation import ClassVariation, TwinVariation, load_variation, variation_path
from rocs.config import RocsConfig, load_config, validate
from rocs.core.errors import RocsError
from rocs.evaluation.fidelity_criteria import CELL_FACTOR, CELL_SHARE, PROP_MEAN_FACTOR, ZERO_VARIANCE, within
from rocs.evaluation.samples import COLUMNS, physical_samples
from rocs.evaluation.stability import MEAN_ROW, stability_table
from rocs.evaluation.table import Table
from rocs.store import Store

# Which Table 2 columns each class parameter is fitted to, the exponent of its response,
# where a parameter at 0 starts when its columns need variance, and whether a class whose
# twin values are 0 throughout cannot be reached by it (flatness: noise only ever rejects a
# plane; a round top's is rejected already. A closed top's hollowness is 0 too, but glare
# can make it read otherwise).
FITTED: dict[str, tuple[tuple[str, ...], int, float, bool]] = {
    "friction_sigma": (("roughness",), 2, 0.1, False),
    "stiffness_sigma": (("rigidity",), 2, 0.1, False),
    "side_ripple": (("size_length",), 2, 0.001, False),
    "side_offset": (("size_height",), 2, 0.002, False),
    # A rejected plane is a rare event too (a few in a class's hundred top captures), and
    # with flatness counted over both views (planes accepted at 0.6-0.9, not 1) a full step
    # overshot: sponge x2.44 became x1.60 of the real variance, book x3.09 became x1.19
    # (16 Dec, full protocol). Taken as the square root, like glare's below.
    "multipath_probability": (("flatness",), 2, 0.2, True),
    # Glare is rarer: a few events in a class's hundred top captures, so one run's variance
    # of hollowness is a Poisson count of them and a full step overshoots (16 Dec: x5.5
    # became x0.18 in one step); it is taken as the square root, like a spread's.
    "glare_probability": (("hollowness",), 2, 0.1, False),
}
MAX_STEP = 4.0  # the most one iteration multiplies or divides a parameter by
# The acceptance figures and rule (:func:`within`) are the fidelity report's.


def real_table(real_run: Path) -> Table:
    """Table 2 of a store (the real robot's, from ``rocs import-rocs``)."""
    real_run = Path(real_run)
    if not (real_run / "store.sqlite").exists():
        raise RocsError(f"{real_run}: no store.sqlite; make the real one with `rocs import-rocs data/rocs-dataset {real_run}`")
    with Store(real_run) as store:
        return stability_table(physical_samples(store))


def run_table(run_dir: Path) -> Table:
    """Table 2 of a twin run's store."""
    return run_tables(run_dir)[0]


def run_tables(run_dir: Path) -> tuple[Table, dict[tuple[str, str], float]]:
    """Table 2 of a twin run's store and its class means, ``{(class, column): mean}``."""
    run_dir = Path(run_dir)
    if not (run_dir / "store.sqlite").exists():
        raise RocsError(f"{run_dir}: no store.sqlite (not a run directory)")
    with Store(run_dir) as store:
        samples = physical_samples(store)
    instances, X = samples.means()
    of_class = np.array([samples.classes[i] for i in instances])
    means = {(cls, column): float(np.nanmean(X[of_class == cls, c])) for cls in samples.class_names for c, column in enumerate(COLUMNS)}
    return stability_table(samples), means


def dump_variation(variation: TwinVariation) -> dict:
    """A variation as the YAML-ready dict the file holds."""
    out = variation.model_dump(mode="json")
    out["classes"] = {cls: {k: round(v, 6) for k, v in params.items()} for cls, params in sorted(out["classes"].items())}
    return out


def write_variation(path: Path, variation: TwinVariation, header: str) -> None:
    """Write a variation file: ``header`` as comment lines, then the parameters."""
    path = Path(path)
    comment = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    text = comment + yaml.safe_dump(dump_variation(variation), sort_keys=False, width=120)
    # Written beside and renamed: a failed write leaves the previous file as it was.
    partial = path.with_name(f".{path.name}.{os.getpid()}.part")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial.write_text(text, encoding="utf-8")
        os.replace(partial, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            partial.unlink(missing_ok=True)
        raise RocsError(f"{path}: cannot write the variation file ({exc.strerror})") from None


def measure(
    cfg: RocsConfig, catalog: Path, variation: TwinVariation, work: Path, *, classes: list[str] | None, instances: int, repetitions: int, workers: int
) -> tuple[Table, dict[tuple[str, str], float]]:
    """The twin's Table 2 (and class means, see :func:`run_tables`) with ``variation``: the
    catalog and the variation are copied into ``work`` (a fresh directory) and the subset
    acquired into ``work/run``."""
    from rocs.pipeline import acquire

    work.mkdir(parents=True, exist_ok=False)
    local = work / Path(catalog).name
    shutil.copyfile(catalog, local)
    write_variation(variation_path(local), variation, "candidate of python -m acquisition.twin.calibrate")
    run_cfg = cfg.model_copy(update={"acquisition": cfg.acquisition.model_copy(update={"catalog": local})})
    acquire(run_cfg, work / "run", classes=classes, instances=instances, repetitions=repetitions, workers=workers)
    return run_tables(work / "run")


def seeded(variation: TwinVariation, real: Table, classes: list[str]) -> TwinVariation:
    """``variation`` with every parameter that is 0 but whose columns vary on the real robot
    set to its starting value (so that the first measurement shows how it responds), if the
    start file does not name it. A 0 the file names is left as it is: a fitted file names
    every parameter, and its 0s are sources an earlier fit switched off (see :func:`update`);
    seeding them again turns back on what that fit found only disturbs the class."""
    out = {}
    for cls in classes:
        named = variation.classes[cls].model_fields_set if cls in variation.classes else set()
        params = variation.of(cls).model_dump()
        for name, (columns, _, start, _) in FITTED.items():
            if name not in named and params[name] <= 0 and any(real.cell(cls, c) > ZERO_VARIANCE for c in columns if cls in real.rows):
                params[name] = start
        out[cls] = ClassVariation(**params)
    return variation.model_copy(update={"classes": {**variation.classes, **out}})


def update(variation: TwinVariation, twin: Table, real: Table, means: dict[tuple[str, str], float] | None = None) -> TwinVariation:
    """One step of the fit: every fitted parameter of every class moved by
    ``(target / measured)^(1/e)`` (see the module's docstring).

    A parameter whose columns did not vary at all is multiplied by the largest step (a
    rare event may not have happened in a small run), unless it is one that cannot reach
    a class whose twin values are 0 throughout (``means``; a round top's plane is rejected
    however its depth is disturbed): then the source is switched off.
    """
    classes = {}
    for cls in twin.rows:
        if cls == MEAN_ROW or cls not in real.rows:
            continue
        params = variation.of(cls).model_dump()
        for name, (columns, exponent, _, zero_unreachable) in FITTED.items():
            pairs = [(real.cell(cls, c), twin.cell(cls, c)) for c in columns]
            pairs = [(t, m) for t, m in pairs if np.isfinite(t) and np.isfinite(m)]
            if not pairs:
                continue
            # Every column the real robot varies in at all counts (a real 5e-6 held against a
            # twin's 3e-3 matters), but one that stays within ZERO_VARIANCE does not ask for variation.
            wanted = [(t, m) for t, m in pairs if t > 0]
            if all(t <= ZERO_VARIANCE for t, _ in pairs):
                params[name] = 0.0  # the real robot's repetitions do not vary here
                continue
            if params[name] <= 0:
                continue  # off (set so by a seeding or an earlier step): stays off
            responding = [(t, m) for t, m in wanted if m > 0]
            if not responding:
                if zero_unreachable and means is not None and all(means.get((cls, c), 0.0) == 0.0 for c in columns):
                    params[name] = 0.0  # cannot reach this class's column: would only disturb others
                    continue
                factor = MAX_STEP
            else:
                # Several columns: the geometric mean of their ratios.
                logs = [math.log(t / m) for t, m in responding]
                factor = math.exp(sum(logs) / len(logs)) ** (1.0 / exponent)
            value = params[name] * min(MAX_STEP, max(1.0 / MAX_STEP, factor))
            bound = min((m.le for m in ClassVariation.model_fields[name].metadata if getattr(m, "le", None) is not None), default=math.inf)
            params[name] = float(min(value, bound))
        classes[cls] = ClassVariation(**params)
    merged = {**variation.classes, **classes}
    return variation.model_copy(update={"classes": merged})


def comparison(twin: Table, real: Table) -> list[tuple[str, str, float, float, float]]:
    """``(class, column, twin, real, ratio)`` for every class both tables have and every
    column, the prop_mean row last; the ratio is twin / real (inf for a real 0)."""
    rows = []
    for cls in [r for r in real.rows if r in twin.rows and r != MEAN_ROW] + [MEAN_ROW]:
        for column in COLUMNS:
            t, r = twin.cell(cls, column), real.cell(cls, column)
            rows.append((cls, column, t, r, _ratio(t, r)))
    return rows


def _ratio(twin: float, real: float) -> float:
    """twin / real; for a real 0, 1 when the twin meets it and inf when not."""
    return twin / real if real > 0 else (1.0 if twin <= ZERO_VARIANCE else math.inf)


def acceptance(rows: list[tuple[str, str, float, float, float]]) -> dict:
    """The issue's figures: prop_mean columns within a factor of 2, the share of class
    cells within a factor of 3 (real 0: twin <= 1e-5)."""
    mean = [r for r in rows if r[0] == MEAN_ROW]
    # The cells the real run has a value for, as the fidelity report counts them.
    cells = [r for r in rows if r[0] != MEAN_ROW and not math.isnan(r[3])]
    good_cells = [within(t, real, CELL_FACTOR) for _, _, t, real, _ in cells]
    return {
        "prop_mean_within": sum(within(t, real, PROP_MEAN_FACTOR) for _, _, t, real, _ in mean),
        "prop_mean_columns": len(mean),
        "cells_within": sum(good_cells),
        "cells": len(good_cells),
        "share": sum(good_cells) / len(good_cells) if good_cells else 0.0,
        "zero_cells_met": sum(within(t, real, 1.0) for _, _, t, real, _ in cells if real <= 0),
        "zero_cells": sum(1 for r in cells if r[3] <= 0),
    }


def format_comparison(rows: list[tuple[str, str, float, float, float]], title: str = "") -> str:
    """The comparison as text: one line per class and column, then the acceptance figures."""
    lines = [title] if title else []
    lines.append(f"{'class':12s} {'column':12s} {'twin':>10s} {'real':>10s} {'ratio':>8s}")
    for cls, column, t, r, ratio in rows:
        ratio_text = "inf" if math.isinf(ratio) else f"{ratio:.2f}"
        lines.append(f"{cls:12s} {column:12s} {t:10.6f} {r:10.6f} {ratio_text:>8s}")
    a = acceptance(rows)
    lines.append(
        f"prop_mean within x{PROP_MEAN_FACTOR:g}: {a['prop_mean_within']}/{a['prop_mean_columns']} columns; "
        f"class cells within x{CELL_FACTOR:g}: {a['cells_within']}/{a['cells']} ({a['share']:.0%}, target {CELL_SHARE:.0%}); "
        f"real-0 cells at <= {ZERO_VARIANCE:g}: {a['zero_cells_met']}/{a['zero_cells']}"
    )
    return "\n".join(lines)


def calibrate(
    cfg: RocsConfig,
    catalog: Path,
    real: Table,
    start: TwinVariation,
    work: Path,
    *,
    classes: list[str] | None = None,
    instances: int = 3,
    repetitions: int = 10,
    workers: int = 2,
    iterations: int = 3,
    log=print,
) -> tuple[TwinVariation, list[tuple[TwinVariation, Table]]]:
    """Fit ``start`` to ``real`` by ``iterations`` measure-and-update steps.

    Returns:
        ``(fitted, history)``: the variation after the last update and, per iteration,
        the variation measured and the twin's Table 2 with it.
    """
    from acquisition.twin.catalog import load_catalog

    names = classes or sorted(load_catalog(catalog).classes)
    variation = seeded(start, real, [c for c in names if c in real.rows])
    history = []
    for k in range(iterations):
        twin, means = measure(cfg, catalog, variation, Path(work) / f"iteration-{k + 1}", classes=classes, instances=instances, repetitions=repetitions, workers=workers)
        history.append((variation, twin))
        log(format_comparison(comparison(twin, real), f"iteration {k + 1} of {iterations}: twin ({instances} instance(s) per class x {repetitions}) against real"))
        variation = update(variation, twin, real, means)
    return variation, history


def recorded_variation(run_dir: Path) -> TwinVariation:
    """The variation the last acquisition into ``run_dir`` ran with (its run's details).

    Raises:
        RocsError: no acquisition there recorded one.
    """
    with Store(run_dir) as store:
        recorded = [r.details["variation"] for r in store.runs("acquire") if r.details.get("variation")]
    if not recorded:
        raise RocsError(f"{run_dir}: no acquisition there recorded a variation file (acquired without one, or before runs recorded it); give --start")
    return validate(TwinVariation, recorded[-1], Path(run_dir) / "store.sqlite")


def _figures(a: dict) -> str:
    """The acceptance figures of :func:`acceptance` as a file header states them."""
    return (f"prop_mean within x{PROP_MEAN_FACTOR:g} in {a['prop_mean_within']}/{a['prop_mean_columns']} columns, "
            f"class cells within x{CELL_FACTOR:g}: {a['cells_within']}/{a['cells']} ({a['share']:.0%})")


UPDATE_RULE = "each class parameter scaled by (real / twin variance)^(1/e) of its column."


def _header(options: str, source: str, figures: str, rule: str = UPDATE_RULE) -> str:
    """A variation file's header: what wrote it and when, what it was fitted from (``source``,
    ending where ``rule``, how the parameters were made from it, is named), and the measured
    figures it started from."""
    stamp = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    return (
        f"Generated by `python -m acquisition.twin.calibrate{options}` on {stamp}; edit the calibration, not this file.\n"
        f"{source}\n{rule}\n{figures}"
    )


def _class_fit(rows: list[tuple[str, str, float, float, float]], cls: str) -> tuple[int, float]:
    """How well one class's cells fit: ``(cells within x3, -sum of |log ratio|)``, larger is
    better (a twin 0 against a real variance counts as a ratio of 1e-6)."""
    met, misfit = 0, 0.0
    for c, _, t, r, ratio in rows:
        if c != cls or math.isnan(r):
            continue
        met += int(within(t, r, CELL_FACTOR))
        if r > 0:
            misfit += abs(math.log(max(ratio, 1e-6))) if not math.isnan(ratio) else abs(math.log(1e-6))
    return met, -misfit


def best_of(runs: list[Path], real: Table) -> tuple[TwinVariation, dict[str, Path], list[tuple[str, str, float, float, float]]]:
    """Per class, the parameters of the run (among ``runs``, all acquired with one catalog
    and one set of sensor parameters) whose Table 2 fits that class best.

    A class's observations draw only from its own parameters and its instances' seeds, so
    composing classes from several runs gives each class the very values its run measured:
    the returned rows (the composed Table 2 against ``real``, prop_mean recomputed) are
    what a run with the composed variation will measure.

    Returns:
        ``(variation, {class: run it came from}, rows)``.

    Raises:
        RocsError: fewer than two runs, a run without a recorded variation, or runs whose
            catalog or sensor parameters differ.
    """
    if len(runs) < 2:
        raise RocsError("--best-of needs at least two runs to choose between")
    variations = [recorded_variation(r) for r in runs]
    catalogs = []
    for r in runs:
        with Store(r) as store:
            catalogs.append(store.runs("acquire")[-1].details.get("catalog_sha256"))
    if len(set(catalogs)) != 1:
        raise RocsError(f"--best-of: {', '.join(map(str, runs))} were acquired with different catalogs; their classes cannot be composed")
    sensor = [v.model_dump(exclude={"classes", "description"}) for v in variations]
    for r, other in zip(runs[1:], sensor[1:]):
        if other != sensor[0]:
            differing = sorted(k for k in other if other[k] != sensor[0][k])
            raise RocsError(f"--best-of: {r} differs from {runs[0]} in the sensor's parameters ({', '.join(differing)}); only class parameters are composed")
    tables = [comparison(run_table(r), real) for r in runs]
    classes = [c for c in real.rows if c != MEAN_ROW and all(any(row[0] == c for row in t) for t in tables)]
    chosen: dict[str, int] = {c: max(range(len(runs)), key=lambda k: (_class_fit(tables[k], c), -k)) for c in classes}
    composed = {c: variations[k].of(c) for c, k in chosen.items()}
    variation = variations[0].model_copy(update={"classes": {**variations[0].classes, **composed}})
    rows = [row for c, k in chosen.items() for row in tables[k] if row[0] == c]
    for column in COLUMNS:
        # The mean over classes with a value, as stability_table makes prop_mean.
        values = [row[2] for row in rows if row[1] == column and not math.isnan(row[2])]
        t = float(np.mean(values)) if values else math.nan
        r = real.cell(MEAN_ROW, column)
        rows.append((MEAN_ROW, column, t, r, _ratio(t, r)))
    return variation, {c: Path(runs[k]) for c, k in chosen.items()}, rows


def _best_of(args, real: Table) -> int:
    """``--best-of RUN RUN ...``: per class the parameters of the run that fit it best."""
    variation, sources, rows = best_of(args.best_of, real)
    print(format_comparison(rows, f"composed from {', '.join(map(str, args.best_of))}: each class from the run that fits it best"))
    for cls, run in sources.items():
        print(f"{cls:12s} from {run}")
    cfg = load_config(args.config)
    out = args.out or variation_path(args.catalog or cfg.acquisition.catalog)
    header = _header(
        " --best-of " + " ".join(map(str, args.best_of)),
        "Each class's parameters from the run whose Table 2 fits that class best (cells within x3, then the sum of |log ratio|):",
        f"Expected (each class measures what its run did): {_figures(acceptance(rows))}.",
        rule=", ".join(f"{cls} {run.name}" for cls, run in sources.items()) + ".",
    )
    write_variation(out, variation, header)
    print(f"wrote {out}")
    return 0


def _update_from(args, real: Table) -> int:
    """``--update-from RUN``: one update step measured on a run already made."""
    start = load_variation(args.start) if args.start is not None else recorded_variation(args.update_from)
    twin, means = run_tables(args.update_from)
    rows = comparison(twin, real)
    print(format_comparison(rows, f"{args.update_from} (twin) against {args.real} (real)"))
    cfg = load_config(args.config)
    out = args.out or variation_path(args.catalog or cfg.acquisition.catalog)
    header = _header(
        f" --update-from {args.update_from}",
        f"One update step on that run's Table 2 against {args.real}, from the variation it was acquired with{f' ({args.start})' if args.start else ''};",
        f"That run: {_figures(acceptance(rows))}.",
    )
    fitted = update(start, twin, real, means)
    write_variation(out, fitted.model_copy(update={"description": start.description}), header)
    print(f"wrote {out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m acquisition.twin.calibrate", description=__doc__.splitlines()[0])
    parser.add_argument("--real", type=Path, default=Path("runs/real"), help="the real store (rocs import-rocs data/rocs-dataset DIR)")
    parser.add_argument("--config", type=Path, default=Path("config/rocs.yaml"))
    parser.add_argument("--catalog", type=Path, default=None, help="the twin's catalog (default: the config's); the variation file is written beside it")
    parser.add_argument("--out", type=Path, default=None, help="the variation file (default: <catalog stem>_variation.yaml beside the catalog)")
    parser.add_argument("--start", type=Path, default=None, help="start from this variation file (default: the existing --out, else nothing varies)")
    parser.add_argument("--classes", type=str, default=None, help="comma-separated classes (default: all)")
    parser.add_argument("--instances", type=int, default=3, help="the first N instances of each class")
    parser.add_argument("--repetitions", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--iterations", type=int, default=3)
    parser.add_argument("--work", type=Path, default=None, help="keep the iterations' runs here (default: a temporary directory)")
    parser.add_argument("--compare", type=Path, default=None, metavar="RUN", help="instead, print RUN's Table 2 against the real one")
    parser.add_argument("--update-from", type=Path, default=None, metavar="RUN",
                        help="instead of acquiring, one update step from RUN's Table 2 (e.g. the full protocol), from the variation RUN recorded (or --start)")
    parser.add_argument("--best-of", type=Path, nargs="+", default=None, metavar="RUN",
                        help="instead of acquiring, per class the parameters of whichever RUN (same catalog and sensor parameters) fits that class best")
    args = parser.parse_args(argv)
    try:
        real = real_table(args.real)
        if args.compare is not None:
            print(format_comparison(comparison(run_table(args.compare), real), f"{args.compare} (twin) against {args.real} (real): variance per class and column"))
            return 0
        if args.update_from is not None:
            return _update_from(args, real)
        if args.best_of is not None:
            return _best_of(args, real)
        if args.instances < 1 or args.repetitions < 2 or args.workers < 1 or args.iterations < 1:
            raise RocsError("--instances, --workers and --iterations must be at least 1 and --repetitions at least 2 (a variance needs two)")
        cfg = load_config(args.config)
        catalog = args.catalog or cfg.acquisition.catalog
        out = args.out or variation_path(catalog)
        from acquisition.twin.catalog import load_catalog

        names = set(load_catalog(catalog).classes)
        start_file = args.start or (out if out.exists() else None)
        start = load_variation(start_file, names) if start_file is not None else TwinVariation()
        classes = args.classes.split(",") if args.classes else None
        with tempfile.TemporaryDirectory(prefix="rocs-twin-calibrate-") as tmp:
            work = args.work or Path(tmp)
            fitted, history = calibrate(
                cfg, catalog, real, start, work, classes=classes, instances=args.instances, repetitions=args.repetitions, workers=args.workers, iterations=args.iterations
            )
        last = history[-1][1]
        header = _header(
            "",
            f"Fitted to the real Table 2 of {args.real} ({args.iterations} iteration(s), the first {args.instances} instance(s) of "
            f"{'every class' if classes is None else ', '.join(classes)} x {args.repetitions} repetitions, {args.workers} worker(s)),\n"
            f"from {start_file or 'no variation'};",
            f"Last measured iteration: {_figures(acceptance(comparison(last, real)))}.",
        )
        description = "Repetition-to-repetition variation of the twin, fitted to the real robot's Table 2 by python -m acquisition.twin.calibrate."
        write_variation(out, fitted.model_copy(update={"description": description}), header)
        print(f"wrote {out}")
        return 0
    except RocsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
