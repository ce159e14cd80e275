"""The report's figures, drawn with matplotlib's object API (no pyplot state, no display).

Every function draws one figure from already computed values and saves it as PNG at
``path``; none computes anything the tables do not hold. Classes keep one colour in every
figure, so a pie in the pyramid and a box in a box plot of the same class look alike.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import ListedColormap, TwoSlopeNorm
from matplotlib.figure import Figure
from matplotlib.patches import Patch, Rectangle

from rocs.evaluation.paper_tables import PrintedTable
from rocs.evaluation.semantics import Pyramid
from rocs.evaluation.table import Table

DPI = 110
# Zero variances have no logarithm; the paper adds an epsilon before taking it, and so do we.
LOG_EPSILON = 1e-8


def class_colors(class_names: list[str]) -> dict[str, tuple]:
    """One colour per class, stable for a given sorted class list."""
    palette = colormaps["tab20"].colors if len(class_names) > 10 else colormaps["tab10"].colors
    if len(class_names) > len(palette):
        palette = [colormaps["hsv"](i / len(class_names)) for i in range(len(class_names))]
    # tab20 in pairs (dark, light) makes neighbours look alike; take the darks first.
    order = list(palette[0::2]) + list(palette[1::2]) if len(palette) == 20 else list(palette)
    return {cls: order[i % len(order)] for i, cls in enumerate(class_names)}


def _save(fig: Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=DPI, bbox_inches="tight", metadata={"Software": None})
    return path


def _legend(fig: Figure, colors: dict[str, tuple], ncol: int | None = None, y: float = 0.0) -> None:
    handles = [Patch(facecolor=c, edgecolor="none", label=cls) for cls, c in colors.items()]
    fig.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, y), ncol=ncol or min(len(handles), 6), frameon=False, fontsize=9)


def class_boxplots(panels: dict[str, dict[str, np.ndarray]], colors: dict[str, tuple], path: Path, *, log: bool, ylabel: str, title: str) -> Path:
    """A grid of box plots, one panel per column, one box per class.

    Args:
        panels: ``{panel title: {class: values}}``.
        log: a log-scale y axis (values are shifted by :data:`LOG_EPSILON` first).
    """
    n = len(panels)
    ncols = min(4, n)
    nrows = math.ceil(n / ncols)
    fig = Figure(figsize=(3.4 * ncols, 2.9 * nrows + 0.6))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for ax, (name, by_class) in zip(axes.flat, panels.items()):
        classes = list(by_class)
        data = [np.asarray(by_class[c], dtype=float) + (LOG_EPSILON if log else 0.0) for c in classes]
        boxes = ax.boxplot(data, patch_artist=True, widths=0.65, flierprops={"markersize": 2.5})
        for patch, cls in zip(boxes["boxes"], classes):
            patch.set_facecolor(colors[cls])
            patch.set_edgecolor("#333333")
        for median in boxes["medians"]:
            median.set_color("black")
        if log:
            ax.set_yscale("log")
        ax.set_title(name, fontsize=10)
        ax.set_xticks(range(1, len(classes) + 1), classes, rotation=60, ha="right", fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(axis="y", alpha=0.3)
    for ax in list(axes.flat)[n:]:
        ax.set_visible(False)
    for row in axes:
        row[0].set_ylabel(ylabel, fontsize=8)
    fig.suptitle(title, fontsize=11)
    fig.tight_layout()
    return _save(fig, path)


def _annotate(ax, values: np.ndarray, fmt: str, *, skip_zero: bool = False, threshold: float = 0.6) -> None:
    for (i, j), v in np.ndenumerate(values):
        if np.isnan(v) or (skip_zero and v == 0):
            continue
        ax.text(j, i, format(v, fmt), ha="center", va="center", fontsize=7, color="white" if abs(v) > threshold else "black")


def correlation_heatmaps(computed: Table, paper: PrintedTable | None, path: Path) -> Path:
    """The computed Pearson matrix, the paper's (lower triangle, as printed) and their difference."""
    panels = [("computed (this run)", computed.values)]
    if paper is not None:
        printed = paper.values
        lower = np.tril(np.ones_like(printed, dtype=bool), k=-1)
        panels.append(("paper, Table 3", printed))
        panels.append(("difference (computed - paper)", np.where(lower, computed.values - np.nan_to_num(printed), np.nan)))
    fig = Figure(figsize=(4.6 * len(panels), 4.6))
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    cmap = colormaps["RdBu"].with_extremes(bad="#f2f2f2")
    labels = list(computed.rows)
    for ax, (title, values) in zip(axes, panels):
        shown = np.where(np.eye(len(labels), dtype=bool), np.nan, values) if title.startswith("computed") else values
        limit = 1.0 if not title.startswith("difference") else max(0.1, float(np.nanmax(np.abs(values))) if np.isfinite(values).any() else 0.1)
        ax.imshow(np.ma.masked_invalid(shown), cmap=cmap, norm=TwoSlopeNorm(0.0, -limit, limit))
        _annotate(ax, shown, ".2f", threshold=0.6 * limit)
        ax.set_title(title, fontsize=10)
        ax.set_xticks(range(len(labels)), labels, rotation=60, ha="right", fontsize=8)
        ax.set_yticks(range(len(labels)), labels, fontsize=8)
    fig.tight_layout()
    return _save(fig, path)


def pyramid_figure(p: Pyramid, class_names: list[str], colors: dict[str, tuple], path: Path) -> Path:
    """One row of pies per k, k pies per row, centred: each pie one concept's classes."""
    ks = list(p.levels)
    width = max(max(ks), 2)
    fig = Figure(figsize=(0.85 * width + 0.9, 0.9 * len(ks) + 1.4))
    ax = fig.add_axes([0.0, 0.12, 1.0, 0.82])
    # Pies of radius 0.42 on a unit grid: row r (k = ks[r]) at y = -r, its k pies centred on x = 0.
    for r, k in enumerate(ks):
        counts = p.concept_counts(k, class_names)
        ax.text(-width / 2 - 0.35, -r, f"k={k}", fontsize=8, ha="right", va="center")
        for c, row in enumerate(counts):
            x = c - (len(counts) - 1) / 2
            present = row > 0
            ax.pie(row[present], colors=[colors[cls] for cls, keep in zip(class_names, present) if keep], center=(x, -r), radius=0.42,
                   wedgeprops={"linewidth": 0.4, "edgecolor": "white"}, frame=True)
            ax.text(x, -r - 0.47, str(int(row.sum())), ha="center", va="top", fontsize=6, color="#555555")
    ax.set_xlim(-width / 2 - 1.1, width / 2 + 0.1)
    ax.set_ylim(-len(ks) + 0.35, 0.55)
    ax.set_aspect("equal")
    ax.axis("off")
    ax.set_title(f"{p.property_set}: concepts for k = {ks[0]}..{ks[-1]} (pie = classes of the concept's instances, number = instances)", fontsize=9)
    _legend(fig, colors, ncol=6, y=0.11)
    return _save(fig, path)


def membership_heatmap(table: Table, path: Path, title: str) -> Path:
    """Classes on x, qualities on y as in the paper's ERSATZ figure (a, b); colour = membership."""
    values = table.values.T
    fig = Figure(figsize=(0.55 * len(table.rows) + 2.2, 0.28 * len(table.columns) + 1.8))
    ax = fig.subplots()
    image = ax.imshow(values, cmap=colormaps["Blues"], vmin=0.0, vmax=1.0, aspect="auto")
    _annotate(ax, values, ".1f", skip_zero=True)
    ax.set_xticks(range(len(table.rows)), table.rows, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(table.columns)), table.columns, fontsize=7)
    properties = [c.rsplit("_", 1)[0] for c in table.columns]
    for i in range(1, len(properties)):
        if properties[i] != properties[i - 1]:
            ax.axhline(i - 0.5, color="#444444", linewidth=0.8)
    fig.colorbar(image, ax=ax, fraction=0.04, pad=0.02, label="membership")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return _save(fig, path)


def substitution_heatmap(missing: list[str], class_names: list[str], scores: np.ndarray, selected: list[list[str]], path: Path) -> Path:
    """Scenarios on y, classes on x; colour = the candidate's score relative to the best of its
    scenario, grey = not available in that scenario, a black dot = the selection.

    Args:
        scores: shape (len(missing), len(class_names)), NaN where a class is not available.
        selected: per scenario, the selected classes (several on a tie, none when declined).
    """
    best = np.nanmax(np.where(np.isnan(scores), -np.inf, scores), axis=1, keepdims=True)
    relative = np.where(best > 0, scores / np.where(best > 0, best, 1), 0.0)
    relative = np.where(np.isnan(scores), np.nan, relative)
    fig = Figure(figsize=(0.55 * len(class_names) + 2.4, 0.45 * len(missing) + 1.8))
    ax = fig.subplots()
    cmap = ListedColormap(colormaps["YlOrRd"](np.linspace(0.05, 0.9, 256))).with_extremes(bad="#bdbdbd")
    image = ax.imshow(np.ma.masked_invalid(relative), cmap=cmap, vmin=0.0, vmax=1.0, aspect="auto")
    col = {c: j for j, c in enumerate(class_names)}
    for i, chosen in enumerate(selected):
        for cls in chosen:
            ax.plot(col[cls], i, "o", color="black", markersize=6)
    for i, m in enumerate(missing):
        ax.add_patch(Rectangle((col[m] - 0.5, i - 0.5), 1, 1, fill=False, edgecolor="black", linewidth=1.2, linestyle="--"))
    ax.set_xticks(range(len(class_names)), class_names, rotation=60, ha="right", fontsize=8)
    ax.set_yticks(range(len(missing)), [f"missing {m}" for m in missing], fontsize=8)
    fig.colorbar(image, ax=ax, fraction=0.04, pad=0.02, label="score / best score of the scenario")
    ax.set_title("Substitution: candidates' scores (grey: not available; dot: selected; frame: the missing tool)", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)



def stability_ratio_figure(classes: list[str], columns: tuple[str, ...], twin: np.ndarray, real: np.ndarray, path: Path, *, band: float) -> Path:
    """Twin against real mean variance of repetitions, log-log, one point per class and
    column (colour = column), the ``prop_mean`` row as larger outlined points; the
    diagonal and a factor-``band`` band around it. Cells where either value is 0 or NaN
    have no logarithm and are counted in the title instead of drawn.

    Args:
        classes: the class rows of ``twin`` and ``real``; their last row is ``prop_mean``.
        columns: the column labels.
        twin, real: shape (len(classes) + 1, len(columns)), variances.
    """
    fig = Figure(figsize=(6.4, 5.4))
    ax = fig.subplots()
    palette = colormaps["tab10"].colors
    drawable = (twin > 0) & (real > 0) & np.isfinite(twin) & np.isfinite(real)
    left_out = int((~drawable[:-1]).sum())
    for c, column in enumerate(columns):
        rows = drawable[:-1, c]
        ax.scatter(real[:-1, c][rows], twin[:-1, c][rows], s=16, color=palette[c % len(palette)], alpha=0.75, label=column)
        if drawable[-1, c]:
            ax.scatter([real[-1, c]], [twin[-1, c]], s=90, color=palette[c % len(palette)], edgecolor="black", linewidth=1.2, zorder=3)
    shown = np.concatenate([twin[drawable], real[drawable]])
    lo, hi = (float(shown.min()) / 3, float(shown.max()) * 3) if len(shown) else (1e-8, 1.0)
    line = np.array([lo, hi])
    ax.plot(line, line, color="black", linewidth=0.8)
    ax.fill_between(line, line / band, line * band, color="#999999", alpha=0.2, linewidth=0)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(lo, hi)
    ax.set_ylim(lo, hi)
    ax.set_xlabel("real: mean variance of repetitions", fontsize=9)
    ax.set_ylabel("twin: mean variance of repetitions", fontsize=9)
    ax.grid(alpha=0.3, which="both", linewidth=0.4)
    ax.legend(fontsize=7, loc="upper left", frameon=False)
    ax.set_title(f"Table 2, twin against real per class and column (large: prop_mean; band: x{band:g});\n"
                 f"{left_out} cells with a 0 or missing variance not drawn", fontsize=9)
    fig.tight_layout()
    return _save(fig, path)
