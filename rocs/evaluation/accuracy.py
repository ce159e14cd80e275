"""Accuracy of the extractors against the twin's ground truth (issue 4).

For every observation of a twin run, the extracted value is compared with what the twin
recorded that the extractor should find; errors are summarised per class and property
(mean absolute error, largest error and its instance, mean signed error).
:func:`evaluate_accuracy` computes, :func:`accuracy_section` describes the result as a
report section (the evaluation report shows it too), and :func:`write_accuracy_report`
writes it as ``accuracy.html``, ``accuracy.md`` and ``accuracy.csv``. Two comparisons are biased by the method, not by an error, and the
report says so and measures them:

* size length: one lateral view sees only the object's front (half the depth of a ball,
  less of a tall vessel whose top is above the camera's line of sight), so the extent along
  the view direction is short by design;
* rigidity: the tool's travel after contact includes the compression of the pad under the
  end-effector plate, which a robot cannot tell from the object's deformation, so ``ri`` is
  compared with both the object's own deformation and the tool travel (object + pad).

Truths, per observation (``Store.ground_truth()`` rows):
    extent: ``extent_along``/``extent_across``/``height`` of the rendered body in its placed
        pose when the run recorded them, else length/width/height turned by the placement yaw
        into the side camera's axes (a box's footprint grows with yaw, a round object's does not);
    weight: ``mass``; hollowness: ``cavity_depth / height``, 0 when the cavity is shallower
        than the sanitizing rule's ``hollowness_min_depth`` (1 cm by default) of the
        extracting run's config; rigidity: ``deformation / height``;
    roughness: ``onset_angle / (pi / 2)``, by ``onset_mode`` (slide, roll, tip);
    flatness: ``oracle_flatness`` (noise-free labelled top and side views, counted as the extractor counts them);
    the absolute extensions: ``cavity_depth`` (0 below the same 1 cm rule), ``top_area``
        (m², the outline of the top 2 cm) and ``capacity`` (ml, the cavity below the rim,
        compared for cavities the rule keeps), the last two as errors relative to the truth.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from acquisition.twin.catalog import load_catalog
from rocs.config import ExtractionConfig
from rocs.core.errors import RocsError
from rocs.evaluation.section import Page, Section, write_page
from rocs.evaluation.table import RecordTable
from rocs.store import Store

TITLE = "Accuracy against ground truth"
INTRO = ("Extracted values against the twin's ground truth, per class and property (issue 4). Only a run "
         "acquired on the twin has ground truth.")

ONSET_MODES = {0: "slide", 1: "roll", 2: "tip"}
ROUND_SHAPES = {"ball", "round_vessel"}

# quantity compared: (unit, scale from SI to the unit, target in that unit or None, what the target is)
QUANTITIES: dict[str, tuple[str, float, float | None, str]] = {
    "heaviness": ("g", 1000.0, 1.0, "exact to 1 g"),
    "extent_length": ("mm", 1000.0, None, "biased by design (front only)"),
    "extent_width": ("mm", 1000.0, 3.0, "within 3 mm"),
    "extent_height": ("mm", 1000.0, 3.0, "within 3 mm"),
    "size_length": ("", 1.0, None, "normalised, follows extent"),
    "size_width": ("", 1.0, None, "normalised, follows extent"),
    "size_height": ("", 1.0, None, "normalised, follows extent"),
    "hollowness": ("", 1.0, 0.05, "within 0.05"),
    "rigidity": ("", 1.0, 0.02, "within 0.02 (object's own deformation)"),
    "rigidity_tool": ("", 1.0, 0.02, "within 0.02 (tool travel: object + pad)"),
    "roughness_slide": ("", 1.0, 0.03, "within 0.03 (objects that slide)"),
    "roughness_roll": ("", 1.0, None, "reported separately (rolling)"),
    "roughness_tip": ("", 1.0, None, "reported separately (tipping)"),
    "flatness": ("", 1.0, 0.05, "within 0.05 of the oracle"),
    # The absolute-scale RoCS extensions; areas and volumes as relative errors, in percent.
    "cavity_depth": ("mm", 1000.0, 3.0, "within 3 mm (0 below the 1 cm rule)"),
    "top_area": ("%", 1.0, 10.0, "relative, within 10 %"),
    "capacity": ("%", 1.0, 10.0, "relative, within 10 % (cavities of 1 cm and more)"),
}


@dataclass(frozen=True)
class Comparison:
    """One extracted value against its truth.

    Attributes:
        instance, class_name, repetition: the observation.
        quantity: a key of :data:`QUANTITIES`.
        measured, truth: in SI units (metres, kilograms, dimensionless).
    """

    instance: str
    class_name: str
    repetition: int
    quantity: str
    measured: float
    truth: float

    @property
    def error(self) -> float:
        """Signed error ``measured - truth`` in SI units."""
        return self.measured - self.truth


@dataclass(frozen=True)
class Summary:
    """Errors of one quantity in one class (``class_name == "all"`` for every class).

    Attributes:
        n: comparisons.
        mae: mean absolute error, in the quantity's unit.
        bias: mean signed error, in the unit.
        worst: largest absolute error, in the unit.
        worst_instance: ``<instance>/<repetition>`` of the largest error.
        within: share of comparisons within the target (NaN when there is none).
    """

    class_name: str
    quantity: str
    n: int
    mae: float
    bias: float
    worst: float
    worst_instance: str
    within: float


def class_shapes(catalog: Path) -> dict[str, str]:
    """``{class: shape}`` of a twin catalog YAML."""
    return {name: spec.shape for name, spec in load_catalog(catalog).classes.items()}


def hollowness_min_depth(store: Store) -> float:
    """The sanitizing depth the store's values were extracted with.

    That of the last run that extracted (an acquisition, or a re-extraction), the
    :class:`~rocs.config.ExtractionConfig` default when no run recorded one.
    """
    for run in reversed(store.runs()):
        if run.kind in ("acquire", "extract"):
            depth = run.config.get("extraction", {}).get("hollowness_min_depth")
            if depth is not None:
                return float(depth)
    return ExtractionConfig().hollowness_min_depth


def _footprint(length: float, width: float, yaw: float, shape: str) -> tuple[float, float]:
    if shape in ROUND_SHAPES:
        return length, width
    c, s = abs(math.cos(yaw)), abs(math.sin(yaw))
    return length * c + width * s, length * s + width * c


def comparisons(store: Store, shapes: dict[str, str], *, min_depth: float | None = None,
                truth_rows: list[dict] | None = None) -> tuple[list[Comparison], dict[str, int]]:
    """Pair every extracted value of a twin run with its truth.

    Args:
        store: the run's store (measurements and ground truth).
        shapes: ``{class: shape}`` of the catalog the run used.
        min_depth: the hollowness sanitizing depth, metres (default: the run's, see
            :func:`hollowness_min_depth`).
        truth_rows: ``store.ground_truth()`` when the caller has read it already.

    Returns:
        ``(comparisons, failures)``: failures counts failed measurements per property.

    Raises:
        RocsError: when the run has no ground truth.
    """
    if truth_rows is None:
        truth_rows = store.ground_truth()
    if not truth_rows:
        raise RocsError(f"{store.location}: no ground truth; only a run acquired on the twin records what the extractors should find")
    if min_depth is None:
        min_depth = hollowness_min_depth(store)
    truth: dict[tuple[str, int], dict[str, float]] = defaultdict(dict)
    for row in truth_rows:
        truth[(row.instance, row.repetition)][row.quantity] = row.value
    measured: dict[tuple[str, int], dict[tuple[str, str], float]] = defaultdict(dict)
    classes: dict[str, str] = {}
    failures: dict[str, int] = defaultdict(int)
    for row in store.measurements(include_failed=True):
        classes[row.instance] = row.class_name
        if row.value is None:
            failures[row.property] += 1
            continue
        measured[(row.instance, row.repetition)][(row.property, row.dimension)] = row.value
    out: list[Comparison] = []
    for key in sorted(measured):
        instance, repetition = key
        cls = classes[instance]
        m, t = measured[key], truth.get(key, {})
        shape = shapes.get(cls, "box")

        def add(quantity: str, value: float | None, true: float | None) -> None:
            if value is not None and true is not None and math.isfinite(true):
                out.append(Comparison(instance, cls, repetition, quantity, float(value), float(true)))

        add("heaviness", m.get(("heaviness", "weight")), t.get("mass"))
        height = t.get("height")
        if {"length", "width", "height"} <= t.keys():
            if {"extent_along", "extent_across"} <= t.keys():
                # The twin's own extent of the rendered body in its placed pose (a polygon's
                # extent depends on its yaw, which turning the nominal size cannot tell).
                along, across = t["extent_along"], t["extent_across"]
            else:
                along, across = _footprint(t["length"], t["width"], t.get("yaw", 0.0), shape)
            true_extent = {"length": along, "width": across, "height": height}
            largest = max(true_extent.values())
            for dim, value in true_extent.items():
                add(f"extent_{dim}", m.get(("extent", dim)), value)
                add(f"size_{dim}", m.get(("size", dim)), value / largest)
        if height and "cavity_depth" in t:
            depth = t["cavity_depth"]
            add("hollowness", m.get(("hollowness", "hollowness")), depth / height if depth >= min_depth else 0.0)
        if height and "deformation" in t:
            add("rigidity", m.get(("rigidity", "rigidity")), t["deformation"] / height)
            add("rigidity_tool", m.get(("rigidity", "rigidity")), (t["deformation"] + t.get("pad_compression", 0.0)) / height)
        if "onset_angle" in t:
            mode = ONSET_MODES.get(int(t.get("onset_mode", 0)), "slide")
            add(f"roughness_{mode}", m.get(("roughness", "roughness")), t["onset_angle"] / (math.pi / 2))
        add("flatness", m.get(("flatness", "flatness")), t.get("oracle_flatness"))
        if "cavity_depth" in t:
            depth = t["cavity_depth"]
            add("cavity_depth", m.get(("cavity_depth", "cavity_depth")), depth if depth >= min_depth else 0.0)
            if depth >= min_depth and t.get("capacity", 0.0) > 0:
                add("capacity", _percent(m.get(("capacity", "capacity")), t["capacity"]), 100.0)
        if t.get("top_area", 0.0) > 0:
            add("top_area", _percent(m.get(("top_area", "top_area")), t["top_area"]), 100.0)
    return out, dict(failures)


def _percent(value: float | None, truth: float) -> float | None:
    """``value`` in percent of ``truth``, so that the error is relative."""
    return None if value is None else 100.0 * value / truth


def summarise(items: list[Comparison]) -> list[Summary]:
    """Per class and quantity, then over all classes, in :data:`QUANTITIES` order."""
    groups: dict[tuple[str, str], list[Comparison]] = defaultdict(list)
    for c in items:
        groups[(c.class_name, c.quantity)].append(c)
        groups[("all", c.quantity)].append(c)
    classes = sorted({c.class_name for c in items}) + ["all"]
    out = []
    for quantity, (_, scale, target, _) in QUANTITIES.items():
        for cls in classes:
            group = groups.get((cls, quantity))
            if not group:
                continue
            errors = np.array([c.error for c in group]) * scale
            worst = int(np.argmax(np.abs(errors)))
            within = float(np.mean(np.abs(errors) <= target + 1e-9)) if target is not None else math.nan
            out.append(
                Summary(cls, quantity, len(group), float(np.mean(np.abs(errors))), float(np.mean(errors)), float(abs(errors[worst])),
                        f"{group[worst].instance}/{group[worst].repetition}", within)
            )
    return out


def _bias_notes(items: list[Comparison], min_depth: float) -> list[str]:
    notes = []
    by_class: dict[str, list[float]] = defaultdict(list)
    for c in items:
        if c.quantity == "extent_length" and c.truth > 0:
            by_class[c.class_name].append(c.measured / c.truth)
    if by_class:
        ratios = ", ".join(f"{cls} {np.mean(r):.2f}" for cls, r in sorted(by_class.items()))
        notes.append(
            "Size length is short by design. The side camera sees the object's front (and its top where the "
            "top is below the camera's line of sight), never its back; measured/true length per class: " + ratios + "."
        )
    pad = [c.truth for c in items if c.quantity == "rigidity_tool"]
    own = [c.truth for c in items if c.quantity == "rigidity"]
    if pad and own:
        notes.append(
            "Rigidity includes the pad. The tool's travel after contact is the object's deformation plus the "
            f"compression of the pad under the plate; on average the pad adds {np.mean(np.array(pad) - np.array(own)):.3f} "
            "to ri (pad compression over object height). `rigidity_tool` compares with object + pad, `rigidity` with the object alone."
        )
    for mode in ("roll", "tip"):
        group = [c for c in items if c.quantity == f"roughness_{mode}"]
        if group:
            errors = np.array([c.error for c in group])
            notes.append(
                f"Roughness of {mode}ing objects ({len(group)} observations) is reported apart: the hidden marker "
                f"shows when the object has {mode}ed off it, not at the onset of motion; mean error {np.mean(errors):+.3f}."
            )
    notes.append(
        f"Hollowness follows the sanitizing rule on both sides: a cavity shallower than {min_depth * 100:g} cm is 0 in the truth "
        "as in the extraction. Size (normalised) inherits the length bias wherever length is the largest dimension."
    )
    return notes


@dataclass(frozen=True)
class Accuracy:
    """A twin run's extracted values against its ground truth.

    Attributes:
        run: the store's location.
        summaries: per class and quantity, then over all classes (:func:`summarise`).
        failures: failed measurements per property.
        notes: the biases by design, measured on this run.
    """

    run: str
    summaries: list[Summary]
    failures: dict[str, int]
    notes: list[str]

    def overall(self, quantity: str) -> Summary | None:
        return next((s for s in self.summaries if s.class_name == "all" and s.quantity == quantity), None)


@dataclass(frozen=True)
class AccuracyReport(Accuracy):
    """What :func:`write_accuracy_report` found, and the files it wrote."""

    paths: list[Path] = field(default_factory=list)


def evaluate_accuracy(store: Store, catalog: Path | str, *, truth_rows: list[dict] | None = None) -> Accuracy:
    """Compare a twin run's extracted values with its ground truth.

    Args:
        store: the run's open store.
        catalog: the twin catalog the run used (for each class's shape).
        truth_rows: ``store.ground_truth()`` when the caller has read it already.

    Raises:
        RocsError: when the run has no ground truth, or no value has a truth to compare with.
    """
    if truth_rows is None:
        truth_rows = store.ground_truth()
    if not truth_rows:
        raise RocsError(f"{store.location}: no ground truth; only a run acquired on the twin records what the extractors should find")
    min_depth = hollowness_min_depth(store)
    items, failures = comparisons(store, class_shapes(Path(catalog)), min_depth=min_depth, truth_rows=truth_rows)
    if not items:
        raise RocsError(f"{store.location}: no extracted value has a ground truth to compare with")
    return Accuracy(store.location, summarise(items), failures, _bias_notes(items, min_depth))


def accuracy_section(result: Accuracy) -> Section:
    """The result as a report section: the overall errors, every class's, and the biases.

    Tables: ``accuracy_overall`` (one row per quantity over all classes) and ``accuracy``
    (one row per class and quantity, the ``"all"`` rows included; its CSV columns are
    ``class, quantity, unit, n, mae, bias, worst, worst_instance, target, within_target``,
    errors in the quantity's unit).
    """
    overall = [s for s in result.summaries if s.class_name == "all"]
    overall_rows = tuple(
        (s.quantity, QUANTITIES[s.quantity][0] or "-", s.n, s.mae, s.bias, s.worst, s.worst_instance, QUANTITIES[s.quantity][3], s.within)
        for s in overall
    )
    every_row = tuple(
        (s.class_name, s.quantity, QUANTITIES[s.quantity][0], s.n, s.mae, s.bias, s.worst, s.worst_instance, QUANTITIES[s.quantity][2], s.within)
        for s in result.summaries
    )
    errors = {"MAE": ".4g", "bias": "+.4g", "worst": ".4g", "within target": ".0%", "mae": ".4g", "within_target": ".0%"}
    section = Section("accuracy", TITLE, INTRO, notes=list(result.notes))
    if result.failures:
        section.notes.append("Failed measurements: " + ", ".join(f"{p} {n}" for p, n in sorted(result.failures.items())) + ".")
    section.tables += [
        RecordTable("accuracy_overall", "Extracted against true values over all classes (errors in the quantity's unit)",
                    ("quantity", "unit", "n", "MAE", "bias", "worst", "worst instance/repetition", "target", "within target"), overall_rows, errors),
        RecordTable("accuracy", "Errors per class and quantity, and over all classes (class all), in the quantity's unit",
                    ("class", "quantity", "unit", "n", "mae", "bias", "worst", "worst_instance", "target", "within_target"), every_row, errors),
    ]
    section.summary = {"overall": {s.quantity: {"n": s.n, "mae": s.mae, "bias": s.bias, "worst": s.worst} for s in overall},
                       "failures": result.failures}
    return section


def write_accuracy_report(run_dir: Path | str | Store, out_dir: Path | str, *, catalog: Path | str,
                          truth_rows: list[dict] | None = None) -> AccuracyReport:
    """Compare a twin run's extracted values with its ground truth and write the report.

    Args:
        run_dir: the run directory (or its open store, left open).
        out_dir: where ``accuracy.html``, ``accuracy.md``, ``accuracy.csv`` and
            ``accuracy_overall.csv``/``.md`` go (created).
        catalog: the twin catalog the run used (for each class's shape).
        truth_rows: ``store.ground_truth()`` when the caller has read it already.

    Returns:
        The summaries, failure counts, bias notes and the written paths.
    """
    if isinstance(run_dir, Store):
        result = evaluate_accuracy(run_dir, catalog, truth_rows=truth_rows)
    else:
        with Store(run_dir) as store:
            result = evaluate_accuracy(store, catalog, truth_rows=truth_rows)
    page = Page("accuracy", "Extraction accuracy against the twin's ground truth", [f"Run: `{result.run}`"], [accuracy_section(result)])
    paths = write_page(page, out_dir)
    return AccuracyReport(result.run, result.summaries, result.failures, result.notes, paths)
